//! The refinement problem ⟨{a_r}, ≺, s0⟩ with its world: robots, fixed
//! objects, movable objects and workspace regions.
//!
//! A [`Problem`] is only made by the loader ([`Problem::load`],
//! [`Problem::from_ron_str`]), which checks everything it can without the
//! robot model files (`kin` checks those), so code that holds a `Problem` may
//! rely on names being unique, ids being in range, shapes having positive
//! sizes, regions lying on their fixed object and the task plan being a
//! consistent, acyclic chain of actions.

use crate::geometry::{ArmConfig, BasePose, Pose, RobotConfig, Shape};
use crate::ids::{FixedId, MovableId, RegionId, RobotId};
use crate::task::TaskPlan;
use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Tolerance (m) within which an object is said to rest on a surface, and a
/// region to lie on its fixed object.
pub const SURFACE_TOLERANCE: f64 = 0.002;

/// A whole refinement problem: the world, the task plan and the initial state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Problem {
    /// The problem's name (from the file).
    pub name: String,
    /// The robots, indexed by [`RobotId`].
    pub robots: Vec<Robot>,
    /// The fixed objects (walls, tables, shelves), indexed by [`FixedId`].
    pub fixed: Vec<FixedObject>,
    /// The movable objects, indexed by [`MovableId`].
    pub movable: Vec<MovableObject>,
    /// The workspace regions, indexed by [`RegionId`].
    pub regions: Vec<Region>,
    /// The task plan ⟨{a_r}, ≺⟩: the file's, or (for a file that gives only a goal) empty
    /// until a task planner sets one ([`set_plan_from_spec`](Self::set_plan_from_spec)).
    pub plan: TaskPlan,
    /// The goal, if the file gives one: where objects must end. The loader has checked that
    /// a given plan meets it; the validator checks the plan's end state against it.
    pub goal: Option<Goal>,
    /// Whether [`plan`](Self::plan) is a task plan: false for a file that gives only a goal,
    /// until [`set_plan_from_spec`](Self::set_plan_from_spec).
    pub plan_given: bool,
}

/// Where the objects must end: per movable object (by [`MovableId`]), the regions it may
/// end in, or `None` for an object the goal leaves free. (Robots' end poses are
/// [`Robot::end_base`].)
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Goal {
    /// Indexed by [`MovableId`]: the regions allowed at the end, in the file's order.
    pub objects: Vec<Option<Vec<RegionId>>>,
}

impl Goal {
    /// Whether `object` may end in `region`.
    pub fn allows(&self, object: MovableId, region: RegionId) -> bool {
        self.objects[object.index()]
            .as_ref()
            .is_none_or(|w| w.contains(&region))
    }

    /// The regions `object` may end in (`None`: anywhere).
    pub fn regions_of(&self, object: MovableId) -> Option<&[RegionId]> {
        self.objects[object.index()].as_deref()
    }

    /// The first object whose region in `finals` (indexed by [`MovableId`]) the goal does
    /// not allow, with that region.
    pub fn first_unmet(&self, finals: &[RegionId]) -> Option<(MovableId, RegionId)> {
        finals
            .iter()
            .enumerate()
            .map(|(m, &w)| (MovableId::new(m), w))
            .find(|&(m, w)| !self.allows(m, w))
    }
}

/// Where a robot's base may go: a rectangle of the floor (yaw is free).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BaseLimits {
    /// Lowest and highest base x (m).
    pub x: [f64; 2],
    /// Lowest and highest base y (m).
    pub y: [f64; 2],
}

impl BaseLimits {
    /// Whether the base position lies inside the limits (yaw is not limited).
    pub fn contains(&self, base: &BasePose) -> bool {
        (self.x[0]..=self.x[1]).contains(&base.x) && (self.y[0]..=self.y[1]).contains(&base.y)
    }
}

/// A robot's parallel gripper, as far as grasps depend on it: what the problem file's
/// `gripper:` gives for a model whose hand is not the bundled Panda hand (docs/problem-format.md).
/// `kin::GripperSpec::for_robot` turns it into the grasp generator's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gripper {
    /// Largest width between the finger pads (m).
    pub max_opening: f64,
    /// How deep the tool centre point goes past the grasped object's near face (m).
    pub depth: f64,
}

/// Whether a robot's base moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum BaseKind {
    /// The base drives within its [`BaseLimits`] (a mobile manipulator).
    #[default]
    Mobile,
    /// The base stands at the start's base pose for the whole plan (a fixed arm): its
    /// [`BaseLimits`] are that point, Step 2 solves IK only from there, Step 3 plans only
    /// the arm, and the validator refuses a plan that moves it.
    Fixed,
}

