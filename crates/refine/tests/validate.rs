//! The validator on hand-made plans: a valid plan for fixtures/single.ron
//! passes, and each kind of deliberate break is caught and named.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod hand_plans;

use geom::Body;
use hand_plans::{Builder, fixture, single, single_with};
use hcsp_core::{BasePose, Ordering, Plan, RobotConfig, RobotId, Trajectory, Waypoint};
use kin::Scenario;
use refine::validate::{HoldEvent, Report, Violation, ViolationKind, validate};
use std::collections::BTreeSet;

fn kinds(report: &Report) -> BTreeSet<ViolationKind> {
    report.violations.iter().map(Violation::kind).collect()
}

#[test]
fn hand_made_single_plan_is_valid() {
    let s = single([0.0, 0.0]);
    let report = validate(&s.scenario, &s.plan);
    assert!(report.is_valid(), "{report}");
    // Every 240 Hz step plus the trajectory's and the spans' ends.
    let steps = (s.plan.makespan() * 240.0).floor() as usize;
    assert!(
        report.samples > steps && report.samples <= steps + 4,
        "{}",
        report.samples
    );
}

/// The waypoint where the robot has driven up to table a (arm tucked).
const AT_TABLE_A: usize = 1;

#[test]
fn robot_shifted_into_a_table_collides_with_it() {
    let mut s = single([0.0, 0.0]);
    // Drive 0.2 m further: the base's front (0.3 m from its centre) is then
    // 0.15 m inside table a.
    s.plan.trajectories[0].waypoints[AT_TABLE_A].q.base.x -= 0.2;
    let report = validate(&s.scenario, &s.plan);
    let table = s.scenario.problem().fixed_by_name("table_a").unwrap();
    let hit = report
        .violations
        .iter()
        .find(|v| matches!(v, Violation::Collision { b: Body::Fixed(f), .. } if *f == table))
        .unwrap_or_else(|| panic!("no collision with table_a: {report}"));
    let Violation::Collision { a, first, last, .. } = hit else {
        unreachable!()
    };
    assert!(matches!(a, Body::Link { robot, .. } if *robot == RobotId::new(0)));
    let arrive = s.plan.trajectories[0].waypoints[AT_TABLE_A].t;
    assert!(*first < arrive && *last > arrive, "{hit}");
    assert!(hit.to_string().contains("\"table_a\""), "{hit}");
    assert!(hit.to_string().contains("robot \"r1\" link"), "{hit}");
}

/// Both robots of crossing.ron drive into the right room and stop 0.4 m
/// apart, facing each other: their 0.6 m bases overlap.
#[test]
fn two_robots_overlapping_collide_with_each_other() {
    let scenario = Scenario::load(fixture("crossing.ron")).unwrap();
    let p = scenario.problem();
    let (r1, r2) = (RobotId::new(0), RobotId::new(1));
    let trajectory = |r: RobotId, via: &[BasePose]| {
        let robot = p.robot(r);
        let mut b = Builder::new(scenario.model(r), robot.start);
        for base in via {
            b.go(RobotConfig {
                base: *base,
                arm: robot.home,
            });
        }
        Trajectory {
            robot: r,
            waypoints: b.waypoints,
        }
    };
    let plan = Plan {
        problem: p.name.clone(),
        seed: 0,
        assignment: Default::default(),
        added_orderings: vec![],
        trajectories: vec![
            // Through the middle of the opening (y = -0.6), then east.
            trajectory(
                r1,
                &[
                    BasePose::new(-5.0, -0.6, 0.0),
                    BasePose::new(-2.1, -0.6, 0.0),
                ],
            ),
            trajectory(r2, &[BasePose::new(-1.7, -0.6, std::f64::consts::PI)]),
        ],
        schedule: vec![],
        stats: Default::default(),
    };
    let report = validate(&scenario, &plan);
    let robot_pairs: Vec<_> = report
        .of_kind(ViolationKind::Collision)
        .filter(|v| {
            matches!(v, Violation::Collision {
                a: Body::Link { robot: ra, .. } | Body::Held { robot: ra, .. },
                b: Body::Link { robot: rb, .. } | Body::Held { robot: rb, .. },
                ..
            } if *ra == r1 && *rb == r2)
        })
        .collect();
    assert!(!robot_pairs.is_empty(), "{report}");
    // Nothing else is hit: the overlap is between the robots only.
    assert!(
        report
            .of_kind(ViolationKind::Collision)
            .all(|v| robot_pairs.contains(&v)),
        "{report}"
    );
    // A long overlap is a few reports with first and last times, not one
    // per sample: the robots stay overlapped until the end.
    let makespan = plan.makespan();
    assert!(robot_pairs.len() <= 8, "{report}");
    assert!(
        robot_pairs
            .iter()
            .any(|v| matches!(v, Violation::Collision { last, samples, .. } if (*last - makespan).abs() < 1e-9 && *samples > 10)),
        "{report}"
    );
    assert!(robot_pairs[0].to_string().contains("robot \"r2\" link"));
}

