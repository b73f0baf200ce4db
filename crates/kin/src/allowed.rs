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

use crate::ik::random_config;
use crate::model::{LinkData, Motion, RobotModel};
use geom::{Checker, RobotGeometry, RobotState};
use hcsp_core::{ArmConfig, BasePose, Pose, RobotConfig, RobotId, Shape};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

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

/// Rule 2: pairs (i < j), both with geometry and not yet allowed, that
/// collide at every one of [`TOUCH_SAMPLES`] random arm configurations (fixed
/// seed). The base pose does not matter (it moves all links rigidly).
pub(crate) fn always_touching_pairs(
    model: &RobotModel,
) -> Result<Vec<(usize, usize)>, geom::GeomError> {
    let n = model.link_count();
    let collision = model.collision_links();
    let mut samples = Vec::with_capacity(TOUCH_SAMPLES);
    let mut rng = ChaCha8Rng::seed_from_u64(0x6b69_6e5f_746f_7563); // "kin_touc"
    let (lo, hi) = (model.arm_lower(), model.arm_upper());
    let mut poses = vec![Pose::identity(); n];
    for _ in 0..TOUCH_SAMPLES {
        let arm = ArmConfig(random_config(&mut rng, &lo, &hi));
        model.fk(
            &RobotConfig {
                base: BasePose::default(),
                arm,
            },
            &mut poses,
        );
        samples.push(poses.clone());
    }
    let mut checker = Checker::new();
    let mut pairs = Vec::new();
    for i in 0..n {
        for j in i + 1..n {
            if collision[i].is_empty() || collision[j].is_empty() || model.allowed.contains(&(i, j))
            {
                continue;
            }
            let pair = RobotGeometry::new(
                RobotId::new(0),
                vec![collision[i].clone(), collision[j].clone()],
                &[],
                &[],
            )?;
            let always = samples.iter().all(|p| {
                let two = [p[i], p[j]];
                let state = RobotState {
                    geometry: &pair,
                    link_poses: &two,
                    held: None,
                };
                checker.self_collision(&state).is_some()
            });
            if always {
                pairs.push((i, j));
            }
        }
    }
    Ok(pairs)
}
