//! `cargo xtask pybullet`: the PyBullet cross-check of Fig. 1 plans.
//!
//! Steps: a venv under `target/pybullet-venv` with `tools/pybullet/requirements.txt`
//! (pip runs only when the requirements changed), `refine` built in release
//! through `$CARGO`, then for each seed 1..=N: `refine solve fixtures/fig1.ron
//! --seed S --json target/pybullet/fig1-seedS.json` and
//! `tools/pybullet/replay.py --check` on the plan. One verdict line per seed:
//! *passed*, *FAILED* (PyBullet found violations; its report is kept beside
//! the plan), or *not planned* (the planner found no plan, which is not a
//! verdict on the check). Exits non-zero if any check failed or could not
//! run, or if no seed was planned at all (nothing would have been checked).

use crate::{cargo, target_dir, venv, workspace_root};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// Options of `cargo xtask pybullet`.
#[derive(clap::Args, Debug)]
pub(crate) struct Args {
    /// Check the plans of seeds 1..=N.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(1..))]
    seeds: u64,
    /// Problem to solve (relative to the workspace root).
    #[arg(long, default_value = "fixtures/fig1.ron")]
    problem: PathBuf,
    /// `refine solve --time-limit` per seed (s); refine's own default if absent.
    #[arg(long)]
    time_limit: Option<f64>,
    /// Python used to create the venv.
    #[arg(long, default_value = "python3")]
    python: String,
}

/// What became of one seed.
#[derive(Debug)]
enum Verdict {
    Passed,
    /// The check found violations (exit 1) or could not run (any other exit).
    Failed,
    /// The planner found no plan; the check had nothing to look at.
    NotPlanned,
}

pub(crate) fn run(args: &Args) -> Result<(), String> {
    let root = workspace_root();
    let target = target_dir();
    let out_dir = target.join("pybullet");
    fs::create_dir_all(&out_dir).map_err(|e| format!("creating {}: {e}", out_dir.display()))?;
    let python = venv::ensure(
        &target.join("pybullet-venv"),
        &args.python,
        &root.join("tools/pybullet/requirements.txt"),
    )?;
    eprintln!("xtask: cargo build --release -p refine");
    venv::status(
        Command::new(cargo())
            .args(["build", "--release", "-p", "refine"])
            .current_dir(&root),
        "cargo build --release -p refine",
    )?;
    let refine = target.join("release").join("refine");
    let problem = root.join(&args.problem);
    let stem = args
        .problem
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plan".into());

    let mut verdicts = Vec::new();
    for seed in 1..=args.seeds {
        let v = one_seed(
            args, &root, &refine, &python, &problem, &out_dir, &stem, seed,
        )?;
        verdicts.push(v);
    }
    let passed = count(&verdicts, |v| matches!(v, Verdict::Passed));
    let failed = count(&verdicts, |v| matches!(v, Verdict::Failed));
    let not_planned = count(&verdicts, |v| matches!(v, Verdict::NotPlanned));
    println!("pybullet: {passed} passed, {failed} failed, {not_planned} skipped");
    if not_planned > 0 {
        println!("(skipped = not planned: the planner found no plan for those seeds)");
    }
    if failed > 0 {
        Err(format!(
            "{failed} plan(s) failed PyBullet's check; reports in {}",
            out_dir.display()
        ))
    } else if passed == 0 {
        Err("no seed was planned, so nothing was checked".into())
    } else {
        Ok(())
    }
}

fn count(verdicts: &[Verdict], f: impl Fn(&Verdict) -> bool) -> usize {
    verdicts.iter().filter(|v| f(v)).count()
}

