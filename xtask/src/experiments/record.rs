//! One run's record, and the files that hold a list of them: `runs.json` (a
//! JSON list of objects, everything) and `runs.csv` (one row per run, without
//! the action spans).
//!
//! Records are always written sorted by (team size, variant, schedule,
//! seed) — the team size only in the scale experiment — so a
//! serial run, a parallel run and a merge of shards write the same files
//! apart from the wall-time fields.

use serde::{Deserialize, Serialize};
use std::path::Path;

/// The planner variant (`refine solve --variant`).
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Variant {
    /// All four steps separately, with informed backtracking.
    Full,
    /// Steps 1 and 2 merged.
    Merge12,
    /// Steps 1, 2 and 3 merged.
    Merge123,
}

impl Variant {
    pub(crate) const ALL: [Variant; 3] = [Variant::Full, Variant::Merge12, Variant::Merge123];

    pub(crate) fn name(self) -> &'static str {
        match self {
            Variant::Full => "full",
            Variant::Merge12 => "merge12",
            Variant::Merge123 => "merge123",
        }
    }
}

/// The Step 4 schedule (`refine solve --schedule`).
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Serialize,
    Deserialize,
    clap::ValueEnum,
)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Schedule {
    /// Each robot at its own pace.
    Async,
    /// The lockstep baseline.
    Sync,
}

impl Schedule {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Schedule::Async => "async",
            Schedule::Sync => "sync",
        }
    }
}

/// How a run ended. Every run gets one; none is dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum Outcome {
    /// A plan was found and passed the independent validator (exit 0).
    Solved,
    /// No plan within the limits (exit 1, the report says why).
    NoPlan,
    /// A plan was found but failed validation (exit 1).
    Invalid,
    /// Still running at the time limit plus the kill margin: killed.
    Hung,
    /// Died by a signal, exited with an unexpected code, or left no readable,
    /// consistent report.
    Crashed,
    /// The planner rejected its input (exit 2).
    BadInput,
}

impl Outcome {
    pub(crate) fn name(self) -> &'static str {
        match self {
            Outcome::Solved => "solved",
            Outcome::NoPlan => "no_plan",
            Outcome::Invalid => "invalid",
            Outcome::Hung => "hung",
            Outcome::Crashed => "crashed",
            Outcome::BadInput => "bad_input",
        }
    }
}

/// One abstract action's time span in a solved run (for the Gantt chart).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct ActionSpan {
    /// The robot's name.
    pub(crate) robot: String,
    /// `transit` or `transfer`.
    pub(crate) kind: String,
    /// The object grasped or carried.
    pub(crate) object: String,
    /// Start time (s).
    pub(crate) start: f64,
    /// End time (s).
    pub(crate) end: f64,
}

