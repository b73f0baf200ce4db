//! The independent plan validator: does a [`Plan`] really solve its problem?
//!
//! Every plan the planner returns is re-checked here before it is reported as
//! a solution, and `refine validate` re-checks saved plans. To be a check and
//! not a repetition, the validator shares as little as it can with the
//! planner: it reads only `hcsp-core` types, `kin`'s robot models (forward
//! kinematics, limits) and `geom`'s primitive queries
//! ([`Checker::robot_vs_world`](geom::Checker::robot_vs_world),
//! [`self_collision`](geom::Checker::self_collision),
//! [`robot_vs_robot`](geom::Checker::robot_vs_robot), the object layout's
//! object-vs-object and object-vs-scene tests) and
//! [`Region::contains`](hcsp_core::Region::contains); never the planner's
//! edge checkers, roadmaps or timing.
//!
//! # What a plan means
//!
//! - **Motion.** Robot r's configuration at time t is its trajectory at t:
//!   piecewise linear between waypoints in joint space (base yaw unwrapped,
//!   so a 2π jump is a fast spin, not a no-op). Before its first waypoint and
//!   after its last, the robot stands at that waypoint (it stays an obstacle
//!   after it has finished).
//! - **Grasp.** A transit ends (its span's `end`) at its transition
//!   configuration, and at that instant the robot grasps the object with the
//!   transit's grasp γ (`tcp_from_object`): the object's pose must then equal
//!   `tcp_pose(q(end)) · γ` within [`HOLD_POSITION_TOLERANCE`] and
//!   [`HOLD_ANGLE_TOLERANCE`] (the gripper really is where the object rests).
//!   The object's pose at that instant is the one the earlier moves give it:
//!   a robot that grasps it before the previous holder has let go (an early
//!   hand-over) finds it in that robot's gripper, not at its next placement.
//!   And the object fits the hand: its width along the tcp's y (the direction
//!   the fingers close in) is at most the robot's gripper opening (the problem
//!   file's `gripper:`, else the Panda hand's 0.08 m), an `Assignment`
//!   violation otherwise.
//! - **Hold.** From the grasp until the end of the matching transfer (the
//!   half-open interval `[grasp, release)`) the object is attached to the
//!   robot's tcp link: its pose is `tcp_pose(q(t)) · γ`.
//! - **Release.** At the end of the transfer the object is let go at
//!   `tcp_pose(q(end)) · γ`, which must equal the transfer's assigned
//!   placement (same tolerances); the placement must satisfy Contain in the
//!   transfer's `to` region ([`Region::contains`](hcsp_core::Region::contains)
//!   with [`SURFACE_TOLERANCE`](hcsp_core::SURFACE_TOLERANCE)). From then on
//!   the object rests at its placement.
//! - **Rest.** Before its first grasp an object is at its initial pose; after
//!   a release, at that release's placement.
//!
//! # What is checked
//!
//! - **Structure** ([`Violation::Schedule`], [`Violation::Assignment`]): one
//!   trajectory per robot with finite, strictly increasing times; every
//!   action has exactly one span, `0 ≤ start ≤ end ≤` the end of its robot's
//!   trajectory, a robot's spans follow its sequence without overlapping; each
//!   action has an assigned transition configuration and the trajectory at the
//!   span's `end` equals it (within [`CONFIG_TOLERANCE`], yaw compared modulo
//!   2π); every transit has a grasp of its own object, every transfer a
//!   placement.
//! - **Initial state** ([`Violation::InitialState`]): each trajectory starts at
//!   t = 0 at the robot's start configuration.
//! - **Limits** ([`Violation::JointLimit`], [`Violation::VelocityLimit`]): at
//!   every waypoint the arm joints and the base yaw lie inside the model's
//!   limits and the base x, y inside the problem's `base_limits` (limits are
//!   boxes and motion is linear between waypoints, so the waypoints suffice);
//!   between consecutive waypoints `|Δq_k| / Δt ≤ v_k · (1 + 10⁻⁶)`.
//! - **Fixed bases** ([`Violation::FixedBaseMoved`]): a robot with `base: Fixed`
//!   has its start base pose at every waypoint (x, y and unwrapped yaw within
//!   [`CONFIG_TOLERANCE`]); its base x, y are then not checked against its
//!   (one-point) `base_limits` as well.
//! - **Hold and Contain** ([`Violation::Hold`], [`Violation::Contain`]): as in
//!   the semantics above.
//! - **Orderings** ([`Violation::Ordering`]): for each `before ≺ after` of the
//!   task plan and of the plan's `added_orderings`,
//!   `end(before) ≤ end(after)`: `after` may not reach its goal before
//!   `before` has finished.
//! - **Goal** ([`Violation::Goal`]): at the makespan no object is still held,
//!   every object rests in its final region (the region of its last move, or
//!   its initial region) at its last placement, and a robot with
//!   `return_to_start` is back at its start configuration.
//! - **Collisions** ([`Violation::Collision`]), densely (plans no longer
//!   than [`MAX_MAKESPAN`]): at every t = k / 240 s from 0 to the makespan, plus each trajectory's end and each
//!   span's end (the instants objects change hands): every robot against
//!   itself, the fixed objects, every movable object it does not hold (at its
//!   pose at t), and every other robot with what that robot holds; every held
//!   object against the fixed objects and the other objects; resting objects
//!   against the fixed objects and each other. The rules: a robot link
//!   collides with anything it touches; a **held object is a rigid part of its
//!   robot** and collides, as a link does, with anything it touches — fixed
//!   objects, other objects, other robots and what they hold — but for the
//!   support it rests on (the surface object of the region it is picked from),
//!   and only at the grasp instant itself, where it may rest on it within
//!   [`geom::RESTING_TOLERANCE`] (at the release instant it already rests);
//!   two objects at rest collide only if they interpenetrate by more than
//!   [`geom::RESTING_TOLERANCE`]; an attached object may touch its holder's
//!   gripper links (and only those). The held object's rule is the
//!   validator's own (`dense.rs`, over `geom`'s primitive
//!   [`Meeting`](geom::Meeting) tests), not the planner's
//!   `robot_vs_world`, whose links alone it uses. (A held box allowed the
//!   resting tolerance could be dragged across the shelf it is lifted off and
//!   pass; `tests/lift.rs` holds such a plan.)
//!
//! **Approach and retreat.** A gripper closing on an object touches it, and a
//! sampled approach may touch it a little before the grasp instant (or after
//! the release). The rule: during [`GRASP_WINDOW`] (one 240 Hz period) before
//! a grasp and after a release, the object at rest is treated as attached to
//! the robot that grasps or releases it, at its resting pose. Only that
//! robot's gripper links may touch it then; its other links and other robots
//! are checked as always, and it keeps the resting rule against the scene and
//! the other objects (it is at rest). Outside the window a robot touching an
//! object it does not hold is a collision.
//!
//! A long contact is one report, not one per sample: each pair of bodies gets
//! one [`Violation::Collision`] per contiguous run of colliding samples (first
//! and last time), and after [`MAX_COLLISION_REPORTS_PER_PAIR`] runs the
//! remaining ones are folded into the last report.
//!
//! Structural defects do not stop the other checks: a move without spans or
//! grasp is treated as never made (its object stays put), a transfer without
//! a placement leaves its object where the gripper let go.
//!
//! # Example
//! ```
//! use hcsp_core::{Plan, RobotId, Trajectory, Waypoint};
//! use refine::validate::{validate, ViolationKind};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/single.ron");
//! let scenario = kin::Scenario::load(path)?;
//! let start = scenario.problem().robots[0].start;
//! // A "plan" in which the robot stands still for a second and does nothing.
//! let plan = Plan {
//!     problem: "single".into(),
//!     seed: 0,
//!     assignment: Default::default(),
//!     added_orderings: vec![],
//!     trajectories: vec![Trajectory {
//!         robot: RobotId::new(0),
//!         waypoints: vec![Waypoint { t: 0.0, q: start }, Waypoint { t: 1.0, q: start }],
//!     }],
//!     schedule: vec![],
//!     stats: Default::default(),
//! };
//! let report = validate(&scenario, &plan);
//! assert!(!report.is_valid());
//! assert!(report.count(ViolationKind::Schedule) > 0); // no spans for the two actions
//! assert_eq!(report.count(ViolationKind::Collision), 0); // but it collides with nothing
//! println!("{report}");
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub(crate) mod dense;
mod hold;
pub(crate) mod motion;
mod structure;
pub(crate) mod timeline;
mod violation;

