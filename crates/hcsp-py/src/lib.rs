//! Python bindings of the refiner: the native half (`hcsp._native`) of the `hcsp` Python
//! package, built by maturin (`pip install ./crates/hcsp-py`).
//!
//! This crate holds no planning logic: it loads problems with `kin::Scenario`, solves them
//! with `refine::refinement::solve`, validates with `refine::validate`, and writes plans with
//! `refine::export`, exactly as the `refine` CLI does, so a plan found from Python is the CLI's
//! plan for the same problem, seed and options, byte for byte. The Python half
//! (`python/hcsp/__init__.py`) adds the exception classes' Python API, numpy arrays and
//! docstrings; `python/hcsp/_native.pyi` types this module.
//!
//! Planning runs with the GIL released (`Python::detach`), so other Python threads go on, on a
//! worker thread, so that Ctrl-C stops it promptly and raises `KeyboardInterrupt`.
//!
//! From Python (tests/test_hcsp.py runs this and more against the CLI):
//!
//! ```text
//! import hcsp
//! problem = hcsp.load("fixtures/fig1.ron")
//! plan = problem.solve(seed=1, time_limit=60.0)
//! print(plan.makespan_s)
//! ```

use hcsp_core::{Deadline, StopFlag};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use refine::composite::Schedule;
use refine::export::JsonSamples;
use refine::refinement::{Silent, SolveOptions, Variant};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

create_exception!(
    _native,
    HcspError,
    PyException,
    "Every error of the refiner: bad input or no plan."
);
create_exception!(
    _native,
    BadInput,
    HcspError,
    "A problem, model or plan that cannot be used; the message names the file, the item and \
     what is wrong (the CLI's exit code 2)."
);
create_exception!(
    _native,
    NoPlan,
    HcspError,
    "No valid plan within the limits (the CLI's exit code 1); the message says why, as the \
     CLI does."
);

/// Runs `work` on a worker thread with the GIL released, while this (Python's) thread looks
/// for signals every [`SIGNAL_POLL`]: on Ctrl-C (or any signal whose Python handler raises) it
/// raises `stop`, waits for the worker to end, which it does at its next deadline check, and
/// returns the handler's exception (`KeyboardInterrupt`) — unless `keep` accepts what the
/// worker returned after the stop (an anytime solve's best plan). Python handles signals only
/// on its main thread and only when that thread runs Python code, so a solve that kept the
/// main thread inside Rust would ignore Ctrl-C until it ended.
fn run_interruptibly<T: Send>(
    py: Python<'_>,
    stop: &StopFlag,
    work: impl FnOnce() -> T + Send,
    keep: impl Fn(&T) -> bool,
) -> PyResult<T> {
    std::thread::scope(|scope| {
        let worker = scope.spawn(work);
        loop {
            if worker.is_finished() {
                return worker.join().map_err(|_| {
                    HcspError::new_err("the planner panicked (a bug: please report it)")
                });
            }
            py.detach(|| std::thread::sleep(SIGNAL_POLL));
            if let Err(interrupt) = py.check_signals() {
                stop.raise();
                // The worker ends at its next deadline check; its result is dropped unless
                // `keep` wants it.
                return match py.detach(|| worker.join()) {
                    Ok(result) if keep(&result) => Ok(result),
                    _ => Err(interrupt),
                };
            }
        }
    })
}

/// How often a running solve looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(20);

fn bad_input(e: impl std::fmt::Display) -> PyErr {
    BadInput::new_err(e.to_string())
}

/// Python's `samples=` flag as the export's option.
fn dense(samples: bool) -> JsonSamples {
    if samples {
        JsonSamples::Dense
    } else {
        JsonSamples::None
    }
}

/// A loaded, checked problem with its robot models.
#[pyclass(module = "hcsp._native", frozen)]
struct Problem {
    /// Shared with the plans solved from it.
    scenario: Arc<kin::Scenario>,
}

#[pymethods]
impl Problem {
    /// The problem's name.
    #[getter]
    fn name(&self) -> String {
        self.scenario.problem().name.clone()
    }

    /// The robots' names, in the problem's order.
    #[getter]
    fn robots(&self) -> Vec<String> {
        let p = self.scenario.problem();
        p.robots.iter().map(|r| r.name.clone()).collect()
    }

    /// What `refine inspect` prints.
    fn summary(&self) -> String {
        refine::Summary::new(&self.scenario).to_string()
    }

