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

// ---------------------------------------------------------------------------
// The dense check on its own: contacts that happen only between waypoints.

/// single.ron's table_a: centre (x, y) and half extents; the robot's base is
/// a 0.6 m × 0.6 m box (mobile_panda.urdf).
const TABLE_A: [f64; 2] = [-1.5, 0.0];
const TABLE_HALF: f64 = 0.2;
const BASE_HALF: f64 = 0.3;

/// A trajectory-only plan for single.ron: the robot drives (yaw π, arm at
/// home, so the arm points away from the table) in a straight line along
/// (1, 1) past table_a's north-west corner, from x = `x0` to x = `x0 + 0.8`
/// in 2 s (0.4 m/s per axis, under the 0.5 m/s limits), on the line that
/// cuts `depth` metres into the corner of the table grown by the base's half
/// size: the base's south-east corner and the table's north-west corner
/// overlap while `-2.0 < x < -2.0 + depth`.
fn corner_cut(depth: f64, x0: f64) -> (Scenario, Plan) {
    let scenario = Scenario::load(fixture("single.ron")).unwrap();
    let p = scenario.problem();
    let home = p.robots[0].home;
    let corner = [
        TABLE_A[0] - TABLE_HALF - BASE_HALF,
        TABLE_A[1] + TABLE_HALF + BASE_HALF,
    ];
    let at = |x: f64| RobotConfig {
        base: BasePose::new(x, x - corner[0] + corner[1] - depth, std::f64::consts::PI),
        arm: home,
    };
    let plan = Plan {
        problem: p.name.clone(),
        seed: 0,
        assignment: Default::default(),
        added_orderings: vec![],
        trajectories: vec![Trajectory {
            robot: RobotId::new(0),
            waypoints: vec![
                Waypoint { t: 0.0, q: at(x0) },
                Waypoint {
                    t: 2.0,
                    q: at(x0 + 0.8),
                },
            ],
        }],
        schedule: vec![],
        stats: Default::default(),
    };
    (scenario, plan)
}

/// The 240 Hz samples (first, last, count) inside the open interval (t_in, t_out),
/// after checking that no sample lies within `margin` seconds of either end
/// (so that f32 geometry cannot move a boundary across a sample).
fn samples_inside(t_in: f64, t_out: f64, margin: f64) -> (f64, f64, usize) {
    let hz = hcsp_core::SIMULATION_HZ;
    let first = (t_in * hz).ceil();
    let last = (t_out * hz).floor();
    for t in [t_in, t_out] {
        let nearest = (t * hz).round() / hz;
        assert!(
            (t - nearest).abs() > margin,
            "a sample lies within {margin} s of a contact boundary at {t} s: move the path"
        );
    }
    assert!(last >= first, "no sample inside ({t_in}, {t_out})");
    (first / hz, last / hz, (last - first) as usize + 1)
}

/// The collision runs of the base link with table_a: (first, last, samples).
fn base_table_runs(scenario: &Scenario, report: &Report) -> Vec<(f64, f64, usize)> {
    let table = scenario.problem().fixed_by_name("table_a").unwrap();
    let base = scenario
        .model(RobotId::new(0))
        .link_index("base_link")
        .unwrap();
    let base = Body::Link {
        robot: RobotId::new(0),
        link: base,
    };
    report
        .of_kind(ViolationKind::Collision)
        .filter_map(|v| match v {
            Violation::Collision {
                a,
                b: Body::Fixed(f),
                first,
                last,
                samples,
                ..
            } if *a == base && *f == table => Some((*first, *last, *samples)),
            _ => None,
        })
        .collect()
}

