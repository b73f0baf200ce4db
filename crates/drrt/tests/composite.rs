//! The composite search on the crossing and Fig. 1 scenes, re-checked densely by an independent
//! checker (tests/common).

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::*;
use drrt::{CompositePlan, CompositeProblem, DrrtError, Options, RobotTrack, Segment};
use hcsp_core::{ActionId, BasePose, RobotConfig, Trajectory, Waypoint};
use kin::Scenario;
use prm::BaseRoadmap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

const R1_START: BasePose = BasePose::new(-5.0, -1.0, 0.0);
const R1_GOAL: BasePose = BasePose::new(-1.2, -1.8, 0.0);
const R2_START: BasePose = BasePose::new(-1.0, -0.6, PI);
const R2_GOAL: BasePose = BasePose::new(-5.0, -2.5, PI);

fn first_action(sc: &Scenario, r: usize) -> ActionId {
    sc.problem().plan.sequence(robot(r))[0]
}

/// One base segment per robot, completing each robot's first action.
fn tracks<'a>(sc: &'a Scenario, maps: &'a [BaseRoadmap]) -> Vec<RobotTrack<'a>> {
    maps.iter()
        .enumerate()
        .map(|(r, map)| {
            let home = sc.problem().robot(robot(r)).home;
            let seg = Segment::base(map, home, first_action(sc, r)).completing();
            RobotTrack {
                start: seg.config(seg.start),
                ..RobotTrack::of_scenario(sc, robot(r), vec![seg])
            }
        })
        .collect()
}

fn crossing_maps(sc: &Scenario) -> Vec<BaseRoadmap> {
    vec![
        base_roadmap(sc, robot(0), R1_START, R1_GOAL, 1),
        base_roadmap(sc, robot(1), R2_START, R2_GOAL, 2),
    ]
}

fn solve(problem: &CompositeProblem, seed: u64) -> CompositePlan {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    drrt::plan(problem, &Options::default(), &mut rng).unwrap()
}

/// Each robot on its own shortest roadmap path at full speed from t = 0, ignoring the others.
fn naive(problem: &CompositeProblem, maps: &mut [BaseRoadmap]) -> CompositePlan {
    let mut trajectories = Vec::new();
    let mut ends = Vec::new();
    for (r, map) in maps.iter_mut().enumerate() {
        let track = &problem.robots()[r];
        let path = map.shortest_path(map.start(), map.goal()).unwrap();
        let mut t = 0.0;
        let mut waypoints: Vec<Waypoint> = Vec::new();
        for v in path.vertices {
            let q = track.segments[0].config(v);
            if let Some(last) = waypoints.last() {
                t += problem.duration(r, &last.q, &q);
            }
            waypoints.push(Waypoint { t, q });
        }
        ends.push(vec![t]);
        trajectories.push(Trajectory {
            robot: robot(r),
            waypoints,
        });
    }
    let makespan = ends.iter().map(|e| e[0]).fold(0.0, f64::max);
    CompositePlan {
        trajectories,
        schedule: vec![],
        makespan,
        makespan_steps: hcsp_core::seconds_to_steps(makespan),
        segment_ends: ends,
        stats: Default::default(),
    }
}

fn assert_timing(problem: &CompositeProblem, plan: &CompositePlan) {
    // Velocity limits hold on every trajectory piece, times increase, the makespan is the end
    // of the last robot.
    for (r, traj) in plan.trajectories.iter().enumerate() {
        for w in traj.waypoints.windows(2) {
            assert!(w[1].t > w[0].t);
            let need = problem.duration(r, &w[0].q, &w[1].q);
            assert!(
                need <= w[1].t - w[0].t + 1e-9,
                "robot {r} too fast: {need} > {}",
                w[1].t - w[0].t
            );
        }
    }
    let last = plan
        .trajectories
        .iter()
        .map(|t| t.end_time())
        .fold(0.0, f64::max);
    assert_eq!(plan.makespan, last);
    assert_eq!(plan.makespan_steps, hcsp_core::seconds_to_steps(last));
}

fn ends_at(traj: &Trajectory, q: BasePose) {
    let end = traj.waypoints.last().unwrap().q.base;
    assert!(
        (end.x - q.x).abs() < 1e-9 && (end.y - q.y).abs() < 1e-9,
        "{end:?} vs {q:?}"
    );
}

