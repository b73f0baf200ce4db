//! # refine — the four-step refinement with informed backtracking
//!
//! Not built yet (issue 4), apart from the `refine` command-line tool, which
//! for now loads, validates and summarises a problem file. This crate will
//! hold Steps 1–4 (placements, transition configurations, individual motion
//! planning, composite motion planning), the backtracking that carries a
//! failure's cause back to the step that can change it, the ablation
//! variants, the independent plan validator and the plan export.

pub mod composite;
pub mod export;
pub mod merged;
pub mod motion;
pub mod placements;
pub mod refinement;
pub mod streams;
mod summary;
pub mod transitions;
pub mod validate;

pub use summary::Summary;
