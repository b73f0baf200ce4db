//! Shapes, poses and robot configurations: the geometric vocabulary shared by
//! every crate.
//!
//! Poses are nalgebra [`Isometry3<f64>`](nalgebra::Isometry3) everywhere above
//! `geom`; `geom` converts them to parry's own types at its boundary.

use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A rigid transform in 3D (world from body, unless a name says otherwise).
pub type Pose = Isometry3<f64>;

/// A collision primitive, in its own frame (centred at the origin; cylinder
/// and capsule axes along local z). Lengths in metres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// An axis-aligned box with the given half extents.
    Box {
        /// Half of the size along x, y and z.
        half_extents: [f64; 3],
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Half of the length along z.
        half_height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius.
        radius: f64,
    },
    /// A capsule along local z: a cylinder of `half_height` capped by hemispheres.
    Capsule {
        /// Radius of the cylinder and of the caps.
        radius: f64,
        /// Half of the length of the cylinder part along z (caps excluded).
        half_height: f64,
    },
}

impl Shape {
    /// The shape grown by `margin` on every side: it contains the Minkowski
    /// sum of the shape with a ball of radius `margin` (a capsule's half
    /// height stays, its caps grow with the radius).
    ///
    /// ```
    /// use hcsp_core::Shape;
    /// let grown = Shape::Sphere { radius: 0.25 }.inflated(0.25);
    /// assert_eq!(grown, Shape::Sphere { radius: 0.5 });
    /// ```
    pub fn inflated(self, margin: f64) -> Shape {
        match self {
            Shape::Box { half_extents: h } => Shape::Box {
                half_extents: h.map(|x| x + margin),
            },
            Shape::Cylinder {
                radius,
                half_height,
            } => Shape::Cylinder {
                radius: radius + margin,
                half_height: half_height + margin,
            },
            Shape::Sphere { radius } => Shape::Sphere {
                radius: radius + margin,
            },
            Shape::Capsule {
                radius,
                half_height,
            } => Shape::Capsule {
                radius: radius + margin,
                half_height,
            },
        }
    }

    /// A box from its full size.
    pub fn cuboid(size_x: f64, size_y: f64, size_z: f64) -> Self {
        Shape::Box {
            half_extents: [size_x / 2.0, size_y / 2.0, size_z / 2.0],
        }
    }

