//! # prm — one probabilistic roadmap per robot and motion problem
//!
//! Not built yet (issue 3). This crate will hold, for Step 3 of the
//! refinement (individual motion planning, other robots ignored):
//!
//! - roadmaps in a robot's base space (x, y, yaw with an SE(2) metric that
//!   wraps yaw) or arm space (7 joints), each with a start and a goal;
//! - sampling inside the limits from the caller's random stream, neighbours
//!   from a `kiddo` kd-tree, the graph in `petgraph`, lazy edge validation with
//!   cached verdicts, and A* on the graph;
//! - collision against what the caller says is there, through `geom`.
//!
//! The whole roadmap is kept: the composite search in `drrt` walks it.
