//! Inverse kinematics for a tcp pose with the base fixed: Levenberg–Marquardt
//! on the 7 arm joints with the analytic (geometric) Jacobian, joint limits
//! enforced by clamping, random restarts inside the limits.

use crate::fk::{Frame, Quat};
use crate::model::{ArmFrames, RobotModel};
use hcsp_core::{ARM_DOF, ArmConfig, BasePose, Pose};
use nalgebra::{Matrix6, SMatrix, Vector6};
use rand::{Rng, RngExt};

/// Tuning of [`IkSolver::solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOptions {
    /// Restarts from random configurations after the first attempt fails.
    pub max_restarts: usize,
    /// Iterations per attempt.
    pub max_iterations: usize,
    /// Success: tcp position error at most this (m).
    pub position_tolerance: f64,
    /// Success: tcp orientation error at most this (rad).
    pub orientation_tolerance: f64,
    /// Weight of the orientation error against the position error (m per rad)
    /// in the least-squares step.
    pub orientation_weight: f64,
    /// Initial Levenberg–Marquardt damping λ (on J·Jᵀ, units m²).
    pub initial_damping: f64,
    /// Largest change of one joint in one step (rad).
    pub max_step: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            max_restarts: 30,
            max_iterations: 60,
            position_tolerance: 1e-3,
            orientation_tolerance: 0.5_f64.to_radians(),
            orientation_weight: 0.3,
            initial_damping: 1e-3,
            max_step: 0.6,
        }
    }
}

/// No arm configuration within tolerance was found.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error(
    "IK failed after {attempts} attempts ({iterations} iterations): best position error {best_position_error:.4} m, \
     orientation error {best_orientation_error:.4} rad{}",
    if *unreachable { " (target beyond the arm's reach)" } else { "" }
)]
pub struct IkFailure {
    /// Attempts made (first try + restarts).
    pub attempts: usize,
    /// Iterations over all attempts.
    pub iterations: usize,
    /// Position error of the best configuration seen (m).
    pub best_position_error: f64,
    /// Orientation error of that configuration (rad).
    pub best_orientation_error: f64,
    /// The target is farther from the shoulder than the arm can reach; no
    /// iteration was run.
    pub unreachable: bool,
}

/// What an [`IkSolver`] has done so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IkCounters {
    /// Calls to [`IkSolver::solve`].
    pub solves: u64,
    /// Successful calls.
    pub successes: u64,
    /// Attempts (first tries and restarts).
    pub attempts: u64,
    /// Iterations (one forward kinematics and one Jacobian each).
    pub iterations: u64,
}

impl hcsp_core::Counters for IkCounters {
    fn add(&mut self, other: &Self) {
        self.solves += other.solves;
        self.successes += other.successes;
        self.attempts += other.attempts;
        self.iterations += other.iterations;
    }
}

impl std::fmt::Display for IkCounters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} solves ({} solved), {} attempts, {} iterations",
            self.solves, self.successes, self.attempts, self.iterations
        )
    }
}

/// Reusable IK state. Everything lives in fixed-size arrays, so a solve
/// allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct IkSolver {
    counters: IkCounters,
}

impl IkSolver {
    /// A solver with zeroed counters.
    pub fn new() -> Self {
        Self::default()
    }

    /// What this solver has done so far.
    pub fn counters(&self) -> IkCounters {
        self.counters
    }

