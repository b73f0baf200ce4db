//! Plans in and out: the `hcsp-plan/2` JSON format for tools outside this project
//! (`--json`, read back by `refine validate`, so another planner's plan can be checked too),
//! the plan itself as RON (`--out plan.ron`), and the hcsp-run/1 run record (`--report`).
//!
//! The JSON format is specified field by field in `docs/plan-format.md`, and its JSON Schema
//! (generated from [`PlanJson`] by schemars: [`plan_schema`], `refine schema`) is
//! docs/hcsp-plan-2.schema.json. In short: the problem's name; per robot its joint names,
//! trajectory knots (linear in between), URDF, gripper link, velocity limits and
//! self-collision pairs; the fixed and movable objects and regions; every action with its
//! span, transition configuration, and grasp (transits) or placement (transfers); the
//! orderings the planner added; the makespan and its lower bound; and, with
//! [`JsonSamples::Dense`], the state of everything every 1/240 s. Objects follow the
//! validator's semantics (see [`validate`](crate::validate)): a held object's pose is the
//! gripper's tcp pose times the grasp.
//!
//! # Example
//! ```
//! use hcsp_core::{ActionId, ActionSpan, Plan, RobotId, Trajectory, Waypoint};
//! use refine::export::{JsonSamples, plan_json, read_plan, read_plan_ron, write_plan_ron};
//!
//! let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
//! let scenario = kin::Scenario::load(format!("{dir}/single.ron"))?;
//! let start = scenario.problem().robots[0].start;
//! let mut plan = Plan {
//!     problem: "single".into(),
//!     seed: 0,
//!     assignment: Default::default(),
//!     added_orderings: vec![],
//!     trajectories: vec![Trajectory {
//!         robot: RobotId::new(0),
//!         waypoints: vec![Waypoint { t: 0.0, q: start }, Waypoint { t: 0.5, q: start }],
//!     }],
//!     // The robot's two actions (transit, transfer), back to back.
//!     schedule: vec![
//!         ActionSpan { action: ActionId::new(0), start: 0.0, end: 0.25 },
//!         ActionSpan { action: ActionId::new(1), start: 0.25, end: 0.5 },
//!     ],
//!     stats: Default::default(),
//! };
//! plan.trajectories[0].waypoints[1].q.base.x += 0.1;
//!
//! // A JSON document needs every variable's value: this plan has no grasp or placement.
//! let e = plan_json(&scenario, &plan, dir.as_ref(), JsonSamples::None).unwrap_err();
//! assert!(e.to_string().contains("has no grasp"), "{e}");
//!
//! // With them (a made-up grasp and placement; `refine::validate` would say they do not
//! // hold), the document as if written into the fixtures folder, samples included.
//! let box_id = scenario.problem().plan.action(ActionId::new(0)).object;
//! plan.assignment.grasps.insert(
//!     ActionId::new(0),
//!     hcsp_core::Grasp { object: box_id, tcp_from_object: hcsp_core::Pose::identity() },
//! );
//! plan.assignment.placements.insert(ActionId::new(1), hcsp_core::Pose::identity());
//! let json = plan_json(&scenario, &plan, dir.as_ref(), JsonSamples::Dense)?;
//! assert_eq!(json.format, "hcsp-plan/2");
//! assert_eq!(json.robots[0].trajectory.len(), 2); // the knots
//! assert_eq!(json.robots[0].urdf.as_deref(), Some("robots/mobile_panda.urdf"));
//! let samples = json.samples.as_ref().expect("asked for");
//! assert_eq!(samples.len(), 121); // 0, 1/240, …, 0.5 s
//! assert!((samples[120].q[0][0] - 0.1).abs() < 1e-12);
//! assert_eq!(json.actions[1].from.as_deref(), Some("a"));
//!
//! // The plan itself round-trips through RON.
//! let file = std::env::temp_dir().join(format!("export-doc-{}.ron", std::process::id()));
//! write_plan_ron(&plan, &file)?;
//! assert_eq!(read_plan_ron(&file)?, plan);
//! // `read_plan` reads either format, for this problem only.
//! assert_eq!(read_plan(&file, &scenario)?, plan);
//! # std::fs::remove_file(&file)?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod json;
mod plan_doc;
mod plan_file;
mod read_json;
mod relative;
mod report;

pub use json::{JsonSamples, MAX_JSON_BYTES, plan_json, write_json};
pub use plan_doc::{
    ActionJson, ActionKindJson, FORMAT, FixedJson, KnotJson, MovableJson, OrderingJson, PlanJson,
    PoseJson, RegionJson, RobotJson, SampleJson, ShapeJson, plan_schema,
};
pub use plan_file::{plan_from_ron_str, plan_to_ron_string, read_plan_ron, write_plan_ron};
pub use read_json::plan_from_json_str;
pub use relative::relative_path;
pub use report::{RUN_FORMAT, RunReport, RunSetup};

