//! Safe-interval path planning (SIPP) for one robot on its own roadmaps, against the timed
//! paths of the robots ranked above it.
//!
//! A search state is (segment, roadmap vertex, safe interval): the time axis is cut into slots
//! of [`PriorityOptions::slot`] seconds, and a vertex's *safe intervals* are its maximal runs
//! of slots in which the robot can stand there without touching a robot ranked above it
//! (`safety.rs`); a state is the earliest arrival in one safe interval, which dominates every
//! later arrival in it. From a state the robot may wait (within the interval) and then cross
//! a roadmap edge at full speed into a safe interval of the neighbour; departures are tried
//! from the earliest one on, slot by slot. The heuristic is the robot's remaining time at full
//! speed with nobody else there (exact per segment, by Dijkstra over edge durations), so a
//! robot with nobody above it runs straight down its individual shortest path. The goal of a
//! segment that completes an action, or of one of its gates ([`Segment::gate`](crate::Segment::gate)), is entered no
//! earlier than the actions it waits for (≺: the state's *gate* time).
//! Robots not ranked above are not looked at: the priority tree (`tree.rs`) finds where they
//! meet and ranks them then.
//!
//! Where a robot may touch an object it does not hold (approach and retreat segments) it keeps
//! to its shortest path and does not wait, as the validator allows such a touch only for an
//! instant.

use super::ban::Ban;
use super::cache::{PairCache, RobotCache, WorldCache};
use super::cull::SlotDiscs;
use super::options::PriorityOptions;
use crate::check::CompositeChecker;
use crate::error::DrrtError;
use crate::leg::Leg;
use crate::plan::SearchStats;
use crate::problem::CompositeProblem;
use crate::timeline::{Piece, segment_ends};
use hcsp_core::Pose;
use prm::VertexId;
use std::collections::{BinaryHeap, HashMap};
use std::rc::Rc;

/// The robots a search is timed against: per robot its timed path (`pieces`), whether it is
/// ranked above (`planned`), its culling discs (`None` unless ranked above) and the id of its
/// plan (unique within one cache's lifetime).
pub(super) struct Above<'s> {
    pub(super) pieces: &'s [Vec<Piece>],
    pub(super) planned: &'s [bool],
    pub(super) discs: Vec<Option<Rc<SlotDiscs>>>,
    pub(super) ids: &'s [u64],
}

/// A SIPP state (checked): robot in segment `k` at vertex `v`, arrived at `t` in a safe
/// interval of that vertex that lasts `until`, from `parent` (departing it at `depart`).
#[derive(Clone, Copy, Debug)]
struct State {
    k: usize,
    v: VertexId,
    t: f64,
    /// End of the safe interval (s): the latest departure.
    until: f64,
    parent: u32,
    depart: f64,
}

/// A successor not checked yet: from state `parent` over the edge to `u`, which puts the robot
/// at (`next_segment`, `next_vertex`) (the next segment's start if `u` is the goal), departing
/// at `depart`, the move lasting `duration`; `tries` departures of it collided before.
#[derive(Clone, Copy, Debug)]
struct Cand {
    parent: u32,
    u: VertexId,
    /// Whether prm validated the edge (robot against the scene, the action's obstacles and
    /// itself): then only the robots are checked.
    validated: bool,
    next_segment: usize,
    next_vertex: VertexId,
    duration: f64,
    depart: f64,
    tries: usize,
}

/// Open-list entry: a min-heap by `f`, then first in.
#[derive(Clone, Copy, PartialEq)]
struct Open {
    /// Departure plus move plus the heuristic from where it arrives.
    f: f64,
    /// Insertion number (the tie-break: first in, first out).
    seq: u64,
    /// Index of the candidate in the search's candidate list.
    cand: u32,
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.f.total_cmp(&self.f).then(o.seq.cmp(&self.seq))
    }
}