    /// Refines the task plan (Steps 1–4 with backtracking) and validates the plan
    /// independently, as `refine solve` does; for a problem that gives only a goal, plans the
    /// task first (`refine::goal`), as `refine solve` does too. The GIL is released meanwhile. `improve`
    /// (s) and `improve_rounds` are `refine solve --improve` and `--improve-rounds`.
    #[pyo3(signature = (seed = 1, time_limit = 60.0, variant = "full", schedule = "async", improve = 0.0, improve_rounds = None))]
    #[allow(clippy::too_many_arguments)] // Python's keyword arguments, one each
    fn solve(
        &self,
        py: Python<'_>,
        seed: u64,
        time_limit: f64,
        variant: &str,
        schedule: &str,
        improve: f64,
        improve_rounds: Option<u32>,
    ) -> PyResult<Plan> {
        let Ok(budget) = Duration::try_from_secs_f64(improve) else {
            return Err(PyValueError::new_err(format!(
                "improve must be a non-negative, representable number of seconds, not {improve}"
            )));
        };
        let time_limit = match Duration::try_from_secs_f64(time_limit) {
            Ok(d) if !d.is_zero() => d,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "time_limit must be a positive, representable number of seconds, not {time_limit}"
                )));
            }
        };
        let variant = match variant.to_ascii_lowercase().as_str() {
            "full" => Variant::Full,
            "merge12" => Variant::Merge12,
            "merge123" => Variant::Merge123,
            other => {
                return Err(PyValueError::new_err(format!(
                    "variant must be \"full\", \"merge12\" or \"merge123\", not {other:?}"
                )));
            }
        };
        let schedule = match schedule.to_ascii_lowercase().as_str() {
            "async" => Schedule::Async,
            "sync" => Schedule::Sync,
            other => {
                return Err(PyValueError::new_err(format!(
                    "schedule must be \"async\" or \"sync\", not {other:?}"
                )));
            }
        };
        let stop = StopFlag::new();
        let options = SolveOptions {
            variant,
            seed,
            time_limit,
            stop: Some(stop.clone()),
            improve: refine::ImproveOptions {
                budget,
                max_rounds: improve_rounds,
            },
            ..SolveOptions::default()
        }
        .with_schedule(schedule);
        let scenario = &self.scenario;
        let name = refine::printable(&scenario.problem().name);
        let work = || {
            let started = std::time::Instant::now();
            let no_plan = |e: &dyn std::fmt::Display| {
                format!("{name}: no plan (seed {seed}, {variant} variant): {e}")
            };
            // A goal without a task plan: the task is planned first, as `refine solve` does
            // (`refine::goal`), on a copy of the scenario that then holds the task plan the
            // plan refines.
            let (plan, planned) = if scenario.problem().needs_task_plan() {
                let mut planned = kin::Scenario::new(scenario.problem().clone(), scenario.file())
                    .map_err(|e| e.to_string())?;
                let (outcome, _) = refine::goal::solve_goal(
                    &mut planned,
                    &options,
                    &refine::goal::GoalOptions::default(),
                    &mut Silent,
                    &mut |_, _, _| {},
                );
                (outcome.map_err(|e| no_plan(&e))?, Some(planned))
            } else {
                let plan = refine::refinement::solve(scenario, &options, &mut Silent)
                    .map_err(|e| no_plan(&e))?;
                (plan, None)
            };
            let checked: &kin::Scenario = planned.as_ref().unwrap_or(scenario);
            // As the CLI: the plan is checked by the independent validator, within the time
            // limit and 10 % to spare (and stopped by the same flag, unless the flag ended the
            // improvement: its best plan is then checked and returned).
            let deadline = Deadline::at(started + time_limit.mul_f64(1.1));
            let improved = !plan.stats.improvement.is_empty();
            let deadline = if improved && stop.is_raised() {
                deadline
            } else {
                deadline.with_stop(stop.clone())
            };
            match refine::validate::validate_until(checked, &plan, deadline) {
                Ok(report) if report.is_valid() => Ok((plan, planned)),
                Ok(report) => Err(format!("{name}: the plan failed validation:\n{report}")),
                Err(_) => Err(format!(
                    "{name}: time limit of {} s reached during validation of the plan",
                    time_limit.as_secs_f64()
                )),
            }
        };
        // Ctrl-C during improvement keeps the best plan so far (validated above).
        let keep = |r: &Result<(hcsp_core::Plan, Option<kin::Scenario>), String>| {
            r.as_ref()
                .is_ok_and(|(p, _)| !p.stats.improvement.is_empty())
        };
        let (plan, planned) = run_interruptibly(py, &stop, work, keep)?.map_err(NoPlan::new_err)?;
        Ok(Plan {
            plan,
            scenario: planned.map_or_else(|| Arc::clone(&self.scenario), Arc::new),
        })
    }

    /// Every violation of the hcsp-plan/2 document `plan_json` (ours or another planner's),
    /// as text; empty when the plan is valid.
    fn validate(&self, py: Python<'_>, plan_json: &str) -> PyResult<Vec<String>> {
        let scenario = &self.scenario;
        // The reader refuses another problem's plan itself (ExportError::OtherProblem).
        let plan = refine::export::plan_from_json_str(plan_json, Path::new("<plan>"), scenario)
            .map_err(bad_input)?;
        let report = py.detach(|| refine::validate::validate(scenario, &plan));
        Ok(report.violations.iter().map(ToString::to_string).collect())
    }
}

