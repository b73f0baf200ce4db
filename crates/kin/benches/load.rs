//! Loading stays near-linear (issue 22): a robot model with 100 and 1,000
//! links, a problem with 1,000 and 10,000 movable objects. Before the fix,
//! 1,000 links took 68 s (`always_touching_pairs`, O(n⁴)) and 100,000 objects
//! over a minute (the initial object check, O(n²)); docs/PERFORMANCE.md has
//! the figures.

use criterion::{Criterion, criterion_group, criterion_main};
use hcsp_core::Problem;
use kin::{RobotModel, Scenario};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// The fixture robot with two chains of small boxes (fixed joints), `total`
/// links in all: one chain down from panda_link0, one along the hand.
fn urdf_with_links(total: usize) -> String {
    let text = std::fs::read_to_string(fixtures().join("robots/mobile_panda.urdf"))
        .expect("fixture readable");
    let extra = (total - 17) / 2;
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

/// single.ron with a 5.2 m slab far from the robot holding small spheres 5 cm
/// apart: `n` movable objects in all (single.ron's box is one).
fn problem_with_objects(n: usize) -> String {
    let src = std::fs::read_to_string(fixtures().join("single.ron")).expect("fixture readable");
    let side = (n as f64).sqrt().ceil() as usize;
    let objects: String = (0..n - 1)
        .map(|i| {
            let (x, y) = (
                17.5 + (i % side) as f64 * 0.05,
                -2.5 + (i / side) as f64 * 0.05,
            );
            format!(
                "Movable(name: \"o{i}\", shape: Sphere(radius: 0.02), pose: (xyz: ({x:.3}, {y:.3}, 0.12)), region: \"slab\"),\n"
            )
        })
        .collect();
    src.replacen(
        "    ],\n    regions: [",
        "Fixed(name: \"slab\", shape: Box(half_extents: (2.6, 2.6, 0.05)), pose: (xyz: (20.0, 0.0, 0.05))),\n    ],\n    regions: [",
        1,
    )
    .replacen(
        "    ],\n    movable: [\n",
        &format!("Region(name: \"slab\", on: \"slab\", frame: (xyz: (0.0, 0.0, 0.05)), half_extents: (2.6, 2.6)),\n    ],\n    movable: [\n{objects}"),
        1,
    )
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("load");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    for links in [100, 1000] {
        let text = urdf_with_links(links);
        g.bench_function(format!("urdf_{links}_links"), |b| {
            b.iter(|| {
                black_box(
                    RobotModel::from_urdf_str(black_box(&text), "panda_tcp", "bench.urdf")
                        .expect("loads"),
                )
            })
        });
    }
    let file = fixtures().join("single.ron");
    for n in [1000, 10_000] {
        let text = problem_with_objects(n);
        g.bench_function(format!("problem_{n}_objects"), |b| {
            b.iter(|| {
                let p = Problem::from_ron_str(black_box(&text), &file).expect("problem loads");
                black_box(Scenario::new(p, &file).expect("scenario loads"))
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
