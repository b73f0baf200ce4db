//! Step 1 alone: placements per region, orderings only where geometry forces
//! them, infeasibility before any IK, stable sample numbering for backtracking.

use hcsp_core::{
    ActionId, ActionKind, ConstraintKind, Ordering, Problem, SURFACE_TOLERANCE, Subject,
};
use kin::Scenario;
use refine::placements::{self, PlacementOptions, PlacementRequest, Placements};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn solve(
    scenario: &Scenario,
    seed: u64,
    discarded: &BTreeSet<(ActionId, usize)>,
) -> Result<Placements, Box<placements::PlacementFailure>> {
    placements::solve(
        scenario,
        &PlacementRequest {
            seed,
            options: PlacementOptions::default(),
            discarded,
            required: &[],
        },
    )
}

fn action(p: &Problem, robot: &str, index: usize) -> ActionId {
    p.plan.sequence(p.robot_by_name(robot).expect("robot"))[index]
}

#[test]
fn fig1_gets_a_contained_collision_free_placement_per_transfer_and_no_ordering() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    let p = s.problem();
    let out = solve(&s, 1, &BTreeSet::new()).expect("placements");
    let transfers: Vec<ActionId> = p
        .plan
        .action_ids()
        .filter(|&a| p.plan.action(a).kind == ActionKind::Transfer)
        .collect();
    assert_eq!(out.chosen.len(), transfers.len());
    for &t in &transfers {
        let a = p.plan.action(t);
        let pose = out.pose(t).expect("chosen");
        p.region(a.to)
            .contains(&p.object(a.object).shape, &pose, SURFACE_TOLERANCE)
            .expect("Contain");
    }
    // The shelf (0.2 x 0.8 m) and the cabinet take all four boxes at once:
    // the most constrained problem is solvable, so least commitment adds nothing.
    assert!(out.added_orderings.is_empty(), "{:?}", out.added_orderings);
    // Every pair of stays in one region is collision-free (all may coexist here).
    let mut layout = s.initial_layout().clone();
    for (i, a) in out.occupancies.iter().enumerate() {
        for b in &out.occupancies[i + 1..] {
            if a.region == b.region
                && a.object != b.object
                && a.added_by.is_some()
                && b.added_by.is_some()
            {
                layout.set_pose(a.object, &a.pose);
                layout.set_pose(b.object, &b.pose);
                assert!(!layout.objects_collide(a.object, b.object));
            }
        }
    }
    assert!(out.stats.samples > 0 && out.stats.collision_checks > 0);
}

#[test]
fn placements_are_deterministic_per_seed() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    let a = solve(&s, 5, &BTreeSet::new()).expect("a");
    let b = solve(&s, 5, &BTreeSet::new()).expect("b");
    let c = solve(&s, 6, &BTreeSet::new()).expect("c");
    assert_eq!(a.chosen, b.chosen);
    assert_eq!(a.obstacles, b.obstacles);
    assert_ne!(a.chosen, c.chosen);
}

#[test]
fn a_region_too_small_for_two_objects_gets_an_ordering() {
    let s = Scenario::load(fixture("tiny_region.ron")).expect("tiny_region");
    let p = s.problem();
    let out = solve(&s, 1, &BTreeSet::new()).expect("placements");
    // p can go on the pad only after r2 has taken q away.
    let expected = Ordering {
        before: action(p, "r2", 0),
        after: action(p, "r1", 1),
    };
    assert_eq!(out.added_orderings, vec![expected]);
    // And q's return to table "a" needs nothing: "a" is large.
    p.plan
        .precedence_with(&out.added_orderings)
        .expect("still acyclic");
}

#[test]
fn an_object_larger_than_its_region_is_infeasible_before_any_ik() {
    let path = fixture("tiny_region.ron");
    let src = std::fs::read_to_string(&path).expect("read");
    // q stays where it is; p is larger than the pad.
    let src = src.replace(
        "Movable(name: \"p\", shape: Box(half_extents: (0.035, 0.025, 0.075))",
        "Movable(name: \"p\", shape: Box(half_extents: (0.06, 0.05, 0.075))",
    );
    let s = Scenario::new(Problem::from_ron_str(&src, &path).expect("problem"), &path)
        .expect("scenario");
    let err = solve(&s, 1, &BTreeSet::new()).expect_err("infeasible");
    assert_eq!(err.cause.constraint, ConstraintKind::Contain);
    assert_eq!(
        err.cause.subjects,
        vec![Subject::Movable(
            s.problem().movable_by_name("p").expect("p")
        )]
    );
    assert!(
        err.detail.starts_with("Contain: p in pad"),
        "{}",
        err.detail
    );
    assert_eq!(err.stats.ik_calls, 0);
}

#[test]
fn discarded_samples_are_never_chosen_and_others_keep_their_numbers() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    let p = s.problem();
    let first = solve(&s, 3, &BTreeSet::new()).expect("first");
    let t = action(p, "r2", 1); // m1 into the cabinet
    let chosen = first.chosen[&t];
    let discarded: BTreeSet<_> = [(t, chosen.sample)].into();
    let second = solve(&s, 3, &discarded).expect("second");
    assert_ne!(second.chosen[&t].sample, chosen.sample);
    assert_ne!(second.chosen[&t].pose, chosen.pose);
    // The other transfers draw from their own streams: same candidates, same choices here.
    let other = action(p, "r1", 1);
    assert_eq!(second.chosen[&other], first.chosen[&other]);
}

#[test]
fn the_obstacle_cache_lists_objects_that_may_be_there() {
    let s = Scenario::load(fixture("fig1.ron")).expect("fig1");
    let p = s.problem();
    let out = solve(&s, 1, &BTreeSet::new()).expect("placements");
    let m = |n: &str| p.movable_by_name(n).expect("object");
    // r1's first transit grasps m1 on table 1: m2 is there (initial pose); m1 itself is not an obstacle.
    let first = &out.obstacles[&action(p, "r1", 0)];
    assert!(
        first
            .movable
            .contains(&(m("m2"), p.object(m("m2")).initial_pose))
    );
    assert!(first.movable.iter().all(|(o, _)| *o != m("m1")));
    // r2's transit to m1 on the shelf: m1 is the target, so not listed; m3 may be on the shelf then.
    let r2_first = &out.obstacles[&action(p, "r2", 0)];
    assert!(r2_first.movable.iter().all(|(o, _)| *o != m("m1")));
    let m3_on_shelf = out.pose(action(p, "r1", 3)).expect("m3's shelf placement");
    assert!(r2_first.movable.contains(&(m("m3"), m3_on_shelf)));
    // Fixed objects near the shelf include the shelf itself and the middle walls.
    let shelf = p.fixed_by_name("shelf").expect("shelf");
    assert!(r2_first.fixed.contains(&shelf));
    assert!(
        !r2_first
            .fixed
            .contains(&p.fixed_by_name("wall_right_east").expect("wall"))
    );
}
