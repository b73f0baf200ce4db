//! The `hcsp-plan/2` JSON document (docs/plan-format.md) as serde types, and its JSON Schema.
//!
//! One type serves writing (`refine solve --json`) and reading (`refine validate PROBLEM
//! PLAN.json`, so that another planner's plan can be checked). The fields a replay tool needs
//! but the validator does not (URDF paths, shapes, regions, velocity limits…) may be left out
//! by another planner: they default to empty when read, and the problem file supplies the
//! world. Every number is SI: metres, radians, seconds.

use hcsp_core::{Pose, Shape};
use nalgebra::{Quaternion, Translation3, UnitQuaternion};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The value of the document's `format` field.
pub const FORMAT: &str = "hcsp-plan/2";

/// A whole `hcsp-plan/2` document: a timed multi-robot plan with its grasps, placements and
/// orderings, and what a simulator needs to replay it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(title = "hcsp-plan/2")]
pub struct PlanJson {
    /// Always `"hcsp-plan/2"`; a reader refuses anything else.
    #[schemars(extend("const" = "hcsp-plan/2"))]
    pub format: String,
    /// The name of the problem the plan solves (the problem file's `name`).
    pub problem: String,
    /// The seed the plan was found with (0 when another planner does not say).
    #[serde(default)]
    pub seed: u64,
    /// The end of the last robot's trajectory (s). Written for readers; `refine validate`
    /// recomputes it from the trajectories.
    #[serde(default)]
    pub makespan_s: Option<f64>,
    /// No plan with the same placements, grasps and transition configurations is shorter
    /// (s): the longest chain of straight-line solo durations at the velocity limits through
    /// each robot's sequence and the orderings. Absent when the planner does not know it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub makespan_lower_bound_s: Option<f64>,
    /// The robots, in the problem's order.
    pub robots: Vec<RobotJson>,
    /// The fixed objects (descriptive: the problem file is authoritative).
    #[serde(default)]
    pub fixed: Vec<FixedJson>,
    /// The movable objects in the problem's order, with their initial poses (descriptive).
    #[serde(default)]
    pub movable: Vec<MovableJson>,
    /// The workspace regions (descriptive).
    #[serde(default)]
    pub regions: Vec<RegionJson>,
    /// Every abstract action of the task plan, in the problem's order (robot by robot, each
    /// robot's actions in sequence); `added_orderings` refer to actions by index here.
    pub actions: Vec<ActionJson>,
    /// Orderings the planner added to the task plan's (Step 1's "m is placed after m' is
    /// removed"): `before` ends before `after` starts.
    #[serde(default)]
    pub added_orderings: Vec<OrderingJson>,
    /// Time between `samples` (s): 1/240. Present only with the samples.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// The state of everything every `dt` from 0 to the makespan (`refine solve
    /// --json-samples`); derived from the trajectories and ignored by `refine validate`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<Vec<SampleJson>>,
}

/// A robot: its trajectory, and what a simulator needs to replay it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotJson {
    /// The robot's name in the problem.
    pub name: String,
    /// The moving joints' URDF names, in the order of every `q` of this robot. A reader maps
    /// them by name: another planner may order them its own way.
    pub joints: Vec<String>,
    /// The trajectory's knots, in time order from t = 0: the robot moves linearly in joint
    /// space between consecutive knots and stays at the last one after it.
    pub trajectory: Vec<KnotJson>,
    /// Its URDF, relative to the folder of the JSON file (`/` separators).
    #[serde(default)]
    pub urdf: Option<String>,
    /// The URDF link that carries held objects and whose frame grasps are given in.
    #[serde(default)]
    pub gripper_link: Option<String>,
    /// Velocity limits per joint, in the order of `joints` (m/s or rad/s).
    #[serde(default)]
    pub velocity_limits: Vec<f64>,
    /// URDF link pairs that are never checked for self-collision.
    #[serde(default)]
    pub allowed_collisions: Vec<[String; 2]>,
}

/// One knot of a trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct KnotJson {
    /// Time (s).
    pub t: f64,
    /// The joint values at `t`, in the order of the robot's `joints` (m for prismatic
    /// joints, rad for revolute ones; the base yaw is not wrapped).
    pub q: Vec<f64>,
}

