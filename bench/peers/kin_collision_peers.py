#!/usr/bin/env python3
"""Peer benchmarks for kin (FK, IK) and robot-vs-scene collision, on the same inputs as ours.

Loads a robot model (fixtures/robots/mobile_panda.urdf by default, --urdf and --tcp for another,
e.g. mobile_iiwa14.urdf with iiwa_tcp: the very file kin reads) in PyBullet (DIRECT mode) and in
ikpy, builds the Fig. 1 scene's fixed boxes from fixtures/fig1.ron, and measures what
crates/kin/benches/{fk,ik,robot_collision}.rs measure on our side:

* FK: set all 10 joints (base x, y, yaw + 7 arm joints; base uniform in [-3, 3]^3 and the arm
  uniform inside its limits, as in benches/fk.rs) and read the state of every link.
* IK: targets are tcp poses from FK of random in-limit arm configurations with the base at the
  origin (benches/ik.rs). Success means position error <= 1 mm and orientation error <= 0.5 deg
  (kin's IkOptions::default()) with every arm joint inside its limits, checked here by an
  independent FK with the base at the origin -- not by the peer's own residual.
  PyBullet: calculateInverseKinematics re-called from its own answer (clamped to the limits)
  until converged, restarted from a random in-limit seed up to 30 times (kin's budget). ikpy: its scipy solver on
  the chain from the arm's first link to the tcp, full pose, with restarts.
* Collision: as benches/robot_collision.rs, the base fixed 0.5 m in front of a table, facing
  it (here fig1.ron's table2), random in-limit arm configurations sorted into 256 scene-free
  and 256 colliding ones; robot vs the fixed boxes of fig1.ron (geom's `robot_vs_world`), each
  set timed two ways: performCollisionDetection + getContactPoints (the fastest PyBullet
  route) and getClosestPoints(distance=0). Self-collision of the free set in a second world,
  with kin's allowed-pair rule, by performCollisionDetection + getContactPoints.

The random inputs come from numpy's PCG64 with fixed seeds: the same distributions as our
benches (which use ChaCha8), not the same samples.

Prints one JSON object on stdout; progress goes to stderr.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

BASE_JOINTS = ["base_x", "base_y", "base_yaw"]
# The model's: set in main() from --tcp and the URDF (the moving joints on the way to the tcp
# after the base's, as kin finds them).
ARM_JOINTS: list[str] = []
TCP_LINK = "panda_tcp"
POS_TOL = 1e-3
ROT_TOL = math.radians(0.5)


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------- geometry helpers (numpy)


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    """URDF rpy: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def axis_angle(axis: np.ndarray, a: float) -> np.ndarray:
    x, y, z = axis / np.linalg.norm(axis)
    c, s = math.cos(a), math.sin(a)
    C = 1.0 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def quat_to_matrix(q) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat(R: np.ndarray):
    """xyzw, as PyBullet wants."""
    t = R[0, 0] + R[1, 1] + R[2, 2]
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s)
    i = int(np.argmax([R[0, 0], R[1, 1], R[2, 2]]))
    if i == 0:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        return (0.25 * s, (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s, (R[2, 1] - R[1, 2]) / s)
    if i == 1:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        return ((R[0, 1] + R[1, 0]) / s, 0.25 * s, (R[1, 2] + R[2, 1]) / s, (R[0, 2] - R[2, 0]) / s)
    s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
    return ((R[0, 2] + R[2, 0]) / s, (R[1, 2] + R[2, 1]) / s, 0.25 * s, (R[1, 0] - R[0, 1]) / s)


def rot_angle(Ra: np.ndarray, Rb: np.ndarray) -> float:
    """Angle of Ra^T Rb; atan2 of sine and cosine, because acos of the trace alone loses
    everything below ~1e-4 rad to rounding."""
    M = Ra.T @ Rb
    s = 0.5 * math.sqrt((M[2, 1] - M[1, 2]) ** 2 + (M[0, 2] - M[2, 0]) ** 2 + (M[1, 0] - M[0, 1]) ** 2)
    c = 0.5 * (M[0, 0] + M[1, 1] + M[2, 2] - 1.0)
    return math.atan2(s, c)


class UrdfChain:
    """Independent FK of the tcp from the URDF XML (joint origins read from the file itself,
    since PyBullet's getJointInfo reports them relative to the parent's inertial frame). It is
    the judge of every IK answer, for both peers."""

    def __init__(self, path: Path, tip: str):
        root = ET.parse(path).getroot()
        by_child = {j.find("child").get("link"): j for j in root.findall("joint")}
        chain = []
        self.child: dict[str, str] = {}
        self.parent: dict[str, str] = {}
        link = tip
        while link in by_child:
            j = by_child[link]
            o = j.find("origin")
            xyz = np.array([float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()])
            rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
            ax = j.find("axis")
            axis = np.array([float(v) for v in (ax.get("xyz") if ax is not None else "1 0 0").split()])
            lim = j.find("limit")
            lo = float(lim.get("lower")) if lim is not None and lim.get("lower") else 0.0
            hi = float(lim.get("upper")) if lim is not None and lim.get("upper") else 0.0
            chain.append((j.get("name"), j.get("type"), xyz, rpy_matrix(*rpy), axis, lo, hi))
            self.child[j.get("name")] = link
            link = j.find("parent").get("link")
            self.parent[j.get("name")] = link
        self.chain = list(reversed(chain))
        self.limits = {name: (lo, hi) for name, _, _, _, _, lo, hi in self.chain}

    def tcp(self, q: dict[str, float]):
        R = np.eye(3)
        p = np.zeros(3)
        for name, typ, xyz, Ro, axis, _, _ in self.chain:
            p = p + R @ xyz
            R = R @ Ro
            v = q.get(name, 0.0)
            if typ in ("revolute", "continuous"):
                R = R @ axis_angle(axis, v)
            elif typ == "prismatic":
                p = p + R @ (axis * v)
        return p, R


def parse_fixed_boxes(ron: Path):
    """The `Fixed(...)` items of a problem file, one per line (docs/problem-format.md)."""
    num = r"(-?[0-9.eE+-]+)"
    tri = rf"\(\s*{num}\s*,\s*{num}\s*,\s*{num}\s*\)"
    pat = re.compile(
        rf'Fixed\(\s*name:\s*"([^"]+)"\s*,\s*shape:\s*Box\(\s*half_extents:\s*{tri}\s*\)\s*,'
        rf"\s*pose:\s*\(\s*xyz:\s*{tri}\s*(?:,\s*(quat_xyzw|rpy):\s*\(([^)]*)\))?\s*\)"
    )
    boxes = []
    for line in ron.read_text().splitlines():
        s = line.split("//")[0]
        if "Fixed(" not in s:
            continue
        m = pat.search(s)
        if not m:
            raise SystemExit(f"{ron}: cannot read this Fixed item (only boxes are supported): {s.strip()}")
        half = [float(m.group(i)) for i in (2, 3, 4)]
        xyz = [float(m.group(i)) for i in (5, 6, 7)]
        quat = (0.0, 0.0, 0.0, 1.0)
        if m.group(8) == "quat_xyzw":
            quat = tuple(float(v) for v in m.group(9).split(","))
        elif m.group(8) == "rpy":
            quat = matrix_to_quat(rpy_matrix(*[float(v) for v in m.group(9).split(",")]))
        boxes.append((m.group(1), half, xyz, quat))
    if not boxes:
        raise SystemExit(f"{ron}: no Fixed items found")
    return boxes


# ---------------------------------------------------------------- PyBullet


class Pb:
    def __init__(self, urdf: Path):
        import pybullet as p

        self.p = p
        self.cid = p.connect(p.DIRECT)
        # Implicit cylinders: by default PyBullet replaces URDF cylinders by convex meshes.
        self.robot = p.loadURDF(str(urdf), useFixedBase=True, flags=p.URDF_USE_IMPLICIT_CYLINDER)
        self.joint = {}
        self.link = {}
        for i in range(p.getNumJoints(self.robot)):
            info = p.getJointInfo(self.robot, i)
            self.joint[info[1].decode()] = i
            self.link[info[12].decode()] = i
        self.q_idx = [self.joint[n] for n in BASE_JOINTS + ARM_JOINTS]
        self.arm_idx = [self.joint[n] for n in ARM_JOINTS]
        self.tcp = self.link[TCP_LINK]
        self.all_links = list(range(p.getNumJoints(self.robot)))
        # calculateInverseKinematics works on every movable DOF, in joint-index order.
        self.movable = [i for i in self.all_links if p.getJointInfo(self.robot, i)[2] != p.JOINT_FIXED]
        assert self.movable == self.q_idx, (self.movable, self.q_idx)

    def set_q(self, q10) -> None:
        self.p.resetJointStatesMultiDof(self.robot, self.q_idx, [[v] for v in q10])

    def tcp_pose(self):
        s = self.p.getLinkState(self.robot, self.tcp, computeForwardKinematics=1)
        return np.array(s[4]), quat_to_matrix(s[5])

    def add_scene(self, boxes) -> int:
        p = self.p
        shape = p.createCollisionShapeArray(
            shapeTypes=[p.GEOM_BOX] * len(boxes),
            halfExtents=[b[1] for b in boxes],
            collisionFramePositions=[b[2] for b in boxes],
            collisionFrameOrientations=[b[3] for b in boxes],
        )
        return p.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape)


