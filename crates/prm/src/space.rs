//! Configuration spaces a roadmap lives in: sampling inside limits, a metric, straight-line
//! interpolation, the edge resolution, and an embedding into ℝᴷ for the kd-tree.

use hcsp_core::{BaseLimits, BasePose, wrap_angle};
use rand::{Rng, RngExt};
use std::f64::consts::PI;
use std::fmt::Debug;

/// A configuration space: what a roadmap needs to know about its configurations.
///
/// `K` is the dimension of [`embed`](Self::embed), the point the kd-tree stores. Neighbours are
/// the nearest in the embedding; edge costs and the A* heuristic use [`distance`](Self::distance).
pub trait Space<const K: usize> {
    /// A configuration.
    type Config: Copy + Debug + PartialEq;

    /// Number of degrees of freedom (the `d` of PRM*'s `k = e(1 + 1/d) log n`).
    const DOF: usize;

    /// A configuration drawn uniformly inside the limits, from the caller's random stream.
    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Self::Config;

    /// A configuration drawn near `q`: uniformly in the box of half-width `radius` around it
    /// (in each coordinate, clipped to the limits). Narrow passages start at a roadmap's ends —
    /// an arm reaching into a shelf — and uniform samples rarely land there; see
    /// [`Params::near_ends`](crate::Params::near_ends). The default ignores `q` and samples
    /// uniformly, for spaces where that is good enough.
    fn sample_near<R: Rng + ?Sized>(
        &self,
        q: &Self::Config,
        radius: f64,
        rng: &mut R,
    ) -> Self::Config {
        let _ = (q, radius);
        self.sample(rng)
    }

    /// The metric: edge cost and A* heuristic (a true metric, so the heuristic is consistent).
    fn distance(&self, a: &Self::Config, b: &Self::Config) -> f64;

    /// The configuration a fraction `t ∈ [0, 1]` of the way along the straight edge `a → b`.
    fn interpolate(&self, a: &Self::Config, b: &Self::Config, t: f64) -> Self::Config;

    /// How many interior points of the edge `a → b` are checked: enough that consecutive points
    /// differ by at most the space's resolution in every coordinate.
    fn interior_samples(&self, a: &Self::Config, b: &Self::Config) -> usize;

    /// The configuration as a point of ℝᴷ for the kd-tree.
    fn embed(&self, q: &Self::Config) -> [f64; K];

    /// Whether the configuration lies inside the limits (NaN never does).
    fn contains(&self, q: &Self::Config) -> bool;
}

/// Number of interior points for a step of `length` at `resolution` (both finite and positive):
/// the edge is cut into `ceil(length / resolution)` equal steps.
fn steps(length: f64, resolution: f64) -> usize {
    geom::edge_sample_count(length, resolution)
}

/// A box of ℝᴰ with the Euclidean metric: an arm's joint space (`D = 7`), or a toy world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointSpace<const D: usize> {
    /// Lower limit of each coordinate.
    pub lower: [f64; D],
    /// Upper limit of each coordinate.
    pub upper: [f64; D],
    /// Edge resolution: largest change of one coordinate between two checked points of an edge.
    pub resolution: f64,
}

/// The 7 arm joints with the base fixed.
pub type ArmSpace = JointSpace<{ hcsp_core::ARM_DOF }>;

/// Edge resolution of the arm (rad per joint): at the Panda's ~1 m reach a 0.05 rad step of one
/// joint moves the hand by at most 5 cm, well inside the size of the links and shelf boards.
pub const ARM_RESOLUTION: f64 = 0.05;

impl<const D: usize> JointSpace<D> {
    /// A box with the given limits and resolution.
    pub fn new(lower: [f64; D], upper: [f64; D], resolution: f64) -> Self {
        Self {
            lower,
            upper,
            resolution,
        }
    }
}

impl ArmSpace {
    /// The arm space of a robot model: its joint limits, [`ARM_RESOLUTION`].
    pub fn of_model(model: &kin::RobotModel) -> Self {
        Self::new(model.arm_lower(), model.arm_upper(), ARM_RESOLUTION)
    }
}

impl<const D: usize> Space<D> for JointSpace<D> {
    type Config = [f64; D];
    const DOF: usize = D;

    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> [f64; D] {
        std::array::from_fn(|i| {
            let (lo, hi) = (self.lower[i], self.upper[i]);
            if hi > lo {
                rng.random_range(lo..hi)
            } else {
                lo
            }
        })
    }

    fn sample_near<R: Rng + ?Sized>(&self, q: &[f64; D], radius: f64, rng: &mut R) -> [f64; D] {
        std::array::from_fn(|i| {
            let lo = self.lower[i].max(q[i] - radius);
            let hi = self.upper[i].min(q[i] + radius);
            if hi > lo {
                rng.random_range(lo..hi)
            } else {
                lo
            }
        })
    }

