//! The whole refinement: Steps 1–4 with backtracking, checked by the
//! independent validator.

use kin::Scenario;
use refine::composite::Schedule;
use refine::refinement::{self, Silent, SolveError, SolveOptions, Step};
use std::path::{Path, PathBuf};
use std::time::Duration;

mod lockstep;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn solve(
    name: &str,
    seed: u64,
    schedule: Schedule,
) -> (Scenario, Result<hcsp_core::Plan, Box<SolveError>>) {
    let s = Scenario::load(fixture(name)).expect("scenario");
    let options = SolveOptions {
        seed,
        time_limit: Duration::from_secs(60),
        ..SolveOptions::default()
    }
    .with_schedule(schedule);
    let out = refinement::solve(&s, &options, &mut Silent);
    (s, out)
}

#[test]
fn single_is_solved_and_the_plan_validates() {
    let (s, plan) = solve("single.ron", 1, Schedule::Async);
    let plan = plan.unwrap_or_else(|e| panic!("{e}"));
    let report = refine::validate::validate(&s, &plan);
    assert!(report.is_valid(), "{report}");
    assert!(plan.makespan() > 0.0);
    assert_eq!(plan.schedule.len(), 2);
}

#[test]
fn a_region_too_small_for_two_makes_the_plan_wait() {
    let (s, plan) = solve("tiny_region.ron", 1, Schedule::Async);
    let plan = plan.unwrap_or_else(|e| panic!("{e}"));
    let report = refine::validate::validate(&s, &plan);
    assert!(report.is_valid(), "{report}");
    let p = s.problem();
    let r = |n: &str| p.robot_by_name(n).expect("robot");
    let (removal, addition) = (p.plan.sequence(r("r2"))[0], p.plan.sequence(r("r1"))[1]);
    assert_eq!(plan.added_orderings.len(), 1);
    let end = |a| {
        plan.schedule
            .iter()
            .find(|x| x.action == a)
            .expect("span")
            .end
    };
    assert!(
        end(removal) <= end(addition),
        "p placed at {} before q removed at {}",
        end(addition),
        end(removal)
    );
}

#[test]
fn crossing_solves_async_and_sync_and_both_validate() {
    // (fig1: see the fig1_seed_* tests below.)
    // Seed 1: for many seeds the lockstep baseline finds no collision-free
    // phases in the single 1 m passage within the time limit.
    let (name, seed) = ("crossing.ron", 1);
    {
        let (s, a) = solve(name, seed, Schedule::Async);
        let a = a.unwrap_or_else(|e| panic!("{name} seed {seed} async: {e}"));
        let report = refine::validate::validate(&s, &a);
        assert!(report.is_valid(), "{name} seed {seed} async: {report}");
        let (_, b) = solve(name, seed, Schedule::Sync);
        let b = b.unwrap_or_else(|e| panic!("{name} seed {seed} sync: {e}"));
        let report = refine::validate::validate(&s, &b);
        assert!(report.is_valid(), "{name} seed {seed} sync: {report}");
        // The sync plan runs in lockstep phases, the async one does not
        // (Schedule::Sync routed to the asynchronous planner would fail here).
        let in_lockstep = |plan: &hcsp_core::Plan| {
            let mut orderings = s.problem().plan.orderings().to_vec();
            orderings.extend(&plan.added_orderings);
            lockstep::lockstep(s.problem(), &orderings, &plan.schedule, &plan.trajectories)
        };
        if let Err(why) = in_lockstep(&b) {
            panic!("{name} seed {seed} sync is not in lockstep: {why}");
        }
        assert!(
            in_lockstep(&a).is_err(),
            "{name} seed {seed}: async in lockstep"
        );
        for plan in [&a, &b] {
            let bound = plan.stats.makespan_lower_bound_s.expect("Step 4 ran");
            assert!(bound > 0.0 && bound <= plan.makespan() + 1e-9, "{bound}");
        }
        println!(
            "{name} seed {seed}: async {:.2} s ({} steps, planned in {:.2} s, {} backtracks), sync {:.2} s",
            a.makespan(),
            a.makespan_steps(),
            a.stats.planning_time_s,
            a.stats.backtracks.len(),
            b.makespan()
        );
        // Which schedule is shorter is an experiment's result (issue 5), not a
        // property of a correct plan: the asynchronous search returns its first
        // composite path, re-timed, and does not yet optimise the makespan.
    }
}

