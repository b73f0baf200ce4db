//! The H-CSP's variables and their assigned values, keyed by the action they
//! belong to (Section II-C of the paper): a transit holds v^q and v^g, a
//! transfer holds v^q and v^p.

use crate::geometry::{Pose, RobotConfig};
use crate::ids::{ActionId, MovableId};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A grasp g_{r,m} = (r, m, γ): the object's pose in the robot's tool centre
/// point frame while it is held. The robot is the one of the action the grasp
/// belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grasp {
    /// The grasped object.
    pub object: MovableId,
    /// γ: the object's pose in the TCP frame.
    pub tcp_from_object: Pose,
}

/// Values of all variables found so far. Steps fill it in order: placements
/// (Step 1), then grasps and transition configurations (Step 2).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Assignment {
    /// v^p: where each transfer places its object.
    pub placements: BTreeMap<ActionId, Pose>,
    /// v^g: the grasp of each transit (the matching transfer uses the same).
    pub grasps: BTreeMap<ActionId, Grasp>,
    /// v^q: the transition configuration at the end of each action.
    pub configs: BTreeMap<ActionId, RobotConfig>,
}
