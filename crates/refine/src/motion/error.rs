//! Why Step 3 failed: the motion problem's error, and the failure with its cause for
//! backtracking.

use super::segments::SegmentKind;
use geom::GeomError;
use hcsp_core::{ActionId, Cause, StepStats};
use prm::PrmError;

/// Why a motion problem of Step 3 has no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The roadmap found no path (or its start or goal collides).
    #[error(transparent)]
    Roadmap(#[from] PrmError),
    /// Step 2's answer lacks something this action needs.
    #[error("missing input: {0}")]
    Missing(&'static str),
    /// geom refused a robot state or an object layout (a held object that
    /// does not fit the robot, a link count that does not match, a bad shape).
    #[error("bad geometry: {0}")]
    Geometry(#[from] GeomError),
}

/// Why Step 3 failed: the action and segment, and the cause for backtracking.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Step 3 (motion) failed on the {segment} of {detail}: {error}")]
pub struct MotionFailure {
    /// [`ConstraintKind::Motion`](hcsp_core::ConstraintKind::Motion), the action, the robot.
    pub cause: Cause,
    /// The action whose motion failed.
    pub action: ActionId,
    /// Which of its motions.
    pub segment: SegmentKind,
    /// What went wrong.
    pub error: MotionError,
    /// The action in words.
    pub detail: String,
    /// What the step did before giving up.
    pub stats: StepStats,
}

/// A failed segment: the action, which of its motions, and why.
pub(super) type SegmentError = (ActionId, SegmentKind, MotionError);
