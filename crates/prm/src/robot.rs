//! The real validity oracle: a mobile manipulator (kin's FK) against the collision world (geom),
//! for the two kinds of motion problem of an abstract action.

use crate::validity::Validity;
use geom::{
    Attachment, Checker, ObjectFilter, ObjectLayout, RobotGeometry, RobotState, StaticScene,
};
use hcsp_core::{ARM_DOF, ArmConfig, BasePose, Pose, RobotConfig};
use kin::RobotModel;

/// What a robot collides with in one motion problem: the fixed scene, the movable objects the
/// filter admits (the ones cached for the action, at their Step-1 poses), and what it holds.
/// Other robots are ignored (Step 3 plans each robot alone).
#[derive(Clone, Copy, Debug)]
pub struct RobotWorld<'w> {
    /// The robot's kinematic model.
    pub model: &'w RobotModel,
    /// Its collision geometry (kin's `RobotModel::geometry`).
    pub geometry: &'w RobotGeometry,
    /// The fixed objects.
    pub scene: &'w StaticScene,
    /// The movable objects where they stand (a held object should be absent from it, or it is
    /// simply skipped as an obstacle of its holder).
    pub objects: &'w ObjectLayout,
    /// Which movable objects count.
    pub filter: ObjectFilter<'w>,
    /// The object held during the motion (a transfer), if any.
    pub held: Option<Attachment>,
}

/// Collision checks of one robot at configurations that differ from `rest` only in the part the
/// roadmap moves: a [`BasePose`] (base motion, arm fixed at `rest.arm`, usually home) or an arm
/// configuration `[f64; 7]` (arm motion, base fixed at `rest.base`).
///
/// A check is forward kinematics into a reused buffer, then geom's robot-vs-world and
/// self-collision queries on a reused [`Checker`]: no allocation. For base motions the arm does
/// not move relative to the base, so self-collision (and the held object against the robot's own
/// links) is decided once, at construction, for `rest.arm`.
#[derive(Debug)]
pub struct RobotValidity<'w> {
    world: RobotWorld<'w>,
    rest: RobotConfig,
    poses: Vec<Pose>,
    checker: Checker,
    rest_arm_self_free: bool,
}

impl<'w> RobotValidity<'w> {
    /// An oracle for `world`, with the robot at `rest` except for the moving part.
    ///
    /// Fails if the geometry does not fit the model (link counts) or the attachment does not fit
    /// the geometry (link out of range, bad shape or pose).
    pub fn new(world: RobotWorld<'w>, rest: RobotConfig) -> Result<Self, geom::GeomError> {
        let mut poses = vec![Pose::identity(); world.model.link_count()];
        world.model.fk(&rest, &mut poses);
        let state = RobotState::new(world.geometry, &poses, world.held.as_ref())?;
        let mut checker = Checker::planning();
        let rest_arm_self_free = checker.self_collision(&state).is_none();
        checker.reset_counters();
        Ok(Self {
            world,
            rest,
            poses,
            checker,
            rest_arm_self_free,
        })
    }

    fn check(&mut self, q: &RobotConfig, self_collision: bool) -> bool {
        let w = &self.world;
        w.model.fk(q, &mut self.poses);
        let state = RobotState {
            geometry: w.geometry,
            link_poses: &self.poses,
            held: w.held.as_ref(),
        };
        self.checker
            .robot_vs_world(&state, w.scene, w.objects, w.filter)
            .is_none()
            && !(self_collision && self.checker.self_collision(&state).is_some())
    }

    /// The configuration the moving part is combined with.
    pub fn rest(&self) -> &RobotConfig {
        &self.rest
    }

    /// The world checked against.
    pub fn world(&self) -> &RobotWorld<'w> {
        &self.world
    }

    /// geom's counters: collision queries (world and self) and narrow-phase tests so far.
    pub fn check_counters(&self) -> geom::CheckCounters {
        self.checker.counters()
    }
}

impl Validity<BasePose> for RobotValidity<'_> {
    fn is_free(&mut self, q: &BasePose) -> bool {
        let q = RobotConfig {
            base: *q,
            arm: self.rest.arm,
        };
        self.rest_arm_self_free && self.check(&q, false)
    }
}

impl Validity<[f64; ARM_DOF]> for RobotValidity<'_> {
    fn is_free(&mut self, q: &[f64; ARM_DOF]) -> bool {
        let q = RobotConfig {
            base: self.rest.base,
            arm: ArmConfig(*q),
        };
        self.check(&q, true)
    }
}