/// One robot's SIPP search against the robots planned before it.
pub(super) struct RobotSearch<'s, 'a> {
    pub(super) p: &'s CompositeProblem<'a>,
    pub(super) checker: &'s mut CompositeChecker,
    /// Timed paths of the planned robots (empty for the others).
    pub(super) frozen: &'s [Vec<Piece>],
    pub(super) planned: &'s [bool],
    pub(super) r: usize,
    pub(super) options: &'s PriorityOptions,
    /// Releases by planned robots: (time, object slot, pose index), by time.
    pub(super) releases: Vec<(f64, usize, u32)>,
    /// Piece boundaries of the planned robots, sorted.
    pub(super) boundaries: Vec<f64>,
    /// Slots with planned robots moving: `0..horizon`; from slot `horizon` on all stand still.
    pub(super) horizon: usize,
    /// Per planned robot (`None` for the others): its culling disc per time slot.
    pub(super) discs: Vec<Option<Rc<SlotDiscs>>>,
    /// Per segment: time (s) to its goal at full speed, per vertex.
    pub(super) to_go: Vec<&'s [f64]>,
    /// Per segment: time (s) from its start through all later segments' goals.
    pub(super) tail: Vec<f64>,
    /// Per segment: the time its goal may be reached from (≺), `NaN` if it waits for a robot
    /// not planned yet.
    pub(super) gate: Vec<f64>,
    /// Safe intervals per (segment, vertex): (from, until) in seconds, `until` infinite last.
    pub(super) intervals: HashMap<(usize, VertexId), Vec<(f64, f64)>>,
    /// World verdicts of this robot's edges, shared between its searches.
    pub(super) world: &'s mut WorldCache,
    /// This robot's verdicts against single robots ranked above, shared between its searches.
    pub(super) pairs: &'s mut PairCache,
    /// Per robot: the id of its plan (names it in `pairs`).
    pub(super) ids: &'s [u64],
    /// The segments planned, and when the robot sets off on the first.
    pub(super) range: std::ops::Range<usize>,
    pub(super) t0: f64,
    /// Where on the first segment's roadmap the robot sets off, if not at its start (a robot
    /// of the synchronous baseline that stepped aside along it, `sync/aside.rs`).
    pub(super) from: Option<prm::VertexId>,
    /// The robots that move in time: the planned ones (not this one).
    pub(super) dynamic: Vec<bool>,
    pub(super) legs: Vec<Leg>,
    /// Scratch mask: the one robot a check is against.
    pub(super) one: Vec<bool>,
    /// Forward-kinematics scratch for culling discs.
    pub(super) fk: Vec<Pose>,
    /// Edges found touching the world between prm's samples: never taken.
    pub(super) banned: &'s [Ban],
}

