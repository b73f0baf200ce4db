//! Steps 3 and 4 after Steps 1 and 2: roadmaps per action, the composite
//! search (asynchronous and synchronous), and the assembled plan checked by
//! the independent validator.

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests may unwrap

use hcsp_core::{
    ActionKind, ArmConfig, Assignment, ConstraintKind, Plan, RobotConfig, RobotId, Stats, Step,
};
use kin::Scenario;
use prm::RobotRoadmap;
use refine::composite::{self, Composite, CompositeOptions, CompositeRequest, Schedule};
use refine::motion::{self, MotionOptions, MotionRequest, Roadmaps, SegmentKind};
use refine::placements::{self, PlacementOptions, PlacementRequest, Placements};
use refine::transitions::{self, TransitionOptions, TransitionRequest, Transitions};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

mod lockstep;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// Steps 1–3 with the backtracking the orchestrator will do: a Step-2 failure
/// naming a placement sample discards it (back to Step 1); a Step-3 failure
/// asks Step 2 for another transition configuration of its action's pair.
struct Refined {
    placements: Placements,
    transitions: Transitions,
    roadmaps: Roadmaps,
    backtracks: usize,
    step3_s: f64,
}

fn steps123(sc: &Scenario, seed: u64, max_backtracks: usize) -> Refined {
    steps123_from(sc, seed, max_backtracks, BTreeMap::new())
}

/// [`steps123`] with Step 2 starting at the given attempts (Step 4 asked for
/// other transition configurations of these transits).
fn steps123_from(
    sc: &Scenario,
    seed: u64,
    max_backtracks: usize,
    mut attempts: BTreeMap<hcsp_core::ActionId, u64>,
) -> Refined {
    let mut discarded = BTreeSet::new();
    let motion_attempts = BTreeMap::new();
    let mut backtracks = 0;
    loop {
        let placed = placements::solve(
            sc,
            &PlacementRequest {
                seed,
                options: PlacementOptions::default(),
                discarded: &discarded,
                required: &[],
            },
        )
        .expect("placements");
        let request = TransitionRequest {
            seed,
            options: TransitionOptions::default(),
            placements: &placed,
            attempts: &attempts,
        };
        let t = match transitions::solve(sc, &request) {
            Ok(t) => t,
            Err(e) => {
                assert!(backtracks < max_backtracks, "Step 2: {e}");
                let sample = e.placement.expect("a placement to discard");
                assert!(discarded.insert(sample));
                backtracks += 1;
                continue;
            }
        };
        let started = Instant::now();
        let out = motion::solve(
            sc,
            &MotionRequest {
                seed,
                options: MotionOptions::default(),
                placements: &placed,
                transitions: &t,
                attempts: &motion_attempts,
            },
        );
        let step3_s = started.elapsed().as_secs_f64();
        match out {
            Ok(roadmaps) => {
                return Refined {
                    placements: placed,
                    transitions: t,
                    roadmaps,
                    backtracks,
                    step3_s,
                };
            }
            Err(e) => {
                assert!(backtracks < max_backtracks, "Step 3: {e}");
                assert_eq!(e.cause.constraint, ConstraintKind::Motion);
                assert_eq!(e.cause.action, Some(e.action));
                let p = &sc.problem().plan;
                let transit = match p.action(e.action).kind {
                    ActionKind::Transit => e.action,
                    ActionKind::Transfer => p.partner(e.action).unwrap(),
                };
                *attempts.entry(transit).or_insert(0) += 1;
                backtracks += 1;
            }
        }
    }
}

fn step4(sc: &Scenario, r: &Refined, seed: u64, schedule: Schedule) -> (Composite, f64) {
    let (out, t) = try_step4(sc, r, seed, schedule);
    (out.unwrap_or_else(|e| panic!("{e}")), t)
}

fn try_step4(
    sc: &Scenario,
    r: &Refined,
    seed: u64,
    schedule: Schedule,
) -> (Result<Composite, Box<composite::CompositeFailure>>, f64) {
    let started = Instant::now();
    let out = composite::solve(
        sc,
        &CompositeRequest {
            seed,
            attempt: 0,
            options: CompositeOptions {
                schedule,
                ..CompositeOptions::default()
            },
            placements: &r.placements,
            roadmaps: &r.roadmaps,
        },
    );
    (out, started.elapsed().as_secs_f64())
}

