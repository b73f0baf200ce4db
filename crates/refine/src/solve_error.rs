//! Why a run found no plan.

use crate::steps::Step;
use hcsp_core::{Cause, Stats};
use std::time::Duration;

/// Why no plan was found.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The overall time limit ran out while `step` was running.
    #[error("time limit of {} s reached during {step}", limit.as_secs_f64())]
    TimeLimit {
        /// The step that was running.
        step: Step,
        /// The limit.
        limit: Duration,
        /// What was done until then.
        stats: Box<Stats>,
    },
    /// The run's stop flag ([`SolveOptions::stop`](crate::SolveOptions::stop)) was raised
    /// while `step` was running.
    #[error("stopped during {step}")]
    Stopped {
        /// The step that was running.
        step: Step,
        /// What was done until then.
        stats: Box<Stats>,
    },
    /// A step proved that nothing it can change helps: no assignment exists.
    #[error("{step} found no solution: {detail}")]
    Infeasible {
        /// The step.
        step: Step,
        /// The cause.
        cause: Cause,
        /// The cause in words.
        detail: String,
        /// What was done until then.
        stats: Box<Stats>,
    },
    /// The problem gives a goal and no task plan: [`crate::goal::solve_goal`] plans the task
    /// first (as `refine solve` does).
    #[error(
        "the problem gives a goal, not a task plan: plan the task first (refine::goal::solve_goal; `refine solve` and `refine plan-task` do)"
    )]
    NoTaskPlan {
        /// Nothing was done.
        stats: Box<Stats>,
    },
    /// Too many backtracks.
    #[error("gave up after {count} backtracks; the last: {detail}")]
    BacktrackLimit {
        /// How many.
        count: usize,
        /// The last cause in words.
        detail: String,
        /// What was done until then.
        stats: Box<Stats>,
    },
}

impl SolveError {
    /// The step that was running (time limit), that proved infeasibility,
    /// or whose failure was the last backtrack (Step 1 if there was none).
    pub fn step(&self) -> Step {
        match self {
            SolveError::TimeLimit { step, .. }
            | SolveError::Stopped { step, .. }
            | SolveError::Infeasible { step, .. } => *step,
            SolveError::BacktrackLimit { stats, .. } => {
                stats.backtracks.last().map_or(Step::Placements, |b| b.from)
            }
            SolveError::NoTaskPlan { .. } => Step::Placements,
        }
    }

    /// [`step`](Self::step)'s number, 1–4.
    pub fn step_number(&self) -> u8 {
        self.step().number()
    }

    /// The statistics of the failed run, to amend (a caller that ran more than this run, as
    /// `refine::goal` does, sets the whole planning time).
    pub fn stats_mut(&mut self) -> &mut Stats {
        match self {
            SolveError::TimeLimit { stats, .. }
            | SolveError::Stopped { stats, .. }
            | SolveError::Infeasible { stats, .. }
            | SolveError::BacktrackLimit { stats, .. }
            | SolveError::NoTaskPlan { stats } => stats,
        }
    }

    /// The statistics of the failed run.
    pub fn stats(&self) -> &Stats {
        match self {
            SolveError::TimeLimit { stats, .. }
            | SolveError::Stopped { stats, .. }
            | SolveError::Infeasible { stats, .. }
            | SolveError::BacktrackLimit { stats, .. }
            | SolveError::NoTaskPlan { stats } => stats,
        }
    }
}
