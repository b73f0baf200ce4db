//! Straight-line approach and retreat around a transition configuration (issue 15), as
//! pick-and-place planners make them (pybullet-planning's approach and retreat poses, MoveIt's
//! Cartesian approach and retreat).
//!
//! - **Grasp** (end of a transit): the hand comes in along the grasp's approach axis (the tcp
//!   frame's z, from the hand towards the object) from [`LineOptions::approach_distance`]
//!   back, closes, and lifts the object straight up its support's normal by
//!   [`LineOptions::lift_height`] before any other motion.
//! - **Place** (end of a transfer): the mirror image — the object comes straight down onto its
//!   placement from `lift_height` above, is let go, and the hand backs out along the approach
//!   axis by `approach_distance`.
//!
//! Each line is solved by IK every [`LineOptions::step`] along it, each step seeded with the
//! previous one and without random restarts, and a step whose joints move more than
//! [`LineOptions::max_joint_step`] breaks the line (IK jumped to another branch: in joint space
//! the hand would swing, not slide). Step 2 checks every point for collisions; Step 3 turns each
//! line into a chain roadmap ([`prm::Roadmap::chain`]) that validates the motion between the
//! points; Step 4 follows it as it is.

use super::ApproachRetreat;
use hcsp_core::{ArmConfig, BasePose, Pose};
use kin::{IkOptions, IkSolver, RobotModel};
use nalgebra::{Translation3, Vector3};

/// The geometry of the approach and retreat lines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineOptions {
    /// How far (m) before the grasp, along the approach axis, the straight approach starts
    /// (and after a placement the straight retreat ends).
    pub approach_distance: f64,
    /// How far (m) the object is lifted straight off its support after the grasp (and comes
    /// straight down before the placement).
    pub lift_height: f64,
    /// The longest step (m) between two IK solutions along a line.
    pub step: f64,
    /// The most (rad) any joint may move between two steps.
    pub max_joint_step: f64,
    /// How far (m) above its resting pose the hand holds the object at the grasp and the
    /// placement: a held object is part of its robot (any touch collides), so it must not
    /// touch the support it is lifted off; with IK's error (at most about 0.3 mm at the
    /// object's frame) this stays within the validator's 1 mm Hold tolerance.
    pub support_clearance: f64,
}

impl Default for LineOptions {
    /// 5 cm of approach, 3 cm of lift ("a few centimetres"), a step of 5 mm, 0.1 rad per joint
    /// and step, 0.5 mm above the support.
    fn default() -> Self {
        Self {
            approach_distance: 0.05,
            lift_height: 0.03,
            step: 0.005,
            max_joint_step: 0.1,
            support_clearance: 5e-4,
        }
    }
}

/// Which side of a pick–place pair the lines are for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Side {
    /// Approach along the grasp axis, lift along the support's normal.
    Pick,
    /// Come down along the support's normal, retreat along the grasp axis.
    Place,
}

/// Why a line could not be solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum LineFailure {
    /// IK found no solution at a step.
    Ik,
    /// IK's solution jumped by more than the joint step.
    Jump,
}

/// The arm configurations along the straight line from `tcp` to `tcp` moved by `offset`
/// (world frame), the first being `start` (the arm at `tcp`), in that order.
#[allow(clippy::too_many_arguments)] // the line's inputs; a struct would only rename them
fn line(
    model: &RobotModel,
    base: &BasePose,
    start: ArmConfig,
    tcp: &Pose,
    offset: Vector3<f64>,
    options: &LineOptions,
    ik_options: &IkOptions,
    ik: &mut IkSolver,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<Vec<ArmConfig>, LineFailure> {
    let n = (offset.norm() / options.step.max(1e-4)).ceil().max(1.0) as usize;
    let mut out = Vec::with_capacity(n + 1);
    out.push(start);
    // Seeded steps only: a random restart would land anywhere, which the joint check refuses.
    let ik_options = IkOptions {
        max_restarts: 0,
        ..*ik_options
    };
    let mut prev = start;
    for i in 1..=n {
        let along = offset * (i as f64 / n as f64);
        let target = Translation3::from(along) * tcp;
        let q = ik
            .solve(model, base, &target, Some(&prev), rng, &ik_options)
            .map_err(|_| LineFailure::Ik)?;
        let jump = prev
            .0
            .iter()
            .zip(&q.0)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        if jump > options.max_joint_step {
            return Err(LineFailure::Jump);
        }
        out.push(q);
        prev = q;
    }
    Ok(out)
}

/// The approach and retreat around a transition configuration `arm` (at `base`, the tcp at
/// `tcp`): for a pick, in along the tcp's z axis and then up along `up`; for a place, down
/// along `-up` and then back along the tcp's z axis.
#[allow(clippy::too_many_arguments)] // the lines' inputs
pub(super) fn solve(
    side: Side,
    model: &RobotModel,
    base: &BasePose,
    arm: ArmConfig,
    tcp: &Pose,
    up: Vector3<f64>,
    options: &LineOptions,
    ik_options: &IkOptions,
    ik: &mut IkSolver,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<ApproachRetreat, LineFailure> {
    let axis = tcp.rotation * Vector3::z();
    let back = -axis * options.approach_distance;
    let lift = up.normalize() * options.lift_height;
    let mut solve = |offset| line(model, base, arm, tcp, offset, options, ik_options, ik, rng);
    let (mut approach, retreat) = match side {
        // Both lines are solved outward from the transition configuration; the approach is
        // then run backward, so that it ends there.
        Side::Pick => (solve(back)?, solve(lift)?),
        Side::Place => (solve(lift)?, solve(back)?),
    };
    approach.reverse();
    Ok(ApproachRetreat { approach, retreat })
}
