//! Step 4 — composite motion planning (Section III-E).
//!
//! Step 3's roadmaps become one drrt [`CompositeProblem`]:
//! per robot its segments in order, the fixed scene, the movable objects at
//! their initial poses (drrt moves them as robots grasp and place them), and
//! the orderings ≺ of the task plan together with those Step 1 added. Then
//! either the asynchronous plan — drrt's prioritized planning
//! ([`drrt::prioritized`]: robot by robot, each timed around those ranked
//! above it where their paths meet; bounded by the nodes of its priority tree; kept only
//! where it is no longer than the synchronous plan), else the synchronous plan of the same
//! problem (a lockstep plan is an asynchronous plan too), else its composite search
//! ([`drrt::plan`]: robots move independently, waiting only where they must, a transit
//! that waits for ≺ at its start, `gates.rs`) — or the synchronous baseline
//! ([`drrt::synchronous`]: the k-th actions of all robots start and end
//! together) turns them into timed trajectories and an action schedule.
//!
//! A failure is typed: the search ran out of iterations or time, the lockstep
//! execution collides (the colliding bodies are named in the cause) or cannot
//! meet an ordering, or the composite problem is malformed (a bug upstream).

mod error;
mod gates;
mod options;
mod parking;

pub use error::{CompositeError, CompositeFailure};
pub use options::{CompositeOptions, CompositeRequest, Schedule};

use crate::placements::Placements;
use crate::streams::{Purpose, stream};
use drrt::{CompositeProblem, DrrtError, SearchStats};
use error::cause_of;
use gates::Gates;
use hcsp_core::Deadline;
use hcsp_core::{ActionSpan, Counters, Ordering, StepStats, Trajectory};
use kin::Scenario;
use parking::parking_conflict;
use std::time::Instant;

/// Step 4's answer: the timed plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Composite {
    /// One trajectory per robot, in robot order.
    pub trajectories: Vec<Trajectory>,
    /// Start and end of every action, by action id.
    pub schedule: Vec<ActionSpan>,
    /// End time (s) of the last robot.
    pub makespan: f64,
    /// The makespan in 240 Hz steps.
    pub makespan_steps: u64,
    /// Per robot, per segment (Step 3's order): when its goal is reached (s).
    pub segment_ends: Vec<Vec<f64>>,
    /// The orderings the plan respects (task plan and added, without repeats).
    pub orderings: Vec<Ordering>,
    /// No plan of these Steps 1–3 values can be shorter (s): the longest path through the
    /// robots' sequences and ≺ of straight-line solo durations
    /// ([`drrt::CompositeProblem::makespan_lower_bound`]).
    pub makespan_lower_bound: f64,
    /// What drrt did.
    pub search: SearchStats,
    /// The step's statistics (samples = search iterations, collision checks = geom queries).
    pub stats: StepStats,
}

/// The orderings of the task plan followed by those Step 1 added, without repeats.
pub fn orderings(scenario: &Scenario, placements: &Placements) -> Vec<Ordering> {
    let mut all: Vec<Ordering> = scenario.problem().plan.orderings().to_vec();
    for o in &placements.added_orderings {
        if !all.contains(o) {
            all.push(*o);
        }
    }
    all
}

