//! The four steps of the refinement, and how a run reports them as it goes.

use hcsp_core::Backtrack;
use std::fmt;

/// One of the four steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Step {
    /// Step 1: placements of movable objects.
    Placements,
    /// Step 2: transition configurations.
    Transitions,
    /// Step 3: individual motion planning.
    Motion,
    /// Step 4: composite motion planning.
    Composite,
}

impl Step {
    /// The step's number, 1–4.
    pub fn number(self) -> u8 {
        match self {
            Step::Placements => 1,
            Step::Transitions => 2,
            Step::Motion => 3,
            Step::Composite => 4,
        }
    }
}

impl fmt::Display for Step {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Step::Placements => "placements",
            Step::Transitions => "transition configurations",
            Step::Motion => "individual motion planning",
            Step::Composite => "composite motion planning",
        };
        write!(f, "Step {} ({name})", self.number())
    }
}

/// What the orchestrator reports as it goes (for a progress line per step).
pub trait Progress {
    /// `step` is about to run (`attempt` counts its runs from 1).
    fn step(&mut self, step: Step, attempt: u64);
    /// A backtrack happened.
    fn backtrack(&mut self, backtrack: &Backtrack);
}

/// A [`Progress`] that says nothing.
#[derive(Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn step(&mut self, _: Step, _: u64) {}
    fn backtrack(&mut self, _: &Backtrack) {}
}
