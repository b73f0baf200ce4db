//! IK solves per second and success rate on random reachable targets (tcp
//! poses from FK of random in-limit arm configurations, base at the origin), for each
//! bundled model: the Panda and the KUKA iiwa 14.

use criterion::{Criterion, criterion_group, criterion_main};
use hcsp_core::{ArmConfig, BasePose, Pose, RobotConfig};
use kin::{IkOptions, IkSolver, RobotModel};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn targets(m: &RobotModel, n: usize, seed: u64) -> Vec<Pose> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (lo, hi) = (m.arm_lower(), m.arm_upper());
    (0..n)
        .map(|_| {
            let arm = ArmConfig(std::array::from_fn(|k| rng.random_range(lo[k]..hi[k])));
            m.tcp_pose(&RobotConfig {
                base: BasePose::default(),
                arm,
            })
        })
        .collect()
}

/// The bundled models, each with its benchmark id: the Panda's is the id the history in
/// docs/PERFORMANCE.md uses.
const MODELS: [(&str, &str, &str); 2] = [
    ("mobile_panda.urdf", "panda_tcp", "solve_random_reachable"),
    (
        "mobile_iiwa14.urdf",
        "iiwa_tcp",
        "solve_random_reachable_iiwa14",
    ),
];

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("ik");
    g.measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    for (file, tcp, id) in MODELS {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/robots")
            .join(file);
        let m = RobotModel::from_urdf_file(&path, tcp).expect("fixture loads");
        let opts = IkOptions::default();
        let base = BasePose::default();

        // One timed pass over 10,000 targets: throughput and success rate (`cargo xtask
        // peers` reads this line, by the model's file name).
        let ts = targets(&m, 10_000, 2);
        let mut solver = IkSolver::new();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let start = Instant::now();
        let ok = ts
            .iter()
            .filter(|t| solver.solve(&m, &base, t, None, &mut rng, &opts).is_ok())
            .count();
        let secs = start.elapsed().as_secs_f64();
        let cnt = solver.counters();
        println!(
            "ik: {file}, {} targets, success {:.2}%, {:.0} solves/s, {:.2} attempts and {:.1} iterations per solve",
            ts.len(),
            100.0 * ok as f64 / ts.len() as f64,
            ts.len() as f64 / secs,
            cnt.attempts as f64 / cnt.solves as f64,
            cnt.iterations as f64 / cnt.solves as f64
        );

        let mut i = 0;
        g.bench_function(id, |b| {
            b.iter(|| {
                i = (i + 1) % ts.len();
                black_box(
                    solver
                        .solve(&m, &base, black_box(&ts[i]), None, &mut rng, &opts)
                        .is_ok(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
