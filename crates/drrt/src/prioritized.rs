//! Prioritized planning: the asynchronous plan robot by robot, each one timed against the
//! robots planned before it, by safe-interval path planning (SIPP) on its own roadmaps.
//!
//! The composite search ([`plan`](crate::plan)) returns the first composite path it finds, and
//! in it who goes first where two robots meet is whatever the tree happened to grow. Here the
//! robots are planned one after another in a *priority order* that respects ≺ (a robot comes
//! after every robot whose actions it waits for): the first robot takes its fastest path
//! through all its segments; each later robot takes its fastest path through *space and time*
//! that stays clear of the robots planned before it (their timed paths, then where they stay
//! when done) and of the robots not planned yet (at their starts), and that reaches the goal of
//! a segment that completes an action no earlier than the actions it waits for (≺). Time stays
//! implicit: a robot waits only where another robot or an ordering makes it.
//!
//! Per robot the search is SIPP over (segment, roadmap vertex, safe interval): the time axis is
//! cut into slots of [`PriorityOptions::slot`] seconds, and a vertex's *safe intervals* are its
//! maximal runs of slots in which the robot can stand there without touching a robot planned
//! before; a search state is the earliest arrival in one safe interval, which dominates every
//! later arrival in it. From a state the robot may wait (within the interval) and then cross a
//! roadmap edge at full speed into a safe interval of the neighbour; departures are tried from
//! the earliest one on, slot by slot. The heuristic is the robot's remaining time at full speed
//! with nobody else there (exact per segment, by Dijkstra over edge durations), so the first
//! robot's search runs straight down its individual shortest path. Robot–robot checks use
//! [`CompositeChecker::check_against`] with the wider clearance `PRIORITY_MARGIN` (5 cm instead
//! of the composite search's 5 mm, so a tenth of the samples: these checks are most of the
//! work), culled by discs that contain each robot over each slot; a robot's checks against the
//! world and the robots not planned yet are cached per edge and object layout. Where a robot
//! may touch an object it does not hold (approach and retreat segments) it keeps to its
//! shortest path and does not wait, as the validator allows such a touch only for an instant.
//!
//! Every priority order that ≺ allows is tried, up to [`PriorityOptions::max_orders`] (robot
//! plans shared between orders with the same prefix), and the order with the shortest makespan
//! wins; its whole timeline is checked once more from the start (a robot planned later may have
//! placed an object where an earlier one passes), then re-timed like the composite search's.
//! That check and the re-timing also look at the world at every 240 Hz instant, the instants
//! the validator samples: prm validated the roadmap edges at its own resolution, and a touch
//! shorter than that can fall on a validator instant and on none of prm's samples. An edge
//! found touching that way is banned and the order is planned again from the robot that took
//! it (at most `MAX_REPAIRS` times; [`SearchStats::repairs`](crate::SearchStats::repairs)),
//! and at most `MAX_SAME_CONTACT` times in a row for the same two bodies before the next
//! order is tried.
//! When no order works (a robot would have to get out of the way of one planned after it) the
//! caller falls back on the composite search. Deterministic: no randomness, fixed tie-breaks.

use crate::check::{CompositeChecker, Leg};
use crate::error::DrrtError;
use crate::plan::{CompositePlan, SearchStats, assemble};
use crate::problem::{CompositeProblem, dijkstra_by};
use crate::shortcut::shortcut;
use crate::timeline::{Piece, check_timeline, resting_leg, segment_ends};
use geom::{Body, Contact};
use hcsp_core::{Pose, RobotConfig, RobotId};
use prm::VertexId;
use std::collections::{BinaryHeap, HashMap};
use std::time::Instant;

/// Limits of the prioritized search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PriorityOptions {
    /// Wall-clock deadline ([`DrrtError::TimeLimit`]).
    pub deadline: Option<Instant>,
    /// Priority orders tried at most (in lexicographic order of the robots' indices among the
    /// orders ≺ allows).
    pub max_orders: usize,
    /// SIPP states expanded per robot and order before that order is given up.
    pub max_expansions: usize,
    /// Length (s) of a time slot: the resolution of safe intervals and of departure times.
    pub slot: f64,
    /// Departures tried per (state, neighbour interval) before the next interval is tried.
    pub max_departures: usize,
    /// Whether to shortcut the winning plan afterwards, as the composite search does.
    pub retime: bool,
}

impl Default for PriorityOptions {
    /// Every order up to 6 (all orders of three robots), 20 000 expansions per robot, 0.5 s
    /// slots, 20 departures (10 s) per neighbour interval, re-timed, no deadline. (On Fig. 1
    /// seeds 2, 9 and 13, 0.5 s slots planned 25–33 % faster than 0.25 s slots, with makespans
    /// within 0.6 %.)
    fn default() -> Self {
        Self {
            deadline: None,
            max_orders: 6,
            max_expansions: 20_000,
            slot: 0.5,
            max_departures: 20,
            retime: true,
        }
    }
}

/// Gap (m) added to the sum of two culling discs.
const DISC_GAP: f64 = 0.02;

