//! Collision-check throughput on a Fig.-1-like world: a 13-primitive mobile manipulator against
//! 25 fixed boxes (two rooms, two tables, a shelf, cabinets) and a few movable objects.
//!
//! Run: `cargo bench -p geom --bench collision`

use criterion::{Criterion, criterion_group, criterion_main};
use geom::{
    Attachment, Checker, ObjectFilter, ObjectLayout, Pose, RobotGeometry, RobotState, Shape,
    StaticScene,
};
use hcsp_core::{FixedId, MovableId, RobotId};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::Duration;

/// 25 boxes (centre, half extents): walls of a 10 m × 6 m flat split into two rooms with a door,
/// two tables with legs, a shelf, two cabinets, a sideboard, a pillar.
fn scene() -> StaticScene {
    let mut s: Vec<([f64; 3], [f64; 3])> = Vec::new();
    let h = 1.25;
    s.push(([5.0, -0.05, h], [5.0, 0.05, h]));
    s.push(([5.0, 6.05, h], [5.0, 0.05, h]));
    s.push(([-0.05, 3.0, h], [0.05, 3.0, h]));
    s.push(([10.05, 3.0, h], [0.05, 3.0, h]));
    s.push(([5.0, 1.0, h], [0.05, 1.0, h]));
    s.push(([5.0, 4.5, h], [0.05, 1.5, h]));
    for (cx, cy) in [(2.0, 4.0), (7.5, 2.0)] {
        s.push(([cx, cy, 0.72], [0.6, 0.4, 0.02]));
        for (dx, dy) in [(-0.55, -0.35), (0.55, -0.35), (-0.55, 0.35), (0.55, 0.35)] {
            s.push(([cx + dx, cy + dy, 0.35], [0.03, 0.03, 0.35]));
        }
    }
    s.push(([8.5, 5.5, 0.9], [0.02, 0.2, 0.9]));
    s.push(([9.5, 5.5, 0.9], [0.02, 0.2, 0.9]));
    for z in [0.4, 0.9, 1.4] {
        s.push(([9.0, 5.5, z], [0.5, 0.2, 0.015]));
    }
    s.push(([1.0, 0.6, 0.45], [0.4, 0.3, 0.45]));
    s.push(([6.5, 5.7, 0.4], [0.8, 0.25, 0.4]));
    s.push(([3.0, 2.0, 1.25], [0.15, 0.15, 1.25]));
    s.push(([9.0, 0.4, 0.45], [0.5, 0.3, 0.45]));
    assert_eq!(s.len(), 25);
    let items: Vec<_> = s
        .iter()
        .enumerate()
        .map(|(i, (c, h))| {
            (
                FixedId::new(i),
                Shape::Box { half_extents: *h },
                Pose::translation(c[0], c[1], c[2]),
            )
        })
        .collect();
    StaticScene::new(&items).expect("valid scene")
}

/// Six cubes on the tables and the shelf.
fn objects() -> ObjectLayout {
    let cube = Shape::cuboid(0.06, 0.06, 0.06);
    let ids: Vec<_> = (0..6).map(|i| (MovableId::new(i), cube)).collect();
    let mut o = ObjectLayout::new(&ids).expect("valid objects");
    let places = [
        (1.8, 4.0, 0.77),
        (2.2, 3.8, 0.77),
        (7.4, 2.1, 0.77),
        (7.7, 1.9, 0.77),
        (8.8, 5.5, 0.945),
        (9.2, 5.5, 0.445),
    ];
    for (i, p) in places.iter().enumerate() {
        o.set_pose(MovableId::new(i), &Pose::translation(p.0, p.1, p.2));
    }
    o
}

