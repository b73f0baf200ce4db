//! How a run reports the four steps ([`Step`], from hcsp-core) as it goes.

use hcsp_core::Backtrack;
pub use hcsp_core::Step;

/// What the orchestrator reports as it goes (for a progress line per step).
pub trait Progress {
    /// `step` is about to run (`attempt` counts its runs from 1).
    fn step(&mut self, step: Step, attempt: u64);
    /// A backtrack happened.
    fn backtrack(&mut self, backtrack: &Backtrack);
    /// An anytime-improvement round ended (`--improve`; the rounds themselves report no
    /// steps). Says nothing unless implemented.
    fn improvement(&mut self, _round: &hcsp_core::ImprovementRound) {}
}

/// A [`Progress`] that says nothing.
#[derive(Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn step(&mut self, _: Step, _: u64) {}
    fn backtrack(&mut self, _: &Backtrack) {}
}