/// The robots in every priority order that ≺ allows (each robot after the robots it waits
/// for), lexicographically, at most `max`.
fn priority_orders(p: &CompositeProblem, max: usize) -> Vec<Vec<usize>> {
    let nr = p.robots.len();
    let waits_on = |r: usize, s: usize| {
        p.waits_for[r]
            .iter()
            .any(|befores| befores.iter().any(|&(rb, _)| rb == s))
    };
    let mut out = Vec::new();
    let mut order = Vec::with_capacity(nr);
    let mut used = vec![false; nr];
    fn extend(
        nr: usize,
        waits_on: &dyn Fn(usize, usize) -> bool,
        order: &mut Vec<usize>,
        used: &mut [bool],
        out: &mut Vec<Vec<usize>>,
        max: usize,
    ) {
        if out.len() >= max {
            return;
        }
        if order.len() == nr {
            out.push(order.clone());
            return;
        }
        for r in 0..nr {
            if used[r] || (0..nr).any(|s| s != r && !used[s] && waits_on(r, s)) {
                continue;
            }
            used[r] = true;
            order.push(r);
            extend(nr, waits_on, order, used, out, max);
            order.pop();
            used[r] = false;
        }
    }
    extend(nr, &waits_on, &mut order, &mut used, &mut out, max);
    out
}

/// The prioritized plan: see the module docs. Fails with [`DrrtError::NoPriorityOrder`] when
/// ≺ makes robots wait for each other both ways, [`DrrtError::PriorityFailed`] when in every
/// order some robot found no timed path, [`DrrtError::PriorityRejected`] when every order's
/// plan failed the final check, [`DrrtError::TimeLimit`] at the deadline.
pub fn prioritized(
    problem: &CompositeProblem,
    options: &PriorityOptions,
) -> Result<CompositePlan, DrrtError> {
    let started = Instant::now();
    let mut checker = CompositeChecker::new(problem);
    let mut stats = SearchStats::default();
    let pieces = timed_paths(problem, options, &mut checker, &mut stats)?;
    stats.config_checks = checker.checks;
    stats.geom_queries = checker.queries();
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(assemble(problem, &pieces, stats))
}

/// Repairs allowed per call: each bans one roadmap edge that the dense final check found
/// touching the world between prm's samples, and re-plans the robot that used it and those
/// planned after it.
const MAX_REPAIRS: usize = 16;

/// Repairs of one order for contacts between the same two bodies before that order is given
/// up. Where a held object brushes a neighbouring object near a tight placement, the roadmap
/// often has many similar edges that all touch it (Fig. 1 seed 8: four repairs of r2 carrying
/// m2 past m3, 1.2 s each); another priority order may let the robot wait until the neighbour
/// has been taken away.
const MAX_SAME_CONTACT: usize = 2;

/// A roadmap edge a robot may not take: (robot, segment, one end, the other end).
type Ban = (usize, usize, RobotConfig, RobotConfig);

/// The edge robot `r`'s timed path was on at time `t`, if it was moving along one.
fn edge_at(pieces: &[Piece], r: usize, t: f64) -> Option<Ban> {
    pieces
        .iter()
        .find(|x| x.moving() && x.t0 <= t && t <= x.t1)
        .map(|x| (r, x.segment, x.from, x.to))
}

/// The robot a contact is about (its link or what it holds), if any.
fn robot_of(p: &CompositeProblem, c: &Contact) -> Option<usize> {
    [c.a, c.b].into_iter().find_map(|body| match body {
        Body::Link { robot, .. } | Body::Held { robot, .. } => {
            p.robots.iter().position(|t| t.robot == robot)
        }
        Body::Fixed(_) | Body::Movable(_) => None,
    })
}

