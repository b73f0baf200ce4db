"""The grasps of an hcsp-plan/2 document that carries samples, against its samples.

A /2 document says each transit's grasp (the object's pose in the gripper link's frame) and
also, in its samples, where the held object is. The two must agree: at the first sample of
each hold, PyBullet's forward kinematics of the gripper link, inverted, times the sample's
object pose is the grasp. A cheap check independent of the planner's kinematics (the samples
were made with refine's own), run by ``replay.py --check`` beside check.py's.
"""

import math

from world import p

# As check.py's hold rule (docs/plan-format.md: grasps are exact to 1 mm and 0.5 deg).
POSITION_TOLERANCE = 1e-3
ANGLE_TOLERANCE = math.radians(0.5)


def _difference(client, a, b):
    """(distance, angle) between two poses."""
    inv = p.invertTransform(a[0], a[1], physicsClientId=client)
    pos, orn = p.multiplyTransforms(inv[0], inv[1], b[0], b[1], physicsClientId=client)
    # atan2 of the vector part, not acos(w): PyBullet's float32 rounding of w near 1 would
    # read as a 0.05 deg rotation.
    return math.dist(pos, (0, 0, 0)), 2 * math.atan2(math.hypot(*orn[:3]), abs(orn[3]))


def check(world):
    """Returns (violations as lines, grasps compared, worst (metres, radians)).

    Nothing to compare for a plan densified from its knots: its object poses come from the
    grasps (world.World)."""
    plan, c = world.plan, world.client
    if not plan.has_samples or plan.format != "hcsp-plan/2":
        return [], 0, (0.0, 0.0)
    lines, compared, worst = [], 0, (0.0, 0.0)
    for mv in plan.extra["moves"]:
        k = next((k for k, t in enumerate(plan.times) if t >= mv.grasp_t), None)
        if k is None or plan.times[k] >= mv.release_t:
            continue  # no sample falls inside this hold
        tcp = world.tcp_at(mv.robot, plan.q[k][mv.robot])
        inv = p.invertTransform(tcp[0], tcp[1], physicsClientId=c)
        obj = plan.objects[k][mv.object]
        rel = p.multiplyTransforms(inv[0], inv[1], obj[0], obj[1], physicsClientId=c)
        dp, da = _difference(c, mv.grasp, rel)
        compared += 1
        worst = (max(worst[0], dp), max(worst[1], da))
        if dp > POSITION_TOLERANCE or da > ANGLE_TOLERANCE:
            robot, name = plan.robots[mv.robot].name, plan.movable[mv.object].name
            lines.append(
                f"grasp: t = {plan.times[k]:.4f} s: actions[{mv.transit}].grasp (robot {robot} "
                f"grasping object {name}) and the samples' object pose in PyBullet's "
                f"{robot}.{plan.robots[mv.robot].gripper_link} frame differ by "
                f"{dp * 1000:.2f} mm / {math.degrees(da):.2f} deg (allowed "
                f"{POSITION_TOLERANCE * 1000:.0f} mm / {math.degrees(ANGLE_TOLERANCE):.1f} deg)")
        if world.shown is not None:
            world.restore(mv.robot)
    return lines, compared, worst