/// Solves one seed and checks its plan; prints the seed's verdict line.
#[allow(clippy::too_many_arguments)]
fn one_seed(
    args: &Args,
    root: &Path,
    refine: &Path,
    python: &Path,
    problem: &Path,
    out_dir: &Path,
    stem: &str,
    seed: u64,
) -> Result<Verdict, String> {
    let json = out_dir.join(format!("{stem}-seed{seed}.json"));
    let solve_log = out_dir.join(format!("{stem}-seed{seed}.solve.log"));
    let check_log = out_dir.join(format!("{stem}-seed{seed}.check.txt"));
    // A plan left by an earlier run must never be checked as this run's.
    for stale in [&json, &check_log] {
        if stale.exists() {
            fs::remove_file(stale).map_err(|e| format!("removing {}: {e}", stale.display()))?;
        }
    }

    let mut solve = Command::new(refine);
    solve
        .arg("solve")
        .arg(problem)
        .args(["--seed", &seed.to_string(), "--json"])
        .arg(&json)
        // The check replays our own 240 Hz samples and compares the held objects' poses in
        // them with PyBullet's forward kinematics times the grasp.
        .arg("--json-samples")
        .current_dir(root);
    if let Some(limit) = args.time_limit {
        solve.args(["--time-limit", &limit.to_string()]);
    }
    eprintln!("xtask: seed {seed}: refine solve");
    let started = Instant::now();
    let out = solve
        .output()
        .map_err(|e| format!("running {}: {e}", refine.display()))?;
    let plan_s = started.elapsed().as_secs_f64();
    let mut log = out.stdout.clone();
    log.extend_from_slice(&out.stderr);
    fs::write(&solve_log, &log).map_err(|e| format!("writing {}: {e}", solve_log.display()))?;
    let makespan = String::from_utf8_lossy(&log)
        .lines()
        // The summary line ("… solved and validated …: makespan …"), not a task plan's
        // "estimated makespan" printed before it for a goal.
        .filter(|l| l.contains(" solved"))
        .find_map(|l| {
            let i = l.find("makespan ")?;
            Some(l[i..].split(';').next().unwrap_or("").to_string())
        })
        .unwrap_or_default();

    let verdict = match out.status.code() {
        Some(0) if json.exists() => {
            eprintln!("xtask: seed {seed}: replay.py --check");
            let started = Instant::now();
            let check = Command::new(python)
                .arg(root.join("tools/pybullet/replay.py"))
                .arg(&json)
                .args(["--check", "--quiet"])
                .current_dir(root)
                .output()
                .map_err(|e| format!("running replay.py: {e}"))?;
            let check_s = started.elapsed().as_secs_f64();
            let mut report = check.stdout.clone();
            report.extend_from_slice(&check.stderr);
            fs::write(&check_log, &report)
                .map_err(|e| format!("writing {}: {e}", check_log.display()))?;
            let report = String::from_utf8_lossy(&report);
            let last = report
                .lines()
                .rev()
                .find(|l| l.starts_with("check:"))
                .unwrap_or("")
                .to_string();
            match check.status.code() {
                Some(0) => {
                    println!(
                        "seed {seed}: passed — planned in {plan_s:.1} s ({makespan}); PyBullet {} (replay.py {check_s:.1} s in all)",
                        last.trim_start_matches("check: ")
                    );
                    Verdict::Passed
                }
                code => {
                    let why = if code == Some(1) {
                        last.trim_start_matches("check: ").to_string()
                    } else {
                        format!("replay.py could not check the plan ({})", check.status)
                    };
                    println!(
                        "seed {seed}: FAILED — PyBullet: {why}; report {}",
                        check_log.display()
                    );
                    Verdict::Failed
                }
            }
        }
        Some(1) => {
            println!(
                "seed {seed}: not planned — refine found no plan in {plan_s:.1} s (log {})",
                solve_log.display()
            );
            Verdict::NotPlanned
        }
        _ => {
            let why = format!("refine solve failed ({})", out.status);
            println!("seed {seed}: FAILED — {why}; log {}", solve_log.display());
            Verdict::Failed
        }
    };
    Ok(verdict)
}
