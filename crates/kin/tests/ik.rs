//! Inverse kinematics: round trips through FK, limits, determinism.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::{ArmConfig, BasePose, RobotConfig};
use kin::{IkOptions, IkSolver, RobotModel};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

fn model() -> RobotModel {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
    RobotModel::from_urdf_file(&path, "panda_tcp").unwrap()
}

fn random_arm(m: &RobotModel, rng: &mut ChaCha8Rng) -> ArmConfig {
    let (lo, hi) = (m.arm_lower(), m.arm_upper());
    ArmConfig(std::array::from_fn(|k| rng.random_range(lo[k]..hi[k])))
}

/// The second bundled model: a KUKA LBR iiwa 14 on the same base.
fn iiwa() -> RobotModel {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_iiwa14.urdf");
    RobotModel::from_urdf_file(&path, "iiwa_tcp").unwrap()
}

#[test]
fn ik_round_trips_random_reachable_targets() {
    round_trips(&model());
}

#[test]
fn ik_round_trips_random_reachable_targets_of_the_iiwa() {
    // Nothing model-specific in the solver: the iiwa's chain comes from its URDF alone.
    let m = iiwa();
    assert_eq!(m.joint_names()[3], "iiwa_joint_1");
    round_trips(&m);
}

fn round_trips(m: &RobotModel) {
    let opts = IkOptions::default();
    let mut solver = IkSolver::new();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for base in [BasePose::default(), BasePose::new(1.5, -2.0, 2.2)] {
        let n = 500;
        let mut ok = 0;
        for _ in 0..n {
            let target = m.tcp_pose(&RobotConfig {
                base,
                arm: random_arm(m, &mut rng),
            });
            if let Ok(arm) = solver.solve(m, &base, &target, None, &mut rng, &opts) {
                ok += 1;
                assert!(
                    m.arm_within_limits(&arm).is_ok(),
                    "{arm:?} outside the limits"
                );
                let reached = m.tcp_pose(&RobotConfig { base, arm });
                let dp = (reached.translation.vector - target.translation.vector).norm();
                let dr = reached.rotation.angle_to(&target.rotation);
                assert!(dp <= opts.position_tolerance, "position error {dp}");
                assert!(dr <= opts.orientation_tolerance, "orientation error {dr}");
            }
        }
        let rate = ok as f64 / n as f64;
        assert!(rate >= 0.95, "success rate {rate} at base {base:?}");
    }
    assert!(solver.counters().solves == 1000);
}

#[test]
fn same_rng_seed_gives_the_same_answer() {
    let m = model();
    let opts = IkOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let target = m.tcp_pose(&RobotConfig {
        base: BasePose::default(),
        arm: random_arm(&m, &mut rng),
    });
    let solve = |seed: u64| {
        let mut r = ChaCha8Rng::seed_from_u64(seed);
        IkSolver::new().solve(&m, &BasePose::default(), &target, None, &mut r, &opts)
    };
    let a = solve(3).unwrap();
    assert_eq!(a, solve(3).unwrap());
    // A different stream may land on another of the arm's redundant
    // solutions, but it is a solution: it reaches the target within the
    // tolerances and the limits.
    let b = solve(4).expect("a reachable target is reached from another stream too");
    let reached = m.tcp_pose(&RobotConfig {
        base: BasePose::default(),
        arm: b,
    });
    let dp = (reached.translation.vector - target.translation.vector).norm();
    assert!(dp <= opts.position_tolerance, "position error {dp}");
    assert!(reached.rotation.angle_to(&target.rotation) <= opts.orientation_tolerance);
    assert!(m.arm_within_limits(&b).is_ok(), "{b:?}");
}

#[test]
fn seeded_ik_near_the_answer_stays_near_it() {
    let m = model();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let arm = ArmConfig([0.2, -0.3, 0.1, -2.0, 0.1, 1.9, 0.7]);
    let target = m.tcp_pose(&RobotConfig {
        base: BasePose::default(),
        arm,
    });
    let mut seed = arm;
    seed.0[3] += 0.05;
    let got = IkSolver::new()
        .solve(
            &m,
            &BasePose::default(),
            &target,
            Some(&seed),
            &mut rng,
            &IkOptions::default(),
        )
        .unwrap();
    let dist: f64 = got.0.iter().zip(arm.0).map(|(a, b)| (a - b).abs()).sum();
    assert!(dist < 0.1, "seeded solve wandered to {got:?}");
}

#[test]
fn unreachable_target_fails_at_once() {
    let m = model();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let far = nalgebra::Isometry3::translation(3.0, 0.0, 1.0);
    let err = IkSolver::new()
        .solve(
            &m,
            &BasePose::default(),
            &far,
            None,
            &mut rng,
            &IkOptions::default(),
        )
        .unwrap_err();
    assert!(err.unreachable);
    assert_eq!(err.attempts, 0);
    assert!(err.to_string().contains("beyond the arm's reach"));
}