#[test]
fn object_sliding_in_the_gripper_breaks_hold() {
    let mut s = single([0.0, 0.0]);
    // The plan claims the box lands 2 cm away from where the gripper has it
    // (along the finger pads, so nothing else changes).
    let placement = s.plan.assignment.placements.get_mut(&s.transfer).unwrap();
    placement.translation.vector.x += 0.02;
    let report = validate(&s.scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::Hold]),
        "{report}"
    );
    let [
        Violation::Hold {
            event,
            action,
            position_error,
            object,
            ..
        },
    ] = &report.violations[..]
    else {
        panic!("{report}")
    };
    assert_eq!(*event, HoldEvent::Release);
    assert_eq!(*action, s.transfer);
    assert_eq!(object, "box");
    assert!((position_error - 0.02).abs() < 1e-6, "{position_error}");
}

#[test]
fn gripper_away_from_the_object_at_the_grasp_breaks_hold() {
    let mut s = single([0.0, 0.0]);
    // A grasp 3 cm off: at the end of the transit the object is not where
    // tcp · γ says.
    let g = s.plan.assignment.grasps.get_mut(&s.transit).unwrap();
    g.tcp_from_object.translation.vector.z += 0.03;
    let report = validate(&s.scenario, &s.plan);
    assert!(
        report.violations.iter().any(|v| matches!(v,
            Violation::Hold { event: HoldEvent::Grasp, action, .. } if *action == s.transit)),
        "{report}"
    );
}

#[test]
fn a_held_object_is_checked_against_the_scene() {
    let mut s = single([0.0, 0.0]);
    // A grasp that holds the box 10 cm lower (tcp z points down): from the
    // grasp on it is inside table a, and the hand is not at the box.
    let g = s.plan.assignment.grasps.get_mut(&s.transit).unwrap();
    g.tcp_from_object.translation.vector.z += 0.1;
    let report = validate(&s.scenario, &s.plan);
    let table = s.scenario.problem().fixed_by_name("table_a").unwrap();
    let grasp_t = s.plan.schedule[0].end;
    let hit = report
        .violations
        .iter()
        .find(|v| matches!(v, Violation::Collision { a: Body::Held { .. }, b: Body::Fixed(f), .. } if *f == table))
        .unwrap_or_else(|| panic!("{report}"));
    let Violation::Collision { first, .. } = hit else {
        unreachable!()
    };
    assert!((first - grasp_t).abs() < 1e-9, "{hit}");
    assert!(
        hit.to_string().contains("\"box\" held by robot \"r1\""),
        "{hit}"
    );
    assert!(report.count(ViolationKind::Hold) >= 1, "{report}");
}

#[test]
fn a_joint_that_jumps_breaks_its_velocity_limit() {
    let mut s = single([0.0, 0.0]);
    // Half-way through the drive to table b, joint 7 snaps 0.3 rad in 1 ms
    // (and drifts back over the rest of the drive).
    let w = &mut s.plan.trajectories[0].waypoints;
    let (a, b) = (w[4], w[5]);
    let mid = 0.5 * (a.t + b.t);
    let q = s.plan.trajectories[0].at(mid).unwrap();
    let mut jumped = s.plan.trajectories[0].at(mid + 1e-3).unwrap();
    jumped.arm.0[6] += 0.3;
    let w = &mut s.plan.trajectories[0].waypoints;
    w.insert(5, Waypoint { t: mid, q });
    w.insert(
        6,
        Waypoint {
            t: mid + 1e-3,
            q: jumped,
        },
    );
    let report = validate(&s.scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::VelocityLimit]),
        "{report}"
    );
    let [
        Violation::VelocityLimit {
            joint,
            speed,
            limit,
            t0,
            ..
        },
    ] = &report.violations[..]
    else {
        panic!("{report}")
    };
    assert_eq!(joint, "panda_joint7");
    assert!(
        (speed - 300.0).abs() < 1e-6 && *limit == 2.61,
        "{speed} {limit}"
    );
    assert!((t0 - mid).abs() < 1e-12);
}