#[test]
fn the_same_seed_gives_the_same_plan() {
    let (_, a) = solve("crossing.ron", 4, Schedule::Async);
    let (_, b) = solve("crossing.ron", 4, Schedule::Async);
    let (a, b) = (a.expect("a"), b.expect("b"));
    assert_eq!(a.trajectories, b.trajectories);
    assert_eq!(a.assignment, b.assignment);
}

/// A solve with `limit` while, if `beside` is given, another solve of that
/// fixture and seed runs in a second thread (a loaded machine, sharing the
/// cores and caches with real work).
fn solve_beside(
    name: &str,
    seed: u64,
    limit: Duration,
    beside: Option<(&str, u64)>,
) -> hcsp_core::Plan {
    let s = Scenario::load(fixture(name)).expect("scenario");
    let options = SolveOptions {
        seed,
        time_limit: limit,
        ..SolveOptions::default()
    };
    std::thread::scope(|scope| {
        let other = beside.map(|(other, other_seed)| {
            scope.spawn(move || {
                let s = Scenario::load(fixture(other)).expect("scenario");
                let options = SolveOptions {
                    seed: other_seed,
                    time_limit: Duration::from_secs(600),
                    ..SolveOptions::default()
                };
                refinement::solve(&s, &options, &mut Silent).is_ok()
            })
        });
        let plan = refinement::solve(&s, &options, &mut Silent)
            .unwrap_or_else(|e| panic!("{name} seed {seed}, {limit:?}: {e}"));
        if let Some(h) = other {
            assert!(
                h.join().expect("the solve beside"),
                "the solve beside failed"
            );
        }
        plan
    })
}

/// The plans of two solves are the same: trajectories, schedule, assignment.
fn assert_same_plan(a: &hcsp_core::Plan, b: &hcsp_core::Plan, what: &str) {
    assert_eq!(a.assignment, b.assignment, "{what}: assignment");
    assert_eq!(a.schedule, b.schedule, "{what}: schedule");
    assert_eq!(a.trajectories.len(), b.trajectories.len(), "{what}");
    for (ta, tb) in a.trajectories.iter().zip(&b.trajectories) {
        // The first difference, not two screens of waypoints.
        let first = ta
            .waypoints
            .iter()
            .zip(&tb.waypoints)
            .position(|(x, y)| x != y);
        assert!(
            first.is_none() && ta.waypoints.len() == tb.waypoints.len(),
            "{what}: {:?}'s trajectories differ ({} and {} waypoints), first at waypoint {first:?}: {:?} vs {:?}",
            ta.robot,
            ta.waypoints.len(),
            tb.waypoints.len(),
            first.map(|k| ta.waypoints[k]),
            first.map(|k| tb.waypoints[k]),
        );
    }
}

/// Searches are bounded by work, not by the clock: the same seed gives the
/// same plan with a 60 s and a 600 s limit, and with another solve running
/// beside it (a slower, loaded machine).
#[test]
fn crossing_gives_the_same_plan_with_a_longer_limit_or_a_solve_beside() {
    let quiet = solve_beside("crossing.ron", 1, Duration::from_secs(60), None);
    let long = solve_beside("crossing.ron", 1, Duration::from_secs(600), None);
    assert_same_plan(&quiet, &long, "60 s vs 600 s");
    let loaded = solve_beside(
        "crossing.ron",
        1,
        Duration::from_secs(60),
        Some(("crossing.ron", 4)),
    );
    assert_same_plan(&quiet, &loaded, "alone vs beside another solve");
}

#[test]
fn the_time_limit_ends_with_a_typed_error_naming_the_step() {
    let s = Scenario::load(fixture("fig1.ron")).expect("scenario");
    let options = SolveOptions {
        seed: 1,
        time_limit: Duration::from_millis(1),
        ..SolveOptions::default()
    };
    let e = refinement::solve(&s, &options, &mut Silent).expect_err("1 ms is too short");
    match &*e {
        SolveError::TimeLimit { step, limit, stats } => {
            assert_eq!(*limit, Duration::from_millis(1));
            assert!(e.to_string().contains(&step.to_string()), "{e}");
            // Only once the limit has passed (a lower bound on the clock,
            // which a loaded machine cannot break).
            assert!(stats.planning_time_s >= 0.001, "{}", stats.planning_time_s);
            // Step 4 needs Fig. 1's roadmaps (seconds of work): never reached.
            assert_eq!(*stats.step(Step::Composite), Default::default(), "{e}");
            assert_ne!(*step, Step::Composite, "{e}");
        }
        other => panic!("expected a time limit, got {other}"),
    }
}