/// 11 links, 13 primitives: base (box + column), 7 arm capsules, hand (box + flange cylinder),
/// two fingers.
fn robot(id: usize) -> RobotGeometry {
    let cap = |r: f64, hh: f64| Shape::Capsule {
        radius: r,
        half_height: hh,
    };
    let up = |z: f64| Pose::translation(0.0, 0.0, z);
    let links = vec![
        vec![
            (Shape::cuboid(0.7, 0.6, 0.3), up(0.16)),
            (
                Shape::Cylinder {
                    radius: 0.08,
                    half_height: 0.1,
                },
                Pose::translation(0.1, 0.0, 0.4),
            ),
        ],
        vec![(cap(0.07, 0.06), up(0.075))],
        vec![(cap(0.07, 0.06), up(0.075))],
        vec![(cap(0.065, 0.07), up(0.075))],
        vec![(cap(0.065, 0.06), up(0.075))],
        vec![(cap(0.06, 0.07), up(0.075))],
        vec![(cap(0.06, 0.04), up(0.075))],
        vec![(cap(0.05, 0.03), up(0.075))],
        vec![
            (Shape::cuboid(0.06, 0.2, 0.06), up(0.03)),
            (
                Shape::Cylinder {
                    radius: 0.06,
                    half_height: 0.015,
                },
                Pose::identity(),
            ),
        ],
        vec![(
            Shape::cuboid(0.02, 0.02, 0.05),
            Pose::translation(0.0, 0.04, 0.085),
        )],
        vec![(
            Shape::cuboid(0.02, 0.02, 0.05),
            Pose::translation(0.0, -0.04, 0.085),
        )],
    ];
    let adjacent: Vec<_> = (0..10)
        .map(|i| (i, i + 1))
        .chain([(8, 10), (9, 10)])
        .collect();
    RobotGeometry::new(RobotId::new(id), links, &adjacent, &[8, 9, 10]).expect("valid robot")
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// Link poses of a fake 7-joint chain on a base, at pseudo-random configurations.
fn configurations(n: usize, seed: u64) -> Vec<[Pose; 11]> {
    let mut rng = Lcg(seed);
    (0..n)
        .map(|_| {
            let base = Isometry3::new(
                Vector3::new(rng.range(0.4, 9.6), rng.range(0.4, 5.6), 0.0),
                Vector3::new(0.0, 0.0, rng.range(-PI, PI)),
            );
            let mut p = [Pose::identity(); 11];
            p[0] = base;
            let mut link = base * Translation3::new(0.1, 0.0, 0.5);
            for l in p.iter_mut().take(8).skip(1) {
                let q = UnitQuaternion::from_euler_angles(
                    rng.range(-1.2, 1.2),
                    rng.range(-1.2, 1.2),
                    rng.range(-1.0, 1.0),
                );
                link *= Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.15), q);
                *l = link;
            }
            let hand = link * Translation3::new(0.0, 0.0, 0.15);
            p[8] = hand;
            p[9] = hand;
            p[10] = hand;
            p
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let (scene, objects, geometry) = (scene(), objects(), robot(0));
    let mut checker = Checker::new();
    let (mut free, mut colliding) = (Vec::new(), Vec::new());
    for cfg in configurations(20_000, 7) {
        let s = RobotState::new(&geometry, &cfg, None).expect("state");
        match checker.robot_vs_world(&s, &scene, &objects, ObjectFilter::All) {
            None => free.push(cfg),
            Some(_) => colliding.push(cfg),
        }
    }
    eprintln!(
        "{} free, {} colliding configurations",
        free.len(),
        colliding.len()
    );
    let grasp = Attachment {
        object: MovableId::new(0),
        shape: Shape::cuboid(0.06, 0.06, 0.06),
        link: 8,
        link_from_object: Pose::translation(0.0, 0.0, 0.14),
    };

    let mut g = c.benchmark_group("robot_vs_world");
    for (name, set) in [("free", &free), ("colliding", &colliding)] {
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % set.len();
                let s = RobotState {
                    geometry: &geometry,
                    link_poses: &set[i],
                    held: None,
                };
                black_box(checker.robot_vs_world(&s, &scene, &objects, ObjectFilter::All))
            })
        });
    }
    let mut i = 0;
    g.bench_function("free_holding", |b| {
        b.iter(|| {
            i = (i + 1) % free.len();
            let s = RobotState {
                geometry: &geometry,
                link_poses: &free[i],
                held: Some(&grasp),
            };
            black_box(checker.robot_vs_world(&s, &scene, &objects, ObjectFilter::All))
        })
    });
    g.finish();

    let mut g = c.benchmark_group("other");
    let mut i = 0;
    g.bench_function("self_collision_free_configs", |b| {
        b.iter(|| {
            i = (i + 1) % free.len();
            let s = RobotState {
                geometry: &geometry,
                link_poses: &free[i],
                held: Some(&grasp),
            };
            black_box(checker.self_collision(&s))
        })
    });
    let other = robot(1);
    let mut i = 0;
    g.bench_function("robot_vs_robot_free_configs", |b| {
        b.iter(|| {
            i = (i + 1) % (free.len() - 1);
            let a = RobotState {
                geometry: &geometry,
                link_poses: &free[i],
                held: Some(&grasp),
            };
            let b2 = RobotState {
                geometry: &other,
                link_poses: &free[i + 1],
                held: None,
            };
            black_box(checker.robot_vs_robot(&a, &b2))
        })
    });
    g.finish();
    eprintln!("{:?}", checker.counters());
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4))
        .sample_size(50);
    targets = bench
}
criterion_main!(benches);
