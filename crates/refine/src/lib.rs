//! # refine — the four-step refinement with informed backtracking
//!
//! Turns a task plan ⟨{a_r}, ≺, s0⟩ into an executable, validated,
//! asynchronous plan (Section III of the paper):
//!
//! 1. [`placements`]: object placements per region, orderings added only
//!    where the most constrained problem has no solution;
//! 2. [`transitions`]: grasps, base poses and IK for every transit–transfer
//!    pair, other robots ignored;
//! 3. [`motion`]: prm roadmaps per robot and action (base, approach, retract);
//! 4. [`composite`]: drrt over the roadmaps, asynchronous or synchronous.
//!
//! [`solve`] ([`refinement::solve`]) runs them with backtracking that carries a failure's
//! cause to the step that can change it; [`merged`] holds the paper's ablation
//! variants. Every plan passes the independent [`validate`] before `solve`
//! returns it, and [`export`] writes it for `refine validate` and for tools
//! outside the project (hcsp-plan/2 JSON, the hcsp-run/1 run record).
//!
//! # Example
//! ```
//! use refine::{Silent, SolveOptions, solve};
//!
//! let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
//! let scenario = kin::Scenario::load(format!("{dir}/single.ron"))?;
//! let plan = solve(&scenario, &SolveOptions::default(), &mut Silent)?;
//! assert!(refine::validate::validate(&scenario, &plan).is_valid());
//! assert!(plan.makespan() > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod composite;
pub mod diagnosis;
pub mod export;
pub mod goal;
pub mod improve;
pub mod merged;
pub mod motion;
pub mod outputs;
pub mod placements;
pub mod progress;
pub mod reachability;
pub mod refinement;
mod run;
mod solve_error;
mod solve_options;
mod standing;
mod step4;
mod steps;
pub mod streams;
mod summary;
pub mod transitions;
pub mod validate;

pub use composite::Schedule;
pub use improve::ImproveOptions;
pub use refinement::{Progress, Silent, SolveError, SolveOptions, Step, Variant, solve};
pub use summary::{Summary, counted, printable, task_plan_text};