#[test]
fn a_joint_outside_its_limit_is_reported() {
    let mut s = single([0.0, 0.0]);
    // After the plan, drive to the middle of the room (away from the tables
    // the swinging arm would hit) and turn joint 1 slowly to 2.95 rad
    // (limit 2.8973).
    let last = *s.plan.trajectories[0].waypoints.last().unwrap();
    let mut q = last.q;
    q.base = BasePose::new(0.0, 0.0, 0.0);
    let w = &mut s.plan.trajectories[0].waypoints;
    w.push(Waypoint { t: last.t + 5.0, q });
    q.arm.0[0] = 2.95;
    w.push(Waypoint {
        t: last.t + 15.0,
        q,
    });
    let report = validate(&s.scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::JointLimit]),
        "{report}"
    );
    let [
        Violation::JointLimit {
            joint,
            value,
            upper,
            ..
        },
    ] = &report.violations[..]
    else {
        panic!("{report}")
    };
    assert_eq!(
        (joint.as_str(), *value, *upper),
        ("panda_joint1", 2.95, 2.8973)
    );
    assert!(report.violations[0].to_string().contains("panda_joint1"));
}

#[test]
fn base_outside_the_problems_limits_is_a_joint_limit() {
    let mut s = single([0.0, 0.0]);
    // base_limits x is (-2.6, 2.6); the URDF would allow ±10 m.
    let last = *s.plan.trajectories[0].waypoints.last().unwrap();
    let mut q = last.q;
    q.base.x = 2.65;
    s.plan.trajectories[0].waypoints.push(Waypoint {
        t: last.t + 10.0,
        q,
    });
    let report = validate(&s.scenario, &s.plan);
    assert!(
        report.violations.iter().any(|v| matches!(v,
            Violation::JointLimit { joint, upper, .. } if joint == "base_x" && *upper == 2.6)),
        "{report}"
    );
}

#[test]
fn a_violated_ordering_is_reported() {
    let mut s = single([0.0, 0.0]);
    // An added ordering that the schedule cannot meet: the transit may not
    // reach its goal before the transfer has finished.
    s.plan.added_orderings.push(Ordering {
        before: s.transfer,
        after: s.transit,
    });
    let report = validate(&s.scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::Ordering]),
        "{report}"
    );
    let [Violation::Ordering { before, after, .. }] = &report.violations[..] else {
        panic!("{report}")
    };
    assert_eq!((*before, *after), (s.transfer, s.transit));
}

#[test]
fn spans_out_of_sequence_break_the_schedule() {
    let mut s = single([0.0, 0.0]);
    // The transfer claims to start before the transit has ended.
    s.plan.schedule[1].start = s.plan.schedule[0].end - 1.0;
    let report = validate(&s.scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::Schedule]),
        "{report}"
    );
    // And a span that ends where the robot is not at its transition configuration.
    let mut s = single([0.0, 0.0]);
    s.plan.schedule[0].end -= 0.5;
    s.plan.schedule[1].start -= 0.5;
    let report = validate(&s.scenario, &s.plan);
    assert!(
        report
            .of_kind(ViolationKind::Schedule)
            .any(|v| v.to_string().contains("transition configuration")),
        "{report}"
    );
}

#[test]
fn a_placement_outside_its_region_breaks_contain_and_the_goal() {
    // Put the box down 19 cm from the centre of region b along y (half size
    // 20 cm): its 2.5 cm half-width sticks out by 1.5 cm.
    let s = single([0.0, 0.19]);
    let report = validate(&s.scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::Contain, ViolationKind::Goal]),
        "{report}"
    );
    let Some(Violation::Contain { region, why, .. }) =
        report.of_kind(ViolationKind::Contain).next()
    else {
        unreachable!()
    };
    assert_eq!(region, "b");
    assert!(
        matches!(why, hcsp_core::ContainViolation::OutsideRectangle(d) if (d - 0.015).abs() < 1e-3),
        "{why:?}"
    );
}

#[test]
fn a_trajectory_not_starting_at_s0_breaks_the_initial_state() {
    let mut s = single([0.0, 0.0]);
    s.plan.trajectories[0].waypoints[0].q.base.y += 0.1;
    let report = validate(&s.scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::InitialState]),
        "{report}"
    );
    assert!(report.violations[0].to_string().contains("robot \"r1\""));
}

