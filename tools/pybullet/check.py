"""``replay.py --check``: PyBullet's own judgement of a plan, sample by sample.

At every sample (every 1/240 s) the world is put where the plan says and
checked for

- **collisions**: Bullet's narrow phase (``performCollisionDetection`` then
  ``getContactPoints``) over every pair of bodies, each touching pair
  measured again by a fresh ``getClosestPoints`` between the two links. The rules are the
  plan's (docs/plan-format.md): a robot link may touch nothing (penetration
  beyond ``link_tolerance``) -- not itself except the exported allowed pairs,
  not another robot, not a fixed object, not a movable object unless it is a
  gripper link of the robot holding it (or taking/leaving it within one step
  of the grasp/release); a held object is a rigid part of its robot and gets
  the robot links' ``link_tolerance`` against fixed objects, other objects and
  robots, except against fixed objects at a sample that is its grasp instant
  itself (it may still rest on its support there; the plan format does not
  name the support, so every fixed object gets the object tolerance at that
  instant, where the object is within 1 mm of its rest pose); two objects at
  rest (fixed or movable) may interpenetrate by at most ``object_tolerance``
  (2 mm: objects rest on tables and on each other);
- **hold**: while a robot holds an object, the object's pose relative to the
  robot's gripper link -- by PyBullet's forward kinematics, not ours -- stays
  what it was at the grasp (1 mm, 0.5 degrees); at the instant of a grasp or
  release (the actions' ``end``) the gripper is at the object's rest pose
  (1 mm, 0.5 degrees); an object nobody holds does not move;
- **held**: the samples' ``held`` agrees with the actions' grasp and release times;
- **velocity limits**: |q[k] - q[k-1]| / dt per joint, against the exported
  limits; **joint limits** against the URDF's.

Contacts are folded into runs: one violation per pair (or joint, or object)
and contiguous stretch of samples, with its first and last time and the worst
value seen.
"""

import math
from dataclasses import dataclass, field

import pybullet as p

import dense

# The plan's tolerances (docs/plan-format.md, crates/refine/src/validate/mod.rs).
OBJECT_TOLERANCE = 0.002  # m: objects may interpenetrate this much (geom::RESTING_TOLERANCE)
HOLD_POSITION_TOLERANCE = 1e-3  # m
HOLD_ANGLE_TOLERANCE = math.radians(0.5)
VELOCITY_SLACK = 1e-6  # relative, as the validator's
REST_TOLERANCE = 1e-6  # m or rad: an object at rest does not move at all
TIME_EPS = 1e-9


# ---- poses: ((x, y, z), (qx, qy, qz, qw)) -------------------------------------------------

def q_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def q_conj(a):
    return (-a[0], -a[1], -a[2], a[3])


def q_rotate(q, v):
    x, y, z, _ = q_mul(q_mul(q, (v[0], v[1], v[2], 0.0)), q_conj(q))
    return (x, y, z)


def compose(a, b):
    """a * b (b expressed in a's frame)."""
    r = q_rotate(a[1], b[0])
    return ((a[0][0] + r[0], a[0][1] + r[1], a[0][2] + r[2]), q_mul(a[1], b[1]))


def inverse(a):
    qi = q_conj(a[1])
    t = q_rotate(qi, a[0])
    return ((-t[0], -t[1], -t[2]), qi)


def pose_error(a, b):
    """Position (m) and angle (rad) between two poses."""
    dp = math.dist(a[0], b[0])
    # The angle of conj(a) * b, by atan2 (scale-free): PyBullet's link
    # quaternions are unit only to ~1e-7, which acos of the dot product would
    # read as 0.05 degrees.
    x, y, z, w = q_mul(q_conj(a[1]), b[1])
    return dp, 2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w))


# ---- violations ------------------------------------------------------------------------------

@dataclass
class Violation:
    kind: str  # collision | hold | held | velocity | joint-limit | rest
    what: str  # the bodies, links, joint or object, in words
    first: float
    last: float
    samples: int
    worst: float  # depth (m), speed (m/s or rad/s), error (m) ...
    detail: str

    def __str__(self):
        span = (f"t = {self.first:.4f} s" if self.samples == 1
                else f"t = {self.first:.4f} .. {self.last:.4f} s ({self.samples} samples)")
        return f"{self.kind}: {span}: {self.what}: {self.detail}"


@dataclass
class _Run:
    first: float
    last: float
    last_k: int
    samples: int
    worst: float
    detail: str
    what: str
    kind: str