def random_arm(rng, lo, hi):
    return lo + (hi - lo) * rng.random(7)


def bench_fk(pb: Pb, lo, hi, n: int, seed: int):
    rng = np.random.default_rng(seed)
    qs = [np.concatenate([rng.uniform(-3.0, 3.0, 3), random_arm(rng, lo, hi)]).tolist() for _ in range(n)]
    p, robot, idx, links = pb.p, pb.robot, pb.q_idx, pb.all_links
    t0 = time.perf_counter()
    for q in qs:
        p.resetJointStatesMultiDof(robot, idx, [[v] for v in q])
        p.getLinkStates(robot, links, computeForwardKinematics=1)
    dt = time.perf_counter() - t0
    return {"n": n, "links": len(links), "per_s": n / dt, "us": 1e6 * dt / n}


def ik_targets(chain: UrdfChain, lo, hi, n: int, seed: int):
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        arm = random_arm(rng, lo, hi)
        out.append(chain.tcp(dict(zip(ARM_JOINTS, arm))))
    return out


def judge(chain: UrdfChain, arm, lo, hi, target):
    if np.any(arm < lo - 1e-9) or np.any(arm > hi + 1e-9):
        return False, math.inf, math.inf
    pos, R = chain.tcp(dict(zip(ARM_JOINTS, arm)))
    pe = float(np.linalg.norm(pos - target[0]))
    re_ = rot_angle(R, target[1])
    return pe <= POS_TOL and re_ <= ROT_TOL, pe, re_


