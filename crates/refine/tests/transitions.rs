//! Step 2 alone: grasps, base poses and IK for every transit–transfer pair,
//! checked here against FK and geom directly.

use geom::{Attachment, Checker, ObjectFilter, RobotState};
use hcsp_core::{ActionKind, ConstraintKind, Pose};
use kin::Scenario;
use refine::placements::{self, PlacementOptions, PlacementRequest};
use refine::transitions::{self, TransitionOptions, TransitionRequest};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn run(
    scenario: &Scenario,
    seed: u64,
) -> (
    placements::Placements,
    Result<transitions::Transitions, Box<transitions::TransitionFailure>>,
) {
    let (placed, out, _) = run_with_discards(scenario, seed, 0);
    (placed, out)
}

/// Steps 1 and 2, where a Step-2 failure that names a Step-1 placement sample
/// discards that sample and re-runs Step 1 (the informed backtracking the
/// orchestrator will do), at most `backtracks` times.
fn run_with_discards(
    scenario: &Scenario,
    seed: u64,
    backtracks: usize,
) -> (
    placements::Placements,
    Result<transitions::Transitions, Box<transitions::TransitionFailure>>,
    usize,
) {
    run_with_options(scenario, seed, backtracks, TransitionOptions::default())
}

/// Step 1 with the default options and the `discarded` samples left out.
fn step1(
    scenario: &Scenario,
    seed: u64,
    discarded: &BTreeSet<placements::SampleRef>,
) -> placements::Placements {
    placements::solve(
        scenario,
        &PlacementRequest {
            seed,
            options: PlacementOptions::default(),
            discarded,
            required: &[],
        },
    )
    .expect("placements")
}

/// [`run_with_discards`] with Step 2's options given.
fn run_with_options(
    scenario: &Scenario,
    seed: u64,
    backtracks: usize,
    options: TransitionOptions,
) -> (
    placements::Placements,
    Result<transitions::Transitions, Box<transitions::TransitionFailure>>,
    usize,
) {
    let mut discarded = BTreeSet::new();
    let attempts = BTreeMap::new();
    let mut used = 0;
    loop {
        let placed = step1(scenario, seed, &discarded);
        let request = TransitionRequest {
            seed,
            options: options.clone(),
            placements: &placed,
            attempts: &attempts,
        };
        let out = transitions::solve(scenario, &request);
        match &out {
            Err(e) if used < backtracks => {
                let sample = e.placement.expect("a placement to discard");
                assert!(
                    discarded.insert(sample),
                    "the same sample is never blamed twice"
                );
                used += 1;
            }
            _ => return (placed, out, used),
        }
    }
}

