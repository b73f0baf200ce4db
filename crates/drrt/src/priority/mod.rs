//! Prioritized planning: the asynchronous plan robot by robot, each robot timed against the
//! robots ranked above it, with the ranking found from where the robots actually meet.
//!
//! The composite search ([`plan`](crate::plan)) returns the first composite path it finds, and
//! in it who goes first where two robots meet is whatever its tree happened to grow. Here each
//! robot takes its fastest path through space and time (safe-interval path planning over its
//! own roadmaps, `sipp.rs`) that stays clear of the robots ranked above it and reaches the goal
//! of a segment that completes an action no earlier than the actions it waits for (≺). Which
//! robot is ranked above which is decided by a *priority tree* (`tree.rs`, after
//! Priority-Based Search): robots start unranked except for ≺, and a pair is ranked only where
//! their paths meet, trying both ways. Time stays implicit: a robot waits only where another
//! robot or an ordering makes it.
//!
//! - `tree.rs`: the priority tree, its repairs (roadmap edges banned after the dense check,
//!   `ban.rs`) and its memo of robot plans;
//! - `sipp.rs`: one robot's search, with what its searches share in `cache.rs`;
//! - `safety.rs`: what the search checks (edges against the world, pieces against the robots
//!   ranked above, the safe intervals of a vertex);
//! - `cull.rs`: discs that contain a robot over a time slot, so that most robot pairs are ruled
//!   out without a collision query;
//! - `legs.rs`: where a planned robot is over a stretch of time, as a composite check's leg;
//! - `options.rs`: the search's limits.
//!
//! Robot–robot checks in the search keep a wider clearance (`PRIORITY_MARGIN`, 5 cm instead of
//! the composite search's 5 mm), so that its many checks stay cheap; the tree's check of a
//! whole plan uses the composite search's 5 mm and the validator's 240 Hz instants. The plan
//! found is then shortcut like the composite search's. When the tree finds no plan the caller
//! falls back on the composite search. Deterministic: no randomness, fixed tie-breaks, bounded
//! by work ([`PriorityOptions::max_nodes`], [`PriorityOptions::max_expansions`]); the deadline
//! only cuts it short.

mod ban;
mod cache;
mod cull;
mod legs;
mod options;
mod safety;
mod sipp;
mod tree;

use crate::check::CompositeChecker;
use crate::error::DrrtError;
use crate::plan::{CompositePlan, PlanSource, SearchStats, assemble};
use crate::problem::CompositeProblem;
use crate::shortcut::shortcut;
use crate::timeline::Piece;
use cache::RobotCache;
use cull::SlotDiscs;
pub use options::PriorityOptions;
use prm::VertexId;
use sipp::{Above, RobotSearch};
use std::rc::Rc;
use std::time::Instant;

/// The prioritized plan: see the module docs. Fails with [`DrrtError::NoPriorityOrder`] when
/// ≺ makes robots wait for each other both ways, [`DrrtError::PriorityFailed`] when every
/// branch of the priority tree ended with a robot that found no timed path,
/// [`DrrtError::PriorityRejected`] when every branch ended with a plan that the dense check
/// rejected and repairs did not mend, [`DrrtError::TimeLimit`] at the deadline.
pub fn prioritized(
    problem: &CompositeProblem,
    options: &PriorityOptions,
) -> Result<CompositePlan, DrrtError> {
    let started = Instant::now();
    let mut checker = CompositeChecker::new(problem);
    let mut stats = SearchStats::default();
    let pieces = timed_paths(problem, options, &mut checker, &mut stats)?;
    stats.counters.config_checks = checker.checks;
    stats.counters.geom_queries = checker.queries();
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(assemble(problem, &pieces, stats))
}

/// [`prioritized`]'s timed paths (shortcut if asked).
fn timed_paths(
    p: &CompositeProblem,
    options: &PriorityOptions,
    checker: &mut CompositeChecker,
    stats: &mut SearchStats,
) -> Result<Vec<Vec<Piece>>, DrrtError> {
    let mut pieces = tree::Tree::new(p, options, checker, stats).solve()?;
    stats.source = PlanSource::Prioritized;
    // Straighter stretches only (each saving passed on at once where the plan allows):
    // the waits are already as short as the slots allow, and shortening them one by one
    // re-checks the whole rest of the plan each time. Densely, as the plan was accepted.
    if options.retime {
        checker.dense = true;
        stats.counters.shortcuts = shortcut(p, checker, &mut pieces, &options.deadline)?;
        checker.dense = false;
    }
    Ok(pieces)
}

