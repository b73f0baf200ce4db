//! The path of a plan the validator rejects, with a stand-in screen that
//! rejects the plans it is told to (with a made-up collision) and passes the
//! rest to the real validator: a rejection that names no action is searched
//! again in Step 4, one that names an action goes back to Step 3, and too
//! many rejections go back to Step 3 too.

use super::*;
use crate::validate;
use geom::Body;
use hcsp_core::{Backtrack, FixedId, RobotId};

fn scenario(name: &str) -> Scenario {
    let file = format!("{}/../../fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(file).expect("fixture loads")
}

/// A report with one collision of `a` and `b` at the plan's half time.
fn collision(plan: &Plan, a: Body, b: Body) -> validate::Report {
    let t = plan.makespan() / 2.0;
    validate::Report {
        violations: vec![validate::Violation::Collision {
            first: t,
            last: t,
            samples: 1,
            runs: 1,
            a,
            b,
            a_name: "a".into(),
            b_name: "b".into(),
        }],
        samples: 1,
    }
}

/// The (from, to) steps of the backtracks after Step 4.
fn after_step_4(backtracks: &[Backtrack]) -> Vec<(u8, u8)> {
    backtracks
        .iter()
        .filter(|b| b.from == Step::Composite)
        .map(|b| (b.from.number(), b.to.number()))
        .collect()
}

fn link(robot: usize) -> Body {
    Body::Link {
        robot: RobotId::new(robot),
        link: 0,
    }
}

/// A robot against the world names the action under way at the collision's
/// time; Step 3 re-plans it, and the next plan is screened again.
#[test]
fn a_rejection_naming_an_action_goes_back_to_step_3() {
    let s = scenario("single.ron");
    let options = SolveOptions::default();
    let mut screened: Vec<Plan> = Vec::new();
    let plan = solve_screened(&s, &options, &mut Silent, &mut |s, plan, d| {
        screened.push(plan.clone());
        if screened.len() == 1 {
            Some(collision(plan, link(0), Body::Fixed(FixedId::new(0))))
        } else {
            validate::validate_until(s, plan, d).ok()
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(screened.len(), 2);
    assert!(validate::validate(&s, &plan).is_valid());
    assert_eq!(after_step_4(&plan.stats.backtracks), [(4, 3)]);
    // The action named: the first of r1's whose span ends at or after the collision.
    let first = &screened[0];
    let t = first.makespan() / 2.0;
    let expected = first
        .schedule
        .iter()
        .filter(|span| span.end >= t)
        .min_by(|x, y| x.end.total_cmp(&y.end))
        .map(|span| span.action);
    let back = plan
        .stats
        .backtracks
        .iter()
        .find(|b| b.from == Step::Composite);
    assert_eq!(back.map(|b| b.cause.action), Some(expected));
    assert!(expected.is_some());
}

/// Robots against each other name no action: Step 4 searches again (on a
/// fresh stream) until the validator passes a plan.
#[test]
fn a_rejection_between_robots_is_searched_again_in_step_4() {
    let s = scenario("crossing.ron");
    let options = SolveOptions::default();
    let mut calls = 0;
    let plan = solve_screened(&s, &options, &mut Silent, &mut |s, plan, d| {
        calls += 1;
        if calls <= 2 {
            Some(collision(plan, link(0), link(1)))
        } else {
            validate::validate_until(s, plan, d).ok()
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(calls, 3);
    assert!(validate::validate(&s, &plan).is_valid());
    let back = after_step_4(&plan.stats.backtracks);
    assert_eq!(back, [(4, 4), (4, 4)]);
    assert!(
        plan.stats
            .backtracks
            .iter()
            .filter(|b| b.from == Step::Composite)
            .all(|b| b.cause.action.is_none())
    );
}

/// `max_rejected_plans` rejections in a row go back to Step 3 (new attempts
/// for every transit, as no action is named), and Step 4 starts counting
/// again on the new roadmaps.
#[test]
fn repeated_rejections_go_back_to_step_3() {
    let s = scenario("crossing.ron");
    let options = SolveOptions {
        max_rejected_plans: 2,
        ..SolveOptions::default()
    };
    let mut calls = 0;
    let plan = solve_screened(&s, &options, &mut Silent, &mut |s, plan, d| {
        calls += 1;
        if calls <= 4 {
            Some(collision(plan, link(0), link(1)))
        } else {
            validate::validate_until(s, plan, d).ok()
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(calls, 5);
    assert!(validate::validate(&s, &plan).is_valid());
    assert_eq!(
        after_step_4(&plan.stats.backtracks),
        [(4, 4), (4, 3), (4, 4), (4, 3)]
    );
}

/// The merged variants run Step 4 and its validation as the full refinement
/// does (`crate::step4`): a rejection between robots is searched again in
/// Step 4, and one that names an action ends the candidate at once with that
/// action in its cause (the variants then draw a new candidate, Step 1).
#[test]
fn the_merged_variants_take_a_rejection_as_the_full_refinement_does() {
    let s = scenario("crossing.ron");
    let options = SolveOptions {
        variant: Variant::Merge12,
        ..SolveOptions::default()
    };
    let mut calls = 0;
    let plan = solve_screened(&s, &options, &mut Silent, &mut |s, plan, d| {
        calls += 1;
        match calls {
            1 => Some(collision(plan, link(0), link(1))),
            2 => Some(collision(plan, link(0), Body::Fixed(FixedId::new(0)))),
            _ => validate::validate_until(s, plan, d).ok(),
        }
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(calls, 3);
    assert!(validate::validate(&s, &plan).is_valid());
    let back = after_step_4(&plan.stats.backtracks);
    assert_eq!(back, [(4, 4), (4, 1)]);
    let causes: Vec<_> = plan
        .stats
        .backtracks
        .iter()
        .filter(|b| b.from == Step::Composite)
        .map(|b| b.cause.action.is_some())
        .collect();
    assert_eq!(causes, [false, true], "only a robot alone names an action");
}
