//! How to solve: the refinement variant, the seed, the limits and each step's options.

use crate::composite::{CompositeOptions, Schedule};
use crate::motion::MotionOptions;
use crate::placements::PlacementOptions;
use crate::transitions::TransitionOptions;
use std::fmt;
use std::time::Duration;

/// Which refinement to run: the full decomposition or an ablation (Section IV).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The four steps with informed backtracking (this module).
    #[default]
    Full,
    /// MERGE 1&2: placements and transition configurations sampled together;
    /// Step 1's check comes after Step 2's IK, any failure draws a whole new
    /// candidate ([`crate::merged`]).
    Merge12,
    /// MERGE 1–3: placements, transition configurations and motion plans
    /// sampled together; unchecked candidates reach the motion planner
    /// ([`crate::merged`]).
    Merge123,
}

impl Variant {
    /// The variant's name, as `refine solve --variant` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Full => "full",
            Variant::Merge12 => "merge12",
            Variant::Merge123 => "merge123",
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How to solve.
#[derive(Clone, Debug, PartialEq)]
pub struct SolveOptions {
    /// The refinement: full, or one of the ablation variants.
    pub variant: Variant,
    /// The run's seed: the same problem, seed and options give the same plan.
    pub seed: u64,
    /// Overall wall-clock limit.
    pub time_limit: Duration,
    /// A flag that stops the run when raised (from another thread: Ctrl-C in a notebook):
    /// it ends with [`SolveError::Stopped`](crate::SolveError::Stopped), naming the step.
    /// Checked where the time limit is, so a run stops about as promptly; it never changes
    /// the plan of a run it does not stop.
    pub stop: Option<hcsp_core::StopFlag>,
    /// Backtracks allowed before giving up.
    pub max_backtracks: usize,
    /// Fresh attempts Step 2 may make for one pair before the pair is infeasible.
    pub max_pair_attempts: u64,
    /// Step 4 plans the independent validator may reject (each searched again on
    /// a fresh stream) before Step 3 is asked for new roadmaps; 0 returns
    /// Step 4's plan unvalidated.
    pub max_rejected_plans: usize,
    /// Step 1.
    pub placement: PlacementOptions,
    /// Step 2.
    pub transition: TransitionOptions,
    /// Step 3 (its deadline is set by the orchestrator).
    pub motion: MotionOptions,
    /// Step 4 (its deadline is set by the orchestrator).
    pub composite: CompositeOptions,
    /// Anytime improvement after the first plan (none by default).
    pub improve: ImproveOptions,
    /// With the full refinement: also run the other schedule's Step 4 (sync for async, async
    /// for sync) on the returned plan's own Steps 1–3 values, validate its plan and record
    /// its makespan (`Stats::paired`; `crate::step4`'s `paired` module). Off by default; it
    /// never changes the plan.
    pub paired: bool,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            variant: Variant::Full,
            seed: 1,
            time_limit: Duration::from_secs(60),
            stop: None,
            max_backtracks: 2_000,
            max_pair_attempts: 20,
            max_rejected_plans: 3,
            placement: PlacementOptions::default(),
            transition: TransitionOptions::default(),
            motion: MotionOptions::default(),
            composite: CompositeOptions::default(),
            improve: ImproveOptions::default(),
            paired: false,
        }
    }
}

impl SolveOptions {
    /// These options with the given schedule.
    pub fn with_schedule(mut self, schedule: Schedule) -> Self {
        self.composite.schedule = schedule;
        self
    }
}

/// How long, and how many rounds, to improve the first plan.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ImproveOptions {
    /// Wall-clock time for improvement, counted from the first plan (the run's time limit
    /// still ends it). Zero: none, unless [`max_rounds`](Self::max_rounds) is set, when the
    /// rest of the time limit is the budget.
    pub budget: Duration,
    /// Rounds after the first plan at most; `None`: as many as the budget allows.
    pub max_rounds: Option<u32>,
}

impl ImproveOptions {
    /// Improvement for `budget` (as many rounds as fit).
    pub fn for_time(budget: Duration) -> Self {
        Self {
            budget,
            max_rounds: None,
        }
    }

    /// Whether any round is to run.
    pub fn enabled(&self) -> bool {
        match self.max_rounds {
            Some(n) => n > 0,
            None => !self.budget.is_zero(),
        }
    }
}