/// What one planner run did, as recorded by the xtask.
///
/// Fields added after the first records were written carry
/// `#[serde(default)]`, so that older `runs.json` files still merge.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Record {
    pub(crate) seed: u64,
    /// The number of robots of the generated problem the run solved (the
    /// scale experiment); `None` in the experiments on one fixed problem.
    #[serde(default)]
    pub(crate) team_size: Option<u32>,
    pub(crate) variant: Variant,
    pub(crate) schedule: Schedule,
    pub(crate) outcome: Outcome,
    /// The planner found a plan (from its report).
    pub(crate) solved: bool,
    /// The plan passed the validator (from its report).
    pub(crate) valid: bool,
    /// The planner's own planning time (s); `None` without a report.
    pub(crate) planning_time_s: Option<f64>,
    /// The planner's time in Steps 1–4 (s); `None` without a report.
    pub(crate) step_times_s: Option<[f64; 4]>,
    /// Process wall time as measured here (s): load, plan, validate, write.
    pub(crate) wall_time_s: f64,
    pub(crate) backtracks: Option<u64>,
    pub(crate) makespan_s: Option<f64>,
    /// Makespan in 240 Hz simulation steps.
    pub(crate) makespan_steps: Option<u64>,
    /// A lower bound on any plan's makespan for the run's Steps 1–3 result
    /// (s), from the planner's report; `None` without a plan or from a
    /// planner that does not report one.
    #[serde(default)]
    pub(crate) makespan_lower_bound_s: Option<f64>,
    /// The same in 240 Hz simulation steps.
    #[serde(default)]
    pub(crate) makespan_lower_bound_steps: Option<u64>,
    /// Why the run has no valid plan (the planner's words, or ours for a
    /// crash or a hang); `None` when solved.
    pub(crate) error: Option<String>,
    /// The step (1–4) that failed or was running at the limit.
    pub(crate) error_step: Option<u8>,
    /// Digest of the Steps 1–3 result: equal digests make a truly paired
    /// async/sync comparison.
    pub(crate) steps123_digest: Option<String>,
    /// The process's exit code (`None` when killed or signalled).
    pub(crate) exit_code: Option<i32>,
    /// The signal that ended the process, if one did.
    pub(crate) signal: Option<i32>,
    pub(crate) robots: Vec<String>,
    pub(crate) actions: Vec<ActionSpan>,
    /// With `--improve`: the planner's improvement rounds, the first plan's run first (the
    /// improvement curve); empty without.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) improvement: Vec<CurvePoint>,
    /// For a problem that gives a goal (`cargo xtask goal`): the planner's task planning time
    /// (s), within `planning_time_s`; `None` for a problem with a task plan.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) task_planning_s: Option<f64>,
    /// For a goal: how many task plans the run refined (its feedback loop's attempts).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) task_plans_tried: Option<usize>,
    /// With `refine solve --paired` (the makespan experiment's synchronous runs): the other
    /// schedule's Step 4 on this run's own final Steps 1–3 values.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) paired: Option<Paired>,
}

/// The other schedule on a run's own Steps 1–3 values (`hcsp_core::PairedPlan`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Paired {
    /// `"async"` or `"sync"`.
    pub(crate) schedule: String,
    /// Its makespan in 240 Hz steps; `None` when it found no valid plan.
    pub(crate) makespan_steps: Option<u64>,
    /// Why not, when it found none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub(crate) error: Option<String>,
}

/// One improvement round of a run (`refine solve --improve`): when it ended and the shortest
/// makespan found by then.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct CurvePoint {
    /// Seconds since the run began.
    pub(crate) ended_at_s: f64,
    /// The round's own plan's makespan (s); `None` if it found none.
    pub(crate) makespan_s: Option<f64>,
    /// The shortest makespan (s) so far.
    pub(crate) best_makespan_s: Option<f64>,
    /// The round ran to its end (with a plan or without); `false` for one that the budget,
    /// the time limit or Ctrl-C cut short and the planner dropped.
    pub(crate) completed: bool,
}

impl Record {
    /// Improvement rounds after the first plan that ran to their end; `None` without
    /// improvement.
    pub(crate) fn completed_rounds(&self) -> Option<usize> {
        let rounds = self.improvement.get(1..)?;
        Some(rounds.iter().filter(|p| p.completed).count())
    }

    /// The first plan's makespan (s) before improvement: the round-0 point, or the makespan
    /// itself for a run without improvement.
    pub(crate) fn first_makespan_s(&self) -> Option<f64> {
        match self.improvement.first() {
            Some(p) => p.makespan_s,
            None => self.makespan_s,
        }
    }

    /// The sort key of every list of records.
    pub(crate) fn key(&self) -> (Option<u32>, Variant, Schedule, u64) {
        (self.team_size, self.variant, self.schedule, self.seed)
    }

    /// Makespan ÷ its lower bound, when both are known: in simulation steps
    /// (exact integers) if the report has both in steps, else in seconds.
    pub(crate) fn makespan_ratio(&self) -> Option<f64> {
        match (self.makespan_steps, self.makespan_lower_bound_steps) {
            (Some(m), Some(lb)) if lb > 0 => Some(m as f64 / lb as f64),
            _ => match (self.makespan_s, self.makespan_lower_bound_s) {
                (Some(m), Some(lb)) if lb > 0.0 => Some(m / lb),
                _ => None,
            },
        }
    }

