//! Step 2's answers kept across the refinement's backtracks.
//!
//! When a later pair fails, Step 1 discards one placement sample and Step 2 runs again over
//! every pair, although most of them see exactly what they saw before: the same object poses
//! at the pick and the place, the same obstacle caches, the same robot configuration to come
//! from and the same configurations of the other robots so far. A pair's search is a pure
//! function of those inputs and of its random stream (the run's seed, the transit and its
//! attempt; [`IkSolver`](kin::IkSolver) keeps no state between calls), so its answer can be
//! taken from the last time it was solved with the same inputs instead of being drawn again.
//!
//! The key is the inputs' bit patterns (compared in full, never hashed), so a hit returns what
//! the search would return, bit for bit: plans do not change, only the work. Only successes are
//! kept; a failure ends the step and its inputs change before the next run.

use super::PairTransition;
use super::cost::Context;
use crate::placements::ActionObstacles;
use hcsp_core::{ActionId, Pose, RobotConfig};
use std::collections::{BTreeMap, VecDeque};

/// Answers kept per transit: the most recent ones, since a backtrack changes few inputs and
/// an older layout rarely comes back. Bounds the memo on long plans.
const PER_TRANSIT: usize = 8;

/// Solved pairs by transit, each with the inputs it was solved for (see the module docs).
#[derive(Debug, Default)]
pub struct PairMemo {
    entries: BTreeMap<ActionId, VecDeque<(Vec<u64>, PairTransition)>>,
    hits: u64,
}

impl PairMemo {
    /// An empty memo.
    pub fn new() -> Self {
        Self::default()
    }

    /// How many pairs were taken from the memo instead of being solved.
    pub fn hits(&self) -> u64 {
        self.hits
    }

    /// The answer kept for `transit` with exactly these inputs.
    pub(super) fn get(&mut self, transit: ActionId, key: &[u64]) -> Option<PairTransition> {
        let found = self
            .entries
            .get(&transit)?
            .iter()
            .find(|(k, _)| k.as_slice() == key)
            .map(|(_, pair)| pair.clone());
        self.hits += u64::from(found.is_some());
        found
    }

    /// Keeps `pair` as the answer for `transit` with the inputs `key`.
    pub(super) fn insert(&mut self, transit: ActionId, key: Vec<u64>, pair: PairTransition) {
        let kept = self.entries.entry(transit).or_default();
        if kept.len() == PER_TRANSIT {
            kept.pop_front();
        }
        kept.push_back((key, pair));
    }
}

/// The inputs of one pair's search besides what is fixed for the whole run (scenario, seed,
/// options, transit), as bit patterns.
pub(super) struct PairInputs<'a> {
    pub attempt: u64,
    pub pick_object: &'a Pose,
    pub place_object: &'a Pose,
    pub pick_obstacles: Option<&'a ActionObstacles>,
    pub place_obstacles: Option<&'a ActionObstacles>,
    pub context: &'a Context,
}

impl PairInputs<'_> {
    /// The key: every input, in a fixed order, with lengths where a list's length varies.
    pub(super) fn key(&self) -> Vec<u64> {
        let mut key = vec![self.attempt];
        pose(&mut key, self.pick_object);
        pose(&mut key, self.place_object);
        for obstacles in [self.pick_obstacles, self.place_obstacles] {
            match obstacles {
                None => key.push(u64::MAX),
                Some(o) => {
                    key.push(o.movable.len() as u64);
                    for (m, p) in &o.movable {
                        key.push(m.index() as u64);
                        pose(&mut key, p);
                    }
                    key.push(o.fixed.len() as u64);
                    key.extend(o.fixed.iter().map(|f| f.index() as u64));
                }
            }
        }
        let c = self.context;
        config(&mut key, &c.from);
        match c.next {
            None => key.push(u64::MAX),
            Some((x, y)) => key.extend([0, x.to_bits(), y.to_bits()]),
        }
        key.extend(c.home.0.iter().map(|v| v.to_bits()));
        key.push(c.others.len() as u64);
        for (x, y) in &c.others {
            key.extend([x.to_bits(), y.to_bits()]);
        }
        key
    }
}

fn pose(key: &mut Vec<u64>, p: &Pose) {
    let t = p.translation.vector;
    let q = p.rotation.coords;
    key.extend([t.x, t.y, t.z, q.x, q.y, q.z, q.w].map(f64::to_bits));
}

fn config(key: &mut Vec<u64>, q: &RobotConfig) {
    key.extend(q.to_array().map(f64::to_bits));
}