/// Runs Step 4. (The failure is boxed: it is rare and large.)
pub fn solve(
    scenario: &Scenario,
    request: &CompositeRequest<'_>,
) -> Result<Composite, Box<CompositeFailure>> {
    let started = Instant::now();
    let options = &request.options;
    let mut stats = StepStats::default();
    let orderings = orderings(scenario, request.placements);
    let fail = |error: CompositeError, mut stats: StepStats| {
        stats.failures += 1;
        stats.wall_time_s = started.elapsed().as_secs_f64();
        Box::new(CompositeFailure {
            schedule: options.schedule,
            cause: cause_of(&error),
            error,
            stats,
        })
    };
    match parking_conflict(scenario, request.roadmaps, &orderings) {
        Ok(None) => {}
        Ok(Some(conflict)) => return Err(fail(conflict, stats)),
        Err(e) => return Err(fail(e.into(), stats)),
    }
    // The problem without gates: prioritized planning's, and the one the lower bound is of
    // (gates are zero-length, so it bounds every schedule's plan).
    let plain = match CompositeProblem::new(
        request.roadmaps.tracks(scenario),
        scenario.scene(),
        scenario.initial_layout(),
        &orderings,
    ) {
        Ok(p) => p,
        Err(e) => return Err(fail(e.into(), stats)),
    };
    let makespan_lower_bound = plain.makespan_lower_bound();
    if options.schedule == Schedule::Async && options.prioritized {
        // Bounded by work (tree nodes, expansions per robot search), with the run's own
        // deadline as the outer limit only: a share of the remaining time would make the plan
        // depend on the machine's speed (which search ran out first).
        let priority = drrt::PriorityOptions {
            deadline: options.deadline.clone(),
            retime: options.retime,
            max_nodes: options.priority_nodes,
            ..drrt::PriorityOptions::default()
        };
        // Else (the tree found no plan within its budget) the synchronous plan of the same
        // problem, which is an asynchronous plan too; and failing that the composite search
        // below. Out of time, none of them.
        let plan = match drrt::prioritized(&plain, &priority) {
            Ok(plan) => no_longer_than_sync(&plain, &options.deadline, plan),
            Err(e @ DrrtError::TimeLimit { .. }) => Err(e),
            Err(_) => drrt::synchronous_until(&plain, &options.deadline),
        };
        match plan {
            Err(e @ DrrtError::TimeLimit { .. }) => return Err(fail(e.into(), stats)),
            Err(_) => {}
            Ok(plan) => {
                stats.samples = plan.stats.counters.iterations;
                stats.collision_checks = plan.stats.counters.geom_queries;
                stats.wall_time_s = started.elapsed().as_secs_f64();
                return Ok(Composite {
                    trajectories: plan.trajectories,
                    schedule: plan.schedule,
                    makespan: plan.makespan,
                    makespan_steps: plan.makespan_steps,
                    segment_ends: plan.segment_ends,
                    orderings,
                    makespan_lower_bound,
                    search: plan.stats,
                    stats,
                });
            }
        }
    }
    // Gates are for the asynchronous search: in lockstep phases an action already waits for
    // the phase of its `before` actions (and a gate would be an extra phase of its own).
    let mut tracks = request.roadmaps.tracks(scenario);
    let gates = if options.gate_transits && options.schedule == Schedule::Async {
        Gates::new(scenario, &tracks, &orderings)
    } else {
        Gates::default()
    };
    gates.insert(&mut tracks);
    let problem = match CompositeProblem::new(
        tracks,
        scenario.scene(),
        scenario.initial_layout(),
        &orderings,
    ) {
        Ok(p) => p,
        Err(e) => return Err(fail(e.into(), stats)),
    };
    let result = match options.schedule {
        Schedule::Async => {
            let mut rng = stream(request.seed, Purpose::Composite, request.attempt);
            let drrt_options = drrt::Options {
                max_iterations: options.max_iterations,
                deadline: options.deadline.clone(),
                greedy: options.greedy,
                retime: options.retime,
            };
            drrt::plan(&problem, &drrt_options, &mut rng)
        }
        Schedule::Sync => drrt::synchronous_until(&problem, &options.deadline),
    };
    let plan = match result {
        Ok(p) => p,
        Err(e) => return Err(fail(e.into(), stats)),
    };
    let plan = match options.schedule {
        Schedule::Async => match no_longer_than_sync(&plain, &options.deadline, plan) {
            Ok(p) => p,
            Err(e) => return Err(fail(e.into(), stats)),
        },
        Schedule::Sync => plan,
    };
    // The synchronous baseline's plan is of the problem without gates.
    let mut segment_ends = plan.segment_ends;
    if plan.stats.source != drrt::PlanSource::Synchronous {
        gates.remove_ends(&mut segment_ends);
    }
    stats.samples = plan.stats.counters.iterations;
    stats.collision_checks = plan.stats.counters.geom_queries;
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(Composite {
        trajectories: plan.trajectories,
        schedule: plan.schedule,
        makespan: plan.makespan,
        makespan_steps: plan.makespan_steps,
        segment_ends,
        orderings,
        makespan_lower_bound,
        search: plan.stats,
        stats,
    })
}

/// A synchronous plan is an asynchronous plan too. Where the asynchronous `plan` is longer
/// than the synchronous baseline could be ([`drrt::synchronous_lower_bound`]), the baseline
/// is planned on the same problem without gates, `plain`, and the shorter of the two kept
/// (the work of both counted): so that an asynchronous plan is never longer than the
/// synchronous plan of the same Steps 1–3 values. Fails only out of time
/// ([`DrrtError::TimeLimit`]: keeping `plan` then would make the answer depend on
/// the machine's speed).
fn no_longer_than_sync(
    plain: &CompositeProblem,
    deadline: &Deadline,
    plan: drrt::CompositePlan,
) -> Result<drrt::CompositePlan, DrrtError> {
    let Ok(bound) = drrt::synchronous_lower_bound(plain) else {
        return Ok(plan);
    };
    if plan.makespan <= bound {
        return Ok(plan);
    }
    let sync = match drrt::synchronous_until(plain, deadline) {
        Ok(sync) => sync,
        Err(e @ DrrtError::TimeLimit { .. }) => return Err(e),
        Err(_) => return Ok(plan),
    };
    let (mut kept, other) = if sync.makespan < plan.makespan {
        (sync, plan.stats)
    } else {
        (plan, sync.stats)
    };
    kept.stats.counters.add(&other.counters);
    kept.stats.wall_time_s += other.wall_time_s;
    Ok(kept)
}