class Runs:
    """Per-key runs of consecutive bad samples, closed when a sample misses them."""

    def __init__(self):
        self.open = {}
        self.done = []

    def see(self, key, k, t, worst, kind, what, detail):
        r = self.open.get(key)
        if r is None:
            self.open[key] = _Run(t, t, k, 1, worst, detail, what, kind)
            return
        if r.last_k != k:
            r.samples += 1
        r.last, r.last_k = t, k
        if worst > r.worst:
            r.worst, r.detail = worst, detail

    def close(self, k=None):
        for key in [key for key, r in self.open.items() if k is None or r.last_k != k]:
            r = self.open.pop(key)
            self.done.append(Violation(r.kind, r.what, r.first, r.last, r.samples, r.worst,
                                       r.detail))

    def violations(self):
        self.close()
        return sorted(self.done, key=lambda v: (v.first, v.kind, v.what))


@dataclass
class Options:
    link_tolerance: float = 0.0  # m of penetration a robot link may have (0: touching is a collision)
    object_tolerance: float = OBJECT_TOLERANCE
    clearance_every: int = 0  # measure clearances every K samples (0: never)
    clearance_range: float = 0.05  # m: farther than this counts as "clear"


@dataclass
class Report:
    violations: list
    samples: int
    contact_points: int = 0
    unconfirmed: int = 0  # suspect manifold points that getClosestPoints did not confirm
    closest: dict = field(default_factory=dict)  # pair class -> (distance, t, what)
    max_hold_drift: tuple = (0.0, 0.0)  # (m, rad)
    # Grasps and releases: the largest gripper-to-rest-pose error at the
    # reconstructed instant (what the plan promises within 1 mm, 0.5 deg) and
    # at the nearest sample (the jump a tool attaching at `held` sees).
    max_meet_error: list = field(default_factory=lambda: [0.0, 0.0])
    max_sample_jump: list = field(default_factory=lambda: [0.0, 0.0])
    # pair class -> (distance, t, what), by getClosestPoints every K samples
    clearance: dict = field(default_factory=dict)

    @property
    def ok(self):
        return not self.violations


# ---- the check -----------------------------------------------------------------------------

def _windows(plan):
    """Per (robot index, object name): the instants around grasps and releases
    when the object at rest may touch that robot's gripper links, and the
    intervals [grasp, release) it is held (from the actions)."""
    index = {r.name: i for i, r in enumerate(plan.robots)}
    touch, holds = [], []
    pending = {}
    for a in plan.actions:
        r = index[a.robot]
        if a.kind == "transit":
            touch.append((r, a.object, a.end - plan.dt - TIME_EPS, a.end))
            pending[(r, a.object)] = a.end
        else:
            touch.append((r, a.object, a.end, a.end + plan.dt + TIME_EPS))
            grasp = pending.pop((r, a.object), None)
            if grasp is not None:
                holds.append((r, a.object, grasp, a.end))
    return touch, holds


def run(world, options=None, progress=None):
    """Checks every sample of ``world.plan``; returns a ``Report``."""
    o = options or Options()
    plan, c = world.plan, world.client
    runs = Runs()
    touch, holds = _windows(plan)
    object_index = {m.name: i for i, m in enumerate(plan.movable)}
    report = Report([], len(plan.times))

    rel0 = {}  # (r, m) -> object pose in the gripper frame at the grasp
    prev_holder = {}
    max_drift = [0.0, 0.0]

    for k, t in enumerate(plan.times):
        world.show(k)
        held = plan.held[k]
        holder = {}  # object index -> robot index
        for r, h in enumerate(held):
            if h is None:
                continue
            m = object_index[h]
            if m in holder:
                runs.see(("held2", m), k, t, 1.0, "hold", f"object {h}",
                         f"held by {plan.robots[holder[m]].name} and {plan.robots[r].name} at once")
            holder[m] = r
        # Objects at their grasp instant itself (a sample seldom falls on it).
        grasped_now = {object_index[name] for hr, name, grasp, _ in holds
                       if abs(t - grasp) <= TIME_EPS and object_index[name] in holder}
        near = {}  # object index -> robots that may touch it with their gripper
        for r, name, lo, hi in touch:
            if lo <= t <= hi:
                near.setdefault(object_index[name], set()).add(r)
        for m, r in holder.items():
            near.setdefault(m, set()).add(r)

        rule = Rule(near, set(holder), grasped_now)
        _collisions(world, o, k, t, rule, runs, report)
        if o.clearance_every and k % o.clearance_every == 0:
            _clearance(world, o, t, rule, report)
        tcp = [world.tcp_pose(r) for r in range(len(world.robots))]
        _holds(world, k, t, tcp, holder, prev_holder, holds, rel0, runs, max_drift, report)
        _held_matches_actions(plan, k, t, holds, runs)
        if k > 0:
            _velocities(world, k, t, runs)
        _joint_limits(world, k, t, runs)
        prev_holder = holder
        runs.close(k)
        if progress is not None and k % 2400 == 0:
            progress(k, len(plan.times))
    report.violations = runs.violations()
    report.max_hold_drift = tuple(max_drift)
    return report


