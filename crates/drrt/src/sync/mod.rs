//! The synchronous baseline: all robots start and end their k-th phase together.
//!
//! **Phases.** Every abstract action (a robot's consecutive segments with the same action) gets
//! a phase: the longest path to it in the DAG whose edges are the robots' sequences and the
//! orderings ≺, every edge one phase long — an action is at least one phase after its robot's
//! previous action and after each of its `before` actions. A robot with no action in a phase
//! holds still through it (holding what it holds). So an ordering that crosses the robots'
//! sequence positions (on Fig. 1, r2's first action waits for r1's second) moves the waiting
//! action to a later phase instead of making the plan impossible, and the `before` robot has
//! moved on to its next action (away from the spot the waiting robot needs) when the waiting
//! action runs, as in the asynchronous plans. (A `before` in the same phase cannot occur;
//! should it, the waiting robot would stop before the last edge to its completing goal.)
//!
//! **Within a phase** each robot follows its individual shortest roadmap path at full speed; the
//! phase lasts as long as its slowest robot. Collisions are not planned around, only detected:
//! each phase is checked like any composite path (robots with the 5 mm clearance, held
//! objects, objects where they are, fixed scene). A phase whose lockstep execution collides is
//! tried again with its robots setting off one after another, each when the one before has
//! finished, in every order of the robots (up to 4 robots; robot order and its reverse beyond)
//! — still starting and ending the phase together — before the collision is reported (the
//! baseline's definition and what this costs are in docs/EXPERIMENTS.md).
//!
//! Between the two, a colliding phase is *planned*: robot by robot (in every order), each
//! robot's timed path through its roadmaps from the phase's start around the robots planned
//! before it, by prioritized planning's search ([`crate::prioritized`]) — robots wait for or
//! drive around each other inside the phase, and the phase still starts and ends for all
//! together. Without it sync solved 1 of 25 Fig. 1 seeds within 15 s
//! (`cargo xtask makespan`), its lockstep phases colliding.
//!
//! **A robot with no action in a phase may make room** (`aside.rs`): where no order of the
//! robots plans the phase around it, the robots with work are planned as if it were not there,
//! and it then moves on along its next segment's path to the nearest vertex where it is out
//! of their way, parks there, and sets off from there in its next phase. Most of the
//! baseline's Fig. 1 failures were such an idle robot in front of the cabinet that the other
//! robot had to reach.
//!
//! **Finish** ([`tighten`]): the asynchronous plans are shortcut and re-timed after their
//! search, so the baseline is too, within the lockstep: every robot's path is shortcut (which
//! keeps every segment's end time), then each phase loses its waits — all robots' motions back
//! to back from the phase's start — where the phase so re-timed is still free, and ends with
//! its slowest robot. With one robot the two schedules then give the same plan.

use crate::check::CompositeChecker;
use crate::error::DrrtError;
use crate::plan::{CompositePlan, PlanSource, SearchStats, assemble};
use crate::priority::{PriorityOptions, plan_range};
use crate::problem::CompositeProblem;
use crate::timeline::{Piece, check_window};
use hcsp_core::Deadline;

/// Search states expanded per robot in a planned phase before that order of robots is given up.
const PHASE_EXPANSIONS: usize = 5_000;
use prm::VertexId;
use std::time::Instant;

mod aside;
mod tighten;

/// How the robots of a phase set off.
#[derive(Clone, Debug, PartialEq, Eq)]
enum Stagger {
    /// All at the phase's start.
    Lockstep,
    /// One after another (each when the one before has finished), in this order of robots.
    OneAfterAnother(Vec<usize>),
    /// Planned one after another in this order of robots, all from the phase's start: each
    /// robot's timed path through its roadmaps around the robots planned before it
    /// (prioritized planning's search), so that robots wait or give way within the phase.
    Planned(Vec<usize>),
    /// As [`Planned`](Self::Planned), the robots with no action in the phase not seen; then
    /// each of those, in this order, moves on along its next path to where it is out of the
    /// way and parks there until its next phase (`aside.rs`).
    Aside(Vec<usize>),
}