    /// An arm configuration that puts the tcp at `target_tcp` (world frame)
    /// with the base at `base`, inside the joint limits, with position error ≤
    /// `opts.position_tolerance` and orientation error ≤
    /// `opts.orientation_tolerance`.
    ///
    /// The first attempt starts at `seed` (or a random configuration), each
    /// restart at a configuration drawn uniformly inside the limits from
    /// `rng`: the answer depends only on the inputs and the RNG state.
    pub fn solve<R: Rng + ?Sized>(
        &mut self,
        model: &RobotModel,
        base: &BasePose,
        target_tcp: &Pose,
        seed: Option<&ArmConfig>,
        rng: &mut R,
        opts: &IkOptions,
    ) -> Result<ArmConfig, IkFailure> {
        self.counters.solves += 1;
        let target = base.to_pose().inverse() * target_tcp;
        let lo = model.arm_lower();
        let hi = model.arm_upper();
        let shoulder = model.arm.pre[0].translation.vector;
        let mut failure = IkFailure {
            attempts: 0,
            iterations: 0,
            best_position_error: f64::INFINITY,
            best_orientation_error: f64::INFINITY,
            unreachable: false,
        };
        if (target.translation.vector - shoulder).norm() > model.arm.reach + opts.position_tolerance
        {
            failure.unreachable = true;
            return Err(failure);
        }
        let mut best_cost = f64::INFINITY;
        for attempt in 0..=opts.max_restarts {
            let mut q = match (attempt, seed) {
                (0, Some(s)) => clamp(s.0, &lo, &hi),
                _ => random_config(rng, &lo, &hi),
            };
            failure.attempts += 1;
            self.counters.attempts += 1;
            let (found, iterations, pos_err, rot_err) =
                self.attempt(model, &target, &mut q, &lo, &hi, opts);
            failure.iterations += iterations;
            let cost = pos_err + opts.orientation_weight * rot_err;
            if cost < best_cost {
                best_cost = cost;
                failure.best_position_error = pos_err;
                failure.best_orientation_error = rot_err;
            }
            if found {
                self.counters.successes += 1;
                return Ok(ArmConfig(q));
            }
        }
        Err(failure)
    }

    /// One Levenberg–Marquardt descent from `q`. Returns (converged,
    /// iterations, position error, orientation error) at the final `q`.
    fn attempt(
        &mut self,
        model: &RobotModel,
        target: &Pose,
        q: &mut [f64; ARM_DOF],
        lo: &[f64; ARM_DOF],
        hi: &[f64; ARM_DOF],
        opts: &IkOptions,
    ) -> (bool, usize, f64, f64) {
        let w = opts.orientation_weight;
        let kernel = &model.arm.kernel;
        let target = Frame::from_pose(target);
        // Two frame buffers, the current and the trial one: accepting a step
        // flips an index instead of copying.
        let mut frames = [ArmFrames::ZERO; 2];
        let mut cur = 0usize;
        kernel.frames(q, &mut frames[cur]);
        let (mut e, mut pos_err, mut rot_err) = pose_error(&target, &frames[cur].tcp, w);
        let mut cost = norm2(&e);
        let mut lambda = opts.initial_damping;
        let mut stalled = 0usize;
        for it in 0..opts.max_iterations {
            if pos_err <= opts.position_tolerance && rot_err <= opts.orientation_tolerance {
                return (true, it, pos_err, rot_err);
            }
            self.counters.iterations += 1;
            let j = jacobian(&frames[cur], w);
            let jjt: Matrix6<f64> = j * j.transpose();
            let ev = Vector6::from_column_slice(&e);
            let mut accepted = false;
            // Raise the damping until a step lowers the error (or give up on
            // this attempt: a restart is cheaper than crawling).
            for _ in 0..4 {
                let a = jjt + Matrix6::identity() * lambda;
                let Some(chol) = a.cholesky() else {
                    lambda *= 10.0;
                    continue;
                };
                let y = chol.solve(&ev);
                let jty = j.transpose() * y;
                let mut dq: [f64; ARM_DOF] = std::array::from_fn(|k| jty[k]);
                let big = dq.iter().fold(0.0_f64, |m, d| m.max(d.abs()));
                if big > opts.max_step {
                    let scale = opts.max_step / big;
                    for d in &mut dq {
                        *d *= scale;
                    }
                }
                let mut q_new = *q;
                for k in 0..ARM_DOF {
                    q_new[k] = (q_new[k] + dq[k]).clamp(lo[k], hi[k]);
                }
                let next = 1 - cur;
                kernel.frames(&q_new, &mut frames[next]);
                let (e_new, p_new, r_new) = pose_error(&target, &frames[next].tcp, w);
                let cost_new = norm2(&e_new);
                if cost_new < cost {
                    stalled = if cost_new > 0.98 * cost {
                        stalled + 1
                    } else {
                        0
                    };
                    *q = q_new;
                    cur = next;
                    e = e_new;
                    pos_err = p_new;
                    rot_err = r_new;
                    cost = cost_new;
                    lambda = (lambda * 0.3).max(1e-9);
                    accepted = true;
                    break;
                }
                lambda *= 10.0;
            }
            if !accepted || stalled >= 5 {
                return (false, it + 1, pos_err, rot_err);
            }
        }
        let ok = pos_err <= opts.position_tolerance && rot_err <= opts.orientation_tolerance;
        (ok, opts.max_iterations, pos_err, rot_err)
    }
}

