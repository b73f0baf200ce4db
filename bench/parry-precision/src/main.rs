//! parry3d (f32) vs parry3d-f64: the same robot-vs-static-scene workload in both.
//!
//! Run: `CARGO_TARGET_DIR=/work/main/target/parry-precision cargo run --release`
//! (from bench/parry-precision).

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::hint::black_box;
use std::time::Instant;

#[derive(Clone, Copy)]
enum Prim {
    Box([f64; 3]),
    Capsule(f64, f64),
    Cylinder(f64, f64),
}

/// ~25 boxes: walls of two rooms, two tables, a shelf, a cabinet (centre, half extents).
fn scene() -> Vec<([f64; 3], [f64; 3])> {
    let mut s = Vec::new();
    let h = 1.25;
    // outer walls of a 10 m x 6 m flat, split into two rooms with a door gap
    s.push(([5.0, -0.05, h], [5.0, 0.05, h]));
    s.push(([5.0, 6.05, h], [5.0, 0.05, h]));
    s.push(([-0.05, 3.0, h], [0.05, 3.0, h]));
    s.push(([10.05, 3.0, h], [0.05, 3.0, h]));
    s.push(([5.0, 1.0, h], [0.05, 1.0, h])); // dividing wall, door between y = 2 and 3
    s.push(([5.0, 4.5, h], [0.05, 1.5, h]));
    // No floor slab: the base rests on the floor by construction, and an exactly touching
    // pair is decided by rounding (f32 says "touching", f64 says "apart"), which would make the
    // two precisions disagree for a reason that has nothing to do with the planner.
    // two tables: top + 4 legs each
    for (cx, cy) in [(2.0, 4.0), (7.5, 2.0)] {
        s.push(([cx, cy, 0.72], [0.6, 0.4, 0.02]));
        for (dx, dy) in [(-0.55, -0.35), (0.55, -0.35), (-0.55, 0.35), (0.55, 0.35)] {
            s.push(([cx + dx, cy + dy, 0.35], [0.03, 0.03, 0.35]));
        }
    }
    // shelf: two sides + 3 boards
    s.push(([8.5, 5.5, 0.9], [0.02, 0.2, 0.9]));
    s.push(([9.5, 5.5, 0.9], [0.02, 0.2, 0.9]));
    for z in [0.4, 0.9, 1.4] {
        s.push(([9.0, 5.5, z], [0.5, 0.2, 0.015]));
    }
    // cabinet, a sideboard and a pillar
    s.push(([1.0, 0.6, 0.45], [0.4, 0.3, 0.45]));
    s.push(([6.5, 5.7, 0.4], [0.8, 0.25, 0.4]));
    s.push(([3.0, 2.0, 1.25], [0.15, 0.15, 1.25]));
    s.push(([9.0, 0.4, 0.45], [0.5, 0.3, 0.45])); // a second cabinet
    assert_eq!(s.len(), 25);
    s
}

