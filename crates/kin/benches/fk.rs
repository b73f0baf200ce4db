//! Full forward kinematics (all links) and the tcp-only path.

use criterion::{Criterion, criterion_group, criterion_main};
use hcsp_core::{ArmConfig, BasePose, Pose, RobotConfig};
use kin::RobotModel;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
    let m = RobotModel::from_urdf_file(&path, "panda_tcp").expect("fixture loads");
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (lo, hi) = (m.arm_lower(), m.arm_upper());
    let configs: Vec<RobotConfig> = (0..1024)
        .map(|_| RobotConfig {
            base: BasePose::new(
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.0..3.0),
            ),
            arm: ArmConfig(std::array::from_fn(|k| rng.random_range(lo[k]..hi[k]))),
        })
        .collect();
    let mut out = vec![Pose::identity(); m.link_count()];
    let mut g = c.benchmark_group("fk");
    g.measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    let mut i = 0;
    g.bench_function(format!("full_{}_links", m.link_count()), |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            m.fk(black_box(&configs[i]), &mut out);
            black_box(&out);
        })
    });
    g.bench_function("tcp_pose", |b| {
        b.iter(|| {
            i = (i + 1) & 1023;
            black_box(m.tcp_pose(black_box(&configs[i])))
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