/// A stop flag raised before the run stops it before Step 1 samples anything, with its own
/// error (not a time limit); one that is never raised leaves the plan as it is.
#[test]
fn a_raised_stop_flag_ends_the_run_and_an_unraised_one_changes_nothing() {
    let s = Scenario::load(fixture("single.ron")).expect("scenario");
    let stop = hcsp_core::StopFlag::new();
    let options = SolveOptions {
        seed: 1,
        stop: Some(stop.clone()),
        ..SolveOptions::default()
    };
    let with_flag = refinement::solve(&s, &options, &mut Silent).expect("a plan");
    let (_, without) = solve("single.ron", 1, Schedule::Async);
    let without = without.expect("a plan");
    assert_eq!(with_flag.trajectories, without.trajectories);
    assert_eq!(with_flag.assignment, without.assignment);
    stop.raise();
    let e = refinement::solve(&s, &options, &mut Silent).expect_err("stopped");
    assert!(
        matches!(
            *e,
            SolveError::Stopped {
                step: Step::Placements,
                ..
            }
        ),
        "{e}"
    );
    assert_eq!(e.to_string(), "stopped during Step 1 (placements)");
    assert_eq!(e.stats().step(Step::Placements).samples, 0);
}

// Wall-clock bounds: ignored in the parallel suite (a loaded 2-core machine
// makes them flaky), run one at a time by .ci/run's timing step.

/// A stop flag raised from another thread (as hcsp-py does on Ctrl-C) ends a long run
/// promptly, wherever it is: MERGE 1–3 on Fig. 1 runs past any limit (Steps 2 and 3 in turn).
#[test]
#[ignore = "timing: run serially by .ci/run (cargo test ... -- --ignored --test-threads=1)"]
fn timing_a_stop_flag_raised_from_another_thread_ends_the_run_promptly() {
    let s = Scenario::load(fixture("fig1.ron")).expect("scenario");
    let stop = hcsp_core::StopFlag::new();
    let options = SolveOptions {
        seed: 1,
        variant: refinement::Variant::Merge123,
        time_limit: Duration::from_secs(120),
        stop: Some(stop.clone()),
        ..SolveOptions::default()
    };
    let after = Duration::from_millis(1500);
    let raiser = std::thread::spawn(move || {
        std::thread::sleep(after);
        stop.raise();
        std::time::Instant::now()
    });
    let e = refinement::solve(&s, &options, &mut Silent).expect_err("stopped");
    let ended = std::time::Instant::now();
    let raised = raiser.join().expect("the raising thread");
    assert!(matches!(*e, SolveError::Stopped { .. }), "{e}");
    let lag = ended.saturating_duration_since(raised);
    assert!(
        lag < Duration::from_millis(500),
        "stopped {lag:?} after the flag"
    );
}

#[test]
#[ignore = "timing: run serially by .ci/run (cargo test ... -- --ignored --test-threads=1)"]
fn timing_a_1_ms_limit_is_honoured_promptly() {
    let s = Scenario::load(fixture("fig1.ron")).expect("scenario");
    let options = SolveOptions {
        seed: 1,
        time_limit: Duration::from_millis(1),
        ..SolveOptions::default()
    };
    let started = std::time::Instant::now();
    let e = refinement::solve(&s, &options, &mut Silent).expect_err("1 ms is too short");
    assert!(matches!(*e, SolveError::TimeLimit { .. }), "{e}");
    let took = started.elapsed();
    assert!(took < Duration::from_millis(500), "{took:?}");
}

#[test]
#[ignore = "timing: run serially by .ci/run (cargo test ... -- --ignored --test-threads=1)"]
fn timing_the_time_limit_is_honoured_within_ten_percent() {
    // Fig. 1 takes longer than 2 s in this (test) profile: the run must stop
    // at the limit, not at the end of whatever step was running.
    let s = Scenario::load(fixture("fig1.ron")).expect("scenario");
    let limit = Duration::from_secs(2);
    let options = SolveOptions {
        seed: 1,
        time_limit: limit,
        ..SolveOptions::default()
    };
    let started = std::time::Instant::now();
    let outcome = refinement::solve(&s, &options, &mut Silent);
    let elapsed = started.elapsed();
    if let Err(e) = &outcome {
        assert!(matches!(**e, SolveError::TimeLimit { .. }), "{e}");
    }
    // A machine fast enough to solve it within the limit honours it too.
    assert!(
        elapsed <= limit.mul_f64(1.1),
        "stopped after {elapsed:?} for a limit of {limit:?}"
    );
}

