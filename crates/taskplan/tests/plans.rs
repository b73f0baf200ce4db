//! The task planner on Fig. 1's goal: reachability, routes through the shelf, balanced
//! allocation, minimal ≺, bans, and a clear error for a goal no robot can reach.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::format::spec::ActionSpec;
use std::path::{Path, PathBuf};
use taskplan::{Bans, TaskError, TaskOptions, TaskPlanner};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn scenario(name: &str) -> kin::Scenario {
    kin::Scenario::load(fixture(name)).unwrap()
}

/// fig1_goal.ron with textual edits (each must match once), loaded from a file beside it.
fn edited(edits: &[(&str, &str)]) -> kin::Scenario {
    let path = fixture("fig1_goal.ron");
    let mut src = std::fs::read_to_string(&path).unwrap();
    for (from, to) in edits {
        assert_eq!(src.matches(from).count(), 1, "{from:?}");
        src = src.replacen(from, to, 1);
    }
    let problem = hcsp_core::Problem::from_ron_str(&src, &path).unwrap();
    kin::Scenario::new(problem, &path).unwrap()
}

#[test]
fn fig1s_reachability_follows_the_base_limits() {
    let s = scenario("fig1_goal.ron");
    let planner = TaskPlanner::new(&s, &TaskOptions::default());
    assert_eq!(
        planner.reachability().describe(s.problem()),
        "r1 reaches w1, w2, w3\nr2 reaches w3, w4\nr3 reaches w3, w4"
    );
}

#[test]
fn fig1s_goal_is_relayed_through_the_shelf_with_balanced_loads_and_minimal_orderings() {
    let mut s = scenario("fig1_goal.ron");
    let best = {
        let planner = TaskPlanner::new(&s, &TaskOptions::default());
        planner.candidates(&Bans::default()).unwrap().remove(0)
    };
    // Every box: table → shelf (w3) → cabinet (w4).
    for (_, route) in &best.routes {
        assert_eq!(route.len(), 3, "{route:?}");
        let p = s.problem();
        assert_eq!(p.region(route[1]).name, "w3");
        assert_eq!(p.region(route[2]).name, "w4");
    }
    let seq = |robot: &str| {
        best.plan
            .sequences
            .iter()
            .find(|q| q.robot == robot)
            .map_or(0, |q| q.actions.len())
    };
    // r1 carries all four to the shelf; r2 and r3 share the rest, two each.
    assert_eq!((seq("r1"), seq("r2"), seq("r3")), (8, 4, 4));
    // One ordering per hand-over, each from a placement on the shelf to a pick there.
    assert_eq!(best.plan.orderings.len(), 4);
    for o in &best.plan.orderings {
        let action = |(robot, i): &(String, usize)| {
            best.plan
                .sequences
                .iter()
                .find(|q| &q.robot == robot)
                .unwrap()
                .actions[*i]
                .clone()
        };
        assert!(
            matches!(action(&o.before), ActionSpec::Transfer { ref to, .. } if to == "w3"),
            "{o:?}"
        );
        assert!(
            matches!(action(&o.after), ActionSpec::Transit { ref to, .. } if to == "w3"),
            "{o:?}"
        );
    }
    // The loader's own rules accept it, and it meets the goal.
    s.set_plan_from_spec(&best.plan, &fixture("fig1_goal.ron"))
        .unwrap();
    let p = s.problem();
    let w4 = p.region_by_name("w4").unwrap();
    assert!(p.final_regions().iter().all(|&w| w == w4));
    assert!(best.estimate_s > 0.0 && best.estimate_s.is_finite());
}

#[test]
fn task_planning_is_deterministic_and_candidates_differ() {
    let s = scenario("fig1_goal.ron");
    let a = TaskPlanner::new(&s, &TaskOptions::default())
        .candidates(&Bans::default())
        .unwrap();
    let b = TaskPlanner::new(&s, &TaskOptions::default())
        .candidates(&Bans::default())
        .unwrap();
    assert_eq!(a, b);
    assert!(a.len() > 1);
    for (i, x) in a.iter().enumerate() {
        assert!(
            a[..i].iter().all(|y| y.plan != x.plan),
            "candidate {i} repeats"
        );
    }
}

#[test]
fn a_banned_robot_is_planned_around() {
    let s = scenario("fig1_goal.ron");
    let p = s.problem();
    let (r3, w3) = (
        p.robot_by_name("r3").unwrap(),
        p.region_by_name("w3").unwrap(),
    );
    let mut bans = Bans::default();
    bans.robot_region.insert((r3, w3));
    let best = TaskPlanner::new(&s, &TaskOptions::default())
        .candidates(&bans)
        .unwrap()
        .remove(0);
    assert!(best.plan.sequences.iter().all(|q| q.robot != "r3"));
    let r2 = best
        .plan
        .sequences
        .iter()
        .find(|q| q.robot == "r2")
        .unwrap();
    assert_eq!(r2.actions.len(), 8);
    // Without the shelf as a hand-over point, nothing joins the rooms.
    let mut bans = Bans::default();
    bans.handover.insert(w3);
    let e = TaskPlanner::new(&s, &TaskOptions::default())
        .candidates(&bans)
        .unwrap_err();
    assert!(
        matches!(e, TaskError::Unreachable { region: None, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("no chain of robots"), "{e}");
}

#[test]
fn a_goal_no_robot_reaches_names_the_object_the_region_and_the_robots() {
    // r2 and r3 kept to the opening's west side: nobody reaches the cabinet (w4).
    let s = edited(&[
        (
            "start: (base: (-1.0, 0.0, 0.5)),\n            base_limits: (x: (-4.5, 2.8), y: (-2.8, 2.8)),",
            "start: (base: (-2.2, -0.6, 0.5)),\n            base_limits: (x: (-4.5, -1.5), y: (-2.8, -0.1)),",
        ),
        (
            "start: (base: (1.0, -1.0, 3.5)),\n            base_limits: (x: (-4.5, 2.8), y: (-2.8, 2.8)),",
            "start: (base: (-2.2, -2.4, 3.5)),\n            base_limits: (x: (-4.5, -1.5), y: (-2.8, -0.1)),",
        ),
    ]);
    let e = TaskPlanner::new(&s, &TaskOptions::default())
        .candidates(&Bans::default())
        .unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(
            e,
            TaskError::Unreachable {
                region: Some(_),
                ..
            }
        ),
        "{text}"
    );
    assert!(
        text.contains("\"m1\"") && text.contains("\"w4\"") && text.contains("r1, r2, r3"),
        "{text}"
    );
}

#[test]
fn an_object_already_in_its_goal_is_left_alone() {
    let s = edited(&[(
        "(object: \"m1\", regions: [\"w4\"]),",
        "(object: \"m1\", regions: [\"w1\", \"w4\"]),",
    )]);
    let best = TaskPlanner::new(&s, &TaskOptions::default())
        .candidates(&Bans::default())
        .unwrap()
        .remove(0);
    let moves_m1 = best
        .plan
        .sequences
        .iter()
        .flat_map(|q| &q.actions)
        .any(|a| matches!(a, ActionSpec::Transit { object, .. } if object == "m1"));
    assert!(!moves_m1);
    assert_eq!(best.routes.len(), 3);
}
