//! Where every movable object is at any time, and who holds it: the
//! semantics of grasp, hold and release (see the [module docs](super)),
//! shared by the validator and the plan export so both mean the same thing.

use super::GRASP_WINDOW;
use super::motion::Motions;
use hcsp_core::{ActionId, ActionSpan, Plan, Pose, RobotId};
use kin::Scenario;

/// One move of an object as the plan carries it out.
#[derive(Clone, Copy, Debug)]
pub(crate) struct HoldSpan {
    /// The robot that carries the object.
    pub(crate) robot: RobotId,
    /// The transit that grasps it.
    pub(crate) transit: ActionId,
    /// The transfer that places it.
    pub(crate) transfer: ActionId,
    /// When it is grasped: the end of the transit.
    pub(crate) grasp_t: f64,
    /// When it is released: the end of the transfer.
    pub(crate) release_t: f64,
    /// γ: the object's pose in the tcp frame while held.
    pub(crate) tcp_from_object: Pose,
    /// Where the object is at the grasp instant as the earlier moves leave
    /// it: where the last of them put it down, or, if one of them is still
    /// under way (a hand-over grasped before the release), in that robot's
    /// gripper. The Hold check compares the gripper with this, so that an
    /// early grasp is not mistaken for one at the planned resting place.
    pub(crate) rest_before: Pose,
    /// Where the gripper has it at the grasp: `tcp(q(grasp_t)) · γ`.
    pub(crate) grasp_pose: Pose,
    /// Where the gripper lets it go: `tcp(q(release_t)) · γ`.
    pub(crate) release_pose: Pose,
    /// Where it rests after the release: the placement (or, if the plan has
    /// none, where it was let go).
    pub(crate) rest_after: Pose,
    /// The transfer's assigned placement.
    pub(crate) placement: Option<Pose>,
}

/// Who has an object at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Holder {
    /// Nobody: it rests.
    Nobody,
    /// Held by this robot (between grasp and release).
    Held(RobotId),
    /// At rest, but within [`GRASP_WINDOW`] of being grasped or released by
    /// this robot: attached to its gripper for collision purposes.
    Touching(RobotId),
}

/// An object at one instant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ObjectAt {
    /// Its world pose.
    pub(crate) pose: Pose,
    /// Who has it.
    pub(crate) holder: Holder,
    /// If attached (held or touching): its pose in the holder's tcp frame.
    pub(crate) tcp_from_object: Pose,
}

impl Default for ObjectAt {
    fn default() -> Self {
        Self {
            pose: Pose::identity(),
            holder: Holder::Nobody,
            tcp_from_object: Pose::identity(),
        }
    }
}

/// Every object's moves with their times and poses.
#[derive(Clone, Debug)]
pub(crate) struct Timeline {
    /// Per object, its moves in task-plan order (moves the plan does not
    /// carry out — no span or no grasp — are left out).
    pub(crate) holds: Vec<Vec<HoldSpan>>,
    /// Per object, its initial pose.
    pub(crate) initial: Vec<Pose>,
}

impl Timeline {
    /// The moves of every object as `plan` makes them.
    pub(crate) fn new(
        scenario: &Scenario,
        plan: &Plan,
        motions: &Motions,
        spans: &[Option<ActionSpan>],
    ) -> Self {
        let p = scenario.problem();
        let tcp_at = |r: RobotId, t: f64| scenario.model(r).tcp_pose(&motions.at(r, t));
        let mut holds = Vec::with_capacity(p.movable.len());
        for m in p.movable_ids() {
            let mut list: Vec<HoldSpan> = Vec::new();
            for mv in p.plan.moves_of(m) {
                let (Some(grasp), Some(release), Some(g)) = (
                    spans[mv.transit.index()],
                    spans[mv.transfer.index()],
                    plan.assignment.grasps.get(&mv.transit),
                ) else {
                    continue; // reported by the structure check
                };
                let robot = p.plan.action(mv.transfer).robot;
                let gamma = g.tcp_from_object;
                let release_pose = tcp_at(robot, release.end) * gamma;
                // The earlier moves as `objects_at` plays them, at the grasp.
                let mut at_grasp = p.object(m).initial_pose;
                for e in &list {
                    if grasp.end >= e.grasp_t {
                        at_grasp = if grasp.end < e.release_t {
                            tcp_at(e.robot, grasp.end) * e.tcp_from_object
                        } else {
                            e.rest_after
                        };
                    }
                }
                let placement = plan.assignment.placements.get(&mv.transfer).copied();
                let rest_after = placement.unwrap_or(release_pose);
                list.push(HoldSpan {
                    robot,
                    transit: mv.transit,
                    transfer: mv.transfer,
                    grasp_t: grasp.end,
                    release_t: release.end,
                    tcp_from_object: gamma,
                    rest_before: at_grasp,
                    grasp_pose: tcp_at(robot, grasp.end) * gamma,
                    release_pose,
                    rest_after,
                    placement,
                });
            }
            holds.push(list);
        }
        let initial = p.movable.iter().map(|m| m.initial_pose).collect();
        Self { holds, initial }
    }

    /// Where the object is once every move is done.
    pub(crate) fn final_pose(&self, object: usize) -> Pose {
        self.holds[object]
            .last()
            .map_or(self.initial[object], |h| h.rest_after)
    }

    /// Every object at time `t`, given each robot's tcp pose at `t` (indexed
    /// by robot), into `out` (one entry per object). A robot has at most one
    /// object attached: a real hold wins over a touch, and of two touches the
    /// object listed first.
    pub(crate) fn objects_at(&self, t: f64, tcp: &[Pose], out: &mut [ObjectAt]) {
        for (m, (holds, slot)) in self.holds.iter().zip(out.iter_mut()).enumerate() {
            let mut at = ObjectAt {
                pose: self.initial[m],
                ..ObjectAt::default()
            };
            let mut released: Option<&HoldSpan> = None;
            for h in holds {
                if t >= h.grasp_t {
                    if t < h.release_t {
                        at.pose = tcp[h.robot.index()] * h.tcp_from_object;
                        at.holder = Holder::Held(h.robot);
                        at.tcp_from_object = h.tcp_from_object;
                        released = None;
                    } else {
                        at.pose = h.rest_after;
                        at.holder = Holder::Nobody;
                        released = Some(h);
                    }
                }
            }
            if at.holder == Holder::Nobody {
                let toucher = released
                    .filter(|h| t <= h.release_t + GRASP_WINDOW)
                    .or_else(|| {
                        holds
                            .iter()
                            .find(|h| t < h.grasp_t && t >= h.grasp_t - GRASP_WINDOW)
                    });
                if let Some(h) = toucher {
                    at.holder = Holder::Touching(h.robot);
                    at.tcp_from_object = tcp[h.robot.index()].inverse() * at.pose;
                }
            }
            *slot = at;
        }
        // One attachment per robot.
        for m in 0..out.len() {
            if let Holder::Touching(r) = out[m].holder {
                let taken = out.iter().enumerate().any(|(o, x)| {
                    o != m
                        && (x.holder == Holder::Held(r)
                            || (o < m && x.holder == Holder::Touching(r)))
                });
                if taken {
                    out[m].holder = Holder::Nobody;
                }
            }
        }
    }
}
