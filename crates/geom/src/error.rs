//! What can go wrong when building the collision world.

use hcsp_core::RobotId;

/// An error building geom's structures from a problem's shapes and poses.
///
/// Every variant names the item it is about (`fixed#3`, `robot#0 link 5 primitive 1`, ...) so the
/// message points at the problem file entry or URDF link to fix.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum GeomError {
    /// A shape size is zero, negative or not finite.
    #[error("{item}: shape field `{field}` must be finite and positive")]
    InvalidShape {
        /// The item the shape belongs to.
        item: String,
        /// The offending field of [`Shape`](hcsp_core::Shape).
        field: &'static str,
    },
    /// A pose has a non-finite translation or rotation.
    #[error("{item}: pose is not finite")]
    NonFinitePose {
        /// The item the pose belongs to.
        item: String,
    },
    /// The same id appears twice in a list that must name each item once.
    #[error("{item} is listed twice")]
    DuplicateId {
        /// The repeated item.
        item: String,
    },
    /// A link index (in an allowed pair, a gripper list or an attachment) is out of range.
    #[error("{robot:?}: {context} names link {link}, but the robot has {link_count} links")]
    LinkOutOfRange {
        /// The robot.
        robot: RobotId,
        /// Where the index came from (`allowed pair`, `gripper link`, `attachment`).
        context: &'static str,
        /// The bad index.
        link: usize,
        /// Number of links of the robot.
        link_count: usize,
    },
    /// A robot state's link poses do not match its geometry.
    #[error("{robot:?}: {given} link poses given, the geometry has {link_count} links")]
    LinkCountMismatch {
        /// The robot.
        robot: RobotId,
        /// Number of poses given.
        given: usize,
        /// Number of links of the geometry.
        link_count: usize,
    },
    /// An edge-checking resolution that is not finite and positive.
    #[error("edge resolution {resolution} must be finite and positive")]
    InvalidResolution {
        /// The offending resolution (m or rad).
        resolution: f64,
    },
}
