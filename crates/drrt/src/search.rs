//! The multi-modal dRRT: a tree over composite vertices (per robot: segment, roadmap vertex) of
//! the implicit tensor-product roadmap, grown by a greedy expansion along each robot's shortest
//! path (dRRT*'s heuristic expansion) and by the dRRT oracle towards random composite samples.

use crate::check::CompositeChecker;
use crate::error::DrrtError;
use crate::leg::Leg;
use crate::plan::{CompositePlan, SearchStats, assemble};
use crate::problem::{CompositeProblem, Point};
use crate::shortcut::shortcut;
use crate::timeline::{pieces_of, shorten_waits};
use hcsp_core::Deadline;
use hcsp_core::RobotConfig;
use prm::{EdgeId, EdgeState, VertexId};
use rand::{Rng, RngExt};
use std::collections::{HashMap, HashSet};
use std::time::Instant;

/// Limits and switches of the composite search.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Iterations before giving up with [`DrrtError::IterationLimit`]. An iteration is one greedy
    /// attempt and, if it adds nothing, one random expansion.
    pub max_iterations: usize,
    /// Deadline (wall clock or stop flag: [`DrrtError::TimeLimit`]), checked every iteration. It only ever
    /// ends the search: within it, the plan is the one the work bounds give on any machine.
    pub deadline: Deadline,
    /// Whether to run the greedy expansion along the individual shortest paths (off: plain
    /// dRRT, for comparison).
    pub greedy: bool,
    /// Whether to optimise the found path's makespan: each robot's waits are shortened as far
    /// as the re-checked (collision, ordering) plan allows, so that robots do not wait for the
    /// slowest robot of every composite edge, and stretches of its path are replaced by
    /// straight motions where the other robots' timed paths allow it (see `shortcut.rs`).
    /// Deterministic; [`DrrtError::TimeLimit`] if the [`deadline`](Self::deadline) passes first.
    pub retime: bool,
}

impl Default for Options {
    /// 20 000 iterations, no deadline, greedy expansion and re-timing on.
    fn default() -> Self {
        Self {
            max_iterations: 20_000,
            deadline: Deadline::none(),
            greedy: true,
            retime: true,
        }
    }
}

/// Rounds of shortcuts and wait removal after the search (each round works on the last one's
/// result; later rounds find little).
const SHORTCUT_ROUNDS: usize = 2;

/// A robot's move on a composite edge: to a neighbouring vertex over an edge in a known state,
/// or stay.
type Move = Option<(VertexId, EdgeId, EdgeState)>;

/// Per-edge verdicts of the solo check (robot alone vs the fixed scene and itself).
const UNKNOWN: u8 = 0;
const FREE: u8 = 1;
const BLOCKED: u8 = 2;

/// The search tree: flat arrays, `stride` entries per vertex.
struct Tree {
    /// Per vertex, per robot: segment index, roadmap vertex index.
    states: Vec<u32>,
    /// Per vertex, per object slot: pose index (or ABSENT).
    objects: Vec<u32>,
    parent: Vec<u32>,
    /// Duration (s) of the edge from the parent.
    duration: Vec<f64>,
    index: HashMap<Box<[u32]>, u32>,
    /// Vertices by segment profile (per robot: segment index), for nearest-vertex queries among
    /// vertices in the same modes.
    buckets: HashMap<Box<[u32]>, Vec<u32>>,
    robots: usize,
    slots: usize,
}

impl Tree {
    fn len(&self) -> usize {
        self.parent.len()
    }
    fn state(&self, n: usize) -> &[u32] {
        &self.states[n * 2 * self.robots..(n + 1) * 2 * self.robots]
    }
    fn objects(&self, n: usize) -> &[u32] {
        &self.objects[n * self.slots..(n + 1) * self.slots]
    }
    fn push(&mut self, state: &[u32], objects: &[u32], parent: u32, duration: f64) -> u32 {
        let n = self.len() as u32;
        self.states.extend_from_slice(state);
        self.objects.extend_from_slice(objects);
        self.parent.push(parent);
        self.duration.push(duration);
        self.index.insert(state.into(), n);
        let profile: Box<[u32]> = state.iter().step_by(2).copied().collect();
        self.buckets.entry(profile).or_default().push(n);
        n
    }
}

