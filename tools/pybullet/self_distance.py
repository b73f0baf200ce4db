"""Self-collision distances as PyBullet measures them, to compare with geom's
(`cargo run -p kin --example self_distance`, which prints parry's for the same
links). Written to find why PyBullet saw r1's arm touch itself on Fig. 1 seeds
17 and 20 while our validator did not (docs/pybullet-crosscheck.md).

    self_distance.py PLAN.json ROBOT LINK_A LINK_B T0 T1
        every sample in [T0, T1]: the two links' distance with the URDF loaded
        as replay.py loads it (PyBullet's default flags) and with
        URDF_USE_IMPLICIT_CYLINDER (Bullet's exact cylinders), and the
        robot's q (pass it to the kin example);

    self_distance.py --random N --geom PATH/TO/self_distance [--urdf URDF]
        N random configurations (base anywhere in +-7 m, arm inside its
        limits): every self-collision pair the geom example checks, PyBullet
        (default flags) against geom; counts the configurations where PyBullet
        finds a self-collision geom does not, and the range of PyBullet's
        distance minus geom's over the pairs within 5 mm.

Distances are in mm, negative when the links interpenetrate.
"""

import argparse
import collections
import os
import random
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plan as plan_mod  # noqa: E402
import world  # noqa: E402

p = world.p
HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_URDF = os.path.join(HERE, "..", "..", "fixtures", "robots", "mobile_panda.urdf")
BASE_JOINTS = ["base_x", "base_y", "base_yaw"]


def link_distance(client, body, a, b, reach=0.02):
    """The smallest signed distance (m) between two links of one body, None beyond reach."""
    cp = p.getClosestPoints(body, body, reach, a, b, physicsClientId=client)
    return min((x[8] for x in cp), default=None)


def fmt(d):
    return "   n/a   " if d is None else f"{d * 1e3:+.4f}"


def along_plan(args):
    plan = plan_mod.load(args.plan)
    client = world.connect()
    w = world.World(plan, client)
    names = [r.name for r in plan.robots]
    if args.robot not in names:
        sys.exit(f"no robot {args.robot!r} in {args.plan} (robots: {names})")
    r = names.index(args.robot)
    robot = w.robots[r]
    with world.quiet_stdout():
        exact = p.loadURDF(plan.robots[r].urdf, useFixedBase=True,
                           flags=p.URDF_USE_SELF_COLLISION | p.URDF_USE_IMPLICIT_CYLINDER,
                           physicsClientId=client)
    index = {v: k for k, v in robot.link_names.items()}
    for link in (args.link_a, args.link_b):
        if link not in index:
            sys.exit(f"no link {link!r} in {plan.robots[r].urdf}")
    a, b = index[args.link_a], index[args.link_b]
    first = max(0, round(args.t0 * 240))
    last = min(len(plan.q) - 1, round(args.t1 * 240))
    print(f"{args.robot} {args.link_a} / {args.link_b}, mm: "
          "PyBullet as replay.py loads the URDF | with implicit cylinders")
    for k in range(first, last + 1):
        w.show(k)
        q = plan.q[k][r]
        p.resetJointStatesMultiDof(exact, robot.joints, [[v] for v in q], physicsClientId=client)
        print(f"t = {k / 240:.4f} s (sample {k}): {fmt(link_distance(client, robot.body, a, b))}"
              f" | {fmt(link_distance(client, exact, a, b))}   q = "
              + " ".join(repr(v) for v in q))


def random_configs(args):
    client = world.connect()
    with world.quiet_stdout():
        body = p.loadURDF(args.urdf, useFixedBase=True, physicsClientId=client)
    names = {-1: p.getBodyInfo(body, physicsClientId=client)[0].decode()}
    joint_index, limits, arm = {}, {}, []
    for j in range(p.getNumJoints(body, physicsClientId=client)):
        info = p.getJointInfo(body, j, physicsClientId=client)
        names[j] = info[12].decode()
        jname = info[1].decode()
        joint_index[jname] = j
        limits[jname] = (info[8], info[9])
        if info[2] == p.JOINT_REVOLUTE and jname not in BASE_JOINTS:
            arm.append(jname)
    joints = BASE_JOINTS + arm
    with_geometry = [l for l in names if p.getCollisionShapeData(body, l, physicsClientId=client)]
    rng = random.Random(args.seed)
    configs, bullet = [], collections.defaultdict(dict)
    for k in range(args.random):
        q = [rng.uniform(-7, 7), rng.uniform(-7, 7), rng.uniform(-3.14, 3.14)]
        q += [rng.uniform(*limits[j]) for j in arm]
        configs.append(q)
        for j, v in zip(joints, q):
            p.resetJointState(body, joint_index[j], v, physicsClientId=client)
        for i, a in enumerate(with_geometry):
            for b in with_geometry[i + 1:]:
                d = link_distance(client, body, a, b, reach=0.01)
                if d is not None:
                    bullet[k][(names[a], names[b])] = d * 1e3
    text = "\n".join(" ".join(repr(v) for v in q) for q in configs)
    out = subprocess.run([args.geom, "--all"], input=text, capture_output=True, text=True,
                         check=True).stdout
    allowed, geom, verdict = set(), collections.defaultdict(dict), {}
    for line in out.splitlines():
        f = line.split()
        if f[0] == "allowed":
            allowed |= {(f[1], f[2]), (f[2], f[1])}
        elif f[1] == "verdict":
            verdict[int(f[0])] = f[2:]
        else:
            geom[int(f[0])][(f[1], f[2])] = float(f[3])
    missed = extra = 0
    diffs = []
    for k in range(args.random):
        touching = {pair: d for pair, d in bullet[k].items() if pair not in allowed and d < 0}
        if touching and verdict[k] == ["none"]:
            missed += 1
            print(f"missed: configuration {k}: PyBullet {touching}, geom {geom[k]}")
        if not touching and verdict[k] != ["none"]:
            extra += 1
        for pair, d in bullet[k].items():
            if pair not in allowed and abs(d) <= 5 and pair in geom[k]:
                diffs.append((d - geom[k][pair], pair, k))
    diffs.sort()
    print(f"{args.random} configurations: PyBullet finds a self-collision geom does not: {missed};"
          f" geom finds one PyBullet does not: {extra}")
    if diffs:
        lo, hi = diffs[0], diffs[-1]
        print(f"{len(diffs)} pairs within 5 mm in PyBullet: PyBullet minus geom from "
              f"{lo[0]:+.4f} mm ({lo[1][0]}/{lo[1][1]}, configuration {lo[2]}) to "
              f"{hi[0]:+.4f} mm ({hi[1][0]}/{hi[1][1]}, configuration {hi[2]})")
    return 1 if missed else 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("plan", nargs="?")
    ap.add_argument("robot", nargs="?")
    ap.add_argument("link_a", nargs="?")
    ap.add_argument("link_b", nargs="?")
    ap.add_argument("t0", nargs="?", type=float)
    ap.add_argument("t1", nargs="?", type=float)
    ap.add_argument("--random", type=int, metavar="N")
    ap.add_argument("--geom", metavar="EXE", help="the kin example self_distance, built")
    ap.add_argument("--urdf", default=DEFAULT_URDF)
    ap.add_argument("--seed", type=int, default=2)
    args = ap.parse_args(argv)
    if args.random:
        if not args.geom:
            ap.error("--random needs --geom")
        return random_configs(args)
    if args.t1 is None:
        ap.error("give PLAN.json ROBOT LINK_A LINK_B T0 T1, or --random N --geom EXE")
    along_plan(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