impl BaseKind {
    /// Whether this is [`BaseKind::Mobile`] (the problem format leaves it out then).
    pub fn is_mobile(&self) -> bool {
        *self == BaseKind::Mobile
    }
}

/// A robot: a mobile manipulator, or an arm on a fixed base, described by a URDF model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    /// The robot's name.
    pub name: String,
    /// The URDF file of its model (resolved against the problem file's folder).
    pub model: PathBuf,
    /// The URDF link that is the tool centre point: grasps are given in its frame.
    pub tcp_link: String,
    /// The arm's home (tucked) configuration, used while the base moves.
    pub home: ArmConfig,
    /// Its configuration in the initial state s0.
    pub start: RobotConfig,
    /// Where its base may go (for a [fixed](BaseKind::Fixed) base, the one point
    /// `start.base` stands on).
    pub base_limits: BaseLimits,
    /// Whether its base moves.
    #[serde(default)]
    pub base: BaseKind,
    /// Whether the plan ends with the robot driving back to its start.
    pub return_to_start: bool,
    /// Where the goal wants its base at the end (the arm at home), if anywhere.
    #[serde(default)]
    pub end_base: Option<BasePose>,
    /// Its gripper, when the file gives one (`None`: the planner's default, the Panda hand).
    #[serde(default)]
    pub gripper: Option<Gripper>,
}

impl Robot {
    /// The base pose the plan must end at: its start with `return_to_start`, the goal's end
    /// pose, or `None` (anywhere).
    pub fn final_base(&self) -> Option<BasePose> {
        if self.return_to_start {
            Some(self.start.base)
        } else {
            self.end_base
        }
    }

    /// Whether its base stands still for the whole plan ([`BaseKind::Fixed`]).
    pub fn is_fixed(&self) -> bool {
        self.base == BaseKind::Fixed
    }
}

/// A fixed object: part of the static world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixedObject {
    /// The object's name.
    pub name: String,
    /// Its shape, in its own frame.
    pub shape: Shape,
    /// Its pose in the world.
    pub pose: Pose,
}

/// A movable object: something the robots pick and place.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MovableObject {
    /// The object's name.
    pub name: String,
    /// Its shape, in its own frame.
    pub shape: Shape,
    /// Its pose in the initial state s0.
    pub initial_pose: Pose,
    /// The region it rests in, in the initial state.
    pub initial_region: RegionId,
}

/// A workspace region: a rectangle on the top of a fixed object where movable
/// objects may rest (the Contain constraint).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Region {
    /// The region's name.
    pub name: String,
    /// The fixed object whose surface it is.
    pub on: FixedId,
    /// The region's frame in the world: the surface is its xy plane, its z axis
    /// points up (away from the support), the rectangle is centred on its origin.
    pub frame: Pose,
    /// Half of the rectangle's size along the frame's x and y.
    pub half_extents: [f64; 2],
}

/// Why an object is not contained in a region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContainViolation {
    /// The object's lowest point is this far (m) above (+) or below (−) the surface.
    NotResting(f64),
    /// The object's footprint sticks out of the rectangle by this much (m).
    OutsideRectangle(f64),
}

impl std::fmt::Display for ContainViolation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ContainViolation::NotResting(d) if *d > 0.0 => {
                write!(f, "it floats {:.1} mm above the surface", d * 1e3)
            }
            ContainViolation::NotResting(d) => {
                write!(f, "it sinks {:.1} mm into the surface", -d * 1e3)
            }
            ContainViolation::OutsideRectangle(d) => write!(
                f,
                "its footprint sticks out of the region by {:.1} mm",
                d * 1e3
            ),
        }
    }
}

impl Region {
    /// The Contain constraint: does `shape` at `pose` rest on this region's
    /// surface (its lowest point within `tolerance` of the plane) with its
    /// footprint inside the rectangle?
    pub fn contains(
        &self,
        shape: &Shape,
        pose: &Pose,
        tolerance: f64,
    ) -> Result<(), ContainViolation> {
        let local = self.frame.inverse() * pose;
        let h = shape.aabb_half_extents(&local);
        let c = local.translation.vector;
        let gap = c.z - h.z;
        if gap.abs() > tolerance {
            return Err(ContainViolation::NotResting(gap));
        }
        let out_x = c.x.abs() + h.x - self.half_extents[0];
        let out_y = c.y.abs() + h.y - self.half_extents[1];
        let out = out_x.max(out_y);
        if out > tolerance {
            return Err(ContainViolation::OutsideRectangle(out));
        }
        Ok(())
    }

