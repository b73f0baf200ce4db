//! # kin — kinematics of a holonomic base carrying a 7-DoF arm
//!
//! (crate docs completed below)

mod allowed;
mod base;
mod error;
mod ik;
mod model;
mod urdf;

pub use allowed::TOUCH_SAMPLES;
pub use base::{BaseSampler, BaseSamplerOptions, sample_base_pose};
pub use error::ModelError;
pub use ik::{IkCounters, IkFailure, IkOptions, IkSolver};
pub use model::RobotModel;