/// Checks a corner cut: both waypoints are free (the robot standing at
/// either collides with nothing), and the only collision is one run of the
/// base with table_a over exactly the samples the geometry puts inside.
fn assert_corner_cut(depth: f64, x0: f64, expected_samples: std::ops::RangeInclusive<usize>) {
    let (scenario, plan) = corner_cut(depth, x0);
    for w in &plan.trajectories[0].waypoints {
        let mut stand = plan.clone();
        stand.trajectories[0].waypoints =
            vec![Waypoint { t: 0.0, q: w.q }, Waypoint { t: 1.0, q: w.q }];
        let report = validate(&scenario, &stand);
        assert_eq!(
            report.count(ViolationKind::Collision),
            0,
            "waypoint {:?} is not free: {report}",
            w.q.base
        );
    }
    // x(t) = x0 + 0.4 t; the overlap is -2.0 < x < -2.0 + depth.
    let speed = 0.8 / 2.0;
    let edge = TABLE_A[0] - TABLE_HALF - BASE_HALF;
    let t_in = (edge - x0) / speed;
    let t_out = (edge + depth - x0) / speed;
    // 0.1 mm of travel at 0.4 m/s: far beyond f32 rounding at these scales.
    let (first, last, samples) = samples_inside(t_in, t_out, 1e-4 / speed);
    assert!(
        expected_samples.contains(&samples),
        "the path was meant to give {expected_samples:?} samples of contact, the geometry gives {samples}"
    );
    let report = validate(&scenario, &plan);
    let runs = base_table_runs(&scenario, &report);
    assert_eq!(runs.len(), 1, "{report}");
    let (f, l, n) = runs[0];
    assert!(
        (f - first).abs() < 1e-9,
        "first {f}, geometry {first}: {report}"
    );
    assert!(
        (l - last).abs() < 1e-9,
        "last {l}, geometry {last}: {report}"
    );
    assert_eq!(n, samples, "{report}");
    assert_eq!(
        report.count(ViolationKind::Collision),
        1,
        "only the base touches the table: {report}"
    );
}

#[test]
fn a_straight_segment_between_free_waypoints_that_cuts_a_table_corner_collides() {
    // 10 cm into the corner: 0.25 s of contact, all of it between the waypoints.
    assert_corner_cut(0.1, -2.3989, 50..=70);
}

#[test]
fn a_contact_lasting_two_or_three_samples_is_found() {
    // 4.5 mm into the corner at 0.4 m/s: 11 ms, between two and three samples.
    assert_corner_cut(0.0045, -2.3992, 2..=3);
}

#[test]
fn a_2pi_yaw_jump_is_a_fast_spin_not_a_no_op() {
    // After the plan, drive to the middle of the room (clear of both tables)
    // and turn the base once round in `spin` seconds: yaw rises by 2π, which
    // modulo 2π is no change at all, but the base really turns at 2π / spin.
    let spun = |spin: f64| {
        let mut s = single([0.0, 0.0]);
        let last = *s.plan.trajectories[0].waypoints.last().unwrap();
        let mut q = last.q;
        q.base = BasePose::new(0.0, 0.0, 0.0);
        let w = &mut s.plan.trajectories[0].waypoints;
        w.push(Waypoint { t: last.t + 5.0, q });
        q.base.yaw += 2.0 * std::f64::consts::PI;
        w.push(Waypoint {
            t: last.t + 5.0 + spin,
            q,
        });
        (s, last.t + 5.0)
    };
    let yaw_limit = single([0.0, 0.0])
        .scenario
        .model(RobotId::new(0))
        .velocity_limits()[2];
    // Slower than the limit: valid (the spin itself hits nothing).
    let (slow, _) = spun(2.0 * std::f64::consts::PI / yaw_limit * 1.01);
    let report = validate(&slow.scenario, &slow.plan);
    assert!(report.is_valid(), "{report}");
    // Twice as fast as the limit: one velocity violation, on the yaw joint.
    let spin = std::f64::consts::PI / yaw_limit;
    let (fast, t0) = spun(spin);
    let report = validate(&fast.scenario, &fast.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::VelocityLimit]),
        "{report}"
    );
    let yaw_joint = &fast.scenario.model(RobotId::new(0)).joint_names()[2];
    let [
        Violation::VelocityLimit {
            joint,
            speed,
            t0: from,
            t1: to,
            segments,
            ..
        },
    ] = &report.violations[..]
    else {
        panic!("{report}")
    };
    assert_eq!(joint, yaw_joint);
    assert_eq!(*segments, 1);
    assert!((speed - 2.0 * yaw_limit).abs() < 1e-9, "{speed}");
    assert!((from - t0).abs() < 1e-9 && (to - (t0 + spin)).abs() < 1e-9);
}

// ---------------------------------------------------------------------------
// A hand-over between robots (tests/hand_plans/relay.ron).

