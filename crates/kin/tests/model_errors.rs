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
    // The base joints frozen too: 7 moving joints and no base to count an arm after.
    let mut text = fixture_text();
    for joint in ["base_x", "base_y"] {
        let tag = format!(r#"<joint name="{joint}" type="prismatic">"#);
        assert_eq!(text.matches(&tag).count(), 1, "{tag}");
        text = text.replacen(&tag, &format!(r#"<joint name="{joint}" type="fixed">"#), 1);
    }
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(err, ModelError::JointCount { found: 8, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("found 8"), "{err}");
}

/// A base carrying a 6-joint arm (the committed `tests/data/panda_6dof.urdf`: the Panda with
/// joint 7 frozen) is refused by name: the file, the arm's joint count and the 7-joint
/// assumption (`hcsp_core::ARM_DOF`).
#[test]
fn a_six_joint_arm_is_refused_naming_the_file_and_the_count() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/panda_6dof.urdf");
    let err = RobotModel::from_urdf_file(&path, "panda_tcp").unwrap_err();
    match &err {
        ModelError::ArmJointCount { found, names, .. } => {
            assert_eq!(*found, 6);
            assert!(!names.contains("panda_joint7"), "{names}");
            assert!(names.contains("panda_joint6"), "{names}");
        }
        other => panic!("{other:?}"),
    }
    let text = err.to_string();
    assert!(text.contains("panda_6dof.urdf"), "{text}");
    assert!(text.contains("the arm has 6 joints"), "{text}");
    assert!(text.contains("ARM_DOF = 7"), "{text}");
}

/// An 8-joint arm (a joint added after the seventh) is refused the same way.
#[test]
fn an_eight_joint_arm_is_refused_naming_the_count() {
    let text = fixture_text().replacen(
        r#"<joint name="panda_hand_joint" type="fixed">"#,
        r#"<joint name="panda_hand_joint" type="revolute"><limit lower="-1" upper="1" effort="1" velocity="1"/>"#,
        1,
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(err, ModelError::ArmJointCount { found: 8, .. }),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .starts_with("test.urdf: the arm has 8 joints"),
        "{err}"
    );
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

// ---- issue 22: hostile URDFs get a clear error, never a crash

/// The fixture with one exact replacement (it must match once).
fn edit(from: &str, to: &str) -> String {
    let text = fixture_text();
    assert_eq!(text.matches(from).count(), 1, "{from:?} must occur once");
    text.replacen(from, to, 1)
}

#[test]
fn deep_nesting_is_refused_not_a_stack_overflow() {
    let deep = format!("<x>{}</x>", "<a>".repeat(20_000) + &"</a>".repeat(20_000));
    let text = edit(
        "<link name=\"panda_link8\"/>",
        &format!("<link name=\"panda_link8\">{deep}</link>"),
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::Parse { message, .. } if message.contains("nested deeper than 32")),
        "{err}"
    );
}

#[test]
fn huge_joint_limits_are_refused_not_a_panic_in_sampling() {
    let text = edit(
        r#"<limit lower="-3.0718" upper="-0.0698""#,
        r#"<limit lower="-1e308" upper="1e308""#,
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::BadLimits { joint, .. } if joint == "panda_joint4"),
        "{err}"
    );
    assert!(err.to_string().contains("within ±1e4"), "{err}");
}

#[test]
fn velocity_limits_below_the_floor_are_refused() {
    let text = edit(
        r#"upper="-0.0698" effort="87" velocity="2.175""#,
        r#"upper="-0.0698" effort="87" velocity="0.001""#,
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::BadLimits { joint, velocity, .. } if joint == "panda_joint4" && *velocity == 0.001),
        "{err}"
    );
}

