//! Runs the planner once, in its own process, and turns whatever happened
//! into a [`Record`].
//!
//! The planner gets `--time-limit` and is trusted to stop by itself; if it is
//! still running `kill_margin` seconds after the limit it is killed and the
//! run recorded as hung. Its report (`--report`) is the source of every
//! field; the exit status is checked against it, and a run that died
//! without a report is recorded from its exit status alone.

use super::record::{ActionSpan, CurvePoint, Outcome, Paired, Record, Schedule, Variant};
use serde::Deserialize;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};
use wait_timeout::ChildExt;

/// The report format this xtask reads (`refine solve --report`).
const RUN_FORMAT: &str = "hcsp-run/1";

/// The planner binary and the options shared by all runs of an experiment.
#[derive(Clone, Debug)]
pub(crate) struct Planner {
    /// `target/release/refine`, or the binary given with `--refine`.
    pub(crate) bin: PathBuf,
    /// The problem file.
    pub(crate) problem: PathBuf,
    /// `--time-limit` of every run (s).
    pub(crate) time_limit_s: f64,
    /// How long past the limit a run may go on before it is killed (s).
    pub(crate) kill_margin_s: f64,
    /// `--improve` of every run (s); 0: none (the flag is not passed).
    pub(crate) improve_s: f64,
    /// Pass `--paired` to the synchronous runs: the asynchronous Step 4 on each synchronous
    /// run's own Steps 1–3 values, a truly paired comparison.
    pub(crate) paired: bool,
    /// Where the reports (`reports/`) and the planner's output (`logs/`) go.
    pub(crate) work_dir: PathBuf,
}

/// One run to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct RunSpec {
    pub(crate) variant: Variant,
    pub(crate) schedule: Schedule,
    pub(crate) seed: u64,
    /// The team size of the generated problem to solve (scale); `None`: the
    /// experiment's one problem.
    pub(crate) team: Option<u32>,
}

impl RunSpec {
    /// `full-async-7` (`n6-full-async-7` in the scale experiment): the stem
    /// of the run's report and log files.
    pub(crate) fn stem(&self) -> String {
        let team = self.team.map_or(String::new(), |n| format!("n{n}-"));
        format!(
            "{team}{}-{}-{}",
            self.variant.name(),
            self.schedule.name(),
            self.seed
        )
    }
}

/// The fields of the planner's report this xtask uses (others are ignored).
#[derive(Debug, Deserialize)]
struct Report {
    format: String,
    seed: u64,
    variant: String,
    schedule: String,
    solved: bool,
    valid: bool,
    planning_time_s: f64,
    step_times_s: [f64; 4],
    backtracks: u64,
    makespan_s: Option<f64>,
    makespan_steps: Option<u64>,
    // Newer planners only: absent from older reports.
    #[serde(default)]
    makespan_lower_bound_s: Option<f64>,
    #[serde(default)]
    makespan_lower_bound_steps: Option<u64>,
    error: Option<String>,
    error_step: Option<u8>,
    steps123_digest: Option<String>,
    #[serde(default)]
    robots: Vec<String>,
    #[serde(default)]
    actions: Vec<ActionSpan>,
    // With `--improve` only.
    #[serde(default)]
    improvement: Vec<ReportRound>,
    // For a problem that gives a goal only.
    #[serde(default)]
    task_planning_s: Option<f64>,
    #[serde(default)]
    task_plans: Vec<serde_json::Value>,
    // With `--paired` only.
    #[serde(default)]
    paired: Option<ReportPaired>,
}

/// The report's `paired` (`hcsp_core::PairedPlan`).
#[derive(Debug, Deserialize)]
struct ReportPaired {
    schedule: String,
    makespan_steps: Option<u64>,
    error: Option<String>,
}

/// A round of the report's `improvement` (`hcsp_core::ImprovementRound`).
#[derive(Debug, Deserialize)]
struct ReportRound {
    ended_at_s: f64,
    makespan_s: Option<f64>,
    best_makespan_s: Option<f64>,
    /// `"shorter"`, `"not_shorter"`, `{"no_plan": why}`, `"out_of_time"` or `"stopped"`.
    outcome: serde_json::Value,
}

impl ReportRound {
    fn point(&self) -> CurvePoint {
        let dropped = matches!(self.outcome.as_str(), Some("out_of_time" | "stopped"));
        CurvePoint {
            ended_at_s: self.ended_at_s,
            makespan_s: self.makespan_s,
            best_makespan_s: self.best_makespan_s,
            completed: !dropped,
        }
    }
}

/// How the process ended.
enum Exit {
    Status(ExitStatus),
    /// Killed by us after the limit and the margin.
    Killed,
}