#[test]
fn a_hand_over_after_the_release_is_valid() {
    let r1_done = single([0.0, 0.0]).plan.makespan();
    let relay = hand_plans::relay(r1_done + 0.5);
    let report = validate(&relay.scenario, &relay.plan);
    assert!(report.is_valid(), "{report}");
}

/// r2 reaches for the box on table b from the start, long before r1 has
/// brought it there: its grasp breaks ≺ (r1's transfer before r2's transit),
/// and at the grasp instant the box is not where r2's gripper is but where r1
/// has it (on table a or in r1's hand).
#[test]
fn r2_grasping_before_r1_releases_breaks_the_ordering_and_hold() {
    let relay = hand_plans::relay(0.0);
    let plan = &relay.plan;
    let span = |a| *plan.schedule.iter().find(|s| s.action == a).unwrap();
    let (grasp, release) = (span(relay.r2_transit).end, span(relay.r1_transfer).end);
    let r1_grasp_t = plan.schedule[0].end;
    assert!(grasp < release, "the plan was meant to hand over early");
    let report = validate(&relay.scenario, plan);
    // ≺ from the task plan.
    assert!(
        report.violations.iter().any(|v| matches!(v,
            Violation::Ordering { before, after, source: refine::validate::OrderingSource::TaskPlan, before_end, after_end, .. }
            if *before == relay.r1_transfer && *after == relay.r2_transit
                && (*before_end - release).abs() < 1e-12 && (*after_end - grasp).abs() < 1e-12)),
        "{report}"
    );
    // Where the box really is at r2's grasp: at rest on table a until r1
    // grasps it, then at r1's tcp · γ1.
    let p = relay.scenario.problem();
    let actual = if grasp < r1_grasp_t {
        p.object(hcsp_core::MovableId::new(0)).initial_pose
    } else {
        let q = plan.trajectories[0].at(grasp).unwrap();
        relay.scenario.model(RobotId::new(0)).tcp_pose(&q) * relay.r1_grasp
    };
    let gamma2 = plan.assignment.grasps[&relay.r2_transit].tcp_from_object;
    let q2 = plan.trajectories[1].at(grasp).unwrap();
    let gripper = relay.scenario.model(RobotId::new(1)).tcp_pose(&q2) * gamma2;
    let expected = (actual.translation.vector - gripper.translation.vector).norm();
    assert!(expected > 0.5, "the box is far from r2's gripper");
    let hold = report
        .violations
        .iter()
        .find(|v| matches!(v, Violation::Hold { event: HoldEvent::Grasp, action, .. } if *action == relay.r2_transit))
        .unwrap_or_else(|| panic!("no Hold violation at r2's grasp: {report}"));
    let Violation::Hold {
        t, position_error, ..
    } = hold
    else {
        unreachable!()
    };
    assert!((t - grasp).abs() < 1e-12, "{hold}");
    assert!(
        (position_error - expected).abs() < 1e-6,
        "{hold}: expected {expected}"
    );
}

// ---------------------------------------------------------------------------
// Properties: re-timing and mutations of the hand-made plan.

/// The hand-made single plan, built once (IK) and shared by the properties.
fn shared_single() -> &'static hand_plans::Single {
    static PLAN: std::sync::OnceLock<hand_plans::Single> = std::sync::OnceLock::new();
    PLAN.get_or_init(|| single([0.0, 0.0]))
}

/// The plan with every time passed through `f` (waypoints and spans).
fn retimed(plan: &Plan, f: impl Fn(f64) -> f64) -> Plan {
    let mut out = plan.clone();
    for w in &mut out.trajectories[0].waypoints {
        w.t = f(w.t);
    }
    for s in &mut out.schedule {
        s.start = f(s.start);
        s.end = f(s.end);
    }
    out
}

/// Segment `i` (waypoints i → i + 1) made `s` times as long, the rest of the
/// plan shifted with it.
fn segment_retimed(plan: &Plan, i: usize, s: f64) -> Plan {
    let w = &plan.trajectories[0].waypoints;
    let (t0, t1) = (w[i].t, w[i + 1].t);
    retimed(plan, |t| {
        if t <= t0 {
            t
        } else if t <= t1 {
            t0 + s * (t - t0)
        } else {
            t + (s - 1.0) * (t1 - t0)
        }
    })
}

