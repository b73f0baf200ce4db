"""view.py --save against the plans it shows (tools/pybullet/testdata): the recording has an
entity for every robot link, object, fixed object and region, the timeline spans the plan,
the held box follows the gripper as refine's own samples put it, and bad input is exit 2.

    target/rerun-venv/bin/python tools/rerun/test_view.py     (plain unittest)
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

import rerun as rr

HERE = os.path.dirname(os.path.abspath(__file__))
VIEW = os.path.join(HERE, "view.py")
TESTDATA = os.path.join(HERE, "..", "pybullet", "testdata")
V2 = os.path.join(TESTDATA, "single-v2.json")
V2_SAMPLES = os.path.join(TESTDATA, "single-v2-samples.json")
V1 = os.path.join(TESTDATA, "single.json")

sys.path.insert(0, HERE)

import urdf_fk  # noqa: E402


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def read_rrd(path):
    """{entity path: [(time in s or None if static, {component: value})]} of a recording."""
    out = {}
    for chunk in rr.chunk.RrdReader(path).stream():
        batch = chunk.to_record_batch()
        names = batch.schema.names
        # The timeline is a duration in nanoseconds (Python's timedelta has only micro).
        times = batch.column("time").cast("int64").to_pylist() if "time" in names else None
        table = {n: batch.column(n).to_pylist() for n in names if ":" in n}
        rows = out.setdefault(chunk.entity_path, [])
        for i in range(chunk.num_rows):
            t = None if chunk.is_static or times is None else times[i] * 1e-9
            rows.append((t, {k: v[i] for k, v in table.items()}))
    return out


class View(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.rrd = os.path.join(cls.tmp.name, "single.rrd")
        run = subprocess.run([sys.executable, VIEW, V2, "--save", cls.rrd],
                             capture_output=True, text=True, timeout=300)
        assert run.returncode == 0, run.stdout + run.stderr
        cls.stderr = run.stderr
        cls.entities = read_rrd(cls.rrd)
        cls.plan = load(V2)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_every_robot_object_and_region_is_there(self):
        e = self.entities
        for robot in self.plan["robots"]:
            model = urdf_fk.Robot(os.path.join(TESTDATA, robot["urdf"]))
            shown = {p.split("/")[4] for p in e
                     if p.startswith(f"/world/robots/{robot['name']}/") and p.count("/") == 4}
            self.assertEqual(shown, {n for n, v in model.links.items() if v})
            self.assertIn(robot["gripper_link"], shown | {"panda_tcp"})
            hand = e[f"/world/robots/{robot['name']}/panda_hand"]
            self.assertTrue(all(t is not None for t, _ in hand))  # moved on the timeline
        for m in self.plan["movable"]:
            rows = e[f"/world/objects/{m['name']}"]
            self.assertTrue(any("Boxes3D:half_sizes" in c for _, c in rows))
        for f in self.plan["fixed"]:
            self.assertIn(f"/world/fixed/{f['name']}", e)
        for g in self.plan["regions"]:
            (_, c), = e[f"/world/regions/{g['name']}"]
            strip = c["LineStrips3D:strips"][0]
            self.assertEqual(len(strip), 5)  # a closed rectangle
            hx, hy = g["half_extents"]
            self.assertAlmostEqual(abs(strip[0][0]), hx, places=6)
            self.assertAlmostEqual(abs(strip[0][1]), hy, places=6)
        events = e[f"/events/{self.plan['robots'][0]['name']}"]
        self.assertEqual(len(events), 2 * len(self.plan["actions"]))
        self.assertIn("r1: grasps box", " ".join(c["TextLog:text"][0] for _, c in events))

    def test_the_timeline_spans_the_plan_every_30th_of_a_second(self):
        rows = self.entities["/world/robots/r1/base_link"]
        times = [t for t, _ in rows]
        makespan = self.plan["makespan_s"]
        self.assertEqual(times[0], 0.0)
        self.assertAlmostEqual(times[-1], makespan, places=6)
        self.assertEqual(len(times), math.floor(makespan * 30) + 2)  # 0 .. 13.9, and 13.9056
        self.assertIn(f"{len(times)} frames over {makespan:.2f} s", self.stderr)

    def test_the_held_box_follows_the_gripper_as_refines_samples_put_it(self):
        """Our URDF forward kinematics times the grasp against the samples refine wrote with
        its own kinematics, at every frame on the 240 Hz grid (frame k = sample 8k)."""
        samples = load(V2_SAMPLES)["samples"]
        rows = self.entities["/world/objects/box"]
        timed = [(t, c) for t, c in rows if t is not None]
        held = worst = 0
        for k, (t, c) in enumerate(timed[:-1]):
            s = samples[8 * k]
            self.assertAlmostEqual(s["t"], t, places=9)
            worst = max(worst, math.dist(c["Transform3D:translation"][0], s["objects"][0]["xyz"]))
            q_view, q_ref = c["Transform3D:quaternion"][0], s["objects"][0]["quat_xyzw"]
            dot = abs(sum(a * b for a, b in zip(q_view, q_ref)))
            self.assertGreater(dot, 1 - 1e-6)
            held += s["held"][0] is not None
        self.assertGreater(held, 200)  # most of the frames while it is carried
        self.assertLess(worst, 1e-5)  # rerun stores float32
        # And at the end it is at its placement.
        placement = self.plan["actions"][1]["placement"]["xyz"]
        self.assertLess(math.dist(timed[-1][1]["Transform3D:translation"][0], placement), 1e-6)

    def test_the_base_link_is_where_the_plan_puts_the_base(self):
        knots = self.plan["robots"][0]["trajectory"]
        rows = self.entities["/world/robots/r1/base_link"]
        (x, y, _), (qx, qy, qz, qw) = (rows[0][1]["Transform3D:translation"][0],
                                       rows[0][1]["Transform3D:quaternion"][0])
        q0 = knots[0]["q"]  # base_x, base_y, base_yaw first
        self.assertAlmostEqual(x, q0[0], places=6)
        self.assertAlmostEqual(y, q0[1], places=6)
        self.assertAlmostEqual(2 * math.atan2(qz, qw), q0[2], places=6)

    def test_a_v1_plan_and_a_v2_plan_with_samples_are_shown_too(self):
        for path in (V1, V2_SAMPLES):
            out = os.path.join(self.tmp.name, os.path.basename(path) + ".rrd")
            run = subprocess.run([sys.executable, VIEW, path, "--save", out],
                                 capture_output=True, text=True, timeout=300)
            self.assertEqual(run.returncode, 0, run.stderr)
            entities = read_rrd(out)
            self.assertIn("/world/objects/box", entities)
            self.assertIn("/world/robots/r1/panda_hand", entities)

    def test_without_a_display_a_plain_view_says_so_and_exits_1(self):
        env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
        run = subprocess.run([sys.executable, VIEW, V2], capture_output=True, text=True,
                             timeout=300, env=env)
        self.assertEqual(run.returncode, 1, run.stderr)
        self.assertIn("no display for the rerun viewer", run.stderr)

    def test_bad_input_is_one_message_and_exit_2(self):
        cases = [
            (lambda d: d["robots"][0]["joints"].__setitem__(3, "elbow"),
             "robots[0].joints: ['elbow'] are not joints of"),
            (lambda d: d["actions"][0].pop("grasp"), "actions[0].grasp: missing"),
            (lambda d: d.update(format="hcsp-plan/9"), "format is 'hcsp-plan/9'"),
        ]
        for i, (breakit, message) in enumerate(cases):
            doc = load(V2)
            breakit(doc)
            doc["robots"][0]["urdf"] = os.path.abspath(os.path.join(TESTDATA,
                                                                    doc["robots"][0]["urdf"]))
            path = os.path.join(self.tmp.name, f"bad{i}.json")
            with open(path, "w", encoding="utf-8") as f:
                json.dump(doc, f)
            run = subprocess.run([sys.executable, VIEW, path, "--save", path + ".rrd"],
                                 capture_output=True, text=True, timeout=300)
            self.assertEqual(run.returncode, 2, run.stderr)
            self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
            self.assertIn(message, run.stderr)
            self.assertIn(path, run.stderr)
            self.assertFalse(os.path.exists(path + ".rrd"))
        run = subprocess.run([sys.executable, VIEW, V2, "--save",
                              os.path.join(self.tmp.name, "no", "such", "folder.rrd")],
                             capture_output=True, text=True, timeout=300)
        self.assertEqual(run.returncode, 2, run.stderr)
        self.assertIn("--save", run.stderr)
        self.assertNotIn("Traceback", run.stderr)


if __name__ == "__main__":
    result = unittest.main(exit=False).result
    failed = len(result.failures) + len(result.errors)
    passed = max(0, result.testsRun - failed - len(result.skipped))
    print(f"test_view: {passed} passed, {failed} failed, {len(result.skipped)} skipped")
    sys.exit(0 if result.wasSuccessful() and passed > 0 else 1)