def _class(world, body_a, body_b):
    ka, kb = world.kind[body_a][0], world.kind[body_b][0]
    if ka == "robot" and kb == "robot":
        return "link-link (self)" if body_a == body_b else "link-link (robots)"
    if "robot" in (ka, kb):
        other = kb if ka == "robot" else ka
        return f"link-{other}"
    return "object-object"


@dataclass
class Rule:
    """Who may touch what at one sample."""
    near: dict  # object index -> robots that may touch it with their gripper
    held: set  # indices of the objects held (rigid parts of their robots)
    grasped_now: set  # indices of held objects at their grasp instant itself


def _collisions(world, o, k, t, rule, runs, report):
    c = world.client
    p.performCollisionDetection(physicsClientId=c)
    points = p.getContactPoints(physicsClientId=c)
    report.contact_points += len(points)
    worst = {}  # (bodyA, linkA, bodyB, linkB) -> min distance
    for pt in points:
        a, b, la, lb, d = pt[1], pt[2], pt[3], pt[4], pt[8]
        if (a, la) > (b, lb):
            a, b, la, lb = b, a, lb, la
        key = (a, la, b, lb)
        if key not in worst or d < worst[key]:
            worst[key] = d
    for (a, la, b, lb), d in worst.items():
        limit = _allowed_depth(world, o, a, la, b, lb, rule)
        if limit is None:
            continue
        if d < 0.0:
            # Contact manifolds persist between calls and a cached point's
            # depth can be stale (we teleport bodies), so every touching pair
            # is measured again by a fresh query between the two links.
            fresh = p.getClosestPoints(a, b, 0.0, la, lb, physicsClientId=c)
            fresh_d = min((q[8] for q in fresh), default=None)
            if fresh_d is None or (d < -limit <= fresh_d):
                report.unconfirmed += 1
            d = 0.0 if fresh_d is None else fresh_d
        cls = _class(world, a, b)
        best = report.closest.get(cls)
        if best is None or d < best[0]:
            report.closest[cls] = (d, t, f"{world.describe(a, la)} / {world.describe(b, lb)}")
        if d >= -limit:
            continue
        what = f"{world.describe(a, la)} and {world.describe(b, lb)}"
        runs.see(("collision", a, la, b, lb), k, t, -d, "collision", what,
                 f"penetration {-d * 1000:.2f} mm (allowed {limit * 1000:.2f} mm)")


def _clearance(world, o, t, rule, report):
    """The closest approach, by getClosestPoints, of every pair of bodies that
    must not touch (self-collision aside: too many link pairs to ask for)."""
    c = world.client
    robots = [r.body for r in world.robots]
    pairs = []
    for i, a in enumerate(robots):
        pairs += [(a, b) for b in robots[i + 1:] + world.fixed + world.movable]
    for i, a in enumerate(world.movable):
        pairs += [(a, b) for b in world.fixed + world.movable[i + 1:]]
    for a, b in pairs:
        for q in p.getClosestPoints(a, b, o.clearance_range, physicsClientId=c):
            la, lb, d = q[3], q[4], q[8]
            if _allowed_depth(world, o, a, la, b, lb, rule) is None:
                continue
            cls = _class(world, a, b)
            best = report.clearance.get(cls)
            if best is None or d < best[0]:
                report.clearance[cls] = (d, t, f"{world.describe(a, la)} / {world.describe(b, lb)}")


