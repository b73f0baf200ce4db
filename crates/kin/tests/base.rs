//! Base-pose sampling around a target.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::{BasePose, wrap_angle};
use kin::{BaseSampler, BaseSamplerOptions, sample_base_pose};
use nalgebra::Point3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn samples_stay_in_limits_in_the_annulus_and_face_the_target() {
    let opts = BaseSamplerOptions::default();
    let sampler = BaseSampler::new(opts);
    let target = Point3::new(1.0, 0.5, 0.75);
    // The allowed rectangle cuts the annulus: x only up to 1.2, y ≥ 0.
    let (xr, yr) = ([-1.0, 1.2], [0.0, 3.0]);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..500 {
        let b = sampler.sample(&target, xr, yr, &mut rng, |_| true).unwrap();
        assert!(
            b.x >= xr[0] && b.x <= xr[1] && b.y >= yr[0] && b.y <= yr[1],
            "{b:?}"
        );
        let r = ((b.x - target.x).powi(2) + (b.y - target.y).powi(2)).sqrt();
        assert!(
            r >= opts.min_radius - 1e-12 && r <= opts.max_radius + 1e-12,
            "radius {r}"
        );
        let facing = (target.y - b.y).atan2(target.x - b.x);
        assert!(
            wrap_angle(b.yaw - facing).abs() <= opts.yaw_jitter + 1e-12,
            "{b:?} does not face the target"
        );
    }
}

#[test]
fn the_callers_collision_test_decides() {
    let target = Point3::new(0.0, 0.0, 0.7);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut asked = 0;
    // Only bases west of the target are free.
    let b = sample_base_pose(
        &BaseSamplerOptions::default(),
        &target,
        [-5.0, 5.0],
        [-5.0, 5.0],
        &mut rng,
        |b| {
            asked += 1;
            b.x < -0.5
        },
    )
    .unwrap();
    assert!(b.x < -0.5 && asked >= 1);
    // Nothing free: None after max_attempts candidates.
    let mut asked = 0;
    let opts = BaseSamplerOptions::default();
    let none = sample_base_pose(&opts, &target, [-5.0, 5.0], [-5.0, 5.0], &mut rng, |_| {
        asked += 1;
        false
    });
    assert_eq!(none, None);
    assert_eq!(asked, opts.max_attempts);
    // Limits that miss the annulus: None without asking.
    let none = sample_base_pose(&opts, &target, [3.0, 4.0], [-5.0, 5.0], &mut rng, |_| {
        panic!("asked")
    });
    assert_eq!(none, None);
}

#[test]
fn same_seed_same_base() {
    let target = Point3::new(2.0, -1.0, 0.7);
    let draw = |seed| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        BaseSampler::default().sample(&target, [-9.0, 9.0], [-9.0, 9.0], &mut rng, |_| true)
    };
    let a: Option<BasePose> = draw(5);
    assert_eq!(a, draw(5));
    assert_ne!(a, draw(6));
}

/// A fixed base is never sampled elsewhere: `sample_for` offers its start base pose, whatever
/// the target, draws nothing from the RNG, and gives `None` when the caller refuses that pose.
/// A mobile robot samples inside its limits as `sample` does.
#[test]
fn a_fixed_base_is_only_ever_its_start_pose() {
    use rand::Rng;
    let fixtures = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let fixed = hcsp_core::Problem::load(fixtures.join("fixed_arm.ron")).unwrap();
    let robot = &fixed.robots[0];
    assert!(robot.is_fixed());
    let sampler = BaseSampler::default();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for target in [
        Point3::new(0.55, 0.5, 0.7),
        Point3::new(-0.6, 0.0, 0.7),
        Point3::new(5.0, 5.0, 0.7),
    ] {
        let mut asked = Vec::new();
        let b = sampler.sample_for(robot, &target, &mut rng, |b| {
            asked.push(*b);
            true
        });
        assert_eq!(b, Some(robot.start.base));
        assert_eq!(asked, vec![robot.start.base], "one candidate only");
    }
    assert_eq!(
        rng.next_u64(),
        ChaCha8Rng::seed_from_u64(3).next_u64(),
        "the RNG is untouched"
    );
    let refused = sampler.sample_for(robot, &Point3::new(0.55, 0.5, 0.7), &mut rng, |_| false);
    assert_eq!(refused, None);

    let mobile = hcsp_core::Problem::load(fixtures.join("single.ron")).unwrap();
    let robot = &mobile.robots[0];
    let target = Point3::new(1.5, 0.0, 0.7);
    let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(4), ChaCha8Rng::seed_from_u64(4));
    let l = robot.base_limits;
    assert_eq!(
        sampler.sample_for(robot, &target, &mut a, |_| true),
        sampler.sample(&target, l.x, l.y, &mut b, |_| true),
        "a mobile robot samples within its limits"
    );
}