/// A validated plan.
#[pyclass(module = "hcsp._native", frozen)]
struct Plan {
    plan: hcsp_core::Plan,
    /// The problem it solves (for exports and robot names).
    scenario: Arc<kin::Scenario>,
}

#[pymethods]
impl Plan {
    /// The makespan (s): when the last robot finishes.
    #[getter]
    fn makespan_s(&self) -> f64 {
        self.plan.makespan()
    }

    /// The makespan in 240 Hz simulation steps (rounded up), the paper's unit.
    #[getter]
    fn makespan_steps(&self) -> u64 {
        self.plan.makespan_steps()
    }

    /// How the plan was found, as JSON (`hcsp_core::Stats`: per-step times and counters,
    /// backtracks with their causes, the makespan's lower bound).
    fn stats_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.plan.stats).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The hcsp-plan/2 document, robot model paths relative to `json_dir`.
    #[pyo3(signature = (json_dir, samples = false))]
    fn to_json(&self, json_dir: PathBuf, samples: bool) -> PyResult<String> {
        let with = dense(samples);
        let doc = refine::export::plan_json(&self.scenario, &self.plan, &json_dir, with)
            .map_err(bad_input)?;
        serde_json::to_string(&doc).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// Writes the hcsp-plan/2 document to `path`, as `refine solve --json` does.
    #[pyo3(signature = (path, samples = false))]
    fn save_json(&self, path: PathBuf, samples: bool) -> PyResult<()> {
        let with = dense(samples);
        refine::export::write_json(&self.scenario, &self.plan, &path, with).map_err(bad_input)
    }

    /// Writes the plan as plan.ron, as `refine solve --out` does.
    fn save_ron(&self, path: PathBuf) -> PyResult<()> {
        refine::export::write_plan_ron(&self.plan, &path).map_err(bad_input)
    }

    /// The trajectory of robot `robot` (its name or index): knot times and, per knot, the
    /// joint values in the order of the robot's joints.
    fn trajectory(&self, robot: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, Vec<Vec<f64>>)> {
        let p = self.scenario.problem();
        let index = if let Ok(name) = robot.extract::<String>() {
            p.robot_by_name(&name)
                .ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "no robot {:?} in problem {:?}",
                        refine::printable(&name),
                        refine::printable(&p.name)
                    ))
                })?
                .index()
        } else {
            let i: usize = robot.extract()?;
            if i >= p.robots.len() {
                return Err(PyValueError::new_err(format!(
                    "robot index {i} out of range: the problem has {} robots",
                    p.robots.len()
                )));
            }
            i
        };
        let waypoints = self
            .plan
            .trajectories
            .iter()
            .find(|t| t.robot.index() == index)
            .map(|t| t.waypoints.as_slice())
            .unwrap_or_default();
        Ok((
            waypoints.iter().map(|w| w.t).collect(),
            waypoints.iter().map(|w| w.q.to_array().to_vec()).collect(),
        ))
    }

    /// The robots' joint names, per robot, in the order of `trajectory`'s values.
    fn joint_names(&self) -> Vec<Vec<String>> {
        let p = self.scenario.problem();
        p.robot_ids()
            .map(|r| self.scenario.model(r).joint_names().to_vec())
            .collect()
    }
}

/// Loads and checks a problem file (RON, or JSON if its name ends in `.json`) with its robot
/// models.
#[pyfunction]
fn load(path: PathBuf) -> PyResult<Problem> {
    let scenario = kin::Scenario::load(&path).map_err(bad_input)?;
    Ok(Problem {
        scenario: Arc::new(scenario),
    })
}

/// A problem from JSON text (the problem format of docs/problem-format.md); robot model
/// paths are relative to `base_dir`, and errors name `<json>` in it.
#[pyfunction]
#[pyo3(signature = (text, base_dir = PathBuf::from(".")))]
fn problem_from_json(text: &str, base_dir: PathBuf) -> PyResult<Problem> {
    let file = base_dir.join("<json>");
    let problem = hcsp_core::Problem::from_json_str(text, &file).map_err(bad_input)?;
    let scenario = kin::Scenario::new(problem, &file).map_err(bad_input)?;
    Ok(Problem {
        scenario: Arc::new(scenario),
    })
}

/// The native module.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(problem_from_json, m)?)?;
    m.add_class::<Problem>()?;
    m.add_class::<Plan>()?;
    let py = m.py();
    m.add("HcspError", py.get_type::<HcspError>())?;
    m.add("BadInput", py.get_type::<BadInput>())?;
    m.add("NoPlan", py.get_type::<NoPlan>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