def bench_pybullet_ik(pb: Pb, chain: UrdfChain, lo, hi, targets, seed: int, restarts: int, calls: int, iters: int):
    p, robot = pb.p, pb.robot
    rng = np.random.default_rng(seed)
    # PyBullet's IK moves every DOF; heavy damping on the base joints keeps the base put (it
    # moves < 1 mm and is reset to the origin before each call anyway). Joint limits are imposed
    # by clamping each answer: passing lowerLimits/upperLimits switches PyBullet to its
    # null-space solver, which on this robot converged on no target at all (0 of 30).
    damping = [1e3] * 3 + [0.01] * 7
    ok = 0
    total_calls = 0
    attempts = 0
    t0 = time.perf_counter()
    for pos, R in targets:
        orn = matrix_to_quat(R)
        pos_l = pos.tolist()
        done = False
        for attempt in range(restarts + 1):
            attempts += 1
            arm = random_arm(rng, lo, hi)
            for _ in range(calls):
                pb.set_q([0.0, 0.0, 0.0] + arm.tolist())
                sol = p.calculateInverseKinematics(
                    robot,
                    pb.tcp,
                    pos_l,
                    orn,
                    jointDamping=damping,
                    maxNumIterations=iters,
                    residualThreshold=1e-5,
                )
                total_calls += 1
                arm = np.clip(np.array(sol[3:10]), lo, hi)
                good, _, _ = judge(chain, arm, lo, hi, (pos, R))
                if good:
                    done = True
                    break
            if done:
                break
        ok += done
    dt = time.perf_counter() - t0
    n = len(targets)
    return {
        "n": n,
        "solves_per_s": n / dt,
        "success": ok / n,
        "calls_per_solve": total_calls / n,
        "attempts_per_solve": attempts / n,
        "max_restarts": restarts,
        "calls_per_attempt": calls,
        "iterations_per_call": iters,
    }


