//! The problem file format (RON, or the same structure in JSON), documented in
//! `docs/problem-format.md`, and its loader.
//!
//! [`spec`] mirrors the file as written (names as strings); `load` resolves
//! names to typed ids and checks every rule the file must follow, returning a
//! [`LoadError`] that names the file, the position where RON gives one, the
//! item and what is wrong.

mod error;
mod load;
pub mod spec;

pub use error::{LoadError, LoadErrorKind, Position};
pub use load::{is_json, read_spec};
