#!/usr/bin/env python3
"""Replay an hcsp-plan/1 or /2 plan (``refine solve ... --json PLAN.json``) in PyBullet.

    replay.py PLAN.json [--gui] [--check] [--frames DIR] [--every K]

Kinematic replay: robots come from their URDFs, objects from the JSON shapes,
and every sample sets joint states and object poses (physics is never
stepped); a /2 plan without samples is densified at 240 Hz from its knots first (dense.py).
``--check`` runs PyBullet's own collision, hold and limit checks at
every sample and exits 1 if anything is wrong (see check.py for the rules; a /2 plan with
samples also has its grasps compared with them, grasps.py);
``--frames DIR`` renders PNGs with the CPU renderer plus a contact sheet;
``--gui`` plays the plan in PyBullet's window.

Exit status: 0 all good, 1 the check found violations, 2 bad input.
See tools/pybullet/README.md.
"""

import argparse
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import world as worldmod  # noqa: E402  (first: it imports pybullet quietly)
import check  # noqa: E402
import grasps  # noqa: E402
import plan as planfile  # noqa: E402

p = worldmod.p


def parse_args(argv):
    ap = argparse.ArgumentParser(
        prog="replay.py", description="Replay and cross-check an hcsp-plan/1 or /2 plan in PyBullet.")
    ap.add_argument("plan", metavar="PLAN.json", help="the plan (refine solve --json)")
    ap.add_argument("--check", action="store_true",
                    help="check collisions, holds and limits at every sample; exit 1 on any "
                         "violation")
    ap.add_argument("--frames", metavar="DIR",
                    help="render PNG frames (TinyRenderer) and DIR/contact_sheet.png")
    ap.add_argument("--every", metavar="K", type=int, default=240,
                    help="render (or, with --gui, show) every K-th sample (default 240 = 1 s)")
    ap.add_argument("--sheet-frames", metavar="N", type=int, default=12,
                    help="frames on the contact sheet (default 12)")
    ap.add_argument("--gui", action="store_true", help="play the plan in PyBullet's window")
    ap.add_argument("--speed", type=float, default=1.0,
                    help="--gui playback speed, 1 = real time (default 1)")
    ap.add_argument("--link-tolerance", metavar="M", type=float, default=0.0,
                    help="penetration (m) a robot link may have before it counts as a collision "
                         "(default 0: touching is a collision)")
    ap.add_argument("--object-tolerance", metavar="M", type=float,
                    default=check.OBJECT_TOLERANCE,
                    help="penetration (m) allowed between two objects (default 0.002)")
    ap.add_argument("--clearance-every", metavar="K", type=int, default=0,
                    help="with --check, also measure the closest approach of every pair of "
                         "bodies (getClosestPoints, up to 5 cm) every K samples")
    ap.add_argument("--quiet", action="store_true", help="no progress on stderr")
    args = ap.parse_args(argv)
    if args.every < 1:
        ap.error("--every must be at least 1")
    if args.clearance_every < 0:
        ap.error("--clearance-every must be non-negative")
    if args.sheet_frames < 1:
        ap.error("--sheet-frames must be at least 1")
    if not (args.speed > 0 and math.isfinite(args.speed)):
        ap.error("--speed must be a positive number")
    for name in ("link_tolerance", "object_tolerance"):
        v = getattr(args, name)
        if not (v >= 0 and math.isfinite(v)):
            ap.error(f"--{name.replace('_', '-')} must be a non-negative number")
    if not (args.check or args.frames or args.gui):
        args.check = True  # the useful default
    return args


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    log = (lambda *a: None) if args.quiet else (lambda *a: print(*a, file=sys.stderr))
    try:
        t0 = time.perf_counter()
        plan = planfile.load(args.plan)
        made = "" if plan.has_samples else ", densified from the knots"
        log(f"replay: {args.plan}: {plan.format}, {len(plan.robots)} robots, "
            f"{len(plan.fixed)} fixed, {len(plan.movable)} movable, {len(plan.times)} samples "
            f"(makespan {plan.makespan:.2f} s{made}), read in {time.perf_counter() - t0:.1f} s")
    except planfile.PlanError as e:
        print(f"replay: {e}", file=sys.stderr)
        return 2

    status = 0
    client = worldmod.connect()
    try:
        try:
            world = worldmod.World(plan, client, visuals=bool(args.frames))
        except worldmod.WorldError as e:
            print(f"replay: {args.plan}: {e}", file=sys.stderr)
            return 2
        if args.check:
            status = max(status, run_check(world, args, log))
        if args.frames:
            import render  # numpy and Pillow are needed only here

            t0 = time.perf_counter()
            sheet = render.render(world, args.frames, args.every, args.sheet_frames)
            log(f"replay: frames in {args.frames} ({time.perf_counter() - t0:.1f} s), "
                f"contact sheet {sheet}")
    finally:
        p.disconnect(client)
    if args.gui and not play_gui(plan, args):
        return max(status, 2)
    return status


