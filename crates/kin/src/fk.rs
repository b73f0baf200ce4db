//! Forward kinematics compiled for speed: one precomputed step per link, and
//! the scalar quaternion arithmetic the steps run on.
//!
//! Why not compose `Isometry3`s per link: nalgebra's generic composition
//! moves whole poses around and cannot skip what a joint does not need (a pure
//! translation origin, a rotation about z, a base joint whose parent is known
//! to be unrotated). Each step here does only its own work, on plain `f64`s
//! that stay in registers, and writes one `Pose` at the end.

use crate::chain::{LinkData, Motion, OriginKind};
use crate::trig::sin_cos_n;
use hcsp_core::{Pose, ROBOT_DOF};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};

/// Number of revolute joints (base yaw + 7 arm joints): q[2..10].
pub(crate) const REVOLUTE: usize = ROBOT_DOF - 2;

/// A unit quaternion `w + x i + y j + z k`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Quat {
    pub(crate) w: f64,
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

impl Quat {
    pub(crate) const IDENTITY: Quat = Quat {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    pub(crate) fn from_unit(q: &UnitQuaternion<f64>) -> Self {
        let q = q.quaternion();
        Quat {
            w: q.w,
            x: q.i,
            y: q.j,
            z: q.k,
        }
    }

    /// The Hamilton product `self · o`.
    #[inline(always)]
    pub(crate) fn mul(&self, o: &Quat) -> Quat {
        let (a, b) = (self, o);
        Quat {
            w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        }
    }

    /// `self · (c + s k)`: a rotation about local z by the angle whose half
    /// has sine `s` and cosine `c` (half the products of a general one).
    #[inline(always)]
    pub(crate) fn mul_z(&self, s: f64, c: f64) -> Quat {
        Quat {
            w: self.w * c - self.z * s,
            x: self.x * c + self.y * s,
            y: self.y * c - self.x * s,
            z: self.z * c + self.w * s,
        }
    }

    /// `self · (c + s a)` for a unit axis `a`.
    #[inline(always)]
    pub(crate) fn mul_axis(&self, a: &[f64; 3], s: f64, c: f64) -> Quat {
        self.mul(&Quat {
            w: c,
            x: s * a[0],
            y: s * a[1],
            z: s * a[2],
        })
    }

    /// The local z axis rotated by this (unit) quaternion: the third column
    /// of its rotation matrix.
    #[inline(always)]
    pub(crate) fn z_axis(&self) -> [f64; 3] {
        let (w, x, y, z) = (self.w, self.x, self.y, self.z);
        [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ]
    }

    /// The conjugate (the inverse of a unit quaternion).
    #[inline(always)]
    pub(crate) fn conj(&self) -> Quat {
        Quat {
            w: self.w,
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }

    /// The vector `v` rotated by this (unit) quaternion:
    /// `v + w t + u × t` with `t = 2 u × v`.
    #[inline(always)]
    pub(crate) fn rotate(&self, v: &[f64; 3]) -> [f64; 3] {
        let (x, y, z) = (self.x, self.y, self.z);
        let tx = 2.0 * (y * v[2] - z * v[1]);
        let ty = 2.0 * (z * v[0] - x * v[2]);
        let tz = 2.0 * (x * v[1] - y * v[0]);
        [
            v[0] + self.w * tx + (y * tz - z * ty),
            v[1] + self.w * ty + (z * tx - x * tz),
            v[2] + self.w * tz + (x * ty - y * tx),
        ]
    }
}

/// A rigid transform as a unit quaternion and a translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Frame {
    pub(crate) q: Quat,
    pub(crate) t: [f64; 3],
}

impl Frame {
    pub(crate) const IDENTITY: Frame = Frame {
        q: Quat::IDENTITY,
        t: [0.0; 3],
    };

    pub(crate) fn from_pose(p: &Pose) -> Self {
        let v = &p.translation.vector;
        Frame {
            q: Quat::from_unit(&p.rotation),
            t: [v.x, v.y, v.z],
        }
    }

    #[inline(always)]
    pub(crate) fn to_pose(self) -> Pose {
        let q = self.q;
        Pose::from_parts(
            Translation3::new(self.t[0], self.t[1], self.t[2]),
            UnitQuaternion::new_unchecked(Quaternion::new(q.w, q.x, q.y, q.z)),
        )
    }

    /// `self · o`.
    #[inline(always)]
    pub(crate) fn compose(&self, o: &Frame) -> Frame {
        Frame {
            q: self.q.mul(&o.q),
            t: self.apply(&o.t),
        }
    }

