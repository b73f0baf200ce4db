//! The robot model: links in tree order, joints, limits and collision
//! primitives, and forward kinematics over them.

use crate::chain::LinkData;
use crate::fk::{self, Frame, Step};
use crate::trig::sin_cos_n;
use geom::{GeomError, RobotGeometry};
use hcsp_core::{ARM_DOF, ArmConfig, Pose, ROBOT_DOF, RobotConfig, RobotId, Shape};
use nalgebra::Vector3;

/// The 7 arm joints as a serial chain in the base-link frame, with all fixed
/// transforms folded into one pose per joint: what IK iterates over.
#[derive(Clone, Debug)]
pub(crate) struct ArmChain {
    /// `pre[k]`: pose of arm joint k's frame (before its rotation) in the frame
    /// of the previous arm joint after its rotation (for k = 0: in base_link).
    pub(crate) pre: [Pose; ARM_DOF],
    /// An upper bound on the distance from arm joint 0's origin to the tcp.
    pub(crate) reach: f64,
    /// `pre`, the joint axes and the tcp's pose after the last joint, in the
    /// form the IK kernel computes with.
    pub(crate) kernel: ArmKernel,
}

/// The arm chain for fast evaluation ([`ArmKernel::frames`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ArmKernel {
    pub(crate) pre: [Frame; ARM_DOF],
    pub(crate) axis: [[f64; 3]; ARM_DOF],
    /// Whether `axis[k]` is exactly +z (then the joint rotation is the cheap
    /// [`Quat::mul_z`](crate::fk::Quat::mul_z)).
    pub(crate) about_z: [bool; ARM_DOF],
    pub(crate) tail: Frame,
}

/// Frames of the arm at one configuration, in the base-link frame.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ArmFrames {
    /// Origin of each joint frame.
    pub(crate) origin: [[f64; 3]; ARM_DOF],
    /// Rotation axis of each joint (unit).
    pub(crate) axis: [[f64; 3]; ARM_DOF],
    /// The tcp.
    pub(crate) tcp: Frame,
}

impl ArmFrames {
    pub(crate) const ZERO: ArmFrames = ArmFrames {
        origin: [[0.0; 3]; ARM_DOF],
        axis: [[0.0; 3]; ARM_DOF],
        tcp: Frame::IDENTITY,
    };
}

impl ArmKernel {
    pub(crate) fn new(pre: &[Pose; ARM_DOF], axis: &[Vector3<f64>; ARM_DOF], tail: &Pose) -> Self {
        ArmKernel {
            pre: std::array::from_fn(|k| Frame::from_pose(&pre[k])),
            axis: std::array::from_fn(|k| [axis[k].x, axis[k].y, axis[k].z]),
            about_z: std::array::from_fn(|k| axis[k] == Vector3::z()),
            tail: Frame::from_pose(tail),
        }
    }

    /// The joint frames and the tcp at `q` into `f`.
    #[inline(always)]
    pub(crate) fn frames(&self, q: &[f64; ARM_DOF], f: &mut ArmFrames) {
        let half: [f64; ARM_DOF] = std::array::from_fn(|k| 0.5 * q[k]);
        let (s, c) = sin_cos_n(&half);
        let mut pose = Frame::IDENTITY;
        for k in 0..ARM_DOF {
            pose = pose.compose(&self.pre[k]);
            f.origin[k] = pose.t;
            if self.about_z[k] {
                f.axis[k] = pose.q.z_axis();
                pose.q = pose.q.mul_z(s[k], c[k]);
            } else {
                f.axis[k] = pose.q.rotate(&self.axis[k]);
                pose.q = pose.q.mul_axis(&self.axis[k], s[k], c[k]);
            }
        }
        f.tcp = pose.compose(&self.tail);
    }

    /// The tcp at `q`.
    #[inline(always)]
    pub(crate) fn tcp(&self, q: &[f64; ARM_DOF]) -> Frame {
        let mut f = ArmFrames::ZERO;
        self.frames(q, &mut f);
        f.tcp
    }
}

/// The home (carry) arm configuration of `fixtures/robots/mobile_panda.urdf`
/// (documented in the URDF): arm raised almost upright over the base, hand
/// folded down at the top; the arm, and a box held in any grasp Step 2
/// generates, stay inside the 0.6 × 0.6 m footprint, self-collision free with
/// ±0.05 rad of slack on every joint.
pub const MOBILE_PANDA_HOME: ArmConfig = ArmConfig([0.0, -0.43, 0.0, -0.3, 0.0, 2.34, 0.785]);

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
    /// Forward kinematics compiled from `links`: one step per link.
    pub(crate) steps: Vec<Step>,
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
    /// capsule) has been merged into one [`Shape::Capsule`], and every
    /// cylinder, merged or not, has been grown by
    /// [`URDF_CYLINDER_MARGIN`](crate::URDF_CYLINDER_MARGIN) (Bullet loads it
    /// that much fatter).
    pub fn collision_links(&self) -> &[Vec<(Shape, Pose)>] {
        &self.collision
    }

    /// Link pairs (i < j) never checked for self-collision: links rigidly
    /// attached to each other, links of rigid groups joined by one joint, and
    /// pairs found touching in every sampled configuration (see the crate docs).
    pub fn allowed_collision_pairs(&self) -> &[(usize, usize)] {
        &self.allowed
    }

    /// The collision geometry of this model for `geom`, under robot id `robot`:
    /// [`collision_links`](Self::collision_links),
    /// [`allowed_collision_pairs`](Self::allowed_collision_pairs) and
    /// [`gripper_links`](Self::gripper_links), with the same link indexing as
    /// [`fk`](Self::fk).
    pub fn geometry(&self, robot: RobotId) -> Result<RobotGeometry, GeomError> {
        RobotGeometry::new(robot, self.collision.clone(), &self.allowed, &self.gripper)
    }

    /// Forward kinematics: the world pose of every link into `out`
    /// (`out.len()` must be [`link_count`](Self::link_count); extra entries are
    /// left alone). No allocation.
    ///
    /// # Panics
    /// If `out` is shorter than [`link_count`](Self::link_count).
    pub fn fk(&self, q: &RobotConfig, out: &mut [Pose]) {
        let q = q.to_array();
        // All half-angle sines and cosines first: they are independent of each
        // other (the CPU overlaps them, and they vectorise), unlike the
        // sequential chain of compositions.
        let (s, c) = fk::half_angles(&q);
        let out = &mut out[..self.steps.len()];
        // Most links hang from the link just before them: that frame stays in
        // registers rather than being reloaded from `out`.
        let mut prev = Frame::IDENTITY;
        for i in 0..self.steps.len() {
            let step = &self.steps[i];
            let parent = match step.parent {
                None => prev,
                Some(p) => Frame::from_pose(&out[p]),
            };
            prev = fk::apply(&step.op, &parent, &q, &s, &c);
            out[i] = prev.to_pose();
        }
    }

    /// World pose of the tcp link (walks only the links on its path).
    pub fn tcp_pose(&self, q: &RobotConfig) -> Pose {
        let q = q.to_array();
        let (s, c) = fk::half_angles(&q);
        let mut frame = Frame::IDENTITY;
        for &i in &self.tcp_path {
            frame = fk::apply(&self.steps[i].op, &frame, &q, &s, &c);
        }
        frame.to_pose()
    }

    /// Pose of the tcp in the base-link frame for an arm configuration (the
    /// base-independent part of [`tcp_pose`](Self::tcp_pose)).
    pub fn arm_tcp_pose(&self, arm: &ArmConfig) -> Pose {
        self.arm.kernel.tcp(&arm.0).to_pose()
    }
}