/// A limit only a little above what the run needs gives the plan of a long
/// limit: no search is given a share of the remaining time (Fig. 1 seed 3's
/// prioritized search once ran out of its share at 15 s and the run returned
/// a longer plan, 22,197 steps against 21,554). The limit is 1.6 × the long
/// run's own time, so that it binds on any machine this runs on.
#[test]
#[ignore = "timing: run serially by .ci/run (cargo test ... -- --ignored --test-threads=1)"]
fn timing_fig1_seed_3_gives_the_same_plan_with_a_tight_limit() {
    let started = std::time::Instant::now();
    let long = fig1_solves_and_validates(3, Duration::from_secs(900));
    let tight = started.elapsed().mul_f64(1.6);
    let short = solve_beside("fig1.ron", 3, tight, None);
    assert_same_plan(&long, &short, &format!("fig1 seed 3: 900 s vs {tight:?}"));
}

#[test]
fn a_step_2_failure_discards_the_placement_and_is_counted() {
    // reach.ron: the far half of region b is out of the robot's reach, which
    // Step 1 (objects only) cannot know. Placements there make Step 2 fail;
    // the cause names the sample, Step 1 draws another and keeps going.
    let mut backtracked = 0;
    for seed in 1..=6 {
        let (s, plan) = solve("reach.ron", seed, Schedule::Async);
        let plan = plan.unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        let report = refine::validate::validate(&s, &plan);
        assert!(report.is_valid(), "seed {seed}: {report}");
        let p = s.problem();
        let transfer = p.plan.sequence(p.robot_by_name("r1").expect("r1"))[1];
        let to_step_1: Vec<_> = plan
            .stats
            .backtracks
            .iter()
            .filter(|b| (b.from, b.to) == (Step::Transitions, Step::Placements))
            .collect();
        for b in &to_step_1 {
            assert_eq!(b.cause.action, Some(transfer), "seed {seed}: {:?}", b.cause);
            assert!(b.cause.sample.is_some(), "seed {seed}: the sample is named");
        }
        if !to_step_1.is_empty() {
            backtracked += 1;
        }
        // The placement kept is one the robot reaches from x ≤ 0.3.
        let placed = plan.assignment.placements[&transfer].translation.x;
        assert!(placed < 1.45, "seed {seed}: placed at x = {placed}");
    }
    assert!(
        backtracked >= 3,
        "only {backtracked} of 6 seeds backtracked"
    );
}

/// The paper's Fig. 1 task (three robots, four boxes, ≺ between them): solved
/// and validated. A generous time limit keeps the run bounded by iterations and
/// samples, not by the clock, so that it is the same on a slow machine.
fn fig1_solves_and_validates(seed: u64, time_limit: Duration) -> hcsp_core::Plan {
    let s = Scenario::load(fixture("fig1.ron")).expect("scenario");
    let options = SolveOptions {
        seed,
        time_limit,
        ..SolveOptions::default()
    };
    let plan = refinement::solve(&s, &options, &mut Silent).unwrap_or_else(|e| panic!("{e}"));
    let report = refine::validate::validate(&s, &plan);
    assert!(report.is_valid(), "{report}");
    assert_eq!(plan.schedule.len(), s.problem().plan.actions().len());
    // The lower bound is a bound: positive, and no longer than the plan it came with.
    let bound = plan.stats.makespan_lower_bound_s.expect("Step 4 ran");
    assert!(
        bound > 0.0 && bound <= plan.makespan() + 1e-9,
        "bound {bound} s, makespan {} s",
        plan.makespan()
    );
    plan
}

/// Seed 4 also backtracks from Step 2 to Step 1 (18 times): each backtrack changes one
/// placement, and Step 2 takes the pairs it left unchanged from its memo instead of searching
/// them again.
#[test]
fn fig1_seed_4_solves_and_validates_and_step_2_reuses_unchanged_pairs() {
    let plan = fig1_solves_and_validates(4, Duration::from_secs(900));
    let step2 = plan.stats.step(Step::Transitions);
    assert!(step2.failures > 0, "seed 4 no longer backtracks: {step2}");
    assert!(
        step2.reused > 0,
        "Step 2 searched every pair again after each of its {} failures: {step2}",
        step2.failures
    );
}

