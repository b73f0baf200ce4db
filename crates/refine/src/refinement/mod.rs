//! The refinement: Steps 1–4 with informed backtracking (Section III).
//!
//! Each step is a relaxation of the next. When a step fails, its cause goes
//! back to the step that can change what the cause names, and only that is
//! re-sampled — never a restart from scratch:
//!
//! - Step 2 fails on a pick or a place at a Step-1 placement sample → Step 1
//!   discards that sample (and draws another in its stream) and keeps the
//!   rest; when the object is picked where the initial state put it, Step 2
//!   tries that pair again with a fresh stream (a new attempt).
//! - Step 3 fails on one action's motion → Step 2 re-samples the transition
//!   configuration of that action's transit–transfer pair (a new attempt for
//!   that pair only; every other pair keeps its stream and so its answer).
//! - Step 4 runs out of iterations or of its share of the time → Step 3 and 2
//!   try again for the actions of the robots involved (new attempts).
//!
//! Every backtrack is recorded in the plan's statistics with its cause. The
//! overall time limit ends the run with [`SolveError::TimeLimit`], naming the
//! step that was running; the validation of a Step-4 plan is part of Step 4
//! and stops at the limit too ([`validate::validate_until`]).
//!
//! [`SolveOptions::variant`] selects the paper's ablations (Section IV)
//! instead, which undo part of this decomposition ([`crate::merged`]):
//! [`Variant::Merge12`] samples placements and transition configurations
//! together (Step 1's check only after Step 2's IK), [`Variant::Merge123`]
//! also the motion plans (unchecked candidates reach Step 3). Both draw whole
//! candidates and answer any failure with a new one — no cause-directed
//! backtracking — and return plans checked like the full refinement's.

use crate::composite::{self, CompositeOptions, CompositeRequest, Schedule};
use crate::motion::{self, MotionOptions, MotionRequest};
use crate::placements::{self, PlacementOptions, PlacementRequest, Placements, SampleRef};
use crate::run::Run;
use crate::transitions::{self, TransitionOptions, TransitionRequest};
use crate::validate;
use hcsp_core::{
    ActionId, ActionKind, Assignment, Backtrack, Cause, ConstraintKind, Plan, Stats, Subject,
};
use kin::Scenario;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::time::{Duration, Instant};

mod rejection;
#[cfg(test)]
mod tests;

/// One of the four steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Step {
    /// Step 1: placements of movable objects.
    Placements,
    /// Step 2: transition configurations.
    Transitions,
    /// Step 3: individual motion planning.
    Motion,
    /// Step 4: composite motion planning.
    Composite,
}

impl Step {
    /// The step's number, 1–4.
    pub fn number(self) -> u8 {
        match self {
            Step::Placements => 1,
            Step::Transitions => 2,
            Step::Motion => 3,
            Step::Composite => 4,
        }
    }
}

impl fmt::Display for Step {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Step::Placements => "placements",
            Step::Transitions => "transition configurations",
            Step::Motion => "individual motion planning",
            Step::Composite => "composite motion planning",
        };
        write!(f, "Step {} ({name})", self.number())
    }
}

/// Which refinement to run: the full decomposition or an ablation (Section IV).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Variant {
    /// The four steps with informed backtracking (this module).
    #[default]
    Full,
    /// MERGE 1&2: placements and transition configurations sampled together;
    /// Step 1's check comes after Step 2's IK, any failure draws a whole new
    /// candidate ([`crate::merged`]).
    Merge12,
    /// MERGE 1–3: placements, transition configurations and motion plans
    /// sampled together; unchecked candidates reach the motion planner
    /// ([`crate::merged`]).
    Merge123,
}

impl Variant {
    /// The variant's name, as `refine solve --variant` spells it.
    pub fn name(self) -> &'static str {
        match self {
            Variant::Full => "full",
            Variant::Merge12 => "merge12",
            Variant::Merge123 => "merge123",
        }
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How to solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// The refinement: full, or one of the ablation variants.
    pub variant: Variant,
    /// The run's seed: the same problem, seed and options give the same plan.
    pub seed: u64,
    /// Overall wall-clock limit.
    pub time_limit: Duration,
    /// Backtracks allowed before giving up.
    pub max_backtracks: usize,
    /// Fresh attempts Step 2 may make for one pair before the pair is infeasible.
    pub max_pair_attempts: u64,
    /// Step 4 plans the independent validator may reject (each searched again on
    /// a fresh stream) before Step 3 is asked for new roadmaps; 0 returns
    /// Step 4's plan unvalidated.
    pub max_rejected_plans: usize,
    /// Step 1.
    pub placement: PlacementOptions,
    /// Step 2.
    pub transition: TransitionOptions,
    /// Step 3 (its deadline is set by the orchestrator).
    pub motion: MotionOptions,
    /// Step 4 (its deadline is set by the orchestrator).
    pub composite: CompositeOptions,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            variant: Variant::Full,
            seed: 1,
            time_limit: Duration::from_secs(60),
            max_backtracks: 2_000,
            max_pair_attempts: 20,
            max_rejected_plans: 3,
            placement: PlacementOptions::default(),
            transition: TransitionOptions::default(),
            motion: MotionOptions::default(),
            composite: CompositeOptions::default(),
        }
    }
}

