//! Every kind of bad problem file yields its own clear error, naming the file,
//! the item and what is wrong (one test each), and the bundled fixtures load.

use hcsp_core::{LoadError, LoadErrorKind as K, Problem, RegionId};
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// Loads a fixture after textual replacements (each must match exactly once,
/// so a test cannot silently stop testing what it says).
fn load_with(name: &str, edits: &[(&str, &str)]) -> Result<Problem, LoadError> {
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
    Problem::from_ron_str(&src, &path)
}

fn error(name: &str, edits: &[(&str, &str)]) -> LoadError {
    match load_with(name, edits) {
        Ok(_) => panic!("expected an error for edits {edits:?}"),
        Err(e) => {
            let text = e.to_string();
            assert!(text.contains(name), "error must name the file: {text}");
            e
        }
    }
}

#[test]
fn fig1_loads_with_its_task() {
    let p = Problem::load(fixture("fig1.ron")).expect("fig1 loads");
    assert_eq!(
        (
            p.robots.len(),
            p.fixed.len(),
            p.regions.len(),
            p.movable.len()
        ),
        (3, 16, 4, 4)
    );
    assert_eq!(p.plan.actions().len(), 16);
    assert_eq!(p.plan.orderings().len(), 4);
    let w4 = p.region_by_name("w4").expect("w4");
    assert_eq!(
        p.final_regions(),
        vec![w4; 4],
        "every object ends in the cabinet"
    );
    // Every object is moved twice: to the shelf by r1, then into the cabinet.
    let w3 = p.region_by_name("w3").expect("w3");
    for m in p.movable_ids() {
        let moves = p.plan.moves_of(m);
        assert_eq!(moves.len(), 2);
        assert_eq!((moves[0].to, moves[1].from), (w3, w3));
    }
    assert!(p.robots[0].model.ends_with("robots/mobile_panda.urdf"));
    assert_eq!(
        p.robots[1].start.arm, p.robots[1].home,
        "the arm starts at home when not given"
    );
}

#[test]
fn small_fixtures_load() {
    let single = Problem::load(fixture("single.ron")).expect("single loads");
    assert_eq!(single.plan.actions().len(), 2);
    let crossing = Problem::load(fixture("crossing.ron")).expect("crossing loads");
    assert_eq!(crossing.robots.len(), 2);
    assert_eq!(
        crossing.final_regions(),
        vec![RegionId::new(1), RegionId::new(0)]
    );
}

#[test]
fn missing_file_is_an_io_error() {
    let e = Problem::load(fixture("no-such-problem.ron")).expect_err("missing");
    assert!(matches!(e.kind, K::Io(_)));
    assert!(e.to_string().contains("no-such-problem.ron"));
}

#[test]
fn syntax_errors_give_line_and_column() {
    let e = error(
        "single.ron",
        &[(
            "base_limits: (x: (-2.6, 2.6)",
            "base_limits: (x: (-2.6 2.6)",
        )],
    );
    assert!(matches!(e.kind, K::Syntax(_)));
    let pos = e.position.expect("position");
    assert_eq!(pos.line, 12, "{e}");
    assert!(e.to_string().contains(":12:"), "{e}");
}

#[test]
fn unknown_fields_are_refused_with_their_position() {
    let e = error(
        "single.ron",
        &[(
            "tcp_link: \"panda_tcp\",",
            "tcp_link: \"panda_tcp\", colour: \"red\",",
        )],
    );
    assert!(
        matches!(&e.kind, K::Syntax(m) if m.contains("colour")),
        "{e}"
    );
    assert!(e.position.is_some());
}

#[test]
fn truncated_files_are_syntax_errors() {
    let src = std::fs::read_to_string(fixture("single.ron")).expect("read");
    let e = Problem::from_ron_str(&src[..src.len() / 2], &fixture("single.ron"))
        .expect_err("truncated");
    assert!(matches!(e.kind, K::Syntax(_)), "{e}");
}

