//! What a run tells its user while it works: the step, its attempt, the backtracks by cause
//! and the time used against the limit, through every backtrack (a run that backtracks a
//! thousand times must not look hung).
//!
//! On a terminal one live line ([`indicatif`]); otherwise (a log, a pipe) the first attempt
//! of each step and one line per batch of [`BATCH`] backtracks; or nothing.

use crate::refinement::{Progress, Step};
use hcsp_core::{Backtrack, ConstraintKind};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Backtracks per plain progress line.
pub const BATCH: usize = 100;

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// One live line, redrawn (stderr is a terminal).
    Live,
    /// Plain lines: each step's first attempt and every [`BATCH`] backtracks.
    Lines,
    /// Nothing.
    Quiet,
}

impl Style {
    /// [`Live`](Style::Live) if stderr is a terminal, else [`Lines`](Style::Lines); `Quiet`
    /// if asked.
    pub fn for_stderr(quiet: bool) -> Self {
        if quiet {
            Style::Quiet
        } else if std::io::stderr().is_terminal() {
            Style::Live
        } else {
            Style::Lines
        }
    }
}

/// A [`Progress`] on stderr.
#[derive(Debug)]
pub struct Reporter {
    style: Style,
    started: Instant,
    limit: Duration,
    step: Option<(Step, u64)>,
    backtracks: usize,
    by_cause: BTreeMap<ConstraintKind, usize>,
    bar: Option<ProgressBar>,
}

impl Reporter {
    /// A reporter for a run with time limit `limit`, starting now.
    pub fn new(style: Style, limit: Duration) -> Self {
        let bar = (style == Style::Live).then(|| {
            let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
            bar.set_style(
                ProgressStyle::with_template("{spinner} {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_spinner()),
            );
            bar.enable_steady_tick(Duration::from_millis(200));
            bar
        });
        Self {
            style,
            started: Instant::now(),
            limit,
            step: None,
            backtracks: 0,
            by_cause: BTreeMap::new(),
            bar,
        }
    }

    /// The state in words: "Step 2 (transition configurations), attempt 31; 30 backtracks
    /// (Kin 28, CFree 2); 1.2 s of 60 s".
    pub fn line(&self) -> String {
        let mut s = match self.step {
            Some((step, attempt)) => format!("{step}, attempt {attempt}"),
            None => "starting".to_string(),
        };
        let _ = write!(
            s,
            "; {}",
            crate::counted(self.backtracks, "backtrack", "backtracks")
        );
        if !self.by_cause.is_empty() {
            let causes: Vec<String> = self
                .by_cause
                .iter()
                .map(|(c, n)| format!("{c} {n}"))
                .collect();
            let _ = write!(s, " ({})", causes.join(", "));
        }
        let _ = write!(
            s,
            "; {:.1} s of {} s",
            self.started.elapsed().as_secs_f64(),
            self.limit.as_secs_f64()
        );
        s
    }

    /// Clears the live line (before the run's result is printed).
    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

impl Drop for Reporter {
    fn drop(&mut self) {
        self.finish();
    }
}

impl Progress for Reporter {
    fn step(&mut self, step: Step, attempt: u64) {
        self.step = Some((step, attempt));
        match self.style {
            Style::Live => {
                if let Some(bar) = &self.bar {
                    bar.set_message(self.line());
                }
            }
            Style::Lines if attempt == 1 => eprintln!("{step} …"),
            Style::Lines | Style::Quiet => {}
        }
    }

    fn backtrack(&mut self, backtrack: &Backtrack) {
        self.backtracks += 1;
        *self.by_cause.entry(backtrack.cause.constraint).or_default() += 1;
        match self.style {
            Style::Live => {
                if let Some(bar) = &self.bar {
                    bar.set_message(self.line());
                }
            }
            Style::Lines if self.backtracks.is_multiple_of(BATCH) => eprintln!("  {}", self.line()),
            Style::Lines | Style::Quiet => {}
        }
    }

    fn improvement(&mut self, round: &hcsp_core::ImprovementRound) {
        match self.style {
            Style::Live => {
                if let Some(bar) = &self.bar {
                    bar.println(format!("improving: {round}"));
                    bar.set_message(format!(
                        "improving after round {}; {:.1} s of {} s",
                        round.round,
                        self.started.elapsed().as_secs_f64(),
                        self.limit.as_secs_f64()
                    ));
                }
            }
            Style::Lines => eprintln!("improving: {round}"),
            Style::Quiet => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hcsp_core::Cause;

    #[test]
    fn the_line_counts_backtracks_by_cause() {
        let mut r = Reporter::new(Style::Quiet, Duration::from_secs(60));
        assert!(
            r.line().starts_with("starting; 0 backtracks; "),
            "{}",
            r.line()
        );
        r.step(Step::Transitions, 3);
        for c in [
            ConstraintKind::Kin,
            ConstraintKind::Kin,
            ConstraintKind::CFree,
        ] {
            r.backtrack(&Backtrack {
                from: Step::Transitions,
                to: Step::Placements,
                cause: Cause::new(c),
            });
        }
        let line = r.line();
        assert!(
            line.starts_with(&format!(
                "{}, attempt 3; 3 backtracks (CFree 1, Kin 2); ",
                Step::Transitions
            )),
            "{line}"
        );
        assert!(line.ends_with(" s of 60 s"), "{line}");
    }
}
