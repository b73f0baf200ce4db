//! The optimised forward kinematics against a straightforward reference: the
//! URDF read here with urdf-rs and every joint composed as an `Isometry3`
//! (`parent · origin · motion(q)`), nothing precomputed or specialised.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::{ArmConfig, BasePose, Pose, RobotConfig};
use kin::RobotModel;
use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::path::PathBuf;
use urdf_rs::JointType;

fn fixture(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/robots")
        .join(file)
}

/// World pose of every link by name, composing joints one by one.
fn reference_fk(robot: &urdf_rs::Robot, moving: &[String], q: &[f64; 10]) -> HashMap<String, Pose> {
    let mut poses: HashMap<String, Pose> = HashMap::new();
    let children: Vec<&str> = robot.joints.iter().map(|j| j.child.link.as_str()).collect();
    for l in &robot.links {
        if !children.contains(&l.name.as_str()) {
            poses.insert(l.name.clone(), Pose::identity());
        }
    }
    // Repeat until every link is placed (joints may be listed in any order).
    while poses.len() < robot.links.len() {
        for j in &robot.joints {
            if poses.contains_key(&j.child.link) {
                continue;
            }
            let Some(parent) = poses.get(&j.parent.link).copied() else {
                continue;
            };
            let [x, y, z] = j.origin.xyz.0;
            let [r, p, w] = j.origin.rpy.0;
            let origin = Pose::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_euler_angles(r, p, w),
            );
            let axis = Vector3::from(j.axis.xyz.0);
            let motion = match moving.iter().position(|n| *n == j.name) {
                None => Pose::identity(),
                Some(k) => match j.joint_type {
                    JointType::Prismatic => Pose::from_parts(
                        Translation3::from(axis.normalize() * q[k]),
                        UnitQuaternion::identity(),
                    ),
                    _ => Pose::from_parts(
                        Translation3::identity(),
                        UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), q[k]),
                    ),
                },
            };
            poses.insert(j.child.link.clone(), parent * origin * motion);
        }
    }
    poses
}

#[test]
fn optimised_fk_equals_joint_by_joint_composition() {
    fk_equals_reference("mobile_panda.urdf", "panda_tcp", "panda_joint");
}

#[test]
fn optimised_fk_equals_joint_by_joint_composition_for_the_iiwa() {
    fk_equals_reference("mobile_iiwa14.urdf", "iiwa_tcp", "iiwa_joint_");
}

/// `arm_joint` is the arm joints' names without their number (1..7).
fn fk_equals_reference(file: &str, tcp: &str, arm_joint: &str) {
    let path = fixture(file);
    let robot = urdf_rs::read_file(&path).unwrap();
    let m = RobotModel::from_urdf_file(&path, tcp).unwrap();
    // The moving joints in q order, as the model found them (base x, y, yaw, then the arm).
    let moving: Vec<String> = ["base_x", "base_y", "base_yaw"]
        .map(String::from)
        .into_iter()
        .chain((1..=7).map(|k| format!("{arm_joint}{k}")))
        .collect();
    assert_eq!(m.joint_names().to_vec(), moving, "{file}");
    let (lo, hi) = (m.arm_lower(), m.arm_upper());
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let mut out = vec![Pose::identity(); m.link_count()];
    let mut worst: f64 = 0.0;
    for n in 0..2000 {
        // Arm inside and (every 4th) well outside the limits, base anywhere,
        // yaw over several turns: FK itself does not care about limits.
        let wide = if n % 4 == 0 { 3.0 } else { 0.0 };
        let cfg = RobotConfig {
            base: BasePose::new(
                rng.random_range(-10.0..10.0),
                rng.random_range(-10.0..10.0),
                rng.random_range(-20.0..20.0),
            ),
            arm: ArmConfig(std::array::from_fn(|k| {
                rng.random_range(lo[k] - wide..hi[k] + wide)
            })),
        };
        m.fk(&cfg, &mut out);
        let reference = reference_fk(&robot, &moving, &cfg.to_array());
        for (i, name) in m.link_names().iter().enumerate() {
            let r = reference[name];
            let dt = (out[i].translation.vector - r.translation.vector).amax();
            // Compare rotations as matrices (q and −q are the same rotation).
            let dr = (out[i].rotation.to_rotation_matrix().matrix()
                - r.rotation.to_rotation_matrix().matrix())
            .amax();
            worst = worst.max(dt).max(dr);
            assert!(
                dt < 1e-12 && dr < 1e-12,
                "{file}: {name} at {cfg:?}: {dt:e} m, {dr:e}"
            );
            // The output quaternion is unit (the contract of `Pose`).
            assert!((out[i].rotation.quaternion().norm() - 1.0).abs() < 1e-12);
        }
        let tcp = m.tcp_pose(&cfg);
        assert!((tcp.translation.vector - out[m.tcp_link()].translation.vector).amax() < 1e-12);
        assert!(tcp.rotation.angle_to(&out[m.tcp_link()].rotation) < 1e-9);
    }
    println!("worst difference from the reference: {worst:e}");
}
