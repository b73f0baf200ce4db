//! The `hcsp-plan/1` JSON document (docs/plan-format.md), as serde types.

use super::{ExportError, relative_path};
use crate::validate::DT;
use crate::validate::dense::steps_in;
use crate::validate::motion::Motions;
use crate::validate::timeline::{Holder, ObjectAt, Timeline};
use hcsp_core::{ActionKind, ActionSpan, Plan, Pose, ROBOT_DOF, SIMULATION_HZ, Shape};
use kin::Scenario;
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The value of the document's `format` field.
pub const FORMAT: &str = "hcsp-plan/1";

/// A whole `hcsp-plan/1` document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanJson {
    /// Always [`FORMAT`].
    pub format: String,
    /// Time between samples (s): 1/240.
    pub dt: f64,
    /// The robots, in the problem's order (the order of `q` and `held` in samples).
    pub robots: Vec<RobotJson>,
    /// The fixed objects.
    pub fixed: Vec<FixedJson>,
    /// The movable objects, in the problem's order (the order of `objects` in samples).
    pub movable: Vec<MovableJson>,
    /// The workspace regions.
    pub regions: Vec<RegionJson>,
    /// Every abstract action with its span, in task-plan order.
    pub actions: Vec<ActionJson>,
    /// One sample every `dt` from 0 to the makespan.
    pub samples: Vec<SampleJson>,
}

/// A robot: its model and what a simulator needs to replay it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotJson {
    /// The robot's name.
    pub name: String,
    /// Its URDF, relative to the folder of the JSON file.
    pub urdf: String,
    /// The URDF joint names in the order of `q`.
    pub joints: Vec<String>,
    /// The URDF link whose frame grasps are given in and that carries held
    /// objects: the problem's tcp link.
    pub gripper_link: String,
    /// Velocity limits per joint, in the order of `joints` (m/s or rad/s).
    pub velocity_limits: Vec<f64>,
    /// URDF link pairs that are not checked for self-collision.
    pub allowed_collisions: Vec<[String; 2]>,
}

/// A fixed object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixedJson {
    /// Its name.
    pub name: String,
    /// Its shape in its own frame.
    pub shape: ShapeJson,
    /// Its world pose.
    pub pose: PoseJson,
}

/// A movable object (its poses are in the samples).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MovableJson {
    /// Its name.
    pub name: String,
    /// Its shape in its own frame.
    pub shape: ShapeJson,
}

/// A workspace region: a rectangle in the xy plane of its frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RegionJson {
    /// Its name.
    pub name: String,
    /// Its frame in the world (z up, rectangle centred on the origin).
    pub pose: PoseJson,
    /// Half of the rectangle's size along the frame's x and y (m).
    pub half_extents: [f64; 2],
}

/// Transit or transfer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionKindJson {
    /// Moving empty-handed to grasp `object`.
    Transit,
    /// Carrying `object` and placing it.
    Transfer,
}

/// An abstract action and when the plan runs it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionJson {
    /// The robot's name.
    pub robot: String,
    /// Transit or transfer.
    pub kind: ActionKindJson,
    /// The object grasped or carried.
    pub object: String,
    /// The region the robot comes from (transit; `null` for a robot's first
    /// action) or the object is taken from (transfer).
    pub from: Option<String>,
    /// The region where the object is grasped (transit) or placed (transfer).
    pub to: String,
    /// Start time (s).
    pub start: f64,
    /// End time (s): the robot is at the action's transition configuration.
    pub end: f64,
}

/// The state of everything at one instant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampleJson {
    /// Time (s): k · dt.
    pub t: f64,
    /// Each robot's joint values, in the order of its `joints`.
    pub q: Vec<[f64; ROBOT_DOF]>,
    /// The name of the object each robot holds, or `null`.
    pub held: Vec<Option<String>>,
    /// Every movable object's world pose, in the order of `movable`.
    pub objects: Vec<PoseJson>,
}

/// A shape: `{"box": {"half_extents": [x, y, z]}}` and so on.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShapeJson {
    /// A box centred on its origin.
    Box {
        /// Half sizes along x, y, z (m).
        half_extents: [f64; 3],
    },
    /// A cylinder along local z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half of its length (m).
        half_height: f64,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A capsule along local z.
    Capsule {
        /// Radius of the cylinder and the caps (m).
        radius: f64,
        /// Half of the cylinder part's length (m).
        half_height: f64,
    },
}

impl From<&Shape> for ShapeJson {
    fn from(s: &Shape) -> Self {
        match *s {
            Shape::Box { half_extents } => ShapeJson::Box { half_extents },
            Shape::Cylinder {
                radius,
                half_height,
            } => ShapeJson::Cylinder {
                radius,
                half_height,
            },
            Shape::Sphere { radius } => ShapeJson::Sphere { radius },
            Shape::Capsule {
                radius,
                half_height,
            } => ShapeJson::Capsule {
                radius,
                half_height,
            },
        }
    }
}