/// Weighted error (position; w · rotation vector), and the unweighted
/// position (m) and orientation (rad) errors.
#[inline(always)]
fn pose_error(target: &Frame, tcp: &Frame, w: f64) -> ([f64; 6], f64, f64) {
    let dp = [
        target.t[0] - tcp.t[0],
        target.t[1] - tcp.t[1],
        target.t[2] - tcp.t[2],
    ];
    // The rotation vector of target · tcp⁻¹ (the shorter way round).
    let mut d: Quat = target.q.mul(&tcp.q.conj());
    if d.w < 0.0 {
        d = Quat {
            w: -d.w,
            x: -d.x,
            y: -d.y,
            z: -d.z,
        };
    }
    let n = (d.x * d.x + d.y * d.y + d.z * d.z).sqrt();
    let angle = 2.0 * n.atan2(d.w);
    // angle / n → 2 as n → 0 (and n = 0 means no rotation at all).
    let scale = if n > 0.0 { angle / n } else { 2.0 };
    let dr = [scale * d.x, scale * d.y, scale * d.z];
    let e = [dp[0], dp[1], dp[2], w * dr[0], w * dr[1], w * dr[2]];
    (e, norm2(&dp[..]).sqrt(), angle)
}

fn norm2(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// The geometric Jacobian of the tcp (linear rows; w · angular rows).
#[inline(always)]
fn jacobian(f: &ArmFrames, w: f64) -> SMatrix<f64, 6, ARM_DOF> {
    let p = f.tcp.t;
    let mut j = SMatrix::<f64, 6, ARM_DOF>::zeros();
    for k in 0..ARM_DOF {
        let z = f.axis[k];
        let o = f.origin[k];
        let r = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
        j[(0, k)] = z[1] * r[2] - z[2] * r[1];
        j[(1, k)] = z[2] * r[0] - z[0] * r[2];
        j[(2, k)] = z[0] * r[1] - z[1] * r[0];
        j[(3, k)] = w * z[0];
        j[(4, k)] = w * z[1];
        j[(5, k)] = w * z[2];
    }
    j
}

fn clamp(q: [f64; ARM_DOF], lo: &[f64; ARM_DOF], hi: &[f64; ARM_DOF]) -> [f64; ARM_DOF] {
    let mut out = q;
    for k in 0..ARM_DOF {
        out[k] = q[k].clamp(lo[k], hi[k]);
    }
    out
}

/// A configuration drawn uniformly inside the limits.
pub(crate) fn random_config<R: Rng + ?Sized>(
    rng: &mut R,
    lo: &[f64; ARM_DOF],
    hi: &[f64; ARM_DOF],
) -> [f64; ARM_DOF] {
    let mut q = [0.0; ARM_DOF];
    for k in 0..ARM_DOF {
        q[k] = if hi[k] > lo[k] {
            rng.random_range(lo[k]..hi[k])
        } else {
            lo[k]
        };
    }
    q
}
