//! The robot model: links in tree order, joints, limits and collision
//! primitives, and forward kinematics over them.

use hcsp_core::{ARM_DOF, ArmConfig, Pose, ROBOT_DOF, RobotConfig, Shape};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// How a link moves relative to its parent, after the joint's fixed origin.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Motion {
    /// Rigidly attached (fixed joint, or the root).
    Fixed,
    /// Translation by `q[index]` along `axis` (unit, in the joint frame).
    Prismatic { index: usize, axis: Vector3<f64> },
    /// Rotation by `q[index]` about local z: the common case gets a cheaper
    /// quaternion product.
    RevoluteZ { index: usize },
    /// Rotation by `q[index]` about `axis` (unit, in the joint frame).
    Revolute { index: usize, axis: Vector3<f64> },
}

/// One link of the tree. Links are stored parents-first, so forward
/// kinematics is one pass in index order.
#[derive(Clone, Debug)]
pub(crate) struct LinkData {
    /// Index of the parent link (`None` for the root).
    pub(crate) parent: Option<usize>,
    /// Pose of the joint frame in the parent link frame.
    pub(crate) origin: Pose,
    /// Whether `origin` is the identity (saves a composition on the base joints).
    pub(crate) origin_is_identity: bool,
    /// The joint's motion.
    pub(crate) motion: Motion,
}

/// The 7 arm joints as a serial chain in the base-link frame, with all fixed
/// transforms folded into one pose per joint: what IK iterates over.
#[derive(Clone, Debug)]
pub(crate) struct ArmChain {
    /// `pre[k]`: pose of arm joint k's frame (before its rotation) in the frame
    /// of the previous arm joint after its rotation (for k = 0: in base_link).
    pub(crate) pre: [Pose; ARM_DOF],
    /// Rotation axis of each arm joint in its own frame (unit).
    pub(crate) axis: [Vector3<f64>; ARM_DOF],
    /// Pose of the tcp in the frame of the last arm joint after its rotation.
    pub(crate) tail: Pose,
    /// An upper bound on the distance from arm joint 0's origin to the tcp.
    pub(crate) reach: f64,
}

/// A robot model: 3 base joints (x, y, yaw) + 7 arm joints read from a URDF,
/// its links, limits and collision shapes.
///
/// Build one with [`RobotModel::from_urdf_file`] or [`RobotModel::from_urdf_str`].
/// Link indices are the order of [`link_names`](Self::link_names) (parents
/// before children); every per-link slice uses the same indexing.
#[derive(Clone, Debug)]
pub struct RobotModel {
    pub(crate) name: String,
    pub(crate) joint_names: [String; ROBOT_DOF],
    pub(crate) lower: [f64; ROBOT_DOF],
    pub(crate) upper: [f64; ROBOT_DOF],
    pub(crate) velocity: [f64; ROBOT_DOF],
    pub(crate) link_names: Vec<String>,
    pub(crate) links: Vec<LinkData>,
    pub(crate) tcp: usize,
    /// Links from the root to the tcp, root excluded, in order.
    pub(crate) tcp_path: Vec<usize>,
    pub(crate) gripper: Vec<usize>,
    pub(crate) collision: Vec<Vec<(Shape, Pose)>>,
    pub(crate) allowed: Vec<(usize, usize)>,
    pub(crate) arm: ArmChain,
}

impl RobotModel {
    /// The robot's name (the URDF `<robot name>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// URDF joint names of the 10 moving joints, in q order (base x, y, yaw, arm 1..7).
    pub fn joint_names(&self) -> &[String; ROBOT_DOF] {
        &self.joint_names
    }

    /// Lower position limits in q order (m or rad).
    pub fn lower(&self) -> &[f64; ROBOT_DOF] {
        &self.lower
    }

    /// Upper position limits in q order (m or rad).
    pub fn upper(&self) -> &[f64; ROBOT_DOF] {
        &self.upper
    }

    /// Velocity limits in q order (m/s or rad/s).
    pub fn velocity_limits(&self) -> &[f64; ROBOT_DOF] {
        &self.velocity
    }

    /// Lower limits of the 7 arm joints.
    pub fn arm_lower(&self) -> [f64; ARM_DOF] {
        let mut a = [0.0; ARM_DOF];
        a.copy_from_slice(&self.lower[3..]);
        a
    }

    /// Upper limits of the 7 arm joints.
    pub fn arm_upper(&self) -> [f64; ARM_DOF] {
        let mut a = [0.0; ARM_DOF];
        a.copy_from_slice(&self.upper[3..]);
        a
    }

