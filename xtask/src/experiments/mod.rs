//! `cargo xtask ablation`, `cargo xtask makespan` and `cargo xtask merge`:
//! the paper's Table I on our planner; `cargo xtask scale`: the same runs on
//! generated problems of 2 to 10 robots (`cargo xtask gen`), against team
//! size.
//!
//! Each command builds the planner in release (`$CARGO build --release -p
//! refine`), then runs `target/release/refine solve … --report RUN.json` once
//! per (variant, schedule, seed), each run in its own process with a time
//! limit ([`runner`]), `--jobs` at a time ([`pool`]). Every run gets a
//! [`record::Record`] — solved, no plan, invalid, hung, crashed or bad input;
//! none is dropped — and the records, sorted by (variant, schedule, seed),
//! go to `target/experiments/<name>/runs.json` and `runs.csv`, the table
//! ([`table`]) to `table.md` and stdout, the plots ([`plots`]) beside them.
//! `--shard K/N` runs every N-th seed from K, and `merge DIR…` turns shard
//! outputs into the same files one unsharded run would have written.
//!
//! `goal` ([`goal`]) solves a problem that states a goal and the same world with the task plan
//! written by hand over the same seeds, and compares them.
//!
//! `scale` first writes one problem per team size N with the generator
//! ([`crate::generator`], the same generator seed for every N, so the problem
//! is fixed per N and only the planner's seed varies) into
//! `target/experiments/scale/problems/scaleN.ron`, then runs `full` with the
//! asynchronous schedule (the planner's default) on each, seeds 1..=S.

pub(crate) mod goal;
mod plots;
mod pool;
mod record;
mod runner;
mod stats;
mod table;

