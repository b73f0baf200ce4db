//! The refinement: Steps 1–4 with informed backtracking (Section III).
//!
//! Each step is a relaxation of the next. When a step fails, its cause goes
//! back to the step that can change what the cause names, and only that is
//! re-sampled — never a restart from scratch:
//!
//! - Step 2 fails on a pick or a place at a Step-1 placement sample → Step 1
//!   discards that sample (and draws another in its stream) and keeps the
//!   rest; Step 2 then answers every pair whose inputs the discard left
//!   unchanged from its memo ([`transitions::PairMemo`]); when the object is picked where the
//!   initial state put it, Step 2 tries that pair again with a fresh stream (a
//!   new attempt).
//! - Step 3 fails on one action's motion → Step 2 re-samples the transition
//!   configuration of that action's transit–transfer pair (a new attempt for
//!   that pair only; every other pair keeps its stream and so its answer).
//! - Step 4 runs out of iterations or of its share of the time → Step 3 and 2
//!   try again for the actions of the robots involved (new attempts).
//!
//! Every backtrack is recorded in the plan's statistics with its cause. The
//! overall time limit ends the run with [`SolveError::TimeLimit`], naming the
//! step that was running; the validation of a Step-4 plan is part of Step 4
//! and stops at the limit too ([`validate::validate_until`](crate::validate::validate_until)).
//!
//! [`SolveOptions::variant`] selects the paper's ablations (Section IV)
//! instead, which undo part of this decomposition ([`crate::merged`]):
//! [`Variant::Merge12`] samples placements and transition configurations
//! together (Step 1's check only after Step 2's IK), [`Variant::Merge123`]
//! also the motion plans (unchecked candidates reach Step 3). Both draw whole
//! candidates and answer any failure with a new one — no cause-directed
//! backtracking — and return plans checked like the full refinement's.

use crate::motion::{self, MotionRequest};
use crate::placements::{self, PlacementRequest, Placements, SampleRef};
use crate::run::Run;
use crate::step4::{self, Screen};
use crate::transitions::{self, TransitionRequest};
use hcsp_core::{ActionId, ActionKind, Cause, ConstraintKind, Counters, Plan, Subject};
use kin::Scenario;
use std::collections::{BTreeMap, BTreeSet};

#[cfg(test)]
mod tests;

// The run's vocabulary lives in its own modules (the run's clock and the merged variants
// use it too, and must not import the orchestrator for it); named here as before.
pub use crate::solve_error::SolveError;
pub use crate::solve_options::{SolveOptions, Variant};
pub use crate::steps::{Progress, Silent, Step};

/// Refines the scenario's task plan into an executable plan. Unless
/// [`SolveOptions::max_rejected_plans`] is 0, every Step-4 plan is checked by
/// the independent validator before it is returned, and one it rejects is
/// searched again or sent back to Step 3 (see the module docs); the plan
/// returned then has passed [`validate::validate`](crate::validate::validate).
///
/// With [`SolveOptions::improve`], the first plan is then improved by further rounds of the
/// same refinement, each with a seed of its own, and the shortest plan returned
/// ([`crate::improve`]); a stop flag raised during the rounds ends them with that plan.
pub fn solve(
    scenario: &Scenario,
    options: &SolveOptions,
    progress: &mut dyn Progress,
) -> Result<Plan, Box<SolveError>> {
    if scenario.problem().needs_task_plan() {
        return Err(Box::new(SolveError::NoTaskPlan {
            stats: Box::default(),
        }));
    }
    let started = std::time::Instant::now();
    let first = solve_screened(scenario, options, progress, &mut step4::validator)?;
    if !options.improve.enabled() {
        return Ok(first);
    }
    Ok(crate::improve::improve(
        first,
        options,
        started,
        progress,
        |round| solve_screened(scenario, round, &mut crate::Silent, &mut step4::validator),
    ))
}

