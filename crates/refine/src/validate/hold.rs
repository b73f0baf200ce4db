//! Hold (the gripper is at the object when it grasps and releases it),
//! Contain (placements lie in their regions) and the goal.

use super::motion::Motions;
use super::structure::{at_most, config_distance};
use super::timeline::Timeline;
use super::{
    CONFIG_TOLERANCE, HOLD_ANGLE_TOLERANCE, HOLD_POSITION_TOLERANCE, HoldEvent, Violation,
};
use hcsp_core::{ActionId, ActionKind, Plan, Pose, SURFACE_TOLERANCE};
use kin::Scenario;

/// Position (m) and angle (rad) between two poses.
pub(crate) fn pose_error(a: &Pose, b: &Pose) -> (f64, f64) {
    let dp = (a.translation.vector - b.translation.vector).norm();
    let da = a.rotation.angle_to(&b.rotation);
    (dp, da)
}

fn within(position: f64, angle: f64) -> bool {
    at_most(position, HOLD_POSITION_TOLERANCE) && at_most(angle, HOLD_ANGLE_TOLERANCE)
}

/// Runs the Hold, Contain and goal checks, appending what fails to `out`.
pub(crate) fn check(
    scenario: &Scenario,
    plan: &Plan,
    motions: &Motions,
    timeline: &Timeline,
    out: &mut Vec<Violation>,
) {
    let p = scenario.problem();
    for (m, holds) in timeline.holds.iter().enumerate() {
        let object = &p.movable[m].name;
        for h in holds {
            let mut hold = |action: ActionId, event, t, expected: &Pose, actual: &Pose| {
                let (position_error, angle_error) = pose_error(expected, actual);
                if !within(position_error, angle_error) {
                    out.push(Violation::Hold {
                        action,
                        action_name: p.describe_action(action),
                        object: object.clone(),
                        event,
                        t,
                        position_error,
                        angle_error,
                    });
                }
            };
            hold(
                h.transit,
                HoldEvent::Grasp,
                h.grasp_t,
                &h.rest_before,
                &h.grasp_pose,
            );
            if let Some(placement) = &h.placement {
                hold(
                    h.transfer,
                    HoldEvent::Release,
                    h.release_t,
                    placement,
                    &h.release_pose,
                );
            }
        }
    }
    for (&id, placement) in &plan.assignment.placements {
        let Some(action) = p.plan.actions().get(id.index()) else {
            continue; // reported by the structure check
        };
        if action.kind != ActionKind::Transfer {
            continue; // reported by the structure check
        }
        let region = p.region(action.to);
        let shape = p.object(action.object).shape;
        if let Err(why) = region.contains(&shape, placement, SURFACE_TOLERANCE) {
            out.push(Violation::Contain {
                action: id,
                action_name: p.describe_action(id),
                object: p.object(action.object).name.clone(),
                region: region.name.clone(),
                why,
            });
        }
    }
    for (m, region) in p.movable_ids().zip(p.final_regions()) {
        let pose = timeline.final_pose(m.index());
        let object = p.object(m);
        let region = p.region(region);
        if let Err(why) = region.contains(&object.shape, &pose, SURFACE_TOLERANCE) {
            out.push(Violation::Goal {
                detail: format!(
                    "{:?} ends outside its final region {:?}: {why}",
                    object.name, region.name
                ),
            });
        }
    }
    // The goal, from the objects' final poses alone (not from the task plan's last moves).
    if let Some(goal) = &p.goal {
        for m in p.movable_ids() {
            let Some(regions) = goal.regions_of(m) else {
                continue;
            };
            let object = p.object(m);
            let pose = timeline.final_pose(m.index());
            let inside = regions.iter().any(|&w| {
                p.region(w)
                    .contains(&object.shape, &pose, SURFACE_TOLERANCE)
                    .is_ok()
            });
            if !inside {
                let names: Vec<&str> = regions.iter().map(|&w| p.region(w).name.as_str()).collect();
                out.push(Violation::Goal {
                    detail: format!(
                        "{:?} ends in none of its goal regions {names:?}",
                        object.name
                    ),
                });
            }
        }
    }
    for r in p.robot_ids() {
        let robot = p.robot(r);
        if let Some(end) = robot.end_base {
            let at = motions.at(r, motions.end(r));
            let goal = hcsp_core::RobotConfig {
                base: end,
                arm: robot.home,
            };
            let d = config_distance(&at, &goal);
            if !at_most(d, CONFIG_TOLERANCE) {
                out.push(Violation::Goal {
                    detail: format!(
                        "robot {:?} should end at its goal pose ({}, {}, {}) with the arm at home but ends {d:.4} (m or rad) away from it",
                        robot.name, end.x, end.y, end.yaw
                    ),
                });
            }
        }
        if !robot.return_to_start {
            continue;
        }
        let end = motions.end(r);
        let d = config_distance(&motions.at(r, end), &robot.start);
        if !at_most(d, CONFIG_TOLERANCE) {
            out.push(Violation::Goal {
                detail: format!(
                    "robot {:?} should return to its start configuration but ends {d:.4} (m or rad) away from it",
                    robot.name
                ),
            });
        }
    }
}
