//! Step 4 with the independent validator behind it, as both the full
//! refinement and the merged variants run it: the composite search on the
//! Steps 1–3 values, the validation of its plan, and the searches again.
//!
//! The search (drrt) checks at its edge resolution, the validator at every
//! 240 Hz step, so a plan can pass one and not the other. A plan the validator
//! rejects is handled by what it hit ([`rejection::cause`]):
//! - robots against each other: searched again on a fresh stream (a backtrack
//!   from Step 4 to Step 4), up to [`SolveOptions::max_rejected_plans`] plans;
//! - a robot against the world: its roadmap has that edge and another search
//!   would find it again, so the cause, naming the action, goes back at once.
//!
//! Validation runs within the run's time limit: out of time, the run ends with
//! the time limit of Step 4, which validation is part of.
//!
//! [`SolveOptions::max_rejected_plans`]: crate::SolveOptions::max_rejected_plans

mod paired;
mod rejection;

pub(crate) use paired::paired;

use crate::composite::{self, CompositeRequest};
use crate::motion::Roadmaps;
use crate::placements::Placements;
use crate::run::Run;
use crate::solve_error::SolveError;
use crate::steps::{Progress, Step};
use crate::transitions::Transitions;
use crate::validate;
use hcsp_core::Deadline;
use hcsp_core::{Assignment, Cause, Counters, Plan};
use kin::Scenario;

/// The check of a Step-4 plan before it is returned: the validator's report,
/// or `None` if the deadline passed first. The solvers use the validator
/// ([`validator`]); the tests of the rejection path put a stand-in here.
pub(crate) type Screen<'a> = dyn FnMut(&Scenario, &Plan, Deadline) -> Option<validate::Report> + 'a;

/// The screen of every real run: the independent validator, until the deadline.
pub(crate) fn validator(
    scenario: &Scenario,
    plan: &Plan,
    deadline: Deadline,
) -> Option<validate::Report> {
    validate::validate_until(scenario, plan, deadline).ok()
}

/// Step 4 on Steps 1–3's values, bounded by its work budgets (not by a share
/// of the remaining time, which would make the plan depend on the machine's
/// speed) within the run's deadline: `Ok(plan)`, screened unless
/// `max_rejected_plans` is 0; `Err(cause)` to send back (the search failed,
/// or its plans were rejected, see the module docs); or the end of the run
/// (time or backtrack limit) as the outer error.
pub(crate) fn validated_plan(
    run: &mut Run<'_>,
    progress: &mut dyn Progress,
    placements: &Placements,
    transitions: &Transitions,
    roadmaps: &Roadmaps,
    screen: &mut Screen<'_>,
) -> Result<Result<Plan, Cause>, Box<SolveError>> {
    let scenario = run.scenario;
    let options = run.options;
    let mut rejected = 0;
    let cause = loop {
        run.enter(Step::Composite, progress)?;
        let mut composite_options = options.composite.clone();
        composite_options.deadline = run.deadline();
        let request = CompositeRequest {
            seed: options.seed,
            attempt: run.runs[Step::Composite.index()] - 1,
            options: composite_options,
            placements,
            roadmaps,
        };
        let c = match composite::solve(scenario, &request) {
            Ok(c) => c,
            Err(f) => {
                run.stats.step_mut(Step::Composite).add(&f.stats);
                if f.timed_out() {
                    return Err(run.time_limit(Step::Composite));
                }
                break f.cause;
            }
        };
        run.stats.step_mut(Step::Composite).add(&c.stats);
        run.stats.makespan_lower_bound_s = Some(c.makespan_lower_bound);
        let plan = plan_of(run, placements, transitions, c);
        let report = if options.max_rejected_plans > 0 {
            match screen(scenario, &plan, run.deadline()) {
                Some(report) => Some(report),
                None => return Err(run.time_limit(Step::Composite)),
            }
        } else {
            None
        };
        let Some(report) = report.filter(|r| !r.is_valid()) else {
            return Ok(Ok(Plan {
                stats: run.final_stats(),
                ..plan
            }));
        };
        rejected += 1;
        let cause = rejection::cause(scenario, &plan, &report);
        if rejected >= options.max_rejected_plans || cause.action.is_some() {
            break cause;
        }
        run.record(progress, (Step::Composite, Step::Composite), cause)?;
    };
    run.time_up(Step::Composite)?;
    Ok(Err(cause))
}

/// The plan of Steps 1–3's values and Step 4's timed trajectories, with the run's statistics
/// so far.
fn plan_of(
    run: &Run<'_>,
    placements: &Placements,
    transitions: &Transitions,
    c: composite::Composite,
) -> Plan {
    Plan {
        problem: run.scenario.problem().name.clone(),
        seed: run.options.seed,
        assignment: Assignment {
            placements: placements
                .chosen
                .iter()
                .map(|(&a, p)| (a, p.pose))
                .collect(),
            grasps: transitions.grasps.clone(),
            configs: transitions.configs.clone(),
        },
        added_orderings: placements.added_orderings.clone(),
        trajectories: c.trajectories,
        schedule: c.schedule,
        stats: run.final_stats(),
    }
}
