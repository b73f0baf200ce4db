//! # prm — one probabilistic roadmap per robot and motion problem
//!
//! Step 3 of the refinement (individual motion planning, Section III-D of the paper): every
//! abstract action of a robot is three motion problems — the base drives to the action's base
//! pose with the arm at home (carrying the held object in a transfer), the arm moves to the
//! transition configuration with the base fixed, and back home. Other robots are ignored here.
//! Each problem gets a [`Roadmap`] with a start and a goal vertex; the whole roadmap is kept,
//! because Step 4 (`drrt`) walks it: vertex configurations ([`Roadmap::config`]), neighbours
//! ([`Roadmap::neighbors`]), edge verdicts ([`Roadmap::edge`], [`Roadmap::check_edge`]) and
//! costs to the goal ([`Roadmap::costs_to`]).
//!
//! - [`Space`]: sampling inside limits, a metric, interpolation, edge resolution and a kd-tree
//!   embedding. [`BaseSpace`] is (x, y, yaw) with an SE(2) metric that takes yaw the short way
//!   round; [`ArmSpace`] (= [`JointSpace<7>`]) the arm's joints; `JointSpace<2>` makes toy worlds.
//! - [`Roadmap`]: samples from the caller's RNG (deterministic for a seed), neighbours from a
//!   `kiddo` kd-tree ([`Degree`]: fixed or PRM*'s `e(1 + 1/d) log n`), the graph in `petgraph`,
//!   *lazy* edge validation — an edge is checked only when a candidate path uses it, and its
//!   verdict ([`EdgeState`]) is cached — and A*; grown in batches until start and goal connect or
//!   a [`Limits`] budget runs out ([`PrmError::BudgetExhausted`] says which).
//!   [`Roadmap::shortcut`] shortens a path by adding free shortcut edges to the roadmap.
//! - [`Validity`]: the collision oracle the roadmap asks about configurations; edges are checked
//!   point by point at the space's resolution in bisection order ([`check_motion`]).
//!   [`RobotValidity`] is the real one: kin's FK and geom's checker against a [`RobotWorld`].
//!
//! # Example
//! A point robot in the unit square, with a wall between start and goal:
//! ```
//! use prm::{JointSpace, Limits, Params, Roadmap, Space};
//! use rand::SeedableRng;
//! use rand_chacha::ChaCha8Rng;
//!
//! let space = JointSpace::new([0.0, 0.0], [1.0, 1.0], 0.01);
//! // The wall x ∈ [0.45, 0.55], y ≤ 0.8: paths go over its top.
//! let mut free = |q: &[f64; 2]| !((0.45..=0.55).contains(&q[0]) && q[1] <= 0.8);
//! let mut map = Roadmap::new(space, [0.1, 0.1], [0.9, 0.1], Params::default(), &mut free)?;
//! let mut rng = ChaCha8Rng::seed_from_u64(7);
//! let path = map.solve(&mut free, &mut rng, Limits::samples(2_000))?;
//!
//! let configs = map.configs(&path);
//! assert_eq!(configs.first(), Some(&[0.1, 0.1]));
//! assert_eq!(configs.last(), Some(&[0.9, 0.1]));
//! assert!(path.cost > 1.4); // around the wall, not through it (0.8 straight)
//! // Every edge of the path was validated; many edges of the roadmap never were.
//! let c = map.counters();
//! assert!(c.edge_checks < map.edge_count() as u64);
//! # Ok::<(), prm::PrmError>(())
//! ```

mod error;
mod graph;
mod roadmap;
mod robot;
mod robot_roadmap;
mod search;
mod space;
mod validity;

pub use error::{Budget, PrmError};
pub use graph::{EdgeData, EdgeId, EdgeState, Path, VertexId};
pub use roadmap::{Degree, Limits, Params, Roadmap, RoadmapCounters};
pub use robot::{RobotValidity, RobotWorld};
pub use robot_roadmap::{RoadmapRef, RobotRoadmap};
pub use space::{
    ARM_RESOLUTION, ArmSpace, BASE_ANGULAR_RESOLUTION, BASE_LINEAR_RESOLUTION, BaseSpace,
    JointSpace, Space, YAW_WEIGHT, yaw_difference,
};
pub use validity::{Validity, check_motion};

/// A roadmap of base motions (x, y, yaw; embedded as (x, y, w·cos, w·sin)).
pub type BaseRoadmap = Roadmap<BaseSpace, 4>;

/// A roadmap of arm motions (7 joints).
pub type ArmRoadmap = Roadmap<ArmSpace, { hcsp_core::ARM_DOF }>;

#[cfg(test)]
mod tests;