/// Per-robot views of a composite state `[seg0, v0, seg1, v1, ...]`.
fn seg_of(state: &[u32], r: usize) -> usize {
    state[2 * r] as usize
}
fn vertex_of(state: &[u32], r: usize) -> VertexId {
    VertexId::new(state[2 * r + 1] as usize)
}

impl CompositeProblem<'_> {
    /// Robot `r` at (segment, vertex).
    pub(crate) fn config_at(&self, r: usize, seg: usize, v: VertexId) -> RobotConfig {
        match self.robots[r].segments.get(seg) {
            Some(s) => s.config(v),
            None => self.robots[r].start,
        }
    }

    /// Whether robot `r` has completed segment `k` in `state`.
    pub(crate) fn completed(&self, state: &[u32], r: usize, k: usize) -> bool {
        let seg = seg_of(state, r);
        seg > k
            || (seg == k
                && self.robots[r]
                    .segments
                    .get(k)
                    .is_some_and(|s| s.goal == vertex_of(state, r)))
    }

    /// Whether (segment `k`, vertex `v`) is the goal of robot `r`'s segment `k`.
    pub(crate) fn done_at(&self, r: usize, k: usize, v: VertexId) -> bool {
        self.robots[r].segments.get(k).is_some_and(|s| s.goal == v)
    }

    /// Whether robot `r` is done with all its segments.
    fn done(&self, state: &[u32], r: usize) -> bool {
        let n = self.robots[r].segments.len();
        n == 0 || self.completed(state, r, n - 1)
    }

    /// Whether robot `r` (in segment `k`) may move to `u`: not into the goal of a completing
    /// segment or a gate whose `before` actions are not completed yet.
    fn may_enter(&self, state: &[u32], r: usize, k: usize, u: VertexId) -> bool {
        let s = &self.robots[r].segments[k];
        !(s.waits() && u == s.goal)
            || self.waits_for[r][k]
                .iter()
                .all(|&(rb, kb)| self.completed(state, rb, kb))
    }
}