#[test]
fn a_missing_grasp_and_span_are_reported_and_the_rest_still_checked() {
    let mut s = single([0.0, 0.0]);
    s.plan.assignment.grasps.clear();
    s.plan.schedule.pop();
    s.plan.trajectories[0].waypoints[AT_TABLE_A].q.base.x -= 0.2;
    let report = validate(&s.scenario, &s.plan);
    let k = kinds(&report);
    for kind in [
        ViolationKind::Assignment,
        ViolationKind::Schedule,
        ViolationKind::Collision,
    ] {
        assert!(k.contains(&kind), "{kind:?} missing: {report}");
    }
}

#[test]
fn validation_is_deterministic() {
    let mut s = single([0.0, 0.0]);
    s.plan.trajectories[0].waypoints[AT_TABLE_A].q.base.x -= 0.2;
    let a = validate(&s.scenario, &s.plan);
    let b = validate(&s.scenario, &s.plan);
    assert_eq!(a, b);
    assert_eq!(single([0.0, 0.0]).plan, single([0.0, 0.0]).plan);
}

/// The approach rule: a gripper may touch the object it grasps from one
/// 240 Hz step before the grasp on, but not earlier.
#[test]
fn a_hand_pushed_into_the_object_before_the_grasp_collides() {
    // Grasp 45 mm below the top: the hand (which ends 33 mm before the tcp)
    // sinks 12 mm into the box at the grasp, so it enters the box on the way
    // down, well before the grasp instant.
    let s = single_with([0.0, 0.0], 0.045);
    let report = validate(&s.scenario, &s.plan);
    let grasp_t = s.plan.schedule[0].end;
    let boxed = s.scenario.problem().movable_by_name("box").unwrap();
    let hand = s
        .scenario
        .model(RobotId::new(0))
        .link_index("panda_hand")
        .unwrap();
    let runs: Vec<_> = report
        .of_kind(ViolationKind::Collision)
        .map(|v| {
            let Violation::Collision {
                a, b, first, last, ..
            } = v
            else {
                unreachable!()
            };
            (*a, *b, *first, *last)
        })
        .collect();
    let hand_body = Body::Link {
        robot: RobotId::new(0),
        link: hand,
    };
    let approach = runs
        .iter()
        .find(|(a, b, _, last)| *a == hand_body && *b == Body::Movable(boxed) && *last < grasp_t)
        .unwrap_or_else(|| panic!("{report}"));
    // The contact ends where the grasp window starts: from then on the box
    // counts as attached and the hand may touch it.
    assert!(
        grasp_t - approach.3 >= refine::validate::GRASP_WINDOW - 1e-9,
        "{report}"
    );
    assert!(
        grasp_t - approach.3 < 2.5 * refine::validate::GRASP_WINDOW,
        "{report}"
    );
    // The same plan with the grasp 25 mm deep is valid (see above).
    assert!(validate(&single([0.0, 0.0]).scenario, &single([0.0, 0.0]).plan).is_valid());
}

#[test]
fn a_plan_lasting_for_ever_is_reported_not_allocated() {
    // Issue 22: a last waypoint at t = 1e7 made the validator ask for 19 GB
    // up front (8 B × 240 Hz × duration), t = 1e300 overflowed the capacity.
    for end in [1e7, 1e300] {
        let mut s = single([0.0, 0.0]);
        let last = *s.plan.trajectories[0].waypoints.last().unwrap();
        s.plan.trajectories[0]
            .waypoints
            .push(Waypoint { t: end, q: last.q });
        let report = validate(&s.scenario, &s.plan);
        assert!(
            report.violations.iter().any(|v| matches!(v, Violation::Schedule { detail } if detail.contains("more than the supported maximum"))),
            "{report}"
        );
        assert_eq!(report.samples, 0, "the dense check is skipped");
        // The JSON export refuses it too, rather than write 240 samples a second.
        let e =
            refine::export::plan_json(&s.scenario, &s.plan, std::path::Path::new(".")).unwrap_err();
        assert!(e.to_string().contains("supported maximum"), "{e}");
    }
}

#[test]
fn validation_stops_at_its_deadline() {
    let s = single([0.0, 0.0]);
    let full = validate(&s.scenario, &s.plan);
    let later = std::time::Instant::now() + std::time::Duration::from_secs(3600);
    let within = refine::validate::validate_until(&s.scenario, &s.plan, later).unwrap();
    assert_eq!(within.samples, full.samples);
    assert_eq!(within.violations, full.violations);
    // A deadline already passed: the dense check stops at its first look at the clock.
    let passed = std::time::Instant::now();
    let cut = refine::validate::validate_until(&s.scenario, &s.plan, passed).unwrap_err();
    assert_eq!(cut.partial.samples, 0);
    assert!(full.samples > 0);
}