/// Re-checks every transition configuration without Step 2's code: the TCP
/// holds the object where Step 1 says it is, and the robot (holding it) is
/// free of the fixed scene and of the other objects at their poses then.
fn check(scenario: &Scenario, placed: &placements::Placements, t: &transitions::Transitions) {
    let p = scenario.problem();
    for a in p.plan.action_ids() {
        let action = p.plan.action(a);
        let q = t.configs[&a];
        let transit = if action.kind == ActionKind::Transit {
            a
        } else {
            p.plan.partner(a).expect("partner")
        };
        let grasp = t.grasps[&transit];
        let model = scenario.model(action.robot);
        let object_pose: Pose = match action.kind {
            ActionKind::Transit => {
                placed
                    .occupancies
                    .iter()
                    .find(|o| o.removed_by == Some(a))
                    .expect("stay")
                    .pose
            }
            ActionKind::Transfer => placed.pose(a).expect("placement"),
        };
        let held_at = model.tcp_pose(&q) * grasp.tcp_from_object;
        let err = (held_at.translation.vector - object_pose.translation.vector).norm();
        let angle = held_at.rotation.angle_to(&object_pose.rotation);
        // Inside the validator's Hold tolerances, which it applies at the object's frame:
        // IK's tolerances apply at the tcp, the grasp's lever arm adds to the position, and
        // the hand holds the object LineOptions::support_clearance above where it rests.
        let lines = transitions::LineOptions::default();
        assert!(
            err <= lines.support_clearance + 0.4 * refine::validate::HOLD_POSITION_TOLERANCE
                && err < 0.9 * refine::validate::HOLD_POSITION_TOLERANCE
                && angle <= 0.25 * refine::validate::HOLD_ANGLE_TOLERANCE,
            "{}: grasp misses by {err} m, {angle} rad",
            p.describe_action(a)
        );
        // ... and clear of the support it rests on: a held object is part of the robot.
        let region = p.region(action.to);
        match region.contains(&p.object(action.object).shape, &held_at, 1e-9) {
            Err(hcsp_core::ContainViolation::NotResting(gap)) => assert!(
                gap > 0.0 && gap < 2.0 * lines.support_clearance,
                "{}: held {gap} m above its support",
                p.describe_action(a)
            ),
            other => panic!(
                "{}: held touching its support: {other:?}",
                p.describe_action(a)
            ),
        }
        // The straight approach ends and the straight retreat starts at the configuration,
        // in steps no longer than LineOptions says, over the distances it says.
        let line = &t.lines[&a];
        assert_eq!(line.approach.last(), Some(&q.arm));
        assert_eq!(line.retreat.first(), Some(&q.arm));
        for path in [&line.approach, &line.retreat] {
            for w in path.windows(2) {
                let jump = (0..7)
                    .map(|j| (w[0].0[j] - w[1].0[j]).abs())
                    .fold(0.0, f64::max);
                assert!(
                    jump <= lines.max_joint_step,
                    "{}: {jump} rad",
                    p.describe_action(a)
                );
            }
            let tcp = |arm: &hcsp_core::ArmConfig| {
                model
                    .tcp_pose(&hcsp_core::RobotConfig {
                        base: q.base,
                        arm: *arm,
                    })
                    .translation
                    .vector
            };
            let length = (tcp(&path[0]) - tcp(&path[path.len() - 1])).norm();
            let lift = (action.kind == ActionKind::Transit) == std::ptr::eq(path, &line.retreat);
            let want = if lift {
                lines.lift_height
            } else {
                lines.approach_distance
            };
            assert!(
                (length - want).abs() < 1e-3,
                "{}: {length} m",
                p.describe_action(a)
            );
        }
        assert!(p.robot(action.robot).base_limits.contains(&q.base));
        model.arm_within_limits(&q.arm).expect("joint limits");
        let mut links = vec![Pose::identity(); model.link_count()];
        model.fk(&q, &mut links);
        let held = Attachment {
            object: action.object,
            shape: p.object(action.object).shape,
            link: model.tcp_link(),
            link_from_object: grasp.tcp_from_object,
        };
        let state = RobotState {
            geometry: scenario.geometry(action.robot),
            link_poses: &links,
            held: Some(&held),
        };
        let mut layout = scenario.initial_layout().clone();
        for m in p.movable_ids() {
            layout.remove(m);
        }
        for (m, pose) in &placed.obstacles[&a].movable {
            layout.set_pose(*m, pose);
        }
        let mut checker = Checker::new();
        assert_eq!(
            checker.self_collision(&state),
            None,
            "{}",
            p.describe_action(a)
        );
        assert_eq!(
            checker.robot_vs_world(&state, scenario.scene(), &layout, ObjectFilter::All),
            None,
            "{}",
            p.describe_action(a)
        );
    }
}

#[test]
fn fig1_gets_grasping_and_placing_configurations_for_every_pair() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    // Most uniformly drawn cabinet placements cannot be reached through the
    // cabinet's open front (their yaw leaves no grasp that enters it), so
    // Step 2 sends placement samples back to Step 1 until one works. (Seed 3
    // needs more than discarding the transfer's own samples: the orchestrator
    // of issue 4 will also blame the objects in the way.)
    for seed in 1..=2 {
        let (placed, out, backtracks) = run_with_discards(&s, seed, 200);
        let t = out.unwrap_or_else(|e| panic!("seed {seed} after {backtracks} backtracks: {e}"));
        assert_eq!(t.configs.len(), s.problem().plan.actions().len());
        assert_eq!(t.grasps.len(), 8);
        assert!(t.stats.ik_calls > 0);
        check(&s, &placed, &t);
    }
}

