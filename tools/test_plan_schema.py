"""plan_schema.py: exported hcsp-plan/2 documents match docs/hcsp-plan-2.schema.json, and
broken ones are refused naming the field.

    python3 tools/test_plan_schema.py        (plain unittest; needs jsonschema)

A fresh document is written by the `refine` binary of the target folder
($CARGO_TARGET_DIR or target/, release or debug; $HCSP_REFINE names another).
"""

import copy
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TESTDATA = os.path.join(HERE, "pybullet", "testdata")

sys.path.insert(0, HERE)

import plan_schema  # noqa: E402


def refine_binary():
    if os.environ.get("HCSP_REFINE"):
        return os.environ["HCSP_REFINE"]
    target = os.environ.get("CARGO_TARGET_DIR") or os.path.join(ROOT, "target")
    for profile in ("release", "debug"):
        exe = os.path.join(target, profile, "refine")
        if os.path.isfile(exe):
            return exe
    return None


def load(name):
    with open(os.path.join(TESTDATA, name), encoding="utf-8") as f:
        return json.load(f)


class Schema(unittest.TestCase):
    def test_the_testdata_plans_match_every_sample_included(self):
        for name in ("single-v2.json", "single-v2-samples.json"):
            doc = load(name)
            self.assertEqual(doc["format"], "hcsp-plan/2")
            plan_schema.check(doc, samples="all")  # raises if not

    def test_a_fresh_export_matches(self):
        exe = refine_binary()
        if exe is None:
            self.skipTest("no refine binary: cargo build --release -p refine")
        with tempfile.TemporaryDirectory() as tmp:
            for extra in ([], ["--json-samples"]):
                out = os.path.join(tmp, "plan.json")
                run = subprocess.run([exe, "solve", os.path.join(ROOT, "fixtures", "single.ron"),
                                      "--json", out, "--quiet", *extra],
                                     capture_output=True, text=True, timeout=300)
                self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
                with open(out, encoding="utf-8") as f:
                    doc = json.load(f)
                self.assertEqual(bool(extra), "samples" in doc)
                plan_schema.check(doc, samples="all")
                # The schema file is refine's own: `refine schema` prints the same.
                schema = subprocess.run([exe, "schema"], capture_output=True, text=True,
                                        timeout=60, check=True).stdout
                with open(plan_schema.SCHEMA_PATH, encoding="utf-8") as f:
                    self.assertEqual(json.loads(schema), json.load(f))

    def test_broken_documents_are_refused_naming_the_field(self):
        good = load("single-v2.json")
        cases = [
            (lambda d: d["actions"][0].update(grasp="tight"),
             "actions[0].grasp: 'tight' is not of type 'object'"),
            (lambda d: d["actions"][0]["grasp"]["xyz"].append(0.0),
             "actions[0].grasp.xyz: [1.734723475976807e-18, 0.0, 0.013000000000000005, 0.0] "
             "is too long"),
            (lambda d: d.update(speed=1.0),
             "document: Additional properties are not allowed ('speed' was unexpected)"),
            (lambda d: d["actions"][1].update(kind="carry"),
             "actions[1].kind: 'carry' is not one of 'transit', 'transfer'"),
            (lambda d: d["robots"][0].pop("trajectory"),
             "robots[0]: 'trajectory' is a required property"),
            (lambda d: d["robots"][0]["trajectory"][2].update(t=None),
             "robots[0].trajectory[2].t: None is not of type 'number'"),
            (lambda d: d.update(format="hcsp-plan/1"), "format: 'hcsp-plan/2' was expected"),
            (lambda d: d["movable"][0].update(shape={"cone": {"radius": 1}}),
             "movable[0].shape: expected one of 'box', 'cylinder', 'sphere', 'capsule' as the "
             "only key, got {'cone': {'radius': 1}}"),
            (lambda d: d["movable"][0]["shape"]["box"].update(half_extents=[1, 2]),
             "movable[0].shape.box.half_extents: [1, 2] is too short"),
        ]
        for breakit, message in cases:
            doc = copy.deepcopy(good)
            breakit(doc)
            with self.assertRaises(plan_schema.SchemaError) as caught:
                plan_schema.check(doc)
            self.assertIn(message, str(caught.exception))

    def test_a_broken_sample_is_named_with_its_index(self):
        doc = load("single-v2-samples.json")
        doc["samples"][100]["q"][0][3] = "x"
        plan_schema.check(doc)  # the ends only: the tools check every sample themselves
        with self.assertRaises(plan_schema.SchemaError) as caught:
            plan_schema.check(doc, samples="all")
        self.assertIn("samples[100].q[0][3]: 'x' is not of type 'number'", str(caught.exception))
        doc["samples"][-1]["held"] = "box"
        with self.assertRaises(plan_schema.SchemaError) as caught:
            plan_schema.check(doc)
        self.assertIn("samples[3337].held: 'box' is not of type 'array'", str(caught.exception))


if __name__ == "__main__":
    result = unittest.main(exit=False).result
    failed = len(result.failures) + len(result.errors)
    passed = max(0, result.testsRun - failed - len(result.skipped))
    print(f"test_plan_schema: {passed} passed, {failed} failed, {len(result.skipped)} skipped")
    sys.exit(0 if result.wasSuccessful() and passed > 0 else 1)