/// [`prioritized`]'s timed paths (re-timed if asked).
///
/// Each order's plan is re-checked from t = 0 with every robot placed, and densely against
/// the world: at the 240 Hz instants the validator samples as well as at prm's resolution.
/// A contact there on a robot's roadmap edge (prm's samples passed it, but it touches
/// between them) bans that edge, and the order is planned again from that robot on. A contact
/// between two robots, which the search's own checks should have excluded but was seen on
/// Fig. 1 (seeds 2 and 6, two bases), is treated the same way: the edge of the first robot it
/// names is banned.
fn timed_paths(
    p: &CompositeProblem,
    options: &PriorityOptions,
    checker: &mut CompositeChecker,
    stats: &mut SearchStats,
) -> Result<Vec<Vec<Piece>>, DrrtError> {
    let nr = p.robots.len();
    let orders = priority_orders(p, options.max_orders.max(1));
    if orders.is_empty() {
        return Err(DrrtError::NoPriorityOrder);
    }
    // Robot plans by the order prefix that ends with them (`None`: failed).
    let mut memo: HashMap<Vec<usize>, Option<Vec<Piece>>> = HashMap::new();
    let mut best: Option<(f64, Vec<Vec<Piece>>)> = None;
    let mut blocked: Option<usize> = None;
    let mut banned: Vec<Ban> = Vec::new();
    let mut rejected: Option<(f64, Contact)> = None;
    // The last repair's order and contact bodies, and how many repairs in a row had them.
    let mut same: Option<(usize, (Body, Body), usize)> = None;
    let mut o = 0;
    'orders: while o < orders.len() {
        let order = &orders[o];
        let mut pieces: Vec<Vec<Piece>> = vec![Vec::new(); nr];
        let mut planned = vec![false; nr];
        let mut failed = false;
        for (i, &r) in order.iter().enumerate() {
            let key = order[..=i].to_vec();
            let plan = match memo.get(&key) {
                Some(x) => x.clone(),
                None => {
                    let whole = 0..p.robots[r].segments.len();
                    let mut robot =
                        RobotSearch::new(p, checker, &pieces, &planned, r, whole, 0.0, options);
                    robot.banned = &banned;
                    robot.checker.coarse = true;
                    let x = robot.run(stats);
                    robot.checker.coarse = false;
                    let x = match x {
                        Ok(x) => x,
                        // Out of time with a plan in hand: the best so far.
                        Err(DrrtError::TimeLimit { .. }) if best.is_some() => break 'orders,
                        Err(e) => return Err(e),
                    };
                    memo.insert(key, x.clone());
                    x
                }
            };
            match plan {
                Some(x) => {
                    pieces[r] = x;
                    planned[r] = true;
                }
                None => {
                    blocked.get_or_insert(r);
                    failed = true;
                    break;
                }
            }
        }
        o += 1;
        if failed {
            continue;
        }
        let makespan = pieces.iter().flatten().map(|x| x.t1).fold(0.0, f64::max);
        if best.as_ref().is_some_and(|(m, _)| *m <= makespan) {
            continue;
        }
        // Objects placed by robots planned later may lie where earlier ones pass.
        checker.dense = true;
        let hit = check_timeline(p, checker, &pieces, 0.0);
        checker.dense = false;
        let Some((t, contact)) = hit else {
            best = Some((makespan, pieces));
            continue;
        };
        rejected = Some((t, contact));
        let ban = robot_of(p, &contact)
            .and_then(|r| edge_at(&pieces[r], r, t))
            .filter(|b| !banned.contains(b));
        let bodies = (contact.a, contact.b);
        let repeats = match same {
            Some((order, b, n)) if order == o - 1 && b == bodies => n,
            _ => 0,
        };
        if let Some(ban) = ban
            .filter(|_| stats.repairs < MAX_REPAIRS as u64)
            .filter(|_| repeats < MAX_SAME_CONTACT)
        {
            same = Some((o - 1, bodies, repeats + 1));
            // The same order again: what was planned before the robot stays.
            stats.repairs += 1;
            memo.retain(|prefix, _| !prefix.contains(&ban.0));
            banned.push(ban);
            o -= 1;
        }
    }
    let Some((_, mut pieces)) = best else {
        return Err(match (blocked, rejected) {
            (None, Some((time, contact))) => DrrtError::PriorityRejected {
                orders: orders.len(),
                time,
                contact,
            },
            _ => DrrtError::PriorityFailed {
                robot: blocked.map_or(RobotId::new(0), |r| p.robots[r].robot),
                orders: orders.len(),
            },
        });
    };
    stats.prioritized = true;
    // Straighter stretches only (each saving passed on at once where the plan allows):
    // the waits are already as short as the slots allow, and shortening them one by one
    // re-checks the whole rest of the plan each time. Densely, as the plan was accepted.
    if options.retime {
        checker.dense = true;
        stats.shortcuts = shortcut(p, checker, &mut pieces, options.deadline);
        checker.dense = false;
    }
    Ok(pieces)
}

/// Robot `r`'s timed path through its segments `range` from time `t0` on, against every other
/// robot's timed path in `pieces` (they stand where their paths end): the synchronous
/// baseline's planning within a phase. `None` if the search found none within its limits.
#[allow(clippy::too_many_arguments)] // one search's inputs, all needed
pub(crate) fn plan_range(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &[Vec<Piece>],
    r: usize,
    range: std::ops::Range<usize>,
    t0: f64,
    options: &PriorityOptions,
    stats: &mut SearchStats,
) -> Result<Option<Vec<Piece>>, DrrtError> {
    let planned = vec![true; p.robots.len()];
    checker.coarse = true;
    let found = RobotSearch::new(p, checker, pieces, &planned, r, range, t0, options).run(stats);
    checker.coarse = false;
    found
}

/// A disc in the plane that contains a robot over some time: centre, radius.
#[derive(Clone, Copy, Debug)]
struct Disc {
    c: [f64; 2],
    r: f64,
}

