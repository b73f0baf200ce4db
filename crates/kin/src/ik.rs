//! Inverse kinematics for a tcp pose with the base fixed: Levenberg–Marquardt
//! on the 7 arm joints with the analytic (geometric) Jacobian, joint limits
//! enforced by clamping, random restarts inside the limits.

use crate::model::{RobotModel, axis_rotation};
use hcsp_core::{ARM_DOF, ArmConfig, BasePose, Pose};
use nalgebra::{Matrix6, SMatrix, Vector3, Vector6};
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

/// Reusable IK state. Everything lives in fixed-size arrays, so a solve
/// allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct IkSolver {
    counters: IkCounters,
}

/// Frames of the arm at one configuration, in the base-link frame.
struct ArmFrames {
    /// Origin of each joint frame.
    origin: [Vector3<f64>; ARM_DOF],
    /// Rotation axis of each joint.
    axis: [Vector3<f64>; ARM_DOF],
    /// The tcp.
    tcp: Pose,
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
        let mut frames = arm_frames(model, q);
        let (mut e, mut pos_err, mut rot_err) = pose_error(target, &frames.tcp, w);
        let mut cost = e.norm_squared();
        let mut lambda = opts.initial_damping;
        let mut stalled = 0usize;
        for it in 0..opts.max_iterations {
            if pos_err <= opts.position_tolerance && rot_err <= opts.orientation_tolerance {
                return (true, it, pos_err, rot_err);
            }
            self.counters.iterations += 1;
            let j = jacobian(&frames, w);
            let jjt: Matrix6<f64> = j * j.transpose();
            let mut accepted = false;
            // Raise the damping until a step lowers the error (or give up on
            // this attempt: a restart is cheaper than crawling).
            for _ in 0..4 {
                let a = jjt + Matrix6::identity() * lambda;
                let Some(chol) = a.cholesky() else {
                    lambda *= 10.0;
                    continue;
                };
                let y = chol.solve(&e);
                let mut dq = j.transpose() * y;
                let big = dq.amax();
                if big > opts.max_step {
                    dq *= opts.max_step / big;
                }
                let mut q_new = *q;
                for k in 0..ARM_DOF {
                    q_new[k] = (q_new[k] + dq[k]).clamp(lo[k], hi[k]);
                }
                let frames_new = arm_frames(model, &q_new);
                let (e_new, p_new, r_new) = pose_error(target, &frames_new.tcp, w);
                let cost_new = e_new.norm_squared();
                if cost_new < cost {
                    stalled = if cost_new > 0.98 * cost {
                        stalled + 1
                    } else {
                        0
                    };
                    *q = q_new;
                    frames = frames_new;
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

/// Joint frames and tcp of the arm at `q`, in the base-link frame.
fn arm_frames(model: &RobotModel, q: &[f64; ARM_DOF]) -> ArmFrames {
    let chain = &model.arm;
    let mut origin = [Vector3::zeros(); ARM_DOF];
    let mut axis = [Vector3::zeros(); ARM_DOF];
    let mut pose = Pose::identity();
    for k in 0..ARM_DOF {
        pose *= chain.pre[k];
        origin[k] = pose.translation.vector;
        axis[k] = pose.rotation * chain.axis[k];
        pose.rotation *= axis_rotation(&chain.axis[k], q[k]);
    }
    ArmFrames {
        origin,
        axis,
        tcp: pose * chain.tail,
    }
}

/// Weighted error (position; w · rotation vector), and the unweighted
/// position (m) and orientation (rad) errors.
fn pose_error(target: &Pose, tcp: &Pose, w: f64) -> (Vector6<f64>, f64, f64) {
    let dp = target.translation.vector - tcp.translation.vector;
    let dr = (target.rotation * tcp.rotation.inverse()).scaled_axis();
    let e = Vector6::new(dp.x, dp.y, dp.z, w * dr.x, w * dr.y, w * dr.z);
    (e, dp.norm(), dr.norm())
}

/// The geometric Jacobian of the tcp (linear rows; w · angular rows).
fn jacobian(f: &ArmFrames, w: f64) -> SMatrix<f64, 6, ARM_DOF> {
    let p = f.tcp.translation.vector;
    let mut j = SMatrix::<f64, 6, ARM_DOF>::zeros();
    for k in 0..ARM_DOF {
        let z = f.axis[k];
        let v = z.cross(&(p - f.origin[k]));
        j[(0, k)] = v.x;
        j[(1, k)] = v.y;
        j[(2, k)] = v.z;
        j[(3, k)] = w * z.x;
        j[(4, k)] = w * z.y;
        j[(5, k)] = w * z.z;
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