impl SolveOptions {
    /// These options with the given schedule.
    pub fn with_schedule(mut self, schedule: Schedule) -> Self {
        self.composite.schedule = schedule;
        self
    }
}

/// Why no plan was found.
#[derive(Debug, thiserror::Error)]
pub enum SolveError {
    /// The overall time limit ran out while `step` was running.
    #[error("time limit of {} s reached during {step}", limit.as_secs_f64())]
    TimeLimit {
        /// The step that was running.
        step: Step,
        /// The limit.
        limit: Duration,
        /// What was done until then.
        stats: Box<Stats>,
    },
    /// A step proved that nothing it can change helps: no assignment exists.
    #[error("{step} found no solution: {detail}")]
    Infeasible {
        /// The step.
        step: Step,
        /// The cause.
        cause: Cause,
        /// The cause in words.
        detail: String,
        /// What was done until then.
        stats: Box<Stats>,
    },
    /// Too many backtracks.
    #[error("gave up after {count} backtracks; the last: {detail}")]
    BacktrackLimit {
        /// How many.
        count: usize,
        /// The last cause in words.
        detail: String,
        /// What was done until then.
        stats: Box<Stats>,
    },
}

impl SolveError {
    /// The number (1–4) of the step that was running (time limit), that
    /// proved infeasibility, or whose failure was the last backtrack.
    pub fn step_number(&self) -> u8 {
        match self {
            SolveError::TimeLimit { step, .. } | SolveError::Infeasible { step, .. } => {
                step.number()
            }
            SolveError::BacktrackLimit { stats, .. } => {
                stats.backtracks.last().map_or(1, |b| b.from_step)
            }
        }
    }

    /// The statistics of the failed run.
    pub fn stats(&self) -> &Stats {
        match self {
            SolveError::TimeLimit { stats, .. }
            | SolveError::Infeasible { stats, .. }
            | SolveError::BacktrackLimit { stats, .. } => stats,
        }
    }
}

/// What the orchestrator reports as it goes (for a progress line per step).
pub trait Progress {
    /// `step` is about to run (`attempt` counts its runs from 1).
    fn step(&mut self, step: Step, attempt: u64);
    /// A backtrack happened.
    fn backtrack(&mut self, backtrack: &Backtrack);
}

/// A [`Progress`] that says nothing.
#[derive(Debug, Default)]
pub struct Silent;

impl Progress for Silent {
    fn step(&mut self, _: Step, _: u64) {}
    fn backtrack(&mut self, _: &Backtrack) {}
}

/// Refines the scenario's task plan into an executable plan. Unless
/// [`SolveOptions::max_rejected_plans`] is 0, every Step-4 plan is checked by
/// the independent validator before it is returned, and one it rejects is
/// searched again or sent back to Step 3 (see the module docs); the plan
/// returned then has passed [`validate::validate`].
pub fn solve(
    scenario: &Scenario,
    options: &SolveOptions,
    progress: &mut dyn Progress,
) -> Result<Plan, Box<SolveError>> {
    solve_screened(scenario, options, progress, &mut |s, plan, deadline| {
        validate::validate_until(s, plan, deadline).ok()
    })
}

