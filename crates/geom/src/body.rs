//! Who takes part in a collision, and the colliding pair a query reports.

use hcsp_core::{FixedId, MovableId, RobotId};

/// Who takes part in a collision.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Body {
    /// A fixed object of the [`StaticScene`](crate::StaticScene).
    Fixed(FixedId),
    /// A movable object of the [`ObjectLayout`](crate::ObjectLayout), where it stands.
    Movable(MovableId),
    /// A link of a robot.
    Link {
        /// The robot.
        robot: RobotId,
        /// Index of the link in the robot's [`RobotGeometry`](crate::RobotGeometry).
        link: usize,
    },
    /// An object attached to a robot's gripper.
    Held {
        /// The robot holding it.
        robot: RobotId,
        /// The object.
        object: MovableId,
    },
}

/// The first colliding pair a query found (for failure causes).
///
/// `a` is always a body of the robot the query was about (the first robot for
/// [`robot_vs_robot`](crate::Checker::robot_vs_robot)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// The querying robot's body (link or held object).
    pub a: Body,
    /// What it collides with.
    pub b: Body,
}
