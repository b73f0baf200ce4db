"""Tests of replay.py: a good plan passes PyBullet's check, and deliberately
broken copies of it fail, naming the bodies.

    python3 tools/pybullet/test_replay.py        (plain unittest, no pytest)

The good plan is testdata/single.json (hcsp-plan/1), written by an earlier
``refine solve fixtures/single.ron --json tools/pybullet/testdata/single.json``
(one robot carries a box from table a to table b). Two-robot cases add a
second robot standing still in a free corner of the room. testdata/single-v2.json and
single-v2-samples.json are hcsp-plan/2 plans of the same problem, without and with samples
(README.md says how they were made). fig1-seed14-v2.json is a Fig. 1 plan whose grasp instant
the samples around it misread.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
REPLAY = os.path.join(HERE, "replay.py")
GOOD = os.path.join(HERE, "testdata", "single.json")
V2 = os.path.join(HERE, "testdata", "single-v2.json")
V2_SAMPLES = os.path.join(HERE, "testdata", "single-v2-samples.json")
FIG1_SEED14 = os.path.join(HERE, "testdata", "fig1-seed14-v2.json")

sys.path.insert(0, HERE)

import world as worldmod  # noqa: E402  (first: it imports pybullet quietly)
import plan as planfile  # noqa: E402

p = worldmod.p

# A configuration of the mobile Panda whose hand is folded into its own base
# (found with PyBullet's own contact query; 0.1 m deep).
FOLDED_ARM = {"panda_joint2": 1.2, "panda_joint4": -3.0, "panda_joint6": 3.7}


def load_good(path=GOOD):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def joint(doc, name, robot=0):
    return doc["robots"][robot]["joints"].index(name)


def hold_interval(doc, robot=0):
    ks = [k for k, s in enumerate(doc["samples"]) if s["held"][robot] is not None]
    return ks[0], ks[-1]


def add_parked_robot(doc, x, y, yaw=0.0):
    """A second robot, a copy of the first, standing still at (x, y, yaw) in
    its first sample's arm configuration for the whole plan."""
    r2 = dict(doc["robots"][0], name="r2")
    doc["robots"].append(r2)
    q = list(doc["samples"][0]["q"][0])
    q[0:3] = [x, y, yaw]
    for s in doc["samples"]:
        s["q"].append(list(q))
        s["held"].append(None)
    return doc


