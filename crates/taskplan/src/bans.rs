//! What the refinement has ruled out: the feedback the task planner plans around next time.

use hcsp_core::{RegionId, RobotId};
use serde::Serialize;
use std::collections::BTreeSet;

/// Robots banned from regions and regions banned as hand-over points, each learnt from a
/// failed refinement (`refine::goal` derives them from the failure's cause).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Bans {
    /// (robot, region): the robot must not pick or place there (the reachability test said
    /// yes, the refinement could not make it work).
    pub robot_region: BTreeSet<(RobotId, RegionId)>,
    /// Regions no object may pass through on its way (too crowded to hand over in).
    pub handover: BTreeSet<RegionId>,
}

impl Bans {
    /// Whether there is nothing banned.
    pub fn is_empty(&self) -> bool {
        self.robot_region.is_empty() && self.handover.is_empty()
    }
}
