//! Diagnostic for the PyBullet cross-check: the distance parry (in f32, as geom uses it) finds
//! between links of the mobile Panda, with kin's collision primitives, and geom's
//! self-collision verdict.
//!
//! - `self_distance LINK_A LINK_B q0 .. q9`: every primitive pair of the two links at q;
//! - `self_distance --all < CONFIGS`: per line of 10 joint values, every self-collision pair
//!   geom checks (not allowed, both links with geometry) closer than 10 mm, as
//!   `line link_a link_b distance_mm`, and geom's verdict as `line verdict LINK_A LINK_B|none`
//!   (after one `allowed LINK_A LINK_B` line per pair self-collision skips).
//!
//! `tools/pybullet/self_distance.py` prints PyBullet's distances for the same pairs
//! (docs/pybullet-crosscheck.md).

use hcsp_core::{ArmConfig, BasePose, Pose, RobotConfig, RobotId, Shape};
use kin::RobotModel;
use nalgebra::Isometry3;
use parry3d::math::{Pose as PPose, Rotation, Vector};
use parry3d::shape::{Ball, Capsule, Cuboid, Cylinder, Segment, SharedShape};
use std::io::BufRead;
use std::path::PathBuf;

/// The parry primitive geom builds for a shape at a world pose (parry's cylinder axis is y).
fn parry(shape: &Shape, pose: &Pose) -> (SharedShape, PPose) {
    let iso: Isometry3<f32> = pose.cast();
    let p = PPose::from(iso);
    match *shape {
        Shape::Box { half_extents: h } => (
            SharedShape::new(Cuboid::new(Vector::new(
                h[0] as f32,
                h[1] as f32,
                h[2] as f32,
            ))),
            p,
        ),
        Shape::Sphere { radius } => (SharedShape::new(Ball::new(radius as f32)), p),
        Shape::Capsule {
            radius,
            half_height,
        } => (
            SharedShape::new(Capsule::new_z(half_height as f32, radius as f32)),
            p,
        ),
        Shape::Cylinder {
            radius,
            half_height,
        } => (
            SharedShape::new(Cylinder::new(half_height as f32, radius as f32)),
            p * PPose::from_rotation(Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2)),
        ),
    }
}

fn config(q: &[f64]) -> Result<RobotConfig, String> {
    if q.len() != 10 {
        return Err(format!("need 10 joint values, got {}", q.len()));
    }
    Ok(RobotConfig {
        base: BasePose::new(q[0], q[1], q[2]),
        arm: ArmConfig(std::array::from_fn(|k| q[3 + k])),
    })
}

/// Signed distance (negative: penetration depth) between two primitives, from their cores: a
/// capsule is its axis segment grown by its radius. While the cores are apart the result is
/// exact: segment–segment in closed form (parry), segment–box by a ternary search along the
/// segment (the distance to a box is convex along it), anything else by parry's `distance`.
/// Not parry's `distance` on capsules or on a segment and a box: its GJK can stop early there
/// (a capsule 2.4 mm from a box was reported 9.9 mm away; a segment 64.9 mm from a box, 73.4
/// mm). When the cores meet, parry's `contact` (EPA) on the whole shapes, unreliable for round
/// shapes (two capsules 4.2 mm deep gave +2.2 mm). geom itself only asks parry whether shapes
/// intersect, which GJK answers with a certificate either way (a separating direction or a
/// simplex around the origin).
fn signed_distance(
    ha: &SharedShape,
    wa: &PPose,
    hb: &SharedShape,
    wb: &PPose,
) -> Result<f32, parry3d::query::Unsupported> {
    let core = |h: &SharedShape| -> (SharedShape, f32) {
        match h.as_capsule() {
            Some(c) => (SharedShape::new(c.segment), c.radius),
            None => (h.clone(), 0.0),
        }
    };
    let ((ca, ra), (cb, rb)) = (core(ha), core(hb));
    let d = match (
        ca.as_segment(),
        cb.as_cuboid(),
        ca.as_cuboid(),
        cb.as_segment(),
    ) {
        (Some(s), Some(c), _, _) => segment_cuboid(s, wa, c, wb),
        (_, _, Some(c), Some(s)) => segment_cuboid(s, wb, c, wa),
        _ => parry3d::query::distance(wa, ca.as_ref(), wb, cb.as_ref())?.distance,
    };
    if d > 0.0 {
        return Ok(d - ra - rb);
    }
    Ok(
        parry3d::query::contact(wa, ha.as_ref(), wb, hb.as_ref(), 0.0)?
            .map_or(0.0, |c| c.dist.min(0.0)),
    )
}

