//! The prioritized search's limits and resolution.

use hcsp_core::Deadline;

/// Limits of the prioritized search.
#[derive(Clone, Debug, PartialEq)]
pub struct PriorityOptions {
    /// Deadline, wall clock or stop flag ([`DrrtError::TimeLimit`](crate::DrrtError::TimeLimit) unless a plan was found by then).
    pub deadline: Deadline,
    /// Nodes of the priority tree expanded at most (each a dense check of one whole plan).
    pub max_nodes: usize,
    /// SIPP states expanded per robot search before it gives up.
    pub max_expansions: usize,
    /// Length (s) of a time slot: the resolution of safe intervals and of departure times.
    pub slot: f64,
    /// Departures tried per (state, neighbour interval) before the next interval is tried.
    pub max_departures: usize,
    /// Whether to shortcut the winning plan afterwards, as the composite search does.
    pub retime: bool,
}

impl Default for PriorityOptions {
    /// 64 tree nodes, 20 000 expansions per robot search, 0.5 s slots, 20 departures (10 s)
    /// per neighbour interval, re-timed, no deadline.
    fn default() -> Self {
        Self {
            deadline: Deadline::none(),
            max_nodes: 64,
            max_expansions: 20_000,
            slot: 0.5,
            max_departures: 20,
            retime: true,
        }
    }
}
