//! What goes wrong in Step 4 ([`CompositeError`], [`CompositeFailure`]) and the cause it
//! carries back for backtracking.

use super::options::Schedule;
use drrt::DrrtError;
use geom::{Body, Contact, GeomError};
use hcsp_core::{ActionId, Cause, ConstraintKind, RobotId, StepStats, Subject};

/// What went wrong in Step 4.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompositeError {
    /// The composite search (or the synchronous schedule) failed.
    #[error(transparent)]
    Drrt(#[from] DrrtError),
    /// geom refused a robot's state where it parks or where another robot
    /// ends an action (a held object that does not fit its robot).
    #[error("bad geometry: {0}")]
    Geometry(#[from] GeomError),
    /// A robot that has finished stays where its last action left it, and
    /// there it is in the way of another robot's later action (≺ says later):
    /// no schedule can solve that. Its last transition configuration must change.
    #[error(
        "{parked:?} parked after {last:?} blocks {blocked:?} of {other:?} (which must come later): {contact:?}"
    )]
    Parking {
        /// The robot that has finished.
        parked: RobotId,
        /// Its last action (whose transition configuration to change).
        last: ActionId,
        /// The robot in whose way it stands.
        other: RobotId,
        /// That robot's action.
        blocked: ActionId,
        /// The colliding pair.
        contact: Contact,
    },
}

/// Why Step 4 found no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Step 4 (composite motion, {schedule} schedule) failed: {error}")]
pub struct CompositeFailure {
    /// The schedule that was tried.
    pub schedule: Schedule,
    /// drrt's error, or the parking conflict found before searching.
    pub error: CompositeError,
    /// The cause for backtracking: Motion (limits, orderings), or CFree with the
    /// colliding bodies (synchronous collision).
    pub cause: Cause,
    /// What the step did before giving up.
    pub stats: StepStats,
}

impl CompositeFailure {
    /// Whether the run's deadline ended the step (not a cause to backtrack on: the run is out
    /// of time).
    pub fn timed_out(&self) -> bool {
        matches!(
            self.error,
            CompositeError::Drrt(DrrtError::TimeLimit { .. })
        )
    }
}

/// The constraint subject a colliding body stands for.
fn subject(body: Body) -> Subject {
    match body {
        Body::Fixed(f) => Subject::Fixed(f),
        Body::Movable(m) | Body::Held { object: m, .. } => Subject::Movable(m),
        Body::Link { robot, link } => Subject::RobotLink(robot, link),
    }
}

/// The cause Step 4's failure reports for backtracking.
pub(super) fn cause_of(error: &CompositeError) -> Cause {
    let error = match error {
        CompositeError::Drrt(e) => e,
        CompositeError::Geometry(_) => return Cause::new(ConstraintKind::Motion),
        CompositeError::Parking { last, contact, .. } => {
            return Cause::new(ConstraintKind::CFree)
                .at_action(*last)
                .with(subject(contact.a))
                .with(subject(contact.b));
        }
    };
    match error {
        DrrtError::SyncCollision { contact, .. } | DrrtError::StartInCollision { contact } => {
            Cause::new(ConstraintKind::CFree)
                .with(subject(contact.a))
                .with(subject(contact.b))
        }
        DrrtError::SyncOrdering { after, .. } => {
            Cause::new(ConstraintKind::Motion).at_action(*after)
        }
        DrrtError::Completion { action, .. } => {
            Cause::new(ConstraintKind::Motion).at_action(*action)
        }
        DrrtError::Discontinuous { robot, .. }
        | DrrtError::EmptySegment { robot, .. }
        | DrrtError::UnknownVertex { robot, .. }
        | DrrtError::Disconnected { robot, .. }
        | DrrtError::BadAttachment { robot, .. }
        | DrrtError::UnknownObject { robot, .. }
        | DrrtError::BadVelocity { robot, .. } => {
            Cause::new(ConstraintKind::Motion).with(Subject::Robot(*robot))
        }
        _ => Cause::new(ConstraintKind::Motion),
    }
}