    /// The radius of the smallest sphere about the shape's origin that contains it.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Shape::Box {
                half_extents: [x, y, z],
            } => (x * x + y * y + z * z).sqrt(),
            Shape::Cylinder {
                radius,
                half_height,
            } => radius.hypot(half_height),
            Shape::Sphere { radius } => radius,
            Shape::Capsule {
                radius,
                half_height,
            } => radius + half_height,
        }
    }

    /// Checks that every size lies in the supported range
    /// [[`MIN_SIZE`](crate::input::MIN_SIZE), [`MAX_SIZE`](crate::input::MAX_SIZE)]
    /// (a capsule's half height may be 0), after [`check_sizes`](Self::check_sizes)
    /// has passed. Returns the first field outside it, with its value.
    pub fn check_range(&self) -> Result<(), (&'static str, f64)> {
        use crate::input::{MAX_SIZE, MIN_SIZE};
        let fields: &[(&'static str, f64, f64)] = match self {
            Shape::Box {
                half_extents: [x, y, z],
            } => &[
                ("half_extents.x", *x, MIN_SIZE),
                ("half_extents.y", *y, MIN_SIZE),
                ("half_extents.z", *z, MIN_SIZE),
            ],
            Shape::Cylinder {
                radius,
                half_height,
            } => &[
                ("radius", *radius, MIN_SIZE),
                ("half_height", *half_height, MIN_SIZE),
            ],
            Shape::Sphere { radius } => &[("radius", *radius, MIN_SIZE)],
            Shape::Capsule {
                radius,
                half_height,
            } => &[
                ("radius", *radius, MIN_SIZE),
                ("half_height", *half_height, 0.0),
            ],
        };
        for &(name, v, min) in fields {
            if !(min..=MAX_SIZE).contains(&v) {
                return Err((name, v));
            }
        }
        Ok(())
    }

    /// Checks that every size is finite and positive (a capsule's cylinder
    /// part may have zero length). Returns the name of the first bad field.
    pub fn check_sizes(&self) -> Result<(), &'static str> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        match *self {
            Shape::Box { half_extents } => {
                for (v, name) in
                    half_extents
                        .iter()
                        .zip(["half_extents.x", "half_extents.y", "half_extents.z"])
                {
                    if !positive(*v) {
                        return Err(name);
                    }
                }
                Ok(())
            }
            Shape::Cylinder {
                radius,
                half_height,
            } => {
                if !positive(radius) {
                    Err("radius")
                } else if !positive(half_height) {
                    Err("half_height")
                } else {
                    Ok(())
                }
            }
            Shape::Sphere { radius } => {
                if positive(radius) {
                    Ok(())
                } else {
                    Err("radius")
                }
            }
            Shape::Capsule {
                radius,
                half_height,
            } => {
                if !positive(radius) {
                    Err("radius")
                } else if !(half_height.is_finite() && half_height >= 0.0) {
                    Err("half_height")
                } else {
                    Ok(())
                }
            }
        }
    }

    /// Half extents of the world-axis-aligned box that bounds this shape at `pose`.
    pub fn aabb_half_extents(&self, pose: &Pose) -> Vector3<f64> {
        let r = pose.rotation.to_rotation_matrix();
        let m = r.matrix();
        match *self {
            Shape::Box { half_extents } => {
                let h = Vector3::from(half_extents);
                m.abs() * h
            }
            Shape::Sphere { radius } => Vector3::repeat(radius),
            Shape::Cylinder {
                radius,
                half_height,
            } => {
                // A disc of radius r with unit normal a spans r·sqrt(1 − a_i²) along axis i.
                let a = m.column(2);
                Vector3::from_fn(|i, _| {
                    half_height * a[i].abs() + radius * (1.0 - a[i] * a[i]).max(0.0).sqrt()
                })
            }
            Shape::Capsule {
                radius,
                half_height,
            } => {
                let a = m.column(2);
                Vector3::from_fn(|i, _| half_height * a[i].abs() + radius)
            }
        }
    }

    /// Distance from a point given in the shape's own frame to the shape's
    /// surface (zero on the surface, positive both inside and outside).
    pub fn distance_to_surface(&self, p: &Point3<f64>) -> f64 {
        match *self {
            Shape::Box { half_extents: h } => {
                let q = Vector3::new(p.x.abs() - h[0], p.y.abs() - h[1], p.z.abs() - h[2]);
                let outside = q.map(|v| v.max(0.0)).norm();
                if outside > 0.0 { outside } else { -q.max() }
            }
            Shape::Sphere { radius } => (p.coords.norm() - radius).abs(),
            Shape::Cylinder {
                radius,
                half_height,
            } => {
                let dr = (p.x * p.x + p.y * p.y).sqrt() - radius;
                let dz = p.z.abs() - half_height;
                let outside = (dr.max(0.0).powi(2) + dz.max(0.0).powi(2)).sqrt();
                if outside > 0.0 { outside } else { -dr.max(dz) }
            }
            Shape::Capsule {
                radius,
                half_height,
            } => {
                let z = p.z.clamp(-half_height, half_height);
                ((p - Point3::new(0.0, 0.0, z)).norm() - radius).abs()
            }
        }
    }
}

/// The pose of a holonomic base on the floor: position and heading (yaw, radians).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BasePose {
    /// Position along world x (m).
    pub x: f64,
    /// Position along world y (m).
    pub y: f64,
    /// Heading about world z (rad).
    pub yaw: f64,
}

impl BasePose {
    /// A base pose from its three coordinates.
    pub const fn new(x: f64, y: f64, yaw: f64) -> Self {
        Self { x, y, yaw }
    }

    /// The base frame in the world (on the floor, z up).
    pub fn to_pose(&self) -> Pose {
        Isometry3::new(
            Vector3::new(self.x, self.y, 0.0),
            Vector3::new(0.0, 0.0, self.yaw),
        )
    }
}

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(2.0 * PI) - PI;
    if w <= -PI { w + 2.0 * PI } else { w }
}

/// Number of arm joints. The robots here are a holonomic base carrying a
/// 7-DoF arm; `kin` refuses a robot model with another arm.
pub const ARM_DOF: usize = 7;

/// Number of joints of a whole robot: 3 base joints (x, y, yaw), then the arm.
pub const ROBOT_DOF: usize = 3 + ARM_DOF;

/// Joint positions of the arm (rad), from the shoulder to the wrist.
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ArmConfig(pub [f64; ARM_DOF]);

/// A whole robot configuration q = (base, arm).
#[derive(Clone, Copy, Debug, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Base pose (the three base joints).
    pub base: BasePose,
    /// Arm joint positions.
    pub arm: ArmConfig,
}

impl RobotConfig {
    /// The configuration as the joint vector q, in the order of the robot
    /// model's joints: base x, base y, base yaw, then the arm joints.
    pub fn to_array(&self) -> [f64; ROBOT_DOF] {
        let mut q = [0.0; ROBOT_DOF];
        q[0] = self.base.x;
        q[1] = self.base.y;
        q[2] = self.base.yaw;
        q[3..].copy_from_slice(&self.arm.0);
        q
    }

