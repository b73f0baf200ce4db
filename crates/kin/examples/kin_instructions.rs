//! A fixed workload for counting instructions (load-independent, unlike
//! wall time on a shared machine): `fk N` runs N full forward kinematics,
//! `tcp N` N tcp-only forward kinematics, `ik N` N IK solves on random
//! reachable targets. Run under
//! `valgrind --tool=callgrind` and divide the inclusive cost of
//! `RobotModel::fk` / `IkSolver::solve` by N (see docs/PERFORMANCE.md).

use hcsp_core::{ArmConfig, BasePose, Pose, RobotConfig};
use kin::{IkOptions, IkSolver, RobotModel};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("fk", String::as_str);
    let n: usize = args.get(2).map_or(Ok(100_000), |s| s.parse())?;
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
    let m = RobotModel::from_urdf_file(&path, "panda_tcp")?;
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let (lo, hi) = (m.arm_lower(), m.arm_upper());
    let mut arm = || ArmConfig(std::array::from_fn(|k| rng.random_range(lo[k]..hi[k])));
    match what {
        "fk" => {
            let configs: Vec<RobotConfig> = (0..1024)
                .map(|i| RobotConfig {
                    base: BasePose::new(0.1 * i as f64, -0.05 * i as f64, 0.01 * i as f64),
                    arm: arm(),
                })
                .collect();
            let mut out = vec![Pose::identity(); m.link_count()];
            for i in 0..n {
                m.fk(black_box(&configs[i & 1023]), &mut out);
                black_box(&out);
            }
        }
        "tcp" => {
            let configs: Vec<RobotConfig> = (0..1024)
                .map(|_| RobotConfig {
                    base: BasePose::default(),
                    arm: arm(),
                })
                .collect();
            for i in 0..n {
                black_box(m.tcp_pose(black_box(&configs[i & 1023])));
            }
        }
        "ik" => {
            let base = BasePose::default();
            let targets: Vec<Pose> = (0..n)
                .map(|_| m.tcp_pose(&RobotConfig { base, arm: arm() }))
                .collect();
            let mut solver = IkSolver::new();
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let opts = IkOptions::default();
            let ok = targets
                .iter()
                .filter(|t| solver.solve(&m, &base, t, None, &mut rng, &opts).is_ok())
                .count();
            println!("ik: {ok}/{n} solved, {:?}", solver.counters());
        }
        other => return Err(format!("unknown workload {other:?} (fk, tcp or ik)").into()),
    }
    Ok(())
}
