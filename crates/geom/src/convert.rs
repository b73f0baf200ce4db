//! The boundary between the planner's types and parry's: poses (nalgebra f64 → parry f32) and
//! shapes (hcsp-core [`Shape`] → a parry primitive), plus the narrow-phase tests on them.
//!
//! parry3d's f32 build was chosen by benchmark (docs/PERFORMANCE.md): an f32 ulp at 10 m is
//! ~1 µm, far below the planner's 1 mm tolerances.

use crate::error::GeomError;
use hcsp_core::{Pose, Shape};
use nalgebra::Isometry3;
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose as PPose, Rotation, Vector};
use parry3d::query;
use parry3d::shape::{Ball, Capsule, Cuboid, Cylinder, SupportMap};

/// Converts a planner pose to parry's pose (one cast to f32).
#[inline]
pub(crate) fn to_parry(pose: &Pose) -> PPose {
    let iso: Isometry3<f32> = pose.cast();
    PPose::from(iso)
}

/// Checks that a pose is finite (a NaN pose would make every AABB test fail, i.e. "free").
pub(crate) fn check_pose(pose: &Pose, item: impl FnOnce() -> String) -> Result<(), GeomError> {
    let finite = pose.translation.vector.iter().all(|v| v.is_finite())
        && pose.rotation.coords.iter().all(|v| v.is_finite());
    if finite {
        Ok(())
    } else {
        Err(GeomError::NonFinitePose { item: item() })
    }
}

/// A convex parry primitive. Kept as a closed enum (not `dyn Shape`) so the narrow phase can pick
/// the specialised pair test without parry's run-time downcasts.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Prim {
    Cuboid(Cuboid),
    Ball(Ball),
    Capsule(Capsule),
    Cylinder(Cylinder),
}

/// A primitive with the pose of the parry shape in the frame of its owner (link, object, world).
///
/// parry's cylinder axis is y while hcsp-core's is z; the fix-up rotation is folded into `local`
/// once here, so no query ever has to think about it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LocalPrim {
    pub(crate) prim: Prim,
    pub(crate) local: PPose,
}

impl LocalPrim {
    /// Builds the parry primitive for `shape` placed at `pose` in its owner's frame, checking the
    /// shape's sizes and the pose.
    pub(crate) fn new(
        shape: &Shape,
        pose: &Pose,
        item: impl Fn() -> String,
    ) -> Result<Self, GeomError> {
        shape
            .check_sizes()
            .map_err(|field| GeomError::InvalidShape {
                item: item(),
                field,
            })?;
        check_pose(pose, &item)?;
        Ok(Self::build(shape, to_parry(pose)))
    }

    /// Builds the parry primitive without checks (for shapes checked earlier; no allocation).
    #[inline]
    pub(crate) fn build(shape: &Shape, local: PPose) -> Self {
        match *shape {
            Shape::Box { half_extents: h } => LocalPrim {
                prim: Prim::Cuboid(Cuboid::new(Vector::new(
                    h[0] as f32,
                    h[1] as f32,
                    h[2] as f32,
                ))),
                local,
            },
            Shape::Sphere { radius } => LocalPrim {
                prim: Prim::Ball(Ball::new(radius as f32)),
                local,
            },
            Shape::Capsule {
                radius,
                half_height,
            } => LocalPrim {
                prim: Prim::Capsule(Capsule::new_z(half_height as f32, radius as f32)),
                local,
            },
            Shape::Cylinder {
                radius,
                half_height,
            } => LocalPrim {
                prim: Prim::Cylinder(Cylinder::new(half_height as f32, radius as f32)),
                // Rotating +90° about x maps parry's y axis onto our z axis.
                local: local
                    * PPose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2)),
            },
        }
    }
}

impl Prim {
    /// The world AABB of this primitive at `pose`.
    #[inline]
    pub(crate) fn aabb(&self, pose: &PPose) -> Aabb {
        match self {
            Prim::Cuboid(s) => s.aabb(pose),
            Prim::Ball(s) => s.aabb(pose),
            Prim::Capsule(s) => s.aabb(pose),
            Prim::Cylinder(s) => {
                // Closed form (parry's generic one makes six support-map calls): a disc of radius r
                // with unit normal a spans r·sqrt(1 − a_i²) along axis i.
                let a = pose.rotation * Vector::Y;
                let h = a.abs() * s.half_height
                    + (Vector::ONE - a * a).max(Vector::ZERO).map(f32::sqrt) * s.radius;
                Aabb::new(pose.translation - h, pose.translation + h)
            }
        }
    }

