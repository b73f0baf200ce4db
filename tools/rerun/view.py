#!/usr/bin/env python3
"""Look at a plan in rerun: ``view.py PLAN.json [--save OUT.rrd] [--fps N]``.

PLAN.json is an hcsp-plan/2 file (``refine solve ... --json PLAN.json``, with or without
``--json-samples``) or an older hcsp-plan/1 one. Shown, on a timeline ``time`` in seconds
(a frame every 1/FPS s, default 30, and the makespan): the robots from their URDFs, each
link moved by forward kinematics of the plan's joint values (urdf_fk.py); the fixed objects;
the regions as rectangles; the movable objects, a held one following its gripper; and each
action's start and end as a text event under ``events/<robot>``.

Without ``--save`` it spawns the rerun viewer (it needs a display); with ``--save`` it writes
an .rrd file and opens nothing (``rerun OUT.rrd`` shows it later). Exit status 0; 2 for bad
input, with one message naming the file and the field; 1 if the viewer cannot be spawned.
See tools/rerun/README.md.
"""

import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "pybullet"))

import numpy as np  # noqa: E402
import rerun as rr  # noqa: E402

import dense  # noqa: E402  (tools/pybullet/dense.py: the plan's semantics, pure Python)
import plan as planfile  # noqa: E402  (tools/pybullet/plan.py: reading and checking)
import urdf_fk  # noqa: E402

FIXED_RGBA = (0.62, 0.52, 0.42, 1.0)
REGION_RGBA = (0.2, 0.7, 0.3, 1.0)
MOVABLE_RGBA = [(0.85, 0.2, 0.2, 1.0), (0.2, 0.4, 0.85, 1.0), (0.95, 0.75, 0.1, 1.0),
                (0.6, 0.25, 0.75, 1.0), (0.1, 0.7, 0.7, 1.0), (0.95, 0.5, 0.1, 1.0)]


class ViewError(Exception):
    """The plan does not fit its robot models."""


def frame_times(makespan, fps):
    """Every 1/fps s from 0, and the makespan itself (so the last frame is the plan's end)."""
    ts = [k / fps for k in range(math.floor(makespan * fps + 1e-9) + 1)]
    if makespan - ts[-1] > 1e-9:
        ts.append(makespan)
    return ts


def frames(plan, models, fps):
    """(times, q[k][r], objects[k][m]) at the frame times: /2 from the knots (the objects by
    our FK times the grasps), /1 from the nearest 240 Hz sample."""
    if plan.robots[0].knots is None:  # hcsp-plan/1: samples only
        ts = frame_times(plan.times[-1], fps)
        ks = [min(len(plan.times) - 1, round(t / plan.dt)) for t in ts]
        return ts, [plan.q[k] for k in ks], [plan.objects[k] for k in ks]
    ts = frame_times(max(r.knots[-1][0] for r in plan.robots), fps)
    q = dense.configs(plan.robots, ts)

    def attach(r, qr, grasp):
        robot = plan.robots[r]
        tcp = models[r].poses(dict(zip(robot.joints, qr)))[robot.gripper_link]
        return urdf_fk.pose(tcp @ urdf_fk.matrix(grasp))

    objects = dense.objects([m.pose for m in plan.movable], plan.extra["moves"], ts, q, attach)
    return ts, q, objects


def _rgba8(rgba):
    return [int(round(255 * c)) for c in rgba]


def _shape(kind, params, rgba):
    """The rerun archetype of a plan shape (docs/plan-format.md, SHAPE), centred on the
    entity's origin, cylinder and capsule along z."""
    colours = [_rgba8(rgba)]
    if kind == "box":
        return rr.Boxes3D(half_sizes=[params["half_extents"]], colors=colours, fill_mode="solid")
    if kind == "sphere":
        r = params["radius"]
        return rr.Ellipsoids3D(half_sizes=[[r, r, r]], colors=colours, fill_mode="solid")
    h = params["half_height"]
    if kind == "cylinder":
        return rr.Cylinders3D(lengths=[2 * h], radii=[params["radius"]], colors=colours,
                              fill_mode="solid")
    # rerun's capsule runs from its origin along +z: centre it.
    return rr.Capsules3D(lengths=[2 * h], radii=[params["radius"]], translations=[[0, 0, -h]],
                         colors=colours)


def _visual(v):
    colours = [_rgba8(v.rgba)]
    if v.kind == "box":
        return rr.Boxes3D(half_sizes=[v.size], colors=colours, fill_mode="solid")
    if v.kind == "sphere":
        r = v.size[0]
        return rr.Ellipsoids3D(half_sizes=[[r, r, r]], colors=colours, fill_mode="solid")
    return rr.Cylinders3D(lengths=[v.size[1]], radii=[v.size[0]], colors=colours,
                          fill_mode="solid")


def _transform(pose):
    return rr.Transform3D(translation=pose[0], quaternion=rr.Quaternion(xyzw=pose[1]))


def _send_poses(path, time_column, poses):
    """A pose per frame at ``path`` (one columnar send, not a log call per frame)."""
    rr.send_columns(path, indexes=[time_column],
                    columns=rr.Transform3D.columns(
                        translation=np.array([p[0] for p in poses]),
                        quaternion=np.array([p[1] for p in poses])))


