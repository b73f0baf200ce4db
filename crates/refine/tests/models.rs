//! A team of two robot models (fixtures/mixed_models.ron): a fixed KUKA iiwa hands boxes to a
//! mobile Panda and a mobile iiwa. Nothing in the planner knows either model: each robot's
//! kinematics, collision geometry and allowed pairs come from its URDF, its gripper's opening
//! from the problem file.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::{ActionKind, ConstraintKind, Problem};
use kin::Scenario;
use refine::refinement::{self, Silent, SolveError, SolveOptions};
use refine::validate::validate;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn options(seed: u64) -> SolveOptions {
    SolveOptions {
        seed,
        time_limit: Duration::from_secs(60),
        ..SolveOptions::default()
    }
}

#[test]
fn a_team_of_two_models_solves_and_validates() {
    let s = Scenario::load(fixture("mixed_models.ron")).unwrap();
    let p = s.problem();
    let models: Vec<String> = p
        .robots
        .iter()
        .map(|r| r.model.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        models,
        [
            "mobile_iiwa14.urdf",
            "mobile_panda.urdf",
            "mobile_iiwa14.urdf"
        ]
    );
    for seed in [1, 2] {
        let plan = refinement::solve(&s, &options(seed), &mut Silent)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let report = validate(&s, &plan);
        assert!(report.is_valid(), "seed {seed}: {report}");
        // The fixed iiwa never moves its base; the mobile iiwa (r2) drives.
        let start = |r: usize| p.robots[r].start.base;
        assert!(
            plan.trajectories[0]
                .waypoints
                .iter()
                .all(|w| w.q.base == start(0))
        );
        assert!(
            plan.trajectories[2]
                .waypoints
                .iter()
                .any(|w| w.q.base != start(2))
        );
        // Every transit has its grasp, b2's (0.078 m across) from an iiwa's wider gripper.
        let transits = p
            .plan
            .action_ids()
            .filter(|&a| p.plan.action(a).kind == ActionKind::Transit)
            .count();
        assert_eq!(plan.assignment.grasps.len(), transits);
    }
}

#[test]
fn without_its_own_gripper_the_iiwa_cannot_grasp_the_wide_box() {
    let path = fixture("mixed_models.ron");
    let src = std::fs::read_to_string(&path).unwrap();
    let line = "            gripper: (max_opening: 0.085, depth: 0.025),\n";
    assert_eq!(src.matches(line).count(), 2);
    let problem = Problem::from_ron_str(&src.replace(line, ""), &path).unwrap();
    let s = Scenario::new(problem, &path).unwrap();
    let e = refinement::solve(&s, &options(1), &mut Silent).unwrap_err();
    let SolveError::Infeasible { cause, .. } = &*e else {
        panic!("{e}");
    };
    assert_eq!(cause.constraint, ConstraintKind::Grasp, "{e}");
    assert!(e.to_string().contains("b2"), "{e}");
}