/// The priority tree used to drop a node whose plan of a robot still took a roadmap edge
/// that another branch had banned since (a sibling keeps its parent's plans of the robots it
/// does not re-plan): on this seed both branches of the first conflict ended so, and Step 4
/// fell back on the synchronous plan, 26,065 steps against a lower bound of 13,983 (1.86).
/// Re-planning the robot around the ban instead gives 17,260 steps (1.23).
#[test]
fn fig1_seed_16_is_planned_by_the_priority_tree_near_its_bound() {
    let plan = fig1_solves_and_validates(16, Duration::from_secs(900));
    let bound = plan.stats.makespan_lower_bound_s.expect("Step 4 ran");
    let ratio = plan.makespan() / bound;
    assert!(
        ratio <= 1.3,
        "makespan {:.2} s is {ratio:.3} × its lower bound {bound:.2} s",
        plan.makespan()
    );
}

/// Fig. 1 seed 1 solved with 600 s (and validated), then with 60 s while a
/// crossing.ron solve runs beside it: the same plan.
#[test]
fn fig1_seed_1_solves_validates_and_does_not_depend_on_the_clock() {
    let long = fig1_solves_and_validates(1, Duration::from_secs(600));
    let loaded = solve_beside(
        "fig1.ron",
        1,
        Duration::from_secs(60),
        Some(("crossing.ron", 1)),
    );
    assert_same_plan(
        &long,
        &loaded,
        "fig1 seed 1: 600 s alone vs 60 s beside another solve",
    );
}

/// Fig. 1's world with one robot carrying m1 between the two tables `pairs`
/// times (2 × `pairs` actions), written where integration tests may write.
fn long_plan(pairs: usize) -> PathBuf {
    let text = std::fs::read_to_string(fixture("fig1.ron")).expect("fig1");
    let model = fixture("robots/mobile_panda.urdf");
    let text = text.replace(
        "\"robots/mobile_panda.urdf\"",
        &format!("{:?}", model.to_str().expect("utf-8 path")),
    );
    let head = &text[..text.find("    plan: (").expect("a plan")];
    let mut actions = String::new();
    let mut at = "w1";
    for i in 0..pairs {
        let to = if at == "w1" { "w2" } else { "w1" };
        if i == 0 {
            actions += &format!("Transit(object: \"m1\", to: \"{at}\"),\n");
        } else {
            actions += &format!("Transit(object: \"m1\", from: \"{at}\", to: \"{at}\"),\n");
        }
        actions += &format!("Transfer(object: \"m1\", from: \"{at}\", to: \"{to}\"),\n");
        at = to;
    }
    let file = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("long_plan_{pairs}.ron"));
    let body = format!(
        "{head}    plan: (sequences: [(robot: \"r1\", actions: [\n{actions}]), \
         (robot: \"r2\", actions: []), (robot: \"r3\", actions: [])], orderings: []),\n)\n"
    );
    std::fs::write(&file, body).expect("write");
    file
}

#[test]
#[ignore = "timing: run serially by .ci/run (cargo test ... -- --ignored --test-threads=1)"]
fn timing_steps_1_and_2_stop_at_the_limit_on_a_long_task_plan() {
    // 5,000 actions: one Step-2 call takes longer than the limit, so a check
    // only between calls would overrun it (it did: 7.0 s for a 5 s limit).
    let s = Scenario::load(long_plan(2_500)).expect("scenario");
    let limit = Duration::from_secs(2);
    let options = SolveOptions {
        seed: 1,
        time_limit: limit,
        ..SolveOptions::default()
    };
    let started = std::time::Instant::now();
    let e = refinement::solve(&s, &options, &mut Silent).expect_err("too long for 2 s");
    let elapsed = started.elapsed();
    let SolveError::TimeLimit { step, .. } = *e else {
        panic!("{e}")
    };
    assert!(step <= Step::Transitions, "{step:?}");
    assert!(
        elapsed <= limit.mul_f64(1.1),
        "stopped after {elapsed:?} for a limit of {limit:?}"
    );
}

