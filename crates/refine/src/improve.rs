//! Anytime makespan improvement: after the first plan, more refinements, the shortest plan
//! kept (`refine solve --improve SECONDS`, [`ImproveOptions`]).
//!
//! **A round is a whole refinement with a seed of its own** ([`round_seed`]): Steps 1–4 and
//! the validator, exactly as a run with that seed, so `refine solve --seed S` with a round's
//! seed gives the round's plan again. The round's plan replaces the best so far if it is
//! shorter. Why whole rounds rather than more Step-4 search on the first plan's values: on
//! Fig. 1 the priority tree has run out of branches well inside its budget (512 nodes
//! instead of 64 give the same plans on seeds 1–6), while makespans over seeds 1–25 range
//! from 14,113 to 26,065 steps. What a plan can still gain lies mostly in Steps 1–3's
//! values, where the boxes stand and where the bases stop, and only a new round draws new
//! ones. (The synchronous baseline's rounds draw the same seeds, so the schedules' round k
//! refine the same values where their backtracking agrees.)
//!
//! **What depends on the machine** is only how many rounds fit into the budget; each round is
//! deterministic. [`ImproveOptions::max_rounds`] bounds the rounds by work: with time to spare
//! the same options give the same plan everywhere. A round that the budget, the run's time
//! limit or its stop flag cuts short is dropped (a plan found by a round that ran out of time
//! would depend on the machine's speed), and improvement ends with the best plan so far. The
//! rounds are recorded in [`Stats::improvement`](hcsp_core::Stats::improvement): the
//! improvement curve.

pub use crate::solve_options::ImproveOptions;

use crate::solve_error::SolveError;
use crate::solve_options::SolveOptions;
use crate::steps::Progress;
use crate::streams::round_seed;
use hcsp_core::{ImprovementRound, Plan, RoundOutcome};
use std::time::{Duration, Instant};

