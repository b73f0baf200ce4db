//! How long things take, as far as the task planner can tell before any motion is planned.
//!
//! Base travel is a straight line at the velocity limits (the composite plan's time model,
//! `max_j |Δq_j| / vmax_j`, over base x, y and yaw, the yaw the short way round: walls and
//! other robots ignored), between the base poses where the reachability test stood. Picking or
//! placing at a region costs the arm's straight-line time from home to the reachability
//! test's configuration and back, plus [`TaskOptions::handling_s`] for the approach and
//! retreat lines and the grasp itself.
//!
//! [`TaskOptions::handling_s`]: crate::TaskOptions::handling_s

use crate::reach::Reachability;
use hcsp_core::{ARM_DOF, ArmConfig, BasePose, RegionId, RobotId, wrap_angle};
use kin::Scenario;

/// Where a robot stands at a region (x, y, yaw) and what a pick or place there costs (s).
type Work = ([f64; 3], f64);

/// Per robot, its velocity limits and where it starts; per robot and region, its standing
/// point and the cost of handling an object there.
#[derive(Clone, Debug)]
pub(crate) struct Estimates {
    /// Per robot: base x, y (m/s) and yaw (rad/s) velocity limits.
    velocity: Vec<[f64; 3]>,
    /// Per robot: where its base starts (x, y, yaw).
    start: Vec<[f64; 3]>,
    /// Per robot and region: where it stands (x, y, yaw) and what a pick or place there costs (s).
    at: Vec<Vec<Option<Work>>>,
}

impl Estimates {
    pub(crate) fn new(scenario: &Scenario, reach: &Reachability, handling_s: f64) -> Self {
        let problem = scenario.problem();
        let mut velocity = Vec::new();
        let mut start = Vec::new();
        let mut at = Vec::new();
        for r in problem.robot_ids() {
            let v = scenario.model(r).velocity_limits();
            velocity.push([v[0], v[1], v[2]]);
            let b = problem.robot(r).start.base;
            start.push([b.x, b.y, b.yaw]);
            let home = problem.robot(r).home;
            at.push(
                problem
                    .region_ids()
                    .map(|w| {
                        reach.stand(r, w).map(|s| {
                            let arm = 2.0 * arm_time(&v[3..], &home, &s.arm);
                            ([s.base.x, s.base.y, s.base.yaw], arm + handling_s)
                        })
                    })
                    .collect(),
            );
        }
        Self {
            velocity,
            start,
            at,
        }
    }

    /// Where `robot` stands to work at `region` (x, y, yaw); its start for a region it does
    /// not reach.
    pub(crate) fn stand(&self, robot: RobotId, region: RegionId) -> [f64; 3] {
        self.at[robot.index()][region.index()].map_or(self.start[robot.index()], |a| a.0)
    }

    /// What a pick or a place at `region` costs `robot` (s).
    pub(crate) fn handling(&self, robot: RobotId, region: RegionId) -> f64 {
        self.at[robot.index()][region.index()].map_or(0.0, |a| a.1)
    }

    /// Where `robot` starts (x, y, yaw).
    pub(crate) fn start(&self, robot: RobotId) -> [f64; 3] {
        self.start[robot.index()]
    }

    /// Straight-line travel time of `robot`'s base from `a` to `b` (s).
    pub(crate) fn travel(&self, robot: RobotId, a: [f64; 3], b: [f64; 3]) -> f64 {
        let [vx, vy, vyaw] = self.velocity[robot.index()];
        let turn = wrap_angle(a[2] - b[2]).abs();
        ((a[0] - b[0]).abs() / vx)
            .max((a[1] - b[1]).abs() / vy)
            .max(turn / vyaw)
    }

    /// Travel to a base pose.
    pub(crate) fn travel_to(&self, robot: RobotId, a: [f64; 3], b: &BasePose) -> f64 {
        self.travel(robot, a, [b.x, b.y, b.yaw])
    }
}

/// The arm's straight-line time between two configurations (s): the slowest joint's.
fn arm_time(velocity: &[f64], a: &ArmConfig, b: &ArmConfig) -> f64 {
    (0..ARM_DOF)
        .map(|j| (a.0[j] - b.0[j]).abs() / velocity[j])
        .fold(0.0, f64::max)
}