    /// This primitive grown by `d` in every direction: it contains every point within `d` of
    /// the original (a box grows its half extents, the round shapes their radius and a
    /// cylinder also its half height), so a shape that misses it is more than `d` away.
    #[inline]
    pub(crate) fn grown(&self, d: f32) -> Prim {
        match self {
            Prim::Cuboid(s) => Prim::Cuboid(Cuboid::new(s.half_extents + Vector::splat(d))),
            Prim::Ball(s) => Prim::Ball(Ball::new(s.radius + d)),
            Prim::Capsule(s) => Prim::Capsule(Capsule::new(s.segment.a, s.segment.b, s.radius + d)),
            Prim::Cylinder(s) => Prim::Cylinder(Cylinder::new(s.half_height + d, s.radius + d)),
        }
    }

    fn support_map(&self) -> &dyn SupportMap {
        match self {
            Prim::Cuboid(s) => s,
            Prim::Ball(s) => s,
            Prim::Capsule(s) => s,
            Prim::Cylinder(s) => s,
        }
    }

    fn as_shape(&self) -> &dyn parry3d::shape::Shape {
        match self {
            Prim::Cuboid(s) => s,
            Prim::Ball(s) => s,
            Prim::Capsule(s) => s,
            Prim::Cylinder(s) => s,
        }
    }
}

/// `aabb` grown by `d` on every side.
#[inline]
pub(crate) fn grown_aabb(aabb: &Aabb, d: f32) -> Aabb {
    Aabb::new(aabb.mins - Vector::splat(d), aabb.maxs + Vector::splat(d))
}

/// Whether two primitives at world poses overlap or touch (the robot rule: any touch collides).
#[inline]
pub(crate) fn intersects(p1: &PPose, a: &Prim, p2: &PPose, b: &Prim) -> bool {
    let pos12 = p1.inv_mul(p2);
    match (a, b) {
        (Prim::Cuboid(c1), Prim::Cuboid(c2)) => {
            query::details::intersection_test_cuboid_cuboid(&pos12, c1, c2)
        }
        (Prim::Ball(b1), Prim::Ball(b2)) => {
            query::details::intersection_test_ball_ball(pos12.translation, b1, b2)
        }
        _ => query::details::intersection_test_support_map_support_map(
            &pos12,
            a.support_map(),
            b.support_map(),
        ),
    }
}

/// Whether two primitives penetrate by more than `tolerance` (the object rule: resting contact
/// and penetration up to `tolerance` are allowed). Runs the cheap boolean test first, so only
/// touching pairs pay for the penetration depth.
pub(crate) fn penetrates(p1: &PPose, a: &Prim, p2: &PPose, b: &Prim, tolerance: f32) -> bool {
    if !intersects(p1, a, p2, b) {
        return false;
    }
    match query::contact(p1, a.as_shape(), p2, b.as_shape(), 0.0) {
        Ok(Some(c)) => c.dist < -tolerance,
        Ok(None) => false,
        // Never happens for convex primitives; being conservative costs nothing.
        Err(_) => true,
    }
}

/// An empty AABB (merging anything into it yields that thing; intersects nothing).
#[inline]
pub(crate) fn empty_aabb() -> Aabb {
    Aabb::new_invalid()
}

/// Whether two AABBs overlap (touching counts, as in parry).
#[inline]
pub(crate) fn aabbs_overlap(a: &Aabb, b: &Aabb) -> bool {
    a.mins.x <= b.maxs.x
        && b.mins.x <= a.maxs.x
        && a.mins.y <= b.maxs.y
        && b.mins.y <= a.maxs.y
        && a.mins.z <= b.maxs.z
        && b.mins.z <= a.maxs.z
}

/// Grows `acc` to contain `b`.
#[inline]
pub(crate) fn merge(acc: &mut Aabb, b: &Aabb) {
    acc.mins = acc.mins.min(b.mins);
    acc.maxs = acc.maxs.max(b.maxs);
}

/// Whether an AABB has finite corners (a NaN pose from upstream makes it non-finite).
#[inline]
pub(crate) fn aabb_is_finite(a: &Aabb) -> bool {
    a.mins.is_finite() && a.maxs.is_finite()
}