/// A pose: position and unit quaternion (x, y, z, w).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PoseJson {
    /// Position (m).
    pub xyz: [f64; 3],
    /// Orientation as a unit quaternion, scalar last.
    pub quat_xyzw: [f64; 4],
}

impl From<&Pose> for PoseJson {
    fn from(p: &Pose) -> Self {
        let v = p.translation.vector;
        let q = p.rotation;
        Self {
            xyz: [v.x, v.y, v.z],
            quat_xyzw: [q.i, q.j, q.k, q.w],
        }
    }
}

impl PoseJson {
    /// Back to a pose (the quaternion is normalised).
    pub fn to_pose(&self) -> Pose {
        let [x, y, z] = self.xyz;
        let [qx, qy, qz, qw] = self.quat_xyzw;
        Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz)),
        )
    }
}

/// The largest JSON document [`write_json`] writes (bytes): 4 GiB, room for
/// a Fig. 1-sized plan of the longest supported duration
/// ([`MAX_PLAN_DURATION_S`](hcsp_core::input::MAX_PLAN_DURATION_S)). The
/// document holds one sample of every robot and object per 240 Hz instant,
/// so its size is duration × (robots + objects); past the cap the plan file
/// (`--out`), which holds only waypoints, is the way to keep the plan.
pub const MAX_JSON_BYTES: u64 = 4 << 30;

/// The `hcsp-plan/1` document of `plan`, with robot model paths relative to
/// `json_dir` (the folder the JSON file will be in; it must exist).
///
/// Fails if an action has no span in the schedule, a robot model has no
/// relative path from `json_dir`, or the plan lasts longer than the supported
/// maximum. The whole document is in memory: [`write_json`] streams it.
pub fn plan_json(
    scenario: &Scenario,
    plan: &Plan,
    json_dir: &Path,
) -> Result<PlanJson, ExportError> {
    let mut doc = head(scenario, plan, json_dir)?;
    let (_, spans) = action_rows(scenario.problem(), plan)?;
    let motions = Motions::new(scenario.problem(), &plan.trajectories);
    let timeline = Timeline::new(scenario, plan, &motions, &spans);
    let samples = Samples::new(scenario, &motions, &timeline)?;
    doc.samples.reserve(samples.steps + 1);
    samples
        .for_each(|s| {
            doc.samples.push(s);
            Ok::<(), std::convert::Infallible>(())
        })
        .unwrap_or_else(|e| match e {});
    Ok(doc)
}

/// Everything of the document but its samples.
fn head(scenario: &Scenario, plan: &Plan, json_dir: &Path) -> Result<PlanJson, ExportError> {
    let p = scenario.problem();
    let mut robots = Vec::with_capacity(p.robots.len());
    for r in p.robot_ids() {
        let robot = p.robot(r);
        let model = scenario.model(r);
        let links = model.link_names();
        let urdf = relative_path(json_dir, &robot.model)?;
        robots.push(RobotJson {
            name: robot.name.clone(),
            urdf: urdf.to_string_lossy().replace('\\', "/"),
            joints: model.joint_names().to_vec(),
            gripper_link: robot.tcp_link.clone(),
            velocity_limits: model.velocity_limits().to_vec(),
            allowed_collisions: model
                .allowed_collision_pairs()
                .iter()
                .map(|&(a, b)| [links[a].clone(), links[b].clone()])
                .collect(),
        });
    }
    let fixed = p
        .fixed
        .iter()
        .map(|f| FixedJson {
            name: f.name.clone(),
            shape: (&f.shape).into(),
            pose: (&f.pose).into(),
        })
        .collect();
    let movable = p
        .movable
        .iter()
        .map(|m| MovableJson {
            name: m.name.clone(),
            shape: (&m.shape).into(),
        })
        .collect();
    let regions = p
        .regions
        .iter()
        .map(|w| RegionJson {
            name: w.name.clone(),
            pose: (&w.frame).into(),
            half_extents: w.half_extents,
        })
        .collect();
    let (actions, _) = action_rows(p, plan)?;
    Ok(PlanJson {
        format: FORMAT.to_string(),
        dt: DT,
        robots,
        fixed,
        movable,
        regions,
        actions,
        samples: Vec::new(),
    })
}

/// The samples of a plan, computed one at a time (never all in memory).
struct Samples<'a> {
    scenario: &'a Scenario,
    motions: &'a Motions,
    timeline: &'a Timeline,
    /// The last sample's index: samples 0..=steps.
    steps: usize,
}