use crate::{cargo, generator, target_dir, workspace_root};
use record::{Record, Schedule, Variant};
use runner::{Planner, RunSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Default per-run time limit (s). Both commands on 25 seeds are 125 runs,
/// and a run lasts at most the limit plus the kill margin (15 + 5 s): on 2
/// cores (`--jobs 2`) that bounds the two commands together at
/// 125 × 20 s / 2 ≈ 21 min whatever the planner does — ablation ≤ 12.5 min,
/// makespan ≤ 8.5 min — so they finish well inside 30 minutes. Runs that
/// solve take a fraction of it.
pub(crate) const DEFAULT_TIME_LIMIT_S: f64 = 15.0;

/// Default grace past the time limit before a run is killed as hung (s):
/// loading, validation and writing the report after the planner's own limit
/// stops the search take about a second on Fig. 1; a planner still running
/// 5 s past its limit is not honouring it.
pub(crate) const DEFAULT_KILL_MARGIN_S: f64 = 5.0;

const META_FORMAT: &str = "hcsp-experiment/1";

/// Default per-run time limit of `scale` (s): ten robots are a far bigger
/// problem than Fig. 1's three.
pub(crate) const SCALE_TIME_LIMIT_S: f64 = 120.0;

/// Default kill margin of `scale` (s): validating a ten-robot plan and
/// writing its report take about 4 s after the search (measured on
/// scale10, sync: 74.7 s wall for 70.7 s of planning), too close to the
/// 5 s of the Fig. 1 experiments. The default sweep (5 team sizes × 10
/// seeds) is bounded by 50 × 135 s / 2 ≈ 56 min on 2 cores whatever the
/// planner does.
pub(crate) const SCALE_KILL_MARGIN_S: f64 = 15.0;

/// Options shared by `ablation` and `makespan`.
#[derive(clap::Args, Debug, Clone)]
pub(crate) struct RunArgs {
    /// Run seeds 1..=N.
    #[arg(long, default_value_t = 25)]
    seeds: u64,
    /// Per-run planning time limit (s), passed to `refine solve --time-limit`.
    /// With the 5 s kill margin, the default bounds both commands together on
    /// 25 seeds at 125 × 20 s / 2 ≈ 21 min on 2 cores even if every run used
    /// all of it.
    #[arg(long, default_value_t = DEFAULT_TIME_LIMIT_S)]
    time_limit: f64,
    /// Runs at a time (default: the number of cores). Results do not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
    /// The problem (default: fixtures/fig1.ron, the paper's Fig. 1 task).
    #[arg(long)]
    problem: Option<PathBuf>,
    /// Run only seeds K, K+N, K+2N, … (1 ≤ K ≤ N), e.g. `--shard $SLURM_ARRAY_TASK_ID/8`;
    /// combine the shards' directories with `cargo xtask merge`.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(u64, u64)>,
    /// Output directory (default: `target/experiments/<name>[-shard-K-of-N]`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Use this planner binary instead of building target/release/refine.
    #[arg(long)]
    refine: Option<PathBuf>,
    /// Seconds past the time limit before a run is killed and recorded as hung.
    #[arg(long, default_value_t = DEFAULT_KILL_MARGIN_S)]
    kill_margin: f64,
    /// Anytime improvement for every run, the same budget for both schedules: `refine solve
    /// --improve S` (seconds after each run's first plan, within the time limit). 0: none.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    improve: f64,
}

/// Options of `scale`.
#[derive(clap::Args, Debug, Clone)]
pub(crate) struct ScaleArgs {
    /// Team sizes: numbers and inclusive ranges, comma-separated, e.g.
    /// `2,4,6`, `2..10` (2 to 10) or `2-4,8`.
    #[arg(long, default_value = "2,4,6,8,10", value_parser = parse_teams)]
    robots: Teams,
    /// Run planner seeds 1..=N on each team size.
    #[arg(long, default_value_t = 10)]
    seeds: u64,
    /// Per-run planning time limit (s), passed to `refine solve --time-limit`.
    #[arg(long, default_value_t = SCALE_TIME_LIMIT_S)]
    time_limit: f64,
    /// Runs at a time (default: the number of cores). Results do not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
    /// Seed of the problem generator (`cargo xtask gen --seed`), the same for every team size.
    #[arg(long, default_value_t = 1)]
    gen_seed: u64,
    /// Run only seeds K, K+N, K+2N, … (1 ≤ K ≤ N); combine with `cargo xtask merge`.
    #[arg(long, value_parser = parse_shard)]
    shard: Option<(u64, u64)>,
    /// Output directory (default: target/experiments/scale[-shard-K-of-N]).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Use this planner binary instead of building target/release/refine.
    #[arg(long)]
    refine: Option<PathBuf>,
    /// Seconds past the time limit before a run is killed and recorded as hung.
    #[arg(long, default_value_t = SCALE_KILL_MARGIN_S)]
    kill_margin: f64,
}

/// The team sizes of `scale --robots`, ascending, without repeats.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Teams(Vec<u32>);

/// `2,4,6`, `2..10`, `2..=10`, `2-4,8`: ranges are inclusive ("2 to 10").
fn parse_teams(s: &str) -> Result<Teams, String> {
    let number = |t: &str| -> Result<u32, String> {
        t.trim()
            .parse::<u32>()
            .map_err(|_| format!("--robots {s:?}: {t:?} is not a number of robots"))
    };
    let mut teams = Vec::new();
    for item in s.split(',').filter(|t| !t.trim().is_empty()) {
        let range = item
            .split_once("..=")
            .or_else(|| item.split_once(".."))
            .or_else(|| item.split_once('-'));
        match range {
            Some((a, b)) => {
                let (a, b) = (number(a)?, number(b)?);
                if a > b {
                    return Err(format!("--robots {s:?}: the range {item:?} is empty"));
                }
                teams.extend(a..=b);
            }
            None => teams.push(number(item)?),
        }
    }
    teams.sort_unstable();
    teams.dedup();
    match (teams.first(), teams.last()) {
        (Some(&lo), Some(&hi)) if lo >= 1 && hi as usize <= generator::MAX_ROBOTS => {
            Ok(Teams(teams))
        }
        (Some(_), Some(_)) => Err(format!(
            "--robots {s:?}: team sizes must lie in 1..={}",
            generator::MAX_ROBOTS
        )),
        _ => Err(format!("--robots {s:?}: no team size given")),
    }
}

/// Options of `merge`.
#[derive(clap::Args, Debug)]
pub(crate) struct MergeArgs {
    /// Output directories of shards of one experiment (each with experiment.json and runs.json).
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where the merged files go (default: `target/experiments/<name>`).
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Which experiment.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub(crate) enum Kind {
    /// Planning time of full, merge12 and merge123 (async).
    Ablation,
    /// Makespan of full, async against sync.
    Makespan,
    /// Planning time, success and makespan of full (async) against team size.
    Scale,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Ablation => "ablation",
            Kind::Makespan => "makespan",
            Kind::Scale => "scale",
        }
    }

    /// The runs of one seed, in the order they are started; `teams` are the
    /// team sizes of `scale` (the others ignore them).
    fn runs(self, seed: u64, teams: &[u32]) -> Vec<RunSpec> {
        match self {
            Kind::Ablation => Variant::ALL
                .iter()
                .map(|&variant| RunSpec {
                    variant,
                    schedule: Schedule::Async,
                    seed,
                    team: None,
                })
                .collect(),
            Kind::Makespan => [Schedule::Async, Schedule::Sync]
                .iter()
                .map(|&schedule| RunSpec {
                    variant: Variant::Full,
                    schedule,
                    seed,
                    team: None,
                })
                .collect(),
            Kind::Scale => teams
                .iter()
                .map(|&n| RunSpec {
                    variant: Variant::Full,
                    schedule: Schedule::Async,
                    seed,
                    team: Some(n),
                })
                .collect(),
        }
    }
}

