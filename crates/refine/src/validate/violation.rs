//! What can be wrong with a plan, each kind with what a reader needs to find
//! it: the time, the robot, the bodies, the links.

use geom::Body;
use hcsp_core::{ActionId, ContainViolation};
use std::fmt;

/// One thing wrong with a plan. Names (robots, links, objects, actions) are
/// the problem's and the robot model's, resolved when the violation is found,
/// so the violation displays without the scenario.
#[derive(Clone, Debug, PartialEq)]
pub enum Violation {
    /// Two bodies collide over a run of consecutive samples.
    Collision {
        /// Time (s) of the first colliding sample.
        first: f64,
        /// Time (s) of the last colliding sample.
        last: f64,
        /// Colliding samples in the reported runs.
        samples: usize,
        /// Contiguous runs folded into this report (1 unless the pair collided
        /// more than [`MAX_COLLISION_REPORTS_PER_PAIR`](super::MAX_COLLISION_REPORTS_PER_PAIR) times).
        runs: usize,
        /// A body of the robot (or the object) the query was about.
        a: Body,
        /// What it collides with.
        b: Body,
        /// `a` in words (e.g. `robot "r1" link "panda_hand"`).
        a_name: String,
        /// `b` in words.
        b_name: String,
    },
    /// A joint outside its position limits at one or more waypoints.
    JointLimit {
        /// The robot's name.
        robot: String,
        /// The URDF joint name.
        joint: String,
        /// Time (s) of the first waypoint outside the limits.
        t: f64,
        /// The worst value (farthest outside).
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
        /// Waypoints outside the limits.
        waypoints: usize,
    },
    /// A joint faster than its velocity limit between consecutive waypoints.
    VelocityLimit {
        /// The robot's name.
        robot: String,
        /// The URDF joint name.
        joint: String,
        /// Start (s) of the fastest offending segment.
        t0: f64,
        /// End (s) of that segment.
        t1: f64,
        /// Its speed (m/s or rad/s).
        speed: f64,
        /// The joint's velocity limit.
        limit: f64,
        /// Segments over the limit.
        segments: usize,
    },
    /// The gripper is not where the object is when it grasps or releases it.
    Hold {
        /// The transit (grasp) or transfer (release).
        action: ActionId,
        /// The action in words.
        action_name: String,
        /// The object.
        object: String,
        /// Grasp or release.
        event: HoldEvent,
        /// When (s).
        t: f64,
        /// Distance (m) between the object's pose and the gripper's `tcp · γ`.
        position_error: f64,
        /// Angle (rad) between them.
        angle_error: f64,
    },
    /// A placement not contained in its transfer's region.
    Contain {
        /// The transfer.
        action: ActionId,
        /// The action in words.
        action_name: String,
        /// The object.
        object: String,
        /// The region's name.
        region: String,
        /// How it fails.
        why: ContainViolation,
    },
    /// An ordering constraint violated by the schedule.
    Ordering {
        /// The action that must finish first.
        before: ActionId,
        /// The action that waits.
        after: ActionId,
        /// `before` in words.
        before_name: String,
        /// `after` in words.
        after_name: String,
        /// End (s) of `before`.
        before_end: f64,
        /// End (s) of `after`.
        after_end: f64,
        /// Where the constraint comes from.
        source: OrderingSource,
    },
    /// The trajectories or the action schedule are malformed or disagree with
    /// each other or with the assigned transition configurations.
    Schedule {
        /// What is wrong.
        detail: String,
    },
    /// A variable of the plan has no value, or a value of the wrong thing.
    Assignment {
        /// What is wrong.
        detail: String,
    },
    /// A trajectory does not start at t = 0 at its robot's start configuration.
    InitialState {
        /// The robot's name.
        robot: String,
        /// What is wrong.
        detail: String,
    },
    /// The plan's end is not the goal.
    Goal {
        /// What is wrong.
        detail: String,
    },
    /// A robot with a fixed base (`base: Fixed`) whose base leaves its start base pose.
    FixedBaseMoved {
        /// The robot's name.
        robot: String,
        /// Time (s) of the first waypoint away from the start base pose.
        t: f64,
        /// The farthest a waypoint's base is from it: the largest of |Δx|, |Δy| (m) and
        /// |Δyaw| (rad, unwrapped: a turn by 2π is a move).
        distance: f64,
        /// Waypoints away from it.
        waypoints: usize,
    },
}

/// The instant of a Hold check.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoldEvent {
    /// The end of a transit: the gripper must be at the object where it rests.
    Grasp,
    /// The end of a transfer: the object must be let go at its placement.
    Release,
}

/// Where an ordering constraint comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OrderingSource {
    /// The task plan's ≺.
    TaskPlan,
    /// The plan's `added_orderings` (Step 1).
    Added,
}

