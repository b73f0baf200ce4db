"""joint_trajectory.py against the plan it exports (tools/pybullet/testdata/single.json)."""

import json
import os
import subprocess
import sys
import tempfile
import unittest

import yaml

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "joint_trajectory.py")
PLAN = os.path.join(HERE, "..", "pybullet", "testdata", "single.json")


class JointTrajectoryTest(unittest.TestCase):
    def export(self, *args):
        out = tempfile.mkdtemp(prefix="joint-trajectory-")
        run = subprocess.run([sys.executable, SCRIPT, PLAN, "--out", out, *args],
                             capture_output=True, text=True, timeout=300)
        self.assertEqual(run.returncode, 0, run.stdout + run.stderr)
        return out

    def test_every_sample_becomes_a_point_with_the_plans_positions_and_times(self):
        with open(PLAN) as f:
            plan = json.load(f)
        out = self.export()
        for r, robot in enumerate(plan["robots"]):
            with open(os.path.join(out, robot["name"] + ".yaml")) as f:
                msg = yaml.safe_load(f)
            self.assertEqual(msg["joint_names"], robot["joints"])
            self.assertEqual(len(msg["points"]), len(plan["samples"]))
            for point, sample in zip(msg["points"], plan["samples"]):
                self.assertEqual(point["positions"], sample["q"][r])
                tfs = point["time_from_start"]
                self.assertAlmostEqual(tfs["sec"] + tfs["nanosec"] * 1e-9, sample["t"], places=8)
                self.assertLess(tfs["nanosec"], 1_000_000_000)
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

    def test_every_kth_sample_and_always_the_last(self):
        with open(PLAN) as f:
            plan = json.load(f)
        out = self.export("--every", "100")
        name = plan["robots"][0]["name"]
        with open(os.path.join(out, name + ".yaml")) as f:
            msg = yaml.safe_load(f)
        n = len(plan["samples"])
        expected = len(range(0, n, 100)) + (0 if (n - 1) % 100 == 0 else 1)
        self.assertEqual(len(msg["points"]), expected)
        last = msg["points"][-1]["time_from_start"]
        self.assertAlmostEqual(last["sec"] + last["nanosec"] * 1e-9, plan["samples"][-1]["t"],
                               places=8)

    def test_a_file_that_is_not_a_plan_is_refused(self):
        bad = os.path.join(tempfile.mkdtemp(), "bad.json")
        with open(bad, "w") as f:
            json.dump({"format": "something else"}, f)
        run = subprocess.run([sys.executable, SCRIPT, bad], capture_output=True, text=True)
        self.assertEqual(run.returncode, 2)
        self.assertIn("not an hcsp-plan/1 file", run.stderr)


if __name__ == "__main__":
    unittest.main()