impl<'s, 'a> RobotSearch<'s, 'a> {
    /// The search for robot `r`'s segments `range`, from time `t0` on (`0..n` from 0 for the
    /// whole track), against the robots `above` ranks above it; the others are ignored.
    /// `above.pieces[r]` is not looked at.
    #[allow(clippy::too_many_arguments)] // one search's inputs, all needed
    pub(super) fn new(
        p: &'s CompositeProblem<'a>,
        checker: &'s mut CompositeChecker,
        above: Above<'s>,
        cache: &'s mut RobotCache,
        r: usize,
        range: std::ops::Range<usize>,
        t0: f64,
        options: &'s PriorityOptions,
    ) -> Self {
        let Above {
            pieces: frozen,
            planned,
            discs,
            ids,
        } = above;
        let nr = p.robots.len();
        let mut releases = Vec::new();
        let mut boundaries = Vec::new();
        for s in (0..nr).filter(|&s| planned[s] && s != r) {
            for x in &frozen[s] {
                boundaries.extend([x.t0, x.t1]);
                if x.arrives
                    && let Some((slot, pose)) = p.releases[s].get(x.segment).copied().flatten()
                {
                    releases.push((x.t1, slot, pose));
                }
            }
        }
        releases.sort_by(|a, b| a.0.total_cmp(&b.0));
        boundaries.sort_by(f64::total_cmp);
        boundaries.dedup();
        let end = boundaries.last().copied().unwrap_or(0.0);
        let tau = options.slot;
        let horizon = (end / tau).ceil() as usize;
        let track = &p.robots[r];
        let to_go: Vec<&[f64]> = (0..track.segments.len())
            .map(|k| p.time_to_go(r, k))
            .collect();
        let mut tail = vec![0.0; track.segments.len() + 1];
        for k in range.clone().rev() {
            tail[k] = to_go[k][track.segments[k].start.index()] + tail[k + 1];
        }
        let ends = segment_ends(p, frozen);
        // NaN where an action waited for is not planned yet (or never completes).
        let gate = (0..track.segments.len())
            .map(|k| {
                if !range.contains(&k) {
                    return 0.0;
                }
                let mut g: f64 = 0.0;
                for &(rb, kb) in &p.waits_for[r][k] {
                    // An earlier segment of its own: the sequence already orders it.
                    if rb == r && kb < k {
                        continue;
                    }
                    let e = if planned[rb] && rb != r {
                        ends[rb][kb]
                    } else {
                        f64::NAN
                    };
                    g = if e.is_nan() { f64::NAN } else { g.max(e) };
                    if g.is_nan() {
                        break;
                    }
                }
                g
            })
            .collect();
        Self {
            p,
            checker,
            frozen,
            planned,
            r,
            options,
            releases,
            boundaries,
            horizon,
            discs,
            to_go,
            tail,
            gate,
            intervals: HashMap::new(),
            world: &mut cache.world,
            pairs: &mut cache.pairs,
            ids,
            range,
            t0,
            from: None,
            dynamic: (0..nr).map(|s| s != r && planned[s]).collect(),
            legs: Vec::with_capacity(nr),
            one: Vec::with_capacity(nr),
            fk: Vec::new(),
            banned: &[],
        }
    }