/// A 13-primitive mobile manipulator at pseudo-random configurations, as world poses per primitive.
fn robot_prims() -> Vec<(Prim, Isometry3<f64>)> {
    vec![
        (Prim::Box([0.35, 0.3, 0.15]), Isometry3::translation(0.0, 0.0, 0.15)), // base
        (Prim::Cylinder(0.08, 0.1), Isometry3::translation(0.0, 0.0, 0.1)), // link0
        (Prim::Capsule(0.07, 0.12), Isometry3::identity()),
        (Prim::Capsule(0.07, 0.12), Isometry3::identity()),
        (Prim::Capsule(0.065, 0.15), Isometry3::identity()),
        (Prim::Capsule(0.065, 0.12), Isometry3::identity()),
        (Prim::Capsule(0.06, 0.15), Isometry3::identity()),
        (Prim::Capsule(0.06, 0.06), Isometry3::identity()),
        (Prim::Capsule(0.05, 0.05), Isometry3::identity()),
        (Prim::Cylinder(0.06, 0.03), Isometry3::identity()), // flange
        (Prim::Box([0.03, 0.1, 0.03]), Isometry3::identity()), // hand
        (Prim::Box([0.01, 0.01, 0.025]), Isometry3::translation(0.0, 0.04, 0.0)), // finger
        (Prim::Box([0.01, 0.01, 0.025]), Isometry3::translation(0.0, -0.04, 0.0)), // finger
    ]
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// World poses of all 13 primitives for `n` configurations (fake serial chain on a base).
fn configurations(n: usize) -> Vec<Vec<Isometry3<f64>>> {
    let prims = robot_prims();
    let mut rng = Lcg(42);
    (0..n)
        .map(|_| {
            let base = Isometry3::new(
                Vector3::new(rng.range(0.3, 9.7), rng.range(0.3, 5.7), 0.0),
                Vector3::new(0.0, 0.0, rng.range(-3.14, 3.14)),
            );
            let mut poses = vec![base * prims[0].1, base * Isometry3::translation(0.1, 0.0, 0.3) * prims[1].1];
            let mut link = base * Isometry3::translation(0.1, 0.0, 0.45);
            for i in 2..10 {
                let q = UnitQuaternion::from_euler_angles(rng.range(-1.5, 1.5), rng.range(-1.5, 1.5), 0.0);
                link = link * Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.15), q);
                poses.push(link * Isometry3::translation(0.0, 0.0, 0.1) * prims[i].1);
                link = link * Isometry3::translation(0.0, 0.0, 0.15);
            }
            for p in &prims[10..] {
                poses.push(link * p.1);
            }
            poses
        })
        .collect()
}

macro_rules! workload {
    ($modname:ident, $parry:ident, $real:ty, $pose:ty) => {
        mod $modname {
            use super::*;
            use $parry::bounding_volume::BoundingVolume;
            use $parry::math::{Pose, Vector};
            use $parry::partitioning::{Bvh, BvhBuildStrategy};
            use $parry::query::intersection_test;
            use $parry::shape::{Capsule, Cuboid, Cylinder, Shape};

            pub struct World {
                fixed: Vec<(Cuboid, Pose)>,
                bvh: Bvh,
                robot: Vec<Box<dyn Shape>>,
                poses: Vec<Pose>,
            }

            pub fn to_pose(iso: &Isometry3<f64>) -> Pose {
                let iso: Isometry3<$real> = iso.cast();
                <$pose>::from(iso)
            }

            impl World {
                pub fn new() -> Self {
                    let fixed: Vec<(Cuboid, Pose)> = scene()
                        .iter()
                        .map(|(c, h)| {
                            (
                                Cuboid::new(Vector::new(h[0] as $real, h[1] as $real, h[2] as $real)),
                                Pose::translation(c[0] as $real, c[1] as $real, c[2] as $real),
                            )
                        })
                        .collect();
                    let aabbs: Vec<_> = fixed.iter().map(|(s, p)| s.compute_aabb(p)).collect();
                    let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
                    let robot = robot_prims()
                        .iter()
                        .map(|(p, _)| -> Box<dyn Shape> {
                            match *p {
                                Prim::Box(h) => Box::new(Cuboid::new(Vector::new(h[0] as $real, h[1] as $real, h[2] as $real))),
                                Prim::Capsule(r, hh) => Box::new(Capsule::new_z(hh as $real, r as $real)),
                                Prim::Cylinder(r, hh) => {
                                    // parry cylinders are along y; rotate the pose instead in real code
                                    Box::new(Cylinder::new(hh as $real, r as $real))
                                }
                            }
                        })
                        .collect();
                    Self { fixed, bvh, robot, poses: vec![Pose::IDENTITY; 13] }
                }

                /// Returns the number of colliding primitives (no early exit: measures the full sweep).
                pub fn check(&mut self, cfg: &[Isometry3<f64>], early_exit: bool) -> usize {
                    for (dst, src) in self.poses.iter_mut().zip(cfg) {
                        *dst = to_pose(src);
                    }
                    let mut hits = 0;
                    for (shape, pose) in self.robot.iter().zip(&self.poses) {
                        let aabb = shape.compute_aabb(pose);
                        let mut hit = false;
                        for leaf in self.bvh.intersect_aabb(&aabb) {
                            let (fs, fp) = &self.fixed[leaf as usize];
                            if fs.compute_aabb(fp).intersects(&aabb)
                                && intersection_test(pose, shape.as_ref(), fp, fs).map(|r| r.intersecting).unwrap_or(true)
                            {
                                hit = true;
                                break;
                            }
                        }
                        if hit {
                            hits += 1;
                            if early_exit {
                                return hits;
                            }
                        }
                    }
                    hits
                }

                pub fn per_prim(&mut self, cfg: &[Isometry3<f64>]) -> Vec<(usize, usize, f64)> {
                    let mut out = vec![];
                    for (i, (shape, src)) in self.robot.iter().zip(cfg).enumerate() {
                        let pose = to_pose(src);
                        for (j, (fs, fp)) in self.fixed.iter().enumerate() {
                            let hit = intersection_test(&pose, shape.as_ref(), fp, fs).unwrap().intersecting;
                            let d = $parry::query::distance(&pose, shape.as_ref(), fp, fs).unwrap();
                            if hit { out.push((i, j, d.distance as f64)); }
                        }
                    }
                    out
                }

                pub fn convert_only(&mut self, cfg: &[Isometry3<f64>]) {
                    for (dst, src) in self.poses.iter_mut().zip(cfg) {
                        *dst = to_pose(src);
                    }
                    black_box(&self.poses);
                }
            }
        }
    };
}