def _allowed_depth(world, o, a, la, b, lb, rule):
    """How deep bodies a.la and b.lb may interpenetrate here, or None if they
    may touch freely (allowed self-collision pair, gripper on its object)."""
    near = rule.near
    ka, ia = world.kind[a]
    kb, ib = world.kind[b]
    if ka == "robot" and kb == "robot" and a == b:
        robot = world.robots[ia]
        return None if (min(la, lb), max(la, lb)) in robot.allowed else o.link_tolerance
    if ka == "robot" or kb == "robot":
        (ri, link), (kother, iother) = ((ia, la), (kb, ib)) if ka == "robot" else ((ib, lb), (ka, ia))
        if kother == "movable" and ri in near.get(iother, ()) and link in world.robots[ri].gripper:
            return None
        return o.link_tolerance
    # Two objects. A held one is part of its robot: the links' tolerance, but against the
    # fixed objects at its grasp instant itself, where it still rests.
    held_a = ka == "movable" and ia in rule.held
    held_b = kb == "movable" and ib in rule.held
    if held_a or held_b:
        if (held_a and kb == "fixed" and ia in rule.grasped_now) or \
                (held_b and ka == "fixed" and ib in rule.grasped_now):
            return o.object_tolerance
        return o.link_tolerance
    return o.object_tolerance


def _holds(world, k, t, tcp, holder, prev_holder, holds, rel0, runs, max_drift, report):
    plan = world.plan
    objects = plan.objects[k]
    for m, pose in enumerate(objects):
        name = plan.movable[m].name
        r_now, r_before = holder.get(m), prev_holder.get(m)
        if r_now is not None and r_now == r_before:
            rel = compose(inverse(tcp[r_now]), pose)
            base = rel0.get((r_now, m))
            if base is None:  # held from the first sample on
                rel0[(r_now, m)] = rel
                continue
            dp, da = pose_error(rel, base)
            max_drift[0], max_drift[1] = max(max_drift[0], dp), max(max_drift[1], da)
            if dp > HOLD_POSITION_TOLERANCE or da > HOLD_ANGLE_TOLERANCE:
                runs.see(("slide", r_now, m), k, t, dp, "hold",
                         f"object {name} in robot {plan.robots[r_now].name}'s gripper",
                         f"moved {dp * 1000:.2f} mm / {math.degrees(da):.2f} deg relative to "
                         f"{world.robots[r_now].link(world.robots[r_now].tcp)} since the grasp")
            continue
        if k == 0:
            if r_now is not None:
                rel0[(r_now, m)] = compose(inverse(tcp[r_now]), pose)
            continue
        before = plan.objects[k - 1][m]
        if r_now is None and r_before is None:
            dp, da = pose_error(pose, before)
            if dp > REST_TOLERANCE or da > REST_TOLERANCE:
                runs.see(("rest", m), k, t, dp, "rest", f"object {name}",
                         f"moved {dp * 1000:.3f} mm / {math.degrees(da):.3f} deg in one step "
                         f"while nobody holds it")
            continue
        if r_now is not None:  # a grasp (r_before is None or another robot)
            rel = compose(inverse(tcp[r_now]), pose)
            rel0[(r_now, m)] = rel
            _meet(world, k, runs, "grasp", r_now, m, before, rel, holds, report)
            _worst(report.max_sample_jump, pose_error(before, pose))
        if r_before is not None and r_before != r_now:  # a release
            base = rel0.pop((r_before, m), None)
            if base is not None and r_now is None:
                _meet(world, k, runs, "release", r_before, m, pose, base, holds, report)
                _worst(report.max_sample_jump, pose_error(pose, before))


def _worst(acc, err):
    acc[0], acc[1] = max(acc[0], err[0]), max(acc[1], err[1])


def _extrapolated(plan, k, r, instant):
    """Guesses of robot r's configuration at an instant between samples k-1 and k (see
    ``_meet``): the samples' straight motion before it carried forward, and after it back."""
    t_prev, t_next = plan.times[k - 1], plan.times[k]
    guesses = []
    if k >= 2:
        q1, q2, t1 = plan.q[k - 2][r], plan.q[k - 1][r], plan.times[k - 2]
        guesses.append([b + (b - a) * (instant - t_prev) / (t_prev - t1) for a, b in zip(q1, q2)])
    if k + 1 < len(plan.times):
        q1, q2, t2 = plan.q[k][r], plan.q[k + 1][r], plan.times[k + 1]
        guesses.append([a - (b - a) * (t_next - instant) / (t2 - t_next) for a, b in zip(q1, q2)])
    return guesses


