//! The kinematic tree's vocabulary, shared by the model (model.rs), its forward kinematics
//! (fk.rs), the URDF reader (urdf.rs) and the allowed-collision pass (allowed.rs): how each
//! link moves relative to its parent. It lives apart from all of them so that none depends
//! on another for it (model.rs and fk.rs used to import each other).

use hcsp_core::Pose;
use nalgebra::{UnitQuaternion, Vector3};

/// How a link moves relative to its parent, after the joint's fixed origin.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Motion {
    /// Rigidly attached (fixed joint, or the root).
    Fixed,
    /// Translation by `q[index]` along `axis` (unit, in the parent link frame:
    /// the joint origin's rotation already applied).
    Prismatic { index: usize, axis: Vector3<f64> },
    /// Rotation by `q[index]` about local z: the common case gets a cheaper
    /// quaternion product.
    RevoluteZ { index: usize },
    /// Rotation by `q[index]` about `axis` (unit, in the joint frame).
    Revolute { index: usize, axis: Vector3<f64> },
}

/// Which parts of a joint origin are not the identity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum OriginKind {
    /// Neither.
    Identity,
    /// Translation only.
    Translation,
    /// Rotation only.
    Rotation,
    /// Both.
    Full,
}

impl OriginKind {
    /// The kind of `origin · motion` (exact comparisons: URDF zeros are exact zeros).
    pub(crate) fn of(origin: &Pose, motion: &Motion) -> Self {
        let moves = origin.translation.vector != nalgebra::Vector3::zeros()
            || matches!(motion, Motion::Prismatic { .. });
        let turns = origin.rotation != UnitQuaternion::identity()
            || matches!(motion, Motion::Revolute { .. } | Motion::RevoluteZ { .. });
        match (moves, turns) {
            (false, false) => OriginKind::Identity,
            (true, false) => OriginKind::Translation,
            (false, true) => OriginKind::Rotation,
            (true, true) => OriginKind::Full,
        }
    }
}

/// One link of the tree. Links are stored parents-first, so forward
/// kinematics is one pass in index order.
#[derive(Clone, Debug)]
pub(crate) struct LinkData {
    /// Index of the parent link (`None` for the root).
    pub(crate) parent: Option<usize>,
    /// Pose of the joint frame in the parent link frame.
    pub(crate) origin: Pose,
    /// Which parts of the local transform `origin · motion(q)` can be other
    /// than the identity, so that FK skips the rest (most URDF origins are a
    /// pure translation or a pure rotation).
    pub(crate) local_kind: OriginKind,
    /// The joint's motion.
    pub(crate) motion: Motion,
}
