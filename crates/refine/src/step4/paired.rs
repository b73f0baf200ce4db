//! The other schedule on a plan's own Steps 1–3 values
//! ([`SolveOptions::paired`](crate::SolveOptions::paired)): the two schedules compared with
//! everything but the lockstep the same.
//!
//! Two runs of one seed, one per schedule, start from the same Steps 1–3 values, but a
//! Step-4 failure sends their backtracking apart, and their makespans then differ by the
//! placements and roadmaps as well as by the schedule. Here the other schedule's Step 4
//! runs once on the very placements, transition configurations and roadmaps the returned
//! plan refined, and its plan goes through the same validator. Nothing is retried: a failure
//! is that schedule failing on these values, recorded as such.
//!
//! The direction matters. The asynchronous Step 4 plans any values the synchronous one does
//! (a lockstep plan is an asynchronous plan too, and `composite` keeps the shorter), so async
//! paired with a synchronous run's values always has a plan. The converse does not hold: on
//! Fig. 1 most asynchronous runs end with two robots' transition configurations at the
//! cabinet that overlap, which lockstep phases, ending together, cannot allow.

use super::{Run, plan_of};
use crate::composite::{self, CompositeRequest, Schedule};
use crate::motion::Roadmaps;
use crate::placements::Placements;
use crate::run::deadline_from;
use crate::transitions::Transitions;
use crate::validate;
use hcsp_core::PairedPlan;
use std::time::Instant;

/// The other schedule's validated plan of `run`'s final Steps 1–3 values. It runs after the
/// plan, on a clock of its own: the run's time limit again, from when it starts (a run that
/// found its plan near the limit still gets its pair), and the run's stop flag.
pub(crate) fn paired(
    run: &Run<'_>,
    placements: &Placements,
    transitions: &Transitions,
    roadmaps: &Roadmaps,
) -> PairedPlan {
    let started = Instant::now();
    let scenario = run.scenario;
    let mut options = run.options.composite.clone();
    options.schedule = match options.schedule {
        Schedule::Async => Schedule::Sync,
        Schedule::Sync => Schedule::Async,
    };
    let schedule = options.schedule;
    let limit = run.options.time_limit;
    let deadline = deadline_from(started, run.options);
    options.deadline = deadline.clone();
    let request = CompositeRequest {
        seed: run.options.seed,
        attempt: 0,
        options,
        placements,
        roadmaps,
    };
    let outcome = match composite::solve(scenario, &request) {
        Err(f) if f.timed_out() => Err(format!("out of time ({} s)", limit.as_secs_f64())),
        Err(f) => Err(f.to_string()),
        Ok(c) => {
            let (makespan, steps) = (c.makespan, c.makespan_steps);
            let plan = plan_of(run, placements, transitions, c);
            match validate::validate_until(scenario, &plan, deadline) {
                Err(_) => Err(format!(
                    "out of time while validating ({} s)",
                    limit.as_secs_f64()
                )),
                Ok(report) if !report.is_valid() => {
                    Err(format!("the validator rejected its plan: {report}"))
                }
                Ok(_) => Ok((makespan, steps)),
            }
        }
    };
    PairedPlan {
        schedule: schedule.name().to_string(),
        makespan_s: outcome.as_ref().ok().map(|&(m, _)| m),
        makespan_steps: outcome.as_ref().ok().map(|&(_, s)| s),
        error: outcome.err(),
        time_s: started.elapsed().as_secs_f64(),
    }
}
