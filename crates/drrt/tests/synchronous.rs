//! The synchronous baseline: lockstep phases, idle robots, orderings as later phases, and
//! phases whose lockstep collides planned robot by robot.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::*;
use drrt::{CompositeProblem, Options, RobotTrack, Segment};
use hcsp_core::BasePose;
use prm::BaseRoadmap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn track<'a>(sc: &'a kin::Scenario, r: usize, segments: Vec<Segment<'a>>) -> RobotTrack<'a> {
    RobotTrack {
        robot: robot(r),
        model: sc.model(robot(r)),
        geometry: sc.geometry(robot(r)),
        start: segments[0].config(segments[0].start),
        segments,
    }
}

#[test]
fn phases_run_in_lockstep_and_idle_robots_hold_still() {
    // r1: two actions (2 m, then 0.5 m); r2: one action (4 m). Far apart (left room / right room).
    let sc = scenario("crossing.ron");
    let (a0, a1) = (
        BasePose::new(-6.0, -2.5, 0.0),
        BasePose::new(-4.0, -2.5, 0.0),
    );
    let a2 = BasePose::new(-3.5, -2.5, 0.0);
    let (b0, b1) = (BasePose::new(-2.0, 2.0, 0.0), BasePose::new(2.0, 2.0, 0.0));
    let maps: Vec<BaseRoadmap> = vec![
        straight(&sc, robot(0), a0, a1),
        straight(&sc, robot(0), a1, a2),
        straight(&sc, robot(1), b0, b1),
    ];
    let seq = |r: usize| sc.problem().plan.sequence(robot(r)).to_vec();
    let home = sc.problem().robot(robot(0)).home;
    let tracks = vec![
        track(
            &sc,
            0,
            vec![
                Segment::base(&maps[0], home, seq(0)[0]).completing(),
                Segment::base(&maps[1], home, seq(0)[1]).completing(),
            ],
        ),
        track(
            &sc,
            1,
            vec![Segment::base(&maps[2], home, seq(1)[0]).completing()],
        ),
    ];
    let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[]).unwrap();
    let sync = drrt::synchronous(&problem).unwrap();
    assert_eq!(dense_recheck(&sc, &problem, &sync).0, None);
    // Phase 0 lasts r2's 8 s; r1 then does its second action from 8 s to 9 s.
    let span = |a| *sync.schedule.iter().find(|s| s.action == a).unwrap();
    assert!((span(seq(0)[0]).end - 4.0).abs() < 1e-9);
    assert!((span(seq(0)[1]).start - 8.0).abs() < 1e-9);
    assert!((span(seq(0)[1]).end - 9.0).abs() < 1e-9);
    assert!((span(seq(1)[0]).end - 8.0).abs() < 1e-9);
    assert!((sync.makespan - 9.0).abs() < 1e-9);
    assert_eq!(sync.makespan_steps, 2160);
    // r1 holds still at its first goal from 4 s to 8 s.
    let q = sync.trajectories[0].at(6.0).unwrap();
    assert!((q.base.x - a1.x).abs() < 1e-9);
    // Asynchronously, r1 goes straight on: done at 5 s, makespan 8 s.
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let plan = drrt::plan(&problem, &Options::default(), &mut rng).unwrap();
    assert!((plan.makespan - 8.0).abs() < 1e-9);
    assert!((plan.segment_ends[0][1] - 5.0).abs() < 1e-9);
}

