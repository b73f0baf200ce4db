//! A robot with a fixed base (`base: Fixed`, fixtures/fixed_arm.ron): the refinement plans
//! only its arm, the base stays at its start pose, and the validator refuses a plan that
//! moves it.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::{Plan, Problem, Waypoint};
use kin::Scenario;
use refine::refinement::{self, Silent, SolveOptions};
use refine::validate::{Violation, ViolationKind, validate};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn solve(s: &Scenario, seed: u64) -> Plan {
    let options = SolveOptions {
        seed,
        time_limit: Duration::from_secs(60),
        ..SolveOptions::default()
    };
    refinement::solve(s, &options, &mut Silent).unwrap_or_else(|e| panic!("seed {seed}: {e}"))
}

#[test]
fn a_fixed_arm_solves_validates_and_never_moves_its_base() {
    let s = Scenario::load(fixture("fixed_arm.ron")).unwrap();
    let robot = &s.problem().robots[0];
    assert!(robot.is_fixed());
    for seed in [1, 2] {
        let plan = solve(&s, seed);
        let report = validate(&s, &plan);
        assert!(report.is_valid(), "seed {seed}: {report}");
        assert_eq!(plan.schedule.len(), 2, "both actions are scheduled");
        let w = &plan.trajectories[0].waypoints;
        assert!(
            w.iter().all(|wp| wp.q.base == robot.start.base),
            "seed {seed}: the base moved"
        );
        assert!(
            w.iter().any(|wp| wp.q.arm != robot.home),
            "seed {seed}: the arm never moved"
        );
        // The box ends on table b, so the arm did carry it there.
        let b = s.problem().region_by_name("b").unwrap();
        assert_eq!(s.problem().final_regions(), vec![b]);
    }
    // Same problem and seed, same plan.
    let (a, b) = (solve(&s, 1), solve(&s, 1));
    assert_eq!(a.trajectories, b.trajectories);
    assert_eq!(a.schedule, b.schedule);
}

/// The seed-1 plan with the robot turning its base 0.2 rad after the plan, then driving
/// 5 cm, slowly: the validator names the fixed base that moved, and nothing else. The same
/// plan on the same problem with the base made mobile passes, so it is the fixed base's
/// rule that refuses it.
#[test]
fn a_plan_that_moves_a_fixed_base_is_rejected() {
    let s = Scenario::load(fixture("fixed_arm.ron")).unwrap();
    let mut plan = solve(&s, 1);
    assert!(validate(&s, &plan).is_valid());
    let last = *plan.trajectories[0].waypoints.last().unwrap();
    let mut q = last.q;
    q.base.yaw += 0.2;
    let turned = Waypoint { t: last.t + 5.0, q };
    q.base.x -= 0.05;
    let driven = Waypoint {
        t: last.t + 10.0,
        q,
    };
    plan.trajectories[0].waypoints.extend([turned, driven]);
    let report = validate(&s, &plan);
    let kinds: BTreeSet<ViolationKind> = report.violations.iter().map(Violation::kind).collect();
    assert_eq!(
        kinds,
        BTreeSet::from([ViolationKind::FixedBaseMoved]),
        "{report}"
    );
    let [
        Violation::FixedBaseMoved {
            robot,
            t,
            distance,
            waypoints,
        },
    ] = &report.violations[..]
    else {
        panic!("{report}")
    };
    assert_eq!(robot, "arm");
    assert_eq!(*t, turned.t);
    assert_eq!(*waypoints, 2);
    assert!((distance - 0.2).abs() < 1e-12, "{distance}");
    assert!(report.to_string().contains("fixed base"), "{report}");

    let path = fixture("fixed_arm.ron");
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        "base: Fixed,",
        "base_limits: (x: (-0.5, 0.5), y: (-0.5, 0.5)),",
        1,
    );
    let mobile = Scenario::new(Problem::from_ron_str(&text, &path).unwrap(), &path).unwrap();
    assert!(!mobile.problem().robots[0].is_fixed());
    let report = validate(&mobile, &plan);
    assert!(report.is_valid(), "{report}");
}

/// fixtures/mixed_team.ron: the fixed arm hands both boxes over to the two mobile robots,
/// which carry them to the shelves. Every plan validates, the arm's base never moves and the
/// mobile bases do; each box reaches its shelf after the arm put it on the hand-over table.
#[test]
fn a_mixed_team_hands_boxes_from_a_fixed_arm_to_mobile_robots() {
    let s = Scenario::load(fixture("mixed_team.ron")).unwrap();
    let p = s.problem();
    let robot = |n: &str| p.robot_by_name(n).unwrap();
    let arm = robot("arm");
    assert!(p.robot(arm).is_fixed());
    for seed in [1, 2] {
        let plan = solve(&s, seed);
        let report = validate(&s, &plan);
        assert!(report.is_valid(), "seed {seed}: {report}");
        for tr in &plan.trajectories {
            let start = p.robot(tr.robot).start.base;
            let moved = tr.waypoints.iter().any(|w| w.q.base != start);
            assert_eq!(
                moved,
                tr.robot != arm,
                "seed {seed}: robot {} moved its base: {moved}",
                p.robot(tr.robot).name
            );
        }
        let end = |a| plan.schedule.iter().find(|x| x.action == a).unwrap().end;
        for (placed, picked) in [(1, "r1"), (3, "r2")] {
            let handed = p.plan.sequence(arm)[placed];
            let grasped = p.plan.sequence(robot(picked))[0];
            assert!(end(handed) <= end(grasped), "seed {seed}: {picked}");
        }
    }
}
