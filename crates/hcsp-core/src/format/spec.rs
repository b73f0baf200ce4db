//! The problem file as written: RON (or the same structure in JSON) with names as strings.
//! See `docs/problem-format.md` for the format, field by field.

use crate::geometry::Shape;
use crate::problem::BaseKind;
use serde::{Deserialize, Serialize};

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Problem", deny_unknown_fields)]
pub struct ProblemSpec {
    /// The problem's name.
    pub name: String,
    /// The robots.
    pub robots: Vec<RobotSpec>,
    /// The fixed objects.
    pub fixed: Vec<FixedSpec>,
    /// The workspace regions.
    pub regions: Vec<RegionSpec>,
    /// The movable objects.
    pub movable: Vec<MovableSpec>,
    /// The task plan. A file gives a plan, a goal, or both (then the plan must meet the goal).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<PlanSpec>,
    /// The goal: where objects must end (and robots, if named). A file with a goal and no
    /// plan leaves the task plan to a task planner (`taskplan`, `refine plan-task`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<GoalSpec>,
}

/// A robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Robot", deny_unknown_fields)]
pub struct RobotSpec {
    /// Its name.
    pub name: String,
    /// The URDF file, relative to the problem file's folder.
    pub model: String,
    /// The URDF link that is the tool centre point.
    pub tcp_link: String,
    /// The arm's home (tucked) configuration (rad).
    pub home: [f64; 7],
    /// The start configuration.
    pub start: StartSpec,
    /// Whether the base moves (`Mobile`, the default) or stands at `start.base` for good
    /// (`Fixed`).
    #[serde(default, skip_serializing_if = "BaseKind::is_mobile")]
    pub base: BaseKind,
    /// Where the base may go: required for a mobile base, refused for a fixed one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_limits: Option<LimitsSpec>,
    /// Whether the robot drives back to its start at the end.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub return_to_start: bool,
    /// The gripper's opening and grasp depth (m), for a hand other than the Panda's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gripper: Option<crate::Gripper>,
}

/// A start configuration: base (x, y, yaw) and optionally the arm (default: home).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartSpec {
    /// Base x (m), y (m), yaw (rad).
    pub base: [f64; 3],
    /// Arm joints (rad); the home configuration when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub arm: Option<[f64; 7]>,
}

/// Base limits: lowest and highest x and y (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LimitsSpec {
    /// (lowest, highest) base x.
    pub x: [f64; 2],
    /// (lowest, highest) base y.
    pub y: [f64; 2],
}

/// A pose: translation, and rotation as a unit quaternion or as roll, pitch,
/// yaw about fixed x, y, z (URDF's convention); identity when left out.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    /// Translation (m).
    #[serde(default)]
    pub xyz: [f64; 3],
    /// Rotation as a unit quaternion (x, y, z, w).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quat_xyzw: Option<[f64; 4]>,
    /// Rotation as roll, pitch, yaw (rad).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rpy: Option<[f64; 3]>,
}

/// A fixed object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Fixed", deny_unknown_fields)]
pub struct FixedSpec {
    /// Its name.
    pub name: String,
    /// Its shape.
    pub shape: Shape,
    /// Its pose in the world.
    pub pose: PoseSpec,
}

/// A workspace region.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Region", deny_unknown_fields)]
pub struct RegionSpec {
    /// Its name.
    pub name: String,
    /// The fixed object it lies on.
    pub on: String,
    /// Its frame, relative to that fixed object's frame.
    pub frame: PoseSpec,
    /// Half of the rectangle's size along the frame's x and y (m).
    pub half_extents: [f64; 2],
}

/// A movable object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename = "Movable", deny_unknown_fields)]
pub struct MovableSpec {
    /// Its name.
    pub name: String,
    /// Its shape.
    pub shape: Shape,
    /// Its initial pose in the world.
    pub pose: PoseSpec,
    /// The region it initially rests in.
    pub region: String,
}

/// The task plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanSpec {
    /// Per robot, its actions in order.
    pub sequences: Vec<SequenceSpec>,
    /// Ordering constraints between actions of different robots.
    #[serde(default)]
    pub orderings: Vec<OrderingSpec>,
}

/// One robot's actions.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SequenceSpec {
    /// The robot.
    pub robot: String,
    /// Its actions in order.
    pub actions: Vec<ActionSpec>,
}

/// An abstract action.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ActionSpec {
    /// Move empty-handed and grasp `object` in region `to`.
    Transit {
        /// The object to grasp.
        object: String,
        /// The region the robot comes from (the previous transfer's `to`);
        /// leave out for the first action.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from: Option<String>,
        /// The region the object is in.
        to: String,
    },
    /// Carry the held `object` from `from` and place it in `to`.
    Transfer {
        /// The object carried.
        object: String,
        /// Where it was grasped (the previous transit's `to`); may be left out.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        from: Option<String>,
        /// Where to place it.
        to: String,
    },
}

/// A goal: the regions each named object must end in, and the base poses named robots end at.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// Per object, the regions it may end in; an object left out may end anywhere.
    pub objects: Vec<ObjectGoalSpec>,
    /// Per robot, where its base ends (the arm at home); a robot left out ends anywhere.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub robots: Vec<RobotGoalSpec>,
}

/// Where one object must end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectGoalSpec {
    /// The movable object.
    pub object: String,
    /// The regions it may end in (any one of them).
    pub regions: Vec<String>,
}

/// Where one robot must end.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotGoalSpec {
    /// The robot.
    pub robot: String,
    /// Its base at the end: x (m), y (m), yaw (rad), inside its base limits; the arm ends at home.
    pub base: [f64; 3],
}

/// An ordering constraint: the action `before` (robot, index in its sequence
/// from 0) must be finished before the action `after` can finish.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrderingSpec {
    /// (robot, action index) that comes first.
    pub before: (String, usize),
    /// (robot, action index) that waits.
    pub after: (String, usize),
}