#[test]
fn unknown_names_are_named() {
    let e = error("single.ron", &[("region: \"a\")", "region: \"w9\")")]);
    assert_eq!(
        e.kind,
        K::UnknownName {
            kind: "region",
            name: "w9".into()
        }
    );
    assert!(e.item.contains("\"box\""), "{e}");
}

#[test]
fn duplicate_names_are_refused() {
    let e = error(
        "single.ron",
        &[("Fixed(name: \"table_b\"", "Fixed(name: \"table_a\"")],
    );
    assert_eq!(
        e.kind,
        K::DuplicateName {
            kind: "fixed object",
            name: "table_a".into()
        }
    );
}

#[test]
fn non_positive_sizes_are_refused() {
    let e = error(
        "single.ron",
        &[(
            "Box(half_extents: (0.035, 0.025, 0.075))",
            "Box(half_extents: (0.035, 0.0, 0.075))",
        )],
    );
    assert_eq!(
        e.kind,
        K::NonPositiveSize {
            field: "shape.half_extents.y".into()
        }
    );
    assert!(e.to_string().contains("movable object \"box\""), "{e}");
    let e = error(
        "single.ron",
        &[(
            "half_extents: (0.2, 0.2)),\n        Region(name: \"b\"",
            "half_extents: (-0.2, 0.2)),\n        Region(name: \"b\"",
        )],
    );
    assert_eq!(
        e.kind,
        K::NonPositiveSize {
            field: "half_extents.x".into()
        }
    );
}

#[test]
fn non_finite_numbers_are_refused() {
    let e = error(
        "single.ron",
        &[(
            "pose: (xyz: (-1.5, 0.0, 0.675))",
            "pose: (xyz: (-1.5, NaN, 0.675))",
        )],
    );
    assert_eq!(
        e.kind,
        K::NotFinite {
            field: "pose.xyz[1]".into()
        }
    );
}

#[test]
fn non_unit_quaternions_are_refused() {
    let e = error(
        "single.ron",
        &[(
            "pose: (xyz: (-1.5, 0.0, 0.3))",
            "pose: (xyz: (-1.5, 0.0, 0.3), quat_xyzw: (0.0, 0.0, 0.5, 0.5))",
        )],
    );
    assert!(
        matches!(e.kind, K::NonUnitQuaternion { norm } if (norm - 0.5f64.sqrt()).abs() < 1e-9),
        "{e}"
    );
    assert!(e.item.contains("table_a"));
}

#[test]
fn a_rotation_given_twice_is_refused() {
    let e = error(
        "single.ron",
        &[(
            "pose: (xyz: (-1.5, 0.0, 0.3))",
            "pose: (xyz: (-1.5, 0.0, 0.3), quat_xyzw: (0.0, 0.0, 0.0, 1.0), rpy: (0.0, 0.0, 0.0))",
        )],
    );
    assert_eq!(e.kind, K::TwoRotations);
}

#[test]
fn regions_must_lie_on_their_fixed_object() {
    let e = error(
        "single.ron",
        &[(
            "on: \"table_a\", frame: (xyz: (0.0, 0.0, 0.3))",
            "on: \"table_a\", frame: (xyz: (0.0, 0.0, 0.5))",
        )],
    );
    assert!(
        matches!(&e.kind, K::RegionNotOnFixed(m) if m.contains("table_a")),
        "{e}"
    );
    // A rectangle hanging over the edge of the table.
    let e = error(
        "single.ron",
        &[(
            "on: \"table_b\", frame: (xyz: (0.0, 0.0, 0.3))",
            "on: \"table_b\", frame: (xyz: (0.1, 0.0, 0.3))",
        )],
    );
    assert!(
        matches!(&e.kind, K::RegionNotOnFixed(m) if m.contains("corner")),
        "{e}"
    );
    let e = error("single.ron", &[("on: \"table_b\"", "on: \"table_c\"")]);
    assert_eq!(
        e.kind,
        K::UnknownName {
            kind: "fixed object",
            name: "table_c".into()
        }
    );
}

