//! Timed composite paths: per robot a sequence of pieces (straight motions and waits, time-linear),
//! checked against each other at the edge resolution; re-timing that removes unneeded waits.

use crate::check::{CompositeChecker, Leg};
use crate::problem::{CompositeProblem, interpolate};
use geom::Contact;
use hcsp_core::RobotConfig;
use prm::VertexId;

/// One piece of a robot's timed path: from `from` at `t0` to `to` at `t1`, linear in time (a
/// wait if they are equal), in segment `segment`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Piece {
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    pub(crate) segment: usize,
    pub(crate) from: RobotConfig,
    pub(crate) to: RobotConfig,
    /// Whether the robot reaches the goal of `segment` at `t1`.
    pub(crate) arrives: bool,
}

impl Piece {
    fn moving(&self) -> bool {
        self.from != self.to
    }
    fn at(&self, t: f64) -> RobotConfig {
        if self.t1 <= self.t0 {
            return self.to;
        }
        interpolate(
            &self.from,
            &self.to,
            ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0),
        )
    }
}

/// Pieces of the path of tree states with arrival times: on each composite edge a robot moves
/// at its own full speed, then waits for the edge to end.
pub(crate) fn pieces_of(p: &CompositeProblem, timeline: &[(f64, Vec<u32>)]) -> Vec<Vec<Piece>> {
    let nr = p.robots.len();
    let mut out = vec![Vec::new(); nr];
    for w in timeline.windows(2) {
        let ((t0, s0), (t1, s1)) = (&w[0], &w[1]);
        for (r, pieces) in out.iter_mut().enumerate() {
            let (k0, v0) = (s0[2 * r] as usize, VertexId::new(s0[2 * r + 1] as usize));
            let (k1, v1) = (s1[2 * r] as usize, VertexId::new(s1[2 * r + 1] as usize));
            let (q0, q1) = (p.config_at(r, k0, v0), p.config_at(r, k1, v1));
            if (k0, v0) == (k1, v1) {
                pieces.push(Piece {
                    t0: *t0,
                    t1: *t1,
                    segment: k0,
                    from: q0,
                    to: q0,
                    arrives: false,
                });
                continue;
            }
            let arrive = (t0 + p.duration(r, &q0, &q1)).min(*t1);
            pieces.push(Piece {
                t0: *t0,
                t1: arrive,
                segment: k0,
                from: q0,
                to: q1,
                arrives: k1 != k0 || p.done_at(r, k1, v1),
            });
            if arrive < *t1 {
                pieces.push(Piece {
                    t0: arrive,
                    t1: *t1,
                    segment: k1,
                    from: q1,
                    to: q1,
                    arrives: false,
                });
            }
        }
    }
    out
}

/// Per robot, per segment: when its goal is reached (`NaN` if never).
pub(crate) fn segment_ends(p: &CompositeProblem, pieces: &[Vec<Piece>]) -> Vec<Vec<f64>> {
    pieces
        .iter()
        .zip(&p.robots)
        .map(|(ps, track)| {
            let mut ends = vec![f64::NAN; track.segments.len()];
            for piece in ps.iter().filter(|x| x.arrives) {
                if let Some(e) = ends.get_mut(piece.segment) {
                    *e = piece.t1;
                }
            }
            ends
        })
        .collect()
}

/// Whether the segment ends respect every ordering (`after` reaches its goal no earlier than
/// `before` does).
pub(crate) fn orderings_hold(p: &CompositeProblem, ends: &[Vec<f64>]) -> bool {
    p.waits_for.iter().enumerate().all(|(r, segs)| {
        segs.iter().enumerate().all(|(k, befores)| {
            befores
                .iter()
                .all(|&(rb, kb)| ends[r][k] >= ends[rb][kb] - 1e-12)
        })
    })
}

/// Checks the timed paths for collisions from time `from` on (objects placed by what happened
/// before). Between consecutive piece boundaries of all robots every robot moves linearly; each
/// such interval is checked at the edge resolution.
pub(crate) fn check_timeline(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &[Vec<Piece>],
    from: f64,
) -> Option<(f64, Contact)> {
    let nr = p.robots.len();
    let mut times: Vec<f64> = pieces.iter().flatten().flat_map(|x| [x.t0, x.t1]).collect();
    times.push(from);
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut objects = p.initial_objects.clone();
    let mut cursor = vec![0usize; nr];
    let mut legs: Vec<Leg> = Vec::with_capacity(nr);
    for w in times.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        legs.clear();
        for r in 0..nr {
            let ps = &pieces[r];
            // Apply releases of the pieces that ended by `a`, then find the piece over [a, b].
            while cursor[r] < ps.len() && ps[cursor[r]].t1 <= a {
                let x = &ps[cursor[r]];
                if x.arrives
                    && let Some((slot, pose)) = p.releases[r].get(x.segment).copied().flatten()
                {
                    objects[slot] = pose;
                }
                cursor[r] += 1;
            }
            let leg = match ps.get(cursor[r]) {
                Some(x) => Leg {
                    segment: x.segment,
                    from: x.at(a),
                    to: x.at(b),
                    moving: x.moving(),
                    self_check: x.moving()
                        && p.robots[r]
                            .segments
                            .get(x.segment)
                            .is_some_and(|s| s.needs_self_check(prm::EdgeState::Unknown)),
                    span: 1.0,
                },
                None => {
                    let (segment, q) = match ps.last() {
                        Some(x) => (
                            if x.arrives {
                                p.robots[r].segments.len().saturating_sub(1).max(x.segment)
                            } else {
                                x.segment
                            },
                            x.to,
                        ),
                        None => (0, p.robots[r].start),
                    };
                    Leg {
                        segment,
                        from: q,
                        to: q,
                        moving: false,
                        self_check: false,
                        span: 1.0,
                    }
                }
            };
            legs.push(leg);
        }
        if b <= from || legs.iter().all(|l| !l.moving) {
            continue;
        }
        if let Some((s, c)) = checker.check_motion(p, &legs, &objects) {
            return Some((a + s * (b - a), c));
        }
    }
    None
}

/// Removes waits that are not needed: for each robot, each wait is shortened (fully, else by
/// a half, a quarter or an eighth) if the whole re-timed plan stays collision-free and respects the orderings. Later
/// pieces of that robot move earlier with it.
pub(crate) fn shorten_waits(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &mut [Vec<Piece>],
) -> u64 {
    let mut removed = 0;
    for r in 0..pieces.len() {
        let mut i = 0;
        while i < pieces[r].len() {
            let x = pieces[r][i];
            let is_last = i + 1 == pieces[r].len();
            if x.moving() || x.t1 <= x.t0 || is_last {
                i += 1;
                continue;
            }
            let wait = x.t1 - x.t0;
            for cut in [wait, 0.5 * wait, 0.25 * wait, 0.125 * wait] {
                let saved = pieces[r].clone();
                pieces[r][i].t1 -= cut;
                for y in &mut pieces[r][i + 1..] {
                    y.t0 -= cut;
                    y.t1 -= cut;
                }
                let ends = segment_ends(p, pieces);
                if orderings_hold(p, &ends) && check_timeline(p, checker, pieces, x.t0).is_none() {
                    removed += 1;
                    break;
                }
                pieces[r] = saved;
            }
            i += 1;
        }
        // Zero-length waits left by full cuts.
        pieces[r].retain(|x| x.t1 > x.t0 || x.moving());
    }
    removed
}
