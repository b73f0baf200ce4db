//! The outer limit of a run, as every search takes it: a wall-clock instant by which it must
//! end, and a [`StopFlag`] that another thread may raise to stop it now (Ctrl-C in a notebook,
//! a GUI's cancel button).
//!
//! Searches are bounded by work (nodes, samples); a deadline only ends them, between two units
//! of work, with a typed time-limit error. So a plan never depends on when the check fired:
//! either the run returns the plan its work bound gives, or it returns no plan.
//!
//! ```
//! use hcsp_core::{Deadline, StopFlag};
//! use std::time::{Duration, Instant};
//!
//! let stop = StopFlag::new();
//! let deadline = Deadline::at(Instant::now() + Duration::from_secs(60)).with_stop(stop.clone());
//! assert!(!deadline.passed());
//! stop.raise(); // e.g. from a signal-watching thread
//! assert!(deadline.passed() && deadline.stopped());
//! assert!(!Deadline::none().passed());
//! ```

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// A flag shared between a run and whoever may stop it; clones share it. Equal when shared.
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A flag nobody has raised yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks every run that holds this flag to stop.
    pub fn raise(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// Whether the flag has been raised.
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

impl PartialEq for StopFlag {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl Eq for StopFlag {}

/// When a search must end: at an instant, when a [`StopFlag`] is raised, both, or never.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Deadline {
    at: Option<Instant>,
    stop: Option<StopFlag>,
}

impl Deadline {
    /// No limit.
    pub const fn none() -> Self {
        Self {
            at: None,
            stop: None,
        }
    }

    /// Ends at `at`.
    pub const fn at(at: Instant) -> Self {
        Self {
            at: Some(at),
            stop: None,
        }
    }

    /// This deadline, also ended when `stop` is raised.
    pub fn with_stop(mut self, stop: StopFlag) -> Self {
        self.stop = Some(stop);
        self
    }

    /// Whether the search must end now: the instant has passed or the flag is raised.
    pub fn passed(&self) -> bool {
        self.stopped() || self.at.is_some_and(|t| Instant::now() >= t)
    }

    /// Whether the flag is raised (the run was stopped, not out of time).
    pub fn stopped(&self) -> bool {
        self.stop.as_ref().is_some_and(StopFlag::is_raised)
    }
}

impl From<Instant> for Deadline {
    fn from(at: Instant) -> Self {
        Self::at(at)
    }
}

impl From<Option<Instant>> for Deadline {
    fn from(at: Option<Instant>) -> Self {
        Self { at, stop: None }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn a_deadline_passes_at_its_instant_or_when_stopped() {
        let past = Instant::now().checked_sub(Duration::from_millis(1));
        if let Some(past) = past {
            assert!(Deadline::at(past).passed());
            assert!(!Deadline::at(past).stopped(), "out of time, not stopped");
        }
        let later = Instant::now() + Duration::from_secs(3600);
        let stop = StopFlag::new();
        let d = Deadline::at(later).with_stop(stop.clone());
        assert!(!d.passed());
        stop.raise();
        assert!(d.passed() && d.stopped());
        assert!(!Deadline::none().passed());
    }

    #[test]
    fn flags_are_equal_when_shared() {
        let a = StopFlag::new();
        assert_eq!(a, a.clone());
        assert_ne!(a, StopFlag::new());
    }
}