def _meet(world, k, runs, event, r, m, rest, rel, holds, report):
    """A grasp (release) of object m by robot r happened between samples k-1
    and k, at the instant the actions give. There the gripper must be at the
    object's rest pose: ``tcp(q(instant)) * rel == rest`` within 1 mm and
    0.5 degrees, by PyBullet's FK.

    The samples do not contain that instant. An hcsp-plan/2 document has the
    trajectory's knots, so q(instant) is their straight joint-space
    interpolation at the instant (docs/plan-format.md: "interpolate to the
    action's end time for the exact pose"), exact whatever the robot does
    around it. Without knots (hcsp-plan/1) it is reconstructed from the
    samples: the robot usually reverses at the instant (approach, then
    retreat), so the straight motion of the two samples before it is
    extrapolated forward and that of the two after it backward, and the better
    of the two must meet the tolerance (both are exact when no other waypoint
    lies that close; with the 5 mm waypoints of the straight approach and lift
    one of them may not be: Fig. 1 seed 14 read 1.03 mm that way, 0.5 mm of it
    the planner's support clearance)."""
    plan = world.plan
    name = plan.movable[m].name
    t_prev, t_next = plan.times[k - 1], plan.times[k]
    instant = None
    for hr, hname, grasp, release in holds:
        at = grasp if event == "grasp" else release
        if hr == r and hname == name and t_prev - TIME_EPS < at <= t_next + TIME_EPS:
            instant = at
    if instant is None:
        return  # the samples' held disagrees with the actions: reported by _held_matches_actions
    robot = plan.robots[r]
    if robot.knots is not None:
        ts = [t for t, _ in robot.knots]
        guesses = [dense.config_at(robot.knots, ts, instant)]
    else:
        guesses = _extrapolated(plan, k, r, instant)
    if not guesses:
        return
    # The better guess by each error as a share of its tolerance: a sum of metres and
    # radians let 1.33 mm beat 0.50 mm when the latter came with IK's 0.1 degrees (Fig. 1
    # seed 5, once the planner held objects 0.5 mm above their rest poses).
    def share(err):
        return max(err[0] / HOLD_POSITION_TOLERANCE, err[1] / HOLD_ANGLE_TOLERANCE)

    best = None
    for q in guesses:
        err = pose_error(rest, compose(world.tcp_at(r, q), rel))
        if best is None or share(err) < share(best):
            best = err
    world.restore(r)
    _worst(report.max_meet_error, best)
    dp, da = best
    if dp > HOLD_POSITION_TOLERANCE or da > HOLD_ANGLE_TOLERANCE:
        runs.see((event, r, m), k, plan.times[k], dp, "hold",
                 f"object {name} at its {event} by robot {plan.robots[r].name} "
                 f"(t = {instant:.4f} s)",
                 f"the gripper is {dp * 1000:.2f} mm / {math.degrees(da):.2f} deg from the "
                 f"object's rest pose (allowed {HOLD_POSITION_TOLERANCE * 1000:.1f} mm, "
                 f"{math.degrees(HOLD_ANGLE_TOLERANCE):.1f} deg)")


def _held_matches_actions(plan, k, t, holds, runs):
    expected = [None] * len(plan.robots)
    for r, name, grasp, release in holds:
        if grasp - TIME_EPS <= t < release - TIME_EPS:
            expected[r] = name
    for r, (got, want) in enumerate(zip(plan.held[k], expected)):
        if got != want:
            runs.see(("heldfield", r), k, t, 1.0, "held", f"robot {plan.robots[r].name}",
                     f"samples say it holds {got!r}, the actions' grasp and release times say "
                     f"{want!r}")


def _velocities(world, k, t, runs):
    plan = world.plan
    dt = plan.times[k] - plan.times[k - 1]
    for r, (robot, q, q0) in enumerate(zip(plan.robots, plan.q[k], plan.q[k - 1])):
        for j, (a, b, v) in enumerate(zip(q, q0, robot.velocity_limits)):
            speed = abs(a - b) / dt
            if speed > v * (1 + VELOCITY_SLACK) + 1e-9:
                runs.see(("velocity", r, j), k, t, speed, "velocity",
                         f"robot {robot.name} joint {robot.joints[j]}",
                         f"{speed:.4f} over {dt:.6f} s, limit {v:.4f}")


def _joint_limits(world, k, t, runs):
    plan = world.plan
    for r, (body, q) in enumerate(zip(world.robots, plan.q[k])):
        for j, (v, lim) in enumerate(zip(q, body.joint_limits)):
            if lim is None or lim[0] >= lim[1]:
                continue  # no limits in the URDF (continuous joint)
            if v < lim[0] - 1e-9 or v > lim[1] + 1e-9:
                out = max(lim[0] - v, v - lim[1])
                runs.see(("limit", r, j), k, t, out, "joint-limit",
                         f"robot {body.name} joint {body.joint_names[j]}",
                         f"{v:.5f} outside the URDF's [{lim[0]:.4f}, {lim[1]:.4f}]")