    /// The robot's timed path, or `None` if the search found none within its limits.
    ///
    /// Lazy SIPP: a successor enters the open list unchecked, with its earliest departure;
    /// when it comes out, its arrival is placed in a safe interval of the target and the move
    /// is checked. A move that collides comes back with the departure one slot later (at most
    /// [`PriorityOptions::max_departures`] times); a successor in one interval also brings in
    /// the same move into the target's next interval, so that long waits are found without
    /// trying every slot in between.
    pub(super) fn run(&mut self, stats: &mut SearchStats) -> Result<Option<Vec<Piece>>, DrrtError> {
        let p = self.p;
        let r = self.r;
        let track = &p.robots[r];
        let (k0, nk, t0) = (self.range.start, self.range.end, self.t0);
        if k0 >= nk {
            return Ok(Some(Vec::new()));
        }
        if self.gate.iter().any(|g| g.is_nan()) {
            return Ok(None);
        }
        let start = self.from.unwrap_or(track.segments[k0].start);
        let first = self.intervals_of(k0, start);
        let Some(j0) = first.iter().position(|iv| iv.0 <= t0 && t0 < iv.1) else {
            return Ok(None);
        };
        let mut states = vec![State {
            k: k0,
            v: start,
            t: t0,
            until: first[j0].1,
            parent: u32::MAX,
            depart: t0,
        }];
        let mut closed: HashMap<(usize, VertexId, usize), u32> = HashMap::new();
        closed.insert((k0, start, j0), 0);
        let mut cands: Vec<Cand> = Vec::new();
        let mut open = BinaryHeap::new();
        let mut seq = 0_u64;
        let mut expansions = 0_usize;
        let mut newest = Some(0_u32);
        loop {
            // Expand the state verified last: its successors enter unchecked.
            if let Some(n) = newest.take() {
                let s = states[n as usize];
                let seg = &track.segments[s.k];
                if s.k + 1 == nk && s.v == seg.goal && s.until.is_infinite() {
                    stats.counters.iterations += expansions as u64;
                    stats.counters.tree_vertices += states.len() as u64;
                    return Ok(Some(self.pieces(&states, n)));
                }
                expansions += 1;
                if expansions > self.options.max_expansions {
                    stats.counters.iterations += expansions as u64;
                    return Ok(self.stop_before_optional(&states));
                }
                if expansions.is_multiple_of(64) && self.options.deadline.passed() {
                    return Err(DrrtError::TimeLimit {
                        iterations: expansions,
                        nodes: states.len(),
                    });
                }
                let mut next: Vec<(VertexId, bool)> = Vec::new();
                seg.for_each_neighbor(s.v, |u, _, _, state| {
                    if u != s.v {
                        next.push((u, state == prm::EdgeState::Free));
                    }
                });
                // Where it may touch an object it does not hold (approach, retreat), the robot
                // keeps to its shortest path: roadmap edges there are checked without that
                // object, which the validator allows only for an instant.
                if !seg.exempt.is_empty() {
                    let to_go = self.to_go[s.k];
                    let qv = seg.config(s.v);
                    let cost = |u: VertexId| p.duration(r, &qv, &seg.config(u)) + to_go[u.index()];
                    next = next
                        .iter()
                        .copied()
                        .min_by(|a, b| cost(a.0).total_cmp(&cost(b.0)).then(a.0.cmp(&b.0)))
                        .into_iter()
                        .collect();
                }
                for (u, validated) in next {
                    let d = p.duration(r, &seg.config(s.v), &seg.config(u));
                    let arrives = u == seg.goal;
                    let mut depart = s.t;
                    if arrives && seg.waits() {
                        depart = depart.max(self.gate[s.k] - d);
                    }
                    if depart > s.until {
                        continue;
                    }
                    let (k2, v2) = if arrives && s.k + 1 < nk {
                        (s.k + 1, track.segments[s.k + 1].start)
                    } else {
                        (s.k, u)
                    };
                    cands.push(Cand {
                        parent: n,
                        u,
                        validated,
                        next_segment: k2,
                        next_vertex: v2,
                        duration: d,
                        depart,
                        tries: 0,
                    });
                    seq += 1;
                    let f = depart + d + self.h(k2, v2);
                    open.push(Open {
                        f,
                        seq,
                        cand: (cands.len() - 1) as u32,
                    });
                }
            }
            let Some(Open { cand: ci, .. }) = open.pop() else {
                break;
            };
            let c = cands[ci as usize];
            let s = states[c.parent as usize];
            let t = c.depart + c.duration;
            let ivs = self.intervals_of(c.next_segment, c.next_vertex);
            // The target's interval the arrival falls in, else the move into the next one.
            let Some(j) = ivs.iter().position(|iv| iv.1 > t) else {
                continue;
            };
            let h = self.h(c.next_segment, c.next_vertex);
            let max_departures = self.options.max_departures;
            let mut later =
                |depart: f64, tries: usize, cands: &mut Vec<Cand>, open: &mut BinaryHeap<Open>| {
                    if depart <= s.until && tries <= max_departures {
                        cands.push(Cand { depart, tries, ..c });
                        seq += 1;
                        let f = depart + c.duration + h;
                        open.push(Open {
                            f,
                            seq,
                            cand: (cands.len() - 1) as u32,
                        });
                    }
                };
            if ivs[j].0 > t {
                later(ivs[j].0 - c.duration, c.tries, &mut cands, &mut open);
                continue;
            }
            // Into the next interval too (from the same state, waiting longer).
            if let Some(&(from, _)) = ivs.get(j + 1) {
                later(from - c.duration, 0, &mut cands, &mut open);
            }
            if closed.contains_key(&(c.next_segment, c.next_vertex, j)) {
                continue;
            }
            let seg = &track.segments[s.k];
            let piece = Piece {
                t0: c.depart,
                t1: t,
                segment: s.k,
                from: seg.config(s.v),
                to: seg.config(c.u),
                arrives: c.u == seg.goal,
            };
            let slot = self.options.slot;
            if !self.move_free(s.k, s.v, c.u, &piece, c.validated) {
                later(c.depart + slot, c.tries + 1, &mut cands, &mut open);
                continue;
            }
            states.push(State {
                k: c.next_segment,
                v: c.next_vertex,
                t,
                until: if self.may_wait(c.next_segment, c.next_vertex) {
                    ivs[j].1
                } else {
                    t
                },
                parent: c.parent,
                depart: c.depart,
            });
            let m = (states.len() - 1) as u32;
            closed.insert((c.next_segment, c.next_vertex, j), m);
            newest = Some(m);
        }
        stats.counters.iterations += expansions as u64;
        Ok(self.stop_before_optional(&states))
    }