#[test]
fn an_ordering_puts_the_waiting_action_in_the_next_phase() {
    let sc = scenario("crossing.ron");
    let [s1, g1] = ORDERED_R1;
    let [s2, m2, g2] = ORDERED_R2;
    let maps = [
        straight(&sc, robot(0), s1, g1),
        straight(&sc, robot(1), s2, m2),
        straight(&sc, robot(1), m2, g2),
    ];
    let (x1, x2) = (
        sc.problem().plan.sequence(robot(0))[0],
        sc.problem().plan.sequence(robot(1))[0],
    );
    let home = sc.problem().robot(robot(0)).home;
    let tracks = vec![
        track(&sc, 0, vec![Segment::base(&maps[0], home, x1).completing()]),
        track(
            &sc,
            1,
            vec![
                Segment::base(&maps[1], home, x2),
                Segment::base(&maps[2], home, x2).completing(),
            ],
        ),
    ];
    let order = hcsp_core::Ordering {
        before: x1,
        after: x2,
    };
    let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[order]).unwrap();
    let sync = drrt::synchronous(&problem).unwrap();
    assert_eq!(dense_recheck(&sc, &problem, &sync).0, None);
    // x1 (4 m, 8 s) is phase 0; x2 waits for it, so it is phase 1: r2 holds still until 8 s,
    // then drives its two 0.5 m segments (1 s each).
    let q = sync.trajectories[1].at(4.0).unwrap();
    assert!((q.base.x - s2.x).abs() < 1e-9);
    assert!((sync.segment_ends[0][0] - 8.0).abs() < 1e-9);
    assert!((sync.segment_ends[1][0] - 9.0).abs() < 1e-9);
    assert!(
        (sync.segment_ends[1][1] - 10.0).abs() < 1e-9,
        "{:?}",
        sync.segment_ends
    );
    assert!((sync.makespan - 10.0).abs() < 1e-9);
}

/// r1 drives 3 m east along y = -0.6 (through the opening, 6 s), r2 4 m south along x = -2
/// (8 s), each on a straight one-edge roadmap. In lockstep (both from t = 0 at full speed,
/// 0.5 m/s) r1 is at x = -4.5 + 0.5 t and r2 at y = 1.5 - 0.5 t, and their 0.6 m bases overlap
/// while |x + 2| < 0.6 and |y + 0.6| < 0.6, i.e. for 3.8 s < t < 5.4 s. So the phase must be
/// planned: r2 first (r1's goal, 0.5 m from r2's line, blocks it for good), r1 waiting for it.
/// The phase still starts for both at 0 and ends when the later one arrives.
#[test]
fn a_crossing_that_collides_in_lockstep_is_planned_within_its_phase() {
    let sc = scenario("crossing.ron");
    let (s1, g1) = (
        BasePose::new(-4.5, -0.6, 0.0),
        BasePose::new(-1.5, -0.6, 0.0),
    );
    let (s2, g2) = (BasePose::new(-2.0, 1.5, PI), BasePose::new(-2.0, -2.5, PI));
    let solo = [3.0 / 0.5, 4.0 / 0.5];
    // The overlap of the bases in lockstep, from the two lines alone.
    let lockstep_overlap = |t: f64| {
        let (x1, y2) = (s1.x + 0.5 * t.min(solo[0]), s2.y - 0.5 * t.min(solo[1]));
        (x1 - s2.x).abs() < 0.6 && (y2 - s1.y).abs() < 0.6
    };
    assert!(lockstep_overlap(4.6) && !lockstep_overlap(3.7) && !lockstep_overlap(5.5));
    let maps = [
        straight(&sc, robot(0), s1, g1),
        straight(&sc, robot(1), s2, g2),
    ];
    let home = sc.problem().robot(robot(0)).home;
    let tracks = (0..2)
        .map(|r| {
            let a = sc.problem().plan.sequence(robot(r))[0];
            track(&sc, r, vec![Segment::base(&maps[r], home, a).completing()])
        })
        .collect();
    let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[]).unwrap();
    let sync = drrt::synchronous(&problem).unwrap();
    // Free at 240 Hz, checked by the tests' own dense re-check.
    let (hit, checked) = dense_recheck(&sc, &problem, &sync);
    assert!(hit.is_none(), "{hit:?}");
    assert!(checked > 0);
    // Not the lockstep execution: r1 waited for r2 (r2 cannot wait for r1, whose goal is in
    // its way), arriving only once r2's base has left r1's line (y < -1.2, after 5.4 s of
    // r2's drive), 1.6 s of r1's drive later at the earliest.
    let ends = [sync.segment_ends[0][0], sync.segment_ends[1][0]];
    assert!((ends[1] - solo[1]).abs() < 1e-6, "{ends:?}");
    assert!(ends[0] >= 5.4 + 1.6 - 1e-6, "{ends:?}");
    // One phase, entered by both at t = 0, which ends when the later of them arrives.
    let span = |r: usize| {
        let a = sc.problem().plan.sequence(robot(r))[0];
        *sync.schedule.iter().find(|s| s.action == a).unwrap()
    };
    // r2 sets off at once; r1 stands at its start until it sets off (its span starts then).
    assert_eq!(span(1).start, 0.0);
    let still = sync.trajectories[0].at(span(0).start).unwrap();
    assert!((still.base.x - s1.x).abs() < 1e-9 && (still.base.y - s1.y).abs() < 1e-9);
    assert!(
        (sync.makespan - ends[0].max(ends[1])).abs() < 1e-9,
        "{ends:?}"
    );
}

