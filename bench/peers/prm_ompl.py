#!/usr/bin/env python3
"""OMPL's PRM and RRT-Connect on the arm problems of crates/prm/benches/prm.rs, for a ratio.

The problems (base pose, start and goal arm configurations, joint limits, edge resolution) come
from `cargo run -p prm --release --example peer_problems` (the very configurations the Rust bench
solves). The robot is fixtures/robots/mobile_panda.urdf (the file kin reads) in PyBullet, with the
fixed boxes of fixtures/fig1.ron (the movable boxes stand on the tables in the left room, far from
both problems, and are left out). A state is valid if PyBullet reports no penetrating contact of
the robot with the scene or with itself, self-collision filtered by kin's allowed-pair rule (the
same rule as kin_collision_peers.bench_self_collision: rigid groups, groups joined by one joint,
pairs touching in all of 256 random arm configurations).

OMPL checks motions at `resolution` (0.05 rad) in its own L2 metric: its setting is a fraction of
the space's maximum extent, so it gets resolution / max_extent; our prm checks 0.05 rad per joint
(L-infinity), i.e. OMPL checks at least as densely.

Usage (from the repository root, with a venv holding bench/peers/requirements-prm.txt):
    cargo run -q -p prm --release --example peer_problems > target/prm-problems.json
    target/prm-peers-venv/bin/python bench/peers/prm_ompl.py target/prm-problems.json --seeds 50
Prints a JSON object on stdout (per problem and planner: median and p90 solve time, solved
fraction, validity checks per solve, µs per check); progress goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from kin_collision_peers import ARM_JOINTS, BASE_JOINTS, parse_fixed_boxes  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


class World:
    """The robot at a fixed base with the scene, self-collision filtered as kin does."""

    def __init__(self, urdf: Path, boxes, base, lo, hi, seed: int = 0):
        import pybullet as p

        self.p = p
        self.cid = p.connect(p.DIRECT)
        self.robot = p.loadURDF(
            str(urdf), useFixedBase=True, flags=p.URDF_USE_SELF_COLLISION | p.URDF_USE_IMPLICIT_CYLINDER
        )
        shape = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_BOX] * len(boxes),
            halfExtents=[b[1] for b in boxes],
            collisionFramePositions=[b[2] for b in boxes],
            collisionFrameOrientations=[b[3] for b in boxes],
        )
        self.scene = p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape)
        nj = p.getNumJoints(self.robot)
        infos = [p.getJointInfo(self.robot, i) for i in range(nj)]
        names = {info[1].decode(): i for i, info in enumerate(infos)}
        self.base_idx = [names[n] for n in BASE_JOINTS]
        self.arm_idx = [names[n] for n in ARM_JOINTS]
        has_geom = [bool(p.getCollisionShapeData(self.robot, i)) for i in range(nj)]
        group, group_parent = {-1: -1}, {-1: None}
        for i, info in enumerate(infos):
            if info[2] == p.JOINT_FIXED:
                group[i] = group[info[16]]
            else:
                group[i] = i
                group_parent[i] = group[info[16]]
        links = [i for i in range(nj) if has_geom[i]]
        allowed = set()
        for a in links:
            for b in links:
                if a < b:
                    ga, gb = group[a], group[b]
                    if ga == gb or group_parent.get(ga) == gb or group_parent.get(gb) == ga:
                        allowed.add((a, b))
        # The scene is far from the origin, so these draws touch nothing but the robot itself.
        self.set_base([0.0, 0.0, 0.0])
        rng = np.random.default_rng(seed)
        touching = None
        for _ in range(256):
            self.set_arm(lo + (hi - lo) * rng.random(7))
            p.performCollisionDetection()
            pairs = {
                (min(c[3], c[4]), max(c[3], c[4]))
                for c in p.getContactPoints(self.robot, self.robot)
                if c[8] < 0.0
            }
            touching = pairs if touching is None else touching & pairs
        allowed |= touching or set()
        for a, b in allowed:
            p.setCollisionFilterPair(self.robot, self.robot, a, b, 0)
        self.set_base(base)
        self.checks = 0

    def set_base(self, base) -> None:
        self.p.resetJointStatesMultiDof(self.robot, self.base_idx, [[v] for v in base])

    def set_arm(self, arm) -> None:
        self.p.resetJointStatesMultiDof(self.robot, self.arm_idx, [[float(v)] for v in arm])

    def free(self, arm) -> bool:
        self.checks += 1
        self.set_arm(arm)
        self.p.performCollisionDetection()
        return not any(c[8] < 0.0 for c in self.p.getContactPoints(bodyA=self.robot))


def straight_blocked(world: World, a, b, n: int = 200) -> bool:
    a, b = np.array(a), np.array(b)
    return any(not world.free(a + (k / n) * (b - a)) for k in range(n + 1))


def run_ompl(world: World, prob, planner_name: str, seeds: int, timeout: float):
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou

    ou.setLogLevel(ou.LogLevel.LOG_WARN)
    space = ob.RealVectorStateSpace(7)
    bounds = ob.RealVectorBounds(7)
    for i in range(7):
        bounds.setLow(i, prob["lower"][i])
        bounds.setHigh(i, prob["upper"][i])
    space.setBounds(bounds)
    ss = og.SimpleSetup(space)
    ss.setStateValidityChecker(lambda s: world.free([s[i] for i in range(7)]))
    si = ss.getSpaceInformation()
    si.setStateValidityCheckingResolution(prob["resolution"] / space.getMaximumExtent())
    start, goal = space.allocState(), space.allocState()
    for i in range(7):
        start[i] = prob["start"][i]
        goal[i] = prob["goal"][i]
    ss.setStartAndGoalStates(start, goal)
    planner = og.PRM(si) if planner_name == "PRM" else og.RRTConnect(si)
    ss.setPlanner(planner)
    ss.setup()
    times, checks, solved = [], [], 0
    for _ in range(seeds):
        # OMPL seeds its generator once per process (set in main); runs differ by its stream.
        ss.clear()
        world.checks = 0
        t0 = time.perf_counter()
        ok = ss.solve(timeout)
        dt = time.perf_counter() - t0
        exact = bool(ok) and ss.haveExactSolutionPath()
        solved += exact
        times.append(dt if exact else float("inf"))
        checks.append(world.checks)
    times.sort()
    finite = [t for t in times if t != float("inf")]
    return {
        "median_ms": 1e3 * times[len(times) // 2],
        "p90_ms": 1e3 * times[len(times) * 9 // 10],
        "solved": solved / seeds,
        "checks_per_solve": statistics.mean(checks),
        "us_per_check": 1e6 * sum(finite) / max(1, sum(c for c, t in zip(checks, times) if t != float("inf"))),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("problems", type=Path)
    ap.add_argument("--seeds", type=int, default=50)
    ap.add_argument("--timeout", type=float, default=10.0)
    args = ap.parse_args()
    import ompl
    from ompl import util as ou

    ou.RNG.setSeed(1)
    problems = json.loads(args.problems.read_text())
    boxes = parse_fixed_boxes(ROOT / "fixtures" / "fig1.ron")
    urdf = ROOT / "fixtures" / "robots" / "mobile_panda.urdf"
    out = {"ompl": getattr(ompl, "__version__", "?"), "seeds": args.seeds, "problems": {}}
    for prob in problems:
        lo, hi = np.array(prob["lower"]), np.array(prob["upper"])
        world = World(urdf, boxes, prob["base"], lo, hi)
        res = {
            "start_free": world.free(prob["start"]),
            "goal_free": world.free(prob["goal"]),
            "straight_blocked": straight_blocked(world, prob["start"], prob["goal"]),
        }
        for planner in ("PRM", "RRTConnect"):
            log(f"{prob['name']}: OMPL {planner}, {args.seeds} seeds")
            res[planner] = run_ompl(world, prob, planner, args.seeds, args.timeout)
        out["problems"][prob["name"]] = res
        world.p.disconnect(world.cid)
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