/// Reads a plan for `scenario`'s problem: `hcsp-plan/2` JSON if the file's name ends in
/// `.json` (in any case), else plan.ron. Either way a regular file of at most
/// [`MAX_PLAN_BYTES`](hcsp_core::input::MAX_PLAN_BYTES), and a plan made for another
/// problem is refused ([`ExportError::OtherProblem`]).
pub fn read_plan(path: impl AsRef<Path>, scenario: &kin::Scenario) -> Result<Plan, ExportError> {
    let path = path.as_ref();
    let plan = if hcsp_core::format::is_json(path) {
        let text = hcsp_core::input::read_text(path, hcsp_core::input::MAX_PLAN_BYTES).map_err(
            |source| ExportError::Read {
                path: path.to_path_buf(),
                source,
            },
        )?;
        plan_from_json_str(&text, path, scenario)?
    } else {
        read_plan_ron(path)?
    };
    let name = &scenario.problem().name;
    if &plan.problem != name {
        return Err(ExportError::OtherProblem {
            path: path.to_path_buf(),
            plan: plan.problem,
            problem: name.clone(),
        });
    }
    Ok(plan)
}

use hcsp_core::Plan;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically ([`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExportError> {
    write_atomic_with(path, |w| {
        w.write_all(bytes).map_err(|source| ExportError::Io {
            path: path.to_path_buf(),
            source,
        })
    })
}

/// Writes a file atomically: `write` fills a new temporary file in the same
/// folder (buffered), which is flushed to disk and then renamed over `path`.
/// A reader (or a crash) sees the old file or the new one, never half of one,
/// and a failed write leaves `path` as it was and no temporary file behind.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> Result<(), ExportError>,
) -> Result<(), ExportError> {
    let io = |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    // The process id and a counter make the name unique among concurrent
    // writers; create_new refuses anything already there (no symlink followed).
    static COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.{n}.tmp", std::process::id()));
    let tmp = dir.join(tmp_name);
    let file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&tmp)
        .map_err(io)?;
    let result = (|| {
        let mut w = std::io::BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| io(e.into_error()))?;
        file.sync_all().map_err(io)?;
        std::fs::rename(&tmp, path).map_err(io)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Why a plan could not be exported, written or read.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// An input file could not be read (not a regular file, too large, not UTF-8…).
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: hcsp_core::input::ReadError,
    },
    /// A plan file parses but breaks a rule of the format.
    #[error("{}: {item}: {detail}", path.display())]
    InvalidPlan {
        /// The file.
        path: PathBuf,
        /// The item at fault.
        item: String,
        /// What is wrong.
        detail: String,
    },
    /// The JSON document could not be encoded.
    #[error("{}: cannot encode the plan as JSON: {source}", path.display())]
    Json {
        /// The file being written.
        path: PathBuf,
        /// What serde_json said.
        #[source]
        source: serde_json::Error,
    },
    /// A plan file is not valid JSON of the `hcsp-plan/2` shape.
    #[error("{}:{line}:{column}: not a valid hcsp-plan/2 file: {message}", path.display())]
    JsonDecode {
        /// The file.
        path: PathBuf,
        /// Where (1-based; 0 when serde_json gives no position).
        line: usize,
        /// The column (1-based).
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// The plan file solves another problem than the one given.
    #[error(
        "{}: the plan is for problem {:?}, not {:?}",
        path.display(),
        crate::printable(plan),
        crate::printable(problem)
    )]
    OtherProblem {
        /// The plan file.
        path: PathBuf,
        /// The problem the plan names.
        plan: String,
        /// The problem given.
        problem: String,
    },
    /// The plan could not be encoded as RON.
    #[error("cannot encode the plan as RON: {0}")]
    RonEncode(#[source] Box<ron::Error>),
    /// A plan file is not a valid RON plan.
    #[error("{}: not a valid plan file: {source}", path.display())]
    RonDecode {
        /// The file (or `<string>`).
        path: PathBuf,
        /// What ron said, with the line and column (boxed: it is large).
        #[source]
        source: Box<ron::error::SpannedError>,
    },
    /// The plan lacks something the format needs.
    #[error("the plan cannot be exported: {0}")]
    Incomplete(String),
    /// The JSON document would be larger than [`MAX_JSON_BYTES`].
    #[error(
        "{}: the JSON document would be about {:.1} GB ({samples} samples at 240 Hz), \
         more than the cap of {:.1} GB; the plan file (--out) holds the same plan in waypoints",
        path.display(),
        *estimate as f64 / 1e9,
        *cap as f64 / 1e9
    )]
    TooLarge {
        /// The file not written.
        path: PathBuf,
        /// Its estimated size (bytes).
        estimate: u64,
        /// Its samples.
        samples: u64,
        /// The cap (bytes): [`MAX_JSON_BYTES`].
        cap: u64,
    },
    /// No relative path leads from the JSON file's folder to a robot model.
    #[error("no relative path from {} to the robot model {}", from.display(), to.display())]
    NoRelativePath {
        /// The JSON file's folder.
        from: PathBuf,
        /// The URDF file.
        to: PathBuf,
    },
}
