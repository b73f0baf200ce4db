//! One robot against what one action must consider: the fixed scene and the
//! movable objects Step 1 cached for the action (other robots ignored).

use crate::placements::{ActionObstacles, obstacle_layers};
use geom::{Attachment, Checker, Contact, ObjectFilter, ObjectLayout, RobotState};
use hcsp_core::{MovableId, Pose, RobotConfig, RobotId};
use kin::Scenario;

/// A robot's collision world for one action, with reusable buffers.
pub(super) struct ActionWorld<'a> {
    scenario: &'a Scenario,
    robot: RobotId,
    /// One layout per "layer" of cached objects: an object the plan may leave
    /// in either of two places at that time appears in two layers.
    layers: Vec<ObjectLayout>,
    checker: Checker,
    links: Vec<Pose>,
}

impl<'a> ActionWorld<'a> {
    pub(super) fn new(
        scenario: &'a Scenario,
        robot: RobotId,
        obstacles: Option<&ActionObstacles>,
    ) -> Self {
        Self::with(scenario, robot, obstacles, None)
    }

    /// [`new`](Self::new), with `extra` in every layer as well: the object a hand approaches
    /// or backs away from, at rest (the action's cache leaves out the object it moves).
    pub(super) fn with(
        scenario: &'a Scenario,
        robot: RobotId,
        obstacles: Option<&ActionObstacles>,
        extra: Option<(MovableId, Pose)>,
    ) -> Self {
        let cached = obstacles.map_or(&[][..], |o| o.movable.as_slice());
        let layers = obstacle_layers(scenario, cached.iter().copied().chain(extra));
        let links = vec![Pose::identity(); scenario.model(robot).link_count()];
        Self {
            scenario,
            robot,
            layers,
            checker: Checker::planning(),
            links,
        }
    }

    /// Whether the robot at `q`, holding `held`, is free of self-collision,
    /// the fixed scene and the cached objects; the first contact otherwise.
    pub(super) fn free(
        &mut self,
        q: &RobotConfig,
        held: Option<&Attachment>,
    ) -> Result<(), Contact> {
        self.scenario.model(self.robot).fk(q, &mut self.links);
        let state = RobotState {
            geometry: self.scenario.geometry(self.robot),
            link_poses: &self.links,
            held,
        };
        if let Some(c) = self.checker.self_collision(&state) {
            return Err(c);
        }
        for layer in &self.layers {
            if let Some(c) =
                self.checker
                    .robot_vs_world(&state, self.scenario.scene(), layer, ObjectFilter::All)
            {
                return Err(c);
            }
        }
        Ok(())
    }

    /// Collision queries made so far.
    pub(super) fn checks(&self) -> u64 {
        self.checker.counters().queries
    }
}