workload!(f32w, parry3d, f32, glamx::Pose3);
workload!(f64w, parry3d_f64, f64, glamx::DPose3);

fn time<F: FnMut()>(label: &str, per: usize, reps: usize, mut f: F) -> f64 {
    // warm-up
    f();
    let mut best = f64::INFINITY;
    for _ in 0..reps {
        let t = Instant::now();
        f();
        best = best.min(t.elapsed().as_secs_f64());
    }
    let us = best * 1e6 / per as f64;
    println!("{label:<48} {us:8.3} µs/config");
    us
}

fn main() {
    let n = 20_000;
    let cfgs = configurations(n);
    let mut a = f32w::World::new();
    let mut b = f64w::World::new();
    let ca: usize = cfgs.iter().map(|c| a.check(c, false)).sum();
    let cb: usize = cfgs.iter().map(|c| b.check(c, false)).sum();
    let fa = cfgs.iter().filter(|c| a.check(c, true) == 0).count();
    let fb = cfgs.iter().filter(|c| b.check(c, true) == 0).count();
    println!("{n} configurations; colliding primitives f32 = {ca}, f64 = {cb}; free configs f32 = {fa}, f64 = {fb}");
    // Pairwise disagreement analysis on the first 2000 configurations (all 13 × 25 pairs, no broad phase).
    let (mut only32, mut only64, mut max_gap) = (0, 0, 0.0f64);
    for c in &cfgs[..2000] {
        let x = a.per_prim(c);
        let y = b.per_prim(c);
        for t in &x {
            if !y.iter().any(|u| (u.0, u.1) == (t.0, t.1)) {
                only32 += 1;
                max_gap = max_gap.max(t.2);
            }
        }
        only64 += y.iter().filter(|u| !x.iter().any(|t| (u.0, u.1) == (t.0, t.1))).count();
    }
    println!(
        "pairs hit only in f32: {only32} (largest f32 distance among them {:.3} mm); only in f64: {only64}",
        max_gap * 1e3
    );
    for early in [false, true] {
        let tag = if early { "first hit" } else { "full sweep" };
        time(&format!("f32 parry3d     check ({tag})"), n, 7, || {
            for c in &cfgs {
                black_box(a.check(c, early));
            }
        });
        time(&format!("f64 parry3d-f64 check ({tag})"), n, 7, || {
            for c in &cfgs {
                black_box(b.check(c, early));
            }
        });
    }
    time("f32 pose conversion only (13 poses)", n, 7, || {
        for c in &cfgs {
            a.convert_only(c);
        }
    });
    time("f64 pose conversion only (13 poses)", n, 7, || {
        for c in &cfgs {
            b.convert_only(c);
        }
    });
}