def load_models(plan):
    models = []
    for i, robot in enumerate(plan.robots):
        try:
            model = urdf_fk.Robot(robot.urdf)
        except urdf_fk.UrdfError as e:
            raise ViewError(f"robots[{i}].urdf: {e}") from None
        missing = [j for j in robot.joints if j not in model.joint_names]
        if missing:
            raise ViewError(f"robots[{i}].joints: {missing} are not joints of {robot.urdf}")
        if robot.gripper_link not in model.links:
            raise ViewError(f"robots[{i}].gripper_link: {robot.gripper_link!r} is not a link "
                            f"of {robot.urdf}")
        models.append(model)
    return models


def log_plan(plan, models, fps):
    """Logs everything to the current recording; returns (frames, span in s)."""
    rr.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    for f in plan.fixed:
        path = f"world/fixed/{f.name}"
        rr.log(path, _transform(f.pose), _shape(*f.shape, FIXED_RGBA), static=True)
    for g in plan.regions:
        (hx, hy), z = g.half_extents, 0.002  # just above the surface it lies on
        corners = [[-hx, -hy, z], [hx, -hy, z], [hx, hy, z], [-hx, hy, z], [-hx, -hy, z]]
        rr.log(f"world/regions/{g.name}", _transform(g.pose),
               rr.LineStrips3D([corners], colors=[_rgba8(REGION_RGBA)], radii=[0.01],
                               labels=[g.name]), static=True)

    ts, q, objects = frames(plan, models, fps)
    time_column = rr.TimeColumn("time", duration=ts)
    for r, (robot, model) in enumerate(zip(plan.robots, models)):
        link_poses = [model.poses(dict(zip(robot.joints, qk[r]))) for qk in q]
        for link, visuals in model.links.items():
            if not visuals:
                continue  # frames only (world, base_x_link...): nothing to see
            path = f"world/robots/{robot.name}/{link}"
            _send_poses(path, time_column, [urdf_fk.pose(lp[link]) for lp in link_poses])
            for i, v in enumerate(visuals):
                rr.log(f"{path}/visual_{i}", _transform(urdf_fk.pose(v.origin)), _visual(v),
                       static=True)
    for m, thing in enumerate(plan.movable):
        path = f"world/objects/{thing.name}"
        rr.log(path, _shape(*thing.shape, MOVABLE_RGBA[m % len(MOVABLE_RGBA)]), static=True)
        _send_poses(path, time_column, [row[m] for row in objects])

    for a in plan.actions:
        if a.kind == "transit":
            start, end = f"transit to {a.object}", f"grasps {a.object}"
        else:
            start, end = f"transfer of {a.object}", f"places {a.object}"
        for t, text in ((a.start, start), (a.end, end)):
            rr.set_time("time", duration=t)
            rr.log(f"events/{a.robot}", rr.TextLog(f"{a.robot}: {text} (t = {t:.2f} s)"))
    return len(ts), ts[-1]


def main(argv=None):
    ap = argparse.ArgumentParser(prog="view.py", description="Look at a plan in rerun.")
    ap.add_argument("plan", metavar="PLAN.json", help="an hcsp-plan/2 or /1 file")
    ap.add_argument("--save", metavar="OUT.rrd",
                    help="write the recording to OUT.rrd instead of spawning the viewer")
    ap.add_argument("--fps", type=float, default=30.0, help="frames per second (default 30)")
    args = ap.parse_args(argv)
    if not (args.fps > 0 and math.isfinite(args.fps)):
        ap.error("--fps must be a positive number")
    try:
        plan = planfile.load(args.plan)
        models = load_models(plan)
    except (planfile.PlanError, ViewError) as e:
        print(f"view: {e}" if str(e).startswith(args.plan) else f"view: {args.plan}: {e}",
              file=sys.stderr)
        return 2
    rr.init("hcsp-plan", spawn=False)
    if args.save:
        if os.path.abspath(args.save) == os.path.abspath(args.plan):
            print(f"view: --save {args.save} is the plan itself", file=sys.stderr)
            return 2
        try:
            rr.save(args.save)
        except RuntimeError as e:
            print(f"view: --save {args.save}: {str(e).splitlines()[0]}", file=sys.stderr)
            return 2
    else:
        if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY")
                                                      or os.environ.get("WAYLAND_DISPLAY")):
            # The spawned viewer would die at once and the recording go nowhere.
            print("view: no display for the rerun viewer (DISPLAY and WAYLAND_DISPLAY unset); "
                  "--save OUT.rrd writes a file instead", file=sys.stderr)
            return 1
        # The viewer binary comes with rerun-sdk, beside this Python (a venv's bin/), which
        # need not be on PATH.
        beside = os.path.join(os.path.dirname(sys.executable), "rerun")
        try:
            rr.spawn(executable_path=beside if os.path.isfile(beside) else None,
                     hide_welcome_screen=True)
        except RuntimeError as e:
            print(f"view: cannot spawn the rerun viewer ({str(e).splitlines()[0]}); "
                  f"--save OUT.rrd writes a file instead", file=sys.stderr)
            return 1
    n, span = log_plan(plan, models, args.fps)
    skipped = sum(m.skipped for m in models)
    note = f"; {skipped} mesh visuals not shown" if skipped else ""
    where = args.save if args.save else "the viewer"
    rr.disconnect()
    print(f"view: {args.plan}: {len(plan.robots)} robots, {len(plan.movable)} objects, "
          f"{len(plan.regions)} regions, {n} frames over {span:.2f} s to {where}{note}",
          file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