    /// The configuration from a joint vector in [`to_array`](Self::to_array)'s order.
    pub fn from_array(q: &[f64; ROBOT_DOF]) -> Self {
        let mut arm = [0.0; ARM_DOF];
        arm.copy_from_slice(&q[3..]);
        Self {
            base: BasePose::new(q[0], q[1], q[2]),
            arm: ArmConfig(arm),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    #[test]
    fn inflation_grows_every_shape_by_the_margin() {
        let Shape::Box { half_extents: h } = Shape::Box {
            half_extents: [0.1, 0.2, 0.3],
        }
        .inflated(0.01) else {
            panic!("a box stays a box");
        };
        for (got, want) in h.iter().zip([0.11, 0.21, 0.31]) {
            assert!((got - want).abs() < 1e-12, "{h:?}");
        }
        let c = Shape::Capsule {
            radius: 0.05,
            half_height: 0.2,
        }
        .inflated(0.01);
        assert!((c.bounding_radius() - 0.26).abs() < 1e-12);
        let Shape::Cylinder {
            radius,
            half_height,
        } = Shape::Cylinder {
            radius: 0.1,
            half_height: 0.2,
        }
        .inflated(0.01)
        else {
            panic!("a cylinder stays a cylinder");
        };
        assert!((radius - 0.11).abs() < 1e-12 && (half_height - 0.21).abs() < 1e-12);
        let s = Shape::Sphere { radius: 0.1 }.inflated(0.01);
        assert!((s.bounding_radius() - 0.11).abs() < 1e-12);
    }

    #[test]
    fn wrap_angle_lands_in_half_open_interval() {
        for a in [-7.0, -PI, -1.0, 0.0, 1.0, PI, 7.0, 3.0 * PI] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} wrapped to {w}");
            assert!(((a - w) / (2.0 * PI) - ((a - w) / (2.0 * PI)).round()).abs() < 1e-12);
        }
    }

    #[test]
    fn box_aabb_grows_when_rotated() {
        let s = Shape::cuboid(0.2, 0.1, 0.4);
        let upright = s.aabb_half_extents(&Pose::identity());
        assert!((upright - Vector3::new(0.1, 0.05, 0.2)).norm() < 1e-12);
        let yawed = Pose::from_parts(
            Default::default(),
            UnitQuaternion::from_euler_angles(0.0, 0.0, PI / 2.0),
        );
        let h = s.aabb_half_extents(&yawed);
        assert!((h - Vector3::new(0.05, 0.1, 0.2)).norm() < 1e-12);
    }

    #[test]
    fn cylinder_and_capsule_aabbs() {
        let c = Shape::Cylinder {
            radius: 0.1,
            half_height: 0.5,
        };
        let h = c.aabb_half_extents(&Pose::identity());
        assert!((h - Vector3::new(0.1, 0.1, 0.5)).norm() < 1e-12);
        let lying = Pose::from_parts(
            Default::default(),
            UnitQuaternion::from_euler_angles(PI / 2.0, 0.0, 0.0),
        );
        let h = c.aabb_half_extents(&lying);
        assert!((h - Vector3::new(0.1, 0.5, 0.1)).norm() < 1e-9, "{h}");
        let k = Shape::Capsule {
            radius: 0.1,
            half_height: 0.5,
        };
        let h = k.aabb_half_extents(&Pose::identity());
        assert!((h - Vector3::new(0.1, 0.1, 0.6)).norm() < 1e-12, "{h}");
    }

    #[test]
    fn distance_to_surface_is_zero_on_faces() {
        let b = Shape::cuboid(0.4, 0.4, 0.6);
        assert!(b.distance_to_surface(&Point3::new(0.1, -0.2, 0.3)) < 1e-12);
        assert!((b.distance_to_surface(&Point3::new(0.0, 0.0, 0.0)) - 0.2).abs() < 1e-12);
        assert!((b.distance_to_surface(&Point3::new(0.0, 0.0, 0.5)) - 0.2).abs() < 1e-12);
        let c = Shape::Cylinder {
            radius: 0.2,
            half_height: 0.3,
        };
        assert!(c.distance_to_surface(&Point3::new(0.1, 0.0, 0.3)) < 1e-12);
    }

    #[test]
    fn sizes_must_be_positive() {
        assert_eq!(
            Shape::cuboid(0.1, 0.0, 0.1).check_sizes(),
            Err("half_extents.y")
        );
        assert_eq!(
            Shape::Sphere { radius: f64::NAN }.check_sizes(),
            Err("radius")
        );
        assert!(
            Shape::Capsule {
                radius: 0.1,
                half_height: 0.0
            }
            .check_sizes()
            .is_ok()
        );
    }

    #[test]
    fn config_array_round_trip() {
        let q = RobotConfig {
            base: BasePose::new(1.0, 2.0, 0.5),
            arm: ArmConfig([0.1, 0.2, 0.3, -1.0, 0.5, 1.5, 0.7]),
        };
        assert_eq!(RobotConfig::from_array(&q.to_array()), q);
    }
}