    /// The record with its wall-clock fields cleared: what must be identical
    /// between a serial and a parallel run.
    #[cfg(test)]
    pub(crate) fn without_timing(&self) -> Record {
        Record {
            planning_time_s: None,
            step_times_s: None,
            wall_time_s: 0.0,
            task_planning_s: None,
            ..self.clone()
        }
    }
}

/// Sorts records by (team size, variant, schedule, seed).
pub(crate) fn sort(records: &mut [Record]) {
    records.sort_by_key(Record::key);
}

/// Writes `runs.json` and `runs.csv` into `dir`.
pub(crate) fn write_all(records: &[Record], dir: &Path) -> Result<(), String> {
    let json = serde_json::to_string_pretty(records).map_err(|e| format!("records: {e}"))?;
    write(&dir.join("runs.json"), &(json + "\n"))?;
    write(&dir.join("runs.csv"), &to_csv(records)?)
}

/// Reads a `runs.json` written by [`write_all`].
pub(crate) fn read_json(path: &Path) -> Result<Vec<Record>, String> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: not a runs.json: {e}", path.display()))
}

pub(crate) fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("writing {}: {e}", path.display()))
}

/// One row of `runs.csv`: the record without its lists, the step times in columns.
#[derive(serde::Serialize)]
struct CsvRow<'a> {
    seed: u64,
    team_size: Option<u32>,
    variant: &'a str,
    schedule: &'a str,
    outcome: &'a str,
    solved: bool,
    valid: bool,
    planning_time_s: Option<f64>,
    step1_s: Option<f64>,
    step2_s: Option<f64>,
    step3_s: Option<f64>,
    step4_s: Option<f64>,
    wall_time_s: f64,
    backtracks: Option<u64>,
    makespan_s: Option<f64>,
    makespan_steps: Option<u64>,
    makespan_lower_bound_s: Option<f64>,
    makespan_lower_bound_steps: Option<u64>,
    error_step: Option<u8>,
    steps123_digest: Option<&'a str>,
    exit_code: Option<i32>,
    signal: Option<i32>,
    first_makespan_s: Option<f64>,
    improvement_rounds: Option<usize>,
    /// `--paired`: the other schedule's makespan on this run's Steps 1–3 values.
    paired_makespan_steps: Option<u64>,
    error: &'a str,
}

impl<'a> CsvRow<'a> {
    fn of(r: &'a Record) -> Self {
        let step = |i: usize| r.step_times_s.map(|s| s[i]);
        Self {
            seed: r.seed,
            team_size: r.team_size,
            variant: r.variant.name(),
            schedule: r.schedule.name(),
            outcome: r.outcome.name(),
            solved: r.solved,
            valid: r.valid,
            planning_time_s: r.planning_time_s,
            step1_s: step(0),
            step2_s: step(1),
            step3_s: step(2),
            step4_s: step(3),
            wall_time_s: r.wall_time_s,
            backtracks: r.backtracks,
            makespan_s: r.makespan_s,
            makespan_steps: r.makespan_steps,
            makespan_lower_bound_s: r.makespan_lower_bound_s,
            makespan_lower_bound_steps: r.makespan_lower_bound_steps,
            error_step: r.error_step,
            steps123_digest: r.steps123_digest.as_deref(),
            exit_code: r.exit_code,
            signal: r.signal,
            first_makespan_s: r.first_makespan_s(),
            // Rounds after the first plan that ran to their end.
            improvement_rounds: r.completed_rounds(),
            paired_makespan_steps: r.paired.as_ref().and_then(|p| p.makespan_steps),
            error: r.error.as_deref().unwrap_or(""),
        }
    }
}