impl Disc {
    /// The disc of a robot (culling radius `r`) whose base stays within the bounding box of
    /// `points`.
    fn around(points: impl Iterator<Item = [f64; 2]>, r: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in points {
            for i in 0..2 {
                lo[i] = lo[i].min(q[i]);
                hi[i] = hi[i].max(q[i]);
            }
        }
        let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        Self {
            c,
            r: r + 0.5 * (hi[0] - lo[0]).hypot(hi[1] - lo[1]),
        }
    }
    fn meets(&self, o: &Disc) -> bool {
        (self.c[0] - o.c[0]).hypot(self.c[1] - o.c[1]) <= self.r + o.r + DISC_GAP
    }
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
/// at (`k2`, `v2`) (the next segment's start if `u` is the goal), departing at `depart`, the
/// move lasting `d`; `tries` departures of it collided before.
#[derive(Clone, Copy, Debug)]
struct Cand {
    parent: u32,
    u: VertexId,
    /// Whether prm validated the edge (robot against the scene, the action's obstacles and
    /// itself): then only the robots are checked.
    validated: bool,
    k2: usize,
    v2: VertexId,
    d: f64,
    depart: f64,
    tries: usize,
}

/// Open-list entry: (f, insertion number, state index); a min-heap by f, then first in.
#[derive(Clone, Copy, PartialEq)]
struct Open(f64, u64, u32);
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// One robot's SIPP search against the robots planned before it.
struct RobotSearch<'s, 'a> {
    p: &'s CompositeProblem<'a>,
    checker: &'s mut CompositeChecker,
    /// Timed paths of the planned robots (empty for the others).
    frozen: &'s [Vec<Piece>],
    planned: &'s [bool],
    r: usize,
    options: &'s PriorityOptions,
    /// Releases by planned robots: (time, object slot, pose index), by time.
    releases: Vec<(f64, usize, u32)>,
    /// Piece boundaries of the planned robots, sorted.
    boundaries: Vec<f64>,
    /// Slots with planned robots moving: `0..horizon`; from slot `horizon` on all stand still.
    horizon: usize,
    /// Per other robot, per slot `0..=horizon`: a disc that contains it over the slot.
    discs: Vec<Vec<Disc>>,
    /// Per segment: time (s) to its goal at full speed, per vertex.
    to_go: Vec<Vec<f64>>,
    /// Per segment: time (s) from its start through all later segments' goals.
    tail: Vec<f64>,
    /// Per segment: the time its goal may be reached from (≺), `NaN` if it waits for a robot
    /// not planned yet.
    gate: Vec<f64>,
    /// Safe intervals per (segment, vertex): (from, until) in seconds, `until` infinite last.
    intervals: HashMap<(usize, VertexId), Vec<(f64, f64)>>,
    /// World verdicts of edges: (segment, from, to, objects) → free.
    world: HashMap<(usize, VertexId, VertexId, Vec<u32>), bool>,
    /// The segments planned, and when the robot sets off on the first.
    range: std::ops::Range<usize>,
    t0: f64,
    /// The robots that move in time: the planned ones (not this one).
    dynamic: Vec<bool>,
    /// The robots that stand still all along: not planned yet (not this one).
    still: Vec<bool>,
    legs: Vec<Leg>,
    /// Forward-kinematics scratch for culling discs.
    fk: Vec<Pose>,
    /// Edges found touching the world between prm's samples: never taken.
    banned: &'s [Ban],
}

impl<'s, 'a> RobotSearch<'s, 'a> {
    /// The search for robot `r`'s segments `range`, from time `t0` on (`0..n` from 0 for the
    /// whole track), against the robots `planned` marks (their timed paths in `frozen`; the
    /// others stand at their starts). `frozen[r]` is not looked at.
    #[allow(clippy::too_many_arguments)] // one search's inputs, all needed
    fn new(
        p: &'s CompositeProblem<'a>,
        checker: &'s mut CompositeChecker,
        frozen: &'s [Vec<Piece>],
        planned: &'s [bool],
        r: usize,
        range: std::ops::Range<usize>,
        t0: f64,
        options: &'s PriorityOptions,
    ) -> Self {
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
        // Discs from the robots' actual sweeps (forward kinematics at each stretch's start).
        let mut fk: Vec<Pose> = Vec::new();
        let discs = (0..nr)
            .map(|s| {
                let mut sweep_disc = |legs: &[Leg]| {
                    let (mut points, mut rad) = (Vec::with_capacity(2 * legs.len()), 0.0_f64);
                    for leg in legs {
                        fk.resize(p.robots[s].model.link_count(), Pose::identity());
                        p.robots[s].model.fk(&leg.from, &mut fk);
                        let sw = p.reach[s].sweep(leg, &fk);
                        points.extend([sw.from, sw.to]);
                        rad = rad.max(sw.radius);
                    }
                    Disc::around(points.into_iter(), rad)
                };
                if s == r || !planned[s] || frozen[s].is_empty() {
                    let q = frozen[s].last().map_or(p.robots[s].start, |x| x.to);
                    let d = sweep_disc(&[still_leg(q)]);
                    return vec![d; horizon + 1];
                }
                let ps = &frozen[s];
                (0..=horizon)
                    .map(|i| {
                        let (a, b) = (i as f64 * tau, (i + 1) as f64 * tau);
                        let legs: Vec<Leg> = if i == horizon {
                            vec![frozen_leg(p, ps, s, a, a)]
                        } else {
                            let lo = ps.partition_point(|x| x.t1 <= a);
                            let mut v: Vec<Leg> = ps[lo..]
                                .iter()
                                .take_while(|x| x.t0 < b)
                                .map(|x| {
                                    let (t0, t1) = (a.max(x.t0), b.min(x.t1));
                                    Leg {
                                        from: x.at(t0),
                                        to: x.at(t1),
                                        ..still_leg(x.from)
                                    }
                                })
                                .collect();
                            if v.is_empty() {
                                v.push(frozen_leg(p, ps, s, a, b));
                            }
                            v
                        };
                        sweep_disc(&legs)
                    })
                    .collect()
            })
            .collect();
        let track = &p.robots[r];
        let to_go: Vec<Vec<f64>> = track
            .segments
            .iter()
            .enumerate()
            .map(|(k, seg)| {
                if range.contains(&k) {
                    time_to_goal(p, r, seg)
                } else {
                    Vec::new()
                }
            })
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
            world: HashMap::new(),
            range,
            t0,
            dynamic: (0..nr).map(|s| s != r && planned[s]).collect(),
            still: (0..nr).map(|s| s != r && !planned[s]).collect(),
            legs: Vec::with_capacity(nr),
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
    fn run(&mut self, stats: &mut SearchStats) -> Result<Option<Vec<Piece>>, DrrtError> {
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
        let start = track.segments[k0].start;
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
                    stats.iterations += expansions as u64;
                    stats.tree_vertices += states.len() as u64;
                    return Ok(Some(self.pieces(&states, n)));
                }
                expansions += 1;
                if expansions > self.options.max_expansions {
                    stats.iterations += expansions as u64;
                    return Ok(self.stop_before_optional(&states));
                }
                if expansions.is_multiple_of(64)
                    && self.options.deadline.is_some_and(|d| Instant::now() >= d)
                {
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
                    let to_go = &self.to_go[s.k];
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
                    if arrives && seg.completes {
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
                        k2,
                        v2,
                        d,
                        depart,
                        tries: 0,
                    });
                    seq += 1;
                    let f = depart + d + self.h(k2, v2);
                    open.push(Open(f, seq, (cands.len() - 1) as u32));
                }
            }
            let Some(Open(_, _, ci)) = open.pop() else {
                break;
            };
            let c = cands[ci as usize];
            let s = states[c.parent as usize];
            let t = c.depart + c.d;
            let ivs = self.intervals_of(c.k2, c.v2);
            // The target's interval the arrival falls in, else the move into the next one.
            let Some(j) = ivs.iter().position(|iv| iv.1 > t) else {
                continue;
            };
            let h = self.h(c.k2, c.v2);
            let max_departures = self.options.max_departures;
            let mut later =
                |depart: f64, tries: usize, cands: &mut Vec<Cand>, open: &mut BinaryHeap<Open>| {
                    if depart <= s.until && tries <= max_departures {
                        cands.push(Cand { depart, tries, ..c });
                        seq += 1;
                        let f = depart + c.d + h;
                        open.push(Open(f, seq, (cands.len() - 1) as u32));
                    }
                };
            if ivs[j].0 > t {
                later(ivs[j].0 - c.d, c.tries, &mut cands, &mut open);
                continue;
            }
            // Into the next interval too (from the same state, waiting longer).
            if let Some(&(from, _)) = ivs.get(j + 1) {
                later(from - c.d, 0, &mut cands, &mut open);
            }
            if closed.contains_key(&(c.k2, c.v2, j)) {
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
                k: c.k2,
                v: c.v2,
                t,
                until: if self.may_wait(c.k2, c.v2) {
                    ivs[j].1
                } else {
                    t
                },
                parent: c.parent,
                depart: c.depart,
            });
            let m = (states.len() - 1) as u32;
            closed.insert((c.k2, c.v2, j), m);
            newest = Some(m);
        }
        stats.iterations += expansions as u64;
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

    /// The objects where they are at time `t` for the robot in segment `k`: the planned
    /// robots' releases by then, and this robot's own releases before segment `k`.
    fn objects_at(&self, k: usize, t: f64) -> Vec<u32> {
        let p = self.p;
        let mut objects = p.initial_objects.clone();
        for &(when, slot, pose) in &self.releases {
            if when > t {
                break;
            }
            objects[slot] = pose;
        }
        for j in 0..k {
            if let Some((slot, pose)) = p.releases[self.r][j] {
                objects[slot] = pose;
            }
        }
        objects
    }

    /// The objects as this robot's world check sees them at time `t`: where they are, and
    /// absent while a planned robot holds one (so that a verdict cached by this layout holds
    /// whenever it recurs).
    fn world_at(&self, k: usize, t: f64) -> Vec<u32> {
        let p = self.p;
        let mut objects = self.objects_at(k, t);
        for s in (0..p.robots.len()).filter(|&s| self.dynamic[s]) {
            let leg = frozen_leg(p, &self.frozen[s], s, t, t);
            if let Some(Some(slot)) = p.held_slot[s].get(leg.segment) {
                objects[*slot] = crate::problem::ABSENT;
            }
        }
        objects
    }

    /// Whether the robot's `piece` (in segment `k`) keeps clear of the planned robots, checked
    /// on each stretch between the planned robots' piece boundaries; with the world too if
    /// `world`.
    fn piece_free(&mut self, k: usize, piece: &Piece, world: bool) -> bool {
        let me = self.disc_of(piece);
        self.piece_free_in(k, piece, world, &me)
    }

    /// A disc that contains this robot along `piece`.
    fn disc_of(&mut self, piece: &Piece) -> Disc {
        let r = self.r;
        let leg = Leg {
            from: piece.from,
            to: piece.to,
            moving: piece.moving(),
            ..still_leg(piece.from)
        };
        self.fk
            .resize(self.p.robots[r].model.link_count(), Pose::identity());
        self.p.robots[r].model.fk(&piece.from, &mut self.fk);
        let sw = self.p.reach[r].sweep(&leg, &self.fk);
        Disc::around([sw.from, sw.to].into_iter(), sw.radius)
    }

    /// Whether any planned robot's disc meets `me` in a slot of `[t0, t1]`.
    fn near(&self, me: &Disc, t0: f64, t1: f64) -> bool {
        let tau = self.options.slot;
        let first = ((t0 / tau).floor() as usize).min(self.horizon);
        let last = ((t1 / tau).floor() as usize).min(self.horizon);
        (0..self.p.robots.len())
            .filter(|&s| self.dynamic[s])
            .any(|s| (first..=last).any(|i| self.discs[s][i].meets(me)))
    }

    /// [`piece_free`](Self::piece_free) with the robot's disc along the piece given.
    fn piece_free_in(&mut self, k: usize, piece: &Piece, world: bool, me: &Disc) -> bool {
        let (t0, t1) = (piece.t0, piece.t1);
        if !world && !self.near(me, t0, t1) {
            return true;
        }
        let cuts = self.cuts(t0, t1);
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b <= a && cuts.len() > 2 {
                continue;
            }
            let objects = self.objects_at(k, a);
            self.set_legs(k, piece, a, b);
            let dynamic = std::mem::take(&mut self.dynamic);
            let hit = self
                .checker
                .check_against(self.p, &self.legs, &objects, self.r, &dynamic, world);
            self.dynamic = dynamic;
            if hit.is_some() {
                return false;
            }
        }
        true
    }

    /// Whether crossing the edge `v → u` of segment `k` as `piece` is free: the world and the
    /// robots not planned yet (at their starts) once per edge and object layout (cached), the
    /// planned robots every time.
    fn move_free(
        &mut self,
        k: usize,
        v: VertexId,
        u: VertexId,
        piece: &Piece,
        validated: bool,
    ) -> bool {
        let r = self.r;
        if self.banned.iter().any(|b| {
            b.0 == r
                && b.1 == k
                && ((b.2 == piece.from && b.3 == piece.to)
                    || (b.2 == piece.to && b.3 == piece.from))
        }) {
            return false;
        }
        let (o0, o1) = (self.world_at(k, piece.t0), self.world_at(k, piece.t1));
        if o0 != o1 {
            // An object is placed or taken meanwhile: check the world stretch by stretch.
            return self.piece_free(k, piece, true);
        }
        let key = (k, v, u, o0);
        let world_free = match self.world.get(&key) {
            Some(&f) => f,
            None => {
                let f = self.world_only(k, piece, validated);
                self.world.insert(key, f);
                f
            }
        };
        world_free && self.piece_free(k, piece, false)
    }

    /// The robot's piece against the world and itself (unless prm `validated` the edge), and
    /// against the robots that stand still, with the objects as [`world_at`](Self::world_at)
    /// its start says.
    fn world_only(&mut self, k: usize, piece: &Piece, validated: bool) -> bool {
        let objects = self.world_at(k, piece.t0);
        self.set_legs(k, piece, piece.t0, piece.t1);
        // What the planned robots hold is already out of `objects`.
        for (s, leg) in self.legs.iter_mut().enumerate() {
            if self.dynamic[s] {
                leg.segment = usize::MAX;
            }
        }
        if !validated
            && self
                .checker
                .check_world_of(self.p, &self.legs, &objects, self.r)
                .is_some()
        {
            return false;
        }
        let still = std::mem::take(&mut self.still);
        let hit = self
            .checker
            .check_against(self.p, &self.legs, &objects, self.r, &still, false);
        self.still = still;
        hit.is_none()
    }

    /// Fills `self.legs` for the stretch `[a, b]`: this robot along `piece`, the planned robots
    /// along theirs, the others at their starts.
    fn set_legs(&mut self, k: usize, piece: &Piece, a: f64, b: f64) {
        let p = self.p;
        self.legs.clear();
        for s in 0..p.robots.len() {
            let leg = if s == self.r {
                let moving = piece.moving();
                Leg {
                    segment: k,
                    from: piece.at(a),
                    to: piece.at(b),
                    moving,
                    self_check: moving
                        && p.robots[s].segments[k].needs_self_check(prm::EdgeState::Unknown),
                    span: 1.0,
                }
            } else if self.planned[s] {
                frozen_leg(p, &self.frozen[s], s, a, b)
            } else {
                still_leg(p.robots[s].start)
            };
            self.legs.push(leg);
        }
    }

    /// `t0`, the planned robots' piece boundaries strictly between, `t1`: the stretches over
    /// which every robot moves linearly.
    fn cuts(&self, t0: f64, t1: f64) -> Vec<f64> {
        let lo = self.boundaries.partition_point(|&b| b <= t0);
        let hi = self.boundaries.partition_point(|&b| b < t1);
        std::iter::once(t0)
            .chain(self.boundaries[lo..hi].iter().copied())
            .chain(std::iter::once(t1))
            .collect()
    }

    /// Whether the robot's `piece` keeps clear of the robots `against` marks (no world),
    /// stretch by stretch between their piece boundaries.
    fn pair_free(&mut self, k: usize, piece: &Piece, against: &[bool]) -> bool {
        let (t0, t1) = (piece.t0, piece.t1);
        let cuts = self.cuts(t0, t1);
        let objects = self.objects_at(k, t0);
        for w in cuts.windows(2) {
            self.set_legs(k, piece, w[0], w[1]);
            if self
                .checker
                .check_against(self.p, &self.legs, &objects, self.r, against, false)
                .is_some()
            {
                return false;
            }
        }
        true
    }

    /// The safe intervals of vertex `v` of segment `k` (computed on first use).
    fn intervals_of(&mut self, k: usize, v: VertexId) -> Vec<(f64, f64)> {
        if let Some(x) = self.intervals.get(&(k, v)) {
            return x.clone();
        }

        let tau = self.options.slot;
        let q = self.p.robots[self.r].segments[k].config(v);
        let mut out: Vec<(f64, f64)> = Vec::new();
        let mut open: Option<f64> = None;
        // The robots not planned yet stand still: once.
        let stay = Piece {
            t0: 0.0,
            t1: tau,
            segment: k,
            from: q,
            to: q,
            arrives: false,
        };
        let objects = self.objects_at(k, 0.0);
        self.set_legs(k, &stay, 0.0, tau);
        let still = std::mem::take(&mut self.still);
        let hit = self
            .checker
            .check_against(self.p, &self.legs, &objects, self.r, &still, false);
        self.still = still;
        let slots = if hit.is_some() { 0 } else { self.horizon + 1 };
        let me = self.disc_of(&stay);
        let nr = self.p.robots.len();
        // A planned robot that stands still over a slot (waiting, or done) gives the same
        // verdict over all the slots of that wait: one check per wait.
        let mut waits: HashMap<(usize, usize), bool> = HashMap::new();
        let mut one = vec![false; nr];
        for i in 0..slots {
            let a = i as f64 * tau;
            let b = if i == self.horizon {
                a + tau
            } else {
                (i + 1) as f64 * tau
            };
            let stay = Piece {
                t0: a,
                t1: b,
                segment: k,
                from: q,
                to: q,
                arrives: false,
            };
            let mut safe = true;
            for s in 0..nr {
                if !self.dynamic[s] || !self.discs[s][i].meets(&me) {
                    continue;
                }
                let ps = &self.frozen[s];
                let at = ps.partition_point(|x| x.t1 <= a);
                let still = match ps.get(at) {
                    Some(x) if !x.moving() && x.t1 >= b => Some(at),
                    Some(_) => None,
                    None => Some(ps.len()),
                };
                if let Some(w) = still
                    && let Some(&verdict) = waits.get(&(s, w))
                {
                    safe = verdict;
                } else {
                    one.iter_mut().enumerate().for_each(|(o, x)| *x = o == s);
                    safe = self.pair_free(k, &stay, &one);
                    if let Some(w) = still {
                        waits.insert((s, w), safe);
                    }
                }
                if !safe {
                    break;
                }
            }
            match (safe, open) {
                (true, None) => open = Some(a),
                (false, Some(from)) => {
                    out.push((from, a));
                    open = None;
                }
                _ => {}
            }
        }
        if let Some(from) = open {
            out.push((from, f64::INFINITY));
        }
        self.intervals.insert((k, v), out.clone());
        out
    }
}