def bench_ikpy(urdf: Path, chain: UrdfChain, lo, hi, targets, seed: int, restarts: int):
    import warnings

    from ikpy.chain import Chain

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        # The full link/joint path from the arm's first link to the tcp (ikpy would otherwise
        # follow the first child at the hand and end in a finger).
        path = [chain.parent[ARM_JOINTS[0]]]
        started = False
        for name, *_ in chain.chain:
            if name == ARM_JOINTS[0]:
                started = True
            if started:
                path += [name, chain.child[name]]
        ch = Chain.from_urdf_file(str(urdf), base_elements=path)
        # Only the seven arm joints are active.
        mask = [lk.name in ARM_JOINTS for lk in ch.links]
        ch = Chain.from_urdf_file(str(urdf), base_elements=path, active_links_mask=mask)
    names = [lk.name for lk in ch.links]
    arm_pos = [names.index(n) for n in ARM_JOINTS]
    # The arm's first link in the world with the base at the origin (the fixed joint that
    # mounts it on base_link, e.g. panda_mount).
    mount_joint = next(n for n, *_ in chain.chain if chain.child[n] == path[0])
    mount = {n: (xyz, R) for n, _, xyz, R, _, _, _ in chain.chain}[mount_joint]
    tip_name = names[-1]
    rng = np.random.default_rng(seed)
    ok = 0
    attempts = 0
    t0 = time.perf_counter()
    for pos, R in targets:
        local_p = mount[1].T @ (pos - mount[0])
        local_R = mount[1].T @ R
        done = False
        for _ in range(restarts + 1):
            attempts += 1
            init = np.zeros(len(ch.links))
            init[arm_pos] = random_arm(rng, lo, hi)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sol = ch.inverse_kinematics(
                    target_position=local_p,
                    target_orientation=local_R,
                    orientation_mode="all",
                    initial_position=init,
                )
            arm = np.asarray(sol)[arm_pos]
            good, _, _ = judge(chain, arm, lo, hi, (pos, R))
            if good:
                done = True
                break
        ok += done
    dt = time.perf_counter() - t0
    n = len(targets)
    return {
        "n": n,
        "tip": tip_name,
        "solves_per_s": n / dt,
        "success": ok / n,
        "attempts_per_solve": attempts / n,
        "max_restarts": restarts,
    }


def time_world(pb: Pb, scene: int, qs, checks: int, method: str):
    """µs per configuration over `checks` checks cycling through qs, and how many hit."""
    p, robot, idx = pb.p, pb.robot, pb.q_idx
    hits = 0
    n = len(qs)
    t0 = time.perf_counter()
    if method == "contact":
        for k in range(checks):
            p.resetJointStatesMultiDof(robot, idx, qs[k % n])
            p.performCollisionDetection()
            hits += any(c[8] < 0.0 for c in p.getContactPoints(bodyA=robot, bodyB=scene))
    else:
        for k in range(checks):
            p.resetJointStatesMultiDof(robot, idx, qs[k % n])
            hits += any(c[8] < 0.0 for c in p.getClosestPoints(bodyA=robot, bodyB=scene, distance=0.0))
    dt = time.perf_counter() - t0
    return 1e6 * dt / checks, hits / checks


def bench_collision(pb: Pb, scene: int, boxes, lo, hi, checks: int, seed: int):
    # Base 0.5 m from table2's edge, facing it (table2: 0.4 x 0.4 m centred at (-6.3, -0.7)),
    # as benches/robot_collision.rs puts its base 0.5 m in front of its table 1.
    table = next(b for b in boxes if b[0] == "table2")
    base = (table[2][0] + table[1][0] + 0.5, table[2][1], math.pi)
    rng_draws = np.random.default_rng(seed)
    free, colliding = [], []
    p, robot, idx = pb.p, pb.robot, pb.q_idx
    draws = hits = 0
    while len(free) < 256 or len(colliding) < 256:
        q = [[v] for v in list(base) + random_arm(rng_draws, lo, hi).tolist()]
        draws += 1
        p.resetJointStatesMultiDof(robot, idx, q)
        hit = any(c[8] < 0.0 for c in p.getClosestPoints(bodyA=robot, bodyB=scene, distance=0.0))
        hits += hit
        target = colliding if hit else free
        if len(target) < 256:
            target.append(q)
    out = {"boxes": len(boxes), "base": list(base), "configs_per_set": 256, "checks_per_figure": checks}
    for name, qs, expect in (("free", free, 0.0), ("colliding", colliding, 1.0)):
        contact_us, contact_hits = time_world(pb, scene, qs, checks, "contact")
        closest_us, closest_hits = time_world(pb, scene, qs, checks, "closest")
        out[name] = {
            "contact_us": contact_us,
            "closest_us": closest_us,
            # Both methods must give the verdict the set was sorted by.
            "methods_agree": contact_hits == expect and closest_hits == expect,
        }
    # The colliding share of uniform arm draws at that base.
    out["colliding_fraction"] = hits / draws
    return out, free


