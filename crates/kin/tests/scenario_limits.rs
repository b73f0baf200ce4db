//! What `Scenario::load` checks beyond the problem file: the URDF's base joint
//! limits narrow the problem's base_limits (issue 22, finding 6), and many
//! objects load in near-linear time (finding 13).

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::LoadErrorKind;
use kin::Scenario;
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// A folder with single.ron and a copy of the robot model after `edit`.
fn scene_with_model(tag: &str, edit: impl Fn(&str) -> String) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kin-scenario-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("robots")).unwrap();
    let urdf = std::fs::read_to_string(fixtures().join("robots/mobile_panda.urdf")).unwrap();
    std::fs::write(dir.join("robots/mobile_panda.urdf"), edit(&urdf)).unwrap();
    std::fs::copy(fixtures().join("single.ron"), dir.join("single.ron")).unwrap();
    dir
}

const BASE_X: &str = r#"<limit lower="-10" upper="10" effort="1000" velocity="0.5"/>"#;

#[test]
fn urdf_base_limits_narrow_the_problems() {
    let dir = scene_with_model("narrow", |u| {
        assert_eq!(u.matches(BASE_X).count(), 2, "base_x and base_y");
        u.replacen(
            BASE_X,
            r#"<limit lower="-0.001" upper="0.001" effort="1000" velocity="0.5"/>"#,
            1,
        )
    });
    let s = Scenario::load(dir.join("single.ron")).unwrap();
    let r = &s.problem().robots[0];
    assert_eq!(
        r.base_limits.x,
        [-0.001, 0.001],
        "base_x's URDF limits apply"
    );
    assert_eq!(
        r.base_limits.y,
        [-2.6, 2.6],
        "the problem's are narrower in y"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_start_outside_the_urdf_base_limits_is_refused() {
    // single.ron starts r1 at y = -1.5.
    let dir = scene_with_model("outside", |u| {
        let first = u.find(BASE_X).unwrap() + BASE_X.len();
        let (a, b) = u.split_at(first);
        format!(
            "{a}{}",
            b.replacen(
                BASE_X,
                r#"<limit lower="-1" upper="1" effort="1000" velocity="0.5"/>"#,
                1
            )
        )
    });
    let e = Scenario::load(dir.join("single.ron")).unwrap_err();
    assert!(matches!(e.kind, LoadErrorKind::OutsideLimits(_)), "{e}");
    assert!(e.to_string().contains("robot \"r1\""), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A start closer to a wall than the planners' clearance is refused at load, saying so; one
/// 1 mm away loads. (single.ron's south wall has its inner face at y = -2.9; the base box is
/// 0.6 m square.)
#[test]
fn a_start_within_the_planning_clearance_is_refused() {
    let text = std::fs::read_to_string(fixtures().join("single.ron")).unwrap();
    let model = fixtures().join("robots/mobile_panda.urdf");
    let at = |y: &str, tag: &str| {
        let edited = text
            .replace(
                "start: (base: (0.0, -1.5, 1.5708))",
                &format!("start: (base: (0.0, {y}, 0.0))"),
            )
            .replace(
                "\"robots/mobile_panda.urdf\"",
                &format!("{:?}", model.to_str().unwrap()),
            );
        assert_ne!(edited, text);
        let file =
            std::env::temp_dir().join(format!("kin-clearance-{tag}-{}.ron", std::process::id()));
        std::fs::write(&file, edited).unwrap();
        let loaded = Scenario::load(&file);
        std::fs::remove_file(&file).unwrap();
        loaded
    };
    let e = at("-2.5999", "near").expect_err("0.1 mm from the wall");
    let message = e.to_string();
    assert!(matches!(e.kind, LoadErrorKind::InCollision(_)), "{message}");
    assert!(
        message.contains("is within 0.3 mm of fixed object \"wall_south\""),
        "{message}"
    );
    assert!(message.contains("PLANNING_CLEARANCE"), "{message}");
    at("-2.599", "clear").expect("1 mm from the wall");
}
