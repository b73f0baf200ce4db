//! The roadmap: vertices (checked when added), k-nearest edges (checked lazily, verdict cached),
//! growth in batches until start and goal connect, and what drrt reads from it afterwards.

use crate::error::{Budget, PrmError};
use crate::graph::{EdgeData, EdgeId, EdgeState, Path, VertexId};
use crate::search::{SearchScratch, astar, costs_to};
use crate::space::Space;
use crate::validity::{Validity, check_motion};
use hcsp_core::Deadline;
use kiddo::{MutableKdTree, SquaredEuclidean};
use petgraph::graph::UnGraph;
use petgraph::visit::EdgeRef;
use rand::{Rng, RngExt};
use std::num::NonZeroUsize;

/// How many neighbours a new vertex is connected to.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Degree {
    /// Always this many (fewer while the roadmap is smaller).
    Fixed(usize),
    /// PRM*: `k = ⌈e (1 + 1/d) ln n⌉` for `n` vertices in `d` dimensions (at least 1).
    PrmStar,
}

/// Construction parameters of a roadmap.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Params {
    /// Neighbours per new vertex.
    pub degree: Degree,
    /// Samples drawn in the first growth round (between two searches); later rounds draw
    /// `max(batch, growth × samples drawn so far)`, so that easy problems stop after a few
    /// samples and hard ones do not pay for a search every few samples.
    pub batch: usize,
    /// Growth factor of the rounds (0 = constant batches).
    pub growth: f64,
    /// Fraction of samples drawn near the start or the goal (alternately, at random) instead
    /// of uniformly: where a configuration sits in a narrow pocket (a hand inside a shelf),
    /// the way out is found by samples there. 0 = uniform sampling only.
    pub near_ends: f64,
    /// Half-width of the box around the start or goal those samples are drawn in (in the
    /// space's coordinates: rad for an arm).
    pub near_radius: f64,
}

impl Default for Params {
    /// A fixed degree of 10, a first batch of 8 samples, rounds growing by half the roadmap: the
    /// faster settings on the benches (see docs/PERFORMANCE.md, "Roadmaps (prm)").
    fn default() -> Self {
        Self {
            degree: Degree::Fixed(10),
            batch: 8,
            growth: 0.5,
            near_ends: 0.0,
            near_radius: 0.0,
        }
    }
}

/// Samples drawn between two looks at the deadline while growing (a few hundred µs of checks).
const DEADLINE_CHUNK: usize = 64;

/// When [`Roadmap::solve`] gives up.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Total samples the roadmap may draw (over all calls; rejected samples count).
    pub max_samples: usize,
    /// Deadline (wall clock or stop flag), checked before every search and every 64 samples.
    pub deadline: Deadline,
}

impl Limits {
    /// A sample budget without deadline.
    pub fn samples(max_samples: usize) -> Self {
        Self {
            max_samples,
            deadline: Deadline::none(),
        }
    }
}

/// What a roadmap has done (for statistics).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RoadmapCounters {
    /// Samples drawn (kept or rejected).
    pub samples: u64,
    /// Samples rejected because they collide.
    pub rejected_samples: u64,
    /// Edges validated (each at most once: verdicts are cached).
    pub edge_checks: u64,
    /// Edges found blocked.
    pub blocked_edges: u64,
    /// Configurations checked (vertices and interpolated edge points).
    pub config_checks: u64,
    /// Graph searches run.
    pub searches: u64,
}

impl hcsp_core::Counters for RoadmapCounters {
    fn add(&mut self, other: &Self) {
        self.samples += other.samples;
        self.rejected_samples += other.rejected_samples;
        self.edge_checks += other.edge_checks;
        self.blocked_edges += other.blocked_edges;
        self.config_checks += other.config_checks;
        self.searches += other.searches;
    }
}

impl std::fmt::Display for RoadmapCounters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} samples ({} rejected), {} edge checks ({} blocked), {} configurations checked, {} searches",
            self.samples,
            self.rejected_samples,
            self.edge_checks,
            self.blocked_edges,
            self.config_checks,
            self.searches
        )
    }
}

