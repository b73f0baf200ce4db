//! Issue 15, part 1: a held box scraped the shelf as it was lifted. A held object is now a
//! rigid part of its robot in the validator (any touch of a fixed or another object collides,
//! but for its support at the grasp instant itself), and the planner lifts it straight off its
//! support (Step 2's approach and retreat lines).

use hcsp_core::{ActionKind, Plan, Pose, RobotConfig, RobotId};
use kin::Scenario;
use refine::refinement::{self, Silent, SolveOptions};
use refine::validate::{Violation, validate};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// Robot `r`'s configuration at `t`: linear between waypoints, as the plan format says.
fn config_at(plan: &Plan, r: RobotId, t: f64) -> RobotConfig {
    let w = &plan.trajectories[r.index()].waypoints;
    let i = w.partition_point(|x| x.t <= t).clamp(1, w.len() - 1);
    let (a, b) = (&w[i - 1], &w[i]);
    let s = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
    let (qa, qb) = (a.q.to_array(), b.q.to_array());
    RobotConfig::from_array(&std::array::from_fn(|k| qa[k] + s * (qb[k] - qa[k])))
}

/// `refine solve fixtures/fig1.ron --seed 3 --out …` before the straight lift (the commit is
/// named in docs/pybullet-crosscheck.md):
/// r2 took m1 off the shelf by an arm roadmap edge that tilted it about 2.8° and dragged its
/// corner 1.0–1.4 mm into the shelf at t = 13.51–13.53 s (found by an outside PyBullet check);
/// the validator accepted it, the held box having the 2 mm resting tolerance.
#[test]
fn the_fig1_seed_3_lift_that_scraped_the_shelf_is_rejected() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/plans/fig1_seed3_before_straight_lift.ron");
    let plan = refine::export::read_plan_ron(&file).expect("the stored plan");
    let p = s.problem();
    let (r2, m1) = (
        p.robot_by_name("r2").expect("r2"),
        p.movable_by_name("m1").expect("m1"),
    );
    let shelf = p.fixed_by_name("shelf").expect("shelf");
    let report = validate(&s, &plan);
    let scrape = report.violations.iter().find_map(|v| match v {
        Violation::Collision {
            a, b, first, last, ..
        } if [*a, *b].contains(&geom::Body::Held {
            robot: r2,
            object: m1,
        }) && [*a, *b].contains(&geom::Body::Fixed(shelf)) =>
        {
            Some((*first, *last))
        }
        _ => None,
    });
    let (first, last) = scrape.unwrap_or_else(|| panic!("no m1–shelf contact in {report}"));
    assert!(
        (13.50..=13.52).contains(&first) && (13.53..=13.55).contains(&last),
        "{first}..{last} s: {report}"
    );
    // Nothing else is wrong with it: every violation is a held object touching a fixed one
    // (the same rule, elsewhere in the plan).
    for v in &report.violations {
        assert!(
            matches!(
                v,
                Violation::Collision {
                    a: geom::Body::Held { .. },
                    b: geom::Body::Fixed(_),
                    ..
                }
            ),
            "{v}"
        );
    }
}

/// The same problem and seed today: the plan validates under the stricter rule, and m1 leaves
/// the shelf straight up — clear of it from the grasp on, rising, and not turning.
#[test]
fn fig1_seed_3_lifts_m1_straight_off_the_shelf_and_validates() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    let options = SolveOptions {
        seed: 3,
        time_limit: Duration::from_secs(900),
        ..SolveOptions::default()
    };
    let plan = refinement::solve(&s, &options, &mut Silent).unwrap_or_else(|e| panic!("{e}"));
    let report = validate(&s, &plan);
    assert!(report.is_valid(), "{report}");

    let p = s.problem();
    let r2 = p.robot_by_name("r2").expect("r2");
    let transit = p.plan.sequence(r2)[0];
    let action = p.plan.action(transit);
    assert_eq!(action.kind, ActionKind::Transit);
    let gamma = plan.assignment.grasps[&transit].tcp_from_object;
    let grasp_t = plan
        .schedule
        .iter()
        .find(|span| span.action == transit)
        .expect("span")
        .end;
    let model = s.model(r2);
    let shape = p.object(action.object).shape;
    let region = p.region(action.to);
    let held_at = |t: f64| -> Pose { model.tcp_pose(&config_at(&plan, r2, t)) * gamma };
    let gap = |pose: &Pose| match region.contains(&shape, pose, 1e-9) {
        Err(hcsp_core::ContainViolation::NotResting(g)) => g,
        other => panic!("m1 held at {pose}: {other:?}"),
    };
    let lines = refine::transitions::LineOptions::default();
    // Where the straight lift ends (IK's error aside), and the arm roadmap home begins.
    let lift = lines.lift_height + lines.support_clearance - 2e-4;
    let at_grasp = held_at(grasp_t);
    let mut last_gap = gap(&at_grasp);
    assert!(
        last_gap > 0.0,
        "m1 touches the shelf at the grasp: {last_gap} m"
    );
    // Every 240 Hz sample until m1 is at the lift's height above the shelf.
    let k0 = (grasp_t * hcsp_core::SIMULATION_HZ).ceil() as usize;
    let mut lifted = false;
    for k in k0..k0 + 2400 {
        let pose = held_at(k as f64 / hcsp_core::SIMULATION_HZ);
        let g = gap(&pose);
        if g >= lift {
            lifted = true;
            break;
        }
        let turned = pose.rotation.angle_to(&at_grasp.rotation);
        let sideways = (pose.translation.vector - at_grasp.translation.vector)
            .xy()
            .norm();
        assert!(
            g >= last_gap - 1e-6,
            "m1 comes down at sample {k}: {g} m after {last_gap} m"
        );
        assert!(
            turned < 0.05_f64.to_radians(),
            "m1 turns {turned} rad at sample {k}"
        );
        assert!(
            sideways < 2e-4,
            "m1 moves {sideways} m sideways at sample {k}"
        );
        last_gap = g;
    }
    assert!(
        lifted,
        "m1 not lifted {lift} m within ten seconds: {last_gap} m"
    );
}