#[test]
fn regions_must_be_level() {
    let e = error(
        "single.ron",
        &[(
            "on: \"table_b\", frame: (xyz: (0.0, 0.0, 0.3))",
            "on: \"table_b\", frame: (xyz: (0.0, 0.0, 0.3), rpy: (0.3, 0.0, 0.0))",
        )],
    );
    assert!(
        matches!(&e.kind, K::RegionNotOnFixed(m) if m.contains("vertical")),
        "{e}"
    );
}

#[test]
fn initial_poses_must_be_contained_in_their_region() {
    let e = error(
        "single.ron",
        &[(
            "pose: (xyz: (-1.5, 0.0, 0.675))",
            "pose: (xyz: (-1.5, 0.0, 0.7))",
        )],
    );
    assert!(
        matches!(&e.kind, K::NotContained(m) if m.contains("floats")),
        "{e}"
    );
    let e = error(
        "single.ron",
        &[(
            "pose: (xyz: (-1.5, 0.0, 0.675))",
            "pose: (xyz: (-1.33, 0.0, 0.675))",
        )],
    );
    assert!(
        matches!(&e.kind, K::NotContained(m) if m.contains("sticks out")),
        "{e}"
    );
}

#[test]
fn base_limits_must_be_an_interval_containing_the_start() {
    let e = error(
        "single.ron",
        &[(
            "base_limits: (x: (-2.6, 2.6)",
            "base_limits: (x: (2.6, -2.6)",
        )],
    );
    assert!(
        matches!(&e.kind, K::InvalidLimits(m) if m.contains("base_limits.x")),
        "{e}"
    );
    let e = error(
        "single.ron",
        &[(
            "start: (base: (0.0, -1.5, 1.5708))",
            "start: (base: (0.0, -2.9, 1.5708))",
        )],
    );
    assert!(
        matches!(&e.kind, K::OutsideLimits(m) if m.contains("start.base")),
        "{e}"
    );
}

#[test]
fn a_transfer_must_carry_what_its_transit_grasped() {
    let e = error(
        "fig1.ron",
        &[(
            "Transfer(object: \"m1\", from: \"w1\", to: \"w3\")",
            "Transfer(object: \"m2\", from: \"w1\", to: \"w3\")",
        )],
    );
    assert!(
        matches!(&e.kind, K::BrokenChain(m) if m.contains("grasped \"m1\"")),
        "{e}"
    );
    assert_eq!(e.item, "robot \"r1\" action 1");
}

#[test]
fn a_transfer_must_start_where_its_transit_ended() {
    let e = error(
        "fig1.ron",
        &[(
            "Transfer(object: \"m1\", from: \"w1\", to: \"w3\")",
            "Transfer(object: \"m1\", from: \"w2\", to: \"w3\")",
        )],
    );
    assert!(
        matches!(&e.kind, K::BrokenChain(m) if m.contains("grasped it in \"w1\"")),
        "{e}"
    );
}

#[test]
fn a_transit_must_start_where_the_previous_transfer_ended() {
    let e = error(
        "fig1.ron",
        &[(
            "Transit(object: \"m3\", from: \"w3\", to: \"w2\")",
            "Transit(object: \"m3\", from: \"w1\", to: \"w2\")",
        )],
    );
    assert!(
        matches!(&e.kind, K::BrokenChain(m) if m.contains("previous action ends in \"w3\"")),
        "{e}"
    );
}

#[test]
fn the_first_action_has_no_from_region() {
    let e = error(
        "single.ron",
        &[(
            "Transit(object: \"box\", to: \"a\")",
            "Transit(object: \"box\", from: \"b\", to: \"a\")",
        )],
    );
    assert!(
        matches!(&e.kind, K::BrokenChain(m) if m.contains("start configuration")),
        "{e}"
    );
}