/// A probabilistic roadmap in the space `S` (embedded in ℝᴷ for the kd-tree) with a start and a
/// goal vertex. Vertices are collision-free; edges are validated lazily. Nothing is ever removed,
/// so vertex and edge ids stay valid for the roadmap's life.
///
/// See the [crate docs](crate) for an example.
pub struct Roadmap<S: Space<K>, const K: usize> {
    space: S,
    graph: UnGraph<S::Config, EdgeData>,
    tree: MutableKdTree<f64, K>,
    start: VertexId,
    goal: VertexId,
    params: Params,
    counters: RoadmapCounters,
    scratch: SearchScratch,
}

impl<S: Space<K>, const K: usize> std::fmt::Debug for Roadmap<S, K>
where
    S: std::fmt::Debug,
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Roadmap")
            .field("space", &self.space)
            .field("vertices", &self.graph.node_count())
            .field("edges", &self.graph.edge_count())
            .field("start", &self.start)
            .field("goal", &self.goal)
            .field("params", &self.params)
            .field("counters", &self.counters)
            .finish()
    }
}

impl<S: Space<K>, const K: usize> Roadmap<S, K> {
    /// A roadmap holding only `start` and `goal` (and the edge between them, unchecked).
    ///
    /// Fails if either lies outside the space's limits or collides.
    pub fn new<V: Validity<S::Config> + ?Sized>(
        space: S,
        start: S::Config,
        goal: S::Config,
        params: Params,
        validity: &mut V,
    ) -> Result<Self, PrmError> {
        let mut counters = RoadmapCounters::default();
        let mut check = |q: &S::Config| {
            if !space.contains(q) {
                Err("outside the limits")
            } else {
                counters.config_checks += 1;
                if validity.is_free(q) {
                    Ok(())
                } else {
                    Err("in collision")
                }
            }
        };
        check(&start).map_err(|why| PrmError::InvalidStart {
            config: format!("{start:?}"),
            why,
        })?;
        check(&goal).map_err(|why| PrmError::InvalidGoal {
            config: format!("{goal:?}"),
            why,
        })?;
        let mut map = Self::empty(space, params, counters);
        map.start = map.insert(start);
        map.goal = map.insert(goal);
        Ok(map)
    }

    /// A roadmap without vertices yet, with its counters so far (start and goal are set by
    /// the caller's first inserts).
    fn empty(space: S, params: Params, counters: RoadmapCounters) -> Self {
        Self {
            space,
            graph: UnGraph::default(),
            tree: MutableKdTree::default(),
            start: VertexId::new(0),
            goal: VertexId::new(0),
            params,
            counters,
            scratch: SearchScratch::default(),
        }
    }

    /// A roadmap that is one given path: `path[0]` is the start, the last the goal, and only
    /// consecutive vertices are joined. Every vertex and every edge is validated here (so a
    /// search on it never meets an unknown edge): for a motion fixed in advance, such as a
    /// straight-line approach solved by inverse kinematics step by step, which a composite
    /// planner must follow as it is rather than search around.
    ///
    /// Fails with [`PrmError::InvalidChain`] naming the first vertex (or edge) that is not free,
    /// or if the path has fewer than two vertices.
    pub fn chain<V: Validity<S::Config> + ?Sized>(
        space: S,
        path: &[S::Config],
        params: Params,
        validity: &mut V,
    ) -> Result<Self, PrmError> {
        let len = path.len();
        let bad = |vertex, why| PrmError::InvalidChain { vertex, len, why };
        if len < 2 {
            return Err(bad(0, "fewer than two vertices"));
        }
        let mut counters = RoadmapCounters::default();
        for (i, q) in path.iter().enumerate() {
            if !space.contains(q) {
                return Err(bad(i, "outside the limits"));
            }
            counters.config_checks += 1;
            if !validity.is_free(q) {
                return Err(bad(i, "in collision"));
            }
        }
        let mut map = Self::empty(space, params, counters);
        let mut prev: Option<VertexId> = None;
        for q in path {
            let v = map.graph.add_node(*q);
            // As in `insert`: a point kiddo refuses is only not findable as a neighbour.
            let _ = map.tree.add(&map.space.embed(q), v.index() as u32);
            if let Some(u) = prev {
                let length = map.space.distance(&map.graph[u], q);
                map.graph.add_edge(
                    u,
                    v,
                    EdgeData {
                        length,
                        state: EdgeState::Unknown,
                    },
                );
            }
            prev = Some(v);
        }
        map.start = VertexId::new(0);
        map.goal = VertexId::new(len - 1);
        for e in 0..len - 1 {
            if !map.check_edge(EdgeId::new(e), validity) {
                return Err(bad(e, "the motion to the next vertex collides"));
            }
        }
        Ok(map)
    }