/// `experiment.json`: what was run, so that `merge` can check its shards
/// belong together and the table can say what it shows.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Meta {
    format: String,
    experiment: Kind,
    /// The problem file, relative to the workspace root when inside it.
    problem: String,
    time_limit_s: f64,
    kill_margin_s: f64,
    /// The seeds this directory's runs cover.
    seeds: Vec<u64>,
    /// `K/N` for a shard, `None` for a whole (or merged) run.
    shard: Option<String>,
    /// `--improve` of every run (s); absent (0) without improvement.
    #[serde(default, skip_serializing_if = "is_zero")]
    improve_s: f64,
    /// The scale experiment's generated problems, one per team size,
    /// ascending (empty for the other experiments).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    problems: Vec<Generated>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// One generated problem of the scale experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Generated {
    robots: u32,
    objects: usize,
    /// Abstract actions of all robots.
    actions: usize,
    /// ≺ orderings (handovers).
    orderings: usize,
    /// The file, relative to the workspace root when inside it.
    file: String,
    /// The command that writes it.
    command: String,
}

fn parse_shard(s: &str) -> Result<(u64, u64), String> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| format!("--shard {s:?}: expected K/N, e.g. 2/8"))?;
    let k: u64 = k
        .trim()
        .parse()
        .map_err(|_| format!("--shard {s:?}: K is not a number"))?;
    let n: u64 = n
        .trim()
        .parse()
        .map_err(|_| format!("--shard {s:?}: N is not a number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(format!("--shard {s:?}: need 1 ≤ K ≤ N"));
    }
    Ok((k, n))
}

/// The seeds of 1..=n that shard (k, n_shards) runs.
fn shard_seeds(n: u64, shard: Option<(u64, u64)>) -> Vec<u64> {
    match shard {
        None => (1..=n).collect(),
        Some((k, m)) => (k..=n).step_by(m as usize).collect(),
    }
}

/// The checks every experiment makes of its limits and seeds.
fn check_options(time_limit: f64, kill_margin: f64, seeds: u64) -> Result<(), String> {
    if !(time_limit.is_finite() && time_limit > 0.0) {
        return Err(format!(
            "--time-limit must be a positive number of seconds, not {time_limit}"
        ));
    }
    if !(kill_margin.is_finite() && kill_margin >= 0.0) {
        return Err(format!(
            "--kill-margin must be a non-negative number of seconds, not {kill_margin}"
        ));
    }
    if seeds == 0 {
        return Err("--seeds must be at least 1".into());
    }
    Ok(())
}