#[test]
fn transits_and_transfers_must_alternate() {
    let e = error(
        "single.ron",
        &[("Transit(object: \"box\", to: \"a\"),\n", "")],
    );
    assert!(
        matches!(&e.kind, K::BrokenChain(m) if m.contains("must follow a transit")),
        "{e}"
    );
    let e = error(
        "single.ron",
        &[(
            "                Transfer(object: \"box\", from: \"a\", to: \"b\"),\n",
            "",
        )],
    );
    assert!(
        matches!(&e.kind, K::BrokenChain(m) if m.contains("ends holding")),
        "{e}"
    );
}

#[test]
fn an_object_must_be_picked_where_it_is() {
    // r2 would pick m1 from table 1, but r1 has already carried it to the shelf.
    let e = error(
        "fig1.ron",
        &[
            (
                "Transit(object: \"m1\", to: \"w3\")",
                "Transit(object: \"m1\", to: \"w1\")",
            ),
            (
                "Transfer(object: \"m1\", from: \"w3\", to: \"w4\")",
                "Transfer(object: \"m1\", from: \"w1\", to: \"w4\")",
            ),
        ],
    );
    assert!(
        matches!(&e.kind, K::BrokenChain(m) if m.contains("is in \"w3\"")),
        "{e}"
    );
    assert_eq!(e.item, "robot \"r2\" action 0");
}

#[test]
fn moves_of_one_object_must_be_ordered() {
    let e = error(
        "fig1.ron",
        &[(
            "            (before: (\"r1\", 1), after: (\"r2\", 0)),\n",
            "",
        )],
    );
    assert!(
        matches!(&e.kind, K::UnorderedMoves(m) if m.contains("robot \"r1\" action") && m.contains("robot \"r2\" action")),
        "{e}"
    );
    assert!(e.item.contains("\"m1\""));
}

#[test]
fn cycles_in_precedence_are_refused_with_their_actions() {
    let e = error(
        "fig1.ron",
        &[(
            "(before: (\"r1\", 1), after: (\"r2\", 0)),",
            "(before: (\"r1\", 1), after: (\"r2\", 0)), (before: (\"r2\", 1), after: (\"r1\", 0)),",
        )],
    );
    match &e.kind {
        K::Cycle(actions) => {
            assert!(
                actions.contains(&"robot \"r1\" action 0".to_string()),
                "{e}"
            );
            assert!(
                actions.contains(&"robot \"r2\" action 1".to_string()),
                "{e}"
            );
        }
        other => panic!("expected a cycle, got {other:?}"),
    }
}

#[test]
fn orderings_must_name_existing_actions() {
    let e = error(
        "fig1.ron",
        &[(
            "(before: (\"r1\", 7), after: (\"r3\", 2))",
            "(before: (\"r1\", 8), after: (\"r3\", 2))",
        )],
    );
    assert!(
        matches!(&e.kind, K::NoSuchAction(m) if m.contains("has 8 actions")),
        "{e}"
    );
    let e = error(
        "fig1.ron",
        &[(
            "(before: (\"r1\", 7), after: (\"r3\", 2))",
            "(before: (\"r9\", 7), after: (\"r3\", 2))",
        )],
    );
    assert_eq!(
        e.kind,
        K::UnknownName {
            kind: "robot",
            name: "r9".into()
        }
    );
}

// ---- issue 22: the supported range, checked at load

#[test]
fn sizes_beyond_the_supported_range_are_refused_not_rounded_to_f32_inf() {
    // 1e39 is finite in f64 but infinite in f32, where the collision checks run.
    for huge in ["1e20", "1e39", "1e300"] {
        let e = error(
            "single.ron",
            &[(
                "Box(half_extents: (0.2, 0.2, 0.3)), pose: (xyz: (1.5,",
                &format!("Box(half_extents: ({huge}, 0.2, 0.3)), pose: (xyz: (1.5,"),
            )],
        );
        assert!(
            matches!(&e.kind, K::OutOfRange { field, .. } if field == "shape.half_extents.x"),
            "{e}"
        );
        assert!(e.to_string().contains("fixed object \"table_b\""), "{e}");
    }
    let e = error(
        "single.ron",
        &[(
            "half_extents: (0.035, 0.025, 0.075)",
            "half_extents: (0.035, 1e-9, 0.075)",
        )],
    );
    assert!(
        matches!(&e.kind, K::OutOfRange { field, .. } if field == "shape.half_extents.y"),
        "{e}"
    );
}

