//! `refine`: the command-line tool of the refinement planner.
//!
//! Subcommands:
//! - `inspect PROBLEM.ron`: load a problem file with its robot models, check
//!   it and print a summary. Exit 0 when the problem is valid.
//! - `validate PROBLEM.ron PLAN.ron`: re-check a saved plan with the
//!   independent validator and print every violation. Exit 0 only when there
//!   is none, 1 when there are violations.
//!
//! Bad input (a problem or plan file that cannot be used) exits 2, with an
//! error naming the file, the item and what is wrong.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser, Debug)]
#[command(
    name = "refine",
    version,
    about = "Asynchronous task-plan refinement for multi-robot TAMP"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Load a problem file and its robot models, check them, and summarise the problem.
    Inspect {
        /// The problem file (RON; see docs/problem-format.md).
        problem: PathBuf,
    },
    /// Re-check a saved plan (plan.ron) against its problem and print every violation.
    Validate {
        /// The problem file the plan solves.
        problem: PathBuf,
        /// The plan (RON, as written by `refine solve --out`; see docs/plan-format.md).
        plan: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Inspect { problem } => match kin::Scenario::load(&problem) {
            Ok(scenario) => {
                println!("{}", refine::Summary::new(&scenario));
                ExitCode::SUCCESS
            }
            Err(e) => bad_input(&e),
        },
        Command::Validate { problem, plan } => {
            let scenario = match kin::Scenario::load(&problem) {
                Ok(s) => s,
                Err(e) => return bad_input(&e),
            };
            let plan = match refine::export::read_plan_ron(&plan) {
                Ok(p) => p,
                Err(e) => return bad_input(&e),
            };
            let report = refine::validate::validate(&scenario, &plan);
            if report.is_valid() {
                println!("valid: no violation ({})", scenario.problem().name);
                ExitCode::SUCCESS
            } else {
                println!("{report}");
                ExitCode::from(1)
            }
        }
    }
}

fn bad_input(e: &dyn std::error::Error) -> ExitCode {
    eprintln!("error: {e}");
    ExitCode::from(2)
}