    /// `Ok` if every arm joint is inside its limits; otherwise the first
    /// violation as (arm joint index 0..7, value, lower, upper).
    pub fn arm_within_limits(&self, arm: &ArmConfig) -> Result<(), (usize, f64, f64, f64)> {
        for (k, &v) in arm.0.iter().enumerate() {
            let (lo, hi) = (self.lower[3 + k], self.upper[3 + k]);
            // `!(…)` so that NaN counts as a violation.
            if !(v >= lo && v <= hi) {
                return Err((k, v, lo, hi));
            }
        }
        Ok(())
    }

    /// Names of all links, in link-index order.
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }

    /// Number of links (the length [`fk`](Self::fk) expects).
    pub fn link_count(&self) -> usize {
        self.links.len()
    }

    /// The index of the link with this URDF name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.link_names.iter().position(|n| n == name)
    }

    /// Index of the tool-centre-point link.
    pub fn tcp_link(&self) -> usize {
        self.tcp
    }

    /// The links rigidly attached below the last arm link (flange, hand,
    /// fingers, tcp): the ones a held object may touch.
    pub fn gripper_links(&self) -> &[usize] {
        &self.gripper
    }

    /// Collision primitives of each link, in the link's frame. A cylinder with
    /// two spheres of its radius on its end centres (how a URDF spells a
    /// capsule) has been merged into one [`Shape::Capsule`].
    pub fn collision_links(&self) -> &[Vec<(Shape, Pose)>] {
        &self.collision
    }

    /// Link pairs (i < j) never checked for self-collision: links rigidly
    /// attached to each other, links of rigid groups joined by one joint, and
    /// pairs found touching in every sampled configuration (see the crate docs).
    pub fn allowed_collision_pairs(&self) -> &[(usize, usize)] {
        &self.allowed
    }

    /// Forward kinematics: the world pose of every link into `out`
    /// (`out.len()` must be [`link_count`](Self::link_count); extra entries are
    /// left alone). No allocation.
    ///
    /// # Panics
    /// If `out` is shorter than [`link_count`](Self::link_count).
    pub fn fk(&self, q: &RobotConfig, out: &mut [Pose]) {
        let q = q.to_array();
        let out = &mut out[..self.links.len()];
        for (i, link) in self.links.iter().enumerate() {
            let pose = match link.parent {
                None => Pose::identity(),
                Some(p) => {
                    let parent = out[p];
                    apply_joint(&parent, link, &q)
                }
            };
            out[i] = pose;
        }
    }

    /// World pose of the tcp link (walks only the links on its path).
    pub fn tcp_pose(&self, q: &RobotConfig) -> Pose {
        let q = q.to_array();
        let mut pose = Pose::identity();
        for &i in &self.tcp_path {
            pose = apply_joint(&pose, &self.links[i], &q);
        }
        pose
    }

    /// Pose of the tcp in the base-link frame for an arm configuration (the
    /// base-independent part of [`tcp_pose`](Self::tcp_pose)).
    pub fn arm_tcp_pose(&self, arm: &ArmConfig) -> Pose {
        let mut pose = Pose::identity();
        for k in 0..ARM_DOF {
            pose *= self.arm.pre[k];
            pose.rotation = pose.rotation * axis_rotation(&self.arm.axis[k], arm.0[k]);
        }
        pose * self.arm.tail
    }
}

/// `parent · origin · motion(q)` for one link.
#[inline(always)]
fn apply_joint(parent: &Pose, link: &LinkData, q: &[f64; ROBOT_DOF]) -> Pose {
    let mut t = if link.origin_is_identity {
        *parent
    } else {
        parent * link.origin
    };
    match link.motion {
        Motion::Fixed => {}
        Motion::Prismatic { index, axis } => {
            t.translation.vector += t.rotation * (axis * q[index]);
        }
        Motion::RevoluteZ { index } => {
            let (s, c) = (0.5 * q[index]).sin_cos();
            let r = t.rotation.quaternion();
            // r · (c + s·k), written out: half the products of a general one.
            let (w, x, y, z) = (r.w, r.i, r.j, r.k);
            t.rotation = UnitQuaternion::new_unchecked(Quaternion::new(
                w * c - z * s,
                x * c + y * s,
                y * c - x * s,
                z * c + w * s,
            ));
        }
        Motion::Revolute { index, axis } => {
            t.rotation = t.rotation * axis_rotation(&axis, q[index]);
        }
    }
    t
}

/// The rotation by `angle` about the unit `axis`.
#[inline(always)]
pub(crate) fn axis_rotation(axis: &Vector3<f64>, angle: f64) -> UnitQuaternion<f64> {
    let (s, c) = (0.5 * angle).sin_cos();
    UnitQuaternion::new_unchecked(Quaternion::new(c, s * axis.x, s * axis.y, s * axis.z))
}