/// Robot `r`'s base travel through its transition configurations, from its start, at the
/// velocity limits (straight lines, the slowest of x, y and yaw; recomputed here, not with
/// Step 2's cost code).
fn base_travel(scenario: &Scenario, t: &transitions::Transitions, r: usize) -> f64 {
    let p = scenario.problem();
    let robot = hcsp_core::RobotId::new(r);
    let v = scenario.model(robot).velocity_limits();
    let mut at = p.robot(robot).start.base;
    let mut total = 0.0;
    for a in p.plan.sequence(robot) {
        let b = t.configs[a].base;
        let dyaw = (b.yaw - at.yaw + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        total += ((b.x - at.x).abs() / v[0])
            .max((b.y - at.y).abs() / v[1])
            .max(dyaw.abs() / v[2]);
        at = b;
    }
    total
}

#[test]
fn fig1_choosing_among_candidates_shortens_the_robots_travel() {
    // Step 2 keeps the cheapest of `candidates` feasible pairs (straight-line duration of the
    // robot's work around them); taking the first (1) is Step 2 without that choice. The
    // robots' base travel through their transition configurations is shorter with the choice,
    // by at least a twentieth (one robot's may be longer: the choice also keeps robots apart).
    // (Measured with the straight approach and retreat of issue 15: seed 2 6.8 % shorter, 78.5
    // against 84.2 s; before them it was more than a tenth on both seeds.)
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    for seed in 1..=2 {
        let first = TransitionOptions {
            candidates: 1,
            ..TransitionOptions::default()
        };
        let (_, one, _) = run_with_options(&s, seed, 200, first);
        let (placed, best, _) = run_with_discards(&s, seed, 200);
        let (one, best) = (one.expect("first"), best.expect("best"));
        check(&s, &placed, &best);
        let travel = |t: &transitions::Transitions| -> Vec<f64> {
            (0..3).map(|r| base_travel(&s, t, r)).collect()
        };
        let (a, b) = (travel(&one), travel(&best));
        let (ta, tb) = (a.iter().sum::<f64>(), b.iter().sum::<f64>());
        assert!(
            tb < 0.95 * ta,
            "seed {seed}: travel {b:.1?} s with the choice, {a:.1?} s without"
        );
    }
}

#[test]
fn single_gets_its_pair_and_is_deterministic() {
    let s = Scenario::load(fixture("single.ron")).expect("single");
    let (placed, a) = run(&s, 9);
    let a = a.expect("transitions");
    check(&s, &placed, &a);
    let (_, b) = run(&s, 9);
    assert_eq!(a.configs, b.expect("again").configs);
}

#[test]
fn an_unreachable_object_is_a_kin_failure_naming_the_action() {
    // Keep the robot's base far from table "a": nothing there can be reached.
    let path = fixture("single.ron");
    let src = std::fs::read_to_string(&path)
        .expect("read")
        .replace(
            "base_limits: (x: (-2.6, 2.6), y: (-2.6, 2.6))",
            "base_limits: (x: (0.5, 2.6), y: (-2.6, 2.6))",
        )
        .replace(
            "start: (base: (0.0, -1.5, 1.5708))",
            "start: (base: (1.0, -1.5, 1.5708))",
        );
    let s = Scenario::new(
        hcsp_core::Problem::from_ron_str(&src, &path).expect("problem"),
        &path,
    )
    .expect("scenario");
    let (_, out) = run(&s, 1);
    let e = out.expect_err("unreachable");
    assert_eq!(e.cause.constraint, ConstraintKind::Kin, "{e}");
    assert_eq!(
        e.cause.action,
        Some(s.problem().plan.sequence(hcsp_core::RobotId::new(0))[0])
    );
    assert!(e.detail.contains("r1 action 0"), "{}", e.detail);
    assert_eq!(e.placement, None, "the initial pose is not a Step-1 sample");
}

/// Steps 1 and 2 look at their deadline between transfers and between pairs:
/// one already passed stops them before any work, as a time-out (no cause to
/// backtrack on, no sample to blame); one far off changes nothing.
#[test]
fn a_passed_deadline_stops_steps_1_and_2_as_a_time_out() {
    let s = Scenario::load(fixture("single.ron")).expect("scenario");
    let (discarded, attempts) = (BTreeSet::new(), BTreeMap::new());
    let step1 = |deadline| {
        placements::solve(
            &s,
            &PlacementRequest {
                seed: 1,
                options: PlacementOptions {
                    deadline: hcsp_core::Deadline::from(deadline),
                    ..PlacementOptions::default()
                },
                discarded: &discarded,
                required: &[],
            },
        )
    };
    let past = Some(std::time::Instant::now());
    let later = Some(std::time::Instant::now() + std::time::Duration::from_secs(3600));
    let f = step1(past).expect_err("the deadline has passed");
    assert!(f.timed_out, "{f}");
    assert_eq!(f.stats.samples, 0, "stopped before the first transfer");
    assert!(f.detail.contains("deadline"), "{f}");
    let placed = step1(None).expect("placements");
    assert_eq!(step1(later).expect("placements").chosen, placed.chosen);

    let step2 = |deadline| {
        transitions::solve(
            &s,
            &TransitionRequest {
                seed: 1,
                options: TransitionOptions {
                    deadline: hcsp_core::Deadline::from(deadline),
                    ..TransitionOptions::default()
                },
                placements: &placed,
                attempts: &attempts,
            },
        )
    };
    let f = step2(past).expect_err("the deadline has passed");
    assert!(f.timed_out, "{f}");
    assert_eq!((f.placement, f.stats.ik_calls), (None, 0), "{f}");
    assert!(f.alternatives.is_empty());
    let t = step2(None).expect("transitions");
    let timed = step2(later).expect("transitions");
    assert_eq!((&timed.configs, &timed.grasps), (&t.configs, &t.grasps));
}

/// Step 2 with one [`transitions::PairMemo`] across the discard loop, as the refinement runs
/// it, against Step 2 solved afresh each time: every run's answer (configurations, grasps,
/// lines, or the failure's cause and blamed samples) is the same, and the memo did save work
/// (pairs taken from it, fewer IK calls in total).
#[test]
fn the_pair_memo_changes_no_answer_and_saves_work() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    let seed = 5; // many cabinet placements sent back to Step 1
    let attempts = BTreeMap::new();
    let mut discarded = BTreeSet::new();
    let mut memo = transitions::PairMemo::new();
    let (mut fresh_ik, mut memo_ik, mut runs) = (0, 0, 0);
    loop {
        let placed = step1(&s, seed, &discarded);
        let request = TransitionRequest {
            seed,
            options: TransitionOptions::default(),
            placements: &placed,
            attempts: &attempts,
        };
        let fresh = transitions::solve(&s, &request);
        let remembered = transitions::solve_remembering(&s, &request, &mut memo);
        runs += 1;
        let ik = |r: &Result<transitions::Transitions, Box<transitions::TransitionFailure>>| {
            r.as_ref()
                .map_or_else(|e| e.stats.ik_calls, |t| t.stats.ik_calls)
        };
        fresh_ik += ik(&fresh);
        memo_ik += ik(&remembered);
        match (fresh, remembered) {
            (Ok(a), Ok(b)) => {
                assert_eq!(
                    (&a.configs, &a.grasps, &a.lines),
                    (&b.configs, &b.grasps, &b.lines),
                    "run {runs}"
                );
                break;
            }
            (Err(a), Err(b)) => {
                assert_eq!(
                    (&a.cause, &a.placement, &a.alternatives),
                    (&b.cause, &b.placement, &b.alternatives),
                    "run {runs}"
                );
                assert!(runs < 200, "no answer after {runs} runs");
                discarded.insert(a.placement.expect("a placement to discard"));
            }
            (a, b) => panic!("run {runs}: {:?} against {:?}", a.is_ok(), b.is_ok()),
        }
    }
    assert!(
        runs > 5,
        "seed {seed} solved in {runs} runs: nothing to remember"
    );
    assert!(memo.hits() > 0, "{runs} runs, no pair taken from the memo");
    assert!(
        memo_ik < fresh_ik,
        "IK calls {memo_ik} with the memo, {fresh_ik} without"
    );
    println!(
        "{runs} runs, {} pairs from the memo, IK calls {memo_ik} against {fresh_ik}",
        memo.hits()
    );
}
