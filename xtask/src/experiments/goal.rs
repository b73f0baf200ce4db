//! `cargo xtask goal`: the task planner's task plan against the hand-written one.
//!
//! The same world twice: `fixtures/fig1_goal.ron` states the goal (m1–m4 in the cabinet) and
//! leaves the task plan to `refine solve`'s task planner; `fixtures/fig1.ron` gives the task
//! plan written by hand. Both are solved with `full` and the asynchronous schedule over seeds
//! 1..=S, each run a `refine solve --report` process like the other experiments' runs
//! ([`super::runner`]). The records go to `target/experiments/goal/{hand,planned}/runs.json`
//! (and `.csv`), and one table compares them: solved, makespan, planning time, the task
//! planner's own time and how many task plans each run refined, and the makespans paired by
//! seed.

use super::record::{self, Outcome, Record, Schedule, Variant};
use super::runner::{Planner, RunSpec};
use super::stats::Summary;
use super::{build_planner, display_path, jobs_or_cores, pool, snapshot};
use crate::{target_dir, workspace_root};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of `goal`.
#[derive(clap::Args, Debug, Clone)]
pub(crate) struct GoalArgs {
    /// Run seeds 1..=N.
    #[arg(long, default_value_t = 25)]
    pub(crate) seeds: u64,
    /// Per-run planning time limit (s), task planning included.
    #[arg(long, default_value_t = super::DEFAULT_TIME_LIMIT_S)]
    pub(crate) time_limit: f64,
    /// Runs at a time (default: the number of cores). Results do not depend on it.
    #[arg(long)]
    pub(crate) jobs: Option<usize>,
    /// The problem that gives the goal.
    #[arg(long, default_value = "fixtures/fig1_goal.ron")]
    pub(crate) goal: PathBuf,
    /// The same world with the task plan written by hand.
    #[arg(long, default_value = "fixtures/fig1.ron")]
    pub(crate) hand: PathBuf,
    /// Output directory (default: target/experiments/goal).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
    /// Use this planner binary instead of building target/release/refine.
    #[arg(long)]
    pub(crate) refine: Option<PathBuf>,
    /// Seconds past the time limit before a run is killed and recorded as hung.
    #[arg(long, default_value_t = super::DEFAULT_KILL_MARGIN_S)]
    pub(crate) kill_margin: f64,
}

/// `goal.json`: what was run.
#[derive(Clone, Debug, Serialize)]
struct GoalMeta {
    format: &'static str,
    goal: String,
    hand: String,
    time_limit_s: f64,
    kill_margin_s: f64,
    seeds: Vec<u64>,
}

/// `cargo xtask goal`.
pub(crate) fn run(args: &GoalArgs) -> Result<(), String> {
    super::check_options(args.time_limit, args.kill_margin, args.seeds)?;
    let root = workspace_root();
    let file = |p: &Path| -> Result<PathBuf, String> {
        let p = if p.is_absolute() {
            p.to_path_buf()
        } else {
            root.join(p)
        };
        if !p.is_file() {
            return Err(format!("problem file {} not found", p.display()));
        }
        std::path::absolute(&p).map_err(|e| format!("{}: {e}", p.display()))
    };
    let (goal, hand) = (file(&args.goal)?, file(&args.hand)?);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| target_dir().join("experiments").join("goal"));
    let bin = match &args.refine {
        Some(bin) => bin.clone(),
        None => snapshot(&build_planner()?, &out)?,
    };
    let seeds: Vec<u64> = (1..=args.seeds).collect();
    let meta = GoalMeta {
        format: "hcsp-goal-experiment/1",
        goal: display_path(&goal, &root),
        hand: display_path(&hand, &root),
        time_limit_s: args.time_limit,
        kill_margin_s: args.kill_margin,
        seeds: seeds.clone(),
    };
    let specs: Vec<RunSpec> = seeds
        .iter()
        .map(|&seed| RunSpec {
            variant: Variant::Full,
            schedule: Schedule::Async,
            seed,
            team: None,
        })
        .collect();
    let jobs = jobs_or_cores(args.jobs);
    let mut records = BTreeMap::new();
    for (name, problem) in [("hand", &hand), ("planned", &goal)] {
        let planner = Planner {
            bin: bin.clone(),
            problem: problem.clone(),
            time_limit_s: args.time_limit,
            kill_margin_s: args.kill_margin,
            improve_s: 0.0,
            paired: false,
            work_dir: out.join(name),
        };
        eprintln!(
            "goal: {} runs of {}, {} s limit each, {jobs} at a time → {}",
            specs.len(),
            display_path(problem, &root),
            args.time_limit,
            planner.work_dir.display()
        );
        let mut rs = super::run_specs(&planner, &specs, jobs, pool::ProgressMode::Auto)?;
        record::sort(&mut rs);
        record::write_all(&rs, &planner.work_dir)?;
        records.insert(name, rs);
    }
    let json = serde_json::to_string_pretty(&meta).map_err(|e| format!("goal.json: {e}"))?;
    record::write(&out.join("goal.json"), &(json + "\n"))?;
    let table = table(&meta, &records["hand"], &records["planned"]);
    record::write(&out.join("table.md"), &table)?;
    println!("{table}");
    println!(
        "records: {}/{{hand,planned}}/runs.json, runs.csv",
        out.display()
    );
    Ok(())
}

