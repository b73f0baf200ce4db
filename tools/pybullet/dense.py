"""Dense samples of an ``hcsp-plan/2`` plan from its trajectory knots, with the semantics of
``refine``'s own export (crates/refine/src/export/json.rs, validate/timeline.rs), so that a /2
document without samples replays like the same document written with ``--json-samples``:

- sample k is at t = k / 240 s, for k = 0 .. floor(makespan · 240) (the makespan is the end of
  the last robot's trajectory);
- a robot's joint values at t are the straight joint-space interpolation between the knots
  around t, its first knot before it, its last after it;
- an object is at its initial pose until its first grasp; held from the grasp (a transit's
  ``end``, inclusive) to the release (the robot's next transfer's ``end``, exclusive) at the
  gripper link's world pose times the grasp; after the release at the transfer's placement.

Pure Python: the gripper's forward kinematics is the caller's (``attach``), PyBullet's for
the replay (world.py), the URDF's for the rerun viewer.
"""

import bisect
import math
from dataclasses import dataclass

HZ = 240.0
DT = 1.0 / HZ


@dataclass
class Move:
    """One object carried by one robot: a transit and the transfer after it."""

    robot: int  # index in the plan's robots
    object: int  # index in the plan's movable objects
    transit: int  # index in the plan's actions
    transfer: int
    grasp_t: float  # the transit's end: the object is held from here (inclusive)
    release_t: float  # the transfer's end: held until here (exclusive)
    grasp: tuple  # the object's pose in the gripper link's frame
    placement: tuple  # its world pose after the release


def times(robots):
    """The sample times k / 240 of a plan whose robots have ``knots``."""
    makespan = max(r.knots[-1][0] for r in robots)
    # As refine's steps_in: the 1e-6 keeps a makespan of exactly k steps at k.
    steps = max(0, math.floor(makespan / DT + 1e-6))
    return [k / HZ for k in range(steps + 1)]


def config_at(knots, ts, t):
    """The configuration at t of a trajectory with ``knots`` [(t, q)] whose times are ``ts``
    (the same arithmetic as hcsp_core's Trajectory::at, so the values are the same)."""
    if t <= ts[0]:
        return list(knots[0][1])
    i = bisect.bisect_right(ts, t)
    if i >= len(ts):
        return list(knots[-1][1])
    (ta, qa), (tb, qb) = knots[i - 1], knots[i]
    s = (t - ta) / (tb - ta)  # tb > ta: bisect_right put t in [ta, tb)
    return [a + s * (b - a) for a, b in zip(qa, qb)]


def configs(robots, sample_times):
    """q[k][r]: every robot's configuration at every sample time."""
    ts = [[t for t, _ in r.knots] for r in robots]
    return [[config_at(r.knots, ts[i], t) for i, r in enumerate(robots)] for t in sample_times]


def moves_by_object(moves, n_objects):
    """Each object's moves in the order they happen (grasp time, then action order)."""
    out = [[] for _ in range(n_objects)]
    for mv in sorted(moves, key=lambda mv: (mv.grasp_t, mv.transit)):
        out[mv.object].append(mv)
    return out


def _holding(moves_of_object, t):
    """(the move whose hold is under way at t or None, the last move released by t or None)."""
    holding = done = None
    for mv in moves_of_object:
        if t >= mv.grasp_t:
            if t < mv.release_t:
                holding, done = mv, None
            else:
                holding, done = None, mv
    return holding, done


def held(n_robots, n_objects, moves, sample_times):
    """held[k][r]: the index of the object robot r holds at sample k, or None."""
    by_object = moves_by_object(moves, n_objects)
    out = []
    for t in sample_times:
        row = [None] * n_robots
        for m, mvs in enumerate(by_object):
            holding, _ = _holding(mvs, t)
            # A robot holds one object; of two (an inconsistent plan) the first, as refine.
            if holding is not None and row[holding.robot] is None:
                row[holding.robot] = m
        out.append(row)
    return out


def objects(initial_poses, moves, sample_times, q, attach):
    """objects[k][m]: every object's world pose at every sample time. ``attach(r, q, grasp)``
    is the world pose of an object held by robot r at configuration q with ``grasp``."""
    by_object = moves_by_object(moves, len(initial_poses))
    out = []
    for k, t in enumerate(sample_times):
        row = []
        for m, mvs in enumerate(by_object):
            holding, done = _holding(mvs, t)
            if holding is not None:
                row.append(attach(holding.robot, q[k][holding.robot], holding.grasp))
            elif done is not None:
                row.append(done.placement)
            else:
                row.append(initial_poses[m])
        out.append(row)
    return out
