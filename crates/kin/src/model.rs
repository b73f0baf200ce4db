//! The robot model: links in tree order, joints, limits and collision
//! primitives, and forward kinematics over them.

use crate::fk::{self, Frame, Step};
use geom::{GeomError, RobotGeometry};
use hcsp_core::{ARM_DOF, ArmConfig, Pose, ROBOT_DOF, RobotConfig, RobotId, Shape};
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

/// `(sin x, cos x)` to within a few ulp, about three times faster than libm's
/// `sin_cos` (which dominated forward kinematics). Reduces x by multiples of
/// π/2 (Cody–Waite, three-part π/2) to |r| ≤ π/4 and evaluates fdlibm's
/// sin/cos kernels there; non-finite x gives NaN.
// The kernel coefficients are fdlibm's published literals, kept verbatim.
///
/// The scalar reference for [`sin_cos_n`] (which FK and IK use).
#[cfg(test)]
#[allow(clippy::excessive_precision)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
    const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
    // Round to nearest without a libm call (`f64::round` is not inlined on
    // baseline x86-64): adding 1.5·2⁵² drops the fraction bits.
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let k = (x * FRAC_2_PI + ROUNDER) - ROUNDER;
    // fdlibm's three-part π/2: k·PIO2_1 and k·PIO2_2 are exact for |k| < 2²⁰.
    let r = ((x - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T;
    // fdlibm's minimax kernels on |r| ≤ π/4 (error below 2⁻⁵⁸ relative).
    let z = r * r;
    let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
    let c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
    // Rotate (s, c) by k quarter turns without branches: the quadrant of a
    // random angle is unpredictable, and a mispredicted branch costs more than
    // this arithmetic (multiplying by 0 or 1 and adding is exact).
    let quadrant = k as i64;
    let odd = (quadrant & 1) as f64;
    let even = 1.0 - odd;
    let sign = 1.0 - 2.0 * ((quadrant >> 1) & 1) as f64;
    (sign * (s * even + c * odd), sign * (c * even - s * odd))
}

/// [`sin_cos`] of every element, written so that the compiler vectorises it:
/// the quadrant is read from the bits of the rounded value and applied with
/// bit selects and a sign flip instead of integer conversions (which have no
/// packed form on baseline x86-64). Bit-for-bit the same results as
/// [`sin_cos`].
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub(crate) fn sin_cos_n<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    const FRAC_2_PI: f64 = std::f64::consts::FRAC_2_PI;
    const S1: f64 = -1.666_666_666_666_663_243_48e-1;
    const S2: f64 = 8.333_333_333_322_489_461_24e-3;
    const S3: f64 = -1.984_126_982_985_794_931_34e-4;
    const S4: f64 = 2.755_731_370_707_006_767_89e-6;
    const S5: f64 = -2.505_076_025_340_686_341_95e-8;
    const S6: f64 = 1.589_690_995_211_550_102_21e-10;
    const C1: f64 = 4.166_666_666_666_660_190_37e-2;
    const C2: f64 = -1.388_888_888_887_410_957_49e-3;
    const C3: f64 = 2.480_158_728_947_672_941_78e-5;
    const C4: f64 = -2.755_731_435_139_066_330_35e-7;
    const C5: f64 = 2.087_572_321_298_174_827_90e-9;
    const C6: f64 = -1.135_964_755_778_819_482_65e-11;
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
    const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
    const ROUNDER: f64 = 6_755_399_441_055_744.0;
    let mut sin = [0.0; N];
    let mut cos = [0.0; N];
    for i in 0..N {
        let xi = x[i];
        let kr = xi * FRAC_2_PI + ROUNDER;
        let k = kr - ROUNDER;
        let r = ((xi - k * PIO2_1) - k * PIO2_2) - k * PIO2_2T;
        let z = r * r;
        let s = r + r * z * (S1 + z * (S2 + z * (S3 + z * (S4 + z * (S5 + z * S6)))));
        let c = 1.0 - 0.5 * z + z * z * (C1 + z * (C2 + z * (C3 + z * (C4 + z * (C5 + z * C6)))));
        // kr = 1.5·2⁵² + k exactly, so its low mantissa bits are k mod 4.
        let bits = kr.to_bits();
        let odd = 0u64.wrapping_sub(bits & 1); // all ones in odd quadrants
        let flip = (bits & 2) << 62; // the sign bit in quadrants 2 and 3
        let (sb, cb, nsb) = (s.to_bits(), c.to_bits(), (-s).to_bits());
        sin[i] = f64::from_bits(((sb & !odd) | (cb & odd)) ^ flip);
        cos[i] = f64::from_bits(((cb & !odd) | (nsb & odd)) ^ flip);
    }
    (sin, cos)
}

#[cfg(test)]
mod tests {
    use super::{sin_cos, sin_cos_n};

    #[test]
    fn vector_sin_cos_is_bitwise_the_scalar_one() {
        let xs: [f64; 12] = [
            0.0, -0.0, 0.3, -0.3, 1.0, 2.5, -2.5, 3.9, -3.9, 7.0, -1e3, 1e4,
        ];
        let (s, c) = sin_cos_n(&xs);
        for (k, &x) in xs.iter().enumerate() {
            let (s1, c1) = sin_cos(x);
            assert_eq!(
                (s[k].to_bits(), c[k].to_bits()),
                (s1.to_bits(), c1.to_bits()),
                "{x}"
            );
        }
        let (s, c) = sin_cos_n(&[f64::NAN, f64::INFINITY]);
        assert!(s.iter().chain(&c).all(|v| v.is_nan()));
    }

    #[test]
    fn fast_sin_cos_matches_libm() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = -40.0 + 80.0 * i as f64 / n as f64;
            let (s, c) = sin_cos(x);
            worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
        }
        assert!(worst < 1e-15, "worst error {worst}");
        for x in [
            0.0,
            std::f64::consts::FRAC_PI_4,
            std::f64::consts::FRAC_PI_2,
            -3.0,
            1e4,
        ] {
            let (s, c) = sin_cos(x);
            assert!(
                (s - x.sin()).abs() < 1e-12 && (c - x.cos()).abs() < 1e-12,
                "{x}"
            );
        }
        let (s, c) = sin_cos(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
    }
}