/// `first` improved by rounds of `solve_round` (the refinement, given each round's options)
/// until the budget, the rounds or the run's time limit (from `started`) are used up or the
/// stop flag is raised; the shortest plan, with every round in its statistics.
pub(crate) fn improve(
    first: Plan,
    options: &SolveOptions,
    started: Instant,
    progress: &mut dyn Progress,
    mut solve_round: impl FnMut(&SolveOptions) -> Result<Plan, Box<SolveError>>,
) -> Plan {
    let improve = options.improve;
    let run_end = started.checked_add(options.time_limit);
    let improve_end = if improve.budget.is_zero() {
        run_end
    } else {
        Instant::now().checked_add(improve.budget)
    };
    // `None` (beyond the clock's range) is no end.
    let end = match (run_end, improve_end) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    let mut best = first;
    let mut best_makespan = best.makespan();
    let mut rounds = vec![ImprovementRound {
        round: 0,
        seed: options.seed,
        ended_at_s: started.elapsed().as_secs_f64(),
        makespan_s: Some(best_makespan),
        best_makespan_s: Some(best_makespan),
        outcome: RoundOutcome::Shorter,
    }];
    progress.improvement(&rounds[0]);
    let stopped = || options.stop.as_ref().is_some_and(|s| s.is_raised());
    for round in 1..=improve.max_rounds.unwrap_or(u32::MAX) {
        let left = end.map_or(Duration::MAX, |e| {
            e.saturating_duration_since(Instant::now())
        });
        if left.is_zero() || stopped() {
            break;
        }
        let round_options = SolveOptions {
            seed: round_seed(options.seed, round),
            time_limit: left,
            improve: ImproveOptions::default(),
            ..options.clone()
        };
        let (makespan_s, outcome) = match solve_round(&round_options) {
            Ok(plan) => {
                let m = plan.makespan();
                if m < best_makespan {
                    best = plan;
                    best_makespan = m;
                    (Some(m), RoundOutcome::Shorter)
                } else {
                    (Some(m), RoundOutcome::NotShorter)
                }
            }
            Err(e) => match *e {
                SolveError::TimeLimit { .. } => (None, RoundOutcome::OutOfTime),
                SolveError::Stopped { .. } => (None, RoundOutcome::Stopped),
                e => (None, RoundOutcome::NoPlan(e.to_string())),
            },
        };
        let last = matches!(outcome, RoundOutcome::OutOfTime | RoundOutcome::Stopped);
        let ended = ImprovementRound {
            round,
            seed: round_options.seed,
            ended_at_s: started.elapsed().as_secs_f64(),
            makespan_s,
            best_makespan_s: Some(best_makespan),
            outcome,
        };
        progress.improvement(&ended);
        rounds.push(ended);
        if last {
            break;
        }
    }
    best.stats.improvement = rounds;
    best.stats.planning_time_s = started.elapsed().as_secs_f64();
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Silent;
    use hcsp_core::{RobotId, Stats, Trajectory, Waypoint};

    /// A plan whose makespan is `m` (one robot standing still until `m`).
    fn plan_of(seed: u64, m: f64) -> Plan {
        let q = hcsp_core::RobotConfig::default();
        Plan {
            problem: "p".into(),
            seed,
            assignment: Default::default(),
            added_orderings: vec![],
            trajectories: vec![Trajectory {
                robot: RobotId::new(0),
                waypoints: vec![Waypoint { t: 0.0, q }, Waypoint { t: m, q }],
            }],
            schedule: vec![],
            stats: Stats::default(),
        }
    }

    fn options(rounds: Option<u32>, budget_s: u64) -> SolveOptions {
        SolveOptions {
            seed: 5,
            improve: ImproveOptions {
                budget: Duration::from_secs(budget_s),
                max_rounds: rounds,
            },
            ..SolveOptions::default()
        }
    }

    #[test]
    fn the_shortest_plan_is_kept_and_every_round_recorded_with_its_seed() {
        let makespans = [70.0, 50.0, 60.0, 50.0];
        let mut n = 0;
        let best = improve(
            plan_of(5, 80.0),
            &options(Some(4), 0),
            Instant::now(),
            &mut Silent,
            |o| {
                n += 1;
                Ok(plan_of(o.seed, makespans[n - 1]))
            },
        );
        assert_eq!(n, 4);
        assert_eq!(best.makespan(), 50.0);
        // The first 50 s plan is kept; the second is not shorter.
        assert_eq!(best.seed, round_seed(5, 2));
        let r = &best.stats.improvement;
        let outcomes: Vec<_> = r.iter().map(|x| x.outcome.clone()).collect();
        use RoundOutcome::*;
        assert_eq!(
            outcomes,
            [Shorter, Shorter, Shorter, NotShorter, NotShorter]
        );
        let curve: Vec<_> = r.iter().map(|x| x.best_makespan_s).collect();
        assert_eq!(curve, [80.0, 70.0, 50.0, 50.0, 50.0].map(Some));
        let seeds: Vec<_> = r.iter().map(|x| x.seed).collect();
        assert_eq!(seeds, (0..5).map(|k| round_seed(5, k)).collect::<Vec<_>>());
        assert!(r.windows(2).all(|w| w[0].ended_at_s <= w[1].ended_at_s));
    }

    #[test]
    fn a_failed_round_is_recorded_and_improvement_goes_on_until_time_runs_out() {
        let mut n = 0;
        let best = improve(
            plan_of(5, 80.0),
            &options(None, 3_600),
            Instant::now(),
            &mut Silent,
            |o| {
                n += 1;
                match n {
                    1 => Err(Box::new(SolveError::Infeasible {
                        step: crate::Step::Placements,
                        cause: hcsp_core::Cause::new(hcsp_core::ConstraintKind::Contain),
                        detail: "no room".into(),
                        stats: Box::default(),
                    })),
                    2 => Ok(plan_of(o.seed, 60.0)),
                    _ => Err(Box::new(SolveError::TimeLimit {
                        step: crate::Step::Motion,
                        limit: o.time_limit,
                        stats: Box::default(),
                    })),
                }
            },
        );
        assert_eq!(n, 3, "a time-out ends the improvement");
        assert_eq!(best.makespan(), 60.0);
        let r = &best.stats.improvement;
        assert!(matches!(&r[1].outcome, RoundOutcome::NoPlan(why) if why.contains("no room")));
        assert_eq!(r[1].makespan_s, None);
        assert_eq!(r[1].best_makespan_s, Some(80.0));
        assert_eq!(r[2].outcome, RoundOutcome::Shorter);
        assert_eq!(r[3].outcome, RoundOutcome::OutOfTime);
    }

    #[test]
    fn a_raised_stop_flag_ends_improvement_with_the_best_plan() {
        let stop = hcsp_core::StopFlag::new();
        let mut o = options(None, 3_600);
        o.stop = Some(stop.clone());
        let mut n = 0;
        let best = improve(plan_of(5, 80.0), &o, Instant::now(), &mut Silent, |o| {
            n += 1;
            stop.raise();
            Ok(plan_of(o.seed, 75.0))
        });
        assert_eq!(n, 1);
        assert_eq!(best.makespan(), 75.0);
        assert_eq!(best.stats.improvement.len(), 2);
    }

    #[test]
    fn no_budget_and_no_rounds_is_no_improvement() {
        assert!(!ImproveOptions::default().enabled());
        assert!(
            !ImproveOptions {
                budget: Duration::from_secs(5),
                max_rounds: Some(0)
            }
            .enabled()
        );
        assert!(ImproveOptions::for_time(Duration::from_millis(1)).enabled());
        assert!(
            ImproveOptions {
                budget: Duration::ZERO,
                max_rounds: Some(2)
            }
            .enabled()
        );
    }
}
