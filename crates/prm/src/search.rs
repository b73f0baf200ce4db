//! A* and Dijkstra on the roadmap graph, over reusable scratch (no allocation per search once the
//! buffers have grown to the roadmap's size). Blocked edges are skipped; unknown ones count as
//! free (that is what makes validation lazy).

use crate::graph::{EdgeData, EdgeState, Path, VertexId};
use petgraph::graph::{EdgeIndex, NodeIndex, UnGraph};
use petgraph::visit::EdgeRef;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// An open-list entry. Ordered so that `BinaryHeap` pops the smallest `f`, then the largest `g`
/// (deeper first: fewer expansions among equal-`f` ties), then the smallest vertex index, so that
/// the search is deterministic.
#[derive(Clone, Copy, Debug)]
struct Open {
    f: f64,
    g: f64,
    v: u32,
}

impl PartialEq for Open {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Open {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then(self.g.total_cmp(&other.g))
            .then(other.v.cmp(&self.v))
    }
}

const NONE: u32 = u32::MAX;

/// Scratch of the graph searches: per-vertex cost, parent and visit stamps, and the open list.
#[derive(Debug, Default)]
pub(crate) struct SearchScratch {
    g: Vec<f64>,
    parent_edge: Vec<u32>,
    /// `seen[v] == round`: `g[v]` and `parent_edge[v]` are from this search.
    seen: Vec<u32>,
    /// `closed[v] == round`: `v` was expanded in this search.
    closed: Vec<u32>,
    round: u32,
    heap: BinaryHeap<Open>,
}

impl SearchScratch {
    fn begin(&mut self, n: usize) {
        if self.g.len() < n {
            self.g.resize(n, f64::INFINITY);
            self.parent_edge.resize(n, NONE);
            self.seen.resize(n, 0);
            self.closed.resize(n, 0);
        }
        self.round = self.round.wrapping_add(1);
        if self.round == 0 {
            // Stamps wrapped: clear them so that no stale entry matches.
            self.seen.iter_mut().for_each(|s| *s = 0);
            self.closed.iter_mut().for_each(|s| *s = 0);
            self.round = 1;
        }
        self.heap.clear();
    }

    fn cost(&self, v: usize) -> f64 {
        if self.seen[v] == self.round {
            self.g[v]
        } else {
            f64::INFINITY
        }
    }

    fn relax(&mut self, v: usize, g: f64, edge: u32) -> bool {
        if g < self.cost(v) {
            self.seen[v] = self.round;
            self.g[v] = g;
            self.parent_edge[v] = edge;
            true
        } else {
            false
        }
    }
}

/// The cheapest path `from → to` over edges that are not blocked, with the admissible heuristic
/// `h(v)` (distance to `to`). `None` if they are not connected.
pub(crate) fn astar<C>(
    graph: &UnGraph<C, EdgeData>,
    scratch: &mut SearchScratch,
    from: VertexId,
    to: VertexId,
    mut h: impl FnMut(&C) -> f64,
) -> Option<Path> {
    scratch.begin(graph.node_count());
    scratch.relax(from.index(), 0.0, NONE);
    scratch.heap.push(Open {
        f: h(&graph[from]),
        g: 0.0,
        v: from.index() as u32,
    });
    while let Some(Open { g, v, .. }) = scratch.heap.pop() {
        let vi = v as usize;
        if scratch.closed[vi] == scratch.round || g > scratch.cost(vi) {
            continue;
        }
        if vi == to.index() {
            return Some(extract(graph, scratch, from, to));
        }
        scratch.closed[vi] = scratch.round;
        for e in graph.edges(NodeIndex::new(vi)) {
            let data = e.weight();
            if data.state == EdgeState::Blocked {
                continue;
            }
            let u = e.target().index();
            if scratch.closed[u] == scratch.round {
                continue;
            }
            let gu = g + data.length;
            if scratch.relax(u, gu, e.id().index() as u32) {
                let q = &graph[NodeIndex::new(u)];
                scratch.heap.push(Open {
                    f: gu + h(q),
                    g: gu,
                    v: u as u32,
                });
            }
        }
    }
    None
}

/// Walks the parent edges back from `to`.
fn extract<C>(
    graph: &UnGraph<C, EdgeData>,
    scratch: &SearchScratch,
    from: VertexId,
    to: VertexId,
) -> Path {
    let mut vertices = vec![to];
    let mut edges = Vec::new();
    let mut v = to;
    while v != from {
        let e = EdgeIndex::new(scratch.parent_edge[v.index()] as usize);
        let (a, b) = graph
            .edge_endpoints(e)
            .unwrap_or_else(|| unreachable!("parent edges are edges of the graph"));
        v = if a == v { b } else { a };
        edges.push(e);
        vertices.push(v);
    }
    vertices.reverse();
    edges.reverse();
    Path {
        cost: scratch.g[to.index()],
        vertices,
        edges,
    }
}

/// Cost of the cheapest path from every vertex to `target` over edges that are not blocked
/// (`f64::INFINITY` where there is none), into `out` (resized to the vertex count).
pub(crate) fn costs_to<C>(
    graph: &UnGraph<C, EdgeData>,
    scratch: &mut SearchScratch,
    target: VertexId,
    out: &mut Vec<f64>,
) {
    scratch.begin(graph.node_count());
    out.clear();
    out.resize(graph.node_count(), f64::INFINITY);
    scratch.relax(target.index(), 0.0, NONE);
    scratch.heap.push(Open {
        f: 0.0,
        g: 0.0,
        v: target.index() as u32,
    });
    while let Some(Open { g, v, .. }) = scratch.heap.pop() {
        let vi = v as usize;
        if scratch.closed[vi] == scratch.round || g > scratch.cost(vi) {
            continue;
        }
        scratch.closed[vi] = scratch.round;
        out[vi] = g;
        for e in graph.edges(NodeIndex::new(vi)) {
            let data = e.weight();
            if data.state == EdgeState::Blocked {
                continue;
            }
            let u = e.target().index();
            let gu = g + data.length;
            if scratch.closed[u] != scratch.round && scratch.relax(u, gu, e.id().index() as u32) {
                scratch.heap.push(Open {
                    f: gu,
                    g: gu,
                    v: u as u32,
                });
            }
        }
    }
}