/// [`solve`] with the full refinement's plans checked by `screen`.
fn solve_screened(
    scenario: &Scenario,
    options: &SolveOptions,
    progress: &mut dyn Progress,
    screen: &mut Screen<'_>,
) -> Result<Plan, Box<SolveError>> {
    // An action no base pose Step 2 may sample can serve: refused before any sampling.
    let radius = options.transition.base.max_radius;
    if let Some(u) = crate::reachability::first_unreachable(scenario.problem(), radius) {
        let run = Run::new(scenario, options);
        return Err(Box::new(SolveError::Infeasible {
            step: Step::Transitions,
            cause: Cause::new(ConstraintKind::Kin)
                .at_action(u.action)
                .in_region(u.region)
                .with(Subject::Robot(u.robot)),
            detail: u.describe(scenario.problem()),
            stats: Box::new(run.final_stats()),
        }));
    }
    let merged = match options.variant {
        Variant::Full => None,
        Variant::Merge12 => Some(crate::merged::Merged::Steps12),
        Variant::Merge123 => Some(crate::merged::Merged::Steps123),
    };
    if let Some(merged) = merged {
        return crate::merged::solve(scenario, options, progress, merged, screen);
    }
    let mut run = Run::new(scenario, options);
    let problem = scenario.problem();
    let mut discarded: BTreeSet<SampleRef> = BTreeSet::new();
    // Step-2 failures so far per action, to rotate the blame among suspects.
    let mut blamed: BTreeMap<ActionId, usize> = BTreeMap::new();
    let mut attempts: BTreeMap<ActionId, u64> = BTreeMap::new();
    let mut placed: Option<Placements> = None;
    // Roadmaps of segments whose inputs did not change across backtracks are reused.
    let mut motion_cache = motion::MotionCache::new();
    // Pairs whose inputs did not change across backtracks are taken from Step 2's memo.
    let mut pair_memo = transitions::PairMemo::new();
    let transit_of = |a: ActionId| match problem.plan.action(a).kind {
        ActionKind::Transit => a,
        ActionKind::Transfer => problem.plan.partner(a).unwrap_or(a),
    };
    loop {
        // Step 1, only when a placement was discarded.
        let placements = match placed.take() {
            Some(p) => p,
            None => {
                run.enter(Step::Placements, progress)?;
                let request = PlacementRequest {
                    seed: options.seed,
                    options: run.placement_options(),
                    discarded: &discarded,
                    required: &[],
                };
                match placements::solve(scenario, &request) {
                    Ok(p) => {
                        run.stats.step_mut(Step::Placements).add(&p.stats);
                        p
                    }
                    Err(f) => {
                        run.stats.step_mut(Step::Placements).add(&f.stats);
                        if f.timed_out {
                            return Err(run.time_limit(Step::Placements));
                        }
                        // Out of placements because later steps discarded them: their
                        // failures are the reason, not Step 1's last one.
                        let stats = run.final_stats();
                        let (cause, detail) = match crate::diagnosis::dominant(&stats.backtracks) {
                            Some(d) if !discarded.is_empty() => (
                                d.cause(),
                                format!(
                                    "{}; the placements they discarded left none ({})",
                                    d.describe(problem),
                                    f.detail
                                ),
                            ),
                            _ => (f.cause, f.detail),
                        };
                        return Err(Box::new(SolveError::Infeasible {
                            step: Step::Placements,
                            cause,
                            detail,
                            stats: Box::new(stats),
                        }));
                    }
                }
            }
        };

        // Step 2.
        run.enter(Step::Transitions, progress)?;
        let request = TransitionRequest {
            seed: options.seed,
            options: run.transition_options(),
            placements: &placements,
            attempts: &attempts,
        };
        let transitions = match transitions::solve_remembering(scenario, &request, &mut pair_memo) {
            Ok(t) => {
                run.stats.step_mut(Step::Transitions).add(&t.stats);
                t
            }
            Err(f) => {
                run.stats.step_mut(Step::Transitions).add(&f.stats);
                if f.timed_out {
                    return Err(run.time_limit(Step::Transitions));
                }
                // Blame the failure's own sample first; when the same action keeps
                // failing, the alternatives in turn (the pick's placement, objects
                // in the way), so that one bad neighbour cannot exhaust a region.
                let suspects: Vec<SampleRef> = f
                    .placement
                    .into_iter()
                    .chain(f.alternatives.iter().copied())
                    .filter(|s| !discarded.contains(s))
                    .collect();
                let failures = f.cause.action.map_or(0, |a| {
                    let n = blamed.entry(a).or_default();
                    *n += 1;
                    *n - 1
                });
                let suspect = suspects.get(failures % suspects.len().max(1)).copied();
                match suspect {
                    Some(sample) if discarded.insert(sample) => {
                        run.record(progress, (Step::Transitions, Step::Placements), f.cause)?;
                    }
                    _ => {
                        // The object is where s0 put it: nothing for Step 1 to change. Try the pair afresh.
                        let transit = f.cause.action.map(transit_of);
                        let n = transit.map(|t| attempts.entry(t).or_default()).map(|n| {
                            *n += 1;
                            *n
                        });
                        if n.is_none_or(|n| n > options.max_pair_attempts) {
                            return Err(Box::new(SolveError::Infeasible {
                                step: Step::Transitions,
                                cause: f.cause,
                                detail: f.detail,
                                stats: Box::new(run.final_stats()),
                            }));
                        }
                        run.record(progress, (Step::Transitions, Step::Transitions), f.cause)?;
                        placed = Some(placements);
                    }
                }
                continue;
            }
        };

        // Step 3.
        run.enter(Step::Motion, progress)?;
        let request = MotionRequest {
            seed: options.seed,
            options: run.motion_options(),
            placements: &placements,
            transitions: &transitions,
            attempts: &attempts,
        };
        let roadmaps = match motion::solve_cached(scenario, &request, &mut motion_cache) {
            Ok(r) => {
                run.stats.step_mut(Step::Motion).add(&r.stats);
                r
            }
            Err(f) => {
                run.stats.step_mut(Step::Motion).add(&f.stats);
                run.time_up(Step::Motion)?;
                *attempts.entry(transit_of(f.action)).or_default() += 1;
                run.record(progress, (Step::Motion, Step::Transitions), f.cause)?;
                placed = Some(placements);
                continue;
            }
        };

        // Step 4 and the validator (`step4`): a plan, or a cause for Step 3.
        let failure = match step4::validated_plan(
            &mut run,
            progress,
            &placements,
            &transitions,
            &roadmaps,
            screen,
        )? {
            Ok(mut plan) => {
                if options.paired {
                    plan.stats.paired =
                        Some(step4::paired(&run, &placements, &transitions, &roadmaps));
                }
                return Ok(plan);
            }
            Err(cause) => cause,
        };
        // Fresh transition configurations and roadmaps for the actions named (all, if none).
        let named: Vec<ActionId> = failure.action.into_iter().collect();
        let targets: Vec<ActionId> = if named.is_empty() {
            problem
                .plan
                .action_ids()
                .filter(|&a| problem.plan.action(a).kind == ActionKind::Transit)
                .collect()
        } else {
            named.into_iter().map(transit_of).collect()
        };
        for t in targets {
            *attempts.entry(t).or_default() += 1;
        }
        run.record(progress, (Step::Composite, Step::Motion), failure)?;
        placed = Some(placements);
    }
}