#[test]
fn coordinates_beyond_the_supported_range_are_refused() {
    // A world shifted to x ≈ 1e9, where f32 resolves 64 m: named, not a false collision.
    let e = error(
        "single.ron",
        &[(
            "pose: (xyz: (0.0, 3.0, 0.5))",
            "pose: (xyz: (1e9, 3.0, 0.5))",
        )],
    );
    assert!(
        matches!(&e.kind, K::OutOfRange { field, value, .. } if field == "pose.xyz[0]" && *value == 1e9),
        "{e}"
    );
    assert!(e.to_string().contains("fixed object \"wall_north\""), "{e}");
    let e = error("single.ron", &[("x: (-2.6, 2.6)", "x: (-2.6, 1e6)")]);
    assert!(
        matches!(&e.kind, K::OutOfRange { field, .. } if field == "base_limits.x[1]"),
        "{e}"
    );
}

#[test]
fn counts_beyond_the_supported_maxima_are_refused() {
    let many: String = (0..=hcsp_core::input::MAX_MOVABLE)
        .map(|i| format!("Movable(name: \"m{i}\", shape: Sphere(radius: 0.01), pose: (xyz: (-1.5, 0.0, 0.61)), region: \"a\"),\n"))
        .collect();
    let e = error(
        "single.ron",
        &[("    movable: [\n", &format!("    movable: [\n{many}"))],
    );
    assert!(
        matches!(&e.kind, K::TooMany { what: "movable objects", found, .. } if *found == hcsp_core::input::MAX_MOVABLE + 2),
        "{e}"
    );
}

#[test]
fn a_utf8_byte_order_mark_is_ignored() {
    let path = fixture("single.ron");
    let src = std::fs::read_to_string(&path).expect("fixture readable");
    let p = Problem::from_ron_str(&format!("\u{feff}{src}"), &path).expect("a BOM is ignored");
    assert_eq!(p.name, "single");
}

#[test]
fn only_regular_files_of_bounded_size_are_read() {
    let e = Problem::load("/dev/zero").expect_err("/dev/zero is not a problem file");
    assert!(
        matches!(&e.kind, K::Io(m) if m.contains("not a regular file")),
        "{e}"
    );
}

#[test]
fn a_fixed_base_loads_as_its_start_point() {
    let p = Problem::load(fixture("fixed_arm.ron")).expect("fixed_arm loads");
    let r = &p.robots[0];
    assert!(r.is_fixed());
    assert_eq!(r.base, hcsp_core::BaseKind::Fixed);
    let b = r.start.base;
    assert_eq!(r.base_limits.x, [b.x, b.x], "the limits are the start's x");
    assert_eq!(r.base_limits.y, [b.y, b.y], "and its y");
    // A robot written without `base` is mobile, with the limits it was given.
    let single = Problem::load(fixture("single.ron")).expect("single loads");
    assert!(!single.robots[0].is_fixed());
    assert_eq!(single.robots[0].base_limits.x, [-2.6, 2.6]);
}

#[test]
fn a_fixed_base_refuses_base_limits() {
    let e = error(
        "fixed_arm.ron",
        &[(
            "base: Fixed,",
            "base: Fixed, base_limits: (x: (-1.0, 1.0), y: (-1.0, 1.0)),",
        )],
    );
    assert!(
        matches!(&e.kind, K::InvalidLimits(m) if m.contains("base: Fixed takes no base_limits")),
        "{e}"
    );
    assert!(e.to_string().contains("robot \"arm\""), "{e}");
}

