//! The roadmap graph's vocabulary, shared by the roadmap and its searches:
//! vertex and edge ids, an edge's weight and lazy verdict, and a path.

use petgraph::graph::{EdgeIndex, NodeIndex};

/// A vertex of a roadmap (petgraph's index: dense, stable, vertices are never removed).
pub type VertexId = NodeIndex;

/// An edge of a roadmap (petgraph's index: dense, stable, edges are never removed).
pub type EdgeId = EdgeIndex;

/// What is known about an edge's interior.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeState {
    /// Not checked yet (searches treat it as free).
    Unknown,
    /// Checked: every interpolated point is free.
    Free,
    /// Checked: some interpolated point collides (searches skip it).
    Blocked,
}

/// The weight of a roadmap edge.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EdgeData {
    /// Length in the space's metric (the edge's cost).
    pub length: f64,
    /// Lazy-validation verdict.
    pub state: EdgeState,
}

/// A path on the roadmap from one vertex to another.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// The vertices, first to last.
    pub vertices: Vec<VertexId>,
    /// The edges between consecutive vertices (one fewer than the vertices).
    pub edges: Vec<EdgeId>,
    /// Total length in the space's metric.
    pub cost: f64,
}