/// The kinds of [`Violation`], for counting and filtering.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ViolationKind {
    /// [`Violation::Collision`].
    Collision,
    /// [`Violation::JointLimit`].
    JointLimit,
    /// [`Violation::VelocityLimit`].
    VelocityLimit,
    /// [`Violation::Hold`].
    Hold,
    /// [`Violation::Contain`].
    Contain,
    /// [`Violation::Ordering`].
    Ordering,
    /// [`Violation::Schedule`].
    Schedule,
    /// [`Violation::Assignment`].
    Assignment,
    /// [`Violation::InitialState`].
    InitialState,
    /// [`Violation::Goal`].
    Goal,
    /// [`Violation::FixedBaseMoved`].
    FixedBaseMoved,
}

impl Violation {
    /// The kind of this violation.
    pub fn kind(&self) -> ViolationKind {
        match self {
            Violation::Collision { .. } => ViolationKind::Collision,
            Violation::JointLimit { .. } => ViolationKind::JointLimit,
            Violation::VelocityLimit { .. } => ViolationKind::VelocityLimit,
            Violation::Hold { .. } => ViolationKind::Hold,
            Violation::Contain { .. } => ViolationKind::Contain,
            Violation::Ordering { .. } => ViolationKind::Ordering,
            Violation::Schedule { .. } => ViolationKind::Schedule,
            Violation::Assignment { .. } => ViolationKind::Assignment,
            Violation::InitialState { .. } => ViolationKind::InitialState,
            Violation::Goal { .. } => ViolationKind::Goal,
            Violation::FixedBaseMoved { .. } => ViolationKind::FixedBaseMoved,
        }
    }
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Violation::Collision {
                first,
                last,
                samples,
                runs,
                a_name,
                b_name,
                ..
            } => {
                if first == last {
                    write!(f, "collision at t = {first:.4} s: {a_name} with {b_name}")?;
                } else {
                    write!(
                        f,
                        "collision from t = {first:.4} s to t = {last:.4} s ({samples} samples): {a_name} with {b_name}"
                    )?;
                }
                if *runs > 1 {
                    write!(f, " ({runs} separate runs reported together)")?;
                }
                Ok(())
            }
            Violation::JointLimit {
                robot,
                joint,
                t,
                value,
                lower,
                upper,
                waypoints,
            } => write!(
                f,
                "joint limit: robot {robot:?} joint {joint:?} leaves [{lower}, {upper}] at t = {t:.4} s \
                 (worst value {value}, {waypoints} waypoint(s))"
            ),
            Violation::VelocityLimit {
                robot,
                joint,
                t0,
                t1,
                speed,
                limit,
                segments,
            } => write!(
                f,
                "velocity limit: robot {robot:?} joint {joint:?} moves at {speed:.4} > {limit} \
                 from t = {t0:.4} s to t = {t1:.4} s ({segments} segment(s) over the limit)"
            ),
            Violation::Hold {
                action_name,
                object,
                event,
                t,
                position_error,
                angle_error,
                ..
            } => {
                let what = match event {
                    HoldEvent::Grasp => "grasps",
                    HoldEvent::Release => "releases",
                };
                write!(
                    f,
                    "hold: {action_name} {what} {object:?} at t = {t:.4} s with the gripper {:.1} mm and {:.2}° away from it",
                    position_error * 1e3,
                    angle_error.to_degrees()
                )
            }
            Violation::Contain {
                action_name,
                object,
                region,
                why,
                ..
            } => write!(
                f,
                "contain: {action_name} places {object:?} outside region {region:?}: {why}"
            ),
            Violation::Ordering {
                before_name,
                after_name,
                before_end,
                after_end,
                source,
                ..
            } => {
                let from = match source {
                    OrderingSource::TaskPlan => "task plan",
                    OrderingSource::Added => "added",
                };
                write!(
                    f,
                    "ordering ({from}): {after_name} ends at t = {after_end:.4} s, before {before_name} ends at t = {before_end:.4} s"
                )
            }
            Violation::Schedule { detail } => write!(f, "schedule: {detail}"),
            Violation::Assignment { detail } => write!(f, "assignment: {detail}"),
            Violation::InitialState { robot, detail } => {
                write!(f, "initial state: robot {robot:?} {detail}")
            }
            Violation::Goal { detail } => write!(f, "goal: {detail}"),
            Violation::FixedBaseMoved {
                robot,
                t,
                distance,
                waypoints,
            } => write!(
                f,
                "fixed base: robot {robot:?} has a fixed base, but it leaves its start base pose at \
                 t = {t:.4} s (by up to {distance} m or rad, {waypoints} waypoint(s))"
            ),
        }
    }
}