#[test]
fn a_mobile_base_needs_base_limits() {
    let e = error(
        "single.ron",
        &[("base_limits: (x: (-2.6, 2.6), y: (-2.6, 2.6)),", "")],
    );
    assert!(
        matches!(&e.kind, K::InvalidLimits(m) if m.contains("base_limits are missing") && m.contains("base: Fixed")),
        "{e}"
    );
    assert!(e.to_string().contains("robot \"r1\""), "{e}");
    // `base: Mobile` says the same as leaving `base` out.
    let e = error(
        "single.ron",
        &[(
            "base_limits: (x: (-2.6, 2.6), y: (-2.6, 2.6)),",
            "base: Mobile,",
        )],
    );
    assert!(matches!(&e.kind, K::InvalidLimits(_)), "{e}");
}

#[test]
fn equal_base_limits_point_to_the_fixed_form() {
    let e = error(
        "single.ron",
        &[(
            "base_limits: (x: (-2.6, 2.6), y: (-2.6, 2.6)),",
            "base_limits: (x: (0.0, 0.0), y: (-1.5, -1.5)),",
        )],
    );
    assert!(
        matches!(&e.kind, K::InvalidLimits(m) if m.contains("base_limits.x = (0, 0) is empty") && m.contains("write base: Fixed")),
        "{e}"
    );
}

#[test]
fn a_misspelt_base_kind_is_a_syntax_error_with_its_position() {
    let e = error("fixed_arm.ron", &[("base: Fixed,", "base: fixed,")]);
    assert!(matches!(&e.kind, K::Syntax(_)), "{e}");
    let pos = e.position.expect("position");
    assert_eq!(pos.line, 14, "{e}");
}

// Goals (`goal:` instead of, or beside, `plan:`).

#[test]
fn a_goal_without_a_plan_loads_and_asks_for_a_task_plan() {
    let p = Problem::load(fixture("fig1_goal.ron")).expect("fig1_goal loads");
    assert!(p.needs_task_plan());
    assert!(p.plan.actions().is_empty());
    let goal = p.goal.as_ref().expect("a goal");
    let w4 = p.region_by_name("w4").expect("w4");
    for m in p.movable_ids() {
        assert_eq!(goal.regions_of(m), Some(&[w4][..]));
    }
}

#[test]
fn a_file_with_neither_plan_nor_goal_is_refused() {
    let src = std::fs::read_to_string(fixture("fig1_goal.ron")).expect("fixture");
    let start = src.find("    goal: (").expect("goal");
    let cut = format!("{})\n", &src[..start]);
    let e = Problem::from_ron_str(&cut, &fixture("fig1_goal.ron")).expect_err("refused");
    assert!(matches!(e.kind, K::InvalidGoal(_)), "{e}");
    assert!(e.to_string().contains("neither a plan nor a goal"), "{e}");
}

#[test]
fn goal_names_are_checked() {
    let e = error(
        "fig1_goal.ron",
        &[(
            "(object: \"m2\", regions: [\"w4\"])",
            "(object: \"m9\", regions: [\"w4\"])",
        )],
    );
    assert!(
        matches!(&e.kind, K::UnknownName { kind: "movable object", name } if name == "m9"),
        "{e}"
    );
    assert!(e.item.contains("goal object 1"), "{e}");
    let e = error(
        "fig1_goal.ron",
        &[(
            "(object: \"m2\", regions: [\"w4\"])",
            "(object: \"m2\", regions: [\"w9\"])",
        )],
    );
    assert!(
        matches!(&e.kind, K::UnknownName { kind: "region", .. }),
        "{e}"
    );
    let e = error(
        "fig1_goal.ron",
        &[(
            "(object: \"m2\", regions: [\"w4\"])",
            "(object: \"m1\", regions: [\"w4\"])",
        )],
    );
    assert!(matches!(&e.kind, K::DuplicateName { .. }), "{e}");
    let e = error(
        "fig1_goal.ron",
        &[(
            "(object: \"m2\", regions: [\"w4\"])",
            "(object: \"m2\", regions: [])",
        )],
    );
    assert!(matches!(&e.kind, K::InvalidGoal(_)), "{e}");
}