pub use violation::{HoldEvent, OrderingSource, Violation, ViolationKind};

use hcsp_core::Deadline;
use hcsp_core::{Plan, SIMULATION_HZ};
use kin::Scenario;
use std::fmt;

/// The validator's sampling period (s): the paper's 240 Hz simulation step.
pub const DT: f64 = 1.0 / SIMULATION_HZ;

/// How far (m) a grasped or released object may be from where the gripper has it.
pub const HOLD_POSITION_TOLERANCE: f64 = 1e-3;

/// How far (rad) a grasped or released object's orientation may be from the gripper's (0.5°).
pub const HOLD_ANGLE_TOLERANCE: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// How far (m or rad, per joint) a trajectory may be from an assigned configuration.
pub const CONFIG_TOLERANCE: f64 = 1e-4;

/// Slack (s) in comparisons of times (orderings, spans).
pub const TIME_TOLERANCE: f64 = 1e-9;

/// Relative slack on velocity limits.
pub const VELOCITY_SLACK: f64 = 1e-6;

/// How long (s) before a grasp and after a release the object counts as
/// attached (at rest) to the gripper that takes or leaves it.
pub const GRASP_WINDOW: f64 = DT;

/// The longest plan (s) the dense check samples: the supported maximum
/// ([`hcsp_core::input::MAX_PLAN_DURATION_S`], 2.4 million instants). A plan
/// file with a waypoint at 10¹² s would otherwise make the validator sample
/// every 1/240 s of it; a longer plan is a [`Violation::Schedule`] and its
/// collisions are not checked.
pub const MAX_MAKESPAN: f64 = hcsp_core::input::MAX_PLAN_DURATION_S;