/// The ways a phase is tried, in order: lockstep, then one robot after another in every order
/// of the robots (robot order first; all `n!` orders for up to 4 robots, else robot order and
/// its reverse), so that a robot standing in another's way can go first.
fn staggers(nr: usize) -> Vec<Stagger> {
    fn permutations(items: &[usize], out: &mut Vec<Vec<usize>>) {
        if items.len() <= 1 {
            out.push(items.to_vec());
            return;
        }
        for i in 0..items.len() {
            let mut rest = items.to_vec();
            let first = rest.remove(i);
            let mut tails = Vec::new();
            permutations(&rest, &mut tails);
            out.extend(tails.into_iter().map(|mut t| {
                t.insert(0, first);
                t
            }));
        }
    }
    let robots: Vec<usize> = (0..nr).collect();
    let mut orders = Vec::new();
    if nr <= 4 {
        permutations(&robots, &mut orders);
    } else {
        orders.push(robots.clone());
        orders.push(robots.iter().rev().copied().collect());
    }
    std::iter::once(Stagger::Lockstep)
        .chain(orders.into_iter().map(Stagger::OneAfterAnother))
        .collect()
}

/// The fastest path of a segment on its roadmap for robot `r` alone (down its time to the
/// goal at full speed, the plans' own time model), as vertices: the path prioritized planning's
/// search takes for a robot nobody is in the way of. Not down the roadmap's edge *lengths*: the
/// shortest path in joint space is not the fastest when the slowest joint sets each edge's time,
/// and with one robot the lockstep plan would then be longer than the asynchronous one
/// (docs/EXPERIMENTS.md).
fn fastest(p: &CompositeProblem, r: usize, k: usize) -> Vec<VertexId> {
    let seg = &p.robots[r].segments[k];
    let cost = p.time_to_go(r, k);
    let mut path = vec![seg.start];
    let mut v = seg.start;
    // A path visits each vertex at most once; the bound only guards against zero-length edges.
    for _ in 0..seg.vertex_count() {
        if v == seg.goal {
            break;
        }
        let mut best: Option<(f64, VertexId)> = None;
        let qv = seg.config(v);
        seg.for_each_neighbor(v, |u, _, _, _| {
            let c = p.duration(r, &qv, &seg.config(u)) + cost[u.index()];
            // Closer to the goal, or the goal itself at no cost: a zero-length gate's
            // crossing (where it waits for ≺).
            let closer = cost[u.index()] < cost[v.index()]
                || (u == seg.goal && cost[u.index()] <= cost[v.index()]);
            if closer && best.is_none_or(|b| c < b.0) {
                best = Some((c, u));
            }
        });
        match best {
            Some((_, u)) => {
                v = u;
                path.push(u);
            }
            None => break,
        }
    }
    path
}

/// Per robot: its actions as ranges of its segments (consecutive segments of one action).
fn groups_of(p: &CompositeProblem) -> Vec<Vec<std::ops::Range<usize>>> {
    p.robots
        .iter()
        .map(|t| {
            let mut out: Vec<std::ops::Range<usize>> = Vec::new();
            for (k, s) in t.segments.iter().enumerate() {
                match out.last_mut() {
                    Some(g) if t.segments[g.start].action == s.action => g.end = k + 1,
                    _ => out.push(k..k + 1),
                }
            }
            out
        })
        .collect()
}

/// A lower bound (s) on the makespan of [`synchronous`]'s plan: per phase, the longest of its
/// actions driven alone along straight lines from each segment's start to its goal (a phase
/// lasts at least as long as its slowest robot, and no path, shortcut or not, beats the
/// straight line: see [`CompositeProblem::makespan_lower_bound`]), summed over the phases.
/// Lets a caller skip the synchronous plan where an asynchronous one is already no longer.
/// Fails as [`synchronous`] does when the orderings contradict the sequences.
pub fn synchronous_lower_bound(problem: &CompositeProblem) -> Result<f64, DrrtError> {
    let p = problem;
    let groups = groups_of(p);
    let phase = phases_of(p, &groups)?;
    let phases = phase.iter().flatten().map(|&x| x + 1).max().unwrap_or(0);
    let mut longest = vec![0.0_f64; phases];
    for (r, gs) in groups.iter().enumerate() {
        for (g, range) in gs.iter().enumerate() {
            let solo: f64 = range
                .clone()
                .map(|k| {
                    let seg = &p.robots[r].segments[k];
                    if seg.optional {
                        0.0
                    } else {
                        p.duration(r, &seg.config(seg.start), &seg.config(seg.goal))
                    }
                })
                .sum();
            longest[phase[r][g]] = longest[phase[r][g]].max(solo);
        }
    }
    Ok(longest.iter().sum())
}

