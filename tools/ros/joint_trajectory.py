#!/usr/bin/env python3
"""ROS-shaped export of a plan: one trajectory_msgs/JointTrajectory per robot, as YAML.

    joint_trajectory.py PLAN.json [--out DIR] [--every K]

PLAN.json is an hcsp-plan/1 file (``refine solve ... --json PLAN.json``). For each robot it
writes DIR/<robot>.yaml (DIR defaults to the plan's folder) with the fields of
trajectory_msgs/msg/JointTrajectory (ROS 2 spelling): ``header`` (frame ``world``),
``joint_names`` (the URDF's, in the plan's order) and ``points``, each with ``positions``,
``velocities`` and ``time_from_start`` ({sec, nanosec}). A point is written every K-th 240 Hz
sample (default 1: every sample; the plan is exact there), and the last sample always.
Velocities are those of the straight motion to the next written point (the plan is linear
in time between its samples), zero at the last point. No ROS installation is needed;
``ros2 topic pub`` or a rosbag writer can read the file as a message.
"""

import argparse
import json
import os
import sys

import yaml


def trajectories(plan, every=1):
    """Per robot (name, message dict) from an hcsp-plan/1 document."""
    if plan.get("format") != "hcsp-plan/1":
        raise ValueError(f"not an hcsp-plan/1 file (format {plan.get('format')!r})")
    if every < 1:
        raise ValueError(f"--every must be at least 1, not {every}")
    samples = plan["samples"]
    if not samples:
        raise ValueError("the plan has no samples")
    keep = list(range(0, len(samples), every))
    if keep[-1] != len(samples) - 1:
        keep.append(len(samples) - 1)
    out = []
    for r, robot in enumerate(plan["robots"]):
        points = []
        for n, k in enumerate(keep):
            t = samples[k]["t"]
            q = samples[k]["q"][r]
            if n + 1 < len(keep):
                k2 = keep[n + 1]
                dt = samples[k2]["t"] - t
                q2 = samples[k2]["q"][r]
                v = [(b - a) / dt if dt > 0 else 0.0 for a, b in zip(q, q2)]
            else:
                v = [0.0] * len(q)
            sec = int(t)
            nanosec = int(round((t - sec) * 1e9))
            if nanosec >= 1_000_000_000:
                sec, nanosec = sec + 1, nanosec - 1_000_000_000
            points.append({
                "positions": [float(x) for x in q],
                "velocities": v,
                "time_from_start": {"sec": sec, "nanosec": nanosec},
            })
        message = {
            "header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": "world"},
            "joint_names": list(robot["joints"]),
            "points": points,
        }
        out.append((robot["name"], message))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("plan", help="an hcsp-plan/1 JSON file (refine solve --json)")
    ap.add_argument("--out", help="folder for <robot>.yaml (default: the plan's folder)")
    ap.add_argument("--every", type=int, default=1,
                    help="write every K-th 240 Hz sample (default 1), the last one always")
    args = ap.parse_args(argv)
    try:
        with open(args.plan) as f:
            plan = json.load(f)
        written = trajectories(plan, args.every)
    except (OSError, ValueError, KeyError, IndexError, TypeError) as e:
        print(f"joint_trajectory: {args.plan}: {e}", file=sys.stderr)
        return 2
    folder = args.out or os.path.dirname(os.path.abspath(args.plan))
    os.makedirs(folder, exist_ok=True)
    for name, message in written:
        path = os.path.join(folder, f"{name}.yaml")
        with open(path, "w") as f:
            f.write(f"# trajectory_msgs/msg/JointTrajectory for robot {name}, from {args.plan}\n")
            yaml.safe_dump(message, f, default_flow_style=None, sort_keys=False)
        print(f"{path}: {len(message['points'])} points, {len(message['joint_names'])} joints")
    return 0


if __name__ == "__main__":
    sys.exit(main())