/// The composite search: a path for all robots through all their segments, collision-free
/// (robots, held objects, objects where they are at that moment, fixed scene) and respecting ≺.
/// Deterministic for a given `rng` state.
pub fn plan<R: Rng + ?Sized>(
    problem: &CompositeProblem,
    options: &Options,
    rng: &mut R,
) -> Result<CompositePlan, DrrtError> {
    let start_time = Instant::now();
    let p = problem;
    let nr = p.robots.len();
    let mut tree = Tree {
        states: Vec::new(),
        objects: Vec::new(),
        parent: Vec::new(),
        duration: Vec::new(),
        index: HashMap::new(),
        buckets: HashMap::new(),
        robots: nr,
        slots: p.movables.len(),
    };
    let root: Vec<u32> = p
        .robots
        .iter()
        .flat_map(|t| {
            let v = t.segments.first().map_or(0, |s| s.start.index() as u32);
            [0, v]
        })
        .collect();
    let mut checker = CompositeChecker::new(p);
    let mut search = Search {
        p,
        checker: &mut checker,
        legs: Vec::with_capacity(nr),
        child: vec![0; 2 * nr],
        child_objects: vec![0; p.movables.len()],
        moves: vec![None; nr],
        all_moves: vec![None; nr],
        spans: vec![0.0; nr],
        solo: p
            .robots
            .iter()
            .map(|t| {
                t.segments
                    .iter()
                    .map(|s| vec![UNKNOWN; s.edge_count()])
                    .collect()
            })
            .collect(),
        solo_blocks: 0,
        failed: HashSet::new(),
        profile: Vec::with_capacity(nr),
        stats: SearchStats::default(),
    };
    let legs: Vec<Leg> = (0..nr)
        .map(|r| {
            let q = p.config_at(r, 0, vertex_of(&root, r));
            Leg {
                segment: 0,
                from: q,
                to: q,
                moving: false,
                self_check: true,
                span: 1.0,
            }
        })
        .collect();
    if let Some(contact) = search.checker.check_state(p, &legs, &p.initial_objects) {
        return Err(DrrtError::StartInCollision { contact });
    }
    tree.push(&root, &p.initial_objects, u32::MAX, 0.0);
    let mut samples: Vec<Point> = vec![[0.0; 7]; nr];
    let mut frontier = Some(0u32);
    let mut exhausted = vec![false; 1];
    let mut goal = (0..nr).all(|r| p.done(&root, r)).then_some(0u32);
    let mut iterations = 0;
    while goal.is_none() {
        if iterations >= options.max_iterations {
            return Err(DrrtError::IterationLimit {
                iterations,
                nodes: tree.len(),
            });
        }
        if options.deadline.passed() {
            return Err(DrrtError::TimeLimit {
                iterations,
                nodes: tree.len(),
            });
        }
        iterations += 1;
        let mut added = None;
        if options.greedy {
            // Greedy from the newest vertex; where it is stuck (every greedy move collides or
            // leads to a known vertex — permanent, the tree only grows), from its ancestors, so
            // that "one robot goes on alone while the other waits" is tried at every point of
            // the way before random search takes over.
            let mut n = frontier;
            while let Some(x) = n {
                // The walk up can be long in a deep tree, and each greedy try checks edges.
                if options.deadline.passed() {
                    return Err(DrrtError::TimeLimit {
                        iterations,
                        nodes: tree.len(),
                    });
                }
                if !exhausted[x as usize] {
                    added = search.greedy(&mut tree, x);
                    if added.is_some() {
                        break;
                    }
                    exhausted[x as usize] = true;
                }
                n = Some(tree.parent[x as usize]).filter(|&q| q != u32::MAX);
            }
            search.stats.counters.greedy_vertices += u64::from(added.is_some());
        }
        if added.is_none() {
            added = search.random(&mut tree, rng, &mut samples);
            search.stats.counters.random_vertices += u64::from(added.is_some());
        }
        frontier = added;
        exhausted.resize(tree.len(), false);
        if let Some(n) = added
            && (0..nr).all(|r| p.done(tree.state(n as usize), r))
        {
            goal = Some(n);
        }
    }
    let goal = goal.unwrap_or(0);
    let mut path = vec![goal];
    while let Some(&n) = path.last() {
        let parent = tree.parent[n as usize];
        if parent == u32::MAX {
            break;
        }
        path.push(parent);
    }
    path.reverse();
    let mut stats = search.stats;
    stats.counters.iterations = iterations as u64;
    stats.counters.tree_vertices = tree.len() as u64;
    stats.counters.config_checks = checker.checks;
    stats.counters.geom_queries = checker.queries();
    // The tree path with arrival times, as timed pieces; then waits that nothing needs go.
    let mut t = 0.0;
    let mut timeline: Vec<(f64, Vec<u32>)> = Vec::with_capacity(path.len());
    for &n in &path {
        t += tree.duration[n as usize];
        timeline.push((t, tree.state(n as usize).to_vec()));
    }
    let mut pieces = pieces_of(p, &timeline);
    if options.retime {
        // Waits first (the search's composite edges make robots wait for the slowest), then
        // straighter paths, whose saved time becomes waits that can go too.
        stats.counters.waits_shortened =
            shorten_waits(p, &mut checker, &mut pieces, &options.deadline)?;
        for _ in 0..SHORTCUT_ROUNDS {
            let n = shortcut(p, &mut checker, &mut pieces, &options.deadline)?;
            stats.counters.shortcuts += n;
            stats.counters.waits_shortened +=
                shorten_waits(p, &mut checker, &mut pieces, &options.deadline)?;
            if n == 0 {
                break;
            }
        }
        stats.counters.config_checks = checker.checks;
        stats.counters.geom_queries = checker.queries();
    }
    stats.wall_time_s = start_time.elapsed().as_secs_f64();
    Ok(assemble(p, &pieces, stats))
}

/// The search's working state: problem, checker and scratch buffers.
struct Search<'s, 'a> {
    p: &'s CompositeProblem<'a>,
    checker: &'s mut CompositeChecker,
    legs: Vec<Leg>,
    child: Vec<u32>,
    child_objects: Vec<u32>,
    moves: Vec<Move>,
    all_moves: Vec<Move>,
    spans: Vec<f64>,
    profile: Vec<u32>,
    /// Per robot, per segment, per roadmap edge: the solo verdict.
    solo: Vec<Vec<Vec<u8>>>,
    /// How many extensions failed on a solo-blocked edge.
    solo_blocks: u64,
    /// Composite edges found in collision: (parent, hash of the child state).
    failed: HashSet<(u32, u64)>,
    stats: SearchStats,
}

