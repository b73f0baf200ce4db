//! Why a roadmap could not answer.

/// Which budget ran out before start and goal were connected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Budget {
    /// The sample budget ([`Limits::max_samples`](crate::Limits::max_samples)).
    Samples,
    /// The deadline ([`Limits::deadline`](crate::Limits::deadline)).
    Time,
}

impl std::fmt::Display for Budget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Budget::Samples => "sample budget",
            Budget::Time => "time budget",
        })
    }
}

/// A motion problem the roadmap could not solve.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PrmError {
    /// The start configuration is outside the limits or in collision.
    #[error("start configuration {config} is {why}")]
    InvalidStart {
        /// The configuration, printed.
        config: String,
        /// `outside the limits` or `in collision`.
        why: &'static str,
    },
    /// The goal configuration is outside the limits or in collision.
    #[error("goal configuration {config} is {why}")]
    InvalidGoal {
        /// The configuration, printed.
        config: String,
        /// `outside the limits` or `in collision`.
        why: &'static str,
    },
    /// A path given vertex by vertex ([`Roadmap::chain`](crate::Roadmap::chain)) is not
    /// free: one of its vertices, or the motion between two of them, collides or leaves the
    /// limits (or it has fewer than two vertices).
    #[error("the given path is not free at vertex {vertex} of {len}: {why}")]
    InvalidChain {
        /// Index of the first vertex (or of the edge's first vertex) that failed.
        vertex: usize,
        /// Vertices of the path.
        len: usize,
        /// `outside the limits`, `in collision`, `the motion to the next vertex collides`,
        /// or `fewer than two vertices`.
        why: &'static str,
    },
    /// Start and goal are not connected and a budget ran out.
    #[error(
        "start and goal not connected: {budget} ran out after {samples} samples \
         ({vertices} vertices, {edges} edges, {blocked} edges found blocked)"
    )]
    BudgetExhausted {
        /// Which budget ran out.
        budget: Budget,
        /// Samples drawn so far.
        samples: usize,
        /// Vertices of the roadmap (start and goal included).
        vertices: usize,
        /// Edges of the roadmap.
        edges: usize,
        /// Edges found blocked by lazy validation.
        blocked: usize,
    },
}
