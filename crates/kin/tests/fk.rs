//! Forward kinematics against poses computed by hand from the Panda's offsets.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::{ArmConfig, BasePose, Pose, RobotConfig, Shape};
use kin::{RobotModel, URDF_CYLINDER_MARGIN};
use nalgebra::{Point3, Vector3};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
use std::path::PathBuf;

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf")
}

fn model() -> RobotModel {
    RobotModel::from_urdf_file(&fixture(), "panda_tcp").unwrap()
}

fn config(base: BasePose, arm: [f64; 7]) -> RobotConfig {
    RobotConfig {
        base,
        arm: ArmConfig(arm),
    }
}

fn close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
    (a - b).norm() < tol
}

/// Pose of `link` relative to panda_link0, from a full FK.
fn in_link0(m: &RobotModel, q: &RobotConfig, link: &str) -> Pose {
    let mut out = vec![Pose::identity(); m.link_count()];
    m.fk(q, &mut out);
    let l0 = out[m.link_index("panda_link0").unwrap()];
    l0.inverse() * out[m.link_index(link).unwrap()]
}

#[test]
fn fixture_has_ten_joints_in_q_order_and_the_panda_limits() {
    let m = model();
    assert_eq!(m.name(), "mobile_panda");
    let names: Vec<&str> = m.joint_names().iter().map(String::as_str).collect();
    assert_eq!(names[..3], ["base_x", "base_y", "base_yaw"]);
    for k in 1..=7 {
        assert_eq!(names[2 + k], format!("panda_joint{k}"));
    }
    assert_eq!(m.lower()[6], -3.0718);
    assert_eq!(m.upper()[6], -0.0698);
    assert_eq!(m.lower()[8], -0.0175);
    assert_eq!(m.upper()[8], 3.7525);
    assert_eq!(m.velocity_limits()[..3], [0.5, 0.5, 1.0]);
    assert_eq!(
        m.velocity_limits()[3..],
        [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61]
    );
    assert_eq!(m.link_names()[m.tcp_link()], "panda_tcp");
    let gripper: Vec<&str> = m
        .gripper_links()
        .iter()
        .map(|&i| m.link_names()[i].as_str())
        .collect();
    for l in [
        "panda_link8",
        "panda_hand",
        "panda_leftfinger",
        "panda_rightfinger",
        "panda_tcp",
    ] {
        assert!(gripper.contains(&l), "{l} not in gripper links {gripper:?}");
    }
    assert!(!gripper.contains(&"panda_link7"));
}

#[test]
fn capsules_written_as_cylinder_and_spheres_are_merged() {
    let m = model();
    let link5 = &m.collision_links()[m.link_index("panda_link5").unwrap()];
    assert_eq!(link5.len(), 2, "{link5:?}");
    assert!(
        link5
            .iter()
            .all(|(s, _)| matches!(s, hcsp_core::Shape::Capsule { .. }))
    );
    let hand = &m.collision_links()[m.link_index("panda_hand").unwrap()];
    assert!(matches!(hand[..], [(hcsp_core::Shape::Box { .. }, _)]));
}

#[test]
fn zero_configuration_matches_hand_computed_flange_and_tcp() {
    let m = model();
    let q = RobotConfig::default();
    // link8 (flange): x = 0.0825 − 0.0825 + 0.088, z = 0.333 + 0.316 + 0.384 − 0.107.
    let flange = in_link0(&m, &q, "panda_link8");
    assert!(
        close(
            &flange.translation.vector,
            &Vector3::new(0.088, 0.0, 0.926),
            1e-9
        ),
        "{flange}"
    );
    // The flange points down.
    assert!(close(
        &(flange.rotation * Vector3::z()),
        &-Vector3::z(),
        1e-9
    ));
    // The tcp is 0.1034 m further along the flange axis.
    let tcp = in_link0(&m, &q, "panda_tcp");
    assert!(
        close(
            &tcp.translation.vector,
            &Vector3::new(0.088, 0.0, 0.926 - 0.1034),
            1e-9
        ),
        "{tcp}"
    );
    // The hand is turned −45° about the flange axis: its x axis is the
    // flange's x rotated by −π/4 about the (downward) z.
    let hand_x = in_link0(&m, &q, "panda_hand").rotation * Vector3::x();
    let flange_x = flange.rotation * Vector3::x();
    assert!((hand_x.dot(&flange_x) - FRAC_PI_4.cos()).abs() < 1e-9);
    // World: link0 is mounted at (0.15, 0, 0.2) on the base.
    let world_tcp = m.tcp_pose(&q);
    assert!(close(
        &world_tcp.translation.vector,
        &Vector3::new(0.238, 0.0, 0.2 + 0.8226),
        1e-9
    ));
}