/// The records as CSV (the csv crate: a header from the row's fields, RFC 4180 quoting,
/// missing values empty).
fn to_csv(records: &[Record]) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in records {
        w.serialize(CsvRow::of(r))
            .map_err(|e| format!("runs.csv: {e}"))?;
    }
    let bytes = w.into_inner().map_err(|e| format!("runs.csv: {e}"))?;
    String::from_utf8(bytes).map_err(|e| format!("runs.csv: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_errors_and_leaves_missing_fields_empty() {
        let r = Record {
            seed: 3,
            team_size: None,
            variant: Variant::Merge12,
            schedule: Schedule::Sync,
            outcome: Outcome::Crashed,
            solved: false,
            valid: false,
            planning_time_s: None,
            step_times_s: None,
            wall_time_s: 0.5,
            backtracks: None,
            makespan_s: None,
            makespan_steps: None,
            makespan_lower_bound_s: None,
            makespan_lower_bound_steps: None,
            error: Some("killed by signal 9, \"SIGKILL\"".into()),
            error_step: None,
            steps123_digest: None,
            exit_code: None,
            signal: Some(9),
            robots: vec![],
            actions: vec![],
            improvement: vec![],
            task_planning_s: None,
            task_plans_tried: None,
            paired: None,
        };
        let csv = to_csv(std::slice::from_ref(&r)).expect("csv");
        let header = csv.lines().next().expect("a header");
        assert!(header.starts_with("seed,team_size,variant,"), "{header}");
        assert!(
            header.ends_with(
                ",exit_code,signal,first_makespan_s,improvement_rounds,paired_makespan_steps,error"
            ),
            "{header}"
        );
        let row = csv.lines().nth(1).expect("one row");
        assert_eq!(
            row,
            "3,,merge12,sync,crashed,false,false,,,,,,0.5,,,,,,,,,9,,,,\"killed by signal 9, \"\"SIGKILL\"\"\""
        );
        assert_eq!(header.split(',').count(), 26, "{header}");
        // A scale run with a lower bound fills the new columns.
        let mut r = r;
        r.team_size = Some(6);
        r.outcome = Outcome::Solved;
        r.makespan_s = Some(75.0);
        r.makespan_steps = Some(18_000);
        r.makespan_lower_bound_s = Some(50.0);
        r.makespan_lower_bound_steps = Some(12_000);
        r.error = None;
        let csv = to_csv(&[r.clone()]).expect("csv");
        let row = csv.lines().nth(1).expect("one row");
        assert_eq!(row.split(',').count(), 26, "{row}");
        assert!(row.starts_with("3,6,merge12,sync,solved,"), "{row}");
        assert!(row.contains(",75.0,18000,50.0,12000,"), "{row}");
        assert_eq!(r.makespan_ratio(), Some(1.5));
        // Steps win over seconds; seconds serve when steps are missing.
        r.makespan_lower_bound_steps = None;
        r.makespan_lower_bound_s = Some(60.0);
        assert_eq!(r.makespan_ratio(), Some(1.25));
        r.makespan_lower_bound_s = None;
        assert_eq!(r.makespan_ratio(), None);
    }

    /// A runs.json written before the team size and the lower bound existed
    /// still reads, with those fields absent.
    #[test]
    fn old_records_without_the_new_fields_still_parse() {
        let old = r#"[{"seed": 1, "variant": "full", "schedule": "async", "outcome": "solved",
            "solved": true, "valid": true, "planning_time_s": 5.0, "step_times_s": [0, 1, 1, 3],
            "wall_time_s": 5.5, "backtracks": 2, "makespan_s": 71.3, "makespan_steps": 17105,
            "error": null, "error_step": null, "steps123_digest": "00ff", "exit_code": 0,
            "signal": null, "robots": ["r1"], "actions": []}]"#;
        let records: Vec<Record> = serde_json::from_str(old).expect("old runs.json");
        assert_eq!(records.len(), 1);
        assert_eq!(records[0].team_size, None);
        assert_eq!(records[0].makespan_lower_bound_s, None);
        assert_eq!(records[0].makespan_lower_bound_steps, None);
        assert_eq!(records[0].makespan_ratio(), None);
    }
}