#[test]
fn nan_and_infinite_numbers_are_named_with_their_item() {
    let cases = [
        (
            "<origin xyz=\"0.0825 0 0\" rpy=\"1.5707963268 0 0\"/>\n    <parent link=\"panda_link3\"/>\n    <child link=\"panda_link4\"/>\n    <axis xyz=\"0 0 1\"/>",
            "<origin xyz=\"0.0825 0 0\" rpy=\"1.5707963268 0 0\"/>\n    <parent link=\"panda_link3\"/>\n    <child link=\"panda_link4\"/>\n    <axis xyz=\"0 NaN 1\"/>",
            "joint \"panda_joint4\": axis xyz[1] = NaN is not a finite number",
        ),
        (
            "<origin xyz=\"0.0825 0 0\" rpy=\"1.5707963268 0 0\"/>",
            "<origin xyz=\"inf 0 0\" rpy=\"1.5707963268 0 0\"/>",
            "joint \"panda_joint4\": origin xyz[0] = inf is not a finite number",
        ),
        (
            "<origin xyz=\"0 0 0.035\" rpy=\"0 0 0\"/>\n      <geometry><box size=\"0.07 0.21 0.07\"/></geometry>\n    </collision>",
            "<origin xyz=\"0 0 0.035\" rpy=\"0 0 0\"/>\n      <geometry><box size=\"0.07 NaN 0.07\"/></geometry>\n    </collision>",
            "link \"panda_hand\" collision: box size[1] = NaN is not a finite number",
        ),
        (
            "<origin xyz=\"0 0 0.035\" rpy=\"0 0 0\"/>\n      <geometry><box size=\"0.07 0.21 0.07\"/></geometry>\n    </collision>",
            "<origin xyz=\"0 0 0.035\" rpy=\"0 0 0\"/>\n      <geometry><box size=\"0.07 2e20 0.07\"/></geometry>\n    </collision>",
            "link \"panda_hand\" collision: box size[1] = 200000000000000000000 is outside the supported range",
        ),
    ];
    for (from, to, expected) in cases {
        let err = load(&edit(from, to), "panda_tcp");
        assert!(matches!(err, ModelError::BadNumber { .. }), "{err:?}");
        assert!(err.to_string().contains(expected), "{err}");
    }
}

#[test]
fn duplicate_links_and_joints_are_named() {
    let text = edit(
        "<link name=\"panda_link8\"/>",
        "<link name=\"panda_link8\"/>\n<link name=\"panda_link8\"/>",
    );
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::DuplicateName { kind: "link", name, .. } if name == "panda_link8"),
        "{err}"
    );
    let joint = "<joint name=\"panda_tcp_joint\" type=\"fixed\">";
    let text = edit(joint, "<joint name=\"panda_joint1\" type=\"fixed\">");
    let err = load(&text, "panda_tcp");
    assert!(
        matches!(&err, ModelError::DuplicateName { kind: "joint", name, .. } if name == "panda_joint1"),
        "{err}"
    );
}

#[test]
fn malformed_documents_get_errors_with_a_line() {
    let empty = edit(
        "<geometry><box size=\"0.07 0.21 0.07\"/></geometry>\n    </collision>",
        "<geometry/>\n    </collision>",
    );
    let err = load(&empty, "panda_tcp").to_string();
    assert!(
        err.contains("link \"panda_hand\": <geometry> has no shape"),
        "{err}"
    );
    assert!(!err.contains("XmlEvent"), "{err}");

    let unclosed = edit("</robot>", "");
    let err = load(&unclosed, "panda_tcp").to_string();
    assert!(
        err.contains("before element <robot> opened on line"),
        "{err}"
    );

    let trailing = format!("{}\n<junk/>", fixture_text());
    let err = load(&trailing, "panda_tcp").to_string();
    assert!(
        err.contains("element <junk> after the end of the root element"),
        "{err}"
    );
}

#[test]
fn a_byte_order_mark_is_ignored() {
    let m = RobotModel::from_urdf_str(
        &format!("\u{feff}{}", fixture_text()),
        "panda_tcp",
        "bom.urdf",
    );
    assert!(m.is_ok(), "{:?}", m.err());
}

#[test]
fn only_regular_files_are_read() {
    let err = RobotModel::from_urdf_file(Path::new("/dev/zero"), "panda_tcp").unwrap_err();
    assert!(err.to_string().contains("not a regular file"), "{err}");
}

/// Through `Scenario::load`: the problem's error names the problem file, the robot, the URDF
/// and the arm's joint count.
#[test]
fn a_problem_with_a_six_joint_arm_is_refused_at_load() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/six_dof.ron");
    let err = kin::Scenario::load(&path).unwrap_err();
    assert!(
        matches!(&err.kind, hcsp_core::LoadErrorKind::RobotModel(_)),
        "{err}"
    );
    let text = err.to_string();
    for part in [
        "six_dof.ron",
        "robot \"r1\" model",
        "panda_6dof.urdf",
        "the arm has 6 joints",
    ] {
        assert!(text.contains(part), "{part:?} missing from: {text}");
    }
}
