//! The run record (`refine solve --report RUN.json`): one JSON object per
//! run, the format `cargo xtask ablation` and `cargo xtask makespan` collect.
//!
//! A record is written whether or not a plan was found, so that a failed run
//! is counted, never dropped. Its fields are specified in
//! `docs/plan-format.md` ("The run record").

use super::ExportError;
use super::json::action_rows;
use super::plan_doc::ActionJson;
use hcsp_core::{Assignment, Plan, Stats};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The run record's format tag.
pub const RUN_FORMAT: &str = "hcsp-run/1";

/// What one `refine solve` run did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// Always [`RUN_FORMAT`].
    pub format: String,
    /// The problem's name.
    pub problem: String,
    /// The run's seed.
    pub seed: u64,
    /// `full`, `merge12` or `merge123`.
    pub variant: String,
    /// `async` or `sync`.
    pub schedule: String,
    /// A plan was found.
    pub solved: bool,
    /// The plan found passed the independent validator.
    pub valid: bool,
    /// Wall-clock planning time (s), validation excluded.
    pub planning_time_s: f64,
    /// Wall-clock time of Steps 1–4 (s).
    pub step_times_s: [f64; 4],
    /// Backtracks taken.
    pub backtracks: usize,
    /// The backtracks counted by (from step, to step, constraint).
    #[serde(default)]
    pub backtracks_by_cause: Vec<crate::diagnosis::CauseCount>,
    /// The cause behind most backtracks, in words
    /// ([`Dominant::describe`](crate::diagnosis::Dominant::describe)); `None` without any.
    #[serde(default)]
    pub dominant_cause: Option<String>,
    /// The plan's makespan (s); `None` without a plan.
    pub makespan_s: Option<f64>,
    /// The makespan in 240 Hz simulation steps; `None` without a plan.
    pub makespan_steps: Option<u64>,
    /// A lower bound (s) on the makespan of any plan of the same Steps 1–3 values
    /// ([`hcsp_core::Stats::makespan_lower_bound_s`]); `None` without a plan.
    #[serde(default)]
    pub makespan_lower_bound_s: Option<f64>,
    /// The lower bound in 240 Hz simulation steps; `None` without a plan.
    #[serde(default)]
    pub makespan_lower_bound_steps: Option<u64>,
    /// Why there is no (valid) plan; `None` when solved and valid.
    pub error: Option<String>,
    /// The step that was running or failed (1–4); `None` when solved.
    pub error_step: Option<u8>,
    /// A digest (16 hex digits) of Steps 1–3's result (placements, grasps,
    /// transition configurations): two runs with the same digest refined the
    /// same values, so comparing their Step 4 is a paired comparison.
    pub steps123_digest: Option<String>,
    /// The robots' names, in the problem's order.
    pub robots: Vec<String>,
    /// The abstract actions with their time spans (empty without a plan).
    pub actions: Vec<ActionJson>,
    /// Anytime improvement's rounds (`--improve`), the first plan's run first: the
    /// improvement curve (time, best makespan). Empty without improvement.
    #[serde(default)]
    pub improvement: Vec<hcsp_core::ImprovementRound>,
    /// For a problem that gives a goal: the task plans refined, in order, and how each went
    /// (`refine::goal`). Empty for a problem with a task plan.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub task_plans: Vec<crate::goal::TaskPlanRecord>,
    /// For a problem that gives a goal: the time task planning took (s), included in
    /// `planning_time_s`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_planning_s: Option<f64>,
    /// With `--paired`: the other schedule's Step 4 on this plan's own Steps 1–3 values (its
    /// makespan, or why it found none), for a truly paired comparison.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paired: Option<hcsp_core::PairedPlan>,
}

/// How the run was configured (the parts the record repeats).
#[derive(Clone, Copy, Debug)]
pub struct RunSetup<'a> {
    /// The seed.
    pub seed: u64,
    /// The variant's name.
    pub variant: &'a str,
    /// The schedule's name.
    pub schedule: &'a str,
}

impl RunReport {
    fn base(problem: &hcsp_core::Problem, setup: RunSetup<'_>, stats: &Stats) -> Self {
        Self {
            format: RUN_FORMAT.to_string(),
            problem: problem.name.clone(),
            seed: setup.seed,
            variant: setup.variant.to_string(),
            schedule: setup.schedule.to_string(),
            solved: false,
            valid: false,
            planning_time_s: stats.planning_time_s,
            step_times_s: std::array::from_fn(|i| stats.steps[i].wall_time_s),
            backtracks: stats.backtracks.len(),
            backtracks_by_cause: crate::diagnosis::counts(&stats.backtracks),
            dominant_cause: crate::diagnosis::dominant(&stats.backtracks)
                .map(|d| d.describe(problem)),
            makespan_s: None,
            makespan_steps: None,
            makespan_lower_bound_s: None,
            makespan_lower_bound_steps: None,
            error: None,
            error_step: None,
            steps123_digest: None,
            robots: problem.robots.iter().map(|r| r.name.clone()).collect(),
            actions: vec![],
            improvement: stats.improvement.clone(),
            task_plans: Vec::new(),
            task_planning_s: None,
            paired: stats.paired.clone(),
        }
    }