impl Search<'_, '_> {
    /// dRRT*'s heuristic expansion from `n`: every robot one step along its shortest path to its
    /// segment goal (strictly down the cost-to-go); if that composite edge collides, each robot
    /// alone while the others stay.
    fn greedy(&mut self, tree: &mut Tree, n: u32) -> Option<u32> {
        // An edge found blocked for its robot alone is skipped from then on: choose again.
        for _ in 0..8 {
            let blocks = self.solo_blocks;
            let added = self.greedy_once(tree, n);
            if added.is_some() || self.solo_blocks == blocks {
                return added;
            }
        }
        None
    }

    fn greedy_once(&mut self, tree: &mut Tree, n: u32) -> Option<u32> {
        let p = self.p;
        let state = tree.state(n as usize);
        let mut any = 0;
        for r in 0..p.robots.len() {
            self.moves[r] = None;
            if p.done(state, r) {
                continue;
            }
            let k = seg_of(state, r);
            let v = vertex_of(state, r);
            let seg = &p.robots[r].segments[k];
            let cost = &p.cost_to_go[r][k];
            let solo = &self.solo[r][k];
            let mut best: Option<(f64, VertexId, EdgeId, EdgeState)> = None;
            seg.for_each_neighbor(v, |u, e, len, st| {
                let c = len + cost[u.index()];
                // Into the goal is progress even along a zero-length edge (a goal that
                // repeats the start's configuration, e.g. a wait for ≺ before driving off).
                let closer = cost[u.index()] < cost[v.index()] || (u == seg.goal && v != seg.goal);
                if closer
                    && solo[e.index()] != BLOCKED
                    && best.is_none_or(|b| c < b.0)
                    && p.may_enter(state, r, k, u)
                {
                    best = Some((c, u, e, st));
                }
            });
            self.moves[r] = best.map(|(_, u, e, st)| (u, e, st));
            any += usize::from(best.is_some());
        }
        if any == 0 {
            return None;
        }
        if let Some(c) = self.extend(tree, n) {
            return Some(c);
        }
        if any > 1 {
            self.all_moves.clone_from(&self.moves);
            for r in 0..self.all_moves.len() {
                if self.all_moves[r].is_none() {
                    continue;
                }
                for (i, m) in self.moves.iter_mut().enumerate() {
                    *m = if i == r { self.all_moves[i] } else { None };
                }
                if let Some(c) = self.extend(tree, n) {
                    return Some(c);
                }
            }
        }
        None
    }

    /// A dRRT expansion: a random composite sample in the segments of a random tree vertex, the
    /// nearest tree vertex in those segments, and the oracle's move towards the sample.
    fn random<R: Rng + ?Sized>(
        &mut self,
        tree: &mut Tree,
        rng: &mut R,
        samples: &mut [Point],
    ) -> Option<u32> {
        let p = self.p;
        let pick = rng.random_range(0..tree.len());
        self.profile.clear();
        self.profile
            .extend(tree.state(pick).iter().step_by(2).copied());
        let profile = &self.profile;
        for (r, s) in samples.iter_mut().enumerate() {
            if let Some(seg) = p.robots[r].segments.get(profile[r] as usize) {
                *s = seg.sample(rng);
            }
        }
        // Nearest vertex of the bucket (sum of squared per-robot distances).
        let bucket = tree.buckets.get(profile.as_slice())?;
        let mut nearest = (f64::INFINITY, pick as u32);
        for &m in bucket {
            let st = tree.state(m as usize);
            let mut d2 = 0.0;
            for (r, s) in samples.iter().enumerate() {
                if let Some(seg) = p.robots[r].segments.get(seg_of(st, r)) {
                    let d = seg.delta(&seg.point(vertex_of(st, r)), s);
                    d2 += d.iter().map(|x| x * x).sum::<f64>();
                }
            }
            if d2 < nearest.0 {
                nearest = (d2, m);
            }
        }
        let n = nearest.1;
        let state = tree.state(n as usize);
        // The oracle: per robot, the neighbour best aligned with the direction to the sample;
        // stay if none points towards it.
        for (r, target) in samples.iter().enumerate() {
            self.moves[r] = None;
            if p.done(state, r) {
                continue;
            }
            let k = seg_of(state, r);
            let v = vertex_of(state, r);
            let seg = &p.robots[r].segments[k];
            let here = seg.point(v);
            let dir = seg.delta(&here, target);
            let dn = norm(&dir);
            if dn == 0.0 {
                continue;
            }
            let solo = &self.solo[r][k];
            let mut best: Option<(f64, VertexId, EdgeId, EdgeState)> = None;
            seg.for_each_neighbor(v, |u, edge, _, st| {
                if solo[edge.index()] == BLOCKED {
                    return;
                }
                let e = seg.delta(&here, &seg.point(u));
                let en = norm(&e);
                if en == 0.0 {
                    return;
                }
                let cos = dot(&e, &dir) / (en * dn);
                if cos > 0.0 && best.is_none_or(|b| cos > b.0) && p.may_enter(state, r, k, u) {
                    best = Some((cos, u, edge, st));
                }
            });
            self.moves[r] = best.map(|(_, u, e, st)| (u, e, st));
        }
        if self.moves.iter().all(Option::is_none) {
            return None;
        }
        self.extend(tree, n)
    }