/// Contiguous collision runs reported per pair of bodies before the rest are
/// folded into the last report.
pub const MAX_COLLISION_REPORTS_PER_PAIR: usize = 4;

/// The validator's verdict: every violation found, in the order of the checks
/// (structure, initial state, limits, hold and contain, orderings, goal,
/// collisions by start time).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// What is wrong with the plan (empty: the plan is valid).
    pub violations: Vec<Violation>,
    /// How many instants the dense collision check looked at.
    pub samples: usize,
}

impl Report {
    /// Whether the plan passed every check.
    pub fn is_valid(&self) -> bool {
        self.violations.is_empty()
    }

    /// How many violations of this kind were found.
    pub fn count(&self, kind: ViolationKind) -> usize {
        self.violations.iter().filter(|v| v.kind() == kind).count()
    }

    /// The violations of this kind.
    pub fn of_kind(&self, kind: ViolationKind) -> impl Iterator<Item = &Violation> + '_ {
        self.violations.iter().filter(move |v| v.kind() == kind)
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_valid() {
            return write!(
                f,
                "plan is valid ({} instants checked for collisions)",
                self.samples
            );
        }
        write!(
            f,
            "plan is invalid: {} violation(s) ({} instants checked for collisions)",
            self.violations.len(),
            self.samples
        )?;
        for v in &self.violations {
            write!(f, "\n  {v}")?;
        }
        Ok(())
    }
}

/// Checks `plan` against `scenario` (see the [module docs](self) for what a
/// plan means and what is checked). Never fails: a malformed plan is reported
/// as violations.
pub fn validate(scenario: &Scenario, plan: &Plan) -> Report {
    match check(scenario, plan, &Deadline::none()) {
        Ok(report) | Err(TimedOut { partial: report }) => report,
    }
}

/// [`validate`] within a time limit: `Err` when `deadline` (an [`Instant`](std::time::Instant) or a
/// [`Deadline`], whose stop flag counts too) passes before the dense collision
/// check is done (it reads the clock every few instants), with what was found
/// until then. The refinement and `refine solve` use it so that validation
/// honours `--time-limit` too.
pub fn validate_until(
    scenario: &Scenario,
    plan: &Plan,
    deadline: impl Into<Deadline>,
) -> Result<Report, TimedOut> {
    check(scenario, plan, &deadline.into())
}

/// The validation ran out of time; `partial` holds the violations found
/// before (a plan it calls valid is not known to be valid).
#[derive(Debug)]
pub struct TimedOut {
    /// What was checked until the deadline.
    pub partial: Report,
}

fn check(scenario: &Scenario, plan: &Plan, deadline: &Deadline) -> Result<Report, TimedOut> {
    let mut violations = Vec::new();
    let s = structure::check(scenario, plan, &mut violations);
    let timeline = timeline::Timeline::new(scenario, plan, &s.motions, &s.spans);
    hold::check(scenario, plan, &s.motions, &timeline, &mut violations);
    // The dense check visits every 240 Hz instant: a plan longer than the
    // supported maximum (a file may say t = 1e300) is reported by the
    // structure check, not sampled.
    let dense = if s.motions.makespan() <= MAX_MAKESPAN {
        dense::check(
            scenario,
            &s.motions,
            &s.spans,
            &timeline,
            &mut violations,
            deadline,
        )
    } else {
        Ok(0)
    };
    match dense {
        Ok(samples) => Ok(Report {
            violations,
            samples,
        }),
        Err(samples) => Err(TimedOut {
            partial: Report {
                violations,
                samples,
            },
        }),
    }
}