impl<'a> Samples<'a> {
    /// The samples of the plan the motions and timeline are of; fails if it
    /// lasts longer than the validator checks, rather than write (or loop)
    /// without bound.
    fn new(
        scenario: &'a Scenario,
        motions: &'a Motions,
        timeline: &'a Timeline,
    ) -> Result<Self, ExportError> {
        let makespan = motions.makespan();
        if makespan > hcsp_core::input::MAX_PLAN_DURATION_S {
            return Err(ExportError::Incomplete(format!(
                "the plan lasts {makespan} s, more than the supported maximum of {} s",
                hcsp_core::input::MAX_PLAN_DURATION_S
            )));
        }
        Ok(Self {
            scenario,
            motions,
            timeline,
            steps: steps_in(makespan),
        })
    }

    /// Calls `f` with every sample in time order, until it fails.
    fn for_each<E>(&self, mut f: impl FnMut(SampleJson) -> Result<(), E>) -> Result<(), E> {
        let mut scratch = self.scratch();
        (0..=self.steps).try_for_each(|k| f(self.sample(k, &mut scratch)))
    }

    /// Buffers for [`sample`](Self::sample): tcp poses and object states.
    fn scratch(&self) -> (Vec<Pose>, Vec<ObjectAt>) {
        let p = self.scenario.problem();
        (
            vec![Pose::identity(); p.robots.len()],
            vec![ObjectAt::default(); p.movable.len()],
        )
    }

    /// Sample `k` (at t = k · dt).
    fn sample(&self, k: usize, (tcp, objects): &mut (Vec<Pose>, Vec<ObjectAt>)) -> SampleJson {
        let p = self.scenario.problem();
        let t = k as f64 / SIMULATION_HZ;
        let q: Vec<_> = p.robot_ids().map(|r| self.motions.at(r, t)).collect();
        for r in p.robot_ids() {
            tcp[r.index()] = self.scenario.model(r).tcp_pose(&q[r.index()]);
        }
        self.timeline.objects_at(t, tcp, objects);
        let held = p
            .robot_ids()
            .map(|r| {
                objects
                    .iter()
                    .position(|o| o.holder == Holder::Held(r))
                    .map(|m| p.movable[m].name.clone())
            })
            .collect();
        SampleJson {
            t,
            q: q.iter().map(|c| c.to_array()).collect(),
            held,
            objects: objects.iter().map(|o| (&o.pose).into()).collect(),
        }
    }
}

/// Serialised as the JSON array of the samples, computed as they are written.
impl Serialize for Samples<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = serializer.serialize_seq(Some(self.steps + 1))?;
        self.for_each(|s| seq.serialize_element(&s))?;
        seq.end()
    }
}

/// The document as written: [`PlanJson`]'s fields in its order, with the
/// samples streamed.
#[derive(Serialize)]
struct Streamed<'a> {
    format: &'a str,
    dt: f64,
    robots: &'a [RobotJson],
    fixed: &'a [FixedJson],
    movable: &'a [MovableJson],
    regions: &'a [RegionJson],
    actions: &'a [ActionJson],
    samples: Samples<'a>,
}

/// A writer that fails once more than `left` bytes have gone through it.
struct Capped<'w> {
    inner: &'w mut dyn std::io::Write,
    cap: u64,
    left: u64,
}

impl std::io::Write for Capped<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = buf.len() as u64;
        if n > self.left {
            return Err(std::io::Error::other(format!(
                "the JSON document grows past the cap of {} bytes",
                self.cap
            )));
        }
        self.left -= n;
        self.inner.write_all(buf)?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Writes the `hcsp-plan/1` document of `plan` to `path` (its folder must
/// exist; robot models are named relative to it), streaming the samples: the
/// memory used does not grow with the plan's duration.
///
/// Fails as [`plan_json`] does, and before writing anything if the document
/// would be larger than [`MAX_JSON_BYTES`] (estimated from its first sample;
/// the write also stops at the cap, leaving `path` as it was).
pub fn write_json(
    scenario: &Scenario,
    plan: &Plan,
    path: impl AsRef<Path>,
) -> Result<(), ExportError> {
    write_json_within(scenario, plan, path.as_ref(), MAX_JSON_BYTES)
}

/// [`write_json`] with the cap given.
fn write_json_within(
    scenario: &Scenario,
    plan: &Plan,
    path: &Path,
    cap: u64,
) -> Result<(), ExportError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let doc = head(scenario, plan, dir)?;
    let (_, spans) = action_rows(scenario.problem(), plan)?;
    let motions = Motions::new(scenario.problem(), &plan.trajectories);
    let timeline = Timeline::new(scenario, plan, &motions, &spans);
    let samples = Samples::new(scenario, &motions, &timeline)?;
    let json = |source| ExportError::Json {
        path: path.to_path_buf(),
        source,
    };
    // The longest of nine samples spread over the plan, times the number of
    // samples: numbers differ in length (0.0 at the start, long fractions in
    // motion), so one sample alone says little.
    let mut scratch = samples.scratch();
    let mut longest = 0u64;
    for i in 0..=8 {
        let sample = samples.sample(samples.steps * i / 8, &mut scratch);
        longest = longest.max(serde_json::to_vec(&sample).map_err(json)?.len() as u64 + 1);
    }
    let estimate = longest.saturating_mul(samples.steps as u64 + 1);
    if estimate > cap {
        return Err(ExportError::TooLarge {
            path: path.to_path_buf(),
            estimate,
            samples: samples.steps as u64 + 1,
            cap,
        });
    }
    let streamed = Streamed {
        format: &doc.format,
        dt: doc.dt,
        robots: &doc.robots,
        fixed: &doc.fixed,
        movable: &doc.movable,
        regions: &doc.regions,
        actions: &doc.actions,
        samples,
    };
    super::write_atomic_with(path, |w| {
        let mut capped = Capped {
            inner: w,
            cap,
            left: cap,
        };
        serde_json::to_writer(&mut capped, &streamed).map_err(json)
    })
}

