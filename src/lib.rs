//! Umbrella crate of the workspace: re-exports each layer under one name so
//! that the cross-crate tests in `tests/` and downstream users can reach them.
//!
//! The layers, bottom to top (each depends only on the ones before it):
//! [`hcsp_core`] (problem and solution types), [`geom`] (collision), [`kin`]
//! (kinematics), [`prm`], [`drrt`] and [`refine`]. See `docs/ARCHITECTURE.md`.

pub use drrt;
pub use geom;
// Under its own name: `core` would shadow the standard library's `core`.
pub use hcsp_core;
pub use kin;
pub use prm;
pub use refine;
