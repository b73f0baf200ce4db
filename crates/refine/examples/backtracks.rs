//! Prints every backtrack of a run, with its cause in words, as it happens:
//! the quickest way to see where a problem is hard.
//!
//! `cargo run --release -p refine --example backtracks -- fixtures/fig1.ron 3`
//! (a third argument `sync` plans the synchronous baseline instead).

use hcsp_core::{Backtrack, Problem};
use refine::refinement::{Progress, SolveOptions, Step, solve};

struct Print<'a>(&'a Problem);

impl Progress for Print<'_> {
    fn step(&mut self, _: Step, _: u64) {}
    fn backtrack(&mut self, b: &Backtrack) {
        println!(
            "step {} → step {}: {}",
            b.from.number(),
            b.to.number(),
            b.cause.describe(self.0)
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: backtracks PROBLEM.ron [SEED] [async|sync]")?;
    let seed = args.next().map(|s| s.parse()).transpose()?.unwrap_or(1);
    let schedule = match args.next().as_deref() {
        None | Some("async") => refine::composite::Schedule::Async,
        Some("sync") => refine::composite::Schedule::Sync,
        Some(other) => return Err(format!("unknown schedule {other:?}: async or sync").into()),
    };
    let scenario = kin::Scenario::load(&path)?;
    let options = SolveOptions {
        seed,
        ..SolveOptions::default()
    }
    .with_schedule(schedule);
    match solve(&scenario, &options, &mut Print(scenario.problem())) {
        Ok(plan) => println!(
            "solved in {:.2} s, makespan {:.1} s",
            plan.stats.planning_time_s,
            plan.makespan()
        ),
        Err(e) => println!("no plan: {e}"),
    }
    Ok(())
}