fn assemble(sc: &Scenario, r: &Refined, c: &Composite, seed: u64) -> Plan {
    let mut stats = Stats::default();
    *stats.step_mut(Step::Placements) = r.placements.stats.clone();
    *stats.step_mut(Step::Transitions) = r.transitions.stats.clone();
    *stats.step_mut(Step::Motion) = r.roadmaps.stats.clone();
    *stats.step_mut(Step::Composite) = c.stats.clone();
    Plan {
        problem: sc.problem().name.clone(),
        seed,
        assignment: Assignment {
            placements: r
                .placements
                .chosen
                .iter()
                .map(|(a, p)| (*a, p.pose))
                .collect(),
            grasps: r.transitions.grasps.clone(),
            configs: r.transitions.configs.clone(),
        },
        added_orderings: r.placements.added_orderings.clone(),
        trajectories: c.trajectories.clone(),
        schedule: c.schedule.clone(),
        stats,
    }
}

/// Runs all four steps and validates the plan; returns it with the makespan.
fn run(name: &str, seed: u64, schedule: Schedule, backtracks: usize) -> (Plan, Composite) {
    let sc = Scenario::load(fixture(name)).unwrap();
    let r = steps123(&sc, seed, backtracks);
    let (c, step4_s) = step4(&sc, &r, seed, schedule);
    check(&sc, &r, &c, seed, name, schedule, step4_s)
}

/// Assembles and validates the plan (printing the timings).
fn check(
    sc: &Scenario,
    r: &Refined,
    c: &Composite,
    seed: u64,
    name: &str,
    schedule: Schedule,
    step4_s: f64,
) -> (Plan, Composite) {
    let plan = assemble(sc, r, c, seed);
    println!(
        "{name} seed {seed} {schedule:?}: {} backtracks, Step 3 {:.3} s ({} segments, {} vertices), \
         Step 4 {:.3} s ({} iterations), makespan {:.2} s ({} steps)",
        r.backtracks,
        r.step3_s,
        r.roadmaps.segment_count(),
        r.roadmaps.stats.roadmap_vertices,
        step4_s,
        c.search.counters.iterations,
        c.makespan,
        c.makespan_steps
    );
    let report = refine::validate::validate(sc, &plan);
    if !report.is_valid() {
        for (rm, ends) in r.roadmaps.robots.iter().zip(&c.segment_ends) {
            for (s, e) in rm.segments.iter().zip(ends) {
                println!("  {:?} {:?} {:?} ends {e:.4}", rm.robot, s.action, s.kind);
            }
        }
    }
    assert!(report.is_valid(), "{name} {schedule:?}: {report}");
    (plan, c.clone())
}

#[test]
fn single_plans_three_segments_per_action_and_validates() {
    let sc = Scenario::load(fixture("single.ron")).unwrap();
    let r = steps123(&sc, 1, 10);
    let robot = &r.roadmaps.robots[0];
    assert_eq!(robot.robot, RobotId::new(0));
    let kinds: Vec<SegmentKind> = robot.segments.iter().map(|s| s.kind).collect();
    use SegmentKind::*;
    assert_eq!(
        kinds,
        [
            Base, Approach, Enter, Leave, Retract, Base, Approach, Enter, Leave, Retract
        ]
    );
    let seq = sc.problem().plan.sequence(RobotId::new(0));
    let object = sc.problem().plan.action(seq[0]).object;
    // The straight approach completes; the object is held from the grasp until the placement.
    let held: Vec<bool> = robot.segments.iter().map(|s| s.hold.is_some()).collect();
    assert_eq!(
        held,
        [
            false, false, false, true, true, true, true, true, false, false
        ]
    );
    // What is held is the transit's object, on the tcp link, with the grasp Step 2 chose.
    let tcp = sc.model(RobotId::new(0)).tcp_link();
    let gamma = r.transitions.grasps[&seq[0]].tcp_from_object;
    for h in robot.segments.iter().filter_map(|s| s.hold.as_ref()) {
        assert_eq!((h.object, h.link), (object, tcp));
        assert_eq!(h.link_from_object, gamma);
    }
    let completes: Vec<bool> = robot.segments.iter().map(|s| s.completes).collect();
    assert_eq!(
        completes,
        [
            false, false, true, false, false, false, false, true, false, false
        ]
    );
    // The straight lines are Step 2's: chain roadmaps through its IK points, followed as they
    // are, which move the tcp along a straight line (within IK's tolerance at each point);
    // the lift after the grasp and the descent before the placement go along the region's
    // normal (z up here) by LineOptions' lift height.
    let model = sc.model(RobotId::new(0));
    let lines = refine::transitions::LineOptions::default();
    for s in robot
        .segments
        .iter()
        .filter(|s| matches!(s.kind, Enter | Leave))
    {
        let segment = s.segment();
        assert!(segment.keep_path, "{:?} is followed as it is", s.kind);
        let RobotRoadmap::Arm(map) = s.roadmap.as_ref() else {
            panic!("{:?} is an arm motion", s.kind);
        };
        assert_eq!(map.edge_count() + 1, map.vertex_count(), "a chain");
        let tcp_at = |v: usize| {
            model
                .tcp_pose(&RobotConfig {
                    base: s.rest.base,
                    arm: ArmConfig(*map.config(prm::VertexId::new(v))),
                })
                .translation
                .vector
        };
        let (first, last) = (tcp_at(0), tcp_at(map.vertex_count() - 1));
        let dir = (last - first).normalize();
        for v in 0..map.vertex_count() {
            let off = tcp_at(v) - first;
            let across = (off - dir * off.dot(&dir)).norm();
            assert!(across < 1e-3, "{:?}: {across} m off the line", s.kind);
        }
        let vertical =
            s.action == seq[0] && s.kind == Leave || s.action == seq[1] && s.kind == Enter;
        if vertical {
            assert!(
                dir.z.abs() > 0.999,
                "{:?} of {:?} goes up or down: {dir}",
                s.kind,
                s.action
            );
            let rise = (last - first).norm();
            assert!((rise - lines.lift_height).abs() < 1e-3, "lifted {rise} m");
        }
    }
    assert!(r.roadmaps.stats.roadmap_vertices > 300);
    assert!(r.roadmaps.stats.samples > 0 && r.roadmaps.stats.collision_checks > 0);
    run("single.ron", 1, Schedule::Async, 10);
}