/// A goal's end pose for a robot: Step 3 drives there after its last action, and the plan
/// validates (the validator checks the pose from the timeline).
#[test]
fn a_robot_drives_to_its_goal_end_pose_after_its_last_action() {
    let path = fixture("single.ron");
    let src = std::fs::read_to_string(&path).expect("single.ron");
    let close = src.rfind(')').expect("the file's last parenthesis");
    let src = format!(
        "{}    goal: (objects: [(object: \"box\", regions: [\"b\"])], robots: [(robot: \"r1\", base: (0.3, -1.0, 0.0))]),\n)\n",
        &src[..close]
    );
    let problem = hcsp_core::Problem::from_ron_str(&src, &path).expect("the goal loads");
    let scenario = kin::Scenario::new(problem, &path).expect("the scenario loads");
    let plan = refine::solve(
        &scenario,
        &refine::SolveOptions::default(),
        &mut refine::Silent,
    )
    .expect("a plan");
    assert!(refine::validate::validate(&scenario, &plan).is_valid());
    let last = plan.trajectories[0].waypoints.last().expect("waypoints").q;
    assert!(
        (last.base.x - 0.3).abs() < 1e-6 && (last.base.y + 1.0).abs() < 1e-6,
        "{last:?}"
    );
}

/// Async is never worse than sync on a scale fixture (issue 13): the synchronous baseline on six
/// robots (scale6.ron seed 1, which it solves after 6 backtracks), then the asynchronous Step 4
/// on those very Steps 1–3 values (`SolveOptions::paired`), which must find a valid plan no
/// longer than the lockstep one — a lockstep plan is an asynchronous plan too, and
/// `composite::solve` keeps it as a candidate. (The asynchronous plan is 18,511 steps against
/// 23,447.) On the async runs' own values the baseline finds no plan at all (phase 1 collides),
/// so the comparison goes this way round.
#[test]
fn scale6_async_is_no_longer_than_sync_on_the_same_values() {
    let s = Scenario::load(fixture("scale6.ron")).expect("scenario");
    let options = SolveOptions {
        seed: 1,
        time_limit: Duration::from_secs(900),
        paired: true,
        ..SolveOptions::default()
    }
    .with_schedule(Schedule::Sync);
    let sync = refinement::solve(&s, &options, &mut Silent).unwrap_or_else(|e| panic!("{e}"));
    let report = refine::validate::validate(&s, &sync);
    assert!(report.is_valid(), "{report}");
    let paired = sync.stats.paired.clone().expect("asked for");
    assert_eq!(paired.schedule, "async");
    assert_eq!(
        paired.error, None,
        "the async Step 4 on the sync plan's values"
    );
    let steps = paired.makespan_steps.expect("a valid async plan");
    assert!(
        steps <= sync.makespan_steps(),
        "async {steps} steps > sync {} steps on the same Steps 1-3 values",
        sync.makespan_steps()
    );
}

/// `SolveOptions::paired`: the other schedule's Step 4 on the plan's own Steps 1–3 values. On
/// a synchronous plan of crossing.ron the asynchronous one is found, valid and no longer (a
/// lockstep plan is an asynchronous plan too); with one robot the two are the same length;
/// and asking for it changes nothing of the plan itself.
#[test]
fn paired_runs_the_other_schedule_on_the_same_values_and_changes_nothing() {
    let run = |name: &str, schedule: Schedule, paired: bool| {
        let s = Scenario::load(fixture(name)).expect("scenario");
        let options = SolveOptions {
            seed: 1,
            time_limit: Duration::from_secs(60),
            paired,
            ..SolveOptions::default()
        }
        .with_schedule(schedule);
        refinement::solve(&s, &options, &mut Silent).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let sync = run("crossing.ron", Schedule::Sync, true);
    let paired = sync.stats.paired.clone().expect("asked for");
    assert_eq!(paired.schedule, "async");
    assert_eq!(paired.error, None);
    let steps = paired.makespan_steps.expect("async plans any sync values");
    assert!(
        steps <= sync.makespan_steps(),
        "{steps} > {}",
        sync.makespan_steps()
    );
    let plain = run("crossing.ron", Schedule::Sync, false);
    assert_eq!(plain.stats.paired, None);
    assert_eq!(plain.trajectories, sync.trajectories);
    assert_eq!(plain.schedule, sync.schedule);
    for schedule in [Schedule::Async, Schedule::Sync] {
        let single = run("single.ron", schedule, true);
        let paired = single.stats.paired.clone().expect("asked for");
        assert_eq!(
            paired.makespan_steps,
            Some(single.makespan_steps()),
            "{schedule}: one robot has nobody to wait for"
        );
    }
}