/// The abstract actions of `plan` with their time spans, in the task plan's
/// order, and the span of each action indexed by [`hcsp_core::ActionId`].
pub(crate) fn action_rows(
    p: &hcsp_core::Problem,
    plan: &Plan,
) -> Result<(Vec<ActionJson>, Vec<Option<ActionSpan>>), ExportError> {
    let mut spans: Vec<Option<ActionSpan>> = vec![None; p.plan.actions().len()];
    for s in &plan.schedule {
        if let Some(slot) = spans.get_mut(s.action.index())
            && slot.is_none()
        {
            *slot = Some(*s);
        }
    }
    let mut actions = Vec::with_capacity(spans.len());
    for id in p.plan.action_ids() {
        let a = p.plan.action(id);
        let span = spans[id.index()].ok_or_else(|| {
            ExportError::Incomplete(format!(
                "{} has no span in the schedule",
                p.describe_action(id)
            ))
        })?;
        actions.push(ActionJson {
            robot: p.robot(a.robot).name.clone(),
            kind: match a.kind {
                ActionKind::Transit => ActionKindJson::Transit,
                ActionKind::Transfer => ActionKindJson::Transfer,
            },
            object: p.object(a.object).name.clone(),
            from: a.from.map(|w| p.region(w).name.clone()),
            to: p.region(a.to).name.clone(),
            start: span.start,
            end: span.end,
        });
    }
    Ok((actions, spans))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::refinement::{self, Silent, SolveOptions};

    /// The streamed document is the in-memory one, byte for byte; one
    /// estimated above the cap is refused before anything is written, and one
    /// that grows past the cap as it is written leaves no file behind.
    #[test]
    fn the_json_is_streamed_and_capped() {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/single.ron");
        let scenario = Scenario::load(file).expect("scenario");
        let plan = refinement::solve(&scenario, &SolveOptions::default(), &mut Silent)
            .expect("single solves");
        let dir = std::env::temp_dir().join(format!("refine-json-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch");
        let path = dir.join("plan.json");
        let whole =
            serde_json::to_vec(&plan_json(&scenario, &plan, &dir).expect("doc")).expect("encode");
        write_json(&scenario, &plan, &path).expect("written");
        assert_eq!(std::fs::read(&path).expect("read"), whole);
        std::fs::remove_file(&path).expect("clean");

        let cap = whole.len() as u64 / 4;
        let e = write_json_within(&scenario, &plan, &path, cap).expect_err("too large");
        let ExportError::TooLarge {
            estimate, samples, ..
        } = e
        else {
            panic!("{e}")
        };
        assert_eq!(samples, steps_in(plan.makespan()) as u64 + 1);
        // The estimate is of the right size: within a factor of 2 of the truth.
        let size = whole.len() as f64;
        assert!(
            (size / 2.0..size * 2.0).contains(&(estimate as f64)),
            "{estimate} vs {size}"
        );
        assert!(!path.exists());

        // The write itself stops at the cap, whatever the estimate said.
        let mut sink = Vec::new();
        let mut capped = Capped {
            inner: &mut sink,
            cap: 1000,
            left: 1000,
        };
        let doc = plan_json(&scenario, &plan, &dir).expect("doc");
        let e = serde_json::to_writer(&mut capped, &doc).expect_err("past the cap");
        assert!(e.to_string().contains("past the cap of 1000 bytes"), "{e}");
        assert!(sink.len() <= 1000, "{}", sink.len());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
