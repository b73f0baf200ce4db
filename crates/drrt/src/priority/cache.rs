//! What one robot's SIPP searches keep between them: its world verdicts per
//! roadmap edge and its verdicts against single robots ranked above it.

use prm::VertexId;
use std::collections::HashMap;
use std::rc::Rc;

/// What one robot's searches share: its world verdicts and its verdicts against single robots.
#[derive(Debug, Default)]
pub(super) struct RobotCache {
    pub(super) world: WorldCache,
    pub(super) pairs: PairCache,
}

/// A robot's verdicts per (segment, vertex, plan id of a robot ranked above it).
pub(super) type PairCache = HashMap<(usize, VertexId, u64), Rc<PairVerdicts>>;

/// A robot's world verdicts per roadmap edge (segment, from, to): `None` if it meets the fixed
/// scene, else the (object slot, pose) pairs it touches, so that its verdict for any object
/// layout is one lookup. Only the robot, the world and the objects enter a verdict, so it
/// holds across searches.
pub(super) type WorldCache = HashMap<(usize, VertexId, VertexId), Option<Vec<(usize, u32)>>>;

/// Where a robot may stand at a vertex as far as one robot ranked above it is concerned.
#[derive(Clone, Debug, Default)]
pub(super) struct PairVerdicts {
    /// Per time slot of the other robot's timed path: whether standing there touches it.
    pub(super) unsafe_slots: Vec<bool>,
    /// Whether standing there touches it where it rests once done.
    pub(super) rest_unsafe: bool,
}

impl PairVerdicts {
    pub(super) fn unsafe_at(&self, i: usize) -> bool {
        self.unsafe_slots
            .get(i)
            .copied()
            .unwrap_or(self.rest_unsafe)
    }
}
