//! The hcsp-plan/2 JSON export and the RON plan file, on the hand-made plan
//! for fixtures/single.ron.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod hand_plans;

use hand_plans::single;
use hcsp_core::{Pose, RobotConfig};
use refine::export::{
    ExportError, JsonSamples, PlanJson, plan_from_ron_str, read_plan_ron, write_json,
    write_plan_ron,
};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A fresh folder for this test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("refine-export-{}", std::process::id()))
        .join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn pose(v: &Value) -> Pose {
    let f = |a: &Value| -> Vec<f64> {
        a.as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (xyz, q) = (f(&v["xyz"]), f(&v["quat_xyzw"]));
    refine::export::PoseJson {
        xyz: [xyz[0], xyz[1], xyz[2]],
        quat_xyzw: [q[0], q[1], q[2], q[3]],
    }
    .to_pose()
}

fn close(a: &Pose, b: &Pose, tol: f64) -> bool {
    (a.translation.vector - b.translation.vector).norm() <= tol
        && a.rotation.angle_to(&b.rotation) <= tol
}

#[test]
fn json_has_the_format_fields_and_counts() {
    let s = single([0.0, 0.0]);
    let dir = scratch("fields");
    let file = dir.join("plan.json");
    write_json(&s.scenario, &s.plan, &file, JsonSamples::Dense).unwrap();
    let text = std::fs::read_to_string(&file).unwrap();
    let doc: Value = serde_json::from_str(&text).unwrap();
    let p = s.scenario.problem();
    let model = s.scenario.model(hcsp_core::RobotId::new(0));

    assert_eq!(doc["format"], "hcsp-plan/2");
    assert_eq!(doc["dt"].as_f64(), Some(1.0 / 240.0));
    assert!(text.starts_with(r#"{"format":"hcsp-plan/2","problem":"single","seed":0,"#));
    assert_eq!(doc["makespan_s"].as_f64(), Some(s.plan.makespan()));

    let robots = doc["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 1);
    let r = &robots[0];
    assert_eq!(r["name"], "r1");
    assert_eq!(r["gripper_link"], "panda_tcp");
    let joints: Vec<&str> = r["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j.as_str().unwrap())
        .collect();
    assert_eq!(
        joints,
        model
            .joint_names()
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>()
    );
    assert_eq!(joints[0], "base_x");
    assert_eq!(r["velocity_limits"].as_array().unwrap().len(), 10);
    assert_eq!(r["velocity_limits"][3].as_f64(), Some(2.175));
    let allowed = r["allowed_collisions"].as_array().unwrap();
    assert_eq!(allowed.len(), model.allowed_collision_pairs().len());
    assert!(allowed.iter().all(|pair| {
        pair.as_array().unwrap().len() == 2
            && pair
                .as_array()
                .unwrap()
                .iter()
                .all(|l| model.link_index(l.as_str().unwrap()).is_some())
    }));

    // The URDF path is relative to the JSON file's folder and leads to the model.
    let urdf = Path::new(r["urdf"].as_str().unwrap());
    assert!(urdf.is_relative(), "{}", urdf.display());
    assert_eq!(
        dir.join(urdf).canonicalize().unwrap(),
        p.robots[0].model.canonicalize().unwrap()
    );

    let fixed = doc["fixed"].as_array().unwrap();
    assert_eq!(fixed.len(), p.fixed.len());
    let table_a = fixed.iter().find(|f| f["name"] == "table_a").unwrap();
    assert_eq!(
        table_a["shape"]["box"]["half_extents"][2].as_f64(),
        Some(0.3)
    );
    assert!(close(
        &pose(&table_a["pose"]),
        &p.fixed[p.fixed_by_name("table_a").unwrap().index()].pose,
        1e-12
    ));
    let movable = doc["movable"].as_array().unwrap();
    assert_eq!(movable.len(), 1);
    assert_eq!(movable[0]["name"], "box");
    assert!(close(
        &pose(&movable[0]["initial_pose"]),
        &p.movable[0].initial_pose,
        1e-12
    ));
    assert_eq!(
        movable[0]["shape"]["box"]["half_extents"][0].as_f64(),
        Some(0.035)
    );
    let regions = doc["regions"].as_array().unwrap();
    assert_eq!(regions.len(), 2);
    assert_eq!(regions[1]["name"], "b");
    assert_eq!(regions[1]["half_extents"][0].as_f64(), Some(0.2));
    assert_eq!(regions[1]["pose"]["xyz"][2].as_f64(), Some(0.6));

    let actions = doc["actions"].as_array().unwrap();
    assert_eq!(actions.len(), 2);
    assert_eq!(actions[0]["kind"], "transit");
    assert_eq!(actions[0]["from"], Value::Null);
    assert_eq!(actions[0]["to"], "a");
    assert_eq!(actions[1]["kind"], "transfer");
    assert_eq!(
        (&actions[1]["from"], &actions[1]["to"]),
        (&Value::from("a"), &Value::from("b"))
    );
    assert_eq!(actions[1]["robot"], "r1");
    assert_eq!(actions[1]["object"], "box");
    assert!((actions[1]["end"].as_f64().unwrap() - s.plan.schedule[1].end).abs() < 1e-12);
    // The variables' values: the transit's grasp, the transfer's placement, each action's
    // transition configuration.
    assert!(close(&pose(&actions[0]["grasp"]), &s.grasp, 1e-12));
    assert_eq!(actions[0]["placement"], Value::Null);
    assert!(close(
        &pose(&actions[1]["placement"]),
        &s.plan.assignment.placements[&s.transfer],
        1e-12
    ));
    assert_eq!(actions[1]["grasp"], Value::Null);
    let config = |a: &Value| -> Vec<f64> {
        a["config"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    assert_eq!(
        config(&actions[1]),
        s.plan.assignment.configs[&s.transfer].to_array().to_vec()
    );
    assert_eq!(doc["added_orderings"], Value::Array(vec![]));

    // The trajectory's knots are the plan's waypoints, exactly.
    let knots = r["trajectory"].as_array().unwrap();
    let waypoints = &s.plan.trajectories[0].waypoints;
    assert_eq!(knots.len(), waypoints.len());
    for (k, w) in knots.iter().zip(waypoints) {
        assert_eq!(k["t"].as_f64(), Some(w.t));
        let q: Vec<f64> = k["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        assert_eq!(q, w.q.to_array().to_vec());
    }

    let samples = doc["samples"].as_array().unwrap();
    let makespan = s.plan.makespan();
    assert_eq!(samples.len(), (makespan * 240.0).floor() as usize + 1);
    for (k, sample) in samples.iter().enumerate() {
        // (serde_json's default float parser may be one ulp off.)
        let t = sample["t"].as_f64().unwrap();
        assert!(
            (t - k as f64 / 240.0).abs() < 1e-12,
            "sample {k} at t = {t}"
        );
        assert_eq!(sample["q"].as_array().unwrap().len(), 1);
        assert_eq!(sample["q"][0].as_array().unwrap().len(), 10);
        assert_eq!(sample["held"].as_array().unwrap().len(), 1);
        assert_eq!(sample["objects"].as_array().unwrap().len(), 1);
    }
    assert_eq!(samples[0]["q"][0][1].as_f64(), Some(-1.5));

    // The typed view reads the same document back.
    let typed: PlanJson = serde_json::from_str(&text).unwrap();
    assert_eq!(typed.samples.as_ref().map(Vec::len), Some(samples.len()));
    assert_eq!(serde_json::to_value(&typed).unwrap(), doc);

    // Without samples (the default), the same document less `dt` and `samples`.
    let lean = dir.join("lean.json");
    write_json(&s.scenario, &s.plan, &lean, JsonSamples::None).unwrap();
    let lean: Value = serde_json::from_str(&std::fs::read_to_string(&lean).unwrap()).unwrap();
    let mut without = doc.clone();
    let fields = without.as_object_mut().unwrap();
    assert!(fields.remove("dt").is_some() && fields.remove("samples").is_some());
    assert_eq!(lean, without);
}

#[test]
fn a_held_object_follows_the_gripper_and_rests_otherwise() {
    let s = single([0.0, 0.0]);
    let dir = scratch("held");
    let file = dir.join("plan.json");
    write_json(&s.scenario, &s.plan, &file, JsonSamples::Dense).unwrap();
    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&file).unwrap()).unwrap();
    let p = s.scenario.problem();
    let model = s.scenario.model(hcsp_core::RobotId::new(0));
    let (grasp_t, release_t) = (s.plan.schedule[0].end, s.plan.schedule[1].end);
    let placement = s.plan.assignment.placements[&s.transfer];
    let mut held_samples = 0;
    for sample in doc["samples"].as_array().unwrap() {
        let t = sample["t"].as_f64().unwrap();
        let q: Vec<f64> = sample["q"][0]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let q = RobotConfig::from_array(&q.try_into().unwrap());
        let object = pose(&sample["objects"][0]);
        if t >= grasp_t && t < release_t {
            held_samples += 1;
            assert_eq!(sample["held"][0], "box", "t = {t}");
            let expected = model.tcp_pose(&q) * s.grasp;
            assert!(
                close(&object, &expected, 1e-9),
                "t = {t}: {object} vs {expected}"
            );
        } else {
            assert_eq!(sample["held"][0], Value::Null, "t = {t}");
            let rest = if t < grasp_t {
                p.movable[0].initial_pose
            } else {
                placement
            };
            assert!(close(&object, &rest, 1e-12), "t = {t}");
        }
    }
    // The transfer lasts seconds: hundreds of samples with the box in hand,
    // and the box really moves (from table a to table b).
    assert!(held_samples > 240, "{held_samples}");
    assert!((placement.translation.x - p.movable[0].initial_pose.translation.x).abs() > 2.9);
}

#[test]
fn plan_round_trips_through_ron() {
    let s = single([0.0, 0.0]);
    let file = scratch("ron").join("plan.ron");
    write_plan_ron(&s.plan, &file).unwrap();
    let back = read_plan_ron(&file).unwrap();
    assert_eq!(back, s.plan);
    // A read-back plan validates the same.
    assert!(refine::validate::validate(&s.scenario, &back).is_valid());
}

/// A finite value outside the supported range is refused when the plan is read (the plan
/// fuzzer found an arm joint of 9.9e17 rad that tripped parry's separating-axis assertion in
/// the validator), naming the item; values at the edge of the range still read.
#[test]
fn values_outside_the_supported_range_are_refused_naming_the_item() {
    let s = single([0.0, 0.0]);
    let mut plan = s.plan.clone();
    plan.trajectories[0].waypoints[3].q.arm.0[4] = 9.9e17;
    let text = refine::export::plan_to_ron_string(&plan).unwrap();
    let err = plan_from_ron_str(&text, Path::new("far.ron")).unwrap_err();
    assert!(matches!(err, ExportError::InvalidPlan { .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.contains("far.ron") && msg.contains("trajectories[0].waypoints[3].q"),
        "{msg}"
    );
    assert!(msg.contains("arm joint 4"), "{msg}");
    // The base coordinates are named too (the CI fuzzer found that naming a base value
    // subtracted past zero while building the arm-joint name it did not need).
    for (j, name) in [
        (0, "base x = 1e300"),
        (1, "base y = -1e300"),
        (2, "base yaw = 1e300"),
    ] {
        let mut plan = s.plan.clone();
        let q = &mut plan.trajectories[0].waypoints[3].q;
        let v = if j == 1 { -1e300 } else { 1e300 };
        match j {
            0 => q.base.x = v,
            1 => q.base.y = v,
            _ => q.base.yaw = v,
        }
        let text = refine::export::plan_to_ron_string(&plan).unwrap();
        let err = plan_from_ron_str(&text, Path::new("far.ron")).unwrap_err();
        assert!(err.to_string().contains(name), "{err}");
    }
    let mut plan = s.plan.clone();
    let first = *plan.assignment.placements.keys().next().unwrap();
    plan.assignment
        .placements
        .get_mut(&first)
        .unwrap()
        .translation
        .vector
        .x = 2e3;
    let text = refine::export::plan_to_ron_string(&plan).unwrap();
    let err = plan_from_ron_str(&text, Path::new("far.ron")).unwrap_err();
    assert!(err.to_string().contains("assignment.placements["), "{err}");
    // A rotation that is not a unit quaternion would scale the shape it moves (the fuzzer
    // found one of norm 9.9e17 that made parry's penetration query index out of bounds).
    let mut plan = s.plan.clone();
    let first = *plan.assignment.placements.keys().next().unwrap();
    let r = &mut plan.assignment.placements.get_mut(&first).unwrap().rotation;
    *r = nalgebra::Unit::new_unchecked(r.into_inner() * 3.0);
    let text = refine::export::plan_to_ron_string(&plan).unwrap();
    let err = plan_from_ron_str(&text, Path::new("far.ron")).unwrap_err();
    assert!(
        err.to_string()
            .contains("rotation is not a unit quaternion (norm 3.0000)"),
        "{err}"
    );
    // At the range's edge: read, and left to the validator.
    let mut plan = s.plan.clone();
    plan.trajectories[0].waypoints[3].q.arm.0[4] = 9_999.0;
    let text = refine::export::plan_to_ron_string(&plan).unwrap();
    let back = plan_from_ron_str(&text, Path::new("edge.ron")).unwrap();
    assert!(!refine::validate::validate(&s.scenario, &back).is_valid());
}

#[test]
fn bad_plan_files_are_errors_naming_the_file() {
    let err = plan_from_ron_str("Plan(problem: 3)", Path::new("broken.ron")).unwrap_err();
    assert!(matches!(err, ExportError::RonDecode { .. }));
    assert!(
        err.to_string()
            .starts_with("broken.ron: not a valid plan file"),
        "{err}"
    );
    let missing = scratch("missing").join("nope.ron");
    let err = read_plan_ron(&missing).unwrap_err();
    assert!(matches!(err, ExportError::Read { .. }), "{err:?}");
    assert!(err.to_string().contains("nope.ron"), "{err}");
}

#[test]
fn a_plan_without_spans_cannot_be_exported() {
    let mut s = single([0.0, 0.0]);
    s.plan.schedule.pop();
    let err = refine::export::plan_json(
        &s.scenario,
        &s.plan,
        &scratch("incomplete"),
        JsonSamples::None,
    )
    .unwrap_err();
    assert!(matches!(err, ExportError::Incomplete(_)));
    assert!(
        err.to_string().contains("transfer box from a to b"),
        "{err}"
    );
}