def run_check(world, args, log):
    opts = check.Options(link_tolerance=args.link_tolerance,
                         object_tolerance=args.object_tolerance,
                         clearance_every=args.clearance_every)
    t0 = time.perf_counter()

    def progress(k, n):
        log(f"replay: checked {k}/{n} samples ({time.perf_counter() - t0:.0f} s)")

    report = check.run(world, opts, None if args.quiet else progress)
    grasp_lines, compared, (gp, ga) = grasps.check(world)
    elapsed = time.perf_counter() - t0
    for v in report.violations:
        print(v)
    for line in grasp_lines:
        print(line)
    print("deepest contacts of pairs that must not touch (Bullet's contact points: "
          "touching or nearly; --clearance-every K measures gaps):")
    for cls in sorted(report.closest):
        d, t, what = report.closest[cls]
        print(f"  {cls:20s} {d * 1000:8.3f} mm at t = {t:.4f} s ({what})")
    if report.clearance:
        print(f"clearances every {args.clearance_every} samples (getClosestPoints, up to 5 cm):")
        for cls in sorted(report.clearance):
            d, t, what = report.clearance[cls]
            print(f"  {cls:20s} {d * 1000:8.3f} mm at t = {t:.4f} s ({what})")
    dp, da = report.max_meet_error
    print(f"grasps and releases: gripper off the rest pose by at most {dp * 1000:.4f} mm, "
          f"{math.degrees(da):.4f} deg at the instant; the nearest sample jumps by at most "
          f"{report.max_sample_jump[0] * 1000:.2f} mm, {math.degrees(report.max_sample_jump[1]):.2f} deg")
    dp, da = report.max_hold_drift
    print(f"largest drift of a held object in its gripper: {dp * 1000:.4f} mm, "
          f"{math.degrees(da):.4f} deg")
    if report.unconfirmed:
        print(f"{report.unconfirmed} cached contact point(s) not confirmed by getClosestPoints "
              f"(ignored)")
    if compared:
        print(f"grasps against the samples: {compared} compared, the document's grasp and "
              f"PyBullet's gripper frame inverted times the sample's object pose at most "
              f"{gp * 1000:.4f} mm, {math.degrees(ga):.4f} deg apart")
    failures = len(report.violations) + len(grasp_lines)
    verdict = "PASS" if failures == 0 else f"FAIL ({failures} violations)"
    print(f"check: {verdict}: {report.samples} samples, {report.contact_points} contact points, "
          f"{elapsed:.1f} s")
    return 0 if failures == 0 else 1


def play_gui(plan, args):
    """Plays the plan in PyBullet's window until the window is closed. False (and a message)
    if no window could be opened, so that the caller exits non-zero."""
    client = worldmod.connect(p.GUI)
    if client < 0:
        print("replay: could not open PyBullet's window (no display?)", file=sys.stderr)
        return False
    world = worldmod.World(plan, client, visuals=True)
    (x0, y0), (x1, y1) = world.bounds()
    p.resetDebugVisualizerCamera(max(x1 - x0, y1 - y0), 0.0, -55.0,
                                 [(x0 + x1) / 2, (y0 + y1) / 2, 0.3], physicsClientId=client)
    step = args.every if args.every != 240 else 4  # smooth by default
    try:
        while p.isConnected(client):
            label = -1
            for k in range(0, len(plan.times), step):
                start = time.perf_counter()
                world.show(k)
                label = p.addUserDebugText(f"t = {plan.times[k]:.2f} s", [x0, y0, 1.5],
                                           textSize=1.5, replaceItemUniqueId=label,
                                           physicsClientId=client)
                pause = step * plan.dt / args.speed - (time.perf_counter() - start)
                if pause > 0:
                    time.sleep(pause)
            time.sleep(1.0)
    except p.error:
        pass  # the window was closed
    return True


if __name__ == "__main__":
    sys.exit(main())
