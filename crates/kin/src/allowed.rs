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

use crate::chain::{LinkData, Motion};
use crate::ik::random_config;
use crate::model::RobotModel;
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
    touching_pairs(model).map(|(pairs, _)| pairs)
}

/// [`always_touching_pairs`], and how many pairs went to the collision
/// checker (the rest were settled by bounding spheres).
///
/// Near-linear in the links for a chain: a pair whose bounding spheres are
/// apart in the first sample cannot collide in every sample, so it is dropped
/// without building its geometry, and `model.allowed` (sorted) is searched by
/// bisection. (It was `Vec::contains` over the allowed pairs inside the loop
/// over all pairs, O(n⁴) for a rigid group of n links: over 60 s for 1,000.)
pub(crate) fn touching_pairs(
    model: &RobotModel,
) -> Result<(Vec<(usize, usize)>, usize), geom::GeomError> {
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
    // Per link, a sphere about its origin containing all its shapes, in the
    // first sample: centre and radius (with a margin far above f32 round-off).
    let spheres: Vec<(nalgebra::Point3<f64>, f64)> = (0..n)
        .map(|i| {
            let r = collision[i]
                .iter()
                .map(|(s, p)| p.translation.vector.norm() + s.bounding_radius())
                .fold(0.0, f64::max);
            let c = samples
                .first()
                .map_or(nalgebra::Point3::origin(), |p: &Vec<Pose>| {
                    p[i].translation.vector.into()
                });
            (c, r + 1e-3)
        })
        .collect();
    let mut allowed = model.allowed.clone();
    allowed.sort_unstable();
    let mut checker = Checker::new();
    let mut pairs = Vec::new();
    let mut tested = 0;
    for i in 0..n {
        for j in i + 1..n {
            if collision[i].is_empty()
                || collision[j].is_empty()
                || nalgebra::distance(&spheres[i].0, &spheres[j].0) > spheres[i].1 + spheres[j].1
                || allowed.binary_search(&(i, j)).is_ok()
            {
                continue;
            }
            tested += 1;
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
    Ok((pairs, tested))
}

#[cfg(test)]
mod tests {
    use crate::RobotModel;

    /// A URDF: the fixture, with two chains of `extra` small boxes each, 10 cm
    /// apart and joined by fixed joints: one hanging down from panda_link0, one
    /// along the hand's z. Pairs across the chains are in different rigid
    /// groups, so rule 1 does not allow them and rule 2 must settle them.
    fn with_chains(extra: usize) -> String {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/robots/mobile_panda.urdf"
        );
        let text = std::fs::read_to_string(path).expect("fixture");
        let mut chain = String::new();
        for (tag, from, dz) in [("a", "panda_link0", -0.1), ("b", "panda_hand", 0.1)] {
            for k in 0..extra {
                let parent = if k == 0 {
                    from.to_string()
                } else {
                    format!("{tag}{}", k - 1)
                };
                chain.push_str(&format!(
                    "<link name=\"{tag}{k}\"><collision><geometry><box size=\"0.01 0.01 0.01\"/></geometry></collision></link>\n\
                     <joint name=\"{tag}j{k}\" type=\"fixed\"><parent link=\"{parent}\"/><child link=\"{tag}{k}\"/><origin xyz=\"0 0 {dz}\"/></joint>\n"
                ));
            }
        }
        text.replacen("</robot>", &format!("{chain}</robot>"), 1)
    }

    #[test]
    fn touching_pairs_are_tested_near_linearly() {
        let small = RobotModel::from_urdf_str(&with_chains(0), "panda_tcp", "t").expect("loads");
        let (_, base) = super::touching_pairs(&small).expect("geometry");
        for extra in [100, 400] {
            let model =
                RobotModel::from_urdf_str(&with_chains(extra), "panda_tcp", "t").expect("loads");
            let (_, tested) = super::touching_pairs(&model).expect("geometry");
            let links = model.link_count();
            // The pairs across the chains alone are extra² (160,000 for 400);
            // chains that cross meet at a few links.
            assert!(
                tested <= base + 10 * extra,
                "{tested} pairs tested for {links} links (base model: {base})"
            );
        }
    }
}