/// `--out`, else `target/experiments/<name>[-shard-K-of-N]`.
fn out_dir(kind: Kind, shard: Option<(u64, u64)>, out: Option<&PathBuf>) -> PathBuf {
    out.cloned().unwrap_or_else(|| {
        let name = match shard {
            None => kind.name().to_string(),
            Some((k, n)) => format!("{}-shard-{k}-of-{n}", kind.name()),
        };
        target_dir().join("experiments").join(name)
    })
}

/// `--jobs`, else the number of cores.
fn jobs_or_cores(jobs: Option<usize>) -> usize {
    jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(usize::from)
            .unwrap_or(1)
    })
}

/// `cargo xtask ablation` / `makespan`.
pub(crate) fn run(kind: Kind, args: &RunArgs) -> Result<(), String> {
    check_options(args.time_limit, args.kill_margin, args.seeds)?;
    if !(args.improve.is_finite() && (0.0..args.time_limit).contains(&args.improve)) {
        return Err(format!(
            "--improve must be a number of seconds from 0 to below --time-limit ({}), not {}",
            args.time_limit, args.improve
        ));
    }
    let root = workspace_root();
    let problem = args
        .problem
        .clone()
        .unwrap_or_else(|| root.join("fixtures/fig1.ron"));
    if !problem.is_file() {
        return Err(format!("problem file {} not found", problem.display()));
    }
    let problem =
        std::path::absolute(&problem).map_err(|e| format!("{}: {e}", problem.display()))?;
    let out = out_dir(kind, args.shard, args.out.as_ref());
    let bin = match &args.refine {
        Some(bin) => bin.clone(),
        None => snapshot(&build_planner()?, &out)?,
    };
    let seeds = shard_seeds(args.seeds, args.shard);
    let meta = Meta {
        format: META_FORMAT.into(),
        experiment: kind,
        problem: display_path(&problem, &root),
        time_limit_s: args.time_limit,
        kill_margin_s: args.kill_margin,
        seeds: seeds.clone(),
        shard: args.shard.map(|(k, n)| format!("{k}/{n}")),
        problems: vec![],
        improve_s: args.improve,
    };
    let jobs = jobs_or_cores(args.jobs);
    let planner = Planner {
        bin,
        problem,
        time_limit_s: args.time_limit,
        kill_margin_s: args.kill_margin,
        improve_s: args.improve,
        // The makespan table's truly paired rows (with --improve the kept plans come from
        // different rounds, and the refiner refuses --paired).
        paired: kind == Kind::Makespan && args.improve == 0.0,
        work_dir: out.clone(),
    };
    let specs: Vec<RunSpec> = seeds.iter().flat_map(|&s| kind.runs(s, &[])).collect();
    eprintln!(
        "{}: {} runs ({} seeds) of {}, {} s limit each, {jobs} at a time → {}",
        kind.name(),
        specs.len(),
        seeds.len(),
        meta.problem,
        args.time_limit,
        out.display()
    );
    let records = run_specs(&planner, &specs, jobs, pool::ProgressMode::Auto)?;
    write_outputs(&meta, &records, &out)
}