/// A planned robot's leg over `[a, b]` (within one of its pieces, or standing where it ended).
fn frozen_leg(p: &CompositeProblem, ps: &[Piece], s: usize, a: f64, b: f64) -> Leg {
    let i = ps.partition_point(|x| x.t1 <= a);
    match ps.get(i) {
        Some(x) => Leg {
            segment: x.segment,
            from: x.at(a),
            to: x.at(b),
            moving: x.moving(),
            self_check: false,
            span: 1.0,
        },
        None => resting_leg(p, ps, s),
    }
}

/// A leg that stays at `q` (segment 0; the caller sets what differs).
fn still_leg(q: RobotConfig) -> Leg {
    Leg {
        segment: 0,
        from: q,
        to: q,
        moving: false,
        self_check: false,
        span: 1.0,
    }
}

/// Per vertex of the segment's roadmap: the time (s) to its goal at full speed (Dijkstra over
/// edge durations, edges known blocked skipped).
fn time_to_goal(p: &CompositeProblem, r: usize, seg: &crate::Segment) -> Vec<f64> {
    dijkstra_by(seg, seg.goal, |v, u, _| {
        p.duration(r, &seg.config(v), &seg.config(u))
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may unwrap

    use super::*;
    use crate::timeline::tests::{contacts_at_240_hz, with_crossing};

    fn run(p: &CompositeProblem, retime: bool) -> Vec<Vec<Piece>> {
        let options = PriorityOptions {
            retime,
            ..PriorityOptions::default()
        };
        let mut checker = CompositeChecker::new(p);
        timed_paths(p, &options, &mut checker, &mut SearchStats::default()).unwrap()
    }

    fn end(pieces: &[Piece]) -> f64 {
        pieces.last().map_or(0.0, |x| x.t1)
    }

    /// Two robots whose lines cross: one of them drives at once and at full speed, the other
    /// waits at its start only as long as needed, and the plan is free at 240 Hz.
    #[test]
    fn one_robot_waits_for_the_other_where_their_lines_cross() {
        with_crossing(&[], |p| {
            for retime in [false, true] {
                let pieces = run(p, retime);
                let mut checker = CompositeChecker::new(p);
                assert!(check_timeline(p, &mut checker, &pieces, 0.0).is_none());
                assert_eq!(contacts_at_240_hz(p, &pieces), 0);
                // Alone: 3 m and 2.4 m at 0.5 m/s.
                let alone: Vec<f64> = (0..2)
                    .map(|r| {
                        let s = &p.robots[r].segments[0];
                        p.duration(r, &s.config(s.start), &s.config(s.goal))
                    })
                    .collect();
                assert!((alone[0] - 6.0).abs() < 1e-9 && (alone[1] - 4.8).abs() < 1e-9);
                let ends = [end(&pieces[0]), end(&pieces[1])];
                let straight = (0..2)
                    .filter(|&r| (ends[r] - alone[r]).abs() < 1e-9)
                    .count();
                assert_eq!(straight, 1, "one robot drives at once: {ends:?}");
                let waited = (0..2)
                    .find(|&r| (ends[r] - alone[r]).abs() >= 1e-9)
                    .unwrap();
                let wait = ends[waited] - alone[waited];
                // It waits, but far less than for the whole of the other robot's drive.
                assert!(wait > 0.0 && wait < alone[1 - waited], "{ends:?}");
                assert!(pieces[waited].iter().any(|x| !x.moving() && x.t1 > x.t0));
            }
        });
    }

    /// An ordering decides the priority order, and the robot that waits for the other reaches
    /// its goal after it.
    #[test]
    fn orderings_decide_the_priority_and_are_kept() {
        with_crossing(&[(1, 0)], |p| {
            assert_eq!(priority_orders(p, 6), vec![vec![1, 0]]);
            let pieces = run(p, true);
            let ends = segment_ends(p, &pieces);
            assert!(ends[0][0] >= ends[1][0], "{ends:?}");
            assert_eq!(contacts_at_240_hz(p, &pieces), 0);
        });
        with_crossing(&[], |p| {
            assert_eq!(priority_orders(p, 6), vec![vec![0, 1], vec![1, 0]]);
            assert_eq!(priority_orders(p, 1), vec![vec![0, 1]]);
        });
    }

    /// Robot 1 crosses robot 0's line, then would park exactly where robot 0 ends: with robot 0
    /// standing there for good no order has a timed path, unless the park may be left out
    /// ([`Segment::optional`]); then robot 1 stops where its crossing ends.
    #[test]
    fn an_optional_park_that_cannot_be_driven_is_left_out() {
        use crate::timeline::tests::LINES;
        use crate::{RobotTrack, Segment};
        use hcsp_core::{BasePose, RobotId};
        use prm::{BaseRoadmap, BaseSpace, Params};
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/crossing.ron");
        let sc = kin::Scenario::load(file).unwrap();
        let limits = |r: usize| sc.problem().robots[r].base_limits;
        let line = |r: usize, (s, g): (BasePose, BasePose)| {
            BaseRoadmap::new(
                BaseSpace::new(limits(r)),
                s,
                g,
                Params::default(),
                &mut |_: &BasePose| true,
            )
            .unwrap()
        };
        let maps = [line(0, LINES[0]), line(1, LINES[1])];
        let park = line(1, (LINES[1].1, LINES[0].1));
        for optional in [false, true] {
            let tracks = (0..2)
                .map(|r| {
                    let robot = RobotId::new(r);
                    let home = sc.problem().robot(robot).home;
                    let action = sc.problem().plan.sequence(robot)[0];
                    let mut segments = vec![Segment::base(&maps[r], home, action).completing()];
                    if r == 1 {
                        let seg = Segment::base(&park, home, action);
                        segments.push(if optional { seg.optional() } else { seg });
                    }
                    RobotTrack {
                        start: segments[0].config(segments[0].start),
                        ..RobotTrack::of_scenario(&sc, robot, segments)
                    }
                })
                .collect();
            let p = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[]).unwrap();
            let mut checker = CompositeChecker::new(&p);
            let out = timed_paths(
                &p,
                &PriorityOptions::default(),
                &mut checker,
                &mut SearchStats::default(),
            );
            if !optional {
                assert!(
                    matches!(out, Err(DrrtError::PriorityFailed { .. })),
                    "{out:?}"
                );
                continue;
            }
            let pieces = out.unwrap();
            assert!(
                pieces[1].iter().all(|x| x.segment == 0),
                "robot 1 never parks"
            );
            let last = pieces[1].last().unwrap();
            assert!(last.arrives && last.to == p.robots[1].segments[0].config(maps[1].goal()));
            assert_eq!(pieces[0].last().unwrap().to.base, LINES[0].1);
            assert_eq!(contacts_at_240_hz(&p, &pieces), 0);
        }
    }

    #[test]
    fn the_same_problem_gives_the_same_plan() {
        with_crossing(&[], |p| assert_eq!(run(p, true), run(p, true)));
    }
}
