"""Reading an ``hcsp-plan/1`` or ``hcsp-plan/2`` document (docs/plan-format.md) into plain
Python. A /2 document must carry its dense samples (``refine solve --json-samples``).

Everything a replay needs is checked here, before PyBullet sees it, so that a
malformed file ends in one clear message (``PlanError``) instead of a stack
trace from deep inside the replay.
"""

import json
import math
import os
from dataclasses import dataclass, field

FORMATS = ("hcsp-plan/1", "hcsp-plan/2")

SHAPE_KINDS = ("box", "cylinder", "sphere", "capsule")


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


@dataclass
class Thing:
    """A fixed or movable object: name, shape ``(kind, params)`` and (fixed only) pose."""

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
    objects: list  # objects[k][m] = pose
    extra: dict = field(default_factory=dict)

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
    if fmt == "hcsp-plan/2" and "samples" not in doc:
        raise PlanError("an hcsp-plan/2 file without samples: write it with "
                        "`refine solve ... --json PLAN.json --json-samples`")
    dt = _number(_need(doc, "dt", "document"), "dt")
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
        limits = _numbers(_need(r, "velocity_limits", w), len(joints), f"{w}.velocity_limits")
        if any(v <= 0 for v in limits):
            raise PlanError(f"{w}.velocity_limits: limits must be positive")
        pairs = []
        for k, pr in enumerate(_need(r, "allowed_collisions", w, list)):
            if not (isinstance(pr, list) and len(pr) == 2 and all(isinstance(s, str) for s in pr)):
                raise PlanError(f"{w}.allowed_collisions[{k}]: expected two link names")
            pairs.append((pr[0], pr[1]))
        robots.append(
            Robot(name, urdf, joints, _need(r, "gripper_link", w, str), limits, pairs)
        )
    if not robots:
        raise PlanError("no robots")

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
        movable.append(Thing(_need(m, "name", w, str), _shape(_need(m, "shape", w), f"{w}.shape")))
    regions = []
    for i, g in enumerate(_need(doc, "regions", "document", list)):
        w = f"regions[{i}]"
        regions.append(
            Region(_need(g, "name", w, str), _pose(_need(g, "pose", w), f"{w}.pose"),
                   tuple(_numbers(_need(g, "half_extents", w), 2, f"{w}.half_extents")))
        )

    robot_names = {r.name for r in robots}
    object_names = {m.name for m in movable}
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
        actions.append(Action(robot, kind, obj, start, end))

    samples = _need(doc, "samples", "document", list)
    if not samples:
        raise PlanError("no samples")
    times, qs, helds, objects = [], [], [], []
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
    for k in range(1, len(times)):
        if not times[k] > times[k - 1]:
            raise PlanError(f"samples[{k}].t = {times[k]} does not increase")
    return Plan(path, dt, robots, fixed, movable, regions, actions, times, qs, helds, objects)
