//! # hcsp-core — the refinement problem and its solution, as types
//!
//! The bottom layer of the workspace. It says *what* is being solved and what
//! a solution is, with no geometry engine or planner attached:
//!
//! - typed ids for robots, fixed objects, movable objects, regions and
//!   abstract actions ([`ids`]);
//! - shapes, poses and robot configurations ([`geometry`]);
//! - the [`Problem`]: robots, fixed objects, movable objects, workspace
//!   regions, the [`TaskPlan`] ⟨{a_r}, ≺⟩ and the initial state s0
//!   ([`problem`], [`task`]), with the [`Precedence`] relation the robot
//!   sequences and ≺ imply;
//! - the H-CSP's variables ([`variables`]), the six constraint kinds and the
//!   failure [`Cause`]s that backtracking carries between steps
//!   ([`constraint`]);
//! - the solution [`Plan`]: assignments, timed trajectories, the action
//!   schedule and statistics ([`plan`]);
//! - the RON problem format and its checking loader ([`format`](mod@format);
//!   `docs/problem-format.md`), and the supported range of every input with
//!   bounded file reading ([`input`]).
//!
//! A `Problem` can only be made by the loader, so every `Problem` has passed
//! every rule of the format: names resolve, sizes are positive, regions lie
//! on their fixed object, initial objects rest in their regions, each robot's
//! actions chain, and precedence is acyclic and orders every object's moves.
//!
//! # Example
//!
//! ```
//! use hcsp_core::{ActionKind, Problem};
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/fig1.ron");
//! let problem = Problem::load(path)?;
//! assert_eq!(problem.robots.len(), 3);
//!
//! // Robot r2's first action waits (≺) for r1 to put m1 on the shelf.
//! let r2 = problem.robot_by_name("r2").expect("r2 exists");
//! let first = problem.plan.sequence(r2)[0];
//! assert_eq!(problem.plan.action(first).kind, ActionKind::Transit);
//! let m1 = problem.movable_by_name("m1").expect("m1 exists");
//! let to_shelf = problem.plan.moves_of(m1)[0];
//! assert!(problem.plan.precedence().precedes(to_shelf.transfer, first));
//! println!("{}", problem.describe_action(first)); // r2 action 0 (transit to m1 in w3)
//!
//! // Bad input is an error naming the file, the item and what is wrong.
//! let broken = std::fs::read_to_string(path)?.replace("region: \"w1\")", "region: \"w9\")");
//! let err = Problem::from_ron_str(&broken, path.as_ref()).unwrap_err();
//! assert!(err.to_string().contains("fig1.ron: movable object \"m1\" region: there is no region named \"w9\""));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod constraint;
pub mod counters;
pub mod deadline;
pub mod format;
pub mod geometry;
pub mod ids;
pub mod input;
pub mod plan;
pub mod problem;
pub mod step;
pub mod task;
pub mod variables;

pub use constraint::{Cause, ConstraintKind, Subject};
pub use counters::Counters;
pub use deadline::{Deadline, StopFlag};
pub use format::{LoadError, LoadErrorKind};
pub use geometry::{ARM_DOF, ArmConfig, BasePose, Pose, ROBOT_DOF, RobotConfig, Shape, wrap_angle};
pub use ids::{ActionId, FixedId, MovableId, RegionId, RobotId};
pub use plan::{
    ActionSpan, Backtrack, ImprovementRound, PairedPlan, Plan, RoundOutcome, SIMULATION_HZ, Stats,
    StepStats, Trajectory, Waypoint, seconds_to_steps,
};
pub use problem::{
    BaseKind, BaseLimits, ContainViolation, FixedObject, Goal, Gripper, MovableObject, Problem,
    Region, Robot, SURFACE_TOLERANCE,
};
pub use step::{NoSuchStep, Step};
pub use task::{
    AbstractAction, ActionKind, ObjectMove, Ordering, PlanDefect, Precedence, TaskPlan,
};
pub use variables::{Assignment, Grasp};
