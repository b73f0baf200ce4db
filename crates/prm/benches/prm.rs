//! Roadmap solve times in the Fig. 1 scene: the 7-DoF arm reaching over the shelf top and down
//! behind it (r1 parked in front of the shelf), the arm reaching into the cabinet (r2), and r1's
//! base crossing the opening between the rooms (from (−5, −1, 0) to (−1, −1, 0), limits widened
//! into the right room).
//!
//! Each solve builds a fresh roadmap with its own seed. First a table over 200 seeds per setting
//! (median / p90 solve time, roadmap size, checks), comparing neighbour degrees; then criterion
//! on the default setting.

#[path = "../tests/common/mod.rs"]
mod common;

use common::*;
use criterion::{Criterion, criterion_group, criterion_main};
use prm::{ArmRoadmap, ArmSpace, BaseRoadmap, BaseSpace, Degree, Limits, Params, RobotValidity};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// What one solve produced.
struct Run {
    secs: f64,
    vertices: usize,
    edges: usize,
    edge_checks: u64,
    config_checks: u64,
}

fn solve_arm(
    validity: &mut RobotValidity<'_>,
    space: ArmSpace,
    home: [f64; 7],
    goal: [f64; 7],
    params: Params,
    seed: u64,
) -> Run {
    let t = Instant::now();
    let mut map = ArmRoadmap::new(space, home, goal, params, validity).expect("valid ends");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let path = map.solve(validity, &mut rng, Limits::samples(50_000));
    let secs = t.elapsed().as_secs_f64();
    black_box(path.expect("solved"));
    let c = map.counters();
    Run {
        secs,
        vertices: map.vertex_count(),
        edges: map.edge_count(),
        edge_checks: c.edge_checks,
        config_checks: c.config_checks,
    }
}

fn solve_base(
    validity: &mut RobotValidity<'_>,
    space: BaseSpace,
    params: Params,
    seed: u64,
) -> Run {
    let t = Instant::now();
    let mut map =
        BaseRoadmap::new(space, CROSS_START, CROSS_GOAL, params, validity).expect("valid ends");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let path = map.solve(validity, &mut rng, Limits::samples(50_000));
    let secs = t.elapsed().as_secs_f64();
    black_box(path.expect("solved"));
    let c = map.counters();
    Run {
        secs,
        vertices: map.vertex_count(),
        edges: map.edge_count(),
        edge_checks: c.edge_checks,
        config_checks: c.config_checks,
    }
}

fn report(name: &str, runs: &mut [Run]) {
    runs.sort_by(|a, b| a.secs.total_cmp(&b.secs));
    let n = runs.len();
    let median = runs[n / 2].secs * 1e3;
    let p90 = runs[n * 9 / 10].secs * 1e3;
    let mean = |f: fn(&Run) -> f64| runs.iter().map(f).sum::<f64>() / n as f64;
    let mut vs: Vec<usize> = runs.iter().map(|r| r.vertices).collect();
    vs.sort_unstable();
    println!(
        "{name:<32} median {median:7.3} ms  p90 {p90:7.3} ms  vertices median {:5} mean {:7.1}  edges mean {:8.1}  edge checks {:6.1}  configurations checked {:8.1}",
        vs[n / 2],
        mean(|r| r.vertices as f64),
        mean(|r| r.edges as f64),
        mean(|r| r.edge_checks as f64),
        mean(|r| r.config_checks as f64),
    );
}

/// (name, degree, first batch, growth).
const SETTINGS: [(&str, Degree, usize, f64); 7] = [
    ("k=6, batch 8 +50%", Degree::Fixed(6), 8, 0.5),
    ("k=10, batch 8 +50%", Degree::Fixed(10), 8, 0.5),
    ("k=15, batch 8 +50%", Degree::Fixed(15), 8, 0.5),
    ("PRM* k, batch 8 +50%", Degree::PrmStar, 8, 0.5),
    ("k=10, batch 32", Degree::Fixed(10), 32, 0.0),
    ("k=10, batch 8", Degree::Fixed(10), 8, 0.0),
    ("k=10, batch 2 +100%", Degree::Fixed(10), 2, 1.0),
];

fn bench(c: &mut Criterion) {
    let sc = fig1();
    let (mut arm_validity, home, goal) = arm_problem(&sc);
    let arm_space = ArmSpace::of_model(sc.model(r1()));
    let (mut cab_validity, cab_home, cab_goal) = cabinet_problem(&sc);
    let cab_space = ArmSpace::of_model(sc.model(r2()));
    let mut base_validity = base_problem(&sc);
    let base_space = BaseSpace::new(widened_r1_limits());
    let seeds = 200;

    for (name, degree, batch, growth) in SETTINGS {
        let params = Params {
            degree,
            batch,
            growth,
            ..Params::default()
        };
        let mut runs: Vec<Run> = (0..seeds)
            .map(|s| solve_arm(&mut arm_validity, arm_space, home, goal, params, s))
            .collect();
        report(&format!("arm, {name}"), &mut runs);
    }
    for (name, degree, batch, growth) in SETTINGS {
        let params = Params {
            degree,
            batch,
            growth,
            ..Params::default()
        };
        let mut runs: Vec<Run> = (0..seeds)
            .map(|s| solve_arm(&mut cab_validity, cab_space, cab_home, cab_goal, params, s))
            .collect();
        report(&format!("cabinet, {name}"), &mut runs);
    }
    for (name, degree, batch, growth) in SETTINGS {
        let params = Params {
            degree,
            batch,
            growth,
            ..Params::default()
        };
        let mut runs: Vec<Run> = (0..seeds)
            .map(|s| solve_base(&mut base_validity, base_space, params, s))
            .collect();
        report(&format!("base, {name}"), &mut runs);
    }

    let mut g = c.benchmark_group("prm");
    g.measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    let params = Params::default();
    let mut seed = 0;
    g.bench_function("arm_over_shelf", |b| {
        b.iter(|| {
            seed += 1;
            solve_arm(&mut arm_validity, arm_space, home, goal, params, seed).vertices
        })
    });
    g.bench_function("arm_into_cabinet", |b| {
        b.iter(|| {
            seed += 1;
            solve_arm(
                &mut cab_validity,
                cab_space,
                cab_home,
                cab_goal,
                params,
                seed,
            )
            .vertices
        })
    });
    g.bench_function("base_through_opening", |b| {
        b.iter(|| {
            seed += 1;
            solve_base(&mut base_validity, base_space, params, seed).vertices
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
