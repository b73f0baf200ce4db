//! Step 3's memory across backtracks: every roadmap built, keyed by all it depends on.

use super::error::MotionError;
use prm::RobotRoadmap;
use std::collections::HashMap;
use std::sync::Arc;

/// A remembered roadmap with its path cost, or why it could not be built.
pub(super) type CachedSegment = Result<(Arc<RobotRoadmap>, f64), MotionError>;

/// Step 3's memory across backtracks: every roadmap it built (or failed to
/// build), keyed by everything that determines it — robot, action, segment,
/// attempt (the random stream), start, goal, the fixed half of the
/// configuration, the objects in the way, the held object and the margin.
/// A backtrack usually changes one action's transition configuration; the
/// other actions' roadmaps are then the same and need not be drawn again.
#[derive(Debug, Default)]
pub struct MotionCache {
    entries: HashMap<Vec<u64>, CachedSegment>,
    hits: u64,
}

impl MotionCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Roadmaps (or failures) remembered.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is remembered yet.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// How many segments were answered from the cache.
    pub fn hits(&self) -> u64 {
        self.hits
    }

    /// The roadmap (or failure) remembered under `key`, counted as a hit.
    pub(super) fn lookup(&mut self, key: &[u64]) -> Option<CachedSegment> {
        let hit = self.entries.get(key)?.clone();
        self.hits += 1;
        Some(hit)
    }

    /// Stores an answer under `key`.
    pub(super) fn store(&mut self, key: Vec<u64>, entry: CachedSegment) {
        self.entries.insert(key, entry);
    }
}
