//! The ablation variants of Section IV: MERGE 1&2 and MERGE 1–3.
//!
//! The full refinement ([`crate::refinement`]) decomposes the problem: Step 1
//! checks placements (CFree among objects, Contain) and settles the orderings
//! before Step 2 solves any IK, Step 2 checks transition configurations before
//! Step 3 plans any motion, and a failure goes back, with its cause, to the
//! step that can change what the cause names. The variants undo part of that
//! decomposition, to measure what it is worth. Each draws whole *candidates*,
//! numbered k = 0, 1, 2, …, and throws a candidate away on any failure:
//!
//! - **MERGE 1&2** (`--variant merge12`, [`Variant::Merge12`]): placements
//!   and transition configurations are sampled together. Candidate k draws
//!   one placement per transfer (uniform in its region, from the transfer's
//!   Step-1 stream for attempt k), runs Step 2's sampling and IK on it (stream
//!   attempt k), and only then checks what Step 1 would have checked — each
//!   pose contained and free of the fixed objects, the objects free of each
//!   other, the orderings the poses force. Steps 3 and 4 then run as in the
//!   full refinement.
//! - **MERGE 1–3** (`--variant merge123`, [`Variant::Merge123`]): placements,
//!   transition configurations and motion plans are sampled together. Step 2
//!   takes the first IK solution of each side unchecked, and the candidate's
//!   Step-3 roadmaps are computed before Step 1's and Step 2's collision
//!   checks, so unverified candidates reach the motion planner. Step 4 as in
//!   full.
//!
//! Before Step 1's check no ordering is known, so which objects are in a
//! region when an action reaches it is open. The unchecked candidate's
//! obstacle cache therefore holds only the objects that are there whatever
//! orderings the check may add (`placements::unchecked`): a subset of the
//! checked candidate's cache. (The other choice, every object that may be
//! there, would reject every candidate of a problem that needs an ordering,
//! such as `fixtures/tiny_region.ron`.) Once the check has settled the
//! orderings, Step 2's collision check of the chosen configurations is
//! completed (MERGE 1&2) or made (MERGE 1–3) against the checked cache
//! (`transitions::check`), and Step 3 plans against that cache: for MERGE
//! 1–3 the roadmaps whose objects did not change come back from the cache,
//! the others are planned again. So the variants return plans checked
//! exactly like the full refinement's.
//!
//! There is no cause-directed backtracking: every rejection — Step 1's or
//! Step 2's check, a motion problem without solution, Step 4 out of time or
//! iterations, or its plans rejected by the validator (Step 4 and its
//! validation run as in the full refinement, `crate::step4`) — is recorded as a
//! [`Backtrack`](hcsp_core::Backtrack) from the failing step to Step 1 (a new candidate) with its
//! cause, and the next candidate is drawn. The run is deterministic per seed:
//! every stream is derived from (seed, purpose, k).
//!
//! [`Variant::Merge12`]: crate::refinement::Variant::Merge12
//! [`Variant::Merge123`]: crate::refinement::Variant::Merge123

use crate::motion::{self, MotionCache, MotionRequest, Roadmaps};
use crate::placements::{self, Placements};
use crate::run::Run;
use crate::solve_error::SolveError;
use crate::solve_options::SolveOptions;
use crate::step4::{self, Screen};
use crate::steps::{Progress, Step};
use crate::transitions::{self, Collisions, PairMemo, TransitionRequest, Transitions};
use hcsp_core::{ActionId, ActionKind, Cause, Counters, Plan, Pose, StepStats};
use kin::Scenario;
use std::collections::BTreeMap;
use std::time::Instant;

/// Which steps are merged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Merged {
    /// Steps 1 and 2 (MERGE 1&2).
    Steps12,
    /// Steps 1, 2 and 3 (MERGE 1–3).
    Steps123,
}

/// Solves with a merged variant: candidate after candidate until one passes
/// every step, the time limit or the backtrack limit.
pub(crate) fn solve(
    scenario: &Scenario,
    options: &SolveOptions,
    progress: &mut dyn Progress,
    merged: Merged,
    screen: &mut Screen<'_>,
) -> Result<Plan, Box<SolveError>> {
    let mut run = Run::new(scenario, options);
    let problem = scenario.problem();
    let transfers: Vec<ActionId> = problem
        .plan
        .action_ids()
        .filter(|&a| problem.plan.action(a).kind == ActionKind::Transfer)
        .collect();
    // The backtrack limit (or the clock) ends the loop long before k wraps.
    let mut k = 0u64;
    loop {
        match candidate(&mut run, progress, merged, &transfers, k, screen)? {
            Ok(plan) => return Ok(plan),
            // No decomposition to direct the cause: a new candidate (Step 1's draw).
            Err((step, cause)) => run.record(progress, (step, Step::Placements), cause)?,
        }
        k = k.wrapping_add(1);
    }
}

/// What rejected a candidate: the step whose check failed and why.
type Rejection = (Step, Cause);