class Files(unittest.TestCase):
    """Temporary plan files and replay.py runs."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, doc, name="plan.json"):
        """Writes doc beside a temporary folder, with its URDF paths made
        relative to it (the format's rule)."""
        path = os.path.join(self.tmp.name, name)
        for r in (r for r in doc["robots"] if "urdf" in r):
            urdf = os.path.normpath(os.path.join(os.path.dirname(GOOD), r["urdf"]))
            if os.path.isfile(urdf):
                r["urdf"] = os.path.relpath(urdf, self.tmp.name).replace(os.sep, "/")
        with open(path, "w", encoding="utf-8") as f:
            json.dump(doc, f)
        return path

    def replay(self, path, *args):
        out = subprocess.run([sys.executable, REPLAY, path, "--quiet", *args],
                             capture_output=True, text=True, timeout=600)
        return out.returncode, out.stdout, out.stderr

    def assertViolation(self, out, kind, *names):
        lines = [l for l in out.splitlines() if l.startswith(kind + ":")]
        hits = [l for l in lines if all(n in l for n in names)]
        self.assertTrue(hits, f"no {kind} violation naming {names} in:\n{out}")
        return hits


class Replay(Files):
    # ---- the good plan -------------------------------------------------------------------

    def test_good_plan_passes(self):
        code, out, err = self.replay(GOOD, "--check")
        self.assertEqual(code, 0, out + err)
        self.assertIn("check: PASS", out)
        n = len(load_good()["samples"])
        self.assertIn(f"{n} samples", out)

    def test_gui_without_a_display_exits_non_zero(self):
        env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
        out = subprocess.run([sys.executable, REPLAY, GOOD, "--quiet", "--gui"],
                             capture_output=True, text=True, timeout=600, env=env)
        self.assertNotEqual(out.returncode, 0, out.stdout + out.stderr)

    def test_good_plan_with_a_parked_second_robot_passes(self):
        doc = add_parked_robot(load_good(), 2.2, -2.2)
        code, out, err = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 0, out + err)

    # ---- broken plans --------------------------------------------------------------------

    def test_robot_shifted_into_a_table(self):
        doc = load_good()
        # During the first second the base stands at (-1.5, -0.35): its 0.6 m
        # box overlaps table_a (y -0.2 .. 0.2) by 0.15 m.
        for s in doc["samples"][:240]:
            s["q"][0][0], s["q"][0][1] = -1.5, -0.35
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        hit = self.assertViolation(out, "collision", "robot r1 link base_link", "fixed table_a")
        self.assertIn("t = 0.0000 .. 0.9958 s (240 samples)", hit[0])

    def test_two_robots_overlapping(self):
        # r2 parked 0.4 m from r1's start: their 0.6 m bases overlap by 0.2 m.
        doc = add_parked_robot(load_good(), 0.4, -1.5)
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        self.assertViolation(out, "collision", "robot r1 link base_link", "robot r2 link base_link")

    def test_held_object_sliding_in_the_gripper(self):
        doc = load_good()
        first, last = hold_interval(doc)
        start = first + 200
        # From 200 samples after the grasp the box slides 0.1 mm per sample
        # along the world x axis while still "held".
        for k in range(start, last + 1):
            doc["samples"][k]["objects"][0]["xyz"][0] += 1e-4 * (k - start)
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        hit = self.assertViolation(out, "hold", "object box", "robot r1")
        # 1 mm is crossed after 10 samples of sliding.
        t_first = float(hit[0].split("t = ")[1].split()[0])
        self.assertAlmostEqual(t_first, doc["samples"][start + 11]["t"], delta=2 / 240)

    def test_joint_jump(self):
        doc = load_good()
        k = len(doc["samples"]) // 2
        doc["samples"][k]["q"][0][joint(doc, "panda_joint4")] += 0.5
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        hit = self.assertViolation(out, "velocity", "robot r1 joint panda_joint4")
        self.assertIn("2 samples", hit[0])  # up at k, back down at k + 1
        self.assertIn("limit 2.1750", hit[0])

    def test_self_collision(self):
        doc = load_good()
        for s in doc["samples"][:10]:
            for name, v in FOLDED_ARM.items():
                s["q"][0][joint(doc, name)] = v
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        self.assertViolation(out, "collision", "robot r1 link base_link", "robot r1 link panda_hand")

    def test_object_sunk_into_its_table(self):
        # The resting box 3 mm into table_a (more than the 2 mm allowed) is a
        # collision; 1.5 mm is not (but the grasp then misses it by 1.5 mm).
        for depth, collides in ((0.003, True), (0.0015, False)):
            doc = load_good()
            first, _ = hold_interval(doc)
            for s in doc["samples"][:first]:
                s["objects"][0]["xyz"][2] -= depth
            code, out, _ = self.replay(self.write(doc, f"sunk{depth}.json"), "--check")
            self.assertEqual(code, 1, out)
            self.assertViolation(out, "hold", "object box at its grasp by robot r1")
            lines = [l for l in out.splitlines()
                     if l.startswith("collision:") and "table_a" in l and "object box" in l]
            self.assertEqual(bool(lines), collides, out)

    def test_a_held_object_is_part_of_its_robot(self):
        # A fixed ball 1 mm into the held box's bottom, halfway through the transfer: within
        # the 2 mm objects at rest may interpenetrate, but a held object gets the robot
        # links' tolerance (issue 15).
        doc = load_good()
        first, last = hold_interval(doc)
        k = (first + last) // 2
        pose = doc["samples"][k]["objects"][0]
        hz = doc["movable"][0]["shape"]["box"]["half_extents"][2]
        x, y, z, w = pose["quat_xyzw"]
        # The box's local -z axis in the world (the third column of its rotation, negated).
        down = (-(2 * (x * z + w * y)), -(2 * (y * z - w * x)), -(1 - 2 * (x * x + y * y)))
        radius = 0.01
        centre = [c + d * (hz + radius - 0.001) for c, d in zip(pose["xyz"], down)]
        doc["fixed"].append({"name": "ball", "shape": {"sphere": {"radius": radius}},
                             "pose": {"xyz": centre, "quat_xyzw": [0.0, 0.0, 0.0, 1.0]}})
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        hit = self.assertViolation(out, "collision", "fixed ball", "object box")
        self.assertIn("allowed 0.00 mm", hit[0])
        t_first = float(hit[0].split("t = ")[1].split()[0])
        self.assertLessEqual(t_first, doc["samples"][k]["t"] + 1e-9)

    def test_held_objects_get_the_link_tolerance_but_at_their_grasp_instant(self):
        import check

        class World:
            # body id -> (kind, index): object 0 (body 1), a fixed table (2), object 1 (3)
            kind = {1: ("movable", 0), 2: ("fixed", 0), 3: ("movable", 1)}
            robots = []

        o = check.Options(link_tolerance=0.0, object_tolerance=0.002)
        at_rest = check.Rule(near={}, held=set(), grasped_now=set())
        held = check.Rule(near={}, held={0}, grasped_now=set())
        grasping = check.Rule(near={}, held={0}, grasped_now={0})
        depth = check._allowed_depth
        self.assertEqual(depth(World, o, 1, -1, 2, -1, at_rest), 0.002)
        self.assertEqual(depth(World, o, 1, -1, 3, -1, at_rest), 0.002)
        self.assertEqual(depth(World, o, 1, -1, 2, -1, held), 0.0)
        self.assertEqual(depth(World, o, 2, -1, 1, -1, held), 0.0)
        self.assertEqual(depth(World, o, 3, -1, 1, -1, held), 0.0)
        # At the grasp instant itself it may still rest on a fixed object, not on another object.
        self.assertEqual(depth(World, o, 1, -1, 2, -1, grasping), 0.002)
        self.assertEqual(depth(World, o, 1, -1, 3, -1, grasping), 0.0)

    def test_object_teleporting_while_at_rest(self):
        doc = load_good()
        for s in doc["samples"][100:]:
            if s["held"][0] is not None:
                break
            s["objects"][0]["xyz"][1] += 0.05
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        self.assertViolation(out, "rest", "object box")

    def test_held_field_disagreeing_with_the_actions(self):
        doc = load_good()
        first, _ = hold_interval(doc)
        doc["samples"][first - 5]["held"][0] = "box"
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        self.assertViolation(out, "held", "robot r1")

    # ---- bad input -----------------------------------------------------------------------

    def test_bad_input_is_a_clear_error(self):
        cases = [
            (lambda d: d.update(format="hcsp-plan/3"), "this tool reads 'hcsp-plan/1' and 'hcsp-plan/2'"),
            (lambda d: d["robots"][0].update(urdf="nowhere.urdf"), "URDF 'nowhere.urdf' not found"),
            (lambda d: d["samples"][3]["q"][0].pop(), "samples[3].q[0]: expected a list of 10"),
            (lambda d: d["samples"][3].update(t=0.0), "samples[3].t = 0.0 does not increase"),
            (lambda d: d["movable"][0].update(shape={"cone": {}}), "unknown shape 'cone'"),
            (lambda d: d["robots"][0]["joints"].__setitem__(3, "elbow"),
             "joints ['elbow'] are not in"),
        ]
        for i, (breakit, message) in enumerate(cases):
            doc = load_good()
            breakit(doc)
            code, out, err = self.replay(self.write(doc, f"bad{i}.json"), "--check")
            self.assertEqual(code, 2, out + err)
            self.assertIn(message, err)
            self.assertNotIn("Traceback", err)
        code, _, err = self.replay(os.path.join(self.tmp.name, "missing.json"))
        self.assertEqual(code, 2)
        self.assertIn("cannot read", err)

    # ---- rendering -----------------------------------------------------------------------

    def test_frames_and_contact_sheet(self):
        out_dir = os.path.join(self.tmp.name, "frames")
        code, out, err = self.replay(GOOD, "--frames", out_dir, "--every", "1200")
        self.assertEqual(code, 0, out + err)
        n = len(load_good()["samples"])
        frames = sorted(f for f in os.listdir(out_dir) if f.startswith("frame_"))
        # every 1200 samples from 0, plus the last sample
        self.assertEqual(len(frames), math.ceil(n / 1200) + (1 if (n - 1) % 1200 else 0))
        sheet = os.path.join(out_dir, "contact_sheet.png")
        with open(sheet, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        from PIL import Image

        with Image.open(sheet) as img:
            # not a blank picture: the scene has many colours
            self.assertGreater(len(img.convert("RGB").getcolors(1 << 20) or []), 50)


class PlanV2(Files):
    """hcsp-plan/2: densified from its knots when it has no samples, and its grasps
    compared with its samples when it has them."""

    def test_both_v2_plans_pass(self):
        for path, made in ((V2, "densified from the knots"), (V2_SAMPLES, None)):
            out = subprocess.run([sys.executable, REPLAY, path, "--check"],
                                 capture_output=True, text=True, timeout=600)
            self.assertEqual(out.returncode, 0, out.stdout + out.stderr)
            self.assertIn("check: PASS: 3338 samples", out.stdout)
            if made:
                self.assertIn(made, out.stderr)
            else:
                self.assertIn("grasps against the samples: 1 compared", out.stdout)

    def test_densified_samples_are_the_exported_ones(self):
        """The knots, densified here with PyBullet's kinematics, give refine's own samples:
        the same times, joint values and held objects, and object poses within 1 um and
        1 urad (refine's kinematics against PyBullet's, which works in float32: measured
        0.08 um, 0.3 urad)."""
        sparse, full = planfile.load(V2), planfile.load(V2_SAMPLES)
        self.assertFalse(sparse.has_samples)
        self.assertIsNone(sparse.objects)
        client = worldmod.connect()
        try:
            worldmod.World(sparse, client)
        finally:
            p.disconnect(client)
        self.assertEqual(sparse.times, full.times)
        self.assertEqual(sparse.held, full.held)
        self.assertEqual(sum(h is not None for row in sparse.held for h in row), 1724)
        dq = max(abs(a - b) for ka, kb in zip(sparse.q, full.q) for ra, rb in zip(ka, kb)
                 for a, b in zip(ra, rb))
        self.assertLessEqual(dq, 1e-12)
        dp = da = 0.0
        for ka, kb in zip(sparse.objects, full.objects):
            for (pa, qa), (pb, qb) in zip(ka, kb):
                dp = max(dp, math.dist(pa, pb))
                # The rotation between them, from the vector part of qa* qb (acos of the
                # dot product would turn PyBullet's float32 rounding into 1e-3 rad).
                (_, qr) = p.multiplyTransforms((0, 0, 0), p.invertTransform((0, 0, 0), qa)[1],
                                               (0, 0, 0), qb)
                da = max(da, 2 * math.atan2(math.hypot(*qr[:3]), abs(qr[3])))
        self.assertLess(dp, 1e-6)
        self.assertLess(da, 1e-6)

    def test_joints_in_another_order_are_mapped_by_name(self):
        """Another planner may list the joints its own way: the same plan with its joints
        (and every q, velocity limit and transition configuration) reversed replays to the
        same object poses and passes."""
        doc = load_good(V2)
        robot = doc["robots"][0]
        for key in ("joints", "velocity_limits"):
            robot[key].reverse()
        for knot in robot["trajectory"]:
            knot["q"].reverse()
        for a in doc["actions"]:
            a["config"].reverse()
        path = self.write(doc, "reversed.json")
        plans = [planfile.load(V2), planfile.load(path)]
        for plan in plans:
            client = worldmod.connect()
            try:
                worldmod.World(plan, client)
            finally:
                p.disconnect(client)
        self.assertEqual(plans[1].robots[0].joints[0], "panda_joint7")
        worst = max(math.dist(a[0], b[0]) for ka, kb in zip(plans[0].objects, plans[1].objects)
                    for a, b in zip(ka, kb))
        self.assertLess(worst, 1e-9)
        code, out, err = self.replay(path, "--check")
        self.assertEqual(code, 0, out + err)

    def test_the_grasp_instant_is_read_from_the_knots(self):
        """The gripper at the grasp instant comes from the knots (exact), not from the samples
        around it: the transit's last knots moved 3 mm along base x put the gripper about
        3 mm off the object's rest pose at the instant (0.5 mm of the plan's own offset, the
        object held above its support, is vertical: sqrt(3^2 + 0.5^2) = 3.04 mm)."""
        doc = load_good(V2)
        end = doc["actions"][0]["end"]
        moved = 0
        for knot in doc["robots"][0]["trajectory"]:
            if abs(knot["t"] - end) < 1e-9:
                knot["q"][0] += 0.003
                moved += 1
        self.assertGreater(moved, 0)
        code, out, _ = self.replay(self.write(doc, "offgrasp.json"), "--check")
        self.assertEqual(code, 1, out)
        hit = self.assertViolation(out, "hold", "object box at its grasp")
        mm = float(hit[0].split("the gripper is ")[1].split(" mm")[0])
        self.assertGreater(mm, 2.95, hit[0])
        self.assertLess(mm, 3.1, hit[0])

    def test_a_plan_whose_samples_misread_the_grasp_instant_passes(self):
        """testdata/fig1-seed14-v2.json (refine solve fixtures/fig1.ron --seed 14 --json at
        040f0da): read from the samples around it, r2's grasp of m2 at t = 79.0856 s was
        1.03 mm off the rest pose (the straight lift's 5 mm waypoints bend the motion between
        the samples); from the knots it is 0.58 mm, 0.5 mm of it the support clearance."""
        code, out, err = self.replay(FIG1_SEED14, "--check")
        self.assertEqual(code, 0, out + err)
        line = next(l for l in out.splitlines() if l.startswith("grasps and releases:"))
        mm = float(line.split("by at most ")[1].split(" mm")[0])
        self.assertLess(mm, 0.7, line)

    def test_a_grasp_that_disagrees_with_the_samples_fails(self):
        doc = load_good(V2_SAMPLES)
        doc["actions"][0]["grasp"]["xyz"][2] += 0.005  # 5 mm off what the samples hold
        code, out, _ = self.replay(self.write(doc), "--check")
        self.assertEqual(code, 1, out)
        hit = self.assertViolation(out, "grasp", "actions[0].grasp", "object box")
        self.assertIn("differ by 5.00 mm", hit[0])

    def test_bad_v2_input_is_one_clear_error(self):
        def knot(d, k):
            return d["robots"][0]["trajectory"][k]

        cases = [
            (lambda d: d["actions"][0].pop("grasp"),
             "actions[0].grasp: missing; a transit needs its grasp"),
            (lambda d: d["actions"][0].update(grasp=5),
             "actions[0].grasp: 5 is not of type 'object'"),
            (lambda d: d["actions"][0]["grasp"].update(xyz=[0, 0, "up"]),
             "actions[0].grasp.xyz[2]: 'up' is not of type 'number'"),
            (lambda d: d["robots"][0].update(colour="red"),
             "robots[0]: Additional properties are not allowed ('colour' was unexpected)"),
            (lambda d: d["actions"][1].pop("end"), "actions[1]: 'end' is a required property"),
            (lambda d: knot(d, 3)["q"].pop(), "robots[0].trajectory[3].q: expected a list of 10"),
            (lambda d: knot(d, 3).update(t=1.0),
             "robots[0].trajectory[3].t = 1.0 is before the knot before it"),
            (lambda d: d["robots"][0].update(trajectory=[]), "robots[0].trajectory: no knots"),
            (lambda d: d.update(actions=d["actions"][::-1]),
             "actions[0]: r1's action 1 is a transfer"),
            (lambda d: d["movable"][0].pop("initial_pose"),
             "movable[0]: 'initial_pose' is a required property"),
            (lambda d: d["robots"][0].pop("urdf"), "robots[0]: missing field 'urdf'"),
            (lambda d: d["actions"][0]["grasp"].update(quat_xyzw=[0, 0, 0, 2]),
             "actions[0].grasp.quat_xyzw: not a unit quaternion"),
        ]
        for i, (breakit, message) in enumerate(cases):
            doc = load_good(V2)
            breakit(doc)
            path = self.write(doc, f"bad{i}.json")
            with self.assertRaises(planfile.PlanError) as caught:
                planfile.load(path)
            self.assertIn(message, str(caught.exception))
            self.assertTrue(str(caught.exception).startswith(path + ": "), caught.exception)
            code, out, err = self.replay(path, "--check")
            self.assertEqual(code, 2, out + err)
            # One message (PyBullet's own "build time" banner aside), never a traceback.
            self.assertEqual(len([l for l in err.splitlines() if "build time" not in l]), 1, err)
            self.assertIn(message, err)
        # In the samples too: the schema checks the first and last, plan.py every one.
        for k, message in ((0, "samples[0]: Additional properties are not allowed"),
                           (100, "samples[100]: unknown field 'extra'"),
                           (-1, "samples[3337]: Additional properties are not allowed")):
            doc = load_good(V2_SAMPLES)
            doc["samples"][k]["extra"] = 1
            code, out, err = self.replay(self.write(doc, f"bad_sample{k}.json"), "--check")
            self.assertEqual(code, 2, out + err)
            self.assertIn(message, err)


class Shapes(unittest.TestCase):
    """The JSON shape conventions map onto PyBullet's (cylinder and capsule
    along z, a capsule's half_height its cylinder part's)."""

    def test_distances_match_the_format(self):
        client = worldmod.connect()
        try:
            floor = p.createMultiBody(0, p.createCollisionShape(
                p.GEOM_BOX, halfExtents=[1, 1, 0.5], physicsClientId=client),
                basePosition=[0, 0, -0.5], physicsClientId=client)
            for kind, params, centre_z in [
                ("box", {"half_extents": [0.1, 0.2, 0.3]}, 0.3),
                ("sphere", {"radius": 0.25}, 0.25),
                ("cylinder", {"radius": 0.1, "half_height": 0.3}, 0.3),
                ("capsule", {"radius": 0.1, "half_height": 0.3}, 0.4),
            ]:
                shape = worldmod._collision_shape(client, kind, params)
                b = p.createMultiBody(1, shape, basePosition=[0, 0, centre_z + 0.05],
                                      physicsClientId=client)
                d = min(q[8] for q in p.getClosestPoints(b, floor, 1.0, physicsClientId=client))
                self.assertAlmostEqual(d, 0.05, delta=1e-5, msg=kind)
                p.removeBody(b, physicsClientId=client)
        finally:
            p.disconnect(client)

    def test_the_rerun_viewers_kinematics_is_pybullets(self):
        """tools/rerun/urdf_fk.py (the viewer's pure-Python FK) puts every link where
        PyBullet does, at 200 random configurations (measured: 0.15 um, 0.6 urad)."""
        import random

        sys.path.insert(0, os.path.join(HERE, "..", "rerun"))
        import urdf_fk

        urdf = planfile.load(GOOD).robots[0].urdf
        model = urdf_fk.Robot(urdf)
        client = worldmod.connect()
        try:
            with worldmod.quiet_stdout():
                body = p.loadURDF(urdf, useFixedBase=True, physicsClientId=client)
            links, moving = {}, []
            for j in range(p.getNumJoints(body, physicsClientId=client)):
                info = p.getJointInfo(body, j, physicsClientId=client)
                links[j] = info[12].decode()
                if info[2] in (p.JOINT_REVOLUTE, p.JOINT_PRISMATIC):
                    moving.append((j, info[1].decode()))
            rng = random.Random(1)
            dp = da = 0.0
            for _ in range(200):
                values = {name: rng.uniform(-2.5, 2.5) for _, name in moving}
                for j, name in moving:
                    p.resetJointState(body, j, values[name], physicsClientId=client)
                poses = model.poses(values)
                for j, name in links.items():
                    s = p.getLinkState(body, j, computeForwardKinematics=True,
                                       physicsClientId=client)
                    pos, orn = urdf_fk.pose(poses[name])
                    dp = max(dp, math.dist(pos, s[4]))
                    rel = p.multiplyTransforms((0, 0, 0), p.invertTransform((0, 0, 0), orn)[1],
                                               (0, 0, 0), s[5])[1]
                    da = max(da, 2 * math.atan2(math.hypot(*rel[:3]), abs(rel[3])))
        finally:
            p.disconnect(client)
        self.assertEqual(len(links), 16)
        self.assertLess(dp, 1e-6)
        self.assertLess(da, 1e-5)

    def test_plan_loader_resolves_urdf_relative_to_the_file(self):
        plan = planfile.load(GOOD)
        self.assertTrue(os.path.isabs(plan.robots[0].urdf))
        self.assertTrue(plan.robots[0].urdf.endswith("fixtures/robots/mobile_panda.urdf"))


if __name__ == "__main__":
    result = unittest.main(exit=False).result
    failed = len(result.failures) + len(result.errors)
    passed = result.testsRun - failed - len(result.skipped)
    # The plain closing line CI reads as a test count.
    print(f"test_replay: {passed} passed, {failed} failed, {len(result.skipped)} skipped")
    sys.exit(0 if result.wasSuccessful() and result.testsRun > 0 else 1)
