//! One robot configuration checked against a Fig.-1-like scene: full FK plus
//! geom's `robot_vs_world`, for collision-free and for colliding configurations.

use criterion::{Criterion, criterion_group, criterion_main};
use geom::{Checker, ObjectFilter, ObjectLayout, RobotState, StaticScene};
use hcsp_core::{ArmConfig, BasePose, FixedId, Pose, RobotConfig, RobotId, Shape};
use kin::RobotModel;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

/// Two rooms (8 × 4 m, a divider with a door), two tables (top z = 0.6), a
/// shelf and a cabinet (floor z = 0.6, 0.4 m high, 0.2 m deep): 26 boxes.
fn scene() -> StaticScene {
    let mut boxes: Vec<(Shape, Pose)> = Vec::new();
    let mut add = |sx: f64, sy: f64, sz: f64, x: f64, y: f64, z: f64| {
        boxes.push((Shape::cuboid(sx, sy, sz), Pose::translation(x, y, z)));
    };
    // Outer walls and the divider (door at y ∈ [1.5, 2.5]).
    add(8.0, 0.1, 1.5, 4.0, -0.05, 0.75);
    add(8.0, 0.1, 1.5, 4.0, 4.05, 0.75);
    add(0.1, 4.0, 1.5, -0.05, 2.0, 0.75);
    add(0.1, 4.0, 1.5, 8.05, 2.0, 0.75);
    add(0.1, 1.5, 1.5, 4.0, 0.75, 0.75);
    add(0.1, 1.5, 1.5, 4.0, 3.25, 0.75);
    // Two tables: 1.2 × 0.8 top at z = 0.6 on four legs.
    for (tx, ty) in [(2.1, 2.0), (6.0, 1.0)] {
        add(0.8, 1.2, 0.04, tx, ty, 0.58);
        for (dx, dy) in [(-0.35, -0.55), (0.35, -0.55), (-0.35, 0.55), (0.35, 0.55)] {
            add(0.05, 0.05, 0.56, tx + dx, ty + dy, 0.28);
        }
    }
    // A shelf against the north wall of room A: two sides, three boards.
    add(0.03, 0.4, 1.4, 1.0, 3.8, 0.7);
    add(0.03, 0.4, 1.4, 2.0, 3.8, 0.7);
    for z in [0.3, 0.7, 1.1] {
        add(1.0, 0.4, 0.02, 1.5, 3.8, z);
    }
    // A cabinet against the north wall of room B: body up to its floor at
    // z = 0.6, back, sides and top of a 0.4 m high, 0.2 m deep opening.
    add(0.8, 0.3, 0.6, 6.0, 3.85, 0.3);
    add(0.8, 0.05, 0.45, 6.0, 3.975, 0.825);
    add(0.03, 0.3, 0.45, 5.615, 3.85, 0.825);
    add(0.03, 0.3, 0.45, 6.385, 3.85, 0.825);
    add(0.8, 0.3, 0.03, 6.0, 3.85, 1.015);
    let items: Vec<(FixedId, Shape, Pose)> = boxes
        .into_iter()
        .enumerate()
        .map(|(i, (s, p))| (FixedId::new(i), s, p))
        .collect();
    StaticScene::new(&items).expect("valid scene")
}

fn bench(c: &mut Criterion) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
    let m = RobotModel::from_urdf_file(&path, "panda_tcp").expect("fixture loads");
    let geometry = m.geometry(RobotId::new(0)).expect("geometry");
    let scene = scene();
    let objects = ObjectLayout::new(&[]).expect("no objects");
    let mut checker = Checker::new();
    let mut poses = vec![Pose::identity(); m.link_count()];

    // Random arm configurations with the base in front of table 1 (0.5 m
    // from its edge, facing it): sort them into free and colliding.
    let base = BasePose::new(1.2, 2.0, 0.0);
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let (lo, hi) = (m.arm_lower(), m.arm_upper());
    let (mut free, mut colliding) = (Vec::new(), Vec::new());
    while free.len() < 256 || colliding.len() < 256 {
        let arm = ArmConfig(std::array::from_fn(|k| rng.random_range(lo[k]..hi[k])));
        let q = RobotConfig { base, arm };
        m.fk(&q, &mut poses);
        let state = RobotState {
            geometry: &geometry,
            link_poses: &poses,
            held: None,
        };
        let hit = checker
            .robot_vs_world(&state, &scene, &objects, ObjectFilter::All)
            .is_some();
        let list = if hit { &mut colliding } else { &mut free };
        if list.len() < 256 {
            list.push(q);
        }
    }

    let mut g = c.benchmark_group("robot_collision");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    for (name, configs) in [("free", &free), ("colliding", &colliding)] {
        let mut i = 0;
        g.bench_function(format!("fk_and_robot_vs_world_{name}"), |b| {
            b.iter(|| {
                i = (i + 1) & 255;
                m.fk(black_box(&configs[i]), &mut poses);
                let state = RobotState {
                    geometry: &geometry,
                    link_poses: &poses,
                    held: None,
                };
                black_box(checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::All))
            })
        });
    }
    let mut i = 0;
    g.bench_function("fk_and_self_collision_free", |b| {
        b.iter(|| {
            i = (i + 1) & 255;
            m.fk(black_box(&free[i]), &mut poses);
            let state = RobotState {
                geometry: &geometry,
                link_poses: &poses,
                held: None,
            };
            black_box(checker.self_collision(&state))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
