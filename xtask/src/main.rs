//! Project automation, run as `cargo xtask <command>` (the alias lives in
//! `.cargo/config.toml`), in the style of rust-analyzer's xtask: one module per
//! command, plain `std::process::Command`s, every cargo call through `$CARGO`.
//!
//! Commands:
//! - `peers`: peer benchmarks for kinematics and collision. Installs PyBullet and
//!   ikpy into a venv under `target/peers-venv`, runs
//!   `bench/peers/kin_collision_peers.py`, runs kin's criterion benches, and
//!   prints our figure, the peer's and their ratio from the same run (also
//!   written to `target/peers/report.md`).
//! - `pybullet`: the PyBullet cross-check. Installs `tools/pybullet/requirements.txt`
//!   into a venv under `target/pybullet-venv`, solves Fig. 1 for seeds 1..=N
//!   and runs `tools/pybullet/replay.py --check` on each plan (one verdict
//!   line per seed; plans and reports under `target/pybullet/`).
//! - `ablation`, `makespan`, `merge`: the paper's Table I on our planner
//!   (planning time per variant; makespan async against sync), run in
//!   parallel processes over seeds, recorded under `target/experiments/`
//!   (see `docs/EXPERIMENTS.md`).
//! - `gen`: writes a generated *scale* problem (N robots crossing one room
//!   with their boxes, a few handovers on shelves) in the problem format;
//!   `fixtures/scale6.ron` and `fixtures/scale10.ron` are two of them.
//! - `scale`: the scale experiment — `gen` problems for 2 to 10 robots, each
//!   solved over seeds like `ablation`'s runs, planning time, success rate,
//!   makespan and makespan ÷ lower bound against team size.
//!
//! - `goal`: a problem that states a goal (`fixtures/fig1_goal.ron`, its task planned by
//!   `refine solve`) against the same world with the hand-written task plan
//!   (`fixtures/fig1.ron`) over seeds: makespan, planning time, task planning time.
//!
//! Under `cargo test`, only the experiments' own tests run anything: the
//! statistics, the generator (its files load, and the committed
//! `fixtures/scale*.ron` are what it writes), and the runner on the small
//! `single` fixture and on one- and two-robot generated problems (a few
//! seconds each).

mod experiments;
// `gen` is a reserved word in edition 2024: the module is `generator`, its file gen.rs
// after the command.
#[path = "gen.rs"]
mod generator;
mod peers;
mod pybullet;
mod venv;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "xtask",
    about = "Project automation: experiments and peer benchmarks"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Kinematics and collision against PyBullet and ikpy, same machine, same run.
    Peers(peers::Args),
    /// Solve Fig. 1 for a few seeds and cross-check each plan in PyBullet.
    Pybullet(pybullet::Args),
    /// Planning time of the variants full, merge12 and merge123 over seeds (Table I, left).
    Ablation(experiments::RunArgs),
    /// Makespan of full, asynchronous against synchronous, paired by seed (Table I, right).
    Makespan(experiments::RunArgs),
    /// Combine the output directories of `--shard` runs into one table.
    Merge(experiments::MergeArgs),
    /// Write a generated scale problem: N robots carrying boxes across one room.
    Gen(generator::Args),
    /// Planning time, success rate and makespan against team size, on generated problems.
    Scale(experiments::ScaleArgs),
    /// The task planner's task plan against the hand-written one: fig1_goal.ron against fig1.ron.
    Goal(experiments::goal::GoalArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Peers(args) => peers::run(&args),
        Command::Pybullet(args) => pybullet::run(&args),
        Command::Ablation(args) => experiments::run(experiments::Kind::Ablation, &args),
        Command::Makespan(args) => experiments::run(experiments::Kind::Makespan, &args),
        Command::Merge(args) => experiments::merge(&args),
        Command::Gen(args) => generator::run(&args),
        Command::Scale(args) => experiments::scale(&args),
        Command::Goal(args) => experiments::goal::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root: xtask's manifest lives one level below it.
fn workspace_root() -> PathBuf {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    manifest.parent().map(PathBuf::from).unwrap_or(manifest)
}

/// Cargo's target directory (`$CARGO_TARGET_DIR`, else `<root>/target`).
fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) => {
            let d = PathBuf::from(d);
            if d.is_absolute() {
                d
            } else {
                workspace_root().join(d)
            }
        }
        None => workspace_root().join("target"),
    }
}

/// The cargo that runs us (`$CARGO`), so that `cargo +toolchain xtask` stays on
/// its toolchain.
fn cargo() -> std::ffi::OsString {
    std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into())
}
