//! What makes a plan synchronous (the paper's baseline), checked from the
//! plan alone: its spans grouped by phase, each robot standing still outside
//! its own actions' share of each phase.

#![allow(dead_code, clippy::unwrap_used)] // shared by two test files; tests may unwrap

use hcsp_core::{ActionId, ActionSpan, Ordering, Problem, RobotConfig, Trajectory};

/// Each action's phase: 0 for an action with nothing before it, else one
/// more than the latest of its robot's previous action and its `before`s
/// (the longest path through the robot sequences and ≺).
pub(crate) fn phases(p: &Problem, orderings: &[Ordering]) -> Vec<usize> {
    let n = p.plan.actions().len();
    let mut phase = vec![0usize; n];
    // Relax n times: enough for any acyclic relation over n actions.
    for _ in 0..n {
        for r in p.robot_ids() {
            for pair in p.plan.sequence(r).windows(2) {
                phase[pair[1].index()] = phase[pair[1].index()].max(phase[pair[0].index()] + 1);
            }
        }
        for o in orderings {
            phase[o.after.index()] = phase[o.after.index()].max(phase[o.before.index()] + 1);
        }
    }
    phase
}

fn close(a: &RobotConfig, b: &RobotConfig) -> bool {
    let (a, b) = (a.to_array(), b.to_array());
    a.iter().zip(&b).all(|(x, y)| (x - y).abs() <= 1e-9)
}

/// Whether the robot stands still over [a, b].
fn stands_still(tr: &Trajectory, a: f64, b: f64) -> bool {
    let q = tr.at(a).unwrap();
    tr.waypoints
        .iter()
        .filter(|w| w.t > a && w.t < b)
        .all(|w| close(&w.q, &q))
        && close(&tr.at(b).unwrap(), &q)
}

/// Checks that the plan runs in lockstep phases. Phase k runs from B_k to
/// B_{k+1}: B_0 = 0, B_{k+1} the first start of an action of phase k + 1
/// (the plan's end after the last phase). Every action of phase k lies in
/// [B_k, B_{k+1}], and its robot stands still from B_k until the action
/// starts (all robots start the phase together, or wait at its start); a
/// robot without an action in phase k stands still through it; and the
/// phase ends at its longest action: some robot of the phase is still moving
/// up to B_{k+1}. Returns the phase boundaries, or what is not lockstep.
pub(crate) fn lockstep(
    p: &Problem,
    orderings: &[Ordering],
    schedule: &[ActionSpan],
    trajectories: &[Trajectory],
) -> Result<Vec<f64>, String> {
    macro_rules! ensure {
        ($cond:expr, $($why:tt)+) => {
            if !$cond {
                return Err(format!($($why)+));
            }
        };
    }
    let phase = phases(p, orderings);
    let phases = phase.iter().max().map_or(0, |m| m + 1);
    let span = |a: ActionId| *schedule.iter().find(|s| s.action == a).unwrap();
    let members = |k: usize| -> Vec<ActionId> {
        p.plan
            .action_ids()
            .filter(|a| phase[a.index()] == k)
            .collect()
    };
    let makespan = trajectories
        .iter()
        .map(Trajectory::end_time)
        .fold(0.0, f64::max);
    let mut bounds = vec![0.0];
    for k in 0..phases {
        let next = members(k + 1)
            .iter()
            .map(|&a| span(a).start)
            .fold(f64::INFINITY, f64::min);
        bounds.push(if next.is_finite() { next } else { makespan });
    }
    for k in 0..phases {
        let (start, end) = (bounds[k], bounds[k + 1]);
        let here = members(k);
        for &a in &here {
            let s = span(a);
            ensure!(
                s.start >= start - 1e-9 && s.end <= end + 1e-9,
                "{} ({s:?}) outside its phase {k} [{start}, {end}]",
                p.describe_action(a)
            );
        }
        for r in p.robot_ids() {
            let tr = &trajectories[r.index()];
            let name = &p.robot(r).name;
            match here.iter().find(|&&a| p.plan.action(a).robot == r) {
                Some(&a) => ensure!(
                    stands_still(tr, start, span(a).start),
                    "{name} moves in phase {k} [{start}, {end}] before its action {:?} starts",
                    span(a)
                ),
                None => ensure!(
                    stands_still(tr, start, end),
                    "{name} has no action in phase {k} [{start}, {end}] but moves"
                ),
            }
        }
        // Some robot of the phase moves until its end (1 ms before it, it
        // is not where it is at the end).
        let busy = here.iter().any(|&a| {
            let tr = &trajectories[p.plan.action(a).robot.index()];
            !stands_still(tr, (end - 1e-3).max(start), end)
        });
        ensure!(
            busy,
            "phase {k} [{start}, {end}] ends after all its robots stopped"
        );
    }
    Ok(bounds)
}