    /// The pose at which `shape`, turned by `yaw` about the region's normal,
    /// rests on the surface at (`u`, `v`) of the region frame. Placement
    /// samples of Step 1 are drawn this way.
    pub fn resting_pose(&self, shape: &Shape, u: f64, v: f64, yaw: f64) -> Pose {
        let turn = Pose::new(Vector3::zeros(), Vector3::new(0.0, 0.0, yaw));
        let lift = shape.aabb_half_extents(&turn).z;
        self.frame * Pose::new(Vector3::new(u, v, lift), Vector3::new(0.0, 0.0, yaw))
    }

    /// The four corners of the rectangle, in the world.
    pub fn corners(&self) -> [Point3<f64>; 4] {
        let [hx, hy] = self.half_extents;
        [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            .map(|(x, y)| self.frame * Point3::new(x, y, 0.0))
    }
}

impl Problem {
    /// The robot with this name.
    pub fn robot_by_name(&self, name: &str) -> Option<RobotId> {
        self.robots
            .iter()
            .position(|r| r.name == name)
            .map(RobotId::new)
    }
    /// The movable object with this name.
    pub fn movable_by_name(&self, name: &str) -> Option<MovableId> {
        self.movable
            .iter()
            .position(|m| m.name == name)
            .map(MovableId::new)
    }
    /// The fixed object with this name.
    pub fn fixed_by_name(&self, name: &str) -> Option<FixedId> {
        self.fixed
            .iter()
            .position(|f| f.name == name)
            .map(FixedId::new)
    }
    /// The region with this name.
    pub fn region_by_name(&self, name: &str) -> Option<RegionId> {
        self.regions
            .iter()
            .position(|w| w.name == name)
            .map(RegionId::new)
    }

    /// The robot with this id.
    pub fn robot(&self, id: RobotId) -> &Robot {
        &self.robots[id.index()]
    }
    /// The movable object with this id.
    pub fn object(&self, id: MovableId) -> &MovableObject {
        &self.movable[id.index()]
    }
    /// The fixed object with this id.
    pub fn fixed_object(&self, id: FixedId) -> &FixedObject {
        &self.fixed[id.index()]
    }
    /// The region with this id.
    pub fn region(&self, id: RegionId) -> &Region {
        &self.regions[id.index()]
    }

    /// All robot ids, in order.
    pub fn robot_ids(&self) -> impl ExactSizeIterator<Item = RobotId> + '_ {
        (0..self.robots.len()).map(RobotId::new)
    }
    /// All movable object ids, in order.
    pub fn movable_ids(&self) -> impl ExactSizeIterator<Item = MovableId> + '_ {
        (0..self.movable.len()).map(MovableId::new)
    }
    /// All fixed object ids, in order.
    pub fn fixed_ids(&self) -> impl ExactSizeIterator<Item = FixedId> + '_ {
        (0..self.fixed.len()).map(FixedId::new)
    }
    /// All region ids, in order.
    pub fn region_ids(&self) -> impl ExactSizeIterator<Item = RegionId> + '_ {
        (0..self.regions.len()).map(RegionId::new)
    }

    /// Whether the problem still needs a task plan: it gives a goal and no plan.
    pub fn needs_task_plan(&self) -> bool {
        !self.plan_given
    }

    /// The region each movable object is in once the whole plan has run.
    pub fn final_regions(&self) -> Vec<RegionId> {
        self.movable_ids()
            .map(|m| {
                self.plan
                    .moves_of(m)
                    .last()
                    .map_or(self.object(m).initial_region, |mv| mv.to)
            })
            .collect()
    }
}

impl Problem {
    /// An action in words: `r1 action 2 (transfer m1 from w1 to w3)`.
    pub fn describe_action(&self, id: crate::ActionId) -> String {
        let a = self.plan.action(id);
        let robot = &self.robot(a.robot).name;
        let object = &self.object(a.object).name;
        let to = &self.region(a.to).name;
        match (a.kind, a.from) {
            (crate::ActionKind::Transit, _) => {
                format!("{robot} action {} (transit to {object} in {to})", a.index)
            }
            (crate::ActionKind::Transfer, Some(from)) => {
                format!(
                    "{robot} action {} (transfer {object} from {} to {to})",
                    a.index,
                    self.region(from).name
                )
            }
            (crate::ActionKind::Transfer, None) => {
                format!("{robot} action {} (transfer {object} to {to})", a.index)
            }
        }
    }
}
