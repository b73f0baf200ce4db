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
    /// The number (1–4) of the step that was running (time limit), that
    /// proved infeasibility, or whose failure was the last backtrack.
    pub fn step_number(&self) -> u8 {
        match self {
            SolveError::TimeLimit { step, .. } | SolveError::Infeasible { step, .. } => {
                step.number()
            }
            SolveError::BacktrackLimit { stats, .. } => {
                stats.backtracks.last().map_or(1, |b| b.from_step)
            }
        }
    }

    /// The statistics of the failed run.
    pub fn stats(&self) -> &Stats {
        match self {
            SolveError::TimeLimit { stats, .. }
            | SolveError::Infeasible { stats, .. }
            | SolveError::BacktrackLimit { stats, .. } => stats,
        }
    }
}