/// The joints of segment `i` faster than their limits once it takes `s`
/// times as long, from the waypoints and the model's limits alone, with
/// their speeds; and the segment's limiting joint if the plan drives it at
/// its limit (the builder's nanosecond of slack leaves a segment of a few
/// nanoseconds, such as the one between two nearly equal IK answers, well
/// below it).
fn expected_too_fast(
    s: &hand_plans::Single,
    i: usize,
    factor: f64,
) -> (Vec<(usize, f64)>, Option<usize>) {
    let w = &s.plan.trajectories[0].waypoints;
    let v = s.scenario.model(RobotId::new(0)).velocity_limits();
    let (a, b) = (w[i].q.to_array(), w[i + 1].q.to_array());
    let dt = factor * (w[i + 1].t - w[i].t);
    let speeds: Vec<f64> = (0..a.len()).map(|k| (b[k] - a[k]).abs() / dt).collect();
    let limiting = (0..a.len())
        .max_by(|&x, &y| (speeds[x] / v[x]).total_cmp(&(speeds[y] / v[y])))
        .unwrap();
    let at_limit = speeds[limiting] * factor >= v[limiting] * (1.0 - 1e-6);
    let fast = (0..a.len())
        .filter(|&k| speeds[k] > v[k] * (1.0 + refine::validate::VELOCITY_SLACK))
        .map(|k| (k, speeds[k]))
        .collect();
    (fast, at_limit.then_some(limiting))
}

/// Checks that the report holds exactly the velocity violations `expected`
/// (joint index, speed) on segment `i` of `plan`.
fn assert_only_too_fast(
    s: &hand_plans::Single,
    plan: &Plan,
    i: usize,
    expected: &[(usize, f64)],
) -> Result<(), proptest::test_runner::TestCaseError> {
    use proptest::prelude::*;
    let report = validate(&s.scenario, plan);
    let names = s.scenario.model(RobotId::new(0)).joint_names();
    let w = &plan.trajectories[0].waypoints;
    prop_assert_eq!(report.violations.len(), expected.len(), "{}", report);
    for (v, &(k, speed)) in report.violations.iter().zip(expected) {
        let Violation::VelocityLimit {
            joint,
            t0,
            t1,
            speed: got,
            segments,
            ..
        } = v
        else {
            return Err(TestCaseError::fail(format!(
                "not a velocity violation: {v}"
            )));
        };
        prop_assert_eq!(joint, &names[k]);
        prop_assert_eq!(*segments, 1);
        prop_assert!((got - speed).abs() <= 1e-9 * speed, "{} vs {}", got, speed);
        prop_assert!((t0 - w[i].t).abs() < 1e-12 && (t1 - w[i + 1].t).abs() < 1e-12);
    }
    Ok(())
}

/// The case: each segment 0.9 times as long breaks the velocity
/// limit of its limiting joint (and of any other joint within 10 % of its
/// limit); where the limiting joint is alone in that, it is the only
/// violation.
#[test]
fn a_segment_retimed_by_0_9_breaks_exactly_its_limiting_joints_velocity() {
    let s = shared_single();
    let segments = s.plan.trajectories[0].waypoints.len() - 1;
    let (mut at_limit, mut alone) = (0, 0);
    for i in 0..segments {
        let (fast, limiting) = expected_too_fast(s, i, 0.9);
        if let Some(limiting) = limiting {
            at_limit += 1;
            assert!(fast.iter().any(|&(k, _)| k == limiting), "segment {i}");
            if fast.len() == 1 {
                alone += 1;
            }
        }
        assert_only_too_fast(s, &segment_retimed(&s.plan, i, 0.9), i, &fast)
            .unwrap_or_else(|e| panic!("segment {i}: {e}"));
    }
    assert!(at_limit >= 6, "only {at_limit} segments at their limits");
    assert!(alone >= 3, "only {alone} segments with one limiting joint");
}

#[test]
fn the_plan_retimed_by_1_5_is_valid() {
    let s = shared_single();
    let report = validate(&s.scenario, &retimed(&s.plan, |t| 1.5 * t));
    assert!(report.is_valid(), "{report}");
}