/// The comparison table (Markdown).
fn table(meta: &GoalMeta, hand: &[Record], planned: &[Record]) -> String {
    let mut s = format!(
        "## From a goal: the planned task plan against the hand-written one\n\n\
         Goal `{}` (task planned by `refine solve`) against `{}` (task plan written by hand), \
         `full`, asynchronous, seeds 1–{}, per-run time limit {} s.\n\n\
         | task plan | solved | makespan (240 Hz steps), mean ± 95% CI | median | min–max | \
         planning time (s), median | slowest | task planning (s), max | task plans refined, max |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
        meta.goal,
        meta.hand,
        meta.seeds.len(),
        meta.time_limit_s
    );
    let solved = |rs: &[Record]| -> Vec<Record> {
        rs.iter()
            .filter(|r| r.outcome == Outcome::Solved)
            .cloned()
            .collect()
    };
    for (name, rs) in [("hand-written", hand), ("planned", planned)] {
        let ok = solved(rs);
        let steps: Vec<f64> = ok
            .iter()
            .filter_map(|r| r.makespan_steps.map(|m| m as f64))
            .collect();
        let plan: Vec<f64> = ok.iter().filter_map(|r| r.planning_time_s).collect();
        let task: Vec<f64> = ok.iter().filter_map(|r| r.task_planning_s).collect();
        let tried = ok.iter().filter_map(|r| r.task_plans_tried).max();
        let m = Summary::of(&steps);
        let p = Summary::of(&plan);
        let _ = writeln!(
            s,
            "| {name} | {}/{} | {} | {} | {} | {} | {} | {} | {} |",
            ok.len(),
            rs.len(),
            m.map_or("—".into(), |m| match m.ci95 {
                Some(ci) => format!("{:.1} ± {ci:.1}", m.mean),
                None => format!("{:.1} (n = 1)", m.mean),
            }),
            m.map_or("—".into(), |m| format!("{:.0}", m.median)),
            m.map_or("—".into(), |m| format!("{:.0}–{:.0}", m.min, m.max)),
            p.map_or("—".into(), |p| format!("{:.2}", p.median)),
            p.map_or("—".into(), |p| format!("{:.2}", p.max)),
            Summary::of(&task).map_or("—".into(), |t| format!("{:.3}", t.max)),
            tried.map_or("—".into(), |t| t.to_string()),
        );
    }
    let by_seed = |rs: &[Record]| -> BTreeMap<u64, f64> {
        solved(rs)
            .iter()
            .filter_map(|r| r.makespan_steps.map(|m| (r.seed, m as f64)))
            .collect()
    };
    let (h, g) = (by_seed(hand), by_seed(planned));
    let pairs: Vec<(f64, f64)> = g
        .iter()
        .filter_map(|(seed, &pm)| h.get(seed).map(|&hm| (pm, hm)))
        .collect();
    let ratios = super::stats::ratios(&pairs);
    let mean = |xs: Vec<f64>| Summary::of(&xs).map(|x| x.mean);
    match (
        Summary::of(&ratios),
        mean(pairs.iter().map(|p| p.0).collect()),
        mean(pairs.iter().map(|p| p.1).collect()),
    ) {
        (Some(r), Some(pm), Some(hm)) => {
            let _ = writeln!(
                s,
                "\nPlanned ÷ hand-written makespan over the {} seeds both solved: per seed {:.3}{} \
                 (below 1: the planned task plan is shorter), ratio of means {:.3}.",
                r.n,
                r.mean,
                r.sd.map_or(String::new(), |sd| format!(" ± {sd:.3} (sd)")),
                pm / hm
            );
        }
        _ => s.push_str("\nNo seed solved by both: no paired ratio.\n"),
    }
    s
}