def bench_self_collision(urdf: Path, lo, hi, free, checks: int, seed: int):
    """Self-collision of the same robot in a second PyBullet world, with kin's allowed-pair rule
    (crates/kin/src/allowed.rs): pairs inside a rigid group (links joined by fixed joints) or
    of groups joined by one moving joint, and pairs that touch in all of 256 random arm
    configurations, are not checked."""
    import pybullet as p

    cid = p.connect(p.DIRECT)
    robot = p.loadURDF(
        str(urdf),
        useFixedBase=True,
        flags=p.URDF_USE_SELF_COLLISION | p.URDF_USE_IMPLICIT_CYLINDER,
        physicsClientId=cid,
    )
    nj = p.getNumJoints(robot, physicsClientId=cid)
    infos = [p.getJointInfo(robot, i, physicsClientId=cid) for i in range(nj)]
    names = {info[1].decode(): i for i, info in enumerate(infos)}
    idx = [names[n] for n in BASE_JOINTS + ARM_JOINTS]
    has_geom = [bool(p.getCollisionShapeData(robot, i, physicsClientId=cid)) for i in range(nj)]
    # Rigid groups over PyBullet links (link i = child of joint i; -1 is the root).
    group = {-1: -1}
    group_parent = {-1: None}
    for i, info in enumerate(infos):
        parent = info[16]
        if info[2] == p.JOINT_FIXED:
            group[i] = group[parent]
        else:
            group[i] = i
            group_parent[i] = group[parent]
    links = [i for i in range(nj) if has_geom[i]]
    allowed = set()
    for a in links:
        for b in links:
            if a < b:
                ga, gb = group[a], group[b]
                if ga == gb or group_parent.get(ga) == gb or group_parent.get(gb) == ga:
                    allowed.add((a, b))
    rng = np.random.default_rng(seed)
    touching = None
    for _ in range(256):
        q = [0.0, 0.0, 0.0] + random_arm(rng, lo, hi).tolist()
        p.resetJointStatesMultiDof(robot, idx, [[v] for v in q], physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)
        pairs = {
            (min(c[3], c[4]), max(c[3], c[4]))
            for c in p.getContactPoints(robot, robot, physicsClientId=cid)
            if c[8] < 0.0
        }
        touching = pairs if touching is None else touching & pairs
    allowed |= touching or set()
    for a, b in allowed:
        p.setCollisionFilterPair(robot, robot, a, b, 0, physicsClientId=cid)
    checked = len(links) * (len(links) - 1) // 2 - len(allowed)
    hits = 0
    n = len(free)
    t0 = time.perf_counter()
    for k in range(checks):
        # The free set's base is elsewhere; self-collision does not depend on it.
        p.resetJointStatesMultiDof(robot, idx, free[k % n], physicsClientId=cid)
        p.performCollisionDetection(physicsClientId=cid)
        hits += any(c[8] < 0.0 for c in p.getContactPoints(robot, robot, physicsClientId=cid))
    dt = time.perf_counter() - t0
    p.disconnect(physicsClientId=cid)
    return {
        "contact_us": 1e6 * dt / checks,
        "checked_pairs": checked,
        "allowed_pairs": len(allowed),
        "self_colliding_fraction": hits / checks,
    }


def sanity(pb: Pb, chain: UrdfChain, scene: int, lo, hi) -> dict:
    """Checks that PyBullet reads the URDF as we do and that the scene answers collisions."""
    rng = np.random.default_rng(99)
    worst = 0.0
    for _ in range(50):
        q = np.concatenate([rng.uniform(-3, 3, 3), random_arm(rng, lo, hi)])
        pb.set_q(q.tolist())
        pos, R = pb.tcp_pose()
        mine, Rm = chain.tcp(dict(zip(BASE_JOINTS + ARM_JOINTS, q)))
        worst = max(worst, float(np.linalg.norm(pos - mine)), rot_angle(R, Rm))
    if worst > 1e-6:
        raise SystemExit(f"PyBullet's tcp differs from the URDF's by {worst:.3g} (m or rad)")
    home = [0.0, -1.2, 0.0, -2.8, 0.0, 1.6, 0.785]
    p = pb.p
    # Base centred on table1 (-6.3, -3.3): must collide. Middle of the right room: must not.
    res = {}
    for name, base in (("inside_table1", [-6.3, -3.3, 0.0]), ("free_space", [1.0, -1.0, 0.0])):
        pb.set_q(base + home)
        res[name] = any(c[8] < 0 for c in p.getClosestPoints(pb.robot, scene, 0.0))
    if not res["inside_table1"] or res["free_space"]:
        raise SystemExit(f"PyBullet scene sanity check failed: {res}")
    return {"tcp_vs_urdf_max_err": worst, **res}


