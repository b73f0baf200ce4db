"""Reading an ``hcsp-plan/1`` or ``hcsp-plan/2`` document (docs/plan-format.md) into plain
Python.

A /1 document and a /2 document written with ``--json-samples`` carry their dense 240 Hz
samples, which are read as they are. A /2 document without samples is densified here from its
trajectory knots (dense.py): the joint values and ``held`` at every 1/240 s; the objects'
poses need the gripper's forward kinematics, which ``world.World`` adds with PyBullet's.

Everything a replay needs is checked here, before PyBullet sees it, so that a
malformed file ends in one clear message (``PlanError``) instead of a stack
trace from deep inside the replay. A /2 document is first checked against its JSON Schema
(docs/hcsp-plan-2.schema.json, tools/plan_schema.py).
"""

import json
import math
import os
import sys
from dataclasses import dataclass, field

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import dense  # noqa: E402
import plan_schema  # noqa: E402  (tools/plan_schema.py)

FORMATS = ("hcsp-plan/1", "hcsp-plan/2")

SHAPE_KINDS = ("box", "cylinder", "sphere", "capsule")

# The longest plan densified (s): hcsp_core::input::MAX_PLAN_DURATION_S, as `refine` exports.
MAX_DURATION_S = 1e4


class PlanError(Exception):
    """The file is not a usable hcsp-plan document."""


@dataclass
class Robot:
    name: str
    urdf: str  # absolute path, resolved against the JSON file's folder
    joints: list
    gripper_link: str
    velocity_limits: list
    allowed_collisions: list  # [(link name, link name)]
    knots: list = None  # hcsp-plan/2: [(t, q)] in time order; None for /1


@dataclass
class Thing:
    """A fixed or movable object: name, shape ``(kind, params)`` and its pose (a fixed
    object's; a movable one's initial pose, /2 only)."""

    name: str
    shape: tuple
    pose: tuple = None  # ((x, y, z), (qx, qy, qz, qw))


@dataclass
class Region:
    name: str
    pose: tuple
    half_extents: tuple


@dataclass
class Action:
    robot: str
    kind: str  # "transit" | "transfer"
    object: str
    start: float
    end: float
    grasp: tuple = None  # /2 transits: the object's pose in the gripper link's frame
    placement: tuple = None  # /2 transfers: the object's world pose after the release


@dataclass
class Plan:
    path: str
    dt: float
    robots: list
    fixed: list
    movable: list
    regions: list
    actions: list
    times: list  # samples[k].t
    q: list  # q[k][r] = list of joint values
    held: list  # held[k][r] = object name or None
    objects: list  # objects[k][m] = pose; None until world.World fills it (/2 without samples)
    extra: dict = field(default_factory=dict)
    format: str = "hcsp-plan/1"
    has_samples: bool = True  # the document carried them (False: densified from the knots)

    @property
    def makespan(self):
        return self.times[-1] if self.times else 0.0


def _need(obj, key, where, kind=None):
    if not isinstance(obj, dict) or key not in obj:
        raise PlanError(f"{where}: missing field {key!r}")
    v = obj[key]
    if kind is not None and not isinstance(v, kind):
        raise PlanError(f"{where}.{key}: expected {_kind_name(kind)}, got {type(v).__name__}")
    return v


def _kind_name(kind):
    if isinstance(kind, tuple):
        return " or ".join(k.__name__ for k in kind)
    return kind.__name__


def _number(v, where):
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise PlanError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _numbers(v, n, where):
    if not isinstance(v, list) or len(v) != n:
        raise PlanError(f"{where}: expected a list of {n} numbers, got {v!r}")
    return [_number(x, f"{where}[{i}]") for i, x in enumerate(v)]


