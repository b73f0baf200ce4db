//! Runs a list of planner runs on `jobs` worker threads (each run is its own
//! process) and reports progress: an indicatif bar on a terminal, one plain
//! line per finished run otherwise (CI logs, a batch scheduler's output
//! file).

use super::record::{self, Outcome, Record};
use super::runner::{Planner, RunSpec};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ProgressMode {
    /// A bar when stderr is a terminal, plain lines when it is not.
    Auto,
    /// Nothing (tests).
    #[cfg_attr(not(test), allow(dead_code))]
    Quiet,
}

/// Runs every spec and returns the records sorted by (team size, variant,
/// schedule, seed), whatever order they finished in.
pub(crate) fn run_all(
    planner: &Planner,
    specs: &[RunSpec],
    jobs: usize,
    mode: ProgressMode,
) -> Vec<Record> {
    run_each(specs, jobs, mode, |spec| planner.run(spec))
}

/// [`run_all`] with the run left to `run` (the scale experiment picks one
/// [`Planner`], one problem, per team size).
pub(crate) fn run_each(
    specs: &[RunSpec],
    jobs: usize,
    mode: ProgressMode,
    run: impl Fn(RunSpec) -> Record + Sync,
) -> Vec<Record> {
    let progress = Mutex::new(Progress::new(specs.len(), mode));
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::with_capacity(specs.len()));
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, specs.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&spec) = specs.get(i) else { break };
                    let record = run(spec);
                    if let Ok(mut p) = progress.lock() {
                        p.finished(&record);
                    }
                    if let Ok(mut r) = results.lock() {
                        r.push(record);
                    }
                }
            });
        }
    });
    if let Ok(p) = progress.into_inner() {
        p.done();
    }
    let mut records = results.into_inner().unwrap_or_default();
    record::sort(&mut records);
    records
}

struct Progress {
    total: usize,
    done: usize,
    solved: usize,
    started: Instant,
    view: View,
}

enum View {
    Bar(ProgressBar),
    Lines,
    Quiet,
}

impl Progress {
    fn new(total: usize, mode: ProgressMode) -> Self {
        let view = match mode {
            ProgressMode::Quiet => View::Quiet,
            ProgressMode::Auto if std::io::stderr().is_terminal() => {
                let bar = ProgressBar::new(total as u64);
                let style = ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:30}] {pos}/{len} runs, {msg}, ETA {eta}",
                )
                .map(|s| s.progress_chars("=> "))
                .unwrap_or_else(|_| ProgressStyle::default_bar());
                bar.set_style(style);
                bar.set_message("0 solved");
                bar.enable_steady_tick(Duration::from_secs(1));
                View::Bar(bar)
            }
            ProgressMode::Auto => View::Lines,
        };
        Self {
            total,
            done: 0,
            solved: 0,
            started: Instant::now(),
            view,
        }
    }

    fn finished(&mut self, r: &Record) {
        self.done += 1;
        if r.outcome == Outcome::Solved {
            self.solved += 1;
        }
        let what = match (r.outcome, r.planning_time_s) {
            (Outcome::Solved, Some(t)) => format!("solved in {t:.1} s"),
            (o, _) => format!(
                "{} ({})",
                o.name(),
                r.error.as_deref().unwrap_or("no message")
            ),
        };
        let team = r
            .team_size
            .map_or(String::new(), |n| format!("{n} robots, "));
        let line = format!(
            "{team}{} {} seed {}: {what}",
            r.variant.name(),
            r.schedule.name(),
            r.seed
        );
        match &self.view {
            View::Bar(bar) => {
                bar.inc(1);
                bar.set_message(format!("{} solved", self.solved));
                bar.println(line);
            }
            View::Lines => {
                let elapsed = self.started.elapsed().as_secs_f64();
                let eta = elapsed / self.done as f64 * (self.total - self.done) as f64;
                eprintln!(
                    "[{}/{}] {line}; {} solved so far, ETA {}",
                    self.done,
                    self.total,
                    self.solved,
                    clock(eta)
                );
            }
            View::Quiet => {}
        }
    }

    fn done(self) {
        if let View::Bar(bar) = self.view {
            bar.finish_with_message(format!("{} solved", self.solved));
        }
    }
}

/// `1m05s`, `42s`.
fn clock(secs: f64) -> String {
    let s = secs.round() as u64;
    if s >= 60 {
        format!("{}m{:02}s", s / 60, s % 60)
    } else {
        format!("{s}s")
    }
}