    /// When the search found no timed path and the robot's last segment is optional
    /// ([`Segment::optional`]): the path to the earliest state found at that segment's start
    /// with a safe interval that never ends, the robot stopping there for good. `None` else.
    fn stop_before_optional(&self, states: &[State]) -> Option<Vec<Piece>> {
        let track = &self.p.robots[self.r];
        let last = self.range.end.checked_sub(1)?;
        let seg = track.segments.get(last)?;
        if !(seg.optional && last + 1 == track.segments.len() && !seg.completes) {
            return None;
        }
        let n = states
            .iter()
            .enumerate()
            .filter(|(_, s)| s.k == last && s.v == seg.start && s.until.is_infinite())
            .min_by(|a, b| a.1.t.total_cmp(&b.1.t).then(a.0.cmp(&b.0)))?
            .0;
        Some(self.pieces(states, n as u32))
    }

    /// Whether the robot may wait at vertex `v` of segment `k`. Not where it may touch an
    /// object it does not hold: inside a segment that may touch one (an approach or a retreat,
    /// [`Segment::exempting`](crate::Segment::exempting)), except at the start of one that
    /// does not begin where an object was just put down. The validator allows such a touch only
    /// for an instant around the grasp or release.
    fn may_wait(&self, k: usize, v: VertexId) -> bool {
        let seg = &self.p.robots[self.r].segments[k];
        let after_release = k > 0 && self.p.releases[self.r][k - 1].is_some();
        seg.exempt.is_empty() || (v == seg.start && !after_release)
    }

    /// Remaining time at full speed, nobody else there.
    fn h(&self, k: usize, v: VertexId) -> f64 {
        self.to_go[k][v.index()] + self.tail[k + 1]
    }

    /// The timed pieces of the path to state `n`.
    fn pieces(&self, states: &[State], n: u32) -> Vec<Piece> {
        let track = &self.p.robots[self.r];
        let mut chain = Vec::new();
        let mut i = n;
        while i != u32::MAX {
            chain.push(i);
            i = states[i as usize].parent;
        }
        chain.reverse();
        let mut out = Vec::new();
        for w in chain.windows(2) {
            let (a, b) = (states[w[0] as usize], states[w[1] as usize]);
            let seg = &track.segments[a.k];
            let qa = seg.config(a.v);
            if b.depart > a.t {
                out.push(Piece {
                    t0: a.t,
                    t1: b.depart,
                    segment: a.k,
                    from: qa,
                    to: qa,
                    arrives: false,
                });
            }
            let arrived = b.k != a.k || (b.k + 1 == self.range.end && b.v == seg.goal);
            let qb = if b.k != a.k {
                seg.config(seg.goal)
            } else {
                seg.config(b.v)
            };
            out.push(Piece {
                t0: b.depart,
                t1: b.t,
                segment: a.k,
                from: qa,
                to: qb,
                arrives: arrived,
            });
        }
        out
    }
}