def _pose(v, where):
    xyz = _numbers(_need(v, "xyz", where), 3, f"{where}.xyz")
    q = _numbers(_need(v, "quat_xyzw", where), 4, f"{where}.quat_xyzw")
    norm = math.sqrt(sum(c * c for c in q))
    if abs(norm - 1.0) > 1e-3:
        raise PlanError(f"{where}.quat_xyzw: not a unit quaternion (norm {norm:.6f})")
    return (tuple(xyz), tuple(c / norm for c in q))


def _shape(v, where):
    if not isinstance(v, dict) or len(v) != 1:
        raise PlanError(f"{where}: expected one of {SHAPE_KINDS} as the only key, got {v!r}")
    (kind, params), = v.items()
    if kind not in SHAPE_KINDS:
        raise PlanError(f"{where}: unknown shape {kind!r} (expected one of {SHAPE_KINDS})")
    w = f"{where}.{kind}"
    if kind == "box":
        he = _numbers(_need(params, "half_extents", w), 3, f"{w}.half_extents")
        sizes = he
        out = {"half_extents": he}
    elif kind == "sphere":
        out = {"radius": _number(_need(params, "radius", w), f"{w}.radius")}
        sizes = [out["radius"]]
    else:
        out = {
            "radius": _number(_need(params, "radius", w), f"{w}.radius"),
            "half_height": _number(_need(params, "half_height", w), f"{w}.half_height"),
        }
        sizes = list(out.values())
    if any(s <= 0 for s in sizes):
        raise PlanError(f"{w}: sizes must be positive, got {params!r}")
    return (kind, out)


