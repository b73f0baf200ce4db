//! The four steps of the refinement (Section III of the paper), each a
//! relaxation of the next: the names every crate uses for them, in statistics,
//! backtracks and errors.

use serde::{Deserialize, Serialize};
use std::fmt;

/// One of the four steps. Written as its number (1–4) in plan and report
/// files, so that files stay readable by tools that count steps.
///
/// ```
/// use hcsp_core::Step;
/// assert_eq!(Step::Motion.number(), 3);
/// assert_eq!(Step::try_from(3), Ok(Step::Motion));
/// assert_eq!(Step::ALL.map(Step::index), [0, 1, 2, 3]);
/// assert_eq!(Step::Composite.to_string(), "Step 4 (composite motion planning)");
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "u8", into = "u8")]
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
    /// The steps in the order they run.
    pub const ALL: [Step; 4] = [
        Step::Placements,
        Step::Transitions,
        Step::Motion,
        Step::Composite,
    ];

    /// The step's number, 1–4.
    pub fn number(self) -> u8 {
        match self {
            Step::Placements => 1,
            Step::Transitions => 2,
            Step::Motion => 3,
            Step::Composite => 4,
        }
    }

    /// The step's place in per-step arrays ([`Stats::steps`](crate::Stats::steps)), 0–3.
    pub fn index(self) -> usize {
        usize::from(self.number() - 1)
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

/// A step number outside 1–4 (in a plan or report file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("step {0} does not exist: the steps are 1–4")]
pub struct NoSuchStep(pub u8);

impl TryFrom<u8> for Step {
    type Error = NoSuchStep;

    fn try_from(n: u8) -> Result<Self, NoSuchStep> {
        Step::ALL
            .get(usize::from(n).wrapping_sub(1))
            .copied()
            .ok_or(NoSuchStep(n))
    }
}

impl From<Step> for u8 {
    fn from(step: Step) -> u8 {
        step.number()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_step_reads_back_from_its_number_and_nothing_else_does() {
        for s in Step::ALL {
            assert_eq!(Step::try_from(s.number()), Ok(s));
            let ron = ron::to_string(&s).expect("serialises");
            assert_eq!(ron, s.number().to_string());
            assert_eq!(ron::from_str::<Step>(&ron).expect("reads back"), s);
        }
        assert_eq!(Step::try_from(0), Err(NoSuchStep(0)));
        assert_eq!(Step::try_from(5), Err(NoSuchStep(5)));
        let err = ron::from_str::<Step>("7").expect_err("no step 7");
        assert!(err.to_string().contains("step 7 does not exist"), "{err}");
    }
}
