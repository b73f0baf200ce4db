//! Problems with their robot models: the fixtures load as scenarios, and bad
//! robot models, joint limits and initial collisions give clear errors.

use hcsp::hcsp_core::{LoadError, LoadErrorKind as K, Problem, RobotId};
use hcsp::kin::Scenario;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures")
        .join(name)
}

/// Loads a fixture as a scenario after textual edits (each must match once).
/// The edited file is written beside the fixture's folder structure in a temp
/// dir so relative model paths still resolve.
fn scenario_with(name: &str, edits: &[(&str, &str)]) -> Result<Scenario, LoadError> {
    let path = fixture(name);
    let mut src = std::fs::read_to_string(&path).expect("fixture readable");
    for (from, to) in edits {
        assert_eq!(
            src.matches(from).count(),
            1,
            "edit pattern {from:?} must occur once in {name}"
        );
        src = src.replacen(from, to, 1);
    }
    let problem = Problem::from_ron_str(&src, &path)?;
    Scenario::new(problem, &path)
}

#[test]
fn fig1_loads_with_its_robot_models_and_a_free_initial_state() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1 scenario");
    let p = s.problem();
    assert_eq!(p.robots.len(), 3);
    for r in p.robot_ids() {
        let m = s.model(r);
        assert_eq!(m.joint_names().len(), 10);
        assert_eq!(s.geometry(r).robot(), r);
    }
    assert_eq!(s.scene().len(), p.fixed.len());
}

#[test]
fn small_fixtures_load_as_scenarios() {
    for name in ["single.ron", "crossing.ron"] {
        Scenario::load(fixture(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

#[test]
fn a_missing_robot_model_is_named() {
    let e = scenario_with(
        "single.ron",
        &[(
            "model: \"robots/mobile_panda.urdf\"",
            "model: \"robots/nowhere.urdf\"",
        )],
    )
    .expect_err("missing model");
    assert!(
        matches!(&e.kind, K::RobotModel(m) if m.contains("nowhere.urdf")),
        "{e}"
    );
    assert_eq!(e.item, "robot \"r1\" model");
}

#[test]
fn a_model_that_is_not_urdf_is_refused() {
    // The problem file itself is not a URDF.
    let e = scenario_with(
        "single.ron",
        &[(
            "model: \"robots/mobile_panda.urdf\"",
            "model: \"single.ron\"",
        )],
    )
    .expect_err("not a urdf");
    assert!(matches!(&e.kind, K::RobotModel(_)), "{e}");
}

#[test]
fn an_unknown_tcp_link_is_refused() {
    let e = scenario_with(
        "single.ron",
        &[("tcp_link: \"panda_tcp\"", "tcp_link: \"panda_thumb\"")],
    )
    .expect_err("tcp");
    assert!(
        matches!(&e.kind, K::RobotModel(m) if m.contains("panda_thumb")),
        "{e}"
    );
}

#[test]
fn a_start_outside_the_joint_limits_is_refused() {
    // Joint 4 of the Panda must stay in [-3.0718, -0.0698].
    let e = scenario_with(
        "single.ron",
        &[(
            "start: (base: (0.0, -1.5, 1.5708))",
            "start: (base: (0.0, -1.5, 1.5708), arm: (0.0, -0.43, 0.0, 0.5, 0.0, 2.34, 0.785))",
        )],
    )
    .expect_err("limits");
    assert!(
        matches!(&e.kind, K::OutsideLimits(m) if m.contains("start.arm[3]") && m.contains("panda_joint4")),
        "{e}"
    );
    let e = scenario_with(
        "single.ron",
        &[(
            "home: (0.0, -0.43, 0.0, -0.3, 0.0, 2.34, 0.785)",
            "home: (0.0, -0.43, 0.0, -0.3, 0.0, 4.0, 0.785)",
        )],
    )
    .expect_err("home limits");
    assert!(
        matches!(&e.kind, K::OutsideLimits(m) if m.contains("home[5]")),
        "{e}"
    );
}

#[test]
fn a_robot_starting_inside_a_table_is_refused() {
    let e = scenario_with(
        "single.ron",
        &[(
            "start: (base: (0.0, -1.5, 1.5708))",
            "start: (base: (-1.5, -0.2, 1.5708))",
        )],
    )
    .expect_err("collision");
    assert!(
        matches!(&e.kind, K::InCollision(m) if m.contains("table_a")),
        "{e}"
    );
}

#[test]
fn robots_starting_on_top_of_each_other_are_refused() {
    let e = scenario_with(
        "crossing.ron",
        &[(
            "start: (base: (-1.0, -0.6, 3.1416))",
            "start: (base: (-4.8, -1.0, 3.1416))",
        )],
    )
    .expect_err("robots overlap");
    assert!(
        matches!(&e.kind, K::InCollision(m) if m.contains("\"r1\"") && m.contains("\"r2\"")),
        "{e}"
    );
}

#[test]
fn overlapping_initial_objects_are_refused() {
    let e = scenario_with(
        "fig1.ron",
        &[(
            "pose: (xyz: (-6.35, -3.35, 0.675))",
            "pose: (xyz: (-6.27, -3.26, 0.675))",
        )],
    )
    .expect_err("objects overlap");
    assert!(
        matches!(&e.kind, K::InCollision(m) if m.contains("\"m1\"") && m.contains("\"m2\"")),
        "{e}"
    );
}

/// Robot ids index the models: with r2's tcp on another link than r1's
/// (the two otherwise share one URDF), each robot's model has its own.
#[test]
fn robot_ids_index_models() {
    let path = fixture("crossing.ron");
    let src = std::fs::read_to_string(&path).expect("fixture readable");
    // Only r2's tcp_link line, which comes after its name.
    let r2 = src.find("name: \"r2\"").expect("r2");
    let (head, tail) = src.split_at(r2);
    let tail = tail.replacen("tcp_link: \"panda_tcp\"", "tcp_link: \"panda_hand\"", 1);
    let problem = Problem::from_ron_str(&format!("{head}{tail}"), &path).expect("edited crossing");
    let s = Scenario::new(problem, &path).expect("scenario");
    let tcp = |r: usize| {
        let m = s.model(RobotId::new(r));
        m.link_names()[m.tcp_link()].clone()
    };
    assert_eq!(tcp(0), "panda_tcp");
    assert_eq!(tcp(1), "panda_hand");
}
