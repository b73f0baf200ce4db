//! Properties of the spaces: the base metric is a metric that takes yaw the short way, the
//! interpolation is a geodesic of it, and edge sampling respects the resolution.

#![allow(clippy::unwrap_used)] // tests may unwrap

use hcsp_core::{BaseLimits, BasePose};
use prm::{BaseSpace, JointSpace, Space, yaw_difference};
use proptest::prelude::*;
use std::f64::consts::PI;

fn space() -> BaseSpace {
    BaseSpace::new(BaseLimits {
        x: [-5.0, 5.0],
        y: [-5.0, 5.0],
    })
}

fn pose() -> impl Strategy<Value = BasePose> {
    (-5.0..5.0f64, -5.0..5.0f64, -PI..PI).prop_map(|(x, y, yaw)| BasePose::new(x, y, yaw))
}

proptest! {
    #[test]
    fn base_distance_is_a_metric(a in pose(), b in pose(), c in pose()) {
        let s = space();
        let (ab, ba) = (s.distance(&a, &b), s.distance(&b, &a));
        prop_assert!(ab >= 0.0);
        prop_assert!((ab - ba).abs() < 1e-12);
        prop_assert!(s.distance(&a, &a) == 0.0);
        prop_assert!(s.distance(&a, &c) <= ab + s.distance(&b, &c) + 1e-9);
        // Never more than half a turn of yaw.
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        prop_assert!(ab <= (dx * dx + dy * dy + (s.yaw_weight * PI).powi(2)).sqrt() + 1e-12);
    }

    #[test]
    fn base_interpolation_is_a_geodesic(a in pose(), b in pose(), t in 0.0..=1.0f64) {
        let s = space();
        prop_assume!(yaw_difference(a.yaw, b.yaw).abs() < PI - 1e-6); // half a turn is ambiguous
        let q = s.interpolate(&a, &b, t);
        let d = s.distance(&a, &b);
        prop_assert!((s.distance(&a, &q) - t * d).abs() < 1e-9);
        prop_assert!((s.distance(&q, &b) - (1.0 - t) * d).abs() < 1e-9);
        prop_assert!(q.yaw > -PI && q.yaw <= PI);
        prop_assert!(s.distance(&s.interpolate(&a, &b, 1.0), &b) < 1e-12);
    }

    #[test]
    fn base_edge_points_are_within_the_resolution(a in pose(), b in pose()) {
        let s = space();
        let n = s.interior_samples(&a, &b);
        let mut prev = a;
        for k in 1..=n + 1 {
            let q = s.interpolate(&a, &b, k as f64 / (n + 1) as f64);
            prop_assert!((q.x - prev.x).hypot(q.y - prev.y) <= s.linear_resolution + 1e-12);
            prop_assert!(yaw_difference(prev.yaw, q.yaw).abs() <= s.angular_resolution + 1e-12);
            prev = q;
        }
    }

    #[test]
    fn joint_edge_points_are_within_the_resolution(
        a in prop::array::uniform7(-2.0..2.0f64),
        b in prop::array::uniform7(-2.0..2.0f64),
    ) {
        let s = JointSpace::new([-2.0; 7], [2.0; 7], 0.05);
        let n = s.interior_samples(&a, &b);
        let mut prev = a;
        for k in 1..=n + 1 {
            let q = s.interpolate(&a, &b, k as f64 / (n + 1) as f64);
            for j in 0..7 {
                prop_assert!((q[j] - prev[j]).abs() <= 0.05 + 1e-12);
            }
            // Points between two configurations of the space are in it.
            prop_assert!(s.contains(&q), "{q:?}");
            prev = q;
        }
        // The last point is b (up to rounding in a + (b - a) · 1).
        for j in 0..7 {
            prop_assert!((prev[j] - b[j]).abs() <= 1e-12, "{prev:?} vs {b:?}");
        }
    }

    #[test]
    fn samples_stay_inside_the_limits(seed in any::<u64>()) {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let s = space();
        let arm = JointSpace::new([-1.0, 0.5], [1.0, 0.6], 0.05);
        for _ in 0..50 {
            prop_assert!(s.contains(&s.sample(&mut rng)));
            prop_assert!(arm.contains(&arm.sample(&mut rng)));
        }
    }
}