/// `cargo xtask scale`.
pub(crate) fn scale(args: &ScaleArgs) -> Result<(), String> {
    check_options(args.time_limit, args.kill_margin, args.seeds)?;
    let kind = Kind::Scale;
    let root = workspace_root();
    let out = out_dir(kind, args.shard, args.out.as_ref());
    let problems_dir = out.join("problems");
    let teams = &args.robots.0;
    let mut problems = Vec::with_capacity(teams.len());
    let mut files = BTreeMap::new();
    for &n in teams {
        let spec = generator::Spec::new(n as usize, None, args.gen_seed)?;
        let file = problems_dir.join(format!("scale{n}.ron"));
        let summary = generator::write(&spec, &file)?;
        let file = std::path::absolute(&file).map_err(|e| format!("{}: {e}", file.display()))?;
        let shown = display_path(&file, &root);
        problems.push(Generated {
            robots: n,
            objects: summary.objects,
            actions: summary.actions,
            orderings: summary.orderings,
            command: spec.command(&shown),
            file: shown,
        });
        files.insert(n, file);
    }
    let bin = match &args.refine {
        Some(bin) => bin.clone(),
        None => snapshot(&build_planner()?, &out)?,
    };
    let seeds = shard_seeds(args.seeds, args.shard);
    let meta = Meta {
        format: META_FORMAT.into(),
        experiment: kind,
        problem: format!("{}/scale{{N}}.ron", display_path(&problems_dir, &root)),
        time_limit_s: args.time_limit,
        kill_margin_s: args.kill_margin,
        seeds: seeds.clone(),
        shard: args.shard.map(|(k, n)| format!("{k}/{n}")),
        problems,
        improve_s: 0.0,
    };
    let jobs = jobs_or_cores(args.jobs);
    let planners: BTreeMap<u32, Planner> = files
        .into_iter()
        .map(|(n, problem)| {
            let planner = Planner {
                bin: bin.clone(),
                problem,
                time_limit_s: args.time_limit,
                kill_margin_s: args.kill_margin,
                improve_s: 0.0,
                paired: false,
                work_dir: out.clone(),
            };
            (n, planner)
        })
        .collect();
    // Biggest teams first: their runs are the longest, and a long run
    // started last would leave the other workers idle at the end.
    let mut specs: Vec<RunSpec> = seeds.iter().flat_map(|&s| kind.runs(s, teams)).collect();
    specs.sort_by_key(|s| (std::cmp::Reverse(s.team), s.seed));
    eprintln!(
        "scale: {} runs ({} team sizes × {} seeds), {} s limit each, {jobs} at a time → {}",
        specs.len(),
        teams.len(),
        seeds.len(),
        args.time_limit,
        out.display()
    );
    std::fs::create_dir_all(&out).map_err(|e| format!("creating {}: {e}", out.display()))?;
    let records = pool::run_each(&specs, jobs, pool::ProgressMode::Auto, |spec| {
        match spec.team.and_then(|n| planners.get(&n)) {
            Some(planner) => planner.run(spec),
            None => unreachable!("every scale run's team size has a problem"),
        }
    });
    write_outputs(&meta, &records, &out)
}

/// Runs the specs into `planner.work_dir` (created if needed).
fn run_specs(
    planner: &Planner,
    specs: &[RunSpec],
    jobs: usize,
    mode: pool::ProgressMode,
) -> Result<Vec<Record>, String> {
    std::fs::create_dir_all(&planner.work_dir)
        .map_err(|e| format!("creating {}: {e}", planner.work_dir.display()))?;
    Ok(pool::run_all(planner, specs, jobs, mode))
}