/// Robot `r`'s timed path through its segments `range` from time `t0` on, against every other
/// robot's timed path in `pieces` (they stand where their paths end) except those `ignored`,
/// setting off at vertex `from` of the first segment if given (else at its start):
/// the synchronous baseline's planning within a phase. `None` if the search found none within
/// its limits.
#[allow(clippy::too_many_arguments)] // one search's inputs, all needed
pub(crate) fn plan_range(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &[Vec<Piece>],
    (r, ignored): (usize, &[bool]),
    (range, from): (std::ops::Range<usize>, Option<VertexId>),
    t0: f64,
    options: &PriorityOptions,
    stats: &mut SearchStats,
) -> Result<Option<Vec<Piece>>, DrrtError> {
    let planned: Vec<bool> = (0..p.robots.len())
        .map(|s| s != r && !ignored.get(s).copied().unwrap_or(false))
        .collect();
    let discs = planned
        .iter()
        .enumerate()
        .map(|(s, &seen)| seen.then(|| Rc::new(SlotDiscs::of(p, s, &pieces[s], options.slot))))
        .collect();
    // Within one search, a robot's index names its plan.
    let ids: Vec<u64> = (1..=p.robots.len() as u64).collect();
    let above = Above {
        pieces,
        planned: &planned,
        discs,
        ids: &ids,
    };
    let mut cache = RobotCache::default();
    checker.coarse = true;
    let mut search = RobotSearch::new(p, checker, above, &mut cache, r, range, t0, options);
    search.from = from;
    let found = search.run(stats);
    checker.coarse = false;
    found
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may unwrap

    use super::*;
    use crate::timeline::tests::{contacts_at_240_hz, with_crossing};
    use crate::timeline::{check_timeline, segment_ends};

    fn run(p: &CompositeProblem, retime: bool) -> Vec<Vec<Piece>> {
        let options = PriorityOptions {
            retime,
            ..PriorityOptions::default()
        };
        let mut checker = CompositeChecker::new(p);
        timed_paths(p, &options, &mut checker, &mut SearchStats::default()).unwrap()
    }

    fn end(pieces: &[Piece]) -> f64 {
        pieces.last().map_or(0.0, |x| x.t1)
    }

    /// Two robots whose lines cross: one of them drives at once and at full speed, the other
    /// waits at its start only as long as needed, and the plan is free at 240 Hz.
    #[test]
    fn one_robot_waits_for_the_other_where_their_lines_cross() {
        with_crossing(&[], |p| {
            for retime in [false, true] {
                let pieces = run(p, retime);
                let mut checker = CompositeChecker::new(p);
                assert!(check_timeline(p, &mut checker, &pieces, 0.0).is_none());
                assert_eq!(contacts_at_240_hz(p, &pieces), 0);
                // Alone: 3 m and 2.4 m at 0.5 m/s.
                let alone: Vec<f64> = (0..2)
                    .map(|r| {
                        let s = &p.robots[r].segments[0];
                        p.duration(r, &s.config(s.start), &s.config(s.goal))
                    })
                    .collect();
                assert!((alone[0] - 6.0).abs() < 1e-9 && (alone[1] - 4.8).abs() < 1e-9);
                let ends = [end(&pieces[0]), end(&pieces[1])];
                let straight = (0..2)
                    .filter(|&r| (ends[r] - alone[r]).abs() < 1e-9)
                    .count();
                assert_eq!(straight, 1, "one robot drives at once: {ends:?}");
                let waited = (0..2)
                    .find(|&r| (ends[r] - alone[r]).abs() >= 1e-9)
                    .unwrap();
                let wait = ends[waited] - alone[waited];
                // It waits, but far less than for the whole of the other robot's drive.
                assert!(wait > 0.0 && wait < alone[1 - waited], "{ends:?}");
                assert!(pieces[waited].iter().any(|x| !x.moving() && x.t1 > x.t0));
            }
        });
    }

    /// An ordering decides the priority order, and the robot that waits for the other reaches
    /// its goal after it.
    #[test]
    fn orderings_decide_the_priority_and_are_kept() {
        for before in [0, 1] {
            with_crossing(&[(before, 1 - before)], |p| {
                let pieces = run(p, true);
                let ends = segment_ends(p, &pieces);
                let after = 1 - before;
                assert!(ends[after][0] >= ends[before][0], "{ends:?}");
                assert_eq!(contacts_at_240_hz(p, &pieces), 0);
            });
        }
    }

    /// Without orderings the robots start unranked and ignore each other: the root's plan has
    /// them meet where their lines cross, so the tree ranks them there (at least the root and
    /// one child are expanded), and the plan it returns is free.
    #[test]
    fn the_priority_tree_ranks_robots_where_they_meet() {
        with_crossing(&[], |p| {
            let mut stats = SearchStats::default();
            let mut checker = CompositeChecker::new(p);
            let options = PriorityOptions::default();
            let pieces = timed_paths(p, &options, &mut checker, &mut stats).unwrap();
            assert!(stats.counters.priority_nodes >= 2, "{stats:?}");
            assert_eq!(contacts_at_240_hz(p, &pieces), 0);
            // A tree of one node has no room to rank them: it finds the conflict and stops.
            let one = PriorityOptions {
                max_nodes: 1,
                ..options
            };
            let mut checker = CompositeChecker::new(p);
            let out = timed_paths(p, &one, &mut checker, &mut SearchStats::default());
            assert!(
                matches!(out, Err(DrrtError::PriorityBudget { nodes: 1 })),
                "{out:?}"
            );
        });
    }

    /// Robot 1 crosses robot 0's line, then would park exactly where robot 0 ends: with robot 0
    /// standing there for good no order has a timed path, unless the park may be left out
    /// ([`Segment::optional`]); then robot 1 stops where its crossing ends.
    #[test]
    fn an_optional_park_that_cannot_be_driven_is_left_out() {
        use crate::timeline::tests::LINES;
        use crate::{RobotTrack, Segment};
        use hcsp_core::{BasePose, RobotId};
        use prm::{BaseRoadmap, BaseSpace, Params};
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/crossing.ron");
        let sc = kin::Scenario::load(file).unwrap();
        let limits = |r: usize| sc.problem().robots[r].base_limits;
        let line = |r: usize, (s, g): (BasePose, BasePose)| {
            BaseRoadmap::new(
                BaseSpace::new(limits(r)),
                s,
                g,
                Params::default(),
                &mut |_: &BasePose| true,
            )
            .unwrap()
        };
        let maps = [line(0, LINES[0]), line(1, LINES[1])];
        let park = line(1, (LINES[1].1, LINES[0].1));
        for optional in [false, true] {
            let tracks = (0..2)
                .map(|r| {
                    let robot = RobotId::new(r);
                    let home = sc.problem().robot(robot).home;
                    let action = sc.problem().plan.sequence(robot)[0];
                    let mut segments = vec![Segment::base(&maps[r], home, action).completing()];
                    if r == 1 {
                        let seg = Segment::base(&park, home, action);
                        segments.push(if optional { seg.optional() } else { seg });
                    }
                    RobotTrack {
                        start: segments[0].config(segments[0].start),
                        ..RobotTrack::of_scenario(&sc, robot, segments)
                    }
                })
                .collect();
            let p = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[]).unwrap();
            let mut checker = CompositeChecker::new(&p);
            let out = timed_paths(
                &p,
                &PriorityOptions::default(),
                &mut checker,
                &mut SearchStats::default(),
            );
            if !optional {
                assert!(
                    matches!(out, Err(DrrtError::PriorityFailed { .. })),
                    "{out:?}"
                );
                continue;
            }
            let pieces = out.unwrap();
            assert!(
                pieces[1].iter().all(|x| x.segment == 0),
                "robot 1 never parks"
            );
            let last = pieces[1].last().unwrap();
            assert!(last.arrives && last.to == p.robots[1].segments[0].config(maps[1].goal()));
            assert_eq!(pieces[0].last().unwrap().to.base, LINES[0].1);
            assert_eq!(contacts_at_240_hz(&p, &pieces), 0);
        }
    }

    #[test]
    fn the_same_problem_gives_the_same_plan() {
        with_crossing(&[], |p| assert_eq!(run(p, true), run(p, true)));
    }
}