impl Planner {
    /// Runs `spec` and records it. Never fails: a run that cannot even be
    /// started is recorded as crashed, with the reason.
    pub(crate) fn run(&self, spec: RunSpec) -> Record {
        let report_path = self.work_dir.join("reports").join(spec.stem() + ".json");
        let log_path = self.work_dir.join("logs").join(spec.stem() + ".log");
        let started = Instant::now();
        let exit = self.execute(spec, &report_path, &log_path);
        let wall_time_s = started.elapsed().as_secs_f64();
        let mut record = blank(spec, wall_time_s);
        match exit {
            Err(e) => crashed(&mut record, e),
            Ok(Exit::Killed) => {
                record.outcome = Outcome::Hung;
                record.error = Some(format!(
                    "still running {} s after the {} s time limit: killed",
                    self.kill_margin_s, self.time_limit_s
                ));
            }
            Ok(Exit::Status(status)) => classify(&mut record, status, &report_path, &log_path),
        }
        record
    }

    fn execute(&self, spec: RunSpec, report: &Path, log: &Path) -> Result<Exit, String> {
        for dir in [report.parent(), log.parent()].into_iter().flatten() {
            std::fs::create_dir_all(dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
        }
        // A report left by an earlier run must not be read as this run's.
        match std::fs::remove_file(report) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(format!("removing {}: {e}", report.display())),
        }
        let log_file =
            std::fs::File::create(log).map_err(|e| format!("creating {}: {e}", log.display()))?;
        let log_err = log_file
            .try_clone()
            .map_err(|e| format!("{}: {e}", log.display()))?;
        // Only the synchronous runs are paired (the asynchronous Step 4 on their values).
        let paired = self.paired && spec.schedule == Schedule::Sync;
        let mut child = Command::new(&self.bin)
            .arg("solve")
            .arg(&self.problem)
            .args(["--seed", &spec.seed.to_string()])
            .args(["--time-limit", &self.time_limit_s.to_string()])
            .args(["--variant", spec.variant.name()])
            .args(["--schedule", spec.schedule.name()])
            .args(improve_args(self.improve_s))
            .args(paired.then_some("--paired"))
            .arg("--report")
            .arg(report)
            .stdin(Stdio::null())
            .stdout(log_file)
            .stderr(log_err)
            .spawn()
            .map_err(|e| format!("starting {}: {e}", self.bin.display()))?;
        // A paired run plans the other schedule after its plan, within a time limit of its own.
        let limits = if paired { 2.0 } else { 1.0 };
        let deadline = Duration::from_secs_f64(limits * self.time_limit_s + self.kill_margin_s);
        match child
            .wait_timeout(deadline)
            .map_err(|e| format!("waiting for the planner: {e}"))?
        {
            Some(status) => Ok(Exit::Status(status)),
            None => {
                // SIGKILL: a planner past its own limit is not trusted to
                // handle a gentler signal.
                let _ = child.kill();
                let _ = child.wait();
                Ok(Exit::Killed)
            }
        }
    }
}

/// `--improve S` when `s` is positive: a planner from before the option exists is run
/// without it.
fn improve_args(s: f64) -> Vec<String> {
    if s > 0.0 {
        vec!["--improve".into(), s.to_string()]
    } else {
        vec![]
    }
}

fn blank(spec: RunSpec, wall_time_s: f64) -> Record {
    Record {
        seed: spec.seed,
        team_size: spec.team,
        variant: spec.variant,
        schedule: spec.schedule,
        outcome: Outcome::Crashed,
        solved: false,
        valid: false,
        planning_time_s: None,
        step_times_s: None,
        wall_time_s,
        backtracks: None,
        makespan_s: None,
        makespan_steps: None,
        makespan_lower_bound_s: None,
        makespan_lower_bound_steps: None,
        error: None,
        error_step: None,
        steps123_digest: None,
        exit_code: None,
        signal: None,
        robots: vec![],
        actions: vec![],
        improvement: vec![],
        task_planning_s: None,
        task_plans_tried: None,
        paired: None,
    }
}

fn crashed(record: &mut Record, why: String) {
    record.outcome = Outcome::Crashed;
    record.error = Some(why);
}

#[cfg(unix)]
fn signal_of(status: ExitStatus) -> Option<i32> {
    use std::os::unix::process::ExitStatusExt;
    status.signal()
}

#[cfg(not(unix))]
fn signal_of(_: ExitStatus) -> Option<i32> {
    None
}

