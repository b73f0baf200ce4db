//! The workspace's one convention for counting work (after rapier's
//! `counters` module): every `*Counters` type is plain counts that can be
//! summed over runs ([`Counters::add`]), zeroed ([`Counters::reset`]) and
//! printed (`Display`), and a field's name says its unit, the same in every
//! crate:
//!
//! - `queries`, `geom_queries`, and [`StepStats::collision_checks`](crate::StepStats::collision_checks):
//!   calls into geom (one robot, object or pair query each);
//! - `config_checks`: robot configurations placed and checked (forward
//!   kinematics, then the queries it needs);
//! - `edge_checks`: roadmap or composite edges checked (each many configurations);
//! - `samples`, `iterations`, `attempts`, `solves`: draws and loop turns of
//!   the algorithm named by the type.

/// Counts of work that add up over runs.
///
/// ```
/// use hcsp_core::{Counters, StepStats};
/// let mut total = StepStats::default();
/// let run = StepStats { samples: 3, ik_calls: 2, ..StepStats::default() };
/// total.add(&run);
/// total.add(&run);
/// assert_eq!((total.samples, total.ik_calls), (6, 4));
/// total.reset();
/// assert_eq!(total, StepStats::default());
/// ```
pub trait Counters: Default {
    /// Adds another run's counts to these.
    fn add(&mut self, other: &Self);

    /// Back to zero.
    fn reset(&mut self) {
        *self = Self::default();
    }
}
