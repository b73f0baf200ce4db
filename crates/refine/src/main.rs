//! `refine`: the command-line tool of the refinement planner.
//!
//! Today it has one subcommand, `inspect`, which loads a problem file with its
//! robot models, checks it and prints a summary. Exit status: 0 when the
//! problem is valid, 2 for bad input (with an error naming the file, the item
//! and what is wrong).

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Inspect { problem } => match kin::Scenario::load(&problem) {
            Ok(scenario) => {
                println!("{}", refine::Summary::new(&scenario));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
    }
}