/// Draws candidate `k` and takes it through every step: a plan, a rejection,
/// or the end of the run (time limit).
fn candidate(
    run: &mut Run<'_>,
    progress: &mut dyn Progress,
    merged: Merged,
    transfers: &[ActionId],
    k: u64,
    screen: &mut Screen<'_>,
) -> Result<Result<Plan, Rejection>, Box<SolveError>> {
    let scenario = run.scenario;
    let options = run.options;
    let problem = scenario.problem();
    let sample = usize::try_from(k).unwrap_or(usize::MAX);

    // The placements, unchecked.
    run.enter(Step::Placements, progress)?;
    let drawn = Instant::now();
    let poses: BTreeMap<ActionId, Pose> = transfers
        .iter()
        .map(|&t| (t, placements::draw_candidate(problem, options.seed, t, k)))
        .collect();
    let unchecked = placements::unchecked(scenario, &options.placement, &poses, sample);
    run.stats.step_mut(Step::Placements).samples += poses.len() as u64;
    run.stats.step_mut(Step::Placements).wall_time_s += drawn.elapsed().as_secs_f64();
    // Every stream of the candidate is its own: attempt k for every action.
    let attempts: BTreeMap<ActionId, u64> = problem.plan.action_ids().map(|a| (a, k)).collect();

    // Step 2's sampling and IK on them.
    run.enter(Step::Transitions, progress)?;
    let collisions = match merged {
        Merged::Steps12 => Collisions::Checked,
        Merged::Steps123 => Collisions::Unchecked,
    };
    let request = TransitionRequest {
        seed: options.seed,
        options: run.transition_options(),
        placements: &unchecked,
        attempts: &attempts,
    };
    let transitions =
        match transitions::solve_with(scenario, &request, collisions, &mut PairMemo::new()) {
            Ok(t) => {
                run.stats.step_mut(Step::Transitions).add(&t.stats);
                t
            }
            Err(f) => {
                run.stats.step_mut(Step::Transitions).add(&f.stats);
                if f.timed_out {
                    return Err(run.time_limit(Step::Transitions));
                }
                return Ok(Err((Step::Transitions, f.cause)));
            }
        };

    // One cache per candidate: a new candidate changes every input anyway.
    let mut cache = MotionCache::new();
    if merged == Merged::Steps123 {
        // Step 3 on the unchecked candidate.
        if let Err(cause) = motion_step(
            run,
            progress,
            &unchecked,
            &transitions,
            &attempts,
            &mut cache,
        )? {
            return Ok(Err((Step::Motion, cause)));
        }
    }

    // What Step 1 would have checked before any IK.
    run.time_up(Step::Placements)?;
    let checking = Instant::now();
    let mut check_stats = StepStats::default();
    let checked = placements::check_candidate(
        scenario,
        &options.placement,
        &poses,
        sample,
        &mut check_stats,
    );
    check_stats.wall_time_s = checking.elapsed().as_secs_f64();
    check_stats.failures += u64::from(checked.is_err());
    run.stats.step_mut(Step::Placements).add(&check_stats);
    let placed = match checked {
        Ok(p) => p,
        Err(f) => return Ok(Err((Step::Placements, f.cause))),
    };

    // Step 2's collision check against the checked candidate's objects.
    run.time_up(Step::Transitions)?;
    let checking = Instant::now();
    let mut check_stats = StepStats::default();
    let verdict = transitions::check(scenario, &placed, &transitions, &mut check_stats);
    check_stats.wall_time_s = checking.elapsed().as_secs_f64();
    check_stats.failures += u64::from(verdict.is_err());
    run.stats.step_mut(Step::Transitions).add(&check_stats);
    if let Err(cause) = verdict {
        return Ok(Err((Step::Transitions, cause)));
    }

    // Step 3 as in the full refinement (MERGE 1–3: the roadmaps whose objects
    // did not change come from the cache).
    let roadmaps = match motion_step(run, progress, &placed, &transitions, &attempts, &mut cache)? {
        Ok(r) => r,
        Err(cause) => return Ok(Err((Step::Motion, cause))),
    };

    // Step 4 and the validator, as in the full refinement (`step4`).
    step4::validated_plan(run, progress, &placed, &transitions, &roadmaps, screen)
        .map(|r| r.map_err(|cause| (Step::Composite, cause)))
}

/// Step 3 on a candidate: its roadmaps, or the cause of its failure.
fn motion_step(
    run: &mut Run<'_>,
    progress: &mut dyn Progress,
    placements: &Placements,
    transitions: &Transitions,
    attempts: &BTreeMap<ActionId, u64>,
    cache: &mut MotionCache,
) -> Result<Result<Roadmaps, Cause>, Box<SolveError>> {
    run.enter(Step::Motion, progress)?;
    let request = MotionRequest {
        seed: run.options.seed,
        options: run.motion_options(),
        placements,
        transitions,
        attempts,
    };
    match motion::solve_cached(run.scenario, &request, cache) {
        Ok(r) => {
            run.stats.step_mut(Step::Motion).add(&r.stats);
            Ok(Ok(r))
        }
        Err(f) => {
            run.stats.step_mut(Step::Motion).add(&f.stats);
            // A failure because the deadline passed is the time limit's.
            run.time_up(Step::Motion)?;
            Ok(Err(f.cause))
        }
    }
}
