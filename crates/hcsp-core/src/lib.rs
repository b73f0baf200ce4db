//! # hcsp-core — the refinement problem and its solution, as types
//!
//! (Crate docs are completed with the problem model.)

pub mod constraint;
pub mod format;
pub mod geometry;
pub mod ids;
pub mod plan;
pub mod problem;
pub mod task;
pub mod variables;

pub use constraint::{Cause, ConstraintKind, Subject};
pub use format::{LoadError, LoadErrorKind};
pub use geometry::{ARM_DOF, ArmConfig, BasePose, Pose, ROBOT_DOF, RobotConfig, Shape, wrap_angle};
pub use ids::{ActionId, FixedId, MovableId, RegionId, RobotId};
pub use plan::{
    ActionSpan, Backtrack, Plan, SIMULATION_HZ, Stats, StepStats, Trajectory, Waypoint,
    seconds_to_steps,
};
pub use problem::{
    BaseLimits, ContainViolation, FixedObject, InitialState, MovableObject, Problem, Region, Robot,
    SURFACE_TOLERANCE,
};
pub use task::{
    AbstractAction, ActionKind, ObjectMove, Ordering, PlanDefect, Precedence, TaskPlan,
};
pub use variables::{Assignment, Grasp, VariableKind};