    /// The record with what the task planner did (a problem that gives a goal).
    pub fn with_task_plans(mut self, run: &crate::goal::GoalRun) -> Self {
        self.task_plans = run.attempts.clone();
        self.task_planning_s = Some(run.task_planning_s);
        self
    }

    /// The record of a goal for which task planning found no task plan.
    pub fn task_failed(problem: &hcsp_core::Problem, setup: RunSetup<'_>, error: String) -> Self {
        Self {
            error: Some(error),
            ..Self::base(problem, setup, &Stats::default())
        }
    }

    /// The record of a run that found `plan`; `violations` is the validator's
    /// verdict in words when the plan failed validation.
    pub fn solved(
        problem: &hcsp_core::Problem,
        setup: RunSetup<'_>,
        plan: &Plan,
        violations: Option<String>,
    ) -> Result<Self, ExportError> {
        let (actions, _) = action_rows(problem, plan)?;
        Ok(Self {
            solved: true,
            valid: violations.is_none(),
            makespan_s: Some(plan.makespan()),
            makespan_steps: Some(plan.makespan_steps()),
            makespan_lower_bound_s: plan.stats.makespan_lower_bound_s,
            makespan_lower_bound_steps: plan
                .stats
                .makespan_lower_bound_s
                .map(hcsp_core::seconds_to_steps),
            error: violations.map(|v| format!("the plan failed validation: {v}")),
            steps123_digest: Some(digest(&plan.assignment)),
            actions,
            ..Self::base(problem, setup, &plan.stats)
        })
    }

    /// The record, with `error` telling that an output of the run (`--out`,
    /// `--json`) could not be written, when `error` is `Some`. The run then
    /// failed (exit 1) even though a plan was found, and the record says so.
    pub fn with_output_error(mut self, error: Option<String>) -> Self {
        if let Some(e) = error {
            self.error = Some(match self.error.take() {
                Some(earlier) => format!("{e}; {earlier}"),
                None => e,
            });
        }
        self
    }

    /// The record of a run that found no plan.
    pub fn failed(
        problem: &hcsp_core::Problem,
        setup: RunSetup<'_>,
        stats: &Stats,
        error: String,
        step: u8,
    ) -> Self {
        Self {
            error: Some(error),
            error_step: Some(step),
            ..Self::base(problem, setup, stats)
        }
    }

    /// Writes the record to `path` as pretty JSON, atomically.
    pub fn write(&self, path: &Path) -> Result<(), ExportError> {
        let mut text = serde_json::to_vec_pretty(self).map_err(|source| ExportError::Json {
            path: path.to_path_buf(),
            source,
        })?;
        text.push(b'\n');
        super::write_atomic(path, &text)
    }
}

/// FNV-1a (64 bit) of the assignment's RON text: stable across runs and
/// machines (RON prints floats exactly), cheap, and not a security boundary.
fn digest(assignment: &Assignment) -> String {
    let text = ron::to_string(assignment).unwrap_or_default();
    format!("{:016x}", fnv1a64(text.as_bytes()))
}

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_digest_tells_assignments_apart_and_is_stable() {
        let a = Assignment::default();
        let mut b = Assignment::default();
        b.placements
            .insert(hcsp_core::ActionId::new(1), hcsp_core::Pose::identity());
        assert_eq!(digest(&a), digest(&a.clone()));
        assert_ne!(digest(&a), digest(&b));
        assert_eq!(digest(&a).len(), 16);
    }

    /// A golden digest: the same assignment gives the same digest in every
    /// process and on every machine, so records from different runs compare.
    /// If this fails, the RON text of assignments changed (a field, the float
    /// printing) and so did every recorded digest: update the record format's
    /// docs with the values. The digest was computed from the text below with
    /// an independent FNV-1a (Python), not copied from this code's output.
    #[test]
    fn the_digest_is_golden() {
        let mut a = Assignment::default();
        a.placements.insert(
            hcsp_core::ActionId::new(1),
            hcsp_core::Pose::translation(0.1, -0.25, 1.0 / 3.0),
        );
        assert_eq!(
            ron::to_string(&a).unwrap_or_default(),
            "(placements:{1:(rotation:(0.0,0.0,0.0,1.0),translation:(0.1,-0.25,0.3333333333333333))},grasps:{},configs:{})"
        );
        assert_eq!(digest(&a), "da07bfbfe71d037c");
    }

    /// The hash is FNV-1a as published (the reference test vectors of
    /// draft-eastlake-fnv), so another tool can recompute a record's digest.
    #[test]
    fn the_digest_hash_is_fnv1a_64() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