/// Distance from a segment to a box (0 if they meet), in f64.
fn segment_cuboid(s: &Segment, ws: &PPose, c: &Cuboid, wc: &PPose) -> f32 {
    let rel = wc.inv_mul(ws); // segment in the box's frame
    let (a, b) = (rel * s.a, rel * s.b);
    let (a, b) = (a.as_dvec3(), b.as_dvec3());
    let he = c.half_extents.as_dvec3();
    let at = |t: f64| {
        let p = a + (b - a) * t;
        (p.abs() - he).max(glamx::DVec3::ZERO).length()
    };
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..200 {
        let (m1, m2) = (lo + (hi - lo) / 3.0, hi - (hi - lo) / 3.0);
        if at(m1) <= at(m2) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    at(0.5 * (lo + hi)).min(at(0.0)).min(at(1.0)) as f32
}

/// Smallest distance between two links' primitives (with the distances of all pairs).
fn link_distance(
    m: &RobotModel,
    poses: &[Pose],
    a: usize,
    b: usize,
) -> Result<(f32, Vec<String>), Box<dyn std::error::Error>> {
    let mut best = f32::INFINITY;
    let mut lines = Vec::new();
    for (sa, pa) in &m.collision_links()[a] {
        for (sb, pb) in &m.collision_links()[b] {
            let (ha, wa) = parry(sa, &(poses[a] * pa));
            let (hb, wb) = parry(sb, &(poses[b] * pb));
            let d = signed_distance(&ha, &wa, &hb, &wb)?;
            lines.push(format!("  {sa:?} x {sb:?}: {:.4} mm", d * 1e3));
            best = best.min(d);
        }
    }
    Ok((best, lines))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
    let m = RobotModel::from_urdf_file(&path, "panda_tcp")?;
    let geometry = m.geometry(RobotId::new(0))?;
    let mut checker = geom::Checker::new();
    let mut poses = vec![Pose::identity(); m.link_count()];
    let names = m.link_names();
    let mut verdict = |poses: &[Pose]| -> Result<String, Box<dyn std::error::Error>> {
        let state = geom::RobotState::new(&geometry, poses, None)?;
        Ok(match checker.self_collision(&state) {
            Some(c) => match (c.a, c.b) {
                (geom::Body::Link { link: i, .. }, geom::Body::Link { link: j, .. }) => {
                    format!("{} {}", names[i], names[j])
                }
                other => format!("{other:?}"),
            },
            None => "none".to_string(),
        })
    };
    if args.get(1).map(String::as_str) == Some("--all") {
        let with_geometry: Vec<usize> = (0..m.link_count())
            .filter(|&l| !m.collision_links()[l].is_empty())
            .collect();
        for &(a, b) in m.allowed_collision_pairs() {
            println!("allowed {} {}", names[a], names[b]);
        }
        for (line, text) in std::io::stdin().lock().lines().enumerate() {
            let q: Vec<f64> = text?
                .split_whitespace()
                .map(str::parse)
                .collect::<Result<_, _>>()?;
            m.fk(&config(&q)?, &mut poses);
            for (k, &a) in with_geometry.iter().enumerate() {
                for &b in &with_geometry[k + 1..] {
                    if geometry.is_allowed(a, b) {
                        continue;
                    }
                    let (d, _) = link_distance(&m, &poses, a, b)?;
                    if d < 0.01 {
                        println!("{line} {} {} {:.6}", names[a], names[b], d * 1e3);
                    }
                }
            }
            println!("{line} verdict {}", verdict(&poses)?);
        }
        return Ok(());
    }
    let [_, la, lb, q @ ..] = args.as_slice() else {
        return Err("usage: self_distance LINK_A LINK_B q0 .. q9 | self_distance --all".into());
    };
    let q: Vec<f64> = q.iter().map(|s| s.parse()).collect::<Result<_, _>>()?;
    m.fk(&config(&q)?, &mut poses);
    println!("geom self_collision: {}", verdict(&poses)?);
    let a = m.link_index(la).ok_or("no such link")?;
    let b = m.link_index(lb).ok_or("no such link")?;
    println!("pair allowed: {}", geometry.is_allowed(a, b));
    let (d, lines) = link_distance(&m, &poses, a, b)?;
    for l in lines {
        println!("{l}");
    }
    println!("{la} / {lb}: {:.4} mm", d * 1e3);
    Ok(())
}
