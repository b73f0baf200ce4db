//! Why a composite problem is malformed or could not be solved.

use geom::Contact;
use hcsp_core::{ActionId, RobotId};

/// A composite problem that is malformed, or a search that ended without a path.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DrrtError {
    /// Consecutive segments of a robot do not meet (goal of one ≠ start of the next), or the
    /// first segment does not begin at the robot's start.
    #[error("{robot:?} segment {segment}: starts at {found}, but the robot is at {expected} there")]
    Discontinuous {
        /// The robot.
        robot: RobotId,
        /// Index of the segment in the robot's list.
        segment: usize,
        /// Where the previous segment ends (or the robot's start), printed.
        expected: String,
        /// Where this segment starts, printed.
        found: String,
    },
    /// A segment whose start vertex is its goal vertex (nothing to move; leave it out).
    #[error("{robot:?} segment {segment}: start and goal are the same vertex")]
    EmptySegment {
        /// The robot.
        robot: RobotId,
        /// Index of the segment.
        segment: usize,
    },
    /// A start or goal vertex that is not a vertex of the segment's roadmap.
    #[error("{robot:?} segment {segment}: vertex {vertex} is not in its roadmap")]
    UnknownVertex {
        /// The robot.
        robot: RobotId,
        /// Index of the segment.
        segment: usize,
        /// The vertex index.
        vertex: usize,
    },
    /// The segment's goal cannot be reached from its start on the roadmap (edges known blocked
    /// skipped).
    #[error("{robot:?} segment {segment}: the goal is not connected to the start on the roadmap")]
    Disconnected {
        /// The robot.
        robot: RobotId,
        /// Index of the segment.
        segment: usize,
    },
    /// The held object does not fit the robot's geometry (bad link, shape or pose).
    #[error("{robot:?} segment {segment}: bad attachment: {why}")]
    BadAttachment {
        /// The robot.
        robot: RobotId,
        /// Index of the segment.
        segment: usize,
        /// geom's complaint.
        why: String,
    },
    /// The robot's collision geometry, grown by the robot–robot margin, is refused by geom.
    #[error("{robot:?}: bad collision geometry: {why}")]
    BadGeometry {
        /// The robot.
        robot: RobotId,
        /// geom's complaint.
        why: String,
    },
    /// A held object that is not one of the problem's movable objects.
    #[error("{robot:?} segment {segment}: holds {object:?}, which is not in the object layout")]
    UnknownObject {
        /// The robot.
        robot: RobotId,
        /// Index of the segment.
        segment: usize,
        /// The object.
        object: hcsp_core::MovableId,
    },
    /// A velocity limit that is not finite and positive.
    #[error("{robot:?}: velocity limit {value} of joint {joint} is not finite and positive")]
    BadVelocity {
        /// The robot.
        robot: RobotId,
        /// Joint index in q order (x, y, yaw, j1..j7).
        joint: usize,
        /// The limit.
        value: f64,
    },
    /// The objects' poses (where they start and where segments release them) do not make a
    /// collision layout.
    #[error("the objects' poses in the problem: {why}")]
    ObjectPoses {
        /// What geom said.
        why: String,
    },
    /// An action completed by no segment, or by more than one.
    #[error("{action:?}: completed by {count} segments (an ordering needs exactly one)")]
    Completion {
        /// The action.
        action: ActionId,
        /// How many segments complete it.
        count: usize,
    },
    /// The initial composite configuration is in collision.
    #[error("the start configuration is in collision: {contact:?}")]
    StartInCollision {
        /// The colliding pair.
        contact: Contact,
    },
    /// The iteration limit was reached first.
    #[error("no composite path after {iterations} iterations ({nodes} tree vertices)")]
    IterationLimit {
        /// Iterations run.
        iterations: usize,
        /// Vertices in the search tree.
        nodes: usize,
    },
    /// The deadline passed first.
    #[error(
        "no composite path before the deadline ({iterations} iterations, {nodes} tree vertices)"
    )]
    TimeLimit {
        /// Iterations run.
        iterations: usize,
        /// Vertices in the search tree.
        nodes: usize,
    },
    /// Synchronous mode: the orderings contradict the robots' sequences (a cycle through ≺ and
    /// the sequences), so no assignment of phases meets them.
    #[error(
        "synchronous mode: {before:?} (phase {before_phase}) must finish before {after:?} (phase {after_phase})"
    )]
    SyncOrdering {
        /// The action that must finish first.
        before: ActionId,
        /// Its phase.
        before_phase: usize,
        /// The action that waits.
        after: ActionId,
        /// Its phase.
        after_phase: usize,
    },
    /// Synchronous mode: the lockstep execution collides.
    #[error("synchronous mode: collision at t = {time:.3} s in phase {phase}: {contact:?}")]
    SyncCollision {
        /// The phase (k-th actions).
        phase: usize,
        /// Time (s) of the first colliding sample.
        time: f64,
        /// The colliding pair.
        contact: Contact,
    },
    /// Prioritized planning: the orderings make robots wait for each other both ways, so no
    /// priority order puts every robot after the robots it waits for.
    #[error("prioritized planning: the orderings make robots wait for each other both ways")]
    NoPriorityOrder,
    /// Prioritized planning: every branch of the priority tree ended with a robot that found
    /// no timed path around the robots ranked above it (within the search limits).
    #[error(
        "prioritized planning: no timed path in any branch of the priority tree ({nodes} nodes expanded; first blocked: {robot:?})"
    )]
    PriorityFailed {
        /// The first robot that found no path.
        robot: RobotId,
        /// Tree nodes expanded.
        nodes: usize,
    },
    /// Prioritized planning: the priority tree's node budget
    /// ([`PriorityOptions::max_nodes`](crate::PriorityOptions::max_nodes)) ran out with
    /// branches left and no plan found.
    #[error("prioritized planning: no plan within the priority tree's budget of {nodes} nodes")]
    PriorityBudget {
        /// Tree nodes expanded.
        nodes: usize,
    },
    /// Prioritized planning: every branch of the priority tree ended with a plan that collided
    /// when checked with every robot placed (and densely against the world), and banning the
    /// roadmap edges involved did not help within the repair budget.
    #[error(
        "prioritized planning: every branch of the priority tree ended in a plan that failed the dense check ({nodes} nodes expanded; last: {contact:?} at t = {time:.3} s)"
    )]
    PriorityRejected {
        /// Tree nodes expanded.
        nodes: usize,
        /// When the last rejected plan collided (s).
        time: f64,
        /// The colliding pair.
        contact: Contact,
    },
}
