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

/// The `hcsp-plan/1` document of `plan`, with robot model paths relative to
/// `json_dir` (the folder the JSON file will be in; it must exist).
///
/// Fails if an action has no span in the schedule, or a robot model has no
/// relative path from `json_dir`.
pub fn plan_json(
    scenario: &Scenario,
    plan: &Plan,
    json_dir: &Path,
) -> Result<PlanJson, ExportError> {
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

    let (actions, spans) = action_rows(p, plan)?;

    let motions = Motions::new(p, &plan.trajectories);
    let timeline = Timeline::new(scenario, plan, &motions, &spans);
    // One sample per 240 Hz instant: refuse a plan longer than the validator
    // checks rather than write (or allocate) without bound.
    let makespan = motions.makespan();
    if makespan > hcsp_core::input::MAX_PLAN_DURATION_S {
        return Err(ExportError::Incomplete(format!(
            "the plan lasts {makespan} s, more than the supported maximum of {} s",
            hcsp_core::input::MAX_PLAN_DURATION_S
        )));
    }
    let steps = steps_in(makespan);
    let mut samples = Vec::with_capacity(steps + 1);
    let mut tcp = vec![Pose::identity(); p.robots.len()];
    let mut objects = vec![ObjectAt::default(); p.movable.len()];
    for k in 0..=steps {
        let t = k as f64 / SIMULATION_HZ;
        let q: Vec<_> = p.robot_ids().map(|r| motions.at(r, t)).collect();
        for r in p.robot_ids() {
            tcp[r.index()] = scenario.model(r).tcp_pose(&q[r.index()]);
        }
        timeline.objects_at(t, &tcp, &mut objects);
        let held = p
            .robot_ids()
            .map(|r| {
                objects
                    .iter()
                    .position(|o| o.holder == Holder::Held(r))
                    .map(|m| p.movable[m].name.clone())
            })
            .collect();
        samples.push(SampleJson {
            t,
            q: q.iter().map(|c| c.to_array()).collect(),
            held,
            objects: objects.iter().map(|o| (&o.pose).into()).collect(),
        });
    }
    Ok(PlanJson {
        format: FORMAT.to_string(),
        dt: DT,
        robots,
        fixed,
        movable,
        regions,
        actions,
        samples,
    })
}

/// Writes the `hcsp-plan/1` document of `plan` to `path` (its folder must
/// exist; robot models are named relative to it).
pub fn write_json(
    scenario: &Scenario,
    plan: &Plan,
    path: impl AsRef<Path>,
) -> Result<(), ExportError> {
    let path = path.as_ref();
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let doc = plan_json(scenario, plan, dir)?;
    super::write_atomic_with(path, |w| {
        serde_json::to_writer(w, &doc).map_err(|source| ExportError::Json {
            path: path.to_path_buf(),
            source,
        })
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