#[test]
fn a_robots_end_pose_must_lie_in_its_base_limits() {
    let ok = load_with(
        "fig1_goal.ron",
        &[("            (object: \"m4\", regions: [\"w4\"]),\n        ],", "            (object: \"m4\", regions: [\"w4\"]),\n        ],\n        robots: [(robot: \"r1\", base: (-5.0, -2.0, 0.0))],")],
    )
    .expect("an end pose inside the limits loads");
    assert_eq!(ok.robots[0].end_base.map(|b| b.x), Some(-5.0));
    let e = error(
        "fig1_goal.ron",
        &[(
            "            (object: \"m4\", regions: [\"w4\"]),\n        ],",
            "            (object: \"m4\", regions: [\"w4\"]),\n        ],\n        robots: [(robot: \"r1\", base: (1.0, 1.0, 0.0))],",
        )],
    );
    assert!(matches!(&e.kind, K::OutsideLimits(_)), "{e}");
    assert!(e.item.contains("goal for robot \"r1\""), "{e}");
}

#[test]
fn a_plan_that_misses_its_goal_is_refused() {
    // fig1.ron's plan with a goal that wants m1 on the shelf, where the plan does not leave it.
    let path = fixture("fig1.ron");
    let src = std::fs::read_to_string(&path).expect("fixture");
    let end = src.rfind(')').expect("the file's last parenthesis");
    let with_goal = format!(
        "{}    goal: (objects: [(object: \"m1\", regions: [\"w3\"])]),\n)\n",
        &src[..end]
    );
    let e = Problem::from_ron_str(&with_goal, &path).expect_err("refused");
    assert!(matches!(&e.kind, K::GoalUnmet(_)), "{e}");
    assert!(
        e.to_string().contains("goal for \"m1\"") && e.to_string().contains("\"w4\""),
        "{e}"
    );
    // Met, it loads, and keeps the goal for the validator.
    let met = with_goal.replace("regions: [\"w3\"]", "regions: [\"w3\", \"w4\"]");
    let p = Problem::from_ron_str(&met, &path).expect("a met goal loads");
    assert!(!p.needs_task_plan() && p.goal.is_some());
}

#[test]
fn a_robot_gripper_is_loaded_and_bad_ones_are_refused() {
    let p = Problem::load(fixture("mixed_models.ron")).expect("mixed_models loads");
    let g = p.robots[0].gripper.expect("the iiwa's gripper");
    assert_eq!((g.max_opening, g.depth), (0.085, 0.025));
    assert_eq!(
        p.robots[1].gripper, None,
        "the Panda keeps the default hand"
    );
    let gripper = "y: (-2.6, 2.6)),\n            gripper: (max_opening: 0.085, depth: 0.025),";
    for (bad, field) in [
        ("max_opening: 0.0, depth: 0.025", "gripper.max_opening"),
        ("max_opening: 0.085, depth: -0.01", "gripper.depth"),
    ] {
        let e = error(
            "mixed_models.ron",
            &[(
                gripper,
                &gripper.replace("max_opening: 0.085, depth: 0.025", bad),
            )],
        );
        assert!(
            matches!(&e.kind, K::NonPositiveSize { field: f } if f == field),
            "{e}"
        );
        assert!(e.to_string().contains("robot \"r2\""), "{e}");
    }
    // Metres, not millimetres: 85 is refused as out of range.
    let e = error(
        "mixed_models.ron",
        &[(
            gripper,
            &gripper.replace("max_opening: 0.085", "max_opening: 85.0"),
        )],
    );
    assert!(
        matches!(&e.kind, K::OutOfRange { field, .. } if field == "gripper.max_opening"),
        "{e}"
    );
    let e = error(
        "mixed_models.ron",
        &[(
            gripper,
            &gripper.replace("max_opening: 0.085", "max_opening: 0.085, width: 0.1"),
        )],
    );
    assert!(matches!(e.kind, K::Syntax(_)), "{e}");
}