#[test]
fn an_ordering_across_phases_moves_the_waiting_action_to_a_later_phase() {
    // r1: two actions (2 m, then 0.5 m); r2: one action (1 m) that must wait for r1's second
    // action. Phases by longest path: r1's actions in phases 0 and 1, r2's in phase 2 (it idles
    // through phases 0 and 1). Before, r2's action was in phase 0 and the plan was refused.
    let sc = scenario("crossing.ron");
    let (a0, a1, a2) = (
        BasePose::new(-6.0, -2.5, 0.0),
        BasePose::new(-4.0, -2.5, 0.0),
        BasePose::new(-3.5, -2.5, 0.0),
    );
    let (b0, b1) = (BasePose::new(-2.0, 2.0, 0.0), BasePose::new(-1.0, 2.0, 0.0));
    let maps: Vec<BaseRoadmap> = vec![
        straight(&sc, robot(0), a0, a1),
        straight(&sc, robot(0), a1, a2),
        straight(&sc, robot(1), b0, b1),
    ];
    let seq = |r: usize| sc.problem().plan.sequence(robot(r)).to_vec();
    let home = sc.problem().robot(robot(0)).home;
    let tracks = vec![
        track(
            &sc,
            0,
            vec![
                Segment::base(&maps[0], home, seq(0)[0]).completing(),
                Segment::base(&maps[1], home, seq(0)[1]).completing(),
            ],
        ),
        track(
            &sc,
            1,
            vec![Segment::base(&maps[2], home, seq(1)[0]).completing()],
        ),
    ];
    let order = hcsp_core::Ordering {
        before: seq(0)[1],
        after: seq(1)[0],
    };
    let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[order]).unwrap();
    let sync = drrt::synchronous(&problem).unwrap();
    assert_eq!(dense_recheck(&sc, &problem, &sync).0, None);
    let span = |a| *sync.schedule.iter().find(|s| s.action == a).unwrap();
    // Phase 0: r1's first action (4 s); phase 1: its second (1 s); phase 2: r2's (2 s).
    assert!((span(seq(0)[0]).end - 4.0).abs() < 1e-9);
    assert!((span(seq(0)[1]).end - 5.0).abs() < 1e-9);
    assert!((span(seq(1)[0]).start - 5.0).abs() < 1e-9);
    assert!((span(seq(1)[0]).end - 7.0).abs() < 1e-9);
    assert!((sync.makespan - 7.0).abs() < 1e-9);
    // r2 holds still at its start through phases 0 and 1.
    let q = sync.trajectories[1].at(4.5).unwrap();
    assert!((q.base.x - b0.x).abs() < 1e-9);
}

/// A base roadmap that is the chain of `path`'s poses (every vertex on the way a stop).
fn chain(sc: &kin::Scenario, r: usize, path: &[BasePose]) -> BaseRoadmap {
    let space = prm::BaseSpace::new(sc.problem().robot(robot(r)).base_limits);
    BaseRoadmap::chain(space, path, prm::Params::default(), &mut |_: &BasePose| {
        true
    })
    .unwrap()
}

