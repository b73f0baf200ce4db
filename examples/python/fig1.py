#!/usr/bin/env python3
"""Fig. 1 from Python: solve it, draw the Gantt chart of the actions, replay it in PyBullet.

    python examples/python/fig1.py [--seed N] [--out DIR]

Needs the hcsp package (`pip install ./crates/hcsp-py`), matplotlib, and pybullet for the
replay (the venv `cargo xtask pybullet` makes has it). Writes DIR/fig1.json (hcsp-plan/2) and
DIR/gantt.png, then runs tools/pybullet/replay.py --check on the plan headless; exits non-zero
if any step fails. CI runs it.
"""

import argparse
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")  # headless: a file, never a window
import matplotlib.pyplot as plt  # noqa: E402

import hcsp  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def gantt(plan, path):
    """One row per robot, a bar per action (transits light, transfers dark), labelled with
    the object; the makespan as a line."""
    robots = plan.problem.robots
    fig, ax = plt.subplots(figsize=(10, 1 + 0.6 * len(robots)))
    for a in plan.actions():
        row = robots.index(a["robot"])
        colour = "#9ecae1" if a["kind"] == "transit" else "#3182bd"
        ax.barh(row, a["end"] - a["start"], left=a["start"], color=colour, edgecolor="white")
        ax.text((a["start"] + a["end"]) / 2, row, a["object"], ha="center", va="center",
                fontsize=8, color="black" if a["kind"] == "transit" else "white")
    ax.axvline(plan.makespan_s, color="black", linewidth=1)
    ax.set_yticks(range(len(robots)), robots)
    ax.invert_yaxis()
    ax.set_xlabel("time (s)")
    ax.set_title(f"{plan.problem.name}: makespan {plan.makespan_s:.1f} s "
                 f"({plan.makespan_steps} steps); light: transit, dark: transfer")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "examples"))
    args = ap.parse_args(argv)
    os.makedirs(args.out, exist_ok=True)

    problem = hcsp.load(os.path.join(ROOT, "fixtures", "fig1.ron"))
    plan = problem.solve(seed=args.seed, time_limit=120.0)
    print(f"{problem.name}: makespan {plan.makespan_s:.2f} s = {plan.makespan_steps} steps, "
          f"planned in {plan.stats['planning_time_s']:.2f} s")

    json_path = os.path.join(args.out, "fig1.json")
    plan.save_json(json_path)
    png = os.path.join(args.out, "gantt.png")
    gantt(plan, png)
    print(f"wrote {json_path} and {png}")

    replay = os.path.join(ROOT, "tools", "pybullet", "replay.py")
    return subprocess.run([sys.executable, replay, json_path, "--check"]).returncode


if __name__ == "__main__":
    sys.exit(main())
