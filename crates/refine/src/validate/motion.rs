//! Every robot's motion as the validator samples it: the plan's trajectories,
//! made safe to evaluate whatever the plan contains.

use hcsp_core::{Problem, RobotConfig, RobotId, Trajectory, Waypoint};

/// One usable trajectory per robot (indexed by [`RobotId`]). Built from the
/// plan's, keeping only waypoints with finite values and strictly increasing
/// times (the defects are reported by the structure check); a robot without
/// any stands at its start configuration.
#[derive(Clone, Debug)]
pub(crate) struct Motions {
    trajectories: Vec<Trajectory>,
}

impl Motions {
    /// The usable part of `plan_trajectories` (the plan's, in any order) for
    /// every robot of `problem`.
    pub(crate) fn new(problem: &Problem, plan_trajectories: &[Trajectory]) -> Self {
        let trajectories = problem
            .robot_ids()
            .map(|r| {
                // The plan should index trajectories by robot; if it does
                // not, use the one that names the robot.
                let given = plan_trajectories
                    .get(r.index())
                    .filter(|t| t.robot == r)
                    .or_else(|| plan_trajectories.iter().find(|t| t.robot == r));
                let mut waypoints: Vec<Waypoint> = Vec::new();
                for w in given.map_or(&[][..], |t| &t.waypoints[..]) {
                    let finite = w.t.is_finite() && w.q.to_array().iter().all(|v| v.is_finite());
                    if finite && waypoints.last().is_none_or(|p| w.t > p.t) {
                        waypoints.push(*w);
                    }
                }
                if waypoints.is_empty() {
                    waypoints.push(Waypoint {
                        t: 0.0,
                        q: problem.robot(r).start,
                    });
                }
                Trajectory {
                    robot: r,
                    waypoints,
                }
            })
            .collect();
        Self { trajectories }
    }

    /// The configuration of `robot` at `t` (held at the ends).
    pub(crate) fn at(&self, robot: RobotId, t: f64) -> RobotConfig {
        let tr = &self.trajectories[robot.index()];
        // Never `None`: every usable trajectory has a waypoint.
        tr.at(t).unwrap_or_default()
    }

    /// When `robot`'s trajectory ends.
    pub(crate) fn end(&self, robot: RobotId) -> f64 {
        self.trajectories[robot.index()].end_time()
    }

    /// The end of the last trajectory.
    pub(crate) fn makespan(&self) -> f64 {
        self.trajectories
            .iter()
            .map(Trajectory::end_time)
            .fold(0.0, f64::max)
    }
}