def main() -> None:
    here = Path(__file__).resolve().parent
    root = here.parent.parent
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--urdf", type=Path, default=root / "fixtures/robots/mobile_panda.urdf")
    ap.add_argument("--tcp", default="panda_tcp", help="the model's tool-centre-point link")
    ap.add_argument("--scene", type=Path, default=root / "fixtures/fig1.ron")
    ap.add_argument("--fk", type=int, default=20000, help="FK configurations")
    ap.add_argument("--ik", type=int, default=300, help="PyBullet IK targets")
    ap.add_argument("--ikpy", type=int, default=40, help="ikpy IK targets")
    ap.add_argument("--collision", type=int, default=10000, help="collision checks per figure")
    ap.add_argument(
        "--restarts", type=int, default=30, help="IK restarts after the first attempt (kin's IkOptions default: 30)"
    )
    args = ap.parse_args()

    # PyBullet's C code prints banners and URDF warnings on file descriptor 1: point it at
    # stderr while the peers run, so that stdout carries only the JSON.
    json_out = os.fdopen(os.dup(1), "w")
    os.dup2(2, 1)

    import pybullet

    global TCP_LINK
    TCP_LINK = args.tcp
    chain = UrdfChain(args.urdf, TCP_LINK)
    ARM_JOINTS[:] = [n for n, typ, *_ in chain.chain if typ != "fixed" and n not in BASE_JOINTS]
    if len(ARM_JOINTS) != 7:
        raise SystemExit(f"{args.urdf}: {len(ARM_JOINTS)} arm joints on the way to {TCP_LINK}, not 7")
    lo = np.array([chain.limits[n][0] for n in ARM_JOINTS])
    hi = np.array([chain.limits[n][1] for n in ARM_JOINTS])
    boxes = parse_fixed_boxes(args.scene)
    pb = Pb(args.urdf)
    scene = pb.add_scene(boxes)
    out = {
        "peers": {"pybullet": getattr(pybullet, "__version__", "3.2.7"), "ikpy": None, "numpy": np.__version__},
        "inputs": {"urdf": str(args.urdf), "tcp": TCP_LINK, "scene": str(args.scene), "fixed_boxes": len(boxes)},
    }
    try:
        from importlib.metadata import version

        out["peers"]["pybullet"] = version("pybullet")
        out["peers"]["ikpy"] = version("ikpy")
    except Exception:  # noqa: BLE001 - versions are informative only
        pass
    out["sanity"] = sanity(pb, chain, scene, lo, hi)
    log("fk ...")
    out["fk_pybullet"] = bench_fk(pb, lo, hi, args.fk, 1)
    log("pybullet ik ...")
    targets = ik_targets(chain, lo, hi, args.ik, 2)
    # Both with kin's restart budget. Measured trade-off (300 targets, 30 restarts): 1 call of
    # 100 iterations per attempt 179/s at 97.7 %, 2 x 50 129/s at 98.3 %, 5 x 50 ~70/s at 99 %;
    # long attempts with few restarts (20 x 100, 5 restarts) 25/s at 85 %.
    out["ik_pybullet"] = bench_pybullet_ik(pb, chain, lo, hi, targets, 3, args.restarts, 5, 50)
    out["ik_pybullet_fast"] = bench_pybullet_ik(pb, chain, lo, hi, targets, 3, args.restarts, 1, 100)
    # A single call from a random seed, for reference (peer-figures.md: ~7,500/s, 0% within 1 mm).
    out["ik_pybullet_single_call"] = bench_pybullet_ik(pb, chain, lo, hi, targets, 3, 0, 1, 100)
    log("ikpy ik ...")
    out["ik_ikpy"] = bench_ikpy(args.urdf, chain, lo, hi, targets[: args.ikpy], 4, args.restarts)
    log("collision ...")
    c, free = bench_collision(pb, scene, boxes, lo, hi, args.collision, 5)
    out["collision_pybullet"] = c
    log("self-collision ...")
    out["self_collision_pybullet"] = bench_self_collision(args.urdf, lo, hi, free, args.collision, 6)
    pybullet.disconnect(pb.cid)
    sys.stdout.flush()
    json.dump(out, json_out, indent=2)
    json_out.write("\n")
    json_out.flush()


if __name__ == "__main__":
    main()
