#!/usr/bin/env python3
"""ROS-shaped export of a plan: one trajectory_msgs/JointTrajectory per robot, as YAML.

    joint_trajectory.py PLAN.json [--out DIR] [--every K]

PLAN.json is an hcsp-plan/2 file (``refine solve ... --json PLAN.json``) or an older
hcsp-plan/1 one. For each robot it writes DIR/<robot>.yaml (DIR defaults to the plan's folder)
with the fields of trajectory_msgs/msg/JointTrajectory (ROS 2 spelling): ``header`` (frame
``world``), ``joint_names`` (the URDF's, in the plan's order) and ``points``, each with
``positions``, ``velocities`` and ``time_from_start`` ({sec, nanosec}).

- hcsp-plan/2 (checked against docs/hcsp-plan-2.schema.json first): a point at every knot of
  the robot's trajectory, the plan's own waypoints: positions the knot's, time_from_start its
  time, velocities those of the straight segment to the next knot (the plan is linear in joint
  space between knots), zero at the last. Knots whose times round to the same nanosecond (a
  robot stopping at a grasp has two knots 1e-15 s apart) are one point, since time_from_start
  must increase; if their positions differ the plan jumps, and it is refused.
- hcsp-plan/1 (dense samples only): a point every K-th 240 Hz sample (``--every``, default 1),
  and the last sample always; velocities those of the straight motion to the next point.

No ROS installation is needed; ``ros2 topic pub`` or a rosbag writer can read the file as a
message. Exit status 0, or 2 for bad input, with one message naming the file and the field.
"""

import argparse
import json
import os
import sys

import yaml

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import plan_schema  # noqa: E402  (tools/plan_schema.py)

# Positions closer than this across a zero-length segment are the same stop, not a jump.
SAME_POSITION = 1e-9


def _time(t):
    sec = int(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return {"sec": sec, "nanosec": nanosec}


def _points(timed):
    """Points from [(t, q)] in time order: velocities to the next one, zero at the last."""
    points = []
    for n, (t, q) in enumerate(timed):
        if n + 1 < len(timed):
            t2, q2 = timed[n + 1]
            v = [(b - a) / (t2 - t) for a, b in zip(q, q2)]
        else:
            v = [0.0] * len(q)
        points.append({
            "positions": [float(x) for x in q],
            "velocities": v,
            "time_from_start": _time(t),
        })
    return points


def _message(joints, points):
    return {
        "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "world"},
        "joint_names": list(joints),
        "points": points,
    }


def _knots(robot, r):
    """A /2 robot's knots with those at the same nanosecond collapsed into one."""
    out = []
    for k, knot in enumerate(robot["trajectory"]):
        t, q = knot["t"], knot["q"]
        where = f"robots[{r}].trajectory[{k}]"
        if len(q) != len(robot["joints"]):
            raise ValueError(f"{where}.q: {len(q)} values for {len(robot['joints'])} joints")
        if out and t < out[-1][0]:
            raise ValueError(f"{where}.t = {t} is before the knot before it ({out[-1][0]})")
        if out and _time(t) == _time(out[-1][0]):
            jump = max(abs(a - b) for a, b in zip(q, out[-1][1]))
            if jump > SAME_POSITION:
                raise ValueError(f"{where}: the robot jumps by {jump:g} in {t - out[-1][0]:g} s "
                                 f"(from the knot before it)")
            continue  # the same stop: the segment between them has no length
        out.append((t, q))
    if not out:
        raise ValueError(f"robots[{r}].trajectory: no knots")
    return out


def trajectories(plan, every=None):
    """Per robot (name, message dict) from an hcsp-plan/2 or /1 document."""
    fmt = plan.get("format") if isinstance(plan, dict) else None
    if fmt == "hcsp-plan/2":
        if every is not None:
            raise ValueError("--every is for hcsp-plan/1's samples: an hcsp-plan/2 plan is "
                             "written at its knots")
        plan_schema.check(plan)
        return [(robot["name"], _message(robot["joints"], _points(_knots(robot, r))))
                for r, robot in enumerate(plan["robots"])]
    if fmt != "hcsp-plan/1":
        raise ValueError(f"format: not an hcsp-plan/2 or /1 file (format {fmt!r})")
    every = 1 if every is None else every
    if every < 1:
        raise ValueError(f"--every must be at least 1, not {every}")
    samples = plan["samples"]
    if not samples:
        raise ValueError("samples: the plan has no samples")
    keep = list(range(0, len(samples), every))
    if keep[-1] != len(samples) - 1:
        keep.append(len(samples) - 1)
    return [(robot["name"],
             _message(robot["joints"],
                      _points([(samples[k]["t"], samples[k]["q"][r]) for k in keep])))
            for r, robot in enumerate(plan["robots"])]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plan", help="an hcsp-plan/2 (or /1) JSON file (refine solve --json)")
    ap.add_argument("--out", help="folder for <robot>.yaml (default: the plan's folder)")
    ap.add_argument("--every", type=int, default=None,
                    help="hcsp-plan/1 only: write every K-th 240 Hz sample (default 1), the "
                         "last one always")
    args = ap.parse_args(argv)
    try:
        with open(args.plan, encoding="utf-8") as f:
            plan = json.load(f)
        written = trajectories(plan, args.every)
    except OSError as e:
        print(f"joint_trajectory: {args.plan}: cannot read: {e.strerror}", file=sys.stderr)
        return 2
    except json.JSONDecodeError as e:
        print(f"joint_trajectory: {args.plan}: not valid JSON: {e}", file=sys.stderr)
        return 2
    except (ValueError, plan_schema.SchemaError) as e:
        print(f"joint_trajectory: {args.plan}: {e}", file=sys.stderr)
        return 2
    except (KeyError, IndexError, TypeError) as e:
        # hcsp-plan/1 has no schema: a missing or malformed field ends here.
        print(f"joint_trajectory: {args.plan}: not a well-formed hcsp-plan/1 file "
              f"({type(e).__name__}: {e})", file=sys.stderr)
        return 2
    folder = args.out or os.path.dirname(os.path.abspath(args.plan))
    os.makedirs(folder, exist_ok=True)
    for name, message in written:
        path = os.path.join(folder, f"{name}.yaml")
        with open(path, "w", encoding="utf-8") as f:
            f.write(f"# trajectory_msgs/msg/JointTrajectory for robot {name}, from {args.plan}\n")
            yaml.safe_dump(message, f, default_flow_style=None, sort_keys=False)
        print(f"{path}: {len(message['points'])} points, {len(message['joint_names'])} joints")
    return 0


if __name__ == "__main__":
    sys.exit(main())
