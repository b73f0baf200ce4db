//! Grasp candidates (the Grasp constraint): where a parallel gripper can hold
//! an object, as γ = the object's pose in the tool-centre-point frame.
//!
//! Convention of the TCP frame (the Panda hand's): z points from the hand
//! towards the object (the approach), y is the direction in which the fingers
//! close, the TCP lies between the fingertips.

use hcsp_core::{Pose, Shape};
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// The gripper's geometry, as far as grasp generation needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GripperSpec {
    /// Largest width between the finger pads (m).
    pub max_opening: f64,
    /// Clearance kept between the object and each pad when the fingers are open (m).
    pub pad_clearance: f64,
    /// How deep the TCP goes past the object's near face (m): the fingers hold
    /// this much of the object, and the hand's palm stays clear of it.
    pub depth: f64,
    /// Side grasps are taken this high above the object's centre (m).
    pub side_height: f64,
    /// Azimuths tried around round objects (cylinders, capsules, spheres).
    pub round_azimuths: usize,
}

impl Default for GripperSpec {
    /// The bundled Panda hand (`fixtures/robots/mobile_panda.urdf`): pads 0.08 m
    /// apart when open, palm 0.033 m behind the TCP.
    fn default() -> Self {
        Self {
            max_opening: 0.08,
            pad_clearance: 0.002,
            depth: 0.022,
            side_height: 0.0,
            round_azimuths: 8,
        }
    }
}

impl GripperSpec {
    /// This spec with the opening and depth of `robot`'s own gripper, when its problem file
    /// gives one (`gripper:`); unchanged otherwise.
    pub fn for_robot(&self, robot: &hcsp_core::Robot) -> GripperSpec {
        match robot.gripper {
            Some(g) => GripperSpec {
                max_opening: g.max_opening,
                depth: g.depth,
                ..*self
            },
            None => *self,
        }
    }
}

/// A TCP pose in the object's frame from its approach and closing directions.
fn tcp_in_object(approach: Vector3<f64>, closing: Vector3<f64>, position: Vector3<f64>) -> Pose {
    let z = approach.normalize();
    let y = closing.normalize();
    let x = y.cross(&z);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Pose::from_parts(
        Translation3::from(position),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

/// Every grasp of `shape` this gripper can make, as γ (object in TCP frame),
/// in a fixed order. Empty when the object is too wide for the gripper.
pub fn grasp_candidates(shape: &Shape, gripper: &GripperSpec) -> Vec<Pose> {
    let fits = |width: f64| width + 2.0 * gripper.pad_clearance <= gripper.max_opening;
    let mut tcp_poses = Vec::new();
    match *shape {
        Shape::Box {
            half_extents: [hx, hy, hz],
        } => {
            let half = [hx, hy, hz];
            // Top grasps: approach straight down, fingers closing along x or y.
            for (axis, sign) in [(0usize, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
                if fits(2.0 * half[axis]) {
                    let closing = Vector3::ith(axis, sign);
                    let position = Vector3::new(0.0, 0.0, hz - gripper.depth.min(hz));
                    tcp_poses.push(tcp_in_object(-Vector3::z(), closing, position));
                }
            }
            // Side grasps: approach along ±x or ±y, fingers closing along the other horizontal axis.
            for (axis, sign) in [(0usize, 1.0), (0, -1.0), (1, 1.0), (1, -1.0)] {
                let other = 1 - axis;
                if !fits(2.0 * half[other]) {
                    continue;
                }
                let approach = Vector3::ith(axis, sign);
                let depth = gripper.depth.min(half[axis]);
                let position =
                    -approach * (half[axis] - depth) + Vector3::z() * gripper.side_height.min(hz);
                for closing_sign in [1.0, -1.0] {
                    tcp_poses.push(tcp_in_object(
                        approach,
                        Vector3::ith(other, closing_sign),
                        position,
                    ));
                }
            }
        }
        Shape::Cylinder {
            radius,
            half_height,
        }
        | Shape::Capsule {
            radius,
            half_height,
        } => {
            let top = if matches!(shape, Shape::Capsule { .. }) {
                half_height + radius
            } else {
                half_height
            };
            let n = gripper.round_azimuths.max(1);
            if fits(2.0 * radius) {
                for k in 0..n {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    let closing = Vector3::new(a.cos(), a.sin(), 0.0);
                    tcp_poses.push(tcp_in_object(
                        -Vector3::z(),
                        closing,
                        Vector3::new(0.0, 0.0, top - gripper.depth.min(top)),
                    ));
                    let approach = Vector3::new(-a.sin(), a.cos(), 0.0);
                    let depth = gripper.depth.min(radius);
                    let position = -approach * (radius - depth)
                        + Vector3::z() * gripper.side_height.min(half_height);
                    tcp_poses.push(tcp_in_object(approach, closing, position));
                }
            }
        }
        Shape::Sphere { radius } => {
            let n = gripper.round_azimuths.max(1);
            if fits(2.0 * radius) {
                for k in 0..n {
                    let a = std::f64::consts::TAU * k as f64 / n as f64;
                    let closing = Vector3::new(a.cos(), a.sin(), 0.0);
                    let depth = gripper.depth.min(radius);
                    tcp_poses.push(tcp_in_object(
                        -Vector3::z(),
                        closing,
                        Vector3::new(0.0, 0.0, radius - depth),
                    ));
                    let approach = Vector3::new(-a.sin(), a.cos(), 0.0);
                    tcp_poses.push(tcp_in_object(
                        approach,
                        closing,
                        -approach * (radius - depth),
                    ));
                }
            }
        }
    }
    tcp_poses.into_iter().map(|p| p.inverse()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn a_box_gets_top_and_side_grasps_that_hold_it_between_the_fingers() {
        let shape = Shape::cuboid(0.07, 0.05, 0.15);
        let g = GripperSpec::default();
        let grasps = grasp_candidates(&shape, &g);
        assert_eq!(grasps.len(), 4 + 8);
        for gamma in &grasps {
            let tcp = gamma.inverse(); // TCP in the object frame
            // The object's centre, seen from the TCP, lies ahead (+z) or at the TCP, and between the pads (|y| small).
            let centre = gamma * Point3::origin();
            assert!(centre.z >= -1e-9, "object behind the TCP: {centre}");
            assert!(centre.y.abs() < 1e-9);
            // The closing direction must span at most the opening.
            let closing = tcp.rotation * Vector3::y();
            let width =
                (closing.x.abs() * 0.07 + closing.y.abs() * 0.05 + closing.z.abs() * 0.15).abs();
            assert!(
                width + 2.0 * g.pad_clearance <= g.max_opening + 1e-9,
                "width {width}"
            );
        }
    }

    #[test]
    fn objects_wider_than_the_gripper_have_no_grasp() {
        assert!(
            grasp_candidates(&Shape::cuboid(0.2, 0.2, 0.2), &GripperSpec::default()).is_empty()
        );
        assert!(
            grasp_candidates(&Shape::Sphere { radius: 0.1 }, &GripperSpec::default()).is_empty()
        );
        assert_eq!(
            grasp_candidates(
                &Shape::Cylinder {
                    radius: 0.03,
                    half_height: 0.1
                },
                &GripperSpec::default()
            )
            .len(),
            16
        );
    }
}
