"""joint_trajectory.py against the plans it exports: the hcsp-plan/2 testdata plan (knots;
its twin with samples to check the points against) and the hcsp-plan/1 one (samples), all in
tools/pybullet/testdata/."""

import bisect
import copy
import json
import os
import subprocess
import sys
import tempfile
import unittest

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "joint_trajectory.py")
TESTDATA = os.path.join(HERE, "..", "pybullet", "testdata")
PLAN = os.path.join(TESTDATA, "single.json")  # hcsp-plan/1
PLAN2 = os.path.join(TESTDATA, "single-v2.json")
PLAN2_SAMPLES = os.path.join(TESTDATA, "single-v2-samples.json")


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def seconds(point):
    tfs = point["time_from_start"]
    return tfs["sec"] + tfs["nanosec"] * 1e-9


class JointTrajectoryTest(unittest.TestCase):
    def run_script(self, plan_path, *args):
        out = tempfile.mkdtemp(prefix="joint-trajectory-")
        run = subprocess.run([sys.executable, SCRIPT, plan_path, "--out", out, *args],
                             capture_output=True, text=True, timeout=300)
        return run, out

    def export(self, plan_path, *args):
        run, out = self.run_script(plan_path, *args)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        return out

    def message(self, out, name):
        with open(os.path.join(out, name + ".yaml"), encoding="utf-8") as f:
            return yaml.safe_load(f)

    def bad(self, doc, *args):
        path = os.path.join(tempfile.mkdtemp(), "bad.json")
        with open(path, "w", encoding="utf-8") as f:
            json.dump(doc, f)
        run, _ = self.run_script(path, *args)
        self.assertEqual(run.returncode, 2, run.stdout + run.stderr)
        self.assertNotIn("Traceback", run.stderr)
        self.assertEqual(len(run.stderr.strip().splitlines()), 1, run.stderr)
        return run.stderr

    # ---- hcsp-plan/2: the knots -----------------------------------------------------------

    def test_v2_points_are_the_knots(self):
        plan = load(PLAN2)
        out = self.export(PLAN2)
        for robot in plan["robots"]:
            msg = self.message(out, robot["name"])
            self.assertEqual(msg["joint_names"], robot["joints"])
            knots = robot["trajectory"]
            # single's knots 3 and 4 are one stop at the grasp, 1e-15 s apart: one point.
            self.assertEqual(len(knots), 12)
            self.assertLess(knots[4]["t"] - knots[3]["t"], 1e-9)
            kept = knots[:4] + knots[5:]
            self.assertEqual(len(msg["points"]), len(kept))
            for point, knot in zip(msg["points"], kept):
                self.assertEqual(point["positions"], knot["q"])
                self.assertAlmostEqual(seconds(point), knot["t"], places=9)
                self.assertLess(point["time_from_start"]["nanosec"], 1_000_000_000)
            for a, b in zip(msg["points"], msg["points"][1:]):
                self.assertGreater(seconds(b), seconds(a))  # ROS wants them increasing
                span = seconds(b) - seconds(a)
                for x, y, v in zip(a["positions"], b["positions"], a["velocities"]):
                    self.assertAlmostEqual(x + v * span, y, places=7)
            self.assertEqual(msg["points"][-1]["velocities"], [0.0] * len(robot["joints"]))
            for point in msg["points"]:
                for v, limit in zip(point["velocities"], robot["velocity_limits"]):
                    self.assertLessEqual(abs(v), limit * (1 + 1e-6) + 1e-9)

    def test_v2_points_reproduce_the_plans_samples(self):
        """Linear between the points, the trajectory is the plan's 240 Hz samples."""
        out = self.export(PLAN2)
        samples = load(PLAN2_SAMPLES)["samples"]
        msg = self.message(out, "r1")
        ts = [seconds(p) for p in msg["points"]]
        worst = 0.0
        for s in samples:
            i = bisect.bisect_right(ts, s["t"])
            if i >= len(ts):
                q = msg["points"][-1]["positions"]
            else:
                a, b = msg["points"][i - 1], msg["points"][i]
                f = (s["t"] - ts[i - 1]) / (ts[i] - ts[i - 1])
                q = [x + f * (y - x) for x, y in zip(a["positions"], b["positions"])]
            worst = max(worst, max(abs(x - y) for x, y in zip(q, s["q"][0])))
        self.assertEqual(len(samples), 3338)
        self.assertLess(worst, 1e-6)  # time_from_start is rounded to the nanosecond

    def test_v2_bad_input_is_one_clear_error(self):
        good = load(PLAN2)
        doc = copy.deepcopy(good)
        doc["robots"][0]["trajectory"][4]["q"][0] += 0.1  # the stop at the grasp now jumps
        self.assertIn("robots[0].trajectory[4]: the robot jumps by 0.1", self.bad(doc))
        doc = copy.deepcopy(good)
        doc["robots"][0]["trajectory"][2]["q"] = "up"
        self.assertIn("robots[0].trajectory[2].q: 'up' is not of type 'array'", self.bad(doc))
        doc = copy.deepcopy(good)
        doc["robots"][0]["trajectory"][2]["q"].pop()
        self.assertIn("robots[0].trajectory[2].q: 9 values for 10 joints", self.bad(doc))
        self.assertIn("--every is for hcsp-plan/1's samples", self.bad(good, "--every", "10"))

    # ---- hcsp-plan/1: the samples ---------------------------------------------------------

    def test_v1_every_sample_becomes_a_point_with_the_plans_positions_and_times(self):
        plan = load(PLAN)
        out = self.export(PLAN)
        for r, robot in enumerate(plan["robots"]):
            msg = self.message(out, robot["name"])
            self.assertEqual(msg["joint_names"], robot["joints"])
            self.assertEqual(len(msg["points"]), len(plan["samples"]))
            for point, sample in zip(msg["points"], plan["samples"]):
                self.assertEqual(point["positions"], sample["q"][r])
                self.assertAlmostEqual(seconds(point), sample["t"], places=8)
                self.assertLess(point["time_from_start"]["nanosec"], 1_000_000_000)
            # Velocities carry each point to the next.
            dt = plan["dt"]
            for a, b in zip(msg["points"], msg["points"][1:]):
                for x, y, v in zip(a["positions"], b["positions"], a["velocities"]):
                    self.assertAlmostEqual(x + v * dt, y, places=9)
            self.assertEqual(msg["points"][-1]["velocities"], [0.0] * len(robot["joints"]))
            # Within the robot's velocity limits (a small tolerance for rounding).
            for point in msg["points"]:
                for v, limit in zip(point["velocities"], robot["velocity_limits"]):
                    self.assertLessEqual(abs(v), limit * (1 + 1e-6) + 1e-9)

    def test_v1_every_kth_sample_and_always_the_last(self):
        plan = load(PLAN)
        out = self.export(PLAN, "--every", "100")
        msg = self.message(out, plan["robots"][0]["name"])
        n = len(plan["samples"])
        expected = len(range(0, n, 100)) + (0 if (n - 1) % 100 == 0 else 1)
        self.assertEqual(len(msg["points"]), expected)
        self.assertAlmostEqual(seconds(msg["points"][-1]), plan["samples"][-1]["t"], places=8)

    def test_a_file_that_is_not_a_plan_is_refused(self):
        err = self.bad({"format": "something else"})
        self.assertIn("not an hcsp-plan/2 or /1 file", err)
        self.assertIn("not a well-formed hcsp-plan/1 file (KeyError: 'samples')",
                      self.bad({"format": "hcsp-plan/1"}))


if __name__ == "__main__":
    result = unittest.main(exit=False).result
    failed = len(result.failures) + len(result.errors)
    passed = max(0, result.testsRun - failed - len(result.skipped))
    print(f"test_joint_trajectory: {passed} passed, {failed} failed, {len(result.skipped)} skipped")
    sys.exit(0 if result.wasSuccessful() and passed > 0 else 1)