    /// Adds a (checked) vertex and its edges to the nearest existing vertices.
    fn insert(&mut self, q: S::Config) -> VertexId {
        let p = self.space.embed(&q);
        let n = self.graph.node_count();
        let k = match self.params.degree {
            Degree::Fixed(k) => k,
            Degree::PrmStar => {
                let d = S::DOF as f64;
                let n1 = (n + 1) as f64;
                (std::f64::consts::E * (1.0 + 1.0 / d) * n1.ln()).ceil() as usize
            }
        }
        .clamp(1, n.max(1));
        let v = self.graph.add_node(q);
        if n > 0
            && let Some(k) = NonZeroUsize::new(k)
        {
            let near = self
                .tree
                .query(&p)
                .nearest_n::<SquaredEuclidean<f64>>(k)
                .execute();
            for r in near {
                let u = VertexId::new(r.item as usize);
                let length = self.space.distance(&q, &self.graph[u]);
                self.graph.add_edge(
                    v,
                    u,
                    EdgeData {
                        length,
                        state: EdgeState::Unknown,
                    },
                );
            }
        }
        // Vertex indices fit u32: petgraph's default index type is u32 as well.
        if self.tree.add(&p, v.index() as u32).is_err() {
            // kiddo refuses a point only when a bucket fills with identical coordinates on the
            // split axis; such a vertex is still in the graph, only not findable as a neighbour.
        }
        v
    }

    /// Draws `n` samples inside the limits from `rng`; the free ones become vertices. Returns how
    /// many were kept.
    pub fn grow<R: Rng + ?Sized, V: Validity<S::Config> + ?Sized>(
        &mut self,
        n: usize,
        validity: &mut V,
        rng: &mut R,
    ) -> usize {
        let mut kept = 0;
        let near = self.params.near_ends.clamp(0.0, 1.0);
        for _ in 0..n {
            let q = if near > 0.0 && rng.random::<f64>() < near {
                let end = if rng.random::<bool>() {
                    self.start
                } else {
                    self.goal
                };
                let centre = self.graph[end];
                self.space
                    .sample_near(&centre, self.params.near_radius, rng)
            } else {
                self.space.sample(rng)
            };
            self.counters.samples += 1;
            self.counters.config_checks += 1;
            if validity.is_free(&q) {
                self.insert(q);
                kept += 1;
            } else {
                self.counters.rejected_samples += 1;
            }
        }
        kept
    }

    /// Validates an edge (if not done yet) and returns whether it is free; the verdict is cached.
    pub fn check_edge<V: Validity<S::Config> + ?Sized>(
        &mut self,
        edge: EdgeId,
        validity: &mut V,
    ) -> bool {
        let Some((a, b)) = self.graph.edge_endpoints(edge) else {
            return false;
        };
        match self.graph[edge].state {
            EdgeState::Free => return true,
            EdgeState::Blocked => return false,
            EdgeState::Unknown => {}
        }
        let (free, checks) = check_motion(&self.space, validity, &self.graph[a], &self.graph[b]);
        self.counters.edge_checks += 1;
        self.counters.config_checks += checks;
        let state = if free {
            EdgeState::Free
        } else {
            self.counters.blocked_edges += 1;
            EdgeState::Blocked
        };
        self.graph[edge].state = state;
        free
    }

