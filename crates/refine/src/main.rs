//! `refine`: the command-line tool of the refinement planner.
//!
//! Subcommands:
//! - `inspect PROBLEM.ron`: load a problem file with its robot models, check
//!   it and print a summary. Exit 0 when the problem is valid.
//! - `solve PROBLEM.ron [--seed N] [--time-limit S] [--variant full|merge12|merge123]
//!   [--max-backtracks N] [--schedule async|sync] [--improve SECONDS] [--improve-rounds N]
//!   [--out PLAN.ron] [--json PLAN.json [--json-samples]] [--report RUN.json] [--quiet]`: refine
//!   the task plan (Steps 1–4
//!   with backtracking), validate the plan independently, print a summary.
//!   Exit 0 only when a plan was found and validated; 1 when no plan was found
//!   within the limits, or the plan found failed validation; 130 when Ctrl-C
//!   stopped it (what it did is printed, and recorded with `--report`; a second
//!   Ctrl-C ends the process at once). With `--improve`, rounds of the whole
//!   refinement with new seeds follow the first plan and the shortest is kept
//!   (`refine::improve`); Ctrl-C during them ends them with that plan (exit 0).
//! - `plan-task GOAL.ron [--out TASK.ron]`: plan the task of a problem that gives a `goal:`
//!   (crate `taskplan`): print the reachability table and the best task plan; with `--out`,
//!   write the problem with that plan. Exit 1 when no task plan exists (an object no chain of
//!   robots can carry: the message names it, the region and the robots). `solve` on such a
//!   file plans the task itself, prints each task plan it tries, and refines it
//!   (`refine::goal`).
//! - `convert IN OUT`: a problem file from RON to JSON or back (by the
//!   extensions: `.json` is JSON); the input is checked first.
//! - `validate PROBLEM.ron PLAN`: re-check a saved plan (plan.ron, or anyone's
//!   hcsp-plan/2 JSON) with the independent validator and print every
//!   violation. Exit 0 only when there is none, 1 when there are violations; a
//!   plan made for another problem is bad input.
//! - `schema`: print the JSON Schema of hcsp-plan/2.
//!
//! Progress goes to stderr: one live line on a terminal, otherwise each
//! step's first attempt and a line per 100 backtracks (`refine::progress`);
//! `--quiet` turns it off.
//!
//! Bad input (a problem or plan file that cannot be used) exits 2, with an
//! error naming the file, the item and what is wrong.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

/// Writes to stdout. A reader that closed the pipe (`refine solve … | head -1`) stops
/// nothing: the run goes on and still writes its files and its exit code; `println!` would
/// panic there instead.
fn emit(args: std::fmt::Arguments<'_>) {
    use std::io::Write as _;
    if let Err(e) = std::io::stdout().lock().write_fmt(args)
        && e.kind() != std::io::ErrorKind::BrokenPipe
    {
        eprintln!("error: writing to stdout: {e}");
    }
}