/// A fixed object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FixedJson {
    /// Its name.
    pub name: String,
    /// Its shape in its own frame.
    pub shape: ShapeJson,
    /// Its world pose.
    pub pose: PoseJson,
}

/// A movable object.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MovableJson {
    /// Its name.
    pub name: String,
    /// Its shape in its own frame.
    pub shape: ShapeJson,
    /// Its world pose before the plan starts.
    pub initial_pose: PoseJson,
}

/// A workspace region: a rectangle in the xy plane of its frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RegionJson {
    /// Its name.
    pub name: String,
    /// Its frame in the world (z up, rectangle centred on the origin).
    pub pose: PoseJson,
    /// Half of the rectangle's size along the frame's x and y (m).
    pub half_extents: [f64; 2],
}

/// Transit or transfer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum ActionKindJson {
    /// Moving empty-handed to grasp `object`.
    Transit,
    /// Carrying `object` and placing it.
    Transfer,
}

/// An abstract action, when the plan runs it, and the values it gives its variables.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ActionJson {
    /// The robot's name.
    pub robot: String,
    /// Transit or transfer.
    pub kind: ActionKindJson,
    /// The object grasped or carried.
    pub object: String,
    /// The region the robot comes from (transit; `null` for a robot's first action) or the
    /// object is taken from (transfer).
    #[serde(default)]
    pub from: Option<String>,
    /// The region where the object is grasped (transit) or placed (transfer).
    pub to: String,
    /// Start time (s).
    pub start: f64,
    /// End time (s): a transit's is the instant of the grasp, a transfer's that of the
    /// release.
    pub end: f64,
    /// The transition configuration at `end`, in the order of the robot's `joints`. When
    /// left out, a reader takes the trajectory's configuration at `end`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<Vec<f64>>,
    /// Transits only, required there: the grasp, the object's pose in the gripper link's
    /// frame ("tcp from object"), held until the robot's next transfer releases it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub grasp: Option<PoseJson>,
    /// Transfers only, required there: the object's world pose where it is released.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub placement: Option<PoseJson>,
}

/// "`before` ends before `after` starts", by index in `actions`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OrderingJson {
    /// The action that must be finished first.
    pub before: usize,
    /// The action that waits for it.
    pub after: usize,
}

/// The state of everything at one instant (dense samples, `--json-samples`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SampleJson {
    /// Time (s): k · dt.
    pub t: f64,
    /// Each robot's joint values, in the order of its `joints`.
    pub q: Vec<Vec<f64>>,
    /// The name of the object each robot holds (from the grasp, inclusive, to the release,
    /// exclusive), or `null`.
    pub held: Vec<Option<String>>,
    /// Every movable object's world pose, in the order of `movable`.
    pub objects: Vec<PoseJson>,
}

/// A shape: `{"box": {"half_extents": [x, y, z]}}` and so on, centred on its origin.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum ShapeJson {
    /// A box.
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
        /// Half of the cylinder part's length (m; the caps add `radius` at each end).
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

/// A pose: the body's frame in its parent's (the world, or the gripper link for a grasp).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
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
    /// Back to a pose (the quaternion is normalised; see [`PoseJson::quaternion_norm`]).
    pub fn to_pose(&self) -> Pose {
        let [x, y, z] = self.xyz;
        let [qx, qy, qz, qw] = self.quat_xyzw;
        Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz)),
        )
    }

    /// The norm of the quaternion as written: a reader refuses one far from 1.
    pub fn quaternion_norm(&self) -> f64 {
        self.quat_xyzw.iter().map(|c| c * c).sum::<f64>().sqrt()
    }
}

/// The JSON Schema (draft 2020-12) of [`PlanJson`], pretty-printed: `refine schema` prints it
/// and docs/hcsp-plan-2.schema.json is a copy (a test keeps it current).
pub fn plan_schema() -> String {
    let schema = schemars::schema_for!(PlanJson);
    // A schema of plain derived types always encodes.
    let mut text = serde_json::to_string_pretty(&schema).unwrap_or_default();
    text.push('\n');
    text
}