    /// The cheapest path `from → to` over edges not known to be blocked (unknown edges count as
    /// free), without validating anything. `None` if they are not connected.
    pub fn shortest_path(&mut self, from: VertexId, to: VertexId) -> Option<Path> {
        self.counters.searches += 1;
        let goal = self.graph[to];
        let space = &self.space;
        astar(&self.graph, &mut self.scratch, from, to, |q| {
            space.distance(q, &goal)
        })
    }

    /// Lazy search: the cheapest path `from → to` whose every edge is validated free. Candidate
    /// paths are validated edge by edge; a blocked edge is marked and the search runs again.
    /// `Ok(None)` if they are not connected; `Err(())` if the deadline passed first.
    fn lazy_path<V: Validity<S::Config> + ?Sized>(
        &mut self,
        from: VertexId,
        to: VertexId,
        validity: &mut V,
        deadline: &Deadline,
    ) -> Result<Option<Path>, ()> {
        loop {
            if deadline.passed() {
                return Err(());
            }
            let Some(path) = self.shortest_path(from, to) else {
                return Ok(None);
            };
            let all_free = path.edges.iter().all(|&e| self.check_edge(e, validity));
            if all_free {
                return Ok(Some(path));
            }
        }
    }

    /// Grows the roadmap until start and goal are connected by validated edges, or a budget runs
    /// out (the error says which). Returns the cheapest such path on the roadmap at that moment.
    /// The roadmap is kept either way; call again with a larger budget to continue.
    pub fn solve<R: Rng + ?Sized, V: Validity<S::Config> + ?Sized>(
        &mut self,
        validity: &mut V,
        rng: &mut R,
        limits: Limits,
    ) -> Result<Path, PrmError> {
        loop {
            match self.lazy_path(self.start, self.goal, validity, &limits.deadline) {
                Ok(Some(path)) => return Ok(path),
                Ok(None) => {}
                Err(()) => return Err(self.exhausted(Budget::Time)),
            }
            let drawn = self.counters.samples as usize;
            if drawn >= limits.max_samples {
                return Err(self.exhausted(Budget::Samples));
            }
            if limits.deadline.passed() {
                return Err(self.exhausted(Budget::Time));
            }
            let grown = (self.params.growth.max(0.0) * drawn as f64) as usize;
            let mut n = self
                .params
                .batch
                .max(grown)
                .max(1)
                .min(limits.max_samples - drawn);
            // A growing batch may be large: draw it in chunks so that the deadline is kept.
            while n > 0 {
                if limits.deadline.passed() {
                    return Err(self.exhausted(Budget::Time));
                }
                let chunk = n.min(DEADLINE_CHUNK);
                self.grow(chunk, validity, rng);
                n -= chunk;
            }
        }
    }

    fn exhausted(&self, budget: Budget) -> PrmError {
        PrmError::BudgetExhausted {
            budget,
            samples: self.counters.samples as usize,
            vertices: self.graph.node_count(),
            edges: self.graph.edge_count(),
            blocked: self.counters.blocked_edges as usize,
        }
    }

    /// Shortens a validated path greedily: from each vertex, the farthest later vertex of the
    /// path that a free straight edge reaches. A shortcut found this way is added to the roadmap
    /// as a free edge (an existing edge is reused), so the result stays on the roadmap.
    pub fn shortcut<V: Validity<S::Config> + ?Sized>(
        &mut self,
        path: &Path,
        validity: &mut V,
    ) -> Path {
        let vs = &path.vertices;
        if vs.len() < 3 {
            return path.clone();
        }
        let mut out = Path {
            vertices: vec![vs[0]],
            edges: Vec::new(),
            cost: 0.0,
        };
        let mut i = 0;
        while i + 1 < vs.len() {
            let mut next = (i + 1, path.edges[i]);
            for j in (i + 2..vs.len()).rev() {
                if let Some(e) = self.connect(vs[i], vs[j], validity) {
                    next = (j, e);
                    break;
                }
            }
            let (j, e) = next;
            out.vertices.push(vs[j]);
            out.edges.push(e);
            out.cost += self.graph[e].length;
            i = j;
        }
        out
    }

