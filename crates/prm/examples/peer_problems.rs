//! Prints the arm motion problems of the prm bench as JSON (base pose, start, goal, joint limits,
//! edge resolution), so that a peer planner (bench/peers/prm_ompl.py) solves exactly the same
//! problems: `cargo run -p prm --release --example peer_problems > problems.json`.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use hcsp_core::BasePose;
use prm::{ARM_RESOLUTION, ArmSpace};

fn list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.17}")).collect();
    format!("[{}]", items.join(", "))
}

fn problem(
    name: &str,
    robot: &str,
    base: BasePose,
    start: &[f64; 7],
    goal: &[f64; 7],
    space: &ArmSpace,
) -> String {
    format!(
        "{{\"name\": \"{name}\", \"robot\": \"{robot}\", \"base\": {}, \"start\": {}, \"goal\": {}, \
         \"lower\": {}, \"upper\": {}, \"resolution\": {ARM_RESOLUTION}}}",
        list(&[base.x, base.y, base.yaw]),
        list(start),
        list(goal),
        list(&space.lower),
        list(&space.upper),
    )
}

fn main() {
    let sc = fig1();
    let (_, home, goal) = arm_problem(&sc);
    let shelf = problem(
        "arm_over_shelf",
        "r1",
        SHELF_BASE,
        &home,
        &goal,
        &ArmSpace::of_model(sc.model(r1())),
    );
    let (_, home, goal) = cabinet_problem(&sc);
    let cabinet = problem(
        "arm_into_cabinet",
        "r2",
        CABINET_BASE,
        &home,
        &goal,
        &ArmSpace::of_model(sc.model(r2())),
    );
    println!("[{shelf},\n {cabinet}]");
}
