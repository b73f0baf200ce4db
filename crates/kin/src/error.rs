//! Why a URDF was refused.

use std::path::PathBuf;

/// A robot model that could not be built. Every variant names the URDF it
/// came from (`urdf`: the file path, or the name the caller gave a string)
/// and the joint or link at fault.
#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    /// The file could not be read.
    #[error("cannot read URDF file {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What went wrong (the system's error, not a regular file, too large).
        source: hcsp_core::input::ReadError,
    },
    /// The text is not XML, or not a URDF robot (missing elements, bad numbers).
    #[error("{urdf}: not a valid URDF: {message}")]
    Parse {
        /// Where the URDF came from.
        urdf: String,
        /// The parser's message.
        message: String,
    },
    /// Two links, or two joints, share a name.
    #[error("{urdf}: two {kind}s are named {name:?}")]
    DuplicateName {
        /// Where the URDF came from.
        urdf: String,
        /// `link` or `joint`.
        kind: &'static str,
        /// The name.
        name: String,
    },
    /// More links or joints than the supported maximum.
    #[error("{urdf}: {found} {kind}s, more than the supported maximum of {max}")]
    TooMany {
        /// Where the URDF came from.
        urdf: String,
        /// `link` or `joint`.
        kind: &'static str,
        /// How many the file has.
        found: usize,
        /// The maximum.
        max: usize,
    },
    /// A number of a joint or a collision element (axis, origin, size) is
    /// NaN, infinite or outside the supported range.
    #[error("{urdf}: {item}: {field} {detail}")]
    BadNumber {
        /// Where the URDF came from.
        urdf: String,
        /// The joint or link, e.g. `joint "panda_joint4"`.
        item: String,
        /// The field, e.g. `axis xyz[1]`.
        field: String,
        /// What is wrong with its value.
        detail: String,
    },
    /// A joint names a parent or child link the file does not define.
    #[error("{urdf}: joint {joint} refers to unknown link {link}")]
    UnknownLink {
        /// Where the URDF came from.
        urdf: String,
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// The links do not form one tree (no root, several roots, a link with two
    /// parents, a cycle), or the moving joints are not one chain from the root.
    #[error("{urdf}: {detail} (at {item})")]
    NotAChain {
        /// Where the URDF came from.
        urdf: String,
        /// The link or joint where the structure breaks.
        item: String,
        /// What is wrong.
        detail: String,
    },
    /// The robot does not have exactly 3 base joints and 7 arm joints (and no base to
    /// count an arm after: see [`ModelError::ArmJointCount`]).
    #[error(
        "{urdf}: expected 10 moving joints (base_x, base_y, base_yaw, 7 arm joints), found {found}: {names}"
    )]
    JointCount {
        /// Where the URDF came from.
        urdf: String,
        /// How many moving joints the chain has.
        found: usize,
        /// Their names, in chain order ("none" if there are none).
        names: String,
    },
    /// The robot has a base (its first two moving joints are prismatic) but its arm does
    /// not have [`ARM_DOF`](hcsp_core::ARM_DOF) = 7 joints: the planner's configurations,
    /// IK and roadmaps are built for 7-joint arms only.
    #[error(
        "{urdf}: the arm has {found} joints ({names}), but only 7-joint arms are supported \
         (hcsp_core::ARM_DOF = 7): the model must be a holonomic base (base_x, base_y, base_yaw) \
         carrying a 7-joint arm"
    )]
    ArmJointCount {
        /// Where the URDF came from.
        urdf: String,
        /// How many moving joints follow the three base joints.
        found: usize,
        /// Their names, in chain order ("none" if there are none).
        names: String,
    },
    /// A joint on the chain has the wrong type, axis or origin for its place.
    #[error(
        "{urdf}: joint {joint} (moving joint #{position} of the chain) must be {expected}, but is {found}"
    )]
    JointKind {
        /// Where the URDF came from.
        urdf: String,
        /// The joint.
        joint: String,
        /// Its position among the 10 moving joints (0-based).
        position: usize,
        /// What this position requires.
        expected: &'static str,
        /// What the file has.
        found: String,
    },
    /// A joint that is not supported anywhere (floating, planar, spherical).
    #[error("{urdf}: joint {joint} has unsupported type {found}")]
    UnsupportedJoint {
        /// Where the URDF came from.
        urdf: String,
        /// The joint.
        joint: String,
        /// Its type.
        found: String,
    },
    /// Joint limits that are not finite, inverted or beyond ±1e4, or a velocity
    /// limit outside [`MIN_VELOCITY`](hcsp_core::input::MIN_VELOCITY) ..
    /// [`MAX_VELOCITY`](hcsp_core::input::MAX_VELOCITY).
    #[error(
        "{urdf}: joint {joint} has bad limits: lower {lower}, upper {upper}, velocity {velocity} (supported: finite lower ≤ upper within ±1e4, velocity from 0.01 to 1000)"
    )]
    BadLimits {
        /// Where the URDF came from.
        urdf: String,
        /// The joint.
        joint: String,
        /// Lower position limit.
        lower: f64,
        /// Upper position limit.
        upper: f64,
        /// Velocity limit.
        velocity: f64,
    },
    /// The requested tool-centre-point link is not in the file.
    #[error("{urdf}: unknown tcp link {link}")]
    UnknownTcpLink {
        /// Where the URDF came from.
        urdf: String,
        /// The requested link.
        link: String,
    },
    /// The tool-centre-point link is not rigidly attached after the last arm joint.
    #[error(
        "{urdf}: tcp link {link} is not rigidly attached after the last arm joint {last_arm_joint}"
    )]
    TcpNotOnGripper {
        /// Where the URDF came from.
        urdf: String,
        /// The requested link.
        link: String,
        /// The last arm joint.
        last_arm_joint: String,
    },
    /// A link's collision geometry is a mesh: only primitives are supported.
    #[error(
        "{urdf}: link {link} has mesh collision geometry {filename} (unsupported: use box, cylinder or sphere primitives)"
    )]
    MeshGeometry {
        /// Where the URDF came from.
        urdf: String,
        /// The link.
        link: String,
        /// The mesh file named in the URDF.
        filename: String,
    },
    /// A collision primitive with a non-positive or non-finite size.
    #[error(
        "{urdf}: link {link} has a bad collision primitive: {field} must be finite and positive"
    )]
    BadGeometry {
        /// Where the URDF came from.
        urdf: String,
        /// The link.
        link: String,
        /// The offending size field.
        field: &'static str,
    },
    /// The collision geometry was refused by `geom`.
    #[error("{urdf}: collision geometry refused: {message}")]
    Geometry {
        /// Where the URDF came from.
        urdf: String,
        /// geom's message.
        message: String,
    },
}