#[test]
fn two_robots_pass_each_other_in_the_opening() {
    let sc = scenario("crossing.ron");
    let maps = crossing_maps(&sc);
    let problem =
        CompositeProblem::new(tracks(&sc, &maps), sc.scene(), sc.initial_layout(), &[]).unwrap();
    // Driving their own shortest paths at the same time, they meet in the opening.
    let naive_plan = {
        let mut copies = crossing_maps(&sc);
        naive(&problem, &mut copies)
    };
    let (hit, _) = dense_recheck(&sc, &problem, &naive_plan);
    assert!(
        hit.is_some(),
        "the individual paths should collide when run together"
    );
    let plan = solve(&problem, 3);
    for t in &plan.trajectories {
        for w in &t.waypoints {
            println!(
                "{:?} {:.2} {:.2} {:.2} {:.2}",
                t.robot, w.t, w.q.base.x, w.q.base.y, w.q.base.yaw
            );
        }
    }
    println!(
        "crossing: makespan {:.2} s ({} steps), naive {:.2} s, {:?}",
        plan.makespan, plan.makespan_steps, naive_plan.makespan, plan.stats
    );
    let (hit, checked) = dense_recheck(&sc, &problem, &plan);
    assert_eq!(hit, None);
    assert!(checked > 240);
    assert_timing(&problem, &plan);
    ends_at(&plan.trajectories[0], R1_GOAL);
    ends_at(&plan.trajectories[1], R2_GOAL);
    // Someone waited or detoured: the plan is longer than the naive (colliding) one.
    assert!(plan.makespan > naive_plan.makespan);
    // Both cross x = −3 through the 1 m passage, one after the other.
    let crossing_time = |traj: &Trajectory| {
        let w = traj
            .waypoints
            .windows(2)
            .find(|w| (w[0].q.base.x + 3.0) * (w[1].q.base.x + 3.0) <= 0.0)
            .unwrap();
        (w[0].t, w[1].t)
    };
    let (a, b) = (
        crossing_time(&plan.trajectories[0]),
        crossing_time(&plan.trajectories[1]),
    );
    assert!(
        a.1 <= b.0 || b.1 <= a.0,
        "they pass the opening one after the other: {a:?} {b:?}"
    );
    // Schedule: each robot's action starts when it first moves and ends when it arrives.
    for (r, span) in plan.schedule.iter().enumerate() {
        let w = &plan.trajectories[r].waypoints;
        let first_move = w.windows(2).find(|w| w[0].q != w[1].q).unwrap()[0].t;
        assert_eq!(span.action, first_action(&sc, r));
        assert_eq!(span.start, first_move);
        assert!((span.end - plan.trajectories[r].end_time()).abs() < 1e-9);
    }
}

#[test]
fn paths_crossing_at_the_same_time_are_retimed_and_recheck_densely() {
    // An X in the open right room: equal lengths, equal speeds, crossing at (0, 1) together.
    let sc = scenario("crossing.ron");
    let (s1, g1) = (BasePose::new(-2.0, -0.5, 0.0), BasePose::new(2.0, 2.5, 0.0));
    let (s2, g2) = (BasePose::new(-2.0, 2.5, 0.0), BasePose::new(2.0, -0.5, 0.0));
    let make = || {
        vec![
            straight(&sc, robot(0), s1, g1),
            straight(&sc, robot(1), s2, g2),
        ]
    };
    let maps = make();
    let problem =
        CompositeProblem::new(tracks(&sc, &maps), sc.scene(), sc.initial_layout(), &[]).unwrap();
    let naive_plan = naive(&problem, &mut make());
    assert!(dense_recheck(&sc, &problem, &naive_plan).0.is_some());
    let plan = solve(&problem, 1);
    let (hit, checked) = dense_recheck(&sc, &problem, &plan);
    assert_eq!(hit, None);
    assert!(checked as f64 >= plan.makespan * 240.0);
    assert_timing(&problem, &plan);
    // The only way on these roadmaps: one robot waits at its start for the other.
    let waits = plan
        .trajectories
        .iter()
        .filter(|t| t.waypoints.len() >= 2 && t.waypoints[0].q == t.waypoints[1].q)
        .count();
    assert_eq!(waits, 1);
    // It waits less than the other's whole drive (re-timing shortened the wait), but some.
    println!(
        "X: makespan {:.3} s, naive {:.3} s, {:?}",
        plan.makespan, naive_plan.makespan, plan.stats
    );
    assert!(plan.makespan > naive_plan.makespan + 0.5);
    assert!(plan.makespan <= 2.0 * naive_plan.makespan + 1e-9);
}

