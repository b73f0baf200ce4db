//! The contract between our validator and PyBullet's check
//! (tools/pybullet/replay.py --check): hand-made plans, broken on purpose,
//! exported as hcsp-plan/2 JSON with samples and judged by both, which must agree. Skips
//! (with the reason printed) when no Python with the tool's packages (pybullet, jsonschema)
//! is found: set
//! `HCSP_PYBULLET_PYTHON`, or create `<target dir>/pybullet-venv` with
//! `cargo xtask pybullet` (.ci/run runs this file again after that step).

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap

mod hand_plans;

use geom::Body;
use hcsp_core::{BasePose, Plan, RobotConfig, RobotId};
use kin::Scenario;
use refine::validate::{Violation, ViolationKind, validate};
use std::path::{Path, PathBuf};
use std::process::Command;

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A Python that imports what tools/pybullet needs, or why there is none (a venv made before
/// a requirement was added lacks it until `cargo xtask pybullet` installs it).
fn python() -> Result<PathBuf, String> {
    let py = match std::env::var_os("HCSP_PYBULLET_PYTHON") {
        Some(p) => PathBuf::from(p),
        None => {
            let target = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .map(|t| {
                    if t.is_absolute() {
                        t
                    } else {
                        workspace().join(t)
                    }
                })
                .unwrap_or_else(|| workspace().join("target"));
            target.join("pybullet-venv").join("bin").join("python")
        }
    };
    if !py.exists() {
        return Err(format!(
            "{} not found (cargo xtask pybullet creates it, or set HCSP_PYBULLET_PYTHON)",
            py.display()
        ));
    }
    let ok = Command::new(&py)
        .args(["-c", "import pybullet, jsonschema"])
        .output()
        .map_err(|e| format!("{}: {e}", py.display()))?;
    if !ok.status.success() {
        return Err(format!(
            "{} cannot import pybullet and jsonschema (cargo xtask pybullet installs \
             tools/pybullet/requirements.txt)",
            py.display()
        ));
    }
    Ok(py)
}

/// PyBullet's verdict on `plan`: whether it passed, and its report.
fn pybullet_check(py: &Path, scenario: &Scenario, plan: &Plan, name: &str) -> (bool, String) {
    let dir = std::env::temp_dir().join(format!("refine-pybullet-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = dir.join(format!("{name}.json"));
    refine::export::write_json(scenario, plan, &json, refine::export::JsonSamples::Dense)
        .expect("export");
    let out = Command::new(py)
        .arg(workspace().join("tools/pybullet/replay.py"))
        .arg(&json)
        .arg("--check")
        .output()
        .expect("replay.py runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_file(&json);
    match out.status.code() {
        Some(0) => (true, text),
        Some(1) => (false, text),
        other => panic!("replay.py failed to check {name} ({other:?}): {text}"),
    }
}

/// PyBullet's collision runs of `pair` (e.g. `robot r1 link base_link and
/// fixed table_a`): (first, last) times as printed (4 decimals).
fn runs_of(report: &str, pair: &str) -> Vec<(f64, f64)> {
    report
        .lines()
        .filter(|l| l.starts_with("collision:") && l.contains(pair))
        .map(|l| {
            let span = l
                .split_once("t = ")
                .and_then(|(_, r)| r.split_once(" s"))
                .map(|(s, _)| s)
                .unwrap_or_else(|| panic!("no time in {l:?}"));
            let (a, b) = span.split_once(" .. ").unwrap_or((span, span));
            (a.trim().parse().unwrap(), b.trim().parse().unwrap())
        })
        .collect()
}

/// The single plan, then: back away from table b, turn, drive round to the
/// west of table a and along (1, 1) past its north-west corner (both ends
/// free, the base's corner 10 cm into the table's in between).
fn corner_cut_after_single() -> hand_plans::Single {
    let mut s = hand_plans::single([0.0, 0.0]);
    let model = s.scenario.model(RobotId::new(0));
    let home = s.scenario.problem().robots[0].home;
    let end = *s.plan.trajectories[0].waypoints.last().unwrap();
    let mut b = hand_plans::Builder::new(model, end.q);
    b.waypoints[0].t = end.t;
    let at = |x, y, yaw| RobotConfig {
        base: BasePose::new(x, y, yaw),
        arm: home,
    };
    let pi = std::f64::consts::PI;
    b.go(at(0.3, -1.0, 0.0));
    b.go(at(0.3, -1.0, pi));
    b.go(at(-2.4, -1.0, pi));
    // The line y = x + 2.5 - 0.1 (see validate.rs's corner-cut tests).
    b.go(at(-2.4, 0.0, pi));
    b.go(at(-1.6, 0.8, pi));
    s.plan.trajectories[0]
        .waypoints
        .extend(b.waypoints.into_iter().skip(1));
    s
}

#[test]
fn the_validator_and_pybullet_agree_on_hand_made_plans() {
    let py = match python() {
        Ok(py) => py,
        Err(why) => {
            println!("skipping the PyBullet contract: {why}");
            return;
        }
    };

    // A valid plan: both pass it.
    let s = hand_plans::single([0.0, 0.0]);
    let ours = validate(&s.scenario, &s.plan);
    let (passed, theirs) = pybullet_check(&py, &s.scenario, &s.plan, "valid");
    assert!(
        ours.is_valid() && passed,
        "ours: {ours}\nPyBullet: {theirs}"
    );

    // A collision between two free waypoints: the same run of samples.
    let s = corner_cut_after_single();
    let ours = validate(&s.scenario, &s.plan);
    let table = s.scenario.problem().fixed_by_name("table_a").unwrap();
    let base = s
        .scenario
        .model(RobotId::new(0))
        .link_index("base_link")
        .unwrap();
    let our_runs: Vec<(f64, f64)> = ours
        .of_kind(ViolationKind::Collision)
        .filter_map(|v| match v {
            Violation::Collision {
                a: Body::Link { link, .. },
                b: Body::Fixed(f),
                first,
                last,
                ..
            } if *link == base && *f == table => Some((*first, *last)),
            _ => None,
        })
        .collect();
    let (passed, theirs) = pybullet_check(&py, &s.scenario, &s.plan, "corner");
    let their_runs = runs_of(&theirs, "robot r1 link base_link and fixed table_a");
    assert!(!passed, "PyBullet passed the corner cut: {theirs}");
    assert_eq!(our_runs.len(), 1, "{ours}");
    assert_eq!(their_runs.len(), 1, "{theirs}");
    let ((a0, a1), (b0, b1)) = (our_runs[0], their_runs[0]);
    assert!(
        (a0 - b0).abs() < 1e-4 && (a1 - b1).abs() < 1e-4,
        "ours {our_runs:?}, PyBullet's {their_runs:?}"
    );

    // r2 grasps the box before r1 has even picked it up: we report the
    // ordering and the grasp; PyBullet, the grasp (or who holds what).
    let relay = hand_plans::relay(0.0);
    let ours = validate(&relay.scenario, &relay.plan);
    assert!(ours.count(ViolationKind::Hold) > 0, "{ours}");
    let (passed, theirs) = pybullet_check(&py, &relay.scenario, &relay.plan, "handover");
    assert!(!passed, "PyBullet passed the early hand-over: {theirs}");
    assert!(
        theirs
            .lines()
            .any(|l| (l.starts_with("hold:") || l.starts_with("held:")) && l.contains("box")),
        "{theirs}"
    );
    // The same hand-over in its turn is valid for both.
    let r1_done = hand_plans::single([0.0, 0.0]).plan.makespan();
    let relay = hand_plans::relay(r1_done + 0.5);
    let ours = validate(&relay.scenario, &relay.plan);
    let (passed, theirs) = pybullet_check(&py, &relay.scenario, &relay.plan, "relay");
    assert!(
        ours.is_valid() && passed,
        "ours: {ours}\nPyBullet: {theirs}"
    );

    // A held object in a table: a grasp 10 cm lower puts the box into
    // table a from the grasp on.
    let mut s = hand_plans::single([0.0, 0.0]);
    let g = s.plan.assignment.grasps.get_mut(&s.transit).unwrap();
    g.tcp_from_object.translation.vector.z += 0.1;
    let ours = validate(&s.scenario, &s.plan);
    assert!(
        ours.of_kind(ViolationKind::Collision)
            .any(|v| matches!(v, Violation::Collision { a: Body::Held { .. }, b: Body::Fixed(f), .. } if *f == table)),
        "{ours}"
    );
    let (passed, theirs) = pybullet_check(&py, &s.scenario, &s.plan, "held");
    assert!(!passed, "{theirs}");
    assert!(
        theirs
            .lines()
            .any(|l| l.starts_with("collision:") && l.contains("box") && l.contains("table_a")),
        "{theirs}"
    );

    // A held object lowered onto another object (tests/validate.rs derives
    // when): both report the box and "other", and PyBullet, which allows a
    // held object 1 mm where we allow 2 mm, no later than we do.
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hand_plans/single_blocked.ron");
    let s = hand_plans::single_in(file, [0.0, 0.0], 0.025);
    let p = s.scenario.problem();
    let (boxed, other) = (
        p.movable_by_name("box").unwrap(),
        p.movable_by_name("other").unwrap(),
    );
    let ours = validate(&s.scenario, &s.plan);
    let our_first = ours
        .of_kind(ViolationKind::Collision)
        .find_map(|v| match v {
            Violation::Collision {
                a: Body::Held { object, .. },
                b: Body::Movable(m),
                first,
                ..
            } if *object == boxed && *m == other => Some(*first),
            _ => None,
        })
        .unwrap_or_else(|| panic!("{ours}"));
    let (passed, theirs) = pybullet_check(&py, &s.scenario, &s.plan, "held_on_other");
    assert!(!passed, "{theirs}");
    let their_first = theirs
        .lines()
        .filter(|l| {
            l.starts_with("collision:") && l.contains("object box") && l.contains("object other")
        })
        .filter_map(|l| l.split_once("t = ").and_then(|(_, r)| r.split_once(' ')))
        .filter_map(|(t, _)| t.trim().parse::<f64>().ok())
        .fold(f64::INFINITY, f64::min);
    assert!(
        their_first <= our_first + 1e-4,
        "ours from {our_first} s, PyBullet's from {their_first} s: {theirs}"
    );
}
