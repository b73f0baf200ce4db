//! Base-pose sampling for a target (Step 2): where to park the base so the
//! arm can reach a tcp pose.

use hcsp_core::{BasePose, Robot, wrap_angle};
use nalgebra::Point3;
use rand::{Rng, RngExt};

/// Where [`BaseSampler`] may put the base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseSamplerOptions {
    /// Smallest horizontal distance from the base centre to the target (m).
    pub min_radius: f64,
    /// Largest horizontal distance from the base centre to the target (m).
    pub max_radius: f64,
    /// The yaw faces the target up to a uniform jitter in ±this (rad).
    pub yaw_jitter: f64,
    /// Candidates drawn before giving up.
    pub max_attempts: usize,
}

impl Default for BaseSamplerOptions {
    /// Radii for the mobile Panda: the arm sits 0.15 m ahead of the base
    /// centre and reaches comfortably 0.3–0.7 m horizontally from its
    /// shoulder axis, so targets 0.45–0.85 m from the base centre; the base's
    /// half width is 0.3 m, so the lower radius keeps a target on a table edge
    /// outside the base.
    fn default() -> Self {
        Self {
            min_radius: 0.45,
            max_radius: 0.85,
            yaw_jitter: 0.15,
            max_attempts: 64,
        }
    }
}

/// Samples base poses around a target: positions uniform (by area) in the
/// annulus [`min_radius`, `max_radius`] around the target's horizontal
/// position, inside the problem's x and y ranges, yaw facing the target (base
/// +x towards it) plus a small jitter, accepted only if the caller's `is_free`
/// says the base (arm at home) is collision-free there. Which obstacles count
/// is the caller's business.
///
/// [`min_radius`]: BaseSamplerOptions::min_radius
/// [`max_radius`]: BaseSamplerOptions::max_radius
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseSampler {
    /// The sampling options.
    pub options: BaseSamplerOptions,
}

impl BaseSampler {
    /// A sampler with these options.
    pub fn new(options: BaseSamplerOptions) -> Self {
        Self { options }
    }

    /// The first free candidate, or `None` after
    /// [`max_attempts`](BaseSamplerOptions::max_attempts) candidates (or at
    /// once, if the annulus misses the x/y ranges entirely). Deterministic for
    /// a given RNG state.
    pub fn sample<R: Rng + ?Sized>(
        &self,
        target: &Point3<f64>,
        x_range: [f64; 2],
        y_range: [f64; 2],
        rng: &mut R,
        mut is_free: impl FnMut(&BasePose) -> bool,
    ) -> Option<BasePose> {
        let o = &self.options;
        let (r0, r1) = (
            o.min_radius.max(0.0),
            o.max_radius.max(o.min_radius.max(0.0)),
        );
        // The annulus's bounding box must meet the allowed rectangle.
        if !(x_range[0] <= x_range[1] && y_range[0] <= y_range[1])
            || target.x + r1 < x_range[0]
            || target.x - r1 > x_range[1]
            || target.y + r1 < y_range[0]
            || target.y - r1 > y_range[1]
        {
            return None;
        }
        for _ in 0..o.max_attempts {
            let r = if r1 > r0 {
                rng.random_range(r0 * r0..r1 * r1).sqrt()
            } else {
                r0
            };
            let phi = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let x = target.x + r * phi.cos();
            let y = target.y + r * phi.sin();
            // Draw the jitter before the range test so that the number of
            // draws per candidate is fixed.
            let jitter = if o.yaw_jitter > 0.0 {
                rng.random_range(-o.yaw_jitter..o.yaw_jitter)
            } else {
                0.0
            };
            if x < x_range[0] || x > x_range[1] || y < y_range[0] || y > y_range[1] {
                continue;
            }
            let yaw = wrap_angle((target.y - y).atan2(target.x - x) + jitter);
            let base = BasePose::new(x, y, yaw);
            if is_free(&base) {
                return Some(base);
            }
        }
        None
    }
}

impl BaseSampler {
    /// Where `robot`'s base may stand to reach `target`: for a mobile base, [`sample`](Self::sample)
    /// inside its `base_limits`; for a [fixed](hcsp_core::BaseKind::Fixed) one, its start base
    /// pose if `is_free` accepts it (the only candidate; no draw from `rng`), else `None`.
    pub fn sample_for<R: Rng + ?Sized>(
        &self,
        robot: &Robot,
        target: &Point3<f64>,
        rng: &mut R,
        mut is_free: impl FnMut(&BasePose) -> bool,
    ) -> Option<BasePose> {
        if robot.is_fixed() {
            let base = robot.start.base;
            return is_free(&base).then_some(base);
        }
        let limits = robot.base_limits;
        self.sample(target, limits.x, limits.y, rng, is_free)
    }
}

/// [`BaseSampler::sample`] with the given options, as a free function.
pub fn sample_base_pose<R: Rng + ?Sized>(
    options: &BaseSamplerOptions,
    target: &Point3<f64>,
    x_range: [f64; 2],
    y_range: [f64; 2],
    rng: &mut R,
    is_free: impl FnMut(&BasePose) -> bool,
) -> Option<BasePose> {
    BaseSampler::new(*options).sample(target, x_range, y_range, rng, is_free)
}