#[test]
fn elbow_bent_ninety_degrees_matches_hand_computation() {
    // q4 = −π/2 turns everything distal about the elbow axis (−y through
    // (0.0825, 0, 0.649)) so the forearm points along +x: wrist at
    // (0.0825 + 0.384, 0, 0.649 + 0.0825), flange 0.088 back down and 0.107
    // back along −x, tcp 0.1034 further along −x.
    let m = model();
    let q = config(
        BasePose::default(),
        [0.0, 0.0, 0.0, -FRAC_PI_2, 0.0, 0.0, 0.0],
    );
    let wrist = in_link0(&m, &q, "panda_link5");
    assert!(
        close(
            &wrist.translation.vector,
            &Vector3::new(0.4665, 0.0, 0.7315),
            1e-9
        ),
        "{wrist}"
    );
    let tcp = in_link0(&m, &q, "panda_tcp");
    assert!(close(
        &tcp.translation.vector,
        &Vector3::new(0.4665 - 0.107 - 0.1034, 0.0, 0.7315 - 0.088),
        1e-9
    ));
    assert!(close(&(tcp.rotation * Vector3::z()), &-Vector3::x(), 1e-9));
}

#[test]
fn base_pose_moves_the_whole_robot_rigidly() {
    let m = model();
    let base = BasePose::new(1.0, 2.0, FRAC_PI_2);
    let q = config(base, [0.0; 7]);
    let tcp = m.tcp_pose(&q);
    // Yaw π/2 turns (0.238, 0, 1.0226) into (0, 0.238, 1.0226).
    assert!(
        close(
            &tcp.translation.vector,
            &Vector3::new(1.0, 2.238, 1.0226),
            1e-9
        ),
        "{tcp}"
    );
    // Every link: world pose = base pose · pose with the base at the origin.
    let arm = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, -0.6];
    let mut at_origin = vec![Pose::identity(); m.link_count()];
    let mut moved = vec![Pose::identity(); m.link_count()];
    m.fk(&config(BasePose::default(), arm), &mut at_origin);
    m.fk(&config(base, arm), &mut moved);
    // (The world link and the two prismatic links do not follow the yaw.)
    let first = m.link_index("base_link").unwrap();
    for (a, b) in at_origin.iter().zip(&moved).skip(first) {
        let expect = base.to_pose() * a;
        assert!((expect.translation.vector - b.translation.vector).norm() < 1e-9);
        assert!(expect.rotation.angle_to(&b.rotation) < 1e-9);
    }
}

#[test]
fn joint1_turns_the_tcp_about_the_vertical_axis() {
    let m = model();
    let tcp = in_link0(
        &m,
        &config(
            BasePose::default(),
            [FRAC_PI_2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ),
        "panda_tcp",
    );
    assert!(close(
        &tcp.translation.vector,
        &Vector3::new(0.0, 0.088, 0.8226),
        1e-9
    ));
}

#[test]
fn tcp_pose_agrees_with_full_fk_and_arm_tcp_pose() {
    let m = model();
    let q = config(
        BasePose::new(-0.4, 0.7, 2.5),
        [1.0, 0.7, -0.3, -1.2, 2.0, 0.5, 1.4],
    );
    let mut out = vec![Pose::identity(); m.link_count()];
    m.fk(&q, &mut out);
    let a = out[m.tcp_link()];
    let b = m.tcp_pose(&q);
    let c = q.base.to_pose() * m.arm_tcp_pose(&q.arm);
    for p in [b, c] {
        assert!((a.translation.vector - p.translation.vector).norm() < 1e-9);
        assert!(a.rotation.angle_to(&p.rotation) < 1e-9);
    }
    // The base box stands on the floor below the arm.
    let base_link = out[m.link_index("base_link").unwrap()];
    assert!(close(
        &base_link.translation.vector,
        &Vector3::new(-0.4, 0.7, 0.0),
        1e-12
    ));
    let _ = Point3::<f64>::origin();
}

#[test]
fn cylinders_grow_by_bullets_margin_and_urdf_capsules_do_not() {
    let m = URDF_CYLINDER_MARGIN;
    // The arm capsules (cylinder + end spheres in the URDF) grow in radius only.
    let model = model();
    let link5 = &model.collision_links()[model.link_index("panda_link5").unwrap()];
    let radii: Vec<(f64, f64)> = link5
        .iter()
        .map(|(s, _)| match *s {
            Shape::Capsule {
                radius,
                half_height,
            } => (radius, half_height),
            ref other => panic!("{other:?}"),
        })
        .collect();
    assert_eq!(radii, [(0.065 + m, 0.05), (0.03 + m, 0.07)]);
    // A cylinder without end spheres grows in radius and half length; a URDF
    // capsule and a box stay as written.
    let text = std::fs::read_to_string(fixture()).unwrap().replacen(
        r#"<geometry><box size="0.07 0.21 0.07"/></geometry>
    </collision>"#,
        r#"<geometry><box size="0.07 0.21 0.07"/></geometry>
    </collision>
    <collision><geometry><cylinder radius="0.02" length="0.1"/></geometry></collision>
    <collision><geometry><capsule radius="0.02" length="0.1"/></geometry></collision>"#,
        1,
    );
    let model = RobotModel::from_urdf_str(&text, "panda_tcp", "test.urdf").unwrap();
    let hand = &model.collision_links()[model.link_index("panda_hand").unwrap()];
    let shapes: Vec<Shape> = hand.iter().map(|(s, _)| *s).collect();
    assert_eq!(
        shapes,
        [
            Shape::cuboid(0.07, 0.21, 0.07),
            Shape::Cylinder {
                radius: 0.02 + m,
                half_height: 0.05 + m
            },
            Shape::Capsule {
                radius: 0.02,
                half_height: 0.05
            },
        ]
    );
}
