//! Reading hcsp-plan/2 documents back (`refine::export::read_plan`): ours round-trip, another
//! planner's (joints in its own order, descriptive fields left out) read the same, edits that
//! break the plan are caught by the validator, and documents that do not fit the problem are
//! refused naming the item. Also: the committed JSON Schema is the one the types generate.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod hand_plans;

use hand_plans::single;
use refine::export::{ExportError, JsonSamples, read_plan, write_json};
use serde_json::{Value, json};
use std::path::{Path, PathBuf};

/// A fresh folder for this test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("refine-plan-json-{}", std::process::id()))
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The hand-made single.ron plan as an hcsp-plan/2 document (no samples), and the test's
/// scratch folder.
fn document(name: &str) -> (hand_plans::Single, Value, PathBuf) {
    let s = single([0.0, 0.0]);
    let dir = scratch(name);
    let file = dir.join("plan.json");
    write_json(&s.scenario, &s.plan, &file, JsonSamples::None).unwrap();
    let doc = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    (s, doc, dir)
}

/// `doc` written to `dir/name` and read back for `s`'s problem.
fn read(
    s: &hand_plans::Single,
    doc: &Value,
    dir: &Path,
    name: &str,
) -> Result<hcsp_core::Plan, ExportError> {
    let file = dir.join(name);
    std::fs::write(&file, serde_json::to_string_pretty(doc).unwrap()).unwrap();
    read_plan(&file, &s.scenario)
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn a_written_plan_reads_back_as_the_same_plan() {
    let (s, doc, dir) = document("round-trip");
    let back = read(&s, &doc, &dir, "back.json").unwrap();
    // Trajectories, spans and configurations are exact (serde_json round-trips f64s);
    // poses go through a unit quaternion, normalised again when read.
    assert_eq!(back.trajectories, s.plan.trajectories);
    assert_eq!(back.schedule, s.plan.schedule);
    assert_eq!(back.assignment.configs, s.plan.assignment.configs);
    assert_eq!(back.added_orderings, s.plan.added_orderings);
    assert_eq!((back.problem.as_str(), back.seed), ("single", s.plan.seed));
    let g = &back.assignment.grasps[&s.transit];
    assert_eq!(g.object, s.plan.assignment.grasps[&s.transit].object);
    assert!((g.tcp_from_object.to_homogeneous() - s.grasp.to_homogeneous()).norm() < 1e-12);
    let (p, q) = (
        back.assignment.placements[&s.transfer],
        s.plan.assignment.placements[&s.transfer],
    );
    assert!((p.to_homogeneous() - q.to_homogeneous()).norm() < 1e-12);
    assert!(refine::validate::validate(&s.scenario, &back).is_valid());
}

#[test]
fn another_planners_document_reads_the_same() {
    let (s, mut doc, dir) = document("another");
    // Another planner orders the joints its own way (here: reversed) …
    let r = &mut doc["robots"][0];
    let mut joints = r["joints"].as_array().unwrap().clone();
    joints.reverse();
    r["joints"] = Value::Array(joints);
    for knot in r["trajectory"].as_array_mut().unwrap() {
        let mut q = knot["q"].as_array().unwrap().clone();
        q.reverse();
        knot["q"] = Value::Array(q);
    }
    // … writes nothing a replay tool needs but the validator does not …
    for field in [
        "urdf",
        "gripper_link",
        "velocity_limits",
        "allowed_collisions",
    ] {
        r.as_object_mut().unwrap().remove(field).unwrap();
    }
    let top = doc.as_object_mut().unwrap();
    for field in [
        "fixed",
        "movable",
        "regions",
        "makespan_s",
        "makespan_lower_bound_s",
        "seed",
    ] {
        top.remove(field);
    }
    // … and leaves the transition configurations to be read off its trajectories.
    for a in doc["actions"].as_array_mut().unwrap() {
        a.as_object_mut().unwrap().remove("config").unwrap();
    }
    let back = read(&s, &doc, &dir, "another.json").unwrap();
    assert_eq!(back.trajectories, s.plan.trajectories);
    for (id, q) in &s.plan.assignment.configs {
        let (a, b) = (back.assignment.configs[id].to_array(), q.to_array());
        let d = (0..a.len())
            .map(|k| (a[k] - b[k]).abs())
            .fold(0.0, f64::max);
        assert!(d < 1e-9, "{id:?}: {d}");
    }
    let report = refine::validate::validate(&s.scenario, &back);
    assert!(report.is_valid(), "{report}");
}

#[test]
fn a_hand_edited_plan_that_slips_its_grasp_is_caught() {
    let (s, mut doc, dir) = document("slip");
    // 2 cm along the gripper's axis: the object would float off the fingers.
    let z = doc["actions"][0]["grasp"]["xyz"][2].as_f64().unwrap();
    doc["actions"][0]["grasp"]["xyz"][2] = json!(z + 0.02);
    let back = read(&s, &doc, &dir, "slip.json").unwrap();
    let report = refine::validate::validate(&s.scenario, &back);
    assert!(!report.is_valid());
    let text = report.to_string();
    assert!(text.contains("grasp"), "{text}");
}

#[test]
fn a_hand_edited_plan_that_drives_into_a_wall_is_caught() {
    let (s, mut doc, dir) = document("wall");
    // The middle knot moved onto wall_east (x = 3.0 ± 0.1), at the same time.
    let knots = doc["robots"][0]["trajectory"].as_array_mut().unwrap();
    let k = knots.len() / 2;
    knots[k]["q"][0] = json!(3.0);
    knots[k]["q"][1] = json!(0.0);
    let back = read(&s, &doc, &dir, "wall.json").unwrap();
    let report = refine::validate::validate(&s.scenario, &back);
    assert!(!report.is_valid());
    let text = report.to_string();
    assert!(text.contains("wall_east"), "{text}");
}

#[test]
fn documents_that_do_not_fit_the_problem_are_refused_naming_the_item() {
    let (s, doc, dir) = document("refused");
    type Edit = fn(&mut Value);
    let cases: &[(Edit, &str)] = &[
        (
            |d| d["format"] = json!("hcsp-plan/1"),
            "format: hcsp-plan/1 has no grasps",
        ),
        (
            |d| d["format"] = json!("plan"),
            "format: \"plan\" is not \"hcsp-plan/2\"",
        ),
        (
            |d| d["problem"] = json!("fig1"),
            "the plan is for problem \"fig1\", not \"single\"",
        ),
        (
            |d| d["robots"][0]["name"] = json!("r9"),
            "robots[0].name: no robot \"r9\"",
        ),
        (
            |d| d["robots"] = json!([]),
            "robots: robot \"r1\" of the problem is missing",
        ),
        (
            |d| {
                let r = d["robots"][0].clone();
                d["robots"].as_array_mut().unwrap().push(r);
            },
            "robots[1].name: robot \"r1\" is also robots[0]",
        ),
        (
            |d| d["robots"][0]["joints"][4] = json!("elbow"),
            "robots[0].joints: the model's joint \"panda_joint2\" is missing",
        ),
        (
            |d| {
                d["robots"][0]["joints"].as_array_mut().unwrap().pop();
            },
            "robots[0].joints: 9 joints, but r1 has 10 moving joints",
        ),
        (
            |d| {
                d["robots"][0]["trajectory"][1]["q"]
                    .as_array_mut()
                    .unwrap()
                    .pop();
            },
            "robots[0].trajectory[1].q: 9 values, expected one per joint (10)",
        ),
        (
            |d| d["robots"][0]["trajectory"][1]["q"][0] = json!(1e300),
            "robots[0].trajectory[1].q: base x = 1e300 lies outside the supported range",
        ),
        (
            |d| {
                d["actions"].as_array_mut().unwrap().pop();
            },
            "actions: 1 actions, but the task plan of \"single\" has 2",
        ),
        (
            |d| d["actions"][1]["to"] = json!("a"),
            "actions[1]: says r1 transfer box from a to a, but the task plan's action 1 is",
        ),
        (
            |d| {
                d["actions"][0].as_object_mut().unwrap().remove("grasp");
            },
            "actions[0]: a transit needs its `grasp`",
        ),
        (
            |d| {
                d["actions"][1].as_object_mut().unwrap().remove("placement");
            },
            "actions[1]: a transfer needs its `placement`",
        ),
        (
            |d| d["actions"][1]["grasp"] = d["actions"][0]["grasp"].clone(),
            "actions[1].grasp: a transfer carries the grasp of the transit before it",
        ),
        (
            |d| d["actions"][0]["grasp"]["quat_xyzw"] = json!([0.0, 0.0, 0.0, 2.0]),
            "actions[0].grasp.quat_xyzw: not a unit quaternion (norm 2.0000)",
        ),
        (
            |d| d["actions"][1]["placement"]["xyz"][1] = json!(-5e3),
            "actions[1].placement: translation -5e3 lies outside",
        ),
        (
            |d| d["actions"][0]["config"] = json!([0.0]),
            "actions[0].config: 1 values, expected one per joint",
        ),
        (
            |d| d["added_orderings"] = json!([{"before": 0, "after": 2}]),
            "added_orderings[0]: orders actions 0 and 2, but there are 2",
        ),
        (
            |d| d["added_orderings"] = json!([{"before": 1, "after": 1}]),
            "added_orderings[0]: orders action 1 before itself",
        ),
    ];
    for (k, (edit, expected)) in cases.iter().enumerate() {
        let mut d = doc.clone();
        edit(&mut d);
        let name = format!("case{k}.json");
        let err = read(&s, &d, &dir, &name).expect_err(expected);
        let msg = err.to_string();
        assert!(msg.contains(&name), "case {k}: {msg}");
        assert!(
            msg.contains(expected),
            "case {k}: {msg}\n  expected: {expected}"
        );
    }
}

#[test]
fn syntax_and_shape_errors_give_line_and_column() {
    let s = single([0.0, 0.0]);
    let dir = scratch("syntax");
    let cases = [
        (
            "{\"format\": \"hcsp-plan/2\",\n  \"problem\": 3}",
            "bad.json:2:",
        ),
        (
            "{\"format\": \"hcsp-plan/2\", \"colour\": 1}",
            "unknown field `colour`",
        ),
        (
            "{\"format\": ",
            "bad.json:1:11: not a valid hcsp-plan/2 file",
        ),
    ];
    for (text, expected) in cases {
        let file = dir.join("bad.json");
        std::fs::write(&file, text).unwrap();
        let err = read_plan(&file, &s.scenario).unwrap_err();
        assert!(matches!(err, ExportError::JsonDecode { .. }), "{err:?}");
        assert!(
            err.to_string().contains(expected),
            "{err}\n  expected: {expected}"
        );
    }
}

#[test]
fn the_committed_schema_is_the_generated_one() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/hcsp-plan-2.schema.json");
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == refine::export::plan_schema(),
        "{} is stale: run `cargo run -p refine -- schema > docs/hcsp-plan-2.schema.json`",
        path.display()
    );
    // A document we write has every field the schema requires, at the top and per robot
    // and action (the Python tools check the whole schema with jsonschema).
    let schema: Value = serde_json::from_str(&committed).unwrap();
    let (_, doc, _) = document("schema");
    let required = |s: &Value| -> Vec<String> {
        s["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap().to_string())
            .collect()
    };
    for field in required(&schema) {
        assert!(doc.get(&field).is_some(), "{field}");
    }
    for (def, value) in [
        ("RobotJson", &doc["robots"][0]),
        ("ActionJson", &doc["actions"][0]),
        ("KnotJson", &doc["robots"][0]["trajectory"][0]),
    ] {
        for field in required(&schema["$defs"][def]) {
            assert!(value.get(&field).is_some(), "{def}.{field}");
        }
    }
    assert_eq!(schema["title"], "hcsp-plan/2");
    assert_eq!(numbers(&doc["robots"][0]["trajectory"][0]["q"]).len(), 10);
}
