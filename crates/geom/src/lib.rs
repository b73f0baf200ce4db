//! # geom — the collision world of the refinement planner
//!
//! Every collision question of the planner goes through this crate: transition configurations
//! (one robot vs the fixed scene and some movable objects), roadmap edges, composite multi-robot
//! motions (robot vs robot, held objects both ways) and the final plan validator.
//!
//! - [`StaticScene`]: the fixed objects, with parry's BVH as broad phase;
//! - [`ObjectLayout`]: the movable objects and where they are now (present or absent);
//! - [`RobotGeometry`]: a robot's primitives per link, allowed self-collision pairs, gripper links;
//! - [`RobotState`]: one robot at one configuration (link poses from kin's FK, held object);
//! - [`Checker`]: the queries, over reusable scratch (no allocation per query), with counters;
//! - [`check_edge`], [`BisectionOrder`], [`edge_sample_count`]: edges sampled midpoint first.
//!
//! Above geom poses are nalgebra [`Pose`] (`Isometry3<f64>`); inside, parry3d's f32 types
//! (chosen by benchmark, see docs/PERFORMANCE.md), converted once where poses enter.
//!
//! **Collision rule** ([`Meeting`]). A robot link collides with anything it touches, and so does
//! a held object: it is a rigid part of its robot (only its holder's gripper links may touch
//! it). Two objects at rest (fixed or movable) collide only if they interpenetrate by more than
//! [`RESTING_TOLERANCE`] (2 mm, the Contain tolerance), so an object resting on a table is not
//! in collision with the table.
//!
//! # Example
//! ```
//! use geom::{Attachment, Body, Checker, ObjectFilter, ObjectLayout, Pose, RobotGeometry, RobotState, Shape, StaticScene};
//! use hcsp_core::{FixedId, MovableId, RobotId};
//!
//! // A table, a cube on it, and a two-link "robot": a column and a hand.
//! let table = FixedId::new(0);
//! let scene = StaticScene::new(&[(table, Shape::cuboid(1.0, 1.0, 0.04), Pose::translation(1.0, 0.0, 0.70))])?;
//! let cube = MovableId::new(0);
//! let mut objects = ObjectLayout::new(&[(cube, Shape::cuboid(0.06, 0.06, 0.06))])?;
//! objects.set_pose(cube, &Pose::translation(1.0, 0.0, 0.75)); // resting on the table top (z = 0.72)
//! assert_eq!(objects.object_vs_scene(cube, &scene), None);
//!
//! let robot = RobotId::new(0);
//! let links = vec![
//!     vec![(Shape::Capsule { radius: 0.1, half_height: 0.4 }, Pose::translation(0.0, 0.0, 0.5))],
//!     vec![(Shape::cuboid(0.05, 0.15, 0.05), Pose::identity())],
//! ];
//! let geometry = RobotGeometry::new(robot, links, &[(0, 1)], &[1])?;
//! let mut checker = Checker::new();
//!
//! // Hand above the cube: free.
//! let poses = [Pose::identity(), Pose::translation(1.0, 0.0, 0.85)];
//! let state = RobotState::new(&geometry, &poses, None)?;
//! assert_eq!(checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::All), None);
//!
//! // Hand pushed into the table: the contact names the hand and the table.
//! let poses = [Pose::identity(), Pose::translation(1.0, 0.0, 0.71)];
//! let state = RobotState::new(&geometry, &poses, None)?;
//! let contact = checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::None).unwrap();
//! assert_eq!(contact.a, Body::Link { robot, link: 1 });
//! assert_eq!(contact.b, Body::Fixed(table));
//!
//! // Grasped: the cube moves with the hand, as part of the robot: held 1 mm into the table
//! // (which a cube at rest may be) it collides with it, held half a millimetre above it it is free.
//! objects.remove(cube);
//! let grasp = Attachment { object: cube, shape: objects.shape(cube), link: 1, link_from_object: Pose::translation(0.0, 0.0, -0.08) };
//! let poses = [Pose::identity(), Pose::translation(1.0, 0.0, 0.829)];
//! let state = RobotState::new(&geometry, &poses, Some(&grasp))?;
//! let contact = checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::All).unwrap();
//! assert_eq!(contact.b, Body::Fixed(table));
//! let poses = [Pose::identity(), Pose::translation(1.0, 0.0, 0.8305)];
//! let state = RobotState::new(&geometry, &poses, Some(&grasp))?;
//! assert_eq!(checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::All), None);
//! assert_eq!(checker.self_collision(&state), None);
//! # Ok::<(), geom::GeomError>(())
//! ```

mod body;
pub mod checker;
mod convert;
mod edge;
mod error;
mod objects;
mod placed;
mod robot;
mod scene;

pub use body::{Body, Contact};
pub use checker::{CheckCounters, Checker, ObjectFilter, PLANNING_CLEARANCE};
pub use edge::{BisectionOrder, check_edge, edge_sample_count, try_edge_sample_count};
pub use error::GeomError;
pub use hcsp_core::{Pose, Shape};
pub use objects::{Meeting, ObjectLayout, RESTING_TOLERANCE};
pub use robot::{Attachment, RobotGeometry, RobotState};
pub use scene::StaticScene;

#[cfg(test)]
mod tests;
