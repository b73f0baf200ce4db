//! One robot's part of a composite motion: the vocabulary the composite
//! checks (`check.rs`), the robots' sweeps (`clearance.rs`) and the searches
//! share.

use hcsp_core::RobotConfig;

/// One robot's part of a composite motion.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Leg {
    /// The segment the robot is in during the motion (what it holds, what it may touch).
    pub(crate) segment: usize,
    /// Start configuration.
    pub(crate) from: RobotConfig,
    /// End configuration (= `from` for a robot that stays).
    pub(crate) to: RobotConfig,
    /// Whether it moves.
    pub(crate) moving: bool,
    /// Whether self-collision must be checked along the motion.
    pub(crate) self_check: bool,
    /// The fraction of the composite edge's duration the robot moves for, in (0, 1]: it moves at
    /// its own full speed, arrives at `to` at that fraction of the edge, and waits there until
    /// the edge ends (the slowest robot arrives).
    pub(crate) span: f64,
}
