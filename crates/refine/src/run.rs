//! A run's clock, statistics, step counters and backtrack record, shared by
//! the full refinement ([`crate::refinement`]) and the merged variants
//! ([`crate::merged`]).

use crate::motion::MotionOptions;
use crate::placements::PlacementOptions;
use crate::solve_error::SolveError;
use crate::solve_options::SolveOptions;
use crate::steps::{Progress, Step};
use crate::transitions::TransitionOptions;
use hcsp_core::{Backtrack, Cause, Deadline, Stats};
use kin::Scenario;
use std::time::{Duration, Instant};

pub(crate) struct Run<'a> {
    pub(crate) scenario: &'a Scenario,
    pub(crate) options: &'a SolveOptions,
    started: Instant,
    deadline: Deadline,
    pub(crate) stats: Stats,
    /// How often each step has run.
    pub(crate) runs: [u64; 4],
}

/// The options' time limit from `started`, and their stop flag. A limit too large for the
/// clock means no limit (a century is as good).
pub(crate) fn deadline_from(started: Instant, options: &SolveOptions) -> Deadline {
    let at = started
        .checked_add(options.time_limit)
        .unwrap_or_else(|| started + Duration::from_secs(100 * 365 * 24 * 3600));
    match &options.stop {
        Some(stop) => Deadline::at(at).with_stop(stop.clone()),
        None => Deadline::at(at),
    }
}

impl<'a> Run<'a> {
    /// A run starting now, with the options' time limit.
    pub(crate) fn new(scenario: &'a Scenario, options: &'a SolveOptions) -> Self {
        let started = Instant::now();
        Self {
            scenario,
            options,
            started,
            deadline: deadline_from(started, options),
            stats: Stats::default(),
            runs: [0; 4],
        }
    }

    /// When the whole run must end: its time limit, or its stop flag raised.
    pub(crate) fn deadline(&self) -> Deadline {
        self.deadline.clone()
    }

    /// Step 1's options, stopping at the run's deadline.
    pub(crate) fn placement_options(&self) -> PlacementOptions {
        PlacementOptions {
            deadline: self.deadline.clone(),
            ..self.options.placement
        }
    }

    /// Step 2's options, stopping at the run's deadline.
    pub(crate) fn transition_options(&self) -> TransitionOptions {
        TransitionOptions {
            deadline: self.deadline.clone(),
            ..self.options.transition
        }
    }

    /// Step 3's options, stopping at the run's deadline.
    pub(crate) fn motion_options(&self) -> MotionOptions {
        MotionOptions {
            deadline: self.deadline.clone(),
            ..self.options.motion
        }
    }

    /// The typed time-limit error, naming `step`, once the limit has passed.
    pub(crate) fn time_up(&self, step: Step) -> Result<(), Box<SolveError>> {
        if self.deadline.passed() {
            return Err(self.time_limit(step));
        }
        Ok(())
    }

    /// The typed time-limit error, naming `step` ([`SolveError::Stopped`] if the run's stop
    /// flag ended it).
    pub(crate) fn time_limit(&self, step: Step) -> Box<SolveError> {
        if self.deadline.stopped() {
            return Box::new(SolveError::Stopped {
                step,
                stats: Box::new(self.final_stats()),
            });
        }
        Box::new(SolveError::TimeLimit {
            step,
            limit: self.options.time_limit,
            stats: Box::new(self.final_stats()),
        })
    }

    /// Checks the clock and reports that `step` is about to run.
    pub(crate) fn enter(
        &mut self,
        step: Step,
        progress: &mut dyn Progress,
    ) -> Result<(), Box<SolveError>> {
        self.time_up(step)?;
        self.runs[step.index()] += 1;
        progress.step(step, self.runs[step.index()]);
        Ok(())
    }

    /// The statistics so far, with the planning time until now.
    pub(crate) fn final_stats(&self) -> Stats {
        let mut s = self.stats.clone();
        s.planning_time_s = self.started.elapsed().as_secs_f64();
        s
    }

    /// A backtrack from `from` to `to`, recorded. Fails when the backtrack
    /// limit is passed.
    pub(crate) fn record(
        &mut self,
        progress: &mut dyn Progress,
        (from, to): (Step, Step),
        cause: Cause,
    ) -> Result<(), Box<SolveError>> {
        let b = Backtrack { from, to, cause };
        progress.backtrack(&b);
        self.stats.backtracks.push(b);
        if self.stats.backtracks.len() > self.options.max_backtracks {
            let detail = self
                .stats
                .backtracks
                .last()
                .map(|b| b.cause.describe(self.scenario.problem()).to_string())
                .unwrap_or_default();
            return Err(Box::new(SolveError::BacktrackLimit {
                count: self.stats.backtracks.len() - 1,
                detail,
                stats: Box::new(self.final_stats()),
            }));
        }
        Ok(())
    }
}
