//! # hcsp-core — the refinement problem and its solution, as types
//!
//! (Crate docs are completed with the problem model.)

pub mod geometry;
pub mod ids;

pub use geometry::{ARM_DOF, ArmConfig, BasePose, Pose, ROBOT_DOF, RobotConfig, Shape, wrap_angle};
pub use ids::{ActionId, FixedId, MovableId, RegionId, RobotId};