/// The phase of every action (per robot, per action group): the longest path to it in the DAG
/// of the robots' sequences and the orderings ≺, one phase per edge (an action comes at least
/// one phase after its robot's previous one and after its `before` actions). Fails on a cycle
/// (the orderings contradict the sequences: bad input).
fn phases_of(
    p: &CompositeProblem,
    groups: &[Vec<std::ops::Range<usize>>],
) -> Result<Vec<Vec<usize>>, DrrtError> {
    let group_of = |r: usize, k: usize| groups[r].iter().position(|g| g.contains(&k)).unwrap_or(0);
    let mut phase: Vec<Vec<usize>> = groups.iter().map(|g| (0..g.len()).collect()).collect();
    let total: usize = groups.iter().map(Vec::len).sum();
    // Relaxation in rounds: phases only grow, and without a cycle they settle within `total`
    // rounds (a longest path has at most `total` nodes).
    for _ in 0..=total {
        let mut raised = None;
        for (r, gs) in groups.iter().enumerate() {
            for (g, range) in gs.iter().enumerate() {
                let mut ph = phase[r][g];
                if g > 0 {
                    ph = ph.max(phase[r][g - 1] + 1);
                }
                for k in range.clone() {
                    for &(rb, kb) in &p.waits_for[r][k] {
                        ph = ph.max(phase[rb][group_of(rb, kb)] + 1);
                        if ph > phase[r][g] && raised.is_none() {
                            raised = Some((r, k, rb, kb));
                        }
                    }
                }
                phase[r][g] = ph;
            }
        }
        let Some((r, k, rb, kb)) = raised else {
            return Ok(phase);
        };
        if phase.iter().flatten().any(|&x| x > total) {
            return Err(DrrtError::SyncOrdering {
                before: p.robots[rb].segments[kb].action,
                before_phase: phase[rb][group_of(rb, kb)],
                after: p.robots[r].segments[k].action,
                after_phase: phase[r][group_of(r, k)],
            });
        }
    }
    // Still rising after `total` rounds: a cycle.
    let (r, k, rb, kb) = p
        .waits_for
        .iter()
        .enumerate()
        .flat_map(|(r, segs)| {
            segs.iter()
                .enumerate()
                .flat_map(move |(k, bs)| bs.iter().map(move |&(rb, kb)| (r, k, rb, kb)))
        })
        .next()
        .unwrap_or((0, 0, 0, 0));
    Err(DrrtError::SyncOrdering {
        before: p.robots[rb].segments[kb].action,
        before_phase: phase[rb][group_of(rb, kb)],
        after: p.robots[r].segments[k].action,
        after_phase: phase[r][group_of(r, k)],
    })
}

/// The synchronous plan of a composite problem (see the module docs): phases from the DAG of
/// sequences and orderings, each run in lockstep (else staggered) and checked.
///
/// Fails with [`DrrtError::SyncOrdering`] if the orderings contradict the robots' sequences (a
/// cycle: bad input), and with [`DrrtError::SyncCollision`] at the first collision of a phase
/// that collides in every way it was tried (the lockstep collision is reported).
pub fn synchronous(problem: &CompositeProblem) -> Result<CompositePlan, DrrtError> {
    synchronous_until(problem, &Deadline::none())
}