#[test]
fn step3_is_deterministic_for_a_seed() {
    let sc = Scenario::load(fixture("single.ron")).unwrap();
    let a = steps123(&sc, 4, 10);
    let b = steps123(&sc, 4, 10);
    let sizes = |r: &Refined| {
        r.roadmaps.robots[0]
            .segments
            .iter()
            .map(|s| {
                (
                    s.roadmap.view().vertex_count(),
                    s.roadmap.view().edge_count(),
                    s.path_cost,
                )
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(sizes(&a), sizes(&b));
    let (ca, _) = step4(&sc, &a, 4, Schedule::Async);
    let (cb, _) = step4(&sc, &b, 4, Schedule::Async);
    assert_eq!(ca.trajectories, cb.trajectories);
}

#[test]
fn crossing_async_is_valid_and_no_slower_than_sync() {
    async_versus_sync("crossing.ron", 1, 20, true);
}

/// The asynchronous plan validates; the synchronous one of the same Steps 1–3
/// values validates too and is no shorter (a synchronous plan is an asynchronous
/// one: Step 4 keeps it when it is shorter). Unless `sync_must_solve`, lockstep
/// may collide instead (it only detects collisions), with a typed cause.
fn async_versus_sync(name: &str, seed: u64, backtracks: usize, sync_must_solve: bool) {
    let sc = Scenario::load(fixture(name)).unwrap();
    // A parking conflict (a finished robot in the way of a later action) asks
    // Step 2 for another transition configuration of the parked robot's last pair.
    let mut attempts = BTreeMap::new();
    let (r, fast, t) = loop {
        let r = steps123_from(&sc, seed, backtracks, attempts.clone());
        match try_step4(&sc, &r, seed, Schedule::Async) {
            (Ok(c), t) => break (r, c, t),
            (Err(e), _) => match e.error {
                composite::CompositeError::Parking { last, .. } => {
                    println!("{name}: {e}");
                    let p = &sc.problem().plan;
                    let transit = match p.action(last).kind {
                        ActionKind::Transit => last,
                        ActionKind::Transfer => p.partner(last).unwrap(),
                    };
                    let n = attempts.entry(transit).or_insert(0);
                    *n += 1;
                    assert!(*n < 20, "{e}");
                }
                _ => panic!("{e}"),
            },
        }
    };
    check(&sc, &r, &fast, seed, name, Schedule::Async, t);
    match try_step4(&sc, &r, seed, Schedule::Sync) {
        (Ok(sync), t) => {
            check(&sc, &r, &sync, seed, name, Schedule::Sync, t);
            let bounds = lockstep::lockstep(
                sc.problem(),
                &sync.orderings,
                &sync.schedule,
                &sync.trajectories,
            )
            .unwrap_or_else(|why| panic!("{name} Sync is not in lockstep: {why}"));
            assert!((bounds.last().unwrap() - sync.makespan).abs() < 1e-9);
            // The asynchronous plan of the same problem is not in lockstep
            // (else the check would prove nothing).
            let not = lockstep::lockstep(
                sc.problem(),
                &fast.orderings,
                &fast.schedule,
                &fast.trajectories,
            );
            assert!(not.is_err(), "{name}: the async plan runs in lockstep");
            assert!(
                fast.makespan <= sync.makespan + 1e-9,
                "async {} s, sync {} s",
                fast.makespan,
                sync.makespan
            );
        }
        (Err(e), _) => {
            println!("{name} Sync: {e}");
            assert!(!sync_must_solve, "{name} Sync: {e}");
            // Nothing to compare the asynchronous plan with; it must still
            // respect its own lower bound.
            assert!(
                fast.makespan_lower_bound > 0.0
                    && fast.makespan_lower_bound <= fast.makespan + 1e-9,
                "bound {} s, makespan {} s",
                fast.makespan_lower_bound,
                fast.makespan
            );
            assert!(
                matches!(
                    e.error,
                    composite::CompositeError::Drrt(drrt::DrrtError::SyncCollision { .. })
                ),
                "{e}"
            );
            assert_eq!(e.cause.constraint, ConstraintKind::CFree);
            assert_eq!(e.cause.subjects.len(), 2);
        }
    }
}

#[test]
fn tiny_region_waits_for_the_added_ordering() {
    let (plan, c) = run("tiny_region.ron", 1, Schedule::Async, 20);
    assert_eq!(plan.added_orderings.len(), 1, "{:?}", plan.added_orderings);
    let o = plan.added_orderings[0];
    let span = |a| *c.schedule.iter().find(|s| s.action == a).unwrap();
    // r1 places p on the pad only after r2 has grasped q there.
    assert!(
        span(o.before).end <= span(o.after).end,
        "{:?} vs {:?}",
        span(o.before),
        span(o.after)
    );
    assert!(c.orderings.contains(&o));
}

#[test]
fn a_blocked_goal_is_a_motion_failure_naming_the_action_and_segment() {
    let sc = Scenario::load(fixture("single.ron")).unwrap();
    let r = steps123(&sc, 1, 10);
    // Put the transit's base pose inside table "b": the base motion's goal collides.
    let mut t = r.transitions.clone();
    let transit = sc.problem().plan.sequence(RobotId::new(0))[0];
    let q = t.configs.get_mut(&transit).unwrap();
    q.base.x = 1.5;
    q.base.y = 0.0;
    let e = motion::solve(
        &sc,
        &MotionRequest {
            seed: 1,
            options: MotionOptions::default(),
            placements: &r.placements,
            transitions: &t,
            attempts: &BTreeMap::new(),
        },
    )
    .expect_err("goal in a table");
    assert_eq!(e.action, transit);
    assert_eq!(e.segment, SegmentKind::Base);
    assert_eq!(e.cause.constraint, ConstraintKind::Motion);
    assert_eq!(e.cause.action, Some(transit));
    assert!(
        matches!(
            e.error,
            motion::MotionError::Roadmap(prm::PrmError::InvalidGoal { .. })
        ),
        "{e}"
    );
    assert!(e.to_string().contains("r1 action 0"), "{e}");
}

/// The composite search (prioritized planning off: it has no iteration
/// budget) stops at its iteration limit with a typed failure. One iteration
/// is one greedy step or oracle expansion: far too few to take both robots of
/// crossing.ron through several roadmap vertices each to their goals.
#[test]
fn an_iteration_limit_is_a_typed_step4_failure() {
    let sc = Scenario::load(fixture("crossing.ron")).unwrap();
    let r = steps123(&sc, 1, 20);
    let e = composite::solve(
        &sc,
        &CompositeRequest {
            seed: 1,
            attempt: 0,
            options: CompositeOptions {
                max_iterations: 1,
                prioritized: false,
                ..CompositeOptions::default()
            },
            placements: &r.placements,
            roadmaps: &r.roadmaps,
        },
    )
    .expect_err("one iteration cannot solve crossing.ron");
    assert!(
        matches!(
            e.error,
            composite::CompositeError::Drrt(drrt::DrrtError::IterationLimit { iterations: 1, .. })
        ),
        "{e}"
    );
    assert_eq!(e.cause.constraint, ConstraintKind::Motion);
    assert_eq!(e.stats.failures, 1);
}

/// When the priority tree finds no plan within its budget, Step 4 returns the
/// synchronous plan of the same problem (a lockstep plan is an asynchronous one
/// too) before it tries the composite search: with one tree node the robots'
/// solo paths through crossing.ron's passage meet and the tree runs out, and
/// with one iteration the composite search could not have found the plan. Whether
/// the solo paths meet, and whether the lockstep plan of those Steps 1–3 values is
/// free (it only detects collisions), depends on the roadmaps: the first of a few
/// seeds where both hold. A seed where the tree runs out and Step 4 fails must be
/// one whose lockstep plan collides.
#[test]
fn a_priority_tree_out_of_budget_falls_back_on_the_synchronous_plan() {
    let sc = Scenario::load(fixture("crossing.ron")).unwrap();
    let mut fell_back = Vec::new();
    for seed in 1..=8 {
        let r = steps123(&sc, seed, 20);
        let solve = |priority_nodes: usize| {
            composite::solve(
                &sc,
                &CompositeRequest {
                    seed,
                    attempt: 0,
                    options: CompositeOptions {
                        max_iterations: 1,
                        priority_nodes,
                        ..CompositeOptions::default()
                    },
                    placements: &r.placements,
                    roadmaps: &r.roadmaps,
                },
            )
        };
        let c = match solve(1) {
            Ok(c) => c,
            Err(e) => {
                // The tree ran out and so did the one-iteration composite search: the
                // fallback between them must have had nothing to offer.
                let (sync, _) = try_step4(&sc, &r, seed, Schedule::Sync);
                let why = sync.err().unwrap_or_else(|| {
                    panic!("seed {seed}: {e}, yet the lockstep plan of the same values is free")
                });
                assert!(
                    matches!(
                        why.error,
                        composite::CompositeError::Drrt(drrt::DrrtError::SyncCollision { .. })
                    ),
                    "seed {seed}: {why}"
                );
                println!("seed {seed}: the tree ran out and the lockstep plan collides ({why})");
                continue;
            }
        };
        if c.search.source != drrt::PlanSource::Synchronous {
            // The solo paths did not meet: one node was enough.
            assert_eq!(
                c.search.source,
                drrt::PlanSource::Prioritized,
                "seed {seed}: {:?}",
                c.search
            );
            continue;
        }
        lockstep::lockstep(sc.problem(), &c.orderings, &c.schedule, &c.trajectories)
            .unwrap_or_else(|why| panic!("seed {seed}: the fallback is not in lockstep: {why}"));
        check(&sc, &r, &c, seed, "crossing.ron", Schedule::Async, 0.0);
        // With its default budget the tree plans it, asynchronously and no longer.
        let tree = solve(CompositeOptions::default().priority_nodes)
            .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(
            tree.search.source,
            drrt::PlanSource::Prioritized,
            "seed {seed}: {:?}",
            tree.search
        );
        assert!(tree.makespan <= c.makespan + 1e-9, "seed {seed}");
        fell_back.push(seed);
        break;
    }
    assert!(
        !fell_back.is_empty(),
        "the tree never fell back on seeds 1-8"
    );
}

/// The only Fig. 1 test of Steps 3–4 on their own. The lockstep baseline
/// collides on seed 1 (phase 5), so only the asynchronous plan's bound is
/// checked there.
#[test]
fn fig1_async_is_valid_and_sync_collides_or_is_no_faster() {
    // Most cabinet placements are unreachable: Step 2 sends samples back to Step 1 (see
    // tests/transitions.rs), and Step 3 may ask Step 2 for other configurations.
    async_versus_sync("fig1.ron", 1, 300, false);
}

/// With one robot there is nobody to wait for: the lockstep costs nothing, and
/// the synchronous plan (shortcut and tightened like the asynchronous one) is
/// as short as the asynchronous plan of the same Steps 1–3 values.
#[test]
fn with_one_robot_sync_and_async_give_the_same_makespan() {
    // Seed 1 failed this (sync 0.245 s longer) while the lockstep paths went down the
    // roadmaps' edge lengths instead of their times.
    for seed in 1..=3 {
        one_robot_sync_and_async(seed);
    }
}

fn one_robot_sync_and_async(seed: u64) {
    let sc = Scenario::load(fixture("single.ron")).unwrap();
    let r = steps123(&sc, seed, 20);
    let (fast, t) = step4(&sc, &r, seed, Schedule::Async);
    check(&sc, &r, &fast, seed, "single.ron", Schedule::Async, t);
    let (sync, t) = step4(&sc, &r, seed, Schedule::Sync);
    check(&sc, &r, &sync, seed, "single.ron", Schedule::Sync, t);
    lockstep::lockstep(
        sc.problem(),
        &sync.orderings,
        &sync.schedule,
        &sync.trajectories,
    )
    .unwrap_or_else(|why| panic!("seed {seed}: sync is not in lockstep: {why}"));
    assert!(
        (fast.makespan - sync.makespan).abs() < 1e-9,
        "seed {seed}: async {} s, sync {} s",
        fast.makespan,
        sync.makespan
    );
}