/// The check of a Step-4 plan before it is returned: the validator's report,
/// or `None` if the deadline passed first. [`solve`] uses the validator; the
/// tests of the rejection path put a stand-in here.
type Screen<'a> = dyn FnMut(&Scenario, &Plan, Instant) -> Option<validate::Report> + 'a;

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
        return crate::merged::solve(scenario, options, progress, merged);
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
    let transit_of = |a: ActionId| match problem.plan.action(a).kind {
        ActionKind::Transit => a,
        ActionKind::Transfer => problem.plan.partner(a).unwrap_or(a),
    };
    loop {
        // Step 1, only when a placement was discarded.
        let placements = match placed.take() {
            Some(p) => p,
            None => {
                run.time_up(Step::Placements)?;
                run.runs[0] += 1;
                progress.step(Step::Placements, run.runs[0]);
                let request = PlacementRequest {
                    seed: options.seed,
                    options: run.placement_options(),
                    discarded: &discarded,
                    required: &[],
                };
                match placements::solve(scenario, &request) {
                    Ok(p) => {
                        run.stats.steps[0].add(&p.stats);
                        p
                    }
                    Err(f) => {
                        run.stats.steps[0].add(&f.stats);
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
        run.time_up(Step::Transitions)?;
        run.runs[1] += 1;
        progress.step(Step::Transitions, run.runs[1]);
        let request = TransitionRequest {
            seed: options.seed,
            options: run.transition_options(),
            placements: &placements,
            attempts: &attempts,
        };
        let transitions = match transitions::solve(scenario, &request) {
            Ok(t) => {
                run.stats.steps[1].add(&t.stats);
                t
            }
            Err(f) => {
                run.stats.steps[1].add(&f.stats);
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
        run.time_up(Step::Motion)?;
        run.runs[2] += 1;
        progress.step(Step::Motion, run.runs[2]);
        let request = MotionRequest {
            seed: options.seed,
            options: run.motion_options(),
            placements: &placements,
            transitions: &transitions,
            attempts: &attempts,
        };
        let roadmaps = match motion::solve_cached(scenario, &request, &mut motion_cache) {
            Ok(r) => {
                run.stats.steps[2].add(&r.stats);
                r
            }
            Err(f) => {
                run.stats.steps[2].add(&f.stats);
                run.time_up(Step::Motion)?;
                *attempts.entry(transit_of(f.action)).or_default() += 1;
                run.record(progress, (Step::Motion, Step::Transitions), f.cause)?;
                placed = Some(placements);
                continue;
            }
        };

        // Step 4, bounded by its work budgets (not by a share of the remaining time,
        // which would make the plan depend on the machine's speed), within the run's
        // deadline. A plan the independent validator rejects (drrt checks at its edge
        // resolution, the validator at every 240 Hz step) is searched again on a
        // fresh stream, a few times, before the roadmaps are blamed.
        let mut rejected = 0;
        let failure = loop {
            run.time_up(Step::Composite)?;
            run.runs[3] += 1;
            progress.step(Step::Composite, run.runs[3]);
            let mut composite_options = options.composite;
            composite_options.deadline = Some(run.deadline());
            let request = CompositeRequest {
                seed: options.seed,
                attempt: run.runs[3] - 1,
                options: composite_options,
                placements: &placements,
                roadmaps: &roadmaps,
            };
            match composite::solve(scenario, &request) {
                Ok(c) => {
                    run.stats.steps[3].add(&c.stats);
                    run.stats.makespan_lower_bound_s = Some(c.makespan_lower_bound);
                    let assignment = Assignment {
                        placements: placements
                            .chosen
                            .iter()
                            .map(|(&a, p)| (a, p.pose))
                            .collect(),
                        grasps: transitions.grasps.clone(),
                        configs: transitions.configs.clone(),
                    };
                    let plan = Plan {
                        problem: problem.name.clone(),
                        seed: options.seed,
                        assignment,
                        added_orderings: placements.added_orderings.clone(),
                        trajectories: c.trajectories,
                        schedule: c.schedule,
                        stats: run.final_stats(),
                    };
                    // Validated within the run's time limit: out of time, the run
                    // ends with the time limit of Step 4, which it is part of.
                    let report = if options.max_rejected_plans > 0 {
                        match screen(scenario, &plan, run.deadline()) {
                            Some(report) => Some(report),
                            None => return Err(run.time_limit(Step::Composite)),
                        }
                    } else {
                        None
                    };
                    let Some(report) = report.filter(|r| !r.is_valid()) else {
                        return Ok(Plan {
                            stats: run.final_stats(),
                            ..plan
                        });
                    };
                    rejected += 1;
                    let cause = rejection::cause(scenario, &plan, &report);
                    // A robot alone against the world is its own motion's fault: its
                    // roadmap has the edge, so another search would find it again.
                    // Only a contact between robots is worth another search.
                    if rejected >= options.max_rejected_plans || cause.action.is_some() {
                        break cause;
                    }
                    run.record(progress, (Step::Composite, Step::Composite), cause)?;
                }
                Err(f) => {
                    run.stats.steps[3].add(&f.stats);
                    if f.timed_out() {
                        return Err(run.time_limit(Step::Composite));
                    }
                    break f.cause;
                }
            }
        };
        run.time_up(Step::Composite)?;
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