#[test]
fn an_ordering_makes_a_robot_wait_at_its_approach() {
    // r1 drives 4 m (8 s) and completes its action; r2's action is two short segments, the
    // second completing it, and may complete only after r1's.
    let sc = scenario("crossing.ron");
    let [s1, g1] = ORDERED_R1;
    let [s2, m2, g2] = ORDERED_R2;
    let maps = [
        straight(&sc, robot(0), s1, g1),
        straight(&sc, robot(1), s2, m2),
        straight(&sc, robot(1), m2, g2),
    ];
    let (a1, a2) = (first_action(&sc, 0), first_action(&sc, 1));
    let build = |orderings: &[hcsp_core::Ordering]| {
        let home = sc.problem().robot(robot(0)).home;
        let r1 = Segment::base(&maps[0], home, a1).completing();
        let approach = Segment::base(&maps[1], home, a2);
        let finish = Segment::base(&maps[2], home, a2).completing();
        let tracks = vec![
            RobotTrack {
                robot: robot(0),
                model: sc.model(robot(0)),
                geometry: sc.geometry(robot(0)),
                start: r1.config(r1.start),
                segments: vec![r1],
            },
            RobotTrack {
                robot: robot(1),
                model: sc.model(robot(1)),
                geometry: sc.geometry(robot(1)),
                start: approach.config(approach.start),
                segments: vec![approach, finish],
            },
        ];
        CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), orderings).unwrap()
    };
    let free = solve(&build(&[]), 1);
    assert!(free.segment_ends[1][1] < free.segment_ends[0][0]);
    let problem = build(&[hcsp_core::Ordering {
        before: a1,
        after: a2,
    }]);
    let plan = solve(&problem, 1);
    assert_timing(&problem, &plan);
    assert_eq!(dense_recheck(&sc, &problem, &plan).0, None);
    let (r1_done, r2_approach, r2_done) = (
        plan.segment_ends[0][0],
        plan.segment_ends[1][0],
        plan.segment_ends[1][1],
    );
    println!("r1 done {r1_done:.2} s, r2 at approach {r2_approach:.2} s, done {r2_done:.2} s");
    assert!((r1_done - 8.0).abs() < 1e-6);
    assert!(
        r2_approach < 1.5,
        "r2 reaches its approach early: {r2_approach}"
    );
    assert!(
        r2_done >= r1_done,
        "r2 completes only after r1: {r2_done} < {r1_done}"
    );
    // r2 holds still at its approach between the two.
    let mid = plan.trajectories[1]
        .at(0.5 * (r2_approach + r1_done))
        .unwrap();
    assert!((mid.base.x - m2.x).abs() < 1e-9 && (mid.base.y - m2.y).abs() < 1e-9);
    let span = plan.schedule.iter().find(|s| s.action == a2).unwrap();
    assert_eq!((span.start, span.end), (0.0, r2_done));
}