/// One way to break a plan's structure, with two free indices.
fn mutate(plan: &mut Plan, kind: usize, x: usize, y: usize) {
    use hcsp_core::{ActionId, MovableId};
    let tr = &mut plan.trajectories;
    match kind {
        0 => {
            if let Some(t) = tr.first_mut().filter(|t| !t.waypoints.is_empty()) {
                let n = t.waypoints.len();
                t.waypoints[x % n].t = f64::NAN;
            }
        }
        1 => {
            if let Some(t) = tr.first_mut().filter(|t| !t.waypoints.is_empty()) {
                let n = t.waypoints.len();
                let mut q = t.waypoints[x % n].q.to_array();
                q[y % q.len()] = if y.is_multiple_of(2) {
                    f64::NAN
                } else {
                    f64::INFINITY
                };
                t.waypoints[x % n].q = RobotConfig::from_array(&q);
            }
        }
        2 => tr
            .iter_mut()
            .for_each(|t| t.robot = RobotId::new(5 + x % 1000)),
        3 => tr.iter_mut().for_each(|t| t.waypoints.clear()),
        4 => tr.iter_mut().for_each(|t| t.waypoints.reverse()),
        5 => tr.clear(),
        6 => {
            if let Some(s) = plan.schedule.get_mut(x % 2) {
                s.action = ActionId::new(2 + y);
            }
        }
        7 => {
            if let Some(s) = plan.schedule.get_mut(x % 2) {
                (s.start, s.end) = (s.end, s.start - 1.0 - y as f64);
            }
        }
        8 => {
            let s = plan.schedule.get(x % 2).copied();
            plan.schedule.extend(s);
        }
        9 => plan.schedule.clear(),
        10 => {
            let q = plan.assignment.configs.values().next().copied();
            if let Some(q) = q {
                plan.assignment.configs.insert(ActionId::new(2 + x), q);
            }
        }
        11 => {
            for g in plan.assignment.grasps.values_mut() {
                g.object = MovableId::new(1 + x);
            }
        }
        12 => plan.added_orderings.push(hcsp_core::Ordering {
            before: ActionId::new(x),
            after: ActionId::new(y),
        }),
        13 => {
            plan.assignment.placements.clear();
        }
        14 => {
            // A last waypoint absurdly late (finite, still increasing).
            if let Some(w) = tr.first_mut().and_then(|t| t.waypoints.last_mut()) {
                w.t = [1e7, 1e12, 1e300][x % 3];
            }
        }
        _ => {
            if let Some(t) = tr.first_mut() {
                let n = t.waypoints.len().max(1);
                let w = t.waypoints.get(x % n).copied();
                t.waypoints.extend(w);
            }
        }
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]

    /// Any segment made shorter breaks the limits of exactly the joints that
    /// the waypoints and limits say; made longer, it breaks nothing.
    #[test]
    fn a_retimed_segment_breaks_exactly_the_joints_it_makes_too_fast(
        i in 0usize..9,
        factor in 0.3f64..2.0,
    ) {
        let s = shared_single();
        let i = i % (s.plan.trajectories[0].waypoints.len() - 1);
        let (fast, limiting) = expected_too_fast(s, i, factor);
        if factor < 1.0 - 1e-6 {
            if let Some(limiting) = limiting {
                proptest::prop_assert!(fast.iter().any(|&(k, _)| k == limiting));
            }
        } else {
            proptest::prop_assert!(fast.is_empty());
        }
        assert_only_too_fast(s, &segment_retimed(&s.plan, i, factor), i, &fast)?;
    }

    /// Malformed plans (NaN, ids out of range, empty, backwards or missing
    /// trajectories, absurd times, broken spans and assignments) never make `validate`
    /// panic, and each is reported.
    #[test]
    fn a_mutated_plan_never_panics_the_validator(
        mutations in proptest::collection::vec((0usize..16, 0usize..64, 0usize..64), 1..4),
    ) {
        let s = shared_single();
        // One mutation alone is always reported, except an ordering the
        // schedule happens to meet.
        let (kind, x, y) = mutations[0];
        let mut once = s.plan.clone();
        mutate(&mut once, kind, x, y);
        let end = |a: usize| s.plan.schedule.iter().find(|sp| sp.action.index() == a).map(|sp| sp.end);
        let met = kind == 12 && matches!((end(x), end(y)), (Some(b), Some(a)) if a >= b);
        let report = validate(&s.scenario, &once);
        proptest::prop_assert!(met || !report.is_valid(), "{:?}: {}", (kind, x, y), report);
        // Several together may undo each other (two reversals); they must
        // not make it panic, nor its report's display.
        let mut plan = s.plan.clone();
        for &(kind, x, y) in &mutations {
            mutate(&mut plan, kind, x, y);
        }
        let report = validate(&s.scenario, &plan);
        proptest::prop_assert!(!report.to_string().is_empty());
    }
}