    fn distance(&self, a: &[f64; D], b: &[f64; D]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y) * (x - y))
            .sum::<f64>()
            .sqrt()
    }

    fn interpolate(&self, a: &[f64; D], b: &[f64; D], t: f64) -> [f64; D] {
        std::array::from_fn(|i| a[i] + t * (b[i] - a[i]))
    }

    fn interior_samples(&self, a: &[f64; D], b: &[f64; D]) -> usize {
        let linf = a
            .iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        steps(linf, self.resolution)
    }

    fn embed(&self, q: &[f64; D]) -> [f64; D] {
        *q
    }

    fn contains(&self, q: &[f64; D]) -> bool {
        q.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .all(|(v, (lo, hi))| *v >= *lo && *v <= *hi)
    }
}

/// The base of a mobile robot on the floor: (x, y) in a rectangle, yaw on the circle.
///
/// Metric `sqrt(dx² + dy² + (w·Δyaw)²)` with `Δyaw` the short way round (|Δyaw| ≤ π) and
/// `w` = [`yaw_weight`](Self::yaw_weight) metres per radian. The kd-tree embeds a pose as
/// `(x, y, w·cos yaw, w·sin yaw)`: its chord `2w·sin(Δ/2)` is within 1 − 2/π of the arc `w·Δ`, so
/// the neighbours it returns are the metric's nearest up to that distortion in yaw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseSpace {
    /// Where the base may go (yaw is free).
    pub limits: BaseLimits,
    /// Metres per radian of yaw in the metric.
    pub yaw_weight: f64,
    /// Edge resolution in position (m).
    pub linear_resolution: f64,
    /// Edge resolution in yaw (rad).
    pub angular_resolution: f64,
}

/// Metres per radian of yaw: the corner of the mobile Panda's 0.6 × 0.6 m base is 0.42 m from its
/// centre, so turning by one radian sweeps it about as far as driving 0.45 m.
pub const YAW_WEIGHT: f64 = 0.45;

/// Base edge resolution in position (m).
pub const BASE_LINEAR_RESOLUTION: f64 = 0.02;

/// Base edge resolution in yaw (rad); the base corner then moves < 1 cm per step.
pub const BASE_ANGULAR_RESOLUTION: f64 = 0.02;

impl BaseSpace {
    /// The base space inside `limits`, with [`YAW_WEIGHT`] and the default resolutions.
    pub fn new(limits: BaseLimits) -> Self {
        Self {
            limits,
            yaw_weight: YAW_WEIGHT,
            linear_resolution: BASE_LINEAR_RESOLUTION,
            angular_resolution: BASE_ANGULAR_RESOLUTION,
        }
    }
}

/// The signed yaw change from `a` to `b` the short way round, in (−π, π].
pub fn yaw_difference(a: f64, b: f64) -> f64 {
    wrap_angle(b - a)
}

impl Space<4> for BaseSpace {
    type Config = BasePose;
    const DOF: usize = 3;

    fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> BasePose {
        let [x0, x1] = self.limits.x;
        let [y0, y1] = self.limits.y;
        let x = if x1 > x0 {
            rng.random_range(x0..x1)
        } else {
            x0
        };
        let y = if y1 > y0 {
            rng.random_range(y0..y1)
        } else {
            y0
        };
        let yaw = wrap_angle(rng.random_range(-PI..PI));
        BasePose::new(x, y, yaw)
    }

    fn distance(&self, a: &BasePose, b: &BasePose) -> f64 {
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let dw = self.yaw_weight * yaw_difference(a.yaw, b.yaw);
        (dx * dx + dy * dy + dw * dw).sqrt()
    }

    fn interpolate(&self, a: &BasePose, b: &BasePose, t: f64) -> BasePose {
        BasePose::new(
            a.x + t * (b.x - a.x),
            a.y + t * (b.y - a.y),
            wrap_angle(a.yaw + t * yaw_difference(a.yaw, b.yaw)),
        )
    }

    fn interior_samples(&self, a: &BasePose, b: &BasePose) -> usize {
        // sqrt, not libm's hypot: correctly rounded on every machine (drrt's `planar`).
        let (dx, dy) = (b.x - a.x, b.y - a.y);
        let lin = (dx * dx + dy * dy).sqrt();
        let ang = yaw_difference(a.yaw, b.yaw).abs();
        steps(lin, self.linear_resolution).max(steps(ang, self.angular_resolution))
    }

    fn embed(&self, q: &BasePose) -> [f64; 4] {
        let w = self.yaw_weight;
        [q.x, q.y, w * q.yaw.cos(), w * q.yaw.sin()]
    }

    fn contains(&self, q: &BasePose) -> bool {
        q.yaw.is_finite() && self.limits.contains(q)
    }
}