#[test]
fn a_gate_holds_a_robot_where_it_sets_off() {
    // As above, but r2's action opens with a gate: a zero-length segment whose goal it enters
    // only after r1's action, so r2 waits at its start, not at its approach. Every search
    // honours it: the composite search, prioritized planning and the synchronous baseline.
    let sc = scenario("crossing.ron");
    let [s1, g1] = ORDERED_R1;
    let [s2, m2, g2] = ORDERED_R2;
    let maps = [
        straight(&sc, robot(0), s1, g1),
        straight(&sc, robot(1), s2, s2),
        straight(&sc, robot(1), s2, m2),
        straight(&sc, robot(1), m2, g2),
    ];
    let (a1, a2) = (first_action(&sc, 0), first_action(&sc, 1));
    let home = sc.problem().robot(robot(0)).home;
    let r1 = Segment::base(&maps[0], home, a1).completing();
    let gate = Segment::base(&maps[1], home, a2).gating();
    let approach = Segment::base(&maps[2], home, a2);
    let finish = Segment::base(&maps[3], home, a2).completing();
    let tracks = vec![
        RobotTrack {
            start: r1.config(r1.start),
            ..RobotTrack::of_scenario(&sc, robot(0), vec![r1])
        },
        RobotTrack {
            start: gate.config(gate.start),
            ..RobotTrack::of_scenario(&sc, robot(1), vec![gate, approach, finish])
        },
    ];
    let ordering = hcsp_core::Ordering {
        before: a1,
        after: a2,
    };
    let problem =
        CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[ordering]).unwrap();
    let plans = [
        ("composite", solve(&problem, 1)),
        (
            "prioritized",
            drrt::prioritized(&problem, &drrt::PriorityOptions::default()).unwrap(),
        ),
        ("synchronous", drrt::synchronous(&problem).unwrap()),
    ];
    for (name, plan) in plans {
        assert_timing(&problem, &plan);
        assert_eq!(dense_recheck(&sc, &problem, &plan).0, None, "{name}");
        let r1_done = plan.segment_ends[0][0];
        let (gate_open, r2_done) = (plan.segment_ends[1][0], plan.segment_ends[1][2]);
        println!(
            "{name}: r1 done {r1_done:.2} s, r2 sets off {gate_open:.2} s, done {r2_done:.2} s"
        );
        assert!((r1_done - 8.0).abs() < 1e-6, "{name}: {r1_done}");
        assert!(
            gate_open >= r1_done - 1e-9,
            "{name}: r2 sets off at {gate_open}"
        );
        // Still at its start halfway through r1's drive.
        let mid = plan.trajectories[1].at(0.5 * r1_done).unwrap();
        assert!(
            (mid.base.x - s2.x).abs() < 1e-9 && (mid.base.y - s2.y).abs() < 1e-9,
            "{name}: r2 at {mid:?}"
        );
        // The action's span starts after the gate: the wait is not part of it.
        let span = plan.schedule.iter().find(|s| s.action == a2).unwrap();
        assert!(span.start >= gate_open - 1e-9, "{name}: {span:?}");
        assert_eq!(span.end, r2_done, "{name}");
    }
}

#[test]
fn a_held_object_collides_with_the_other_robot() {
    // r1 drives along y = 1 carrying a long box that sticks out 0.4–1.0 m to its left (+y);
    // r2 drives down to y = 1.75, into the box's band but clear of r1's own body.
    let sc = scenario("crossing.ron");
    let (s1, g1) = (BasePose::new(-2.0, 1.0, 0.0), BasePose::new(2.0, 1.0, 0.0));
    let (s2, g2) = (BasePose::new(1.0, 2.45, 0.0), BasePose::new(1.0, 1.75, 0.0));
    let maps = [
        straight(&sc, robot(0), s1, g1),
        straight(&sc, robot(1), s2, g2),
    ];
    let object = sc.problem().movable_by_name("a").unwrap();
    let base_link = sc.model(robot(0)).link_index("base_link").unwrap();
    let held = geom::Attachment {
        object,
        shape: hcsp_core::Shape::cuboid(0.1, 0.3, 0.35),
        link: base_link,
        link_from_object: hcsp_core::Pose::translation(0.0, 0.7, 0.5),
    };
    let build = |hold: bool| {
        let mut tracks = tracks(&sc, &maps);
        if hold {
            tracks[0].segments[0].hold = Some(held);
        }
        // The box is in r1's hand, not on its table.
        let mut layout = sc.initial_layout().clone();
        layout.remove(object);
        (tracks, layout)
    };
    let (t, layout) = build(false);
    let empty = CompositeProblem::new(t, sc.scene(), &layout, &[]).unwrap();
    let free = solve(&empty, 1);
    assert_eq!(dense_recheck(&sc, &empty, &free).0, None);
    // Without the box nobody waits: both go at once, the plan is as long as r1's drive.
    assert!((free.makespan - 8.0).abs() < 1e-6, "{}", free.makespan);
    let (t, layout) = build(true);
    let holding = CompositeProblem::new(t, sc.scene(), &layout, &[]).unwrap();
    // The unplanned simultaneous drive hits the box (and only the box) ...
    let (hit, _) = dense_recheck(&sc, &holding, &free);
    let contact = hit.unwrap().1;
    assert!(
        matches!(contact.a, geom::Body::Held { .. })
            || matches!(contact.b, geom::Body::Held { .. }),
        "{contact:?}"
    );
    // ... so with it, r2 waits until r1 and its box have passed.
    let plan = solve(&holding, 1);
    assert_eq!(dense_recheck(&sc, &holding, &plan).0, None);
    assert_timing(&holding, &plan);
    let r2 = &plan.trajectories[1];
    assert_eq!(r2.waypoints[0].q, r2.waypoints[1].q, "r2 starts by waiting");
    // r1's box is beside r2's path from t ≈ 5 s on (r1 at x ≈ 0.6): r2 waits at least that long.
    assert!(r2.waypoints[1].t > 4.0, "{:?}", r2.waypoints);
    assert!(r2.end_time() > free.trajectories[1].end_time() + 4.0);
}