// ---------------------------------------------------------------------------
// return_to_start (the goal's last clause).

/// single.ron with `return_to_start: true` for r1.
fn single_returning() -> Scenario {
    let path = fixture("single.ron");
    let src = std::fs::read_to_string(&path).unwrap();
    let limits = "base_limits: (x: (-2.6, 2.6), y: (-2.6, 2.6)),";
    assert_eq!(src.matches(limits).count(), 1);
    let src = src.replace(limits, &format!("{limits} return_to_start: true,"));
    let problem = hcsp_core::Problem::from_ron_str(&src, &path).unwrap();
    Scenario::new(problem, &path).unwrap()
}

#[test]
fn a_robot_that_must_return_to_its_start_and_does_not_misses_the_goal() {
    let scenario = single_returning();
    let s = single([0.0, 0.0]);
    let report = validate(&scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::Goal]),
        "{report}"
    );
    // How far it ends from its start: the largest joint difference, yaw
    // modulo 2π (the base ends at table b, turned by 0 instead of π/2).
    let start = scenario.problem().robots[0].start.to_array();
    let end = s.plan.trajectories[0]
        .waypoints
        .last()
        .unwrap()
        .q
        .to_array();
    let d = (0..start.len())
        .map(|k| {
            let x = end[k] - start[k];
            if k == 2 {
                hcsp_core::wrap_angle(x).abs()
            } else {
                x.abs()
            }
        })
        .fold(0.0, f64::max);
    assert!(d > 1.0, "{d}");
    assert!(
        report.violations[0]
            .to_string()
            .contains(&format!("{d:.4}")),
        "{report}"
    );
    // Driving back (away from table b first, then round to the start) meets it.
    let mut back = s.plan.clone();
    let model = scenario.model(RobotId::new(0));
    let robot = &scenario.problem().robots[0];
    let last = *back.trajectories[0].waypoints.last().unwrap();
    let mut b = Builder::new(model, last.q);
    b.waypoints[0].t = last.t;
    b.go(RobotConfig {
        base: BasePose::new(0.3, -1.0, 0.0),
        arm: robot.home,
    });
    b.go(robot.start);
    back.trajectories[0]
        .waypoints
        .extend(b.waypoints.into_iter().skip(1));
    let report = validate(&scenario, &back);
    assert!(report.is_valid(), "{report}");
}

// ---------------------------------------------------------------------------
// The goal: regions per object and end poses per robot, checked from the timeline.

/// single.ron with a goal: the box in region b, and r1's base ending at `end` if given.
fn single_with_goal(end: Option<[f64; 3]>) -> Scenario {
    let path = fixture("single.ron");
    let src = std::fs::read_to_string(&path).unwrap();
    let close = src.rfind(')').unwrap();
    let robots = end.map_or(String::new(), |[x, y, yaw]| {
        format!(", robots: [(robot: \"r1\", base: ({x:?}, {y:?}, {yaw:?}))]")
    });
    let src = format!(
        "{}    goal: (objects: [(object: \"box\", regions: [\"b\"])]{robots}),\n)\n",
        &src[..close]
    );
    let problem = hcsp_core::Problem::from_ron_str(&src, &path).unwrap();
    assert!(problem.goal.is_some() && !problem.needs_task_plan());
    Scenario::new(problem, &path).unwrap()
}