/// `cargo xtask merge DIR…`.
pub(crate) fn merge(args: &MergeArgs) -> Result<(), String> {
    let mut merged: Option<Meta> = None;
    let mut records: Vec<Record> = Vec::new();
    for dir in &args.dirs {
        let meta_path = dir.join("experiment.json");
        let text = std::fs::read_to_string(&meta_path)
            .map_err(|e| format!("reading {}: {e}", meta_path.display()))?;
        let meta: Meta = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not an experiment.json: {e}", meta_path.display()))?;
        if meta.format != META_FORMAT {
            return Err(format!(
                "{}: format {:?}, expected {META_FORMAT:?}",
                meta_path.display(),
                meta.format
            ));
        }
        records.extend(record::read_json(&dir.join("runs.json"))?);
        merged = Some(match merged {
            None => meta,
            Some(mut m) => {
                let same = m.experiment == meta.experiment
                    && m.problem == meta.problem
                    && m.time_limit_s == meta.time_limit_s
                    && m.improve_s == meta.improve_s
                    && m.problems == meta.problems;
                if !same {
                    return Err(format!(
                        "{} is not from the same experiment as the directories before it \
                         ({} on {} with {} s and --improve {}, not {} on {} with {} s and \
                         --improve {})",
                        dir.display(),
                        meta.experiment.name(),
                        meta.problem,
                        meta.time_limit_s,
                        meta.improve_s,
                        m.experiment.name(),
                        m.problem,
                        m.time_limit_s,
                        m.improve_s
                    ));
                }
                m.seeds.extend(meta.seeds);
                m
            }
        });
    }
    let Some(mut meta) = merged else {
        return Err("merge: no directories given".into());
    };
    meta.seeds.sort_unstable();
    let n = meta.seeds.len();
    meta.seeds.dedup();
    if meta.seeds.len() != n {
        return Err("merge: two directories cover the same seed".into());
    }
    meta.shard = None;
    record::sort(&mut records);
    if let Some(w) = records.windows(2).find(|w| w[0].key() == w[1].key()) {
        let team = w[0]
            .team_size
            .map_or(String::new(), |n| format!("{n} robots "));
        return Err(format!(
            "merge: run {team}{} {} seed {} appears twice",
            w[0].variant.name(),
            w[0].schedule.name(),
            w[0].seed
        ));
    }
    let out = args.out.clone().unwrap_or_else(|| {
        target_dir()
            .join("experiments")
            .join(meta.experiment.name())
    });
    write_outputs(&meta, &records, &out)
}

/// experiment.json, runs.json, runs.csv, table.md, the plots; the table on stdout.
fn write_outputs(meta: &Meta, records: &[Record], out: &Path) -> Result<(), String> {
    std::fs::create_dir_all(out).map_err(|e| format!("creating {}: {e}", out.display()))?;
    let json = serde_json::to_string_pretty(meta).map_err(|e| format!("experiment.json: {e}"))?;
    record::write(&out.join("experiment.json"), &(json + "\n"))?;
    record::write_all(records, out)?;
    let table = match meta.experiment {
        Kind::Ablation => table::ablation(meta, records),
        Kind::Makespan => table::makespan(meta, records),
        Kind::Scale => table::scale(meta, records),
    };
    record::write(&out.join("table.md"), &table)?;
    let svgs = match meta.experiment {
        Kind::Ablation => plots::ablation(meta, records, out)?,
        Kind::Makespan => plots::makespan(meta, records, out)?,
        Kind::Scale => plots::scale(meta, records, out)?,
    };
    println!("{table}");
    println!("records: {}/runs.json, runs.csv", out.display());
    for svg in svgs {
        println!("plot: {}", svg.display());
    }
    Ok(())
}

/// `$CARGO build --release -p refine`; the binary's path.
fn build_planner() -> Result<PathBuf, String> {
    let root = workspace_root();
    eprintln!("building the planner: cargo build --release -p refine");
    let status = std::process::Command::new(cargo())
        .args(["build", "--release", "-p", "refine"])
        .current_dir(&root)
        .status()
        .map_err(|e| format!("running cargo: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build --release -p refine failed ({status})"));
    }
    let bin = target_dir()
        .join("release")
        .join(format!("refine{}", std::env::consts::EXE_SUFFIX));
    if bin.is_file() {
        Ok(bin)
    } else {
        Err(format!("{} not found after the build", bin.display()))
    }
}

/// Copies the planner just built into the output directory and returns the
/// copy: the target directory is shared (other builds, other people), and a
/// rebuild of target/release/refine halfway through an experiment must not
/// change the planner its later runs use.
fn snapshot(bin: &Path, out: &Path) -> Result<PathBuf, String> {
    let dir = out.join("planner");
    std::fs::create_dir_all(&dir).map_err(|e| format!("creating {}: {e}", dir.display()))?;
    let copy = dir.join(bin.file_name().unwrap_or(bin.as_os_str()));
    std::fs::copy(bin, &copy)
        .map_err(|e| format!("copying {} to {}: {e}", bin.display(), copy.display()))?;
    Ok(copy)
}

fn display_path(p: &Path, root: &Path) -> String {
    p.strip_prefix(root).unwrap_or(p).display().to_string()
}

#[cfg(test)]
mod tests;
