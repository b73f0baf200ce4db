//! A roadmap edge the priority tree forbids a robot after the dense check
//! found a contact on it, and that SIPP then keeps off.

use hcsp_core::RobotConfig;

/// A roadmap edge a robot may not take (either way).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Ban {
    /// The robot (index in the problem).
    pub(super) robot: usize,
    /// The segment whose roadmap holds the edge.
    pub(super) segment: usize,
    /// One end of the edge.
    pub(super) a: RobotConfig,
    /// The other end.
    pub(super) b: RobotConfig,
}

impl Ban {
    /// Whether the ban forbids robot `r` the motion `from → to` in segment `k`.
    pub(super) fn forbids(&self, r: usize, k: usize, from: &RobotConfig, to: &RobotConfig) -> bool {
        self.robot == r
            && self.segment == k
            && ((self.a == *from && self.b == *to) || (self.a == *to && self.b == *from))
    }
}
