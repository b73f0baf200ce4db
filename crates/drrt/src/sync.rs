//! The synchronous baseline: all robots start and end their k-th abstract action together.
//! Each robot follows its individual shortest roadmap path at full speed; a phase (the k-th
//! actions) lasts as long as its slowest robot, robots that finish early or have no k-th action
//! hold still. Collisions are not avoided, only detected: the lockstep plan is checked like any
//! composite path (robots, held objects, objects where they are, fixed scene).

use crate::check::CompositeChecker;
use crate::error::DrrtError;
use crate::plan::{CompositePlan, SearchStats, assemble};
use crate::problem::{CompositeProblem, Segment};
use crate::timeline::{Piece, check_timeline};
use prm::VertexId;
use std::time::Instant;

/// The shortest path of a segment on its roadmap (down the cost-to-go), as vertices.
fn descent(seg: &Segment, cost: &[f64]) -> Vec<VertexId> {
    let mut path = vec![seg.start];
    let mut v = seg.start;
    // A path visits each vertex at most once; the bound only guards against zero-length edges.
    for _ in 0..seg.vertex_count() {
        if v == seg.goal {
            break;
        }
        let mut best: Option<(f64, VertexId)> = None;
        seg.for_each_neighbor(v, |u, _, len, _| {
            let c = len + cost[u.index()];
            if cost[u.index()] < cost[v.index()] && best.is_none_or(|b| c < b.0) {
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

/// The synchronous plan of a composite problem: phase k runs every robot's k-th action (the
/// consecutive segments with the same action), starting together when phase k − 1 has ended.
/// Within a phase, a robot whose action waits (≺) for another action of the same phase waits
/// at the approach to its completing goal.
///
/// Fails with [`DrrtError::SyncOrdering`] if an ordering's `before` action lies in a later
/// phase than its `after` action (lockstep cannot meet it), and with
/// [`DrrtError::SyncCollision`] at the first collision of the lockstep execution.
pub fn synchronous(problem: &CompositeProblem) -> Result<CompositePlan, DrrtError> {
    let started = Instant::now();
    let p = problem;
    let nr = p.robots.len();
    // Per robot: its actions as ranges of segments; the phase of every segment.
    let groups: Vec<Vec<std::ops::Range<usize>>> = p
        .robots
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
        .collect();
    let phase_of = |r: usize, k: usize| groups[r].iter().position(|g| g.contains(&k)).unwrap_or(0);
    for (r, segs) in p.waits_for.iter().enumerate() {
        for (k, befores) in segs.iter().enumerate() {
            for &(rb, kb) in befores {
                let (pa, pb) = (phase_of(r, k), phase_of(rb, kb));
                if pb > pa {
                    return Err(DrrtError::SyncOrdering {
                        before: p.robots[rb].segments[kb].action,
                        before_phase: pb,
                        after: p.robots[r].segments[k].action,
                        after_phase: pa,
                    });
                }
            }
        }
    }
    let paths: Vec<Vec<Vec<VertexId>>> = (0..nr)
        .map(|r| {
            p.robots[r]
                .segments
                .iter()
                .zip(&p.cost_to_go[r])
                .map(|(s, c)| descent(s, c))
                .collect()
        })
        .collect();
    let phases = groups.iter().map(Vec::len).max().unwrap_or(0);
    let mut pieces: Vec<Vec<Piece>> = vec![Vec::new(); nr];
    let mut ends: Vec<Vec<f64>> = p
        .robots
        .iter()
        .map(|t| vec![f64::NAN; t.segments.len()])
        .collect();
    let mut phase_start = vec![0.0];
    let mut t_phase = 0.0;
    for phase in 0..phases {
        // Schedule robots whose same-phase `before`s are scheduled, until all are.
        let mut done = vec![false; nr];
        let mut phase_end: f64 = t_phase;
        for _ in 0..=nr {
            for r in 0..nr {
                let Some(group) = groups[r].get(phase).cloned() else {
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
                let mut t = t_phase;
                for k in group {
                    let seg = &p.robots[r].segments[k];
                    let wait_until = p.waits_for[r][k]
                        .iter()
                        .map(|&(rb, kb)| ends[rb][kb])
                        .fold(0.0, f64::max);
                    let path = &paths[r][k];
                    for (i, w) in path.windows(2).enumerate() {
                        let (from, to) = (seg.config(w[0]), seg.config(w[1]));
                        let last = i + 2 == path.len();
                        if last && seg.completes && wait_until > t {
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
                done[r] = true;
                phase_end = phase_end.max(t);
            }
        }
        if let Some(r) = done.iter().position(|d| !d) {
            // Same-phase orderings in a cycle (precedence is acyclic, so only from bad input).
            let k = groups[r][phase].start;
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
                let segs = p.robots[r].segments.len();
                let next = groups[r].get(phase).map_or_else(
                    || pieces[r].last().map_or(0, |x| x.segment),
                    |g| g.end.min(segs.saturating_sub(1)),
                );
                pieces[r].push(Piece {
                    t0: t,
                    t1: phase_end,
                    segment: next,
                    from: q,
                    to: q,
                    arrives: false,
                });
            }
        }
        t_phase = phase_end;
        phase_start.push(t_phase);
    }
    let mut checker = CompositeChecker::new(p);
    if let Some((time, contact)) = check_timeline(p, &mut checker, &pieces, 0.0) {
        let phase = phase_start
            .iter()
            .rposition(|&s| s <= time)
            .unwrap_or(0)
            .min(phases.saturating_sub(1));
        return Err(DrrtError::SyncCollision {
            phase,
            time,
            contact,
        });
    }
    let stats = SearchStats {
        config_checks: checker.checks,
        geom_queries: checker.queries(),
        wall_time_s: started.elapsed().as_secs_f64(),
        ..SearchStats::default()
    };
    Ok(assemble(p, &pieces, stats))
}
