//! Prints the reachability table and the ranked task plans of a goal problem:
//! `cargo run --release -p taskplan --example plan_task -- fixtures/fig1_goal.ron`.

use taskplan::{Bans, TaskOptions, TaskPlanner};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: plan_task PROBLEM.ron")?;
    let scenario = kin::Scenario::load(&path)?;
    let started = std::time::Instant::now();
    let planner = TaskPlanner::new(&scenario, &TaskOptions::default());
    let reach_s = started.elapsed().as_secs_f64();
    println!("{}", planner.reachability().describe(scenario.problem()));
    let candidates = planner.candidates(&Bans::default())?;
    println!(
        "reachability {reach_s:.3} s ({} IK solves), all {:.3} s",
        planner.reachability().ik_solves,
        started.elapsed().as_secs_f64()
    );
    for (k, c) in candidates.iter().enumerate() {
        println!(
            "candidate {k}: estimate {:.1} s, loads {:?}",
            c.estimate_s, c.loads_s
        );
        if k == 0 {
            let spec = &c.plan;
            for s in &spec.sequences {
                println!("  {}: {:?}", s.robot, s.actions);
            }
            println!("  orderings: {:?}", spec.orderings);
        }
    }
    Ok(())
}