    /// `t + R v`: a point given in this frame, in the outer frame.
    #[inline(always)]
    pub(crate) fn apply(&self, v: &[f64; 3]) -> [f64; 3] {
        let r = self.q.rotate(v);
        [self.t[0] + r[0], self.t[1] + r[1], self.t[2] + r[2]]
    }
}

/// What one link's step computes from its parent's frame `P`.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Op {
    /// The root: the identity.
    Root,
    /// Base x or y: `P` translated by `q[index] · axis`. Only for the two
    /// prismatic base joints, whose parents are unrotated with identity
    /// origins (checked when the URDF is read), so the axis is in world axes.
    BaseSlide { index: usize, axis: [f64; 3] },
    /// Base yaw: `P`'s translation, rotation `(c, s · axis)` (parent
    /// unrotated, identity origin: checked when the URDF is read).
    BaseTurn { axis: [f64; 3] },
    /// A fixed joint whose origin is a pure translation: `(P.q, P · t)`.
    FixedTranslation { t: [f64; 3] },
    /// A fixed joint whose origin is a pure rotation: `(P.q · r, P.t)`.
    FixedRotation { r: Quat },
    /// A fixed joint: `P · (r, t)`.
    Fixed { r: Quat, t: [f64; 3] },
    /// A revolute joint about local z after an origin `(r, t)`; `rotated` and
    /// `moved` say whether `r`, `t` are not the identity (they are skipped
    /// when not). `joint` indexes the half-angle sines: q[2 + joint].
    RevoluteZ {
        joint: usize,
        rotated: bool,
        moved: bool,
        r: Quat,
        t: [f64; 3],
    },
    /// A revolute joint about a unit `axis` after an origin `(r, t)`.
    Revolute {
        joint: usize,
        axis: [f64; 3],
        r: Quat,
        t: [f64; 3],
    },
}

/// One link's step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Step {
    /// The parent link's index, or `None` when it is the link just before
    /// (whose frame is still in registers: no store-to-load round trip).
    pub(crate) parent: Option<usize>,
    pub(crate) op: Op,
}

/// The steps for `links` (parents-first), one per link.
pub(crate) fn compile(links: &[LinkData]) -> Vec<Step> {
    links
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let parent = l.parent.filter(|&p| p + 1 != i);
            let r = Quat::from_unit(&l.origin.rotation);
            let v = &l.origin.translation.vector;
            let t = [v.x, v.y, v.z];
            let op = match (l.parent, l.motion) {
                (None, _) => Op::Root,
                (Some(_), Motion::Fixed) => match l.local_kind {
                    OriginKind::Identity => Op::FixedTranslation { t: [0.0; 3] },
                    OriginKind::Translation => Op::FixedTranslation { t },
                    OriginKind::Rotation => Op::FixedRotation { r },
                    OriginKind::Full => Op::Fixed { r, t },
                },
                (Some(_), Motion::Prismatic { index, axis }) => Op::BaseSlide {
                    index,
                    axis: [axis.x, axis.y, axis.z],
                },
                (Some(_), Motion::Revolute { index: 2, axis }) => Op::BaseTurn {
                    axis: [axis.x, axis.y, axis.z],
                },
                (Some(_), Motion::RevoluteZ { index: 2 }) => Op::BaseTurn {
                    axis: [0.0, 0.0, 1.0],
                },
                (Some(_), Motion::RevoluteZ { index }) => Op::RevoluteZ {
                    joint: index - 2,
                    rotated: r != Quat::IDENTITY,
                    moved: t != [0.0; 3],
                    r,
                    t,
                },
                (Some(_), Motion::Revolute { index, axis }) => Op::Revolute {
                    joint: index - 2,
                    axis: [axis.x, axis.y, axis.z],
                    r,
                    t,
                },
            };
            Step { parent, op }
        })
        .collect()
}

/// Half-angle sines and cosines of the revolute joints q[2..10].
#[inline(always)]
pub(crate) fn half_angles(q: &[f64; ROBOT_DOF]) -> ([f64; REVOLUTE], [f64; REVOLUTE]) {
    let half: [f64; REVOLUTE] = std::array::from_fn(|k| 0.5 * q[k + 2]);
    sin_cos_n(&half)
}

/// One step: the link's frame from its parent's frame `p`.
#[inline(always)]
pub(crate) fn apply(
    op: &Op,
    p: &Frame,
    q: &[f64; ROBOT_DOF],
    s: &[f64; REVOLUTE],
    c: &[f64; REVOLUTE],
) -> Frame {
    match op {
        Op::Root => Frame::IDENTITY,
        Op::BaseSlide { index, axis } => {
            let d = q[*index];
            Frame {
                q: p.q,
                t: [
                    p.t[0] + d * axis[0],
                    p.t[1] + d * axis[1],
                    p.t[2] + d * axis[2],
                ],
            }
        }
        Op::BaseTurn { axis } => Frame {
            q: Quat {
                w: c[0],
                x: s[0] * axis[0],
                y: s[0] * axis[1],
                z: s[0] * axis[2],
            },
            t: p.t,
        },
        Op::FixedTranslation { t } => Frame {
            q: p.q,
            t: p.apply(t),
        },
        Op::FixedRotation { r } => Frame {
            q: p.q.mul(r),
            t: p.t,
        },
        Op::Fixed { r, t } => Frame {
            q: p.q.mul(r),
            t: p.apply(t),
        },
        Op::RevoluteZ {
            joint,
            rotated,
            moved,
            r,
            t,
        } => {
            let (s, c) = (s[*joint], c[*joint]);
            // The local rotation r · Rz does not depend on the parent, so it
            // is computed off the critical path of the chain.
            let q = if *rotated {
                p.q.mul(&r.mul_z(s, c))
            } else {
                p.q.mul_z(s, c)
            };
            let t = if *moved { p.apply(t) } else { p.t };
            Frame { q, t }
        }
        Op::Revolute { joint, axis, r, t } => Frame {
            q: p.q.mul(&r.mul_axis(axis, s[*joint], c[*joint])),
            t: p.apply(t),
        },
    }
}
