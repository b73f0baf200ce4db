//! Composite search on the two-robot crossing (fixtures/crossing.ron): r1 and r2 swap rooms
//! through the 1 m opening, on prm base roadmaps built once. Measures the whole `drrt::plan`
//! (greedy + random expansion, re-timing) and the search without re-timing.

#![allow(missing_docs, clippy::unwrap_used)] // bench harness

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{Criterion, criterion_group, criterion_main};
use drrt::{CompositeProblem, Options, RobotTrack, Segment};
use hcsp_core::BasePose;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::time::Duration;

fn crossing(c: &mut Criterion) {
    let sc = scenario("crossing.ron");
    let ends = [
        (
            BasePose::new(-5.0, -1.0, 0.0),
            BasePose::new(-1.2, -1.8, 0.0),
        ),
        (BasePose::new(-1.0, -0.6, PI), BasePose::new(-5.0, -2.5, PI)),
    ];
    let maps: Vec<_> = ends
        .iter()
        .enumerate()
        .map(|(r, &(s, g))| base_roadmap(&sc, robot(r), s, g, r as u64 + 1))
        .collect();
    let tracks: Vec<RobotTrack> = maps
        .iter()
        .enumerate()
        .map(|(r, map)| {
            let action = sc.problem().plan.sequence(robot(r))[0];
            let seg = Segment::base(map, sc.problem().robot(robot(r)).home, action).completing();
            RobotTrack {
                robot: robot(r),
                model: sc.model(robot(r)),
                geometry: sc.geometry(robot(r)),
                start: seg.config(seg.start),
                segments: vec![seg],
            }
        })
        .collect();
    let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[]).unwrap();
    let mut group = c.benchmark_group("drrt");
    group
        .measurement_time(Duration::from_secs(4))
        .sample_size(20);
    for (name, retime) in [("crossing", true), ("crossing_no_retime", false)] {
        let options = Options {
            retime,
            ..Options::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let plan = drrt::plan(&problem, &options, &mut rng).unwrap();
        println!(
            "{name}: makespan {:.2} s ({} steps), {} roadmap vertices, {:?}",
            plan.makespan,
            plan.makespan_steps,
            maps.iter().map(|m| m.vertex_count()).sum::<usize>(),
            plan.stats
        );
        group.bench_function(name, |b| {
            b.iter(|| {
                let mut rng = ChaCha8Rng::seed_from_u64(3);
                drrt::plan(&problem, &options, &mut rng).unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, crossing);
criterion_main!(benches);
