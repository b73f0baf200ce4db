//! # kin — kinematics of a holonomic base carrying a 7-DoF arm
//!
//! The robot model every planning step works with: a URDF with a holonomic
//! base (`base_x`, `base_y` prismatic, `base_yaw` revolute) carrying a 7-DoF
//! arm, read and checked once ([`RobotModel`]), then
//!
//! - forward kinematics of all links into a caller's buffer ([`RobotModel::fk`],
//!   no allocation; [`RobotModel::tcp_pose`] for the tool centre point only);
//! - inverse kinematics for a tcp pose with the base fixed ([`IkSolver`]:
//!   Levenberg–Marquardt on the arm with the analytic Jacobian, limits
//!   respected, random restarts from the caller's RNG);
//! - base-pose sampling around a target ([`BaseSampler`]: an annulus, yaw
//!   facing the target, the caller decides what is free);
//! - the collision geometry for `geom` ([`RobotModel::geometry`]): primitives
//!   per link from the URDF (a cylinder with spheres on its ends becomes one
//!   capsule; cylinders grow by [`URDF_CYLINDER_MARGIN`], the collision margin
//!   Bullet puts around them), the links a held object may touch, and the link pairs
//!   self-collision skips — rigidly attached links, links joined by one joint,
//!   and pairs touching in all of [`TOUCH_SAMPLES`] random configurations.
//!
//! Configurations are `hcsp_core` types: q = (x, y, yaw, j1..j7) as
//! [`RobotConfig`](hcsp_core::RobotConfig); the base link's pose is
//! [`BasePose::to_pose`](hcsp_core::BasePose::to_pose) (the URDF is refused
//! otherwise).
//!
//! # Example
//! ```
//! use hcsp_core::{BasePose, Pose, RobotConfig, RobotId};
//! use kin::{IkOptions, IkSolver, MOBILE_PANDA_HOME, RobotModel};
//! use rand::SeedableRng;
//! use std::path::Path;
//!
//! let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
//! let model = RobotModel::from_urdf_file(&urdf, "panda_tcp")?;
//! assert_eq!(model.joint_names()[2], "base_yaw");
//!
//! // Forward kinematics into a reusable buffer.
//! let q = RobotConfig { base: BasePose::new(1.0, 0.5, 0.3), arm: MOBILE_PANDA_HOME };
//! let mut poses = vec![Pose::identity(); model.link_count()];
//! model.fk(&q, &mut poses);
//! let tcp = poses[model.tcp_link()];
//!
//! // IK back to that tcp pose, deterministic for a given RNG state.
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
//! let arm = IkSolver::new().solve(&model, &q.base, &tcp, None, &mut rng, &IkOptions::default()).unwrap();
//! let reached = model.tcp_pose(&RobotConfig { base: q.base, arm });
//! assert!((reached.translation.vector - tcp.translation.vector).norm() <= 1e-3);
//!
//! // The home configuration is free of self-collision.
//! let geometry = model.geometry(RobotId::new(0))?;
//! let state = geom::RobotState::new(&geometry, &poses, None)?;
//! assert_eq!(geom::Checker::new().self_collision(&state), None);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod allowed;
mod base;
mod chain;
mod error;
mod fk;
mod grasp;
mod ik;
mod model;
mod scenario;
mod trig;
mod urdf;
mod xml;

pub use allowed::TOUCH_SAMPLES;
pub use base::{BaseSampler, BaseSamplerOptions, sample_base_pose};
pub use error::ModelError;
pub use grasp::{GripperSpec, grasp_candidates};
pub use ik::{IkCounters, IkFailure, IkOptions, IkSolver};
pub use model::{MOBILE_PANDA_HOME, RobotModel};
pub use scenario::Scenario;
pub use urdf::URDF_CYLINDER_MARGIN;