/// `println!` through [`emit`].
macro_rules! outln {
    ($($arg:tt)*) => {
        emit(format_args!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` through [`emit`].
macro_rules! out {
    ($($arg:tt)*) => {
        emit(format_args!($($arg)*))
    };
}

#[derive(Parser, Debug)]
#[command(
    name = "refine",
    version,
    about = "Asynchronous task-plan refinement for multi-robot TAMP",
    after_help = "Exit codes:\n  0  success: the problem is valid (inspect), a plan was found and validated (solve), the plan has no violation (validate)\n  1  no plan within the limits, a plan that failed validation, an output that could not be written (solve); violations (validate)\n  2  bad input: a problem, model or plan file that cannot be used, or a bad option (the error names the file, the item and what is wrong)\n  130  stopped by Ctrl-C (solve): what it did is printed, and recorded with --report; a second Ctrl-C ends the process at once (during --improve's rounds, Ctrl-C ends them instead, with the best plan so far and exit 0)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum ScheduleArg {
    /// Each robot at its own pace; waits only where collisions or ≺ force them.
    Async,
    /// All robots start and end their k-th action together (the baseline).
    Sync,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
enum VariantArg {
    /// The four steps with informed backtracking.
    Full,
    /// Ablation MERGE 1&2: placements and transition configurations sampled together.
    Merge12,
    /// Ablation MERGE 1–3: placements, transition configurations and motion plans sampled together.
    Merge123,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Load a problem file and its robot models, check them, and summarise the problem.
    Inspect {
        /// The problem file (RON; see docs/problem-format.md).
        problem: PathBuf,
    },
    /// Refine the problem's task plan into a validated, timed plan.
    Solve {
        /// The problem file (RON; see docs/problem-format.md).
        problem: PathBuf,
        /// Seed of every random choice: same problem, seed and options, same plan.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Overall planning time limit (seconds).
        #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
        time_limit: f64,
        /// The refinement: full, or an ablation variant of the paper's Section IV.
        #[arg(long, value_enum, ignore_case = true, default_value_t = VariantArg::Full)]
        variant: VariantArg,
        /// Backtracks allowed before giving up (each rejected candidate of a
        /// merged variant is one); the time limit still applies.
        #[arg(long, default_value_t = refine::refinement::SolveOptions::default().max_backtracks)]
        max_backtracks: usize,
        /// Asynchronous (each robot at its own pace) or the synchronous baseline.
        #[arg(long, value_enum, ignore_case = true, default_value_t = ScheduleArg::Async)]
        schedule: ScheduleArg,
        /// Write the plan as RON (readable by `refine validate`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Write the plan as hcsp-plan/2 JSON for other tools (docs/plan-format.md):
        /// trajectories, grasps, placements, orderings; `refine validate` reads it back.
        #[arg(long)]
        json: Option<PathBuf>,
        /// With --json: also write the state of every robot and object every 1/240 s
        /// (megabytes per plan, against tens of kilobytes without), for tools that replay without kinematics of their own.
        #[arg(long, requires = "json")]
        json_samples: bool,
        /// Write the run record (hcsp-run/1 JSON: solved or why not, times per
        /// step, backtracks, makespan, the actions' spans), also when no plan
        /// is found (docs/plan-format.md).
        #[arg(long)]
        report: Option<PathBuf>,
        /// No progress on stderr (errors are still printed).
        #[arg(long, short)]
        quiet: bool,
        /// Anytime improvement: after the first plan, keep refining with new seeds for this
        /// many seconds (within --time-limit) and return the shortest plan. Each round is
        /// deterministic and recorded (its seed reproduces it); how many rounds fit depends on
        /// the machine, unless --improve-rounds bounds them. 0: none.
        #[arg(
            long,
            value_name = "SECONDS",
            default_value_t = 0.0,
            allow_negative_numbers = true
        )]
        improve: f64,
        /// Improvement rounds after the first plan at most (each a whole refinement); alone,
        /// the rest of --time-limit is the budget. With time to spare the plan is the same
        /// on any machine.
        #[arg(long, value_name = "N")]
        improve_rounds: Option<u32>,
        /// Also run the other schedule's Step 4 (sync for async, async for sync) on the plan's
        /// own Steps 1–3 values (placements, transition configurations, roadmaps), validate
        /// its plan and report its makespan: the two schedules compared with nothing else
        /// different. Full variant only, without --improve; it never changes the plan. It runs
        /// after the plan, within a --time-limit of its own (docs/EXPERIMENTS.md).
        #[arg(long)]
        paired: bool,
    },
    /// Plan the task of a problem that gives a goal: print which robot reaches which region and
    /// the best task plan; with --out, write the problem with that task plan (and the goal) in
    /// the problem format, for a user to read, edit and `refine solve`.
    PlanTask {
        /// The problem file, with `goal:` and no `plan:` (docs/problem-format.md).
        problem: PathBuf,
        /// Write the problem with the task plan here (RON, or JSON for `.json`); comments are
        /// not kept.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Convert a problem file between RON and JSON (by the names' extensions: `.json` is
    /// JSON, anything else RON). Comments are not kept; robot model paths are copied as
    /// written (relative to the problem file's folder).
    Convert {
        /// The problem file to read.
        input: PathBuf,
        /// The file to write (refused if it is the input).
        output: PathBuf,
    },
    /// Re-check a plan against its problem and print every violation: ours (plan.ron or
    /// hcsp-plan/2 JSON) or another planner's (hcsp-plan/2 JSON).
    Validate {
        /// The problem file the plan solves.
        problem: PathBuf,
        /// The plan: hcsp-plan/2 JSON if its name ends in .json, else plan.ron (see
        /// docs/plan-format.md).
        plan: PathBuf,
    },
    /// Print the JSON Schema of the hcsp-plan/2 plan format (docs/hcsp-plan-2.schema.json).
    Schema,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Inspect { problem } => match kin::Scenario::load(&problem) {
            Ok(scenario) => {
                outln!("{}", refine::Summary::new(&scenario));
                ExitCode::SUCCESS
            }
            Err(e) => bad_input(&e),
        },
        Command::Solve {
            problem,
            seed,
            time_limit,
            variant,
            max_backtracks,
            schedule,
            out,
            json,
            json_samples,
            report,
            quiet,
            improve,
            improve_rounds,
            paired,
        } => solve(
            &problem,
            seed,
            time_limit,
            Search {
                variant,
                schedule,
                max_backtracks,
                improve,
                improve_rounds,
                paired,
            },
            Outputs {
                plan: out.as_deref(),
                json: json.as_deref(),
                json_samples: if json_samples {
                    refine::export::JsonSamples::Dense
                } else {
                    refine::export::JsonSamples::None
                },
                report: report.as_deref(),
            },
            quiet,
        ),
        Command::Convert { input, output } => convert(&input, &output),
        Command::PlanTask { problem, out } => plan_task(&problem, out.as_deref()),
        Command::Validate { problem, plan } => {
            let scenario = match kin::Scenario::load(&problem) {
                Ok(s) => s,
                Err(e) => return bad_input(&e),
            };
            // A plan for another problem is bad input, not a list of violations.
            let plan = match refine::export::read_plan(&plan, &scenario) {
                Ok(p) => p,
                Err(e) => return bad_input(&e),
            };
            let report = refine::validate::validate(&scenario, &plan);
            if report.is_valid() {
                outln!(
                    "valid: no violation ({})",
                    refine::printable(&scenario.problem().name)
                );
                ExitCode::SUCCESS
            } else {
                outln!("{report}");
                ExitCode::from(1)
            }
        }
        Command::Schema => {
            out!("{}", refine::export::plan_schema());
            ExitCode::SUCCESS
        }
    }
}

/// `refine convert`: the problem read, checked (a file that would not load is not written
/// out), and written in the other format.
fn convert(input: &std::path::Path, output: &std::path::Path) -> ExitCode {
    let inputs = [("the input".to_string(), input)];
    if let Err(message) = refine::outputs::check_outputs(&inputs, &[("the output", Some(output))]) {
        eprintln!("error: {message}");
        return ExitCode::from(2);
    }
    let spec = match hcsp_core::format::read_spec(input) {
        Ok(s) => s,
        Err(e) => return bad_input(&e),
    };
    if let Err(e) = kin::Scenario::load(input) {
        return bad_input(&e);
    }
    let text = if hcsp_core::format::is_json(output) {
        spec.to_json().map_err(|e| e.to_string())
    } else {
        spec.to_ron().map_err(|e| e.to_string())
    };
    let written = text.and_then(|t| {
        refine::export::write_atomic(output, t.as_bytes()).map_err(|e| e.to_string())
    });
    match written {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}: {e}", output.display());
            ExitCode::from(1)
        }
    }
}

/// `refine plan-task`: the best task plan of a goal, printed and optionally written out.
fn plan_task(problem: &std::path::Path, out: Option<&std::path::Path>) -> ExitCode {
    let inputs = [("the problem file".to_string(), problem)];
    if let Err(message) = refine::outputs::check_outputs(&inputs, &[("--out", out)]) {
        eprintln!("error: {message}");
        return ExitCode::from(2);
    }
    let mut scenario = match kin::Scenario::load(problem) {
        Ok(s) => s,
        Err(e) => return bad_input(&e),
    };
    if !scenario.problem().needs_task_plan() {
        eprintln!(
            "error: {}: the file already gives a task plan (`plan:`); plan-task plans a file that gives only a `goal:`",
            problem.display()
        );
        return ExitCode::from(2);
    }
    let started = std::time::Instant::now();
    let (candidate, reach) =
        match refine::goal::plan_task(&scenario, &taskplan::TaskOptions::default()) {
            Ok(found) => found,
            Err(e) => {
                outln!(
                    "{}: no task plan: {e}",
                    refine::printable(&scenario.problem().name)
                );
                return ExitCode::from(1);
            }
        };
    let took = started.elapsed().as_secs_f64();
    if let Err(e) = scenario.set_plan_from_spec(&candidate.plan, problem) {
        eprintln!("error: the task planner produced an invalid task plan: {e}");
        return ExitCode::from(1);
    }
    let p = scenario.problem();
    outln!(
        "{}: task planned in {took:.3} s",
        refine::printable(&p.name)
    );
    outln!("reachability:");
    for line in reach.lines() {
        outln!("  {}", refine::printable(line));
    }
    print_task_plan(p, &[], &candidate);
    let Some(out) = out else {
        return ExitCode::SUCCESS;
    };
    let mut spec = match hcsp_core::format::read_spec(problem) {
        Ok(s) => s,
        Err(e) => return bad_input(&e),
    };
    spec.plan = Some(candidate.plan);
    let text = if hcsp_core::format::is_json(out) {
        spec.to_json().map_err(|e| e.to_string())
    } else {
        spec.to_ron().map_err(|e| e.to_string())
    };
    match text
        .and_then(|t| refine::export::write_atomic(out, t.as_bytes()).map_err(|e| e.to_string()))
    {
        Ok(()) => {
            outln!("written: {}", out.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {}: {e}", out.display());
            ExitCode::from(1)
        }
    }
}

fn bad_input(e: &dyn std::error::Error) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}

/// How `solve` searches (the options beyond the seed and the time limit).
struct Search {
    variant: VariantArg,
    schedule: ScheduleArg,
    max_backtracks: usize,
    /// `--improve` (s).
    improve: f64,
    improve_rounds: Option<u32>,
    /// `--paired-sync`.
    paired: bool,
}

/// Where `solve` writes what it found.
struct Outputs<'a> {
    plan: Option<&'a std::path::Path>,
    json: Option<&'a std::path::Path>,
    json_samples: refine::export::JsonSamples,
    report: Option<&'a std::path::Path>,
}

/// The exit code of a run Ctrl-C stopped (128 + SIGINT, as shells report it).
const STOPPED: u8 = 130;

/// A flag Ctrl-C raises: the run then stops where it checks its time limit and says what it
/// did. A second Ctrl-C ends the process at once. If the handler cannot be installed, Ctrl-C
/// keeps its default (the process ends without a summary), and a warning says so.
fn stop_on_ctrl_c() -> hcsp_core::StopFlag {
    let stop = hcsp_core::StopFlag::new();
    let raise = stop.clone();
    let installed = ctrlc::set_handler(move || {
        if raise.is_raised() {
            std::process::exit(i32::from(STOPPED));
        }
        raise.raise();
    });
    if let Err(e) = installed {
        eprintln!("warning: Ctrl-C will end the run without a summary ({e})");
    }
    stop
}

fn solve(
    problem: &std::path::Path,
    seed: u64,
    time_limit: f64,
    search: Search,
    outputs: Outputs<'_>,
    quiet: bool,
) -> ExitCode {
    let Outputs {
        plan: out,
        json,
        json_samples,
        report: report_path,
    } = outputs;
    use refine::refinement::{SolveOptions, solve};
    let mut scenario = match kin::Scenario::load(problem) {
        Ok(s) => s,
        Err(e) => return bad_input(&e),
    };
    // Before planning: an output that is an input or another output would be
    // lost or half-written after minutes of work.
    let mut inputs: Vec<(String, &std::path::Path)> = vec![("the problem file".into(), problem)];
    for r in &scenario.problem().robots {
        inputs.push((format!("robot {:?}'s model", r.name), r.model.as_path()));
    }
    let named_outputs = [("--out", out), ("--json", json), ("--report", report_path)];
    if let Err(message) = refine::outputs::check_outputs(&inputs, &named_outputs) {
        eprintln!("error: {message}");
        return ExitCode::from(2);
    }
    let time_limit = match std::time::Duration::try_from_secs_f64(time_limit) {
        Ok(d) if !d.is_zero() => d,
        _ => {
            eprintln!(
                "error: --time-limit must be a positive, representable number of seconds, not {time_limit}"
            );
            return ExitCode::from(2);
        }
    };
    let Search {
        variant,
        schedule,
        max_backtracks,
        improve,
        improve_rounds,
        paired,
    } = search;
    if paired && (!matches!(variant, VariantArg::Full) || improve != 0.0) {
        eprintln!(
            "error: --paired runs the other schedule on the full refinement's final Steps 1–3 values: use it with --variant full and without --improve"
        );
        return ExitCode::from(2);
    }
    let improve = match std::time::Duration::try_from_secs_f64(improve) {
        Ok(budget) => refine::ImproveOptions {
            budget,
            max_rounds: improve_rounds,
        },
        Err(_) => {
            eprintln!(
                "error: --improve must be a non-negative, representable number of seconds, not {improve}"
            );
            return ExitCode::from(2);
        }
    };
    let schedule = match schedule {
        ScheduleArg::Async => refine::composite::Schedule::Async,
        ScheduleArg::Sync => refine::composite::Schedule::Sync,
    };
    let variant = match variant {
        VariantArg::Full => refine::refinement::Variant::Full,
        VariantArg::Merge12 => refine::refinement::Variant::Merge12,
        VariantArg::Merge123 => refine::refinement::Variant::Merge123,
    };
    let stop = stop_on_ctrl_c();
    let options = SolveOptions {
        variant,
        seed,
        time_limit,
        max_backtracks,
        stop: Some(stop.clone()),
        improve,
        paired,
        ..SolveOptions::default()
    }
    .with_schedule(schedule);
    let setup = refine::export::RunSetup {
        seed,
        variant: variant.name(),
        schedule: schedule.name(),
    };
    let started = std::time::Instant::now();
    let mut progress =
        refine::progress::Reporter::new(refine::progress::Style::for_stderr(quiet), time_limit);
    // A goal without a task plan: the task planner proposes task plans, each printed before
    // it is refined (refine::goal).
    let (outcome, task_plans) = if scenario.problem().needs_task_plan() {
        let (outcome, run) = refine::goal::solve_goal(
            &mut scenario,
            &options,
            &refine::goal::GoalOptions::default(),
            &mut progress,
            &mut |p, before, c| print_task_plan(p, before, c),
        );
        (outcome, Some(run))
    } else {
        let outcome = solve(&scenario, &options, &mut progress)
            .map_err(|error| refine::goal::GoalError::Refine { error, tried: 1 });
        (outcome, None)
    };
    progress.finish();
    let p = scenario.problem();
    let with_tasks = |record: refine::export::RunReport| match &task_plans {
        Some(run) => record.with_task_plans(run),
        None => record,
    };
    let plan = match outcome {
        Ok(plan) => plan,
        Err(refine::goal::GoalError::Refine { error: e, .. }) => {
            outln!(
                "{}: no plan (seed {seed}, {variant} variant): {e}",
                refine::printable(&p.name)
            );
            // Unless the error already says it (Step 1 out of placements others discarded).
            if let Some(d) = refine::diagnosis::dominant(&e.stats().backtracks)
                && !e.to_string().contains(&d.describe(p))
            {
                outln!("  most failures: {}", d.describe(p));
            }
            print_stats(e.stats());
            if let Some(path) = report_path {
                let record = with_tasks(refine::export::RunReport::failed(
                    p,
                    setup,
                    e.stats(),
                    e.to_string(),
                    e.step_number(),
                ));
                if let Err(e) = record.write(path) {
                    eprintln!("error: {e}");
                }
            }
            if matches!(e.as_ref(), refine::SolveError::Stopped { .. }) {
                return ExitCode::from(STOPPED);
            }
            return ExitCode::from(1);
        }
        // Task planning itself failed: an object no chain of robots can carry.
        Err(e) => {
            outln!("{}: no plan: {e}", refine::printable(&p.name));
            if let Some(path) = report_path {
                let record = with_tasks(refine::export::RunReport::task_failed(
                    p,
                    setup,
                    e.to_string(),
                ));
                if let Err(e) = record.write(path) {
                    eprintln!("error: {e}");
                }
            }
            return ExitCode::from(1);
        }
    };
    if !quiet {
        eprintln!("validating …");
    }
    // The time limit covers this check too, with 10 % to spare for a plan
    // found just before the limit (solve has validated it once already).
    // Ctrl-C during improvement ends it with the best plan so far, which is then validated
    // like any other: the flag already raised must not stop that check too.
    let improvement_stopped = plan
        .stats
        .improvement
        .last()
        .is_some_and(|r| r.outcome == hcsp_core::RoundOutcome::Stopped)
        || (!plan.stats.improvement.is_empty() && stop.is_raised());
    let deadline = hcsp_core::Deadline::at(started + time_limit.mul_f64(1.1));
    let deadline = if improvement_stopped {
        deadline
    } else {
        deadline.with_stop(stop.clone())
    };
    let report = match refine::validate::validate_until(&scenario, &plan, deadline) {
        Ok(report) => report,
        Err(_) => {
            let message = if stop.is_raised() {
                "stopped during validation of the plan".to_string()
            } else {
                format!(
                    "time limit of {} s reached during validation of the plan",
                    time_limit.as_secs_f64()
                )
            };
            outln!(
                "{}: no validated plan (seed {seed}, {variant} variant): {message}",
                refine::printable(&p.name)
            );
            if let Some(path) = report_path {
                let record = with_tasks(refine::export::RunReport::failed(
                    p,
                    setup,
                    &plan.stats,
                    message,
                    4,
                ));
                if let Err(e) = record.write(path) {
                    eprintln!("error: {e}");
                }
            }
            return ExitCode::from(if stop.is_raised() { STOPPED } else { 1 });
        }
    };
    // The plan files first, so that the run record can say whether they were
    // written: it must never claim a run succeeded when its outputs did not.
    let mut write_error: Option<String> = None;
    if let Some(Err(e)) = out.map(|path| refine::export::write_plan_ron(&plan, path)) {
        eprintln!("error: {e}");
        write_error = Some(format!("--out not written: {e}"));
    }
    if write_error.is_none()
        && let Some(Err(e)) =
            json.map(|path| refine::export::write_json(&scenario, &plan, path, json_samples))
    {
        eprintln!("error: {e}");
        write_error = Some(format!("--json not written: {e}"));
    }
    if let Some(path) = report_path {
        let violations = (!report.is_valid()).then(|| report.to_string());
        let written = refine::export::RunReport::solved(p, setup, &plan, violations)
            .map(|record| with_tasks(record.with_output_error(write_error.clone())))
            .and_then(|record| record.write(path));
        if let Err(e) = written {
            eprintln!("error: {e}");
            return ExitCode::from(1);
        }
    }
    if write_error.is_some() {
        return ExitCode::from(1);
    }
    let valid = report.is_valid();
    outln!(
        "{}: {} (seed {seed}, {variant} variant, {} schedule): makespan {:.2} s = {} steps at 240 Hz; planned in {:.3} s",
        refine::printable(&p.name),
        if valid {
            "solved and validated"
        } else {
            "solved, but the plan FAILED validation"
        },
        schedule,
        plan.makespan(),
        plan.makespan_steps(),
        plan.stats.planning_time_s
    );
    if let Some(bound) = plan.stats.makespan_lower_bound_s {
        outln!(
            "  makespan lower bound: {bound:.2} s = {} steps (makespan / bound = {:.3}; straight-line solo durations through the sequences and orderings)",
            hcsp_core::seconds_to_steps(bound),
            plan.makespan() / bound.max(f64::MIN_POSITIVE)
        );
    }
    print_improvement(&plan);
    if let Some(paired) = &plan.stats.paired {
        let name = &paired.schedule;
        match (paired.makespan_s, paired.makespan_steps) {
            (Some(m), Some(steps)) => {
                let (a, s) = if schedule == refine::composite::Schedule::Async {
                    (plan.makespan(), m)
                } else {
                    (m, plan.makespan())
                };
                outln!(
                    "  {name} schedule on the same Steps 1–3 values: makespan {m:.2} s = {steps} steps (async / sync = {:.3}; {:.2} s, not in the planning time)",
                    a / s,
                    paired.time_s
                );
            }
            _ => outln!(
                "  {name} schedule on the same Steps 1–3 values: no plan ({}; {:.2} s)",
                paired.error.as_deref().unwrap_or("no reason given"),
                paired.time_s
            ),
        }
    }
    print_stats(&plan.stats);
    if !plan.added_orderings.is_empty() {
        outln!("orderings added by Step 1:");
        for o in &plan.added_orderings {
            outln!(
                "  {}  ≺  {}",
                refine::printable(&p.describe_action(o.before)),
                refine::printable(&p.describe_action(o.after))
            );
        }
    }
    if !valid {
        outln!("{report}");
        return ExitCode::from(1);
    }
    ExitCode::SUCCESS
}

/// A task plan the task planner proposes, before it is refined: its estimate, each robot's
/// actions and ≺.
/// Prints the task plan `refine::goal::solve_goal` is about to refine, after why the one
/// before it failed and what that taught the task planner.
fn print_task_plan(
    p: &hcsp_core::Problem,
    before: &[refine::goal::TaskPlanRecord],
    c: &taskplan::Candidate,
) {
    if let Some(last) = before.last() {
        let error = last.error.as_deref().unwrap_or("not solved");
        outln!("task plan {} not refined: {error}", before.len());
        match &last.ban {
            Some(ban) => outln!("  planning the task again with {ban}"),
            None => outln!("  trying the next task plan"),
        }
    }
    outln!(
        "task plan {} (estimated makespan {:.1} s):",
        before.len() + 1,
        c.estimate_s
    );
    out!("{}", refine::task_plan_text(p));
}

/// `--improve`'s rounds and where the plan came from (nothing without improvement).
fn print_improvement(plan: &hcsp_core::Plan) {
    let rounds = &plan.stats.improvement;
    let (Some(first), Some(last)) = (rounds.first(), rounds.last()) else {
        return;
    };
    let kept = rounds
        .iter()
        .rev()
        .find(|r| r.outcome == hcsp_core::RoundOutcome::Shorter)
        .unwrap_or(first);
    outln!(
        "  improved over {} after the first plan: {:.2} s → {:.2} s ({:.3} of the first), kept: {}{}",
        refine::counted(rounds.len() - 1, "round", "rounds"),
        first.makespan_s.unwrap_or(f64::NAN),
        plan.makespan(),
        plan.makespan() / first.makespan_s.unwrap_or(f64::NAN),
        if kept.round == 0 {
            "the first plan".to_string()
        } else {
            format!("round {} (refine solve --seed {})", kept.round, kept.seed)
        },
        if last.outcome == hcsp_core::RoundOutcome::Stopped {
            "; stopped by Ctrl-C"
        } else {
            ""
        }
    );
    for r in rounds {
        outln!("    {r}");
    }
}

fn print_stats(stats: &hcsp_core::Stats) {
    for step in hcsp_core::Step::ALL {
        outln!("  step {}: {:8}", step.number(), stats.step(step));
    }
    outln!("  backtracks: {}", stats.backtracks.len());
    for c in refine::diagnosis::counts(&stats.backtracks) {
        outln!(
            "    {} × step {} → step {} ({})",
            c.count,
            c.from.number(),
            c.to.number(),
            c.constraint
        );
    }
}
