//! A schedule written as a task plan in the problem format's terms (names as strings), with
//! the minimal ≺.
//!
//! Each job becomes a transit to the object (from the region the robot's previous transfer
//! ended in) and a transfer to the hop's end. Where an object passes from one robot to another,
//! the transfer that leaves it must finish before the next robot's transit can: that ordering
//! is the only kind ≺ needs (Section II-D of the paper). Orderings the robot sequences and the
//! other orderings already imply are dropped (a transitive reduction), so ≺ stays minimal and
//! Step 4 is constrained only where the task forces it.

use crate::route::Hop;
use hcsp_core::Problem;
use hcsp_core::format::spec::{ActionSpec, OrderingSpec, PlanSpec, SequenceSpec};
use hcsp_core::{RegionId, RobotId};

/// One cross-robot ordering: (robot, action index) before (robot, action index).
type Edge = ((usize, usize), (usize, usize));

/// The task plan of `jobs` (per robot, job indices into `hops`) with `before` (per job, the
/// job before it on its object's route).
pub(crate) fn plan_spec(
    problem: &Problem,
    hops: &[Hop],
    before: &[Option<usize>],
    jobs: &[Vec<usize>],
) -> PlanSpec {
    let name = |w: RegionId| problem.region(w).name.clone();
    // Where each job sits: (robot, position in its job list).
    let mut at = vec![(0usize, 0usize); hops.len()];
    for (r, list) in jobs.iter().enumerate() {
        for (k, &j) in list.iter().enumerate() {
            at[j] = (r, k);
        }
    }
    let mut sequences = Vec::new();
    for (r, list) in jobs.iter().enumerate() {
        if list.is_empty() {
            continue;
        }
        let mut actions = Vec::with_capacity(2 * list.len());
        let mut from: Option<RegionId> = None;
        for &j in list {
            let h = &hops[j];
            let object = problem.object(h.object).name.clone();
            actions.push(ActionSpec::Transit {
                object: object.clone(),
                from: from.map(name),
                to: name(h.from),
            });
            actions.push(ActionSpec::Transfer {
                object,
                from: Some(name(h.from)),
                to: name(h.to),
            });
            from = Some(h.to);
        }
        sequences.push(SequenceSpec {
            robot: problem.robot(RobotId::new(r)).name.clone(),
            actions,
        });
    }
    let mut edges: Vec<Edge> = Vec::new();
    for (j, p) in before.iter().enumerate() {
        let Some(p) = *p else { continue };
        let ((rp, kp), (rj, kj)) = (at[p], at[j]);
        if rp != rj {
            // The transfer of job p (action 2 kp + 1) before the transit of job j (2 kj).
            edges.push(((rp, 2 * kp + 1), (rj, 2 * kj)));
        }
    }
    let minimal = reduce(&edges, jobs);
    let orderings = minimal
        .into_iter()
        .map(|((rb, ib), (ra, ia))| OrderingSpec {
            before: (problem.robot(RobotId::new(rb)).name.clone(), ib),
            after: (problem.robot(RobotId::new(ra)).name.clone(), ia),
        })
        .collect();
    PlanSpec {
        sequences,
        orderings,
    }
}

/// `edges` without those the robot sequences and the other kept edges imply.
fn reduce(edges: &[Edge], jobs: &[Vec<usize>]) -> Vec<Edge> {
    let mut keep: Vec<bool> = vec![true; edges.len()];
    for e in 0..edges.len() {
        keep[e] = false;
        if !implied(edges[e], edges, &keep, jobs) {
            keep[e] = true;
        }
    }
    edges
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(e, _)| *e)
        .collect()
}

/// Whether `(from, to)` follows from the sequences and the kept edges: a path from `from` to
/// `to`, where a robot's action leads to its later ones.
fn implied((from, to): Edge, edges: &[Edge], keep: &[bool], jobs: &[Vec<usize>]) -> bool {
    // Per robot, the earliest action index reached so far (all later ones follow).
    let mut earliest: Vec<Option<usize>> = vec![None; jobs.len()];
    let mut stack = vec![from];
    while let Some((r, i)) = stack.pop() {
        if earliest[r].is_some_and(|e| e <= i) {
            continue;
        }
        earliest[r] = Some(i);
        if r == to.0 && i <= to.1 {
            return true;
        }
        for (k, &((rb, ib), after)) in edges.iter().enumerate() {
            if keep[k] && rb == r && ib >= i {
                stack.push(after);
            }
        }
    }
    false
}
