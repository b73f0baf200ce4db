//! Scenarios and an independent dense re-checker (trajectories sampled every 1/240 s, kin's FK
//! and geom's checker directly — not drrt's edge checker) shared by the tests and the bench.

#![allow(
    dead_code,
    unreachable_pub,
    clippy::unwrap_used,
    clippy::needless_range_loop
)] // shared test helpers; tests may unwrap

use drrt::{CompositePlan, CompositeProblem};
use geom::{Checker, Contact, ObjectFilter, RobotState};
use hcsp_core::{BasePose, Pose, RobotId, SIMULATION_HZ};
use kin::Scenario;
use prm::{BaseRoadmap, BaseSpace, Limits, Params, RobotValidity, RobotWorld};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// A fixture scenario by file name.
pub fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name);
    Scenario::load(&path).unwrap()
}

/// Two robots far apart in crossing.ron, for ordering tests: r1 drives 4 m (8 s) along
/// `ORDERED_R1`; r2's action is two short steps along `ORDERED_R2` (start, approach, goal).
pub const ORDERED_R1: [BasePose; 2] = [
    BasePose::new(-2.0, -2.0, 0.0),
    BasePose::new(2.0, -2.0, 0.0),
];
/// See [`ORDERED_R1`].
pub const ORDERED_R2: [BasePose; 3] = [
    BasePose::new(-2.0, 2.0, 0.0),
    BasePose::new(-1.5, 2.0, 0.0),
    BasePose::new(-1.0, 2.0, 0.0),
];

/// Robot `i`.
pub fn robot(i: usize) -> RobotId {
    RobotId::new(i)
}

/// A prm base roadmap for robot `r` from `start` to `goal` (arm at home, nothing held, all the
/// movable objects as obstacles), solved with a fixed seed, then grown by 300 more samples: when
/// the straight motion is free, prm stops at two vertices, and the composite search needs
/// alternatives (detours) on the roadmap.
pub fn base_roadmap(
    sc: &Scenario,
    r: RobotId,
    start: BasePose,
    goal: BasePose,
    seed: u64,
) -> BaseRoadmap {
    let world = RobotWorld {
        model: sc.model(r),
        geometry: sc.geometry(r),
        scene: sc.scene(),
        objects: sc.initial_layout(),
        filter: ObjectFilter::All,
        held: None,
    };
    let rest = hcsp_core::RobotConfig {
        base: start,
        arm: sc.problem().robot(r).home,
    };
    let mut validity = RobotValidity::new(world, rest).unwrap();
    let space = BaseSpace::new(sc.problem().robot(r).base_limits);
    let mut map = BaseRoadmap::new(space, start, goal, Params::default(), &mut validity).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    map.solve(&mut validity, &mut rng, Limits::samples(20_000))
        .unwrap();
    map.grow(300, &mut validity, &mut rng);
    map
}

/// A hand-built roadmap: just `start`, `goal` and the straight edge between them.
pub fn straight(sc: &Scenario, r: RobotId, start: BasePose, goal: BasePose) -> BaseRoadmap {
    let space = BaseSpace::new(sc.problem().robot(r).base_limits);
    BaseRoadmap::new(
        space,
        start,
        goal,
        Params::default(),
        &mut |_: &BasePose| true,
    )
    .unwrap()
}

/// Re-checks a plan densely, every 1/240 s: each robot at `Trajectory::at(t)`, holding what its
/// current segment holds, against every other robot (held objects both ways), the fixed scene
/// and the movable objects where they are at `t` (initial layout; an object released by a
/// completing holding segment lies where the gripper left it — FK at the segment's goal — from
/// the segment's end on; held objects are out of the world; a segment's exempt objects are not
/// obstacles to its robot). Returns the first collision (time
/// and contact) and the number of instants checked.
pub fn dense_recheck(
    sc: &Scenario,
    problem: &CompositeProblem,
    plan: &CompositePlan,
) -> (Option<(f64, Contact)>, usize) {
    let n = problem.robots().len();
    let mut fk: Vec<Vec<Pose>> = (0..n)
        .map(|r| vec![Pose::identity(); sc.model(robot(r)).link_count()])
        .collect();
    let mut checker = Checker::new();
    let steps = (plan.makespan * SIMULATION_HZ).ceil() as usize;
    // Releases: (time, object, pose), from FK at the releasing segment's goal.
    let mut releases = Vec::new();
    for (r, track) in problem.robots().iter().enumerate() {
        for (k, seg) in track.segments.iter().enumerate() {
            if let (true, Some(att)) = (seg.completes, seg.hold) {
                let mut poses = vec![Pose::identity(); sc.model(robot(r)).link_count()];
                sc.model(robot(r)).fk(&seg.config(seg.goal), &mut poses);
                releases.push((
                    plan.segment_ends[r][k],
                    att.object,
                    poses[att.link] * att.link_from_object,
                ));
            }
        }
    }
    releases.sort_by(|a, b| a.0.total_cmp(&b.0));
    for step in 0..=steps {
        let t = (step as f64 / SIMULATION_HZ).min(plan.makespan);
        let mut layout = problem.initial_layout().clone();
        for (end, object, pose) in &releases {
            if *end <= t {
                layout.set_pose(*object, pose);
            }
        }
        let mut held = Vec::with_capacity(n);
        let mut obstacles: Vec<Vec<hcsp_core::MovableId>> = Vec::with_capacity(n);
        for r in 0..n {
            let q = plan.trajectories[r]
                .at(t)
                .unwrap_or(problem.robots()[r].start);
            sc.model(robot(r)).fk(&q, &mut fk[r]);
            // The segment the robot is in at t: the first whose goal is reached after t.
            let segs = &problem.robots()[r].segments;
            let k = plan.segment_ends[r]
                .iter()
                .position(|&e| e > t)
                .unwrap_or(segs.len().saturating_sub(1));
            let h = segs.get(k).and_then(|s| s.hold);
            // The objects the segment may touch (the one about to be grasped) are not obstacles.
            obstacles.push(
                layout
                    .ids()
                    .filter(|m| segs.get(k).is_none_or(|s| !s.exempt.contains(m)))
                    .collect(),
            );
            if let Some(att) = &h {
                layout.remove(att.object);
            }
            held.push(h);
        }
        for a in 0..n {
            let sa = RobotState::new(sc.geometry(robot(a)), &fk[a], held[a].as_ref()).unwrap();
            if let Some(c) =
                checker.robot_vs_world(&sa, sc.scene(), &layout, ObjectFilter::Only(&obstacles[a]))
            {
                return (Some((t, c)), step + 1);
            }
            for b in a + 1..n {
                let sb = RobotState::new(sc.geometry(robot(b)), &fk[b], held[b].as_ref()).unwrap();
                if let Some(c) = checker.robot_vs_robot(&sa, &sb) {
                    return (Some((t, c)), step + 1);
                }
            }
        }
    }
    (None, steps + 1)
}