#[test]
fn a_robot_idle_in_anothers_way_moves_on_along_its_next_path_and_parks() {
    // r2 ends its first action (phase 0) at (0, 1), on the line r1 drives in phase 1; r2's
    // second action waits for r1's (≺: phase 2) and leads north, away from r1's line. Both
    // roadmaps are single paths, so r1 cannot go round r2: holding still, r2 blocks the
    // phase in every order; moving on 0.8 m along its next path and parking there, it does
    // not.
    let sc = scenario("crossing.ron");
    let seq = |r: usize| sc.problem().plan.sequence(robot(r)).to_vec();
    let home = sc.problem().robot(robot(0)).home;
    let pose = |x: f64, y: f64| BasePose::new(x, y, 0.0);
    let maps: Vec<BaseRoadmap> = vec![
        straight(&sc, robot(0), pose(2.0, -2.0), pose(2.0, 1.0)),
        straight(&sc, robot(0), pose(2.0, 1.0), pose(-2.0, 1.0)),
        straight(&sc, robot(1), pose(-1.5, 1.0), pose(0.0, 1.0)),
        chain(&sc, 1, &[pose(0.0, 1.0), pose(0.0, 1.8), pose(0.0, 2.4)]),
    ];
    let tracks = vec![
        track(
            &sc,
            0,
            vec![
                Segment::base(&maps[0], home, seq(0)[0]).completing(),
                Segment::base(&maps[1], home, seq(0)[1]).completing(),
            ],
        ),
        track(
            &sc,
            1,
            vec![
                Segment::base(&maps[2], home, seq(1)[0]).completing(),
                Segment::base(&maps[3], home, seq(1)[1]).completing(),
            ],
        ),
    ];
    let order = hcsp_core::Ordering {
        before: seq(0)[1],
        after: seq(1)[1],
    };
    let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[order]).unwrap();
    let sync = drrt::synchronous(&problem).unwrap();
    assert_eq!(dense_recheck(&sc, &problem, &sync).0, None);
    let span = |a| *sync.schedule.iter().find(|s| s.action == a).unwrap();
    // Phase 0 (6 s): both first actions. Phase 1: r1's 4 m (8 s) while r2 makes room.
    assert!(
        (span(seq(0)[1]).end - 14.0).abs() < 1e-9,
        "{:?}",
        sync.schedule
    );
    // r2 stands on r1's line at the end of phase 0 and is off it while r1 passes.
    let q = |r: usize, t: f64| sync.trajectories[r].at(t).unwrap().base;
    assert!(q(1, 6.0).x.abs() < 1e-9 && (q(1, 6.0).y - 1.0).abs() < 1e-9);
    let passing = (6.0..14.0)
        .step_by_float(0.05)
        .find(|&t| q(0, t).x.abs() < 0.05);
    let t = passing.expect("r1 passes x = 0");
    assert!(
        q(1, t).y >= 1.8 - 1e-9,
        "r2 at {:?} when r1 passes",
        q(1, t)
    );
    // r2's second action runs in phase 2, after r1's (≺), from where it parked: the rest of
    // its path, 0.6 m (1.2 s).
    assert!(span(seq(1)[1]).end >= span(seq(0)[1]).end);
    assert!((sync.makespan - 15.2).abs() < 1e-9, "{}", sync.makespan);
    assert!((q(1, sync.makespan).y - 2.4).abs() < 1e-9);
}

/// `start, start + step, …` below `end`.
trait StepByFloat {
    fn step_by_float(self, step: f64) -> Box<dyn Iterator<Item = f64>>;
}

impl StepByFloat for std::ops::Range<f64> {
    fn step_by_float(self, step: f64) -> Box<dyn Iterator<Item = f64>> {
        let n = ((self.end - self.start) / step).ceil() as usize;
        Box::new((0..n).map(move |i| self.start + step * i as f64))
    }
}
