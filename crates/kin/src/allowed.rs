//! Which link pairs self-collision checking skips.
//!
//! Two rules, applied when the model is built:
//! 1. *Rigid and adjacent groups.* Links joined by fixed joints form a rigid
//!    group (the base box with panda_link0; link7 with the flange, hand,
//!    fingers and tcp). Pairs inside a group never move relative to each
//!    other, and pairs of groups joined by one moving joint touch at that
//!    joint by construction: both are allowed.
//! 2. *Always touching.* Every other pair of links with geometry is tested at
//!    [`TOUCH_SAMPLES`] arm configurations drawn uniformly inside the joint
//!    limits from a fixed seed (so the list is the same on every run); a pair
//!    that collides in every one of them is allowed too (MoveIt's "always in
//!    collision" rule). Pairs that collide only sometimes stay checked.

use crate::model::{LinkData, Motion};
use hcsp_core::{Pose, Shape};

/// Number of random configurations the "always touching" rule tests.
pub const TOUCH_SAMPLES: usize = 256;

/// Rule 1: pairs (i < j), both with geometry, in the same rigid group or in
/// groups joined by one moving joint.
pub(crate) fn rigid_allowed_pairs(
    links: &[LinkData],
    collision: &[Vec<(Shape, Pose)>],
) -> Vec<(usize, usize)> {
    // Links are parents-first, so a group id is known before its children.
    let mut group = vec![0usize; links.len()];
    let mut group_parent: Vec<Option<usize>> = vec![None];
    for (i, l) in links.iter().enumerate() {
        if let Some(p) = l.parent {
            if matches!(l.motion, Motion::Fixed) {
                group[i] = group[p];
            } else {
                group[i] = group_parent.len();
                group_parent.push(Some(group[p]));
            }
        }
    }
    let adjacent =
        |a: usize, b: usize| a == b || group_parent[a] == Some(b) || group_parent[b] == Some(a);
    let mut pairs = Vec::new();
    for i in 0..links.len() {
        for j in i + 1..links.len() {
            if !collision[i].is_empty() && !collision[j].is_empty() && adjacent(group[i], group[j])
            {
                pairs.push((i, j));
            }
        }
    }
    pairs
}