    /// Adds the composite edge from `n` by `self.moves` if it leads to a new vertex and is
    /// collision-free.
    fn extend(&mut self, tree: &mut Tree, n: u32) -> Option<u32> {
        let p = self.p;
        let state = tree.state(n as usize);
        self.legs.clear();
        let mut duration: f64 = 0.0;
        self.child_objects.copy_from_slice(tree.objects(n as usize));
        for r in 0..p.robots.len() {
            let (k, v) = (seg_of(state, r), vertex_of(state, r));
            let from = p.config_at(r, k, v);
            let (mut ck, mut cv) = (k, v);
            let leg = match self.moves[r] {
                None => Leg {
                    segment: k,
                    from,
                    to: from,
                    moving: false,
                    self_check: false,
                    span: 1.0,
                },
                Some((u, _, st)) => {
                    let segs = &p.robots[r].segments;
                    let to = segs[k].config(u);
                    let d = p.duration(r, &from, &to);
                    self.spans[r] = d;
                    duration = duration.max(d);
                    cv = u;
                    if u == segs[k].goal {
                        if let Some((slot, pose)) = p.releases[r][k] {
                            self.child_objects[slot] = pose;
                        }
                        if k + 1 < segs.len() {
                            ck = k + 1;
                            cv = segs[k + 1].start;
                        }
                    }
                    Leg {
                        segment: k,
                        from,
                        to,
                        moving: true,
                        self_check: segs[k].needs_self_check(st),
                        span: 1.0,
                    }
                }
            };
            self.legs.push(leg);
            self.child[2 * r] = ck as u32;
            self.child[2 * r + 1] = cv.index() as u32;
        }
        if tree.index.contains_key(self.child.as_slice()) {
            return None;
        }
        // A composite edge found in collision stays in collision (same parent, same child, same
        // object poses): random expansions often propose it again.
        let key = (n, state_hash(&self.child));
        if self.failed.contains(&key) {
            self.stats.counters.repeated_proposals += 1;
            return None;
        }
        for (leg, d) in self.legs.iter_mut().zip(&self.spans) {
            if leg.moving && duration > 0.0 {
                leg.span = (d / duration).clamp(1e-9, 1.0);
            }
        }
        // Edges prm has not validated: the robot alone first (cached; permanent verdict).
        for r in 0..p.robots.len() {
            let Some((_, e, st)) = self.moves[r] else {
                continue;
            };
            if st == EdgeState::Free {
                continue;
            }
            let k = self.legs[r].segment;
            let verdict = &mut self.solo[r][k][e.index()];
            if *verdict == UNKNOWN {
                let free = self.checker.check_solo(p, r, &self.legs[r]);
                *verdict = if free { FREE } else { BLOCKED };
                self.stats.counters.solo_checks += 1;
            }
            if self.solo[r][k][e.index()] == BLOCKED {
                self.solo_blocks += 1;
                return None;
            }
            // Self-collision is covered by the solo check.
            self.legs[r].self_check = false;
        }
        self.stats.counters.edge_checks += 1;
        let objects = tree.objects(n as usize);
        if self.checker.check_motion(p, &self.legs, objects).is_some() {
            self.stats.counters.edges_in_collision += 1;
            self.failed.insert(key);
            return None;
        }
        Some(tree.push(&self.child, &self.child_objects, n, duration))
    }
}

/// FNV-1a over a composite state (deterministic, no allocation). A hash collision could only
/// make the search skip an edge it has not checked, never accept one.
fn state_hash(state: &[u32]) -> u64 {
    state.iter().fold(0xcbf2_9ce4_8422_2325, |h, &x| {
        (h ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn dot(a: &Point, b: &Point) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &Point) -> f64 {
    dot(a, a).sqrt()
}