#[test]
fn an_object_outside_its_goal_regions_is_reported_from_its_final_pose() {
    let scenario = single_with_goal(None);
    assert!(validate(&scenario, &single([0.0, 0.0]).plan).is_valid());
    // The box put down 1.5 cm over region b's edge: the goal's own check names it.
    let report = validate(&scenario, &single([0.0, 0.19]).plan);
    assert!(
        report.of_kind(ViolationKind::Goal).any(|v| v
            .to_string()
            .contains("\"box\" ends in none of its goal regions [\"b\"]")),
        "{report}"
    );
}

#[test]
fn a_robot_with_an_end_pose_must_end_there_with_its_arm_at_home() {
    let end = BasePose::new(0.3, -1.0, 0.0);
    let scenario = single_with_goal(Some([end.x, end.y, end.yaw]));
    let s = single([0.0, 0.0]);
    let report = validate(&scenario, &s.plan);
    assert_eq!(
        kinds(&report),
        BTreeSet::from([ViolationKind::Goal]),
        "{report}"
    );
    assert!(
        report
            .to_string()
            .contains("should end at its goal pose (0.3, -1, 0)"),
        "{report}"
    );
    // Driving there after the last action meets it.
    let mut there = s.plan.clone();
    let model = scenario.model(RobotId::new(0));
    let home = scenario.problem().robots[0].home;
    let last = *there.trajectories[0].waypoints.last().unwrap();
    let mut b = Builder::new(model, last.q);
    b.waypoints[0].t = last.t;
    b.go(RobotConfig {
        base: end,
        arm: home,
    });
    there.trajectories[0]
        .waypoints
        .extend(b.waypoints.into_iter().skip(1));
    let report = validate(&scenario, &there);
    assert!(report.is_valid(), "{report}");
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
        let e = refine::export::plan_json(
            &s.scenario,
            &s.plan,
            std::path::Path::new("."),
            refine::export::JsonSamples::Dense,
        )
        .unwrap_err();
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

/// The box at the grasp's lever arm from the gripper, at `t`, by linear
/// interpolation of the waypoints (the plan's motion model) and kin's FK.
fn held_box_at(s: &hand_plans::Single, t: f64) -> hcsp_core::Pose {
    let w = &s.plan.trajectories[0].waypoints;
    let i = w.partition_point(|p| p.t <= t).clamp(1, w.len() - 1);
    let (a, b) = (w[i - 1], w[i]);
    let f = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
    let (qa, qb) = (a.q.to_array(), b.q.to_array());
    let q = RobotConfig::from_array(&std::array::from_fn(|k| qa[k] + f * (qb[k] - qa[k])));
    let model = s.scenario.model(RobotId::new(0));
    model.tcp_pose(&q) * s.grasp
}

#[test]
fn a_held_object_lowered_onto_another_object_collides_with_it() {
    // single_blocked.ron: "other" stands 5 cm east of where the box is put
    // down, their footprints overlapping 2 cm along x. As the box comes down,
    // it sinks into "other" from above; the fingers and the hand never touch
    // it (they are within 1 cm of the box's centre along x, and above it).
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/hand_plans/single_blocked.ron");
    let s = hand_plans::single_in(file, [0.0, 0.0], 0.025);
    let p = s.scenario.problem();
    let (boxed, other) = (
        p.movable_by_name("box").unwrap(),
        p.movable_by_name("other").unwrap(),
    );
    let report = validate(&s.scenario, &s.plan);
    let runs = |pred: &dyn Fn(&Body, &Body) -> bool| -> Vec<(f64, f64)> {
        report
            .of_kind(ViolationKind::Collision)
            .filter_map(|v| match v {
                Violation::Collision {
                    a, b, first, last, ..
                } if pred(a, b) || pred(b, a) => Some((*first, *last)),
                _ => None,
            })
            .collect()
    };
    let held = runs(&|a, b| {
        matches!(a, Body::Held { object, .. } if *object == boxed) && *b == Body::Movable(other)
    });
    let touched_by_links =
        runs(&|a, b| matches!(a, Body::Link { .. }) && *b == Body::Movable(other));
    assert!(touched_by_links.is_empty(), "{report}");
    assert_eq!(held.len(), 1, "{report}");

    // Derived: the first 240 Hz sample of the transfer at which the box's
    // lowest corner is below the top of "other" (the overlap along x, 2 cm,
    // and along y, 5 cm, is larger): a held object is a rigid part of its
    // robot, so any touch collides, not only one deeper than the resting
    // tolerance objects at rest get.
    let release = s.plan.schedule[1].end;
    let grasp = s.plan.schedule[0].end;
    // Both boxes stand upright (the box only turned about z, by π), so their
    // penetration depth is the smallest overlap of their bounding boxes along
    // x, y and z.
    let centre = p.object(other).initial_pose.translation.vector;
    let half = [0.035, 0.025, 0.075];
    let depth_at = |t: f64| {
        let pose = held_box_at(&s, t);
        let corners: Vec<nalgebra::Point3<f64>> = (0..8)
            .map(|i| {
                let sign = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
                pose * nalgebra::Point3::new(
                    sign(1) * half[0],
                    sign(2) * half[1],
                    sign(4) * half[2],
                )
            })
            .collect();
        (0..3)
            .map(|axis| {
                let lo = corners
                    .iter()
                    .map(|c| c[axis])
                    .fold(f64::INFINITY, f64::min);
                let hi = corners
                    .iter()
                    .map(|c| c[axis])
                    .fold(f64::NEG_INFINITY, f64::max);
                hi.min(centre[axis] + half[axis]) - lo.max(centre[axis] - half[axis])
            })
            .fold(f64::INFINITY, f64::min)
    };
    let tol = 0.0;
    let hz = hcsp_core::SIMULATION_HZ;
    let k0 = (grasp * hz).ceil() as usize;
    let k1 = (release * hz).floor() as usize;
    let first_k = (k0..=k1)
        .find(|&k| depth_at(k as f64 / hz) > tol)
        .expect("the box sinks into \"other\" before the release");
    // The validator's geometry is f32 (about 0.2 µm at these coordinates): a sample within
    // 10 µm of the threshold may go either way, and the box comes down only about 1 µm per
    // sample there, so the first contact is between that sample and the first 10 µm in.
    let clear_k = (first_k..=k1)
        .find(|&k| depth_at(k as f64 / hz) > tol + 1e-5)
        .expect("the box sinks 10 µm into \"other\" before the release");
    assert!(clear_k - first_k <= 12, "{first_k}..{clear_k}");
    assert!(depth_at((first_k - 1) as f64 / hz) < tol - 1e-5);
    let (first, last) = held[0];
    assert!(
        (first_k..=clear_k).any(|k| (first - k as f64 / hz).abs() < 1e-9),
        "first {first} s, derived {} s (or up to the first sample clearly in)",
        first_k as f64 / hz
    );
    // Held until the release (and within one step after it, while the hand
    // still touches the box it let go of); then the two boxes rest in each other.
    assert!(
        last >= release - 1.0 / hz && last <= release + 1.0 / hz,
        "last {last} s, release {release} s"
    );
    let resting = runs(&|a, b| *a == Body::Movable(boxed) && *b == Body::Movable(other));
    assert_eq!(resting.len(), 1, "{report}");
    assert!(
        resting[0].0 >= release - 1e-9 && resting[0].0 <= release + 2.0 / hz,
        "{resting:?}, release {release} s"
    );
}

/// A grasp of an object wider than the robot's gripper opens is refused, whatever the rest of
/// the plan does: the opening is the file's `gripper:`, else the Panda hand's 0.08 m.
#[test]
fn a_grasp_wider_than_the_gripper_opens_is_an_assignment_violation() {
    let s = single([0.0, 0.0]);
    assert!(validate(&s.scenario, &s.plan).is_valid());
    let with_opening = |max_opening: f64| {
        let mut p = s.scenario.problem().clone();
        p.robots[0].gripper = Some(hcsp_core::Gripper {
            max_opening,
            depth: 0.022,
        });
        Scenario::new(p, s.scenario.file()).unwrap()
    };
    // The box is 0.07 × 0.05 m across: a 0.04 m hand takes it in no grasp.
    let narrow = validate(&with_opening(0.04), &s.plan);
    assert_eq!(
        kinds(&narrow),
        BTreeSet::from([ViolationKind::Assignment]),
        "{narrow}"
    );
    let text = narrow.to_string();
    assert!(
        text.contains("m across the fingers, but r1's gripper opens to 0.0400 m"),
        "{text}"
    );
    assert!(validate(&with_opening(0.08), &s.plan).is_valid());
}
