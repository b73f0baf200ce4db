//! How Step 4 is asked to schedule and search: [`Schedule`] and [`CompositeOptions`], with
//! what a request carries ([`CompositeRequest`]).

use crate::motion::Roadmaps;
use crate::placements::Placements;
use hcsp_core::Deadline;

/// How the robots are scheduled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Schedule {
    /// Each robot at its own pace, waiting only for collisions and orderings.
    #[default]
    Async,
    /// All robots start and end their k-th action together (the baseline).
    Sync,
}

impl Schedule {
    /// The name the CLI and the run record use: `async` or `sync`.
    pub fn name(self) -> &'static str {
        match self {
            Schedule::Async => "async",
            Schedule::Sync => "sync",
        }
    }
}

impl std::fmt::Display for Schedule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How Step 4 searches.
#[derive(Clone, Debug, PartialEq)]
pub struct CompositeOptions {
    /// Asynchronous search or synchronous baseline.
    pub schedule: Schedule,
    /// Iterations of the asynchronous search before giving up.
    pub max_iterations: usize,
    /// Deadline of the search (wall clock or stop flag; set by the orchestrator).
    pub deadline: Deadline,
    /// drrt's greedy expansion along the individual shortest paths.
    pub greedy: bool,
    /// drrt's re-timing of waits after the search.
    pub retime: bool,
    /// Whether the asynchronous schedule first tries drrt's prioritized planning
    /// ([`drrt::prioritized`]: robots one after another, each timed around those
    /// planned before it), and searches the composite roadmap only if that fails.
    /// It has no gates: a waiting robot may wait anywhere clear of the others.
    pub prioritized: bool,
    /// Whether a transit that must wait for another action (≺) waits *before*
    /// driving off, not only at the end of its approach. drrt holds a robot back
    /// on entering the goal of a completing segment, i.e. with its hand next to
    /// the object it is to grasp, where it is in the way of the robot that still
    /// has to put the object there; and on entering the goal of a gate
    /// ([`drrt::Segment::gating`]), which here is a zero-length base segment at
    /// the start of the transit (`gates.rs`).
    pub gate_transits: bool,
    /// Nodes of prioritized planning's priority tree at most
    /// ([`drrt::PriorityOptions::max_nodes`]): a bound on its work, not its time.
    pub priority_nodes: usize,
}

impl Default for CompositeOptions {
    /// Asynchronous, prioritized planning first, drrt's defaults (20 000
    /// iterations, greedy, re-timed), no deadline, gated transits.
    fn default() -> Self {
        let d = drrt::Options::default();
        Self {
            schedule: Schedule::Async,
            max_iterations: d.max_iterations,
            deadline: Deadline::none(),
            greedy: d.greedy,
            retime: d.retime,
            prioritized: true,
            gate_transits: true,
            priority_nodes: drrt::PriorityOptions::default().max_nodes,
        }
    }
}

/// What Step 4 is asked to solve.
#[derive(Clone, Debug)]
pub struct CompositeRequest<'a> {
    /// The run's seed.
    pub seed: u64,
    /// Which attempt of Step 4 this is (a different one draws a different search).
    pub attempt: u64,
    /// Search options.
    pub options: CompositeOptions,
    /// Step 1's answer (for its added orderings).
    pub placements: &'a Placements,
    /// Step 3's answer.
    pub roadmaps: &'a Roadmaps,
}