/// Fills `record` from the exit status and the report, checking one against
/// the other.
fn classify(record: &mut Record, status: ExitStatus, report_path: &Path, log_path: &Path) {
    record.exit_code = status.code();
    record.signal = signal_of(status);
    let code = match (status.code(), record.signal) {
        (Some(code), _) => code,
        (None, Some(sig)) => return crashed(record, format!("killed by signal {sig}")),
        (None, None) => return crashed(record, "ended without an exit code".into()),
    };
    if !(0..=2).contains(&code) {
        let why = match panic_message(log_path) {
            Some(p) => format!("unexpected exit code {code} (panicked at {p})"),
            None => format!("unexpected exit code {code}"),
        };
        return crashed(record, why);
    }
    let report = match std::fs::read_to_string(report_path) {
        Ok(text) => match serde_json::from_str::<Report>(&text) {
            Ok(r) => r,
            Err(e) => return crashed(record, format!("exit {code}, unreadable report: {e}")),
        },
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // No report: all we know is the exit status (and the last words
            // in the log).
            let last = last_error_line(log_path);
            match code {
                1 => {
                    record.outcome = Outcome::NoPlan;
                    record.error = Some(format!("exit 1 without a report: {last}"));
                }
                2 => {
                    record.outcome = Outcome::BadInput;
                    record.error = Some(format!("exit 2 (bad input): {last}"));
                }
                _ => crashed(record, "exit 0 without a report".into()),
            }
            return;
        }
        Err(e) => return crashed(record, format!("reading the report: {e}")),
    };
    if let Some(why) = mismatch(record, &report) {
        return crashed(record, why);
    }
    let outcome = match (report.solved, report.valid) {
        (true, true) => Outcome::Solved,
        (true, false) => Outcome::Invalid,
        (false, _) => Outcome::NoPlan,
    };
    let expected = match outcome {
        Outcome::Solved => 0,
        _ if code == 2 => 2,
        _ => 1,
    };
    if code != expected {
        return crashed(
            record,
            format!(
                "exit {code} contradicts the report ({})",
                outcome.name().replace('_', " ")
            ),
        );
    }
    record.outcome = if code == 2 {
        Outcome::BadInput
    } else {
        outcome
    };
    record.solved = report.solved;
    record.valid = report.valid;
    record.planning_time_s = Some(report.planning_time_s);
    record.step_times_s = Some(report.step_times_s);
    record.backtracks = Some(report.backtracks);
    record.makespan_s = report.makespan_s;
    record.makespan_steps = report.makespan_steps;
    record.makespan_lower_bound_s = report.makespan_lower_bound_s;
    record.makespan_lower_bound_steps = report.makespan_lower_bound_steps;
    record.error = report.error;
    record.error_step = report.error_step;
    record.steps123_digest = report.steps123_digest;
    record.robots = report.robots;
    record.actions = report.actions;
    record.improvement = report.improvement.iter().map(ReportRound::point).collect();
    record.task_planning_s = report.task_planning_s;
    record.task_plans_tried = report
        .task_planning_s
        .is_some()
        .then_some(report.task_plans.len());
    record.paired = report.paired.map(|p| Paired {
        schedule: p.schedule,
        makespan_steps: p.makespan_steps,
        error: p.error,
    });
    if record.outcome == Outcome::Solved && record.makespan_steps.is_none() {
        crashed(record, "solved, but the report has no makespan".into());
    }
}

/// Why the report cannot be this run's, if it cannot.
fn mismatch(record: &Record, report: &Report) -> Option<String> {
    if report.format != RUN_FORMAT {
        return Some(format!(
            "report format {:?}, expected {RUN_FORMAT:?}",
            report.format
        ));
    }
    let asked = (record.seed, record.variant.name(), record.schedule.name());
    let got = (
        report.seed,
        report.variant.as_str(),
        report.schedule.as_str(),
    );
    (asked != got).then(|| format!("report is for {got:?}, the run was {asked:?}"))
}

/// The planner's last `error:` line in the log, or its last line.
fn last_error_line(log: &Path) -> String {
    let text = std::fs::read_to_string(log).unwrap_or_default();
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    lines
        .iter()
        .rev()
        .find(|l| l.starts_with("error"))
        .or(lines.last())
        .map_or_else(|| "(no output)".to_string(), |l| l.trim().to_string())
}

/// Where and why a Rust planner panicked (`file:line:col: message`), from the
/// log's "thread '…' panicked at" line and the message line after it; the
/// thread id is left out so that the record does not depend on it.
fn panic_message(log: &Path) -> Option<String> {
    let text = std::fs::read_to_string(log).ok()?;
    let mut lines = text.lines();
    let at = lines.find_map(|l| l.split_once("panicked at ").map(|(_, at)| at.trim()))?;
    let at = at.trim_end_matches(':');
    Some(match lines.next() {
        Some(msg) if !msg.trim().is_empty() => format!("{at}: {}", msg.trim()),
        _ => at.to_string(),
    })
}