#[test]
fn same_seed_same_plan() {
    let sc = scenario("crossing.ron");
    let maps = crossing_maps(&sc);
    let problem =
        CompositeProblem::new(tracks(&sc, &maps), sc.scene(), sc.initial_layout(), &[]).unwrap();
    let (a, b) = (solve(&problem, 9), solve(&problem, 9));
    assert_eq!(a.trajectories, b.trajectories);
    assert_eq!(a.schedule, b.schedule);
    assert_eq!(
        a.stats.counters.tree_vertices,
        b.stats.counters.tree_vertices
    );
    assert_eq!(a.stats.counters.edge_checks, b.stats.counters.edge_checks);
}

#[test]
fn limits_end_with_a_typed_error() {
    let sc = scenario("crossing.ron");
    let maps = crossing_maps(&sc);
    let problem =
        CompositeProblem::new(tracks(&sc, &maps), sc.scene(), sc.initial_layout(), &[]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let few = Options {
        max_iterations: 3,
        ..Options::default()
    };
    let err = drrt::plan(&problem, &few, &mut rng).unwrap_err();
    assert!(
        matches!(err, DrrtError::IterationLimit { iterations: 3, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("3 iterations"));
    let past = Options {
        deadline: hcsp_core::Deadline::at(std::time::Instant::now()),
        ..Options::default()
    };
    let err = drrt::plan(&problem, &past, &mut rng).unwrap_err();
    assert!(
        matches!(err, DrrtError::TimeLimit { iterations: 0, .. }),
        "{err}"
    );
}

#[test]
fn malformed_problems_are_refused() {
    let sc = scenario("crossing.ron");
    let maps = crossing_maps(&sc);
    let mut t = tracks(&sc, &maps);
    t[1].start = RobotConfig {
        base: BasePose::new(0.0, 0.0, 0.0),
        ..t[1].start
    };
    let err = CompositeProblem::new(t, sc.scene(), sc.initial_layout(), &[]).unwrap_err();
    assert!(
        matches!(err, DrrtError::Discontinuous { segment: 0, .. }),
        "{err}"
    );
    // An ordering on an action that no segment completes.
    let t = tracks(&sc, &maps);
    let other = sc.problem().plan.sequence(robot(0))[1];
    let err = CompositeProblem::new(
        t,
        sc.scene(),
        sc.initial_layout(),
        &[hcsp_core::Ordering {
            before: other,
            after: first_action(&sc, 1),
        }],
    )
    .unwrap_err();
    assert!(
        matches!(err, DrrtError::Completion { count: 0, .. }),
        "{err}"
    );
}

#[test]
fn the_oracle_alone_solves_the_crossing() {
    // Plain dRRT (no greedy expansion): random composite samples and the oracle only.
    let sc = scenario("crossing.ron");
    let maps = crossing_maps(&sc);
    let problem =
        CompositeProblem::new(tracks(&sc, &maps), sc.scene(), sc.initial_layout(), &[]).unwrap();
    let options = Options {
        greedy: false,
        ..Options::default()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let plan = drrt::plan(&problem, &options, &mut rng).unwrap();
    println!(
        "oracle only: makespan {:.2} s, {:?}",
        plan.makespan, plan.stats
    );
    assert_eq!(plan.stats.counters.greedy_vertices, 0);
    assert!(plan.stats.counters.random_vertices > 0);
    assert_eq!(dense_recheck(&sc, &problem, &plan).0, None);
    assert_timing(&problem, &plan);
    ends_at(&plan.trajectories[0], R1_GOAL);
    ends_at(&plan.trajectories[1], R2_GOAL);
}
