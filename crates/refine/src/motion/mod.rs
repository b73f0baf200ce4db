//! Step 3 — individual motion planning (Section III-D).
//!
//! Each robot alone (the other robots ignored), action by action in its
//! sequence, solves three motion problems on prm roadmaps and takes Step 2's
//! two straight lines ([`ApproachRetreat`](crate::transitions::ApproachRetreat)) between them:
//!
//! 1. **base**: from where the robot stands (its start, or the base pose of
//!    its previous action) to the base pose of the action's transition
//!    configuration, the arm at home, carrying the object in a transfer;
//! 2. **approach**: the arm from home to the start of the straight approach
//!    (the pre-grasp configuration, or above the placement), the base fixed;
//! 3. **enter**: the straight approach itself, a chain roadmap
//!    ([`prm::Roadmap::chain`]) through Step 2's IK points; the grasp
//!    (transit) or the placement (transfer) happens at its goal, so this
//!    segment *completes* the action;
//! 4. **leave**: the straight retreat, a chain too: the object lifted off its
//!    support, or the empty hand backing out from it;
//! 5. **retract**: the arm back home from the retreat's end — holding the
//!    object after a grasp, empty-handed after a placement.
//!
//! Step 4 follows the two chains as they are ([`drrt::Segment::keep_path`]).
//!
//! A robot with `return_to_start` then drives back to its start (one with an end pose in the
//! goal, to that pose); any other
//! robot that would stand in the way of another robot's transition
//! configuration still to come (touching it, or within 1.5 m of it) drives to
//! the nearest spot clear of those and of the other robots' starts: a *park*
//! segment, which Step 4 may leave out where nobody passes the robot standing.
//! (A robot whose start arm is not at home first folds it: a *stow* segment.)
//!
//! Collisions are checked against the fixed scene and the movable objects
//! Step 1 cached for the action ([`ActionObstacles`](crate::placements::ActionObstacles)), where an object the
//! plan may leave in either of two places counts in both (one "layer" of
//! objects per alternative). The object the action grasps or places is an
//! obstacle to every segment but the two straight lines, which check it
//! without margin (the fingers pass it as closely as Step 2's IK put them);
//! the hand meets it only at the grasp or release instant, at the end of the
//! approach and the start of the retreat. The held object is never an
//! obstacle of its holder.
//!
//! Base roadmaps are grown past their first solution
//! ([`MotionOptions::base_growth`]) so that Step 4 can detour, not only wait;
//! then the shortest path is validated again, because drrt's synchronous mode
//! follows it and trusts prm's edges. Every roadmap draws from its own stream,
//! derived from (seed, action, segment, attempt): re-planning one action after
//! a backtrack changes nothing else.
//!
//! On failure the step names the action and segment, with a
//! [`ConstraintKind::Motion`] cause, so that the orchestrator can ask Step 2
//! for another transition configuration of that action.
//!
//! The files: `options.rs` (what Step 3 is asked), `segments.rs` (its answer),
//! `error.rs`, `planner.rs` (one robot's segments, action by action),
//! `park.rs` (where a robot goes after its last action) and `cache.rs` (the
//! roadmaps remembered across backtracks).

mod cache;
mod error;
mod options;
mod park;
mod planner;
mod segments;

pub use cache::MotionCache;
pub use error::{MotionError, MotionFailure};
pub use options::{MotionOptions, MotionRequest};
pub use segments::{MotionSegment, Roadmaps, RobotMotions, SegmentKind};

use hcsp_core::{Cause, ConstraintKind, RobotId, StepStats, Subject};
use kin::Scenario;
use planner::Planner;
use std::time::Instant;

/// Runs Step 3 for every robot. (The failure is boxed: it is rare and large.)
pub fn solve(
    scenario: &Scenario,
    request: &MotionRequest<'_>,
) -> Result<Roadmaps, Box<MotionFailure>> {
    solve_cached(scenario, request, &mut MotionCache::new())
}

/// [`solve`], reusing (and adding to) the roadmaps in `cache`: the answer is
/// the same as without it, only cheaper when a segment's inputs repeat.
pub fn solve_cached(
    scenario: &Scenario,
    request: &MotionRequest<'_>,
    cache: &mut MotionCache,
) -> Result<Roadmaps, Box<MotionFailure>> {
    let started = Instant::now();
    let problem = scenario.problem();
    let mut stats = StepStats::default();
    let mut robots = Vec::with_capacity(problem.robots.len());
    for (i, spec) in problem.robots.iter().enumerate() {
        let robot = RobotId::new(i);
        let mut planner = Planner {
            scenario,
            request,
            robot,
            segments: Vec::new(),
            at: spec.start.base,
            stats: &mut stats,
            cache: &mut *cache,
        };
        let home = spec.home;
        let result = (|| {
            let sequence = problem.plan.sequence(robot);
            if let Some(&first) = sequence.first()
                && spec.start.arm != home
            {
                planner.arm(first, SegmentKind::Stow, spec.start.arm, home, None, None)?;
            }
            for &a in sequence {
                planner.action(a)?;
            }
            if let Some(end) = spec.final_base()
                && let Some(&last) = sequence.last()
            {
                planner.base(last, SegmentKind::Return, end, None)?;
            } else if request.options.park
                && let Some(&last) = sequence.last()
                && let Some(spot) = planner
                    .parking(last)
                    .map_err(|e| (last, SegmentKind::Park, e))?
            {
                planner.base(last, SegmentKind::Park, spot, None)?;
            }
            Ok(())
        })();
        if let Err((action, segment, error)) = result {
            stats.failures += 1;
            stats.wall_time_s = started.elapsed().as_secs_f64();
            let cause = Cause::new(ConstraintKind::Motion)
                .at_action(action)
                .with(Subject::Robot(robot));
            return Err(Box::new(MotionFailure {
                cause,
                action,
                segment,
                error,
                detail: problem.describe_action(action).to_string(),
                stats,
            }));
        }
        let segments = planner.segments;
        robots.push(RobotMotions { robot, segments });
    }
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(Roadmaps { robots, stats })
}