def load(path):
    """Reads and checks the plan at ``path``. Raises ``PlanError``."""
    try:
        with open(path, encoding="utf-8") as f:
            doc = json.load(f)
    except OSError as e:
        raise PlanError(f"{path}: cannot read: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise PlanError(f"{path}: not valid JSON: {e}") from None
    try:
        return parse(doc, os.path.dirname(os.path.abspath(path)), path)
    except PlanError as e:
        raise PlanError(f"{path}: {e}") from None


def parse(doc, base_dir, path="<plan>"):
    """Checks a decoded document; URDF paths are resolved against ``base_dir``."""
    fmt = _need(doc, "format", "document")
    if fmt not in FORMATS:
        raise PlanError(f"format is {fmt!r}, this tool reads {' and '.join(map(repr, FORMATS))}")
    v2 = fmt == "hcsp-plan/2"
    if v2:
        try:
            plan_schema.check(doc)
        except plan_schema.SchemaError as e:
            raise PlanError(str(e)) from None
        # Every field below is one the schema allows; those it leaves optional but a replay
        # needs (URDF, gripper link, shapes...) are required here.
    has_samples = not v2 or doc.get("samples") is not None
    dt = _number(_need(doc, "dt", "document"), "dt") if has_samples else dense.DT
    if dt <= 0:
        raise PlanError(f"dt must be positive, got {dt}")

    robots = []
    for i, r in enumerate(_need(doc, "robots", "document", list)):
        w = f"robots[{i}]"
        name = _need(r, "name", w, str)
        urdf_rel = _need(r, "urdf", w, str)
        urdf = os.path.normpath(os.path.join(base_dir, urdf_rel))
        if not os.path.isfile(urdf):
            raise PlanError(f"{w} ({name}): URDF {urdf_rel!r} not found (looked for {urdf})")
        joints = _need(r, "joints", w, list)
        if not joints or not all(isinstance(j, str) for j in joints):
            raise PlanError(f"{w}.joints: expected a non-empty list of joint names")
        if len(set(joints)) != len(joints):
            raise PlanError(f"{w}.joints: a joint is named twice in {joints}")
        limits = _numbers(_need(r, "velocity_limits", w), len(joints), f"{w}.velocity_limits")
        if any(v <= 0 for v in limits):
            raise PlanError(f"{w}.velocity_limits: limits must be positive")
        pairs = []
        for k, pr in enumerate(_need(r, "allowed_collisions", w, list)):
            if not (isinstance(pr, list) and len(pr) == 2 and all(isinstance(s, str) for s in pr)):
                raise PlanError(f"{w}.allowed_collisions[{k}]: expected two link names")
            pairs.append((pr[0], pr[1]))
        knots = _knots(r, len(joints), w) if v2 else None
        robots.append(
            Robot(name, urdf, joints, _need(r, "gripper_link", w, str), limits, pairs, knots)
        )
    if not robots:
        raise PlanError("no robots")
    if len({r.name for r in robots}) != len(robots):
        raise PlanError("robots: two robots have the same name")

    fixed = []
    for i, f in enumerate(_need(doc, "fixed", "document", list)):
        w = f"fixed[{i}]"
        fixed.append(
            Thing(_need(f, "name", w, str), _shape(_need(f, "shape", w), f"{w}.shape"),
                  _pose(_need(f, "pose", w), f"{w}.pose"))
        )
    movable = []
    for i, m in enumerate(_need(doc, "movable", "document", list)):
        w = f"movable[{i}]"
        initial = _pose(_need(m, "initial_pose", w), f"{w}.initial_pose") if v2 else None
        movable.append(Thing(_need(m, "name", w, str), _shape(_need(m, "shape", w), f"{w}.shape"),
                             initial))
    regions = []
    for i, g in enumerate(_need(doc, "regions", "document", list)):
        w = f"regions[{i}]"
        regions.append(
            Region(_need(g, "name", w, str), _pose(_need(g, "pose", w), f"{w}.pose"),
                   tuple(_numbers(_need(g, "half_extents", w), 2, f"{w}.half_extents")))
        )

    robot_names = {r.name for r in robots}
    object_names = {m.name for m in movable}
    if len(object_names) != len(movable):
        raise PlanError("movable: two objects have the same name")
    actions = []
    for i, a in enumerate(_need(doc, "actions", "document", list)):
        w = f"actions[{i}]"
        robot = _need(a, "robot", w, str)
        obj = _need(a, "object", w, str)
        kind = _need(a, "kind", w, str)
        if robot not in robot_names:
            raise PlanError(f"{w}.robot: unknown robot {robot!r}")
        if obj not in object_names:
            raise PlanError(f"{w}.object: unknown object {obj!r}")
        if kind not in ("transit", "transfer"):
            raise PlanError(f"{w}.kind: expected 'transit' or 'transfer', got {kind!r}")
        start = _number(_need(a, "start", w), f"{w}.start")
        end = _number(_need(a, "end", w), f"{w}.end")
        if end < start:
            raise PlanError(f"{w}: ends (end = {end}) before it starts (start = {start})")
        grasp = placement = None
        if v2:
            # The schema lets both be absent (another planner's plan for `refine validate`
            # names the failure itself); a replay needs the one its kind has.
            need = "grasp" if kind == "transit" else "placement"
            if a.get(need) is None:
                raise PlanError(f"{w}.{need}: missing; a {kind} needs its {need}")
            pose = _pose(a[need], f"{w}.{need}")
            grasp, placement = (pose, None) if kind == "transit" else (None, pose)
        actions.append(Action(robot, kind, obj, start, end, grasp, placement))
    moves = _moves(robots, movable, actions) if v2 else []

    samples = doc.get("samples") if v2 else _need(doc, "samples", "document", list)
    plan = Plan(path, dt, robots, fixed, movable, regions, actions, [], [], [], None,
                format=fmt, has_samples=samples is not None)
    plan.extra["moves"] = moves
    if samples is None:
        # Densified from the knots; objects (and held) come with the gripper's FK (World).
        plan.times = dense.times(robots)
        plan.q = dense.configs(robots, plan.times)
        names = [m.name for m in movable]
        plan.held = [[None if m is None else names[m] for m in row]
                     for row in dense.held(len(robots), len(movable), moves, plan.times)]
        return plan
    if not samples:
        raise PlanError("no samples")
    times, qs, helds, objects = plan.times, plan.q, plan.held, []
    dofs = [len(r.joints) for r in robots]
    for k, s in enumerate(samples):
        w = f"samples[{k}]"
        times.append(_number(_need(s, "t", w), f"{w}.t"))
        q = _need(s, "q", w, list)
        if len(q) != len(robots):
            raise PlanError(f"{w}.q: {len(q)} robots, expected {len(robots)}")
        qs.append([_numbers(qr, dofs[r], f"{w}.q[{r}]") for r, qr in enumerate(q)])
        held = _need(s, "held", w, list)
        if len(held) != len(robots):
            raise PlanError(f"{w}.held: {len(held)} entries, expected {len(robots)}")
        for r, h in enumerate(held):
            if h is not None and h not in object_names:
                raise PlanError(f"{w}.held[{r}]: unknown object {h!r}")
        helds.append(list(held))
        objs = _need(s, "objects", w, list)
        if len(objs) != len(movable):
            raise PlanError(f"{w}.objects: {len(objs)} poses, expected {len(movable)}")
        objects.append([_pose(o, f"{w}.objects[{m}]") for m, o in enumerate(objs)])
        if v2 and len(s) != 4:
            # The schema checked the first and last samples' fields; these are the others.
            extra = sorted(set(s) - {"t", "q", "held", "objects"})
            raise PlanError(f"{w}: unknown field {extra[0]!r}")
    for k in range(1, len(times)):
        if not times[k] > times[k - 1]:
            raise PlanError(f"samples[{k}].t = {times[k]} does not increase")
    plan.objects = objects
    return plan


def _moves(robots, movable, actions):
    """The objects' moves (dense.Move): each robot's actions alternate a transit and the
    transfer of the same object (a last transit alone grasps nothing, as in refine)."""
    robot_index = {r.name: i for i, r in enumerate(robots)}
    object_index = {m.name: i for i, m in enumerate(movable)}
    moves = []
    for r, robot in enumerate(robots):
        mine = [i for i, a in enumerate(actions) if a.robot == robot.name]
        for n, i in enumerate(mine):
            a = actions[i]
            want = "transit" if n % 2 == 0 else "transfer"
            if a.kind != want:
                raise PlanError(f"actions[{i}]: {robot.name}'s action {n + 1} is a {a.kind}; a "
                                f"robot's actions alternate transit, transfer, from a transit")
            if want == "transfer":
                t = actions[mine[n - 1]]
                if a.object != t.object:
                    raise PlanError(f"actions[{i}].object: {robot.name} carries {a.object!r} "
                                    f"but its transit before grasped {t.object!r}")
                moves.append(dense.Move(robot_index[a.robot], object_index[a.object],
                                        mine[n - 1], i, t.end, a.end, t.grasp, a.placement))
    return moves


def _knots(r, dof, w):
    """A /2 robot's trajectory: [(t, q)], non-empty, in time order."""
    knots = []
    for k, knot in enumerate(_need(r, "trajectory", w, list)):
        wk = f"{w}.trajectory[{k}]"
        t = _number(_need(knot, "t", wk), f"{wk}.t")
        if t < 0:
            raise PlanError(f"{wk}.t: a trajectory starts at t = 0, got {t}")
        if knots and t < knots[-1][0]:
            raise PlanError(f"{wk}.t = {t} is before the knot before it ({knots[-1][0]})")
        knots.append((t, _numbers(_need(knot, "q", wk), dof, f"{wk}.q")))
    if not knots:
        raise PlanError(f"{w}.trajectory: no knots")
    if knots[-1][0] > MAX_DURATION_S:
        raise PlanError(f"{w}.trajectory: lasts {knots[-1][0]} s, more than the "
                        f"{MAX_DURATION_S:.0f} s a plan may (docs/plan-format.md, Length)")
    return knots