    /// A free edge `a – b`: an existing one (validated now if unknown), or a new one if the
    /// straight motion is free. `None` if blocked.
    fn connect<V: Validity<S::Config> + ?Sized>(
        &mut self,
        a: VertexId,
        b: VertexId,
        validity: &mut V,
    ) -> Option<EdgeId> {
        if let Some(e) = self.graph.find_edge(a, b) {
            return self.check_edge(e, validity).then_some(e);
        }
        let (free, checks) = check_motion(&self.space, validity, &self.graph[a], &self.graph[b]);
        self.counters.edge_checks += 1;
        self.counters.config_checks += checks;
        if !free {
            return None;
        }
        let length = self.space.distance(&self.graph[a], &self.graph[b]);
        Some(self.graph.add_edge(
            a,
            b,
            EdgeData {
                length,
                state: EdgeState::Free,
            },
        ))
    }

    /// Cost of the cheapest path from every vertex to `target` over edges not known to be
    /// blocked, indexed by vertex (`f64::INFINITY` where unreachable): drrt's cost-to-go
    /// heuristic. `out` is reused.
    pub fn costs_to(&mut self, target: VertexId, out: &mut Vec<f64>) {
        costs_to(&self.graph, &mut self.scratch, target, out);
    }

    /// The nearest vertex to `q` in the kd-tree's embedding (`None` only for an empty tree).
    pub fn nearest(&self, q: &S::Config) -> Option<VertexId> {
        if self.tree.size() == 0 {
            return None;
        }
        let r = self
            .tree
            .query(&self.space.embed(q))
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute();
        Some(VertexId::new(r.item as usize))
    }

    /// The space.
    pub fn space(&self) -> &S {
        &self.space
    }
    /// The start vertex.
    pub fn start(&self) -> VertexId {
        self.start
    }
    /// The goal vertex.
    pub fn goal(&self) -> VertexId {
        self.goal
    }
    /// The construction parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }
    /// Counters of what the roadmap has done.
    pub fn counters(&self) -> RoadmapCounters {
        self.counters
    }
    /// Number of vertices (start and goal included).
    pub fn vertex_count(&self) -> usize {
        self.graph.node_count()
    }
    /// Number of edges.
    pub fn edge_count(&self) -> usize {
        self.graph.edge_count()
    }
    /// The configuration of a vertex.
    ///
    /// # Panics
    /// If the vertex is not of this roadmap.
    pub fn config(&self, v: VertexId) -> &S::Config {
        &self.graph[v]
    }
    /// An edge's length and verdict.
    ///
    /// # Panics
    /// If the edge is not of this roadmap.
    pub fn edge(&self, e: EdgeId) -> EdgeData {
        self.graph[e]
    }
    /// An edge's end points (`None` if not of this roadmap).
    pub fn endpoints(&self, e: EdgeId) -> Option<(VertexId, VertexId)> {
        self.graph.edge_endpoints(e)
    }
    /// The neighbours of a vertex with the connecting edges (blocked ones included: check
    /// [`edge`](Self::edge)). Order: petgraph's adjacency order (newest edge first), deterministic.
    pub fn neighbors(&self, v: VertexId) -> impl Iterator<Item = (VertexId, EdgeId)> + '_ {
        self.graph.edges(v).map(|e| (e.target(), e.id()))
    }
    /// The configurations of a path's vertices.
    pub fn configs(&self, path: &Path) -> Vec<S::Config> {
        path.vertices.iter().map(|&v| self.graph[v]).collect()
    }
    /// The edges at a vertex: (other end, edge, its weight), in [`neighbors`](Self::neighbors)'
    /// order, blocked ones included.
    pub fn edges_at(&self, v: VertexId) -> impl Iterator<Item = (VertexId, EdgeId, EdgeData)> + '_ {
        self.graph
            .edges(v)
            .map(|e| (e.target(), e.id(), *e.weight()))
    }
    /// The petgraph graph, for the crate's tests against petgraph's own algorithms (petgraph
    /// stays an implementation detail of the crate).
    #[cfg(test)]
    pub(crate) fn graph(&self) -> &UnGraph<S::Config, EdgeData> {
        &self.graph
    }
}
