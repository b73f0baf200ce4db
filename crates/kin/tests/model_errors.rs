//! Bad URDFs are refused with errors that name the file and the item.

#![allow(clippy::unwrap_used)] // tests may unwrap

use kin::{ModelError, RobotModel};
use std::path::{Path, PathBuf};

fn fixture_text() -> String {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
    std::fs::read_to_string(path).unwrap()
}

fn load(text: &str, tcp: &str) -> ModelError {
    RobotModel::from_urdf_str(text, tcp, "test.urdf").unwrap_err()
}

#[test]
fn fixture_loads() {
    let m = RobotModel::from_urdf_str(&fixture_text(), "panda_tcp", "mobile_panda.urdf").unwrap();
    assert_eq!(m.link_count(), 17);
}

#[test]
fn missing_file() {
    let err =
        RobotModel::from_urdf_file(Path::new("/nonexistent/robot.urdf"), "panda_tcp").unwrap_err();
    assert!(matches!(err, ModelError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("/nonexistent/robot.urdf"), "{err}");
}

#[test]
fn not_xml() {
    let err = load("this is not <xml", "panda_tcp");
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
    assert!(err.to_string().starts_with("test.urdf:"), "{err}");
}

#[test]
fn wrong_joint_kind() {
    // The first arm joint made prismatic.
    let text = fixture_text().replacen(
        r#"<joint name="panda_joint1" type="revolute">"#,
        r#"<joint name="panda_joint1" type="prismatic">"#,
        1,
    );
    let err = load(&text, "panda_tcp");
    match &err {
        ModelError::JointKind {
            joint, position, ..
        } => {
            assert_eq!(joint, "panda_joint1");
            assert_eq!(*position, 3);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("panda_joint1"), "{err}");
}

#[test]
fn base_joint_along_the_wrong_axis() {
    let text = fixture_text().replacen(r#"<axis xyz="1 0 0"/>"#, r#"<axis xyz="0 1 0"/>"#, 1);
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::JointKind { joint, .. } if joint == "base_x"),
        "{err:?}"
    );
}

#[test]
fn wrong_joint_count() {
    // Joint 7 frozen: 9 moving joints.
    let text = fixture_text().replacen(
        r#"<joint name="panda_joint7" type="revolute">"#,
        r#"<joint name="panda_joint7" type="fixed">"#,
        1,
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(err, ModelError::JointCount { found: 9, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("found 9"), "{err}");
}

#[test]
fn unknown_tcp_link() {
    let err = load(&fixture_text(), "no_such_link");
    assert!(
        matches!(&err, ModelError::UnknownTcpLink { link, .. } if link == "no_such_link"),
        "{err:?}"
    );
}

#[test]
fn tcp_before_the_last_arm_joint() {
    let err = load(&fixture_text(), "panda_link4");
    assert!(matches!(err, ModelError::TcpNotOnGripper { .. }), "{err:?}");
}

#[test]
fn mesh_geometry() {
    let text = fixture_text().replacen(
        r#"<geometry><box size="0.07 0.21 0.07"/></geometry>
    </collision>"#,
        r#"<geometry><mesh filename="package://franka_description/meshes/collision/hand.stl"/></geometry>
    </collision>"#,
        1,
    );
    assert_ne!(
        text,
        fixture_text(),
        "the replacement must hit the hand's collision box"
    );
    let err = load(&text, "panda_tcp");
    match &err {
        ModelError::MeshGeometry { link, filename, .. } => {
            assert_eq!(link, "panda_hand");
            assert!(filename.ends_with("hand.stl"));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn inverted_limits() {
    let text = fixture_text().replacen(
        r#"<limit lower="-3.0718" upper="-0.0698""#,
        r#"<limit lower="-0.0698" upper="-3.0718""#,
        1,
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::BadLimits { joint, .. } if joint == "panda_joint4"),
        "{err:?}"
    );
}

#[test]
fn joint_to_a_missing_link() {
    let text = fixture_text().replacen(
        r#"<child link="panda_link8"/>"#,
        r#"<child link="panda_link9"/>"#,
        1,
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::UnknownLink { link, .. } if link == "panda_link9"),
        "{err:?}"
    );
}