/// [`synchronous`] with a deadline ([`DrrtError::TimeLimit`]) for the phases it plans.
pub fn synchronous_until(
    problem: &CompositeProblem,
    deadline: &Deadline,
) -> Result<CompositePlan, DrrtError> {
    let started = Instant::now();
    let mut stats = SearchStats::default();
    let search = PriorityOptions {
        deadline: deadline.clone(),
        max_expansions: PHASE_EXPANSIONS,
        ..PriorityOptions::default()
    };
    let p = problem;
    let nr = p.robots.len();
    // Per robot: its actions as ranges of segments; the phase of every segment.
    let groups = groups_of(p);
    let phase = phases_of(p, &groups)?;
    let group_of = |r: usize, k: usize| groups[r].iter().position(|g| g.contains(&k)).unwrap_or(0);
    let phase_of = |r: usize, k: usize| phase[r][group_of(r, k)];
    // The group robot `r` runs in phase `ph`, if any.
    let in_phase = |r: usize, ph: usize| {
        phase[r]
            .iter()
            .position(|&x| x == ph)
            .map(|g| groups[r][g].clone())
    };
    let paths: Vec<Vec<Vec<VertexId>>> = (0..nr)
        .map(|r| {
            (0..p.robots[r].segments.len())
                .map(|k| fastest(p, r, k))
                .collect()
        })
        .collect();
    let phases = phase.iter().flatten().map(|&x| x + 1).max().unwrap_or(0);
    // The segment each robot is at between its actions (what it holds while idle), and how
    // far along that segment's fastest path it has moved on to make room (`aside.rs`).
    let mut at_seg = vec![0usize; nr];
    let mut ahead = vec![0usize; nr];
    let mut pieces: Vec<Vec<Piece>> = vec![Vec::new(); nr];
    let mut ends: Vec<Vec<f64>> = p
        .robots
        .iter()
        .map(|t| vec![f64::NAN; t.segments.len()])
        .collect();
    let mut checker = CompositeChecker::new(p);
    let mut t_phase = 0.0;
    // Each phase's (start, end).
    let mut bounds: Vec<(f64, f64)> = Vec::with_capacity(phases);
    for phase in 0..phases {
        let saved = (
            pieces.iter().map(Vec::len).collect::<Vec<_>>(),
            ends.clone(),
            at_seg.clone(),
            ahead.clone(),
        );
        let mut first_hit = None;
        let mut settled = None;
        // Lockstep, then planned in every order, then set off one after another.
        let mut modes = staggers(nr);
        let planned: Vec<Stagger> = modes
            .iter()
            .filter_map(|m| match m {
                Stagger::OneAfterAnother(o) => Some(Stagger::Planned(o.clone())),
                _ => None,
            })
            .collect();
        // Last, where some robot is idle in the phase: making room, in robot order and its
        // reverse (each try plans the whole phase; a phase any other mode settles is as
        // it was without this mode).
        let idle: Vec<bool> = (0..nr).map(|r| in_phase(r, phase).is_none()).collect();
        if idle.contains(&true) {
            let robots: Vec<usize> = (0..nr).collect();
            modes.push(Stagger::Aside(robots.clone()));
            if nr > 1 {
                modes.push(Stagger::Aside(robots.into_iter().rev().collect()));
            }
        }
        modes.splice(1..1, planned);
        for mode in modes {
            for (r, &n) in saved.0.iter().enumerate() {
                pieces[r].truncate(n);
            }
            ends.clone_from(&saved.1);
            at_seg.clone_from(&saved.2);
            ahead.clone_from(&saved.3);
            let order: Vec<usize> = match &mode {
                Stagger::OneAfterAnother(order)
                | Stagger::Planned(order)
                | Stagger::Aside(order) => order.clone(),
                Stagger::Lockstep => (0..nr).collect(),
            };
            let mut failed = false;
            let mut cursor = t_phase;
            // Schedule robots whose same-phase `before`s are scheduled, until all are.
            let mut done = vec![false; nr];
            let mut phase_end: f64 = t_phase;
            for _ in 0..=nr {
                for &r in &order {
                    let Some(group) = in_phase(r, phase) else {
                        done[r] = true;
                        continue;
                    };
                    if done[r] {
                        continue;
                    }
                    let ready = group.clone().all(|k| {
                        p.waits_for[r][k]
                            .iter()
                            .all(|&(rb, kb)| phase_of(rb, kb) < phase || !ends[rb][kb].is_nan())
                    });
                    if !ready {
                        continue;
                    }
                    if matches!(mode, Stagger::Planned(_) | Stagger::Aside(_)) {
                        let unseen: &[bool] = if matches!(mode, Stagger::Aside(_)) {
                            &idle
                        } else {
                            &[]
                        };
                        let from = (ahead[r] > 0).then(|| paths[r][group.start][ahead[r]]);
                        let found = plan_range(
                            p,
                            &mut checker,
                            &pieces,
                            (r, unseen),
                            (group.clone(), from),
                            t_phase,
                            &search,
                            &mut stats,
                        )?;
                        let Some(path) = found else {
                            failed = true;
                            break;
                        };
                        for x in path.iter().filter(|x| x.arrives) {
                            ends[r][x.segment] = x.t1;
                        }
                        let t = path.last().map_or(t_phase, |x| x.t1);
                        pieces[r].extend(path);
                        at_seg[r] = group.end.min(p.robots[r].segments.len().saturating_sub(1));
                        ahead[r] = 0;
                        done[r] = true;
                        phase_end = phase_end.max(t);
                        continue;
                    }
                    let mut t = if mode == Stagger::Lockstep {
                        t_phase
                    } else {
                        cursor
                    };
                    for k in group.clone() {
                        let seg = &p.robots[r].segments[k];
                        let wait_until = p.waits_for[r][k]
                            .iter()
                            .map(|&(rb, kb)| ends[rb][kb])
                            .fold(0.0, f64::max);
                        // From where the robot parked if it moved on along this path.
                        let skip = if k == group.start { ahead[r] } else { 0 };
                        let path = &paths[r][k][skip.min(paths[r][k].len().saturating_sub(1))..];
                        for (i, w) in path.windows(2).enumerate() {
                            let (from, to) = (seg.config(w[0]), seg.config(w[1]));
                            let last = i + 2 == path.len();
                            if last && seg.waits() && wait_until > t {
                                pieces[r].push(Piece {
                                    t0: t,
                                    t1: wait_until,
                                    segment: k,
                                    from,
                                    to: from,
                                    arrives: false,
                                });
                                t = wait_until;
                            }
                            let t1 = t + p.duration(r, &from, &to);
                            pieces[r].push(Piece {
                                t0: t,
                                t1,
                                segment: k,
                                from,
                                to,
                                arrives: last,
                            });
                            t = t1;
                        }
                        ends[r][k] = t;
                    }
                    at_seg[r] = group.end.min(p.robots[r].segments.len().saturating_sub(1));
                    ahead[r] = 0;
                    done[r] = true;
                    cursor = t;
                    phase_end = phase_end.max(t);
                }
                if failed {
                    break;
                }
            }
            if let Stagger::Aside(order) = &mode
                && !failed
            {
                for &r in order.iter().filter(|&&r| idle[r]) {
                    let k = at_seg[r];
                    let way = (r, k, paths[r][k].as_slice(), ahead[r]);
                    match aside::park_ahead(p, &mut checker, &mut pieces, way, t_phase, phase_end) {
                        Some((at, there)) => {
                            ahead[r] = at;
                            phase_end = phase_end.max(there);
                        }
                        None => {
                            failed = true;
                            break;
                        }
                    }
                }
            }
            if failed {
                continue;
            }
            if let Some(r) = done.iter().position(|d| !d) {
                // Same-phase orderings in a cycle (precedence is acyclic, so only from bad input).
                let k = in_phase(r, phase).map_or(0, |g| g.start);
                let (rb, kb) = p.waits_for[r]
                    .get(k)
                    .and_then(|w| w.first().copied())
                    .unwrap_or((r, k));
                return Err(DrrtError::SyncOrdering {
                    before: p.robots[rb].segments[kb].action,
                    before_phase: phase,
                    after: p.robots[r].segments[k].action,
                    after_phase: phase,
                });
            }
            // Everybody holds still until the slowest is done.
            for r in 0..nr {
                let (t, q) = pieces[r]
                    .last()
                    .map_or((t_phase, p.robots[r].start), |x| (x.t1, x.to));
                if t < phase_end {
                    pieces[r].push(Piece {
                        t0: t,
                        t1: phase_end,
                        segment: at_seg[r],
                        from: q,
                        to: q,
                        arrives: false,
                    });
                }
            }
            match check_window(p, &mut checker, &pieces, t_phase, phase_end) {
                None => {
                    settled = Some(phase_end);
                    break;
                }
                Some(hit) => {
                    first_hit.get_or_insert(hit);
                }
            }
        }
        t_phase = match (settled, first_hit) {
            (Some(end), _) => {
                bounds.push((t_phase, end));
                end
            }
            (None, Some((time, contact))) => {
                return Err(DrrtError::SyncCollision {
                    phase,
                    time,
                    contact,
                });
            }
            // Every mode is either settled or has a hit.
            (None, None) => t_phase,
        };
    }
    let (shortcuts, tightened) = tighten::tighten(p, &mut checker, &mut pieces, &bounds, deadline)?;
    stats.counters.shortcuts = shortcuts;
    stats.counters.waits_shortened = tightened;
    stats.counters.config_checks = checker.checks;
    stats.counters.geom_queries = checker.queries();
    stats.wall_time_s = started.elapsed().as_secs_f64();
    stats.source = PlanSource::Synchronous;
    Ok(assemble(p, &pieces, stats))
}

#[cfg(test)]
mod stagger_tests {
    use super::*;

    #[test]
    fn a_phase_is_tried_in_lockstep_then_in_every_order_of_the_robots() {
        let modes = staggers(3);
        assert_eq!(modes[0], Stagger::Lockstep);
        assert_eq!(modes[1], Stagger::OneAfterAnother(vec![0, 1, 2]));
        let mut orders: Vec<Vec<usize>> = modes[1..]
            .iter()
            .map(|m| match m {
                Stagger::OneAfterAnother(o) => o.clone(),
                Stagger::Lockstep | Stagger::Planned(_) | Stagger::Aside(_) => vec![],
            })
            .collect();
        orders.sort();
        orders.dedup();
        assert_eq!(orders.len(), 6, "3! distinct orders");
        // Beyond 4 robots only robot order and its reverse.
        assert_eq!(staggers(5).len(), 3);
        assert_eq!(
            staggers(1),
            vec![Stagger::Lockstep, Stagger::OneAfterAnother(vec![0])]
        );
    }
}
