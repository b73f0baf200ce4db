//! From a problem file to a checked [`Problem`].

use super::error::{LoadError, LoadErrorKind as K, Position};
use super::spec::{ActionSpec, GoalSpec, PlanSpec, PoseSpec, ProblemSpec};
use crate::geometry::{ArmConfig, BasePose, Pose, RobotConfig, Shape};
use crate::ids::{ActionId, FixedId, MovableId, RegionId, RobotId};
use crate::input::{
    MAX_ACTIONS, MAX_COORDINATE, MAX_FIXED, MAX_JOINT_LIMIT, MAX_MOVABLE, MAX_ORDERINGS,
    MAX_REGIONS, MAX_ROBOTS, MAX_SIZE, MIN_SIZE,
};
use crate::problem::{
    BaseKind, BaseLimits, FixedObject, Goal, MovableObject, Problem, Region, Robot,
    SURFACE_TOLERANCE,
};
use crate::task::{AbstractAction, ActionKind, Ordering, PlanDefect, TaskPlan};
use nalgebra::{Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// How far (rad) a region's normal may tilt from vertical: objects rest under gravity.
const MAX_REGION_TILT: f64 = 1.0_f64.to_radians();
/// How far from 1 a quaternion's norm may be.
const QUATERNION_NORM_TOLERANCE: f64 = 1e-6;

impl Problem {
    /// Loads and checks a problem file. Robot model paths are resolved
    /// against the file's folder; the models themselves are checked by
    /// `kin`, which loads them.
    ///
    /// A file named `*.json` is read as JSON ([`from_json_str`](Self::from_json_str)), any
    /// other as RON: the same structure, rules and errors either way.
    pub fn load(path: impl AsRef<Path>) -> Result<Problem, LoadError> {
        let path = path.as_ref();
        let spec = read_spec(path)?;
        Loader {
            file: path,
            spec: &spec,
        }
        .build()
    }

    /// Parses and checks a problem from JSON text (the RON file's structure written as JSON:
    /// see `docs/problem-format.md`); `file` names it in errors and is the base for relative
    /// robot model paths. A leading UTF-8 byte-order mark is ignored.
    pub fn from_json_str(src: &str, file: &Path) -> Result<Problem, LoadError> {
        let spec = parse_json(crate::input::strip_bom(src), file)?;
        Loader { file, spec: &spec }.build()
    }

    /// Parses and checks a problem from RON text; `file` names it in errors
    /// and is the base for relative robot model paths. A leading UTF-8
    /// byte-order mark is ignored.
    pub fn from_ron_str(src: &str, file: &Path) -> Result<Problem, LoadError> {
        let spec = parse(crate::input::strip_bom(src), file)?;
        Loader { file, spec: &spec }.build()
    }
}

/// The RON options of problem files: `Some(…)` may be left out around optional values.
fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Whether `path` names a JSON problem file (`*.json`, in any case).
pub fn is_json(path: &Path) -> bool {
    path.extension()
        .is_some_and(|x| x.eq_ignore_ascii_case("json"))
}

/// Reads a problem file (JSON or RON, by its name: [`is_json`]) into its written structure,
/// unchecked: what `refine convert` converts.
pub fn read_spec(path: &Path) -> Result<ProblemSpec, LoadError> {
    let src = crate::input::read_text(path, crate::input::MAX_PROBLEM_BYTES)
        .map_err(|e| LoadError::new(path, "file", K::Io(e.to_string())))?;
    let src = crate::input::strip_bom(&src);
    if is_json(path) {
        parse_json(src, path)
    } else {
        parse(src, path)
    }
}

/// Parses JSON text into the written structure.
pub(crate) fn parse_json(src: &str, file: &Path) -> Result<ProblemSpec, LoadError> {
    serde_json::from_str(src).map_err(|e| {
        // serde_json appends the position to its message; the error carries it apart.
        let message = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        let message = message
            .strip_suffix(&suffix)
            .unwrap_or(&message)
            .to_string();
        LoadError {
            file: file.to_path_buf(),
            position: (e.line() > 0).then_some(Position {
                line: e.line(),
                column: e.column(),
            }),
            item: "file".into(),
            kind: K::Syntax(message),
        }
    })
}

/// Parses the file into its written structure.
pub(crate) fn parse(src: &str, file: &Path) -> Result<ProblemSpec, LoadError> {
    ron_options().from_str(src).map_err(|e| LoadError {
        file: file.to_path_buf(),
        position: Some(Position {
            line: e.span.start.line,
            column: e.span.start.col,
        }),
        item: "file".into(),
        kind: K::Syntax(e.code.to_string()),
    })
}

impl ProblemSpec {
    /// Writes the structure back as pretty RON (the loader's inverse, up to comments).
    pub fn to_ron(&self) -> Result<String, ron::Error> {
        ron_options().to_string_pretty(self, ron::ser::PrettyConfig::default().struct_names(true))
    }

    /// Writes the structure as pretty JSON (what [`Problem::from_json_str`] reads).
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }
}

struct Loader<'a> {
    file: &'a Path,
    spec: &'a ProblemSpec,
}

/// Names of one kind of item, checked for duplicates.
struct Names<'a> {
    kind: &'static str,
    index: HashMap<&'a str, usize>,
}

impl<'a> Names<'a> {
    fn new(
        kind: &'static str,
        names: impl Iterator<Item = &'a str>,
        file: &Path,
    ) -> Result<Self, LoadError> {
        let mut index = HashMap::new();
        for (i, name) in names.enumerate() {
            if name.is_empty() {
                return Err(LoadError::new(
                    file,
                    format!("{kind} #{i}"),
                    K::NonPositiveSize {
                        field: "the name's length".into(),
                    },
                ));
            }
            if index.insert(name, i).is_some() {
                return Err(LoadError::new(
                    file,
                    format!("{kind} {name:?}"),
                    K::DuplicateName {
                        kind,
                        name: name.into(),
                    },
                ));
            }
        }
        Ok(Self { kind, index })
    }

    fn get(
        &self,
        name: &str,
        file: &Path,
        item: impl FnOnce() -> String,
    ) -> Result<usize, LoadError> {
        self.index.get(name).copied().ok_or_else(|| {
            LoadError::new(
                file,
                item(),
                K::UnknownName {
                    kind: self.kind,
                    name: name.into(),
                },
            )
        })
    }
}

impl Loader<'_> {
    fn err(&self, item: impl Into<String>, kind: K) -> LoadError {
        LoadError::new(self.file, item, kind)
    }

    fn finite(&self, item: &str, field: &str, values: &[f64]) -> Result<(), LoadError> {
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => Err(self.err(
                item,
                K::NotFinite {
                    field: format!("{field}[{i}]"),
                },
            )),
        }
    }

    fn shape(&self, item: &str, shape: &Shape) -> Result<(), LoadError> {
        shape.check_sizes().map_err(|f| {
            self.err(
                item,
                K::NonPositiveSize {
                    field: format!("shape.{f}"),
                },
            )
        })?;
        shape.check_range().map_err(|(f, value)| {
            self.err(
                item,
                K::OutOfRange {
                    field: format!("shape.{f}"),
                    value,
                    min: if f == "half_height" && matches!(shape, Shape::Capsule { .. }) {
                        0.0
                    } else {
                        MIN_SIZE
                    },
                    max: MAX_SIZE,
                },
            )
        })
    }

    /// Checks that `values` lie within ±`max` (after [`finite`](Self::finite)).
    fn in_range(&self, item: &str, field: &str, values: &[f64], max: f64) -> Result<(), LoadError> {
        match values.iter().position(|v| v.abs() > max) {
            None => Ok(()),
            Some(i) => Err(self.err(
                item,
                K::OutOfRange {
                    field: format!("{field}[{i}]"),
                    value: values[i],
                    min: -max,
                    max,
                },
            )),
        }
    }

    fn count(&self, what: &'static str, found: usize, max: usize) -> Result<(), LoadError> {
        if found > max {
            return Err(self.err("file", K::TooMany { what, found, max }));
        }
        Ok(())
    }

    fn pose(&self, item: &str, field: &str, p: &PoseSpec) -> Result<Pose, LoadError> {
        self.finite(item, &format!("{field}.xyz"), &p.xyz)?;
        self.in_range(item, &format!("{field}.xyz"), &p.xyz, MAX_COORDINATE)?;
        let rotation = match (&p.quat_xyzw, &p.rpy) {
            (Some(_), Some(_)) => return Err(self.err(item, K::TwoRotations)),
            (Some(q), None) => {
                self.finite(item, &format!("{field}.quat_xyzw"), q)?;
                let q = Quaternion::new(q[3], q[0], q[1], q[2]);
                let norm = q.norm();
                if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                    return Err(self.err(format!("{item} {field}"), K::NonUnitQuaternion { norm }));
                }
                UnitQuaternion::new_normalize(q)
            }
            (None, Some(r)) => {
                self.finite(item, &format!("{field}.rpy"), r)?;
                UnitQuaternion::from_euler_angles(r[0], r[1], r[2])
            }
            (None, None) => UnitQuaternion::identity(),
        };
        Ok(Pose::from_parts(
            Translation3::from(Vector3::from(p.xyz)),
            rotation,
        ))
    }

    fn build(&self) -> Result<Problem, LoadError> {
        let s = self.spec;
        let file = self.file;
        // Counts first: everything after is at least linear in them.
        self.count("robots", s.robots.len(), MAX_ROBOTS)?;
        self.count("fixed objects", s.fixed.len(), MAX_FIXED)?;
        self.count("regions", s.regions.len(), MAX_REGIONS)?;
        self.count("movable objects", s.movable.len(), MAX_MOVABLE)?;
        if let Some(goal) = &s.goal {
            self.count("goal objects", goal.objects.len(), MAX_MOVABLE)?;
            self.count("goal robots", goal.robots.len(), MAX_ROBOTS)?;
        }
        let robot_names = Names::new("robot", s.robots.iter().map(|r| r.name.as_str()), file)?;
        let fixed_names = Names::new(
            "fixed object",
            s.fixed.iter().map(|f| f.name.as_str()),
            file,
        )?;
        let region_names = Names::new("region", s.regions.iter().map(|w| w.name.as_str()), file)?;
        let movable_names = Names::new(
            "movable object",
            s.movable.iter().map(|m| m.name.as_str()),
            file,
        )?;

        let fixed = self.fixed_objects()?;
        let regions = self.regions(&fixed, &fixed_names)?;
        let movable = self.movable_objects(&regions, &region_names)?;
        let mut robots = self.robots()?;
        let goal = match &s.goal {
            Some(g) => Some(self.goal(
                g,
                [&robot_names, &region_names, &movable_names],
                &mut robots,
                movable.len(),
            )?),
            None => None,
        };
        let (plan, plan_given) = match &s.plan {
            Some(spec) => {
                let ctx = PlanContext {
                    file,
                    robot_names: s.robots.iter().map(|r| r.name.as_str()).collect(),
                    region_names: s.regions.iter().map(|w| w.name.as_str()).collect(),
                    robots: robot_names,
                    regions: region_names,
                    movables: movable_names,
                    objects: &movable,
                };
                ctx.count(spec)?;
                (ctx.plan(spec)?, true)
            }
            None if goal.is_some() => {
                let initial: Vec<RegionId> = movable.iter().map(|m| m.initial_region).collect();
                let empty = TaskPlan::new(
                    Vec::new(),
                    vec![Vec::new(); robots.len()],
                    Vec::new(),
                    &initial,
                )
                .map_err(|d| self.err("plan", K::BrokenChain(format!("{d:?}"))))?;
                (empty, false)
            }
            None => {
                return Err(self.err(
                    "file",
                    K::InvalidGoal(
                        "it gives neither a plan nor a goal: write `plan:` (the task plan) or `goal:` (where the objects must end)".into(),
                    ),
                ));
            }
        };
        let problem = Problem {
            name: s.name.clone(),
            robots,
            fixed,
            movable,
            regions,
            plan,
            goal,
            plan_given,
        };
        if plan_given {
            check_goal(&problem, file)?;
        }
        Ok(problem)
    }

    fn fixed_objects(&self) -> Result<Vec<FixedObject>, LoadError> {
        self.spec
            .fixed
            .iter()
            .map(|f| {
                let item = format!("fixed object {:?}", f.name);
                self.shape(&item, &f.shape)?;
                Ok(FixedObject {
                    name: f.name.clone(),
                    shape: f.shape,
                    pose: self.pose(&item, "pose", &f.pose)?,
                })
            })
            .collect()
    }

    fn regions(&self, fixed: &[FixedObject], names: &Names<'_>) -> Result<Vec<Region>, LoadError> {
        let file = self.file;
        self.spec
            .regions
            .iter()
            .map(|w| {
                let item = format!("region {:?}", w.name);
                let on = names.get(&w.on, file, || format!("{item} on"))?;
                self.finite(&item, "half_extents", &w.half_extents)?;
                self.in_range(&item, "half_extents", &w.half_extents, MAX_SIZE)?;
                for (v, axis) in w.half_extents.iter().zip(["x", "y"]) {
                    if *v <= 0.0 {
                        return Err(self.err(&item, K::NonPositiveSize { field: format!("half_extents.{axis}") }));
                    }
                }
                let support = &fixed[on];
                let region = Region {
                    name: w.name.clone(),
                    on: FixedId::new(on),
                    frame: support.pose * self.pose(&item, "frame", &w.frame)?,
                    half_extents: w.half_extents,
                };
                let up = region.frame.rotation * Vector3::z();
                if up.z < MAX_REGION_TILT.cos() {
                    return Err(self.err(
                        &item,
                        K::RegionNotOnFixed(format!(
                            "its frame's z axis must point up (objects rest on it under gravity), but it is {:.1}° from vertical",
                            up.z.clamp(-1.0, 1.0).acos().to_degrees()
                        )),
                    ));
                }
                let local = support.pose.inverse();
                for (label, p) in
                    ["centre", "corner 1", "corner 2", "corner 3", "corner 4"].iter().zip(std::iter::once(region.frame * Point3::origin()).chain(region.corners()))
                {
                    let d = support.shape.distance_to_surface(&(local * p));
                    if d > SURFACE_TOLERANCE {
                        return Err(self.err(
                            &item,
                            K::RegionNotOnFixed(format!(
                                "its {label} at ({:.3}, {:.3}, {:.3}) is {:.1} mm off the surface of {:?}; a region must lie on its fixed object",
                                p.x,
                                p.y,
                                p.z,
                                d * 1e3,
                                support.name
                            )),
                        ));
                    }
                }
                Ok(region)
            })
            .collect()
    }

    fn movable_objects(
        &self,
        regions: &[Region],
        names: &Names<'_>,
    ) -> Result<Vec<MovableObject>, LoadError> {
        let file = self.file;
        self.spec
            .movable
            .iter()
            .map(|m| {
                let item = format!("movable object {:?}", m.name);
                self.shape(&item, &m.shape)?;
                let pose = self.pose(&item, "pose", &m.pose)?;
                let w = names.get(&m.region, file, || format!("{item} region"))?;
                regions[w]
                    .contains(&m.shape, &pose, SURFACE_TOLERANCE)
                    .map_err(|v| {
                        self.err(
                            &item,
                            K::NotContained(format!(
                                "its initial pose is not contained in region {:?}: {v}",
                                m.region
                            )),
                        )
                    })?;
                Ok(MovableObject {
                    name: m.name.clone(),
                    shape: m.shape,
                    initial_pose: pose,
                    initial_region: RegionId::new(w),
                })
            })
            .collect()
    }

    fn robots(&self) -> Result<Vec<Robot>, LoadError> {
        let dir = self.file.parent().unwrap_or(Path::new(""));
        self.spec
            .robots
            .iter()
            .map(|r| {
                let item = format!("robot {:?}", r.name);
                self.finite(&item, "home", &r.home)?;
                self.in_range(&item, "home", &r.home, MAX_JOINT_LIMIT)?;
                self.finite(&item, "start.base", &r.start.base)?;
                self.in_range(&item, "start.base", &r.start.base, MAX_COORDINATE)?;
                if let Some(arm) = &r.start.arm {
                    self.finite(&item, "start.arm", arm)?;
                    self.in_range(&item, "start.arm", arm, MAX_JOINT_LIMIT)?;
                }
                let [x, y, yaw] = r.start.base;
                let limits = match (r.base, &r.base_limits) {
                    (BaseKind::Fixed, None) => BaseLimits { x: [x, x], y: [y, y] },
                    (BaseKind::Fixed, Some(_)) => {
                        return Err(self.err(
                            &item,
                            K::InvalidLimits(
                                "base: Fixed takes no base_limits (a fixed base stands at start.base): leave them out"
                                    .into(),
                            ),
                        ));
                    }
                    (BaseKind::Mobile, None) => {
                        return Err(self.err(
                            &item,
                            K::InvalidLimits(
                                "base_limits are missing: a mobile base needs them (write base: Fixed for a base that stands at start.base)"
                                    .into(),
                            ),
                        ));
                    }
                    (BaseKind::Mobile, Some(l)) => {
                        for (axis, lim) in [("x", l.x), ("y", l.y)] {
                            self.finite(&item, &format!("base_limits.{axis}"), &lim)?;
                            self.in_range(&item, &format!("base_limits.{axis}"), &lim, MAX_COORDINATE)?;
                            if lim[0] >= lim[1] {
                                let hint = if lim[0] == lim[1] {
                                    " (for a base that does not move, write base: Fixed and leave base_limits out)"
                                } else {
                                    ""
                                };
                                return Err(self.err(
                                    &item,
                                    K::InvalidLimits(format!("base_limits.{axis} = ({}, {}) is empty: the lower limit must be below the upper{hint}", lim[0], lim[1])),
                                ));
                            }
                        }
                        BaseLimits { x: l.x, y: l.y }
                    }
                };
                let base = BasePose::new(x, y, yaw);
                if !limits.contains(&base) {
                    return Err(self.err(
                        &item,
                        K::OutsideLimits(format!(
                            "start.base ({x}, {y}) lies outside base_limits x {:?}, y {:?}",
                            limits.x, limits.y
                        )),
                    ));
                }
                if r.tcp_link.is_empty() {
                    return Err(self.err(&item, K::UnknownName { kind: "link", name: String::new() }));
                }
                if let Some(g) = &r.gripper {
                    self.finite(&item, "gripper", &[g.max_opening, g.depth])?;
                    // A hand wider than 0.5 m or deeper than 0.2 m is a unit slip, not a gripper.
                    for (field, value, max) in [("gripper.max_opening", g.max_opening, 0.5), ("gripper.depth", g.depth, 0.2)] {
                        if value <= 0.0 {
                            return Err(self.err(&item, K::NonPositiveSize { field: field.into() }));
                        }
                        if value > max {
                            return Err(self.err(&item, K::OutOfRange { field: field.into(), value, min: 0.0, max }));
                        }
                    }
                }
                let home = ArmConfig(r.home);
                Ok(Robot {
                    name: r.name.clone(),
                    model: resolve(dir, &r.model),
                    tcp_link: r.tcp_link.clone(),
                    home,
                    start: RobotConfig { base, arm: r.start.arm.map_or(home, ArmConfig) },
                    base_limits: limits,
                    base: r.base,
                    return_to_start: r.return_to_start,
                    end_base: None,
                    gripper: r.gripper,
                })
            })
            .collect()
    }

    fn goal(
        &self,
        goal: &GoalSpec,
        names: [&Names<'_>; 3],
        robots: &mut [Robot],
        movable: usize,
    ) -> Result<Goal, LoadError> {
        let file = self.file;
        let [robot_names, region_names, movable_names] = names;
        let mut objects: Vec<Option<Vec<RegionId>>> = vec![None; movable];
        for (k, g) in goal.objects.iter().enumerate() {
            let item = format!("goal object {k}");
            let m = movable_names.get(&g.object, file, || format!("{item} object"))?;
            if objects[m].is_some() {
                return Err(self.err(
                    &item,
                    K::DuplicateName {
                        kind: "goal for object",
                        name: g.object.clone(),
                    },
                ));
            }
            if g.regions.is_empty() {
                return Err(self.err(
                    format!("goal for {:?}", g.object),
                    K::InvalidGoal(
                        "regions is empty: name at least one region the object may end in".into(),
                    ),
                ));
            }
            let mut allowed = Vec::with_capacity(g.regions.len());
            for (j, w) in g.regions.iter().enumerate() {
                let w = RegionId::new(
                    region_names.get(w, file, || format!("goal for {:?} region {j}", g.object))?,
                );
                if !allowed.contains(&w) {
                    allowed.push(w);
                }
            }
            objects[m] = Some(allowed);
        }
        let mut seen = vec![false; robots.len()];
        for (k, g) in goal.robots.iter().enumerate() {
            let item = format!("goal robot {k}");
            let r = robot_names.get(&g.robot, file, || format!("{item} robot"))?;
            if std::mem::replace(&mut seen[r], true) {
                return Err(self.err(
                    &item,
                    K::DuplicateName {
                        kind: "goal for robot",
                        name: g.robot.clone(),
                    },
                ));
            }
            let item = format!("goal for robot {:?}", g.robot);
            self.finite(&item, "base", &g.base)?;
            self.in_range(&item, "base", &g.base, MAX_COORDINATE)?;
            let robot = &mut robots[r];
            let [x, y, yaw] = g.base;
            let base = BasePose::new(x, y, yaw);
            if robot.return_to_start {
                return Err(self.err(
                    &item,
                    K::InvalidGoal("the robot has return_to_start: give it either that or an end pose, not both".into()),
                ));
            }
            if robot.is_fixed() {
                return Err(self.err(
                    &item,
                    K::InvalidGoal(
                        "the robot's base is fixed: it cannot end anywhere but at start.base"
                            .into(),
                    ),
                ));
            }
            if !robot.base_limits.contains(&base) {
                let l = robot.base_limits;
                return Err(self.err(
                    &item,
                    K::OutsideLimits(format!(
                        "base ({x}, {y}) lies outside base_limits x {:?}, y {:?}",
                        l.x, l.y
                    )),
                ));
            }
            robot.end_base = Some(base);
        }
        Ok(Goal { objects })
    }
}

/// What building a task plan from its written form needs: the problem's names and objects.
struct PlanContext<'a> {
    file: &'a Path,
    robot_names: Vec<&'a str>,
    region_names: Vec<&'a str>,
    robots: Names<'a>,
    regions: Names<'a>,
    movables: Names<'a>,
    objects: &'a [MovableObject],
}

impl PlanContext<'_> {
    fn err(&self, item: impl Into<String>, kind: K) -> LoadError {
        LoadError::new(self.file, item, kind)
    }

    fn count(&self, spec: &PlanSpec) -> Result<(), LoadError> {
        let actions = spec.sequences.iter().map(|q| q.actions.len()).sum();
        for (what, found, max) in [
            ("actions", actions, MAX_ACTIONS),
            ("orderings", spec.orderings.len(), MAX_ORDERINGS),
        ] {
            if found > max {
                return Err(self.err("file", K::TooMany { what, found, max }));
            }
        }
        Ok(())
    }

    fn plan(&self, spec: &PlanSpec) -> Result<TaskPlan, LoadError> {
        let file = self.file;
        let mut sequences: Vec<Option<Vec<ActionId>>> = vec![None; self.robot_names.len()];
        let mut actions: Vec<AbstractAction> = Vec::new();
        for (k, seq) in spec.sequences.iter().enumerate() {
            let r = self
                .robots
                .get(&seq.robot, file, || format!("plan sequence {k} robot"))?;
            if sequences[r].is_some() {
                return Err(self.err(
                    format!("plan sequence {k}"),
                    K::DuplicateName {
                        kind: "plan sequence for robot",
                        name: seq.robot.clone(),
                    },
                ));
            }
            let mut ids = Vec::with_capacity(seq.actions.len());
            let mut previous: Option<AbstractAction> = None;
            for (index, a) in seq.actions.iter().enumerate() {
                let item = format!("robot {:?} action {index}", seq.robot);
                let (kind, object, from, to) = match a {
                    ActionSpec::Transit { object, from, to } => {
                        (ActionKind::Transit, object, from, to)
                    }
                    ActionSpec::Transfer { object, from, to } => {
                        (ActionKind::Transfer, object, from, to)
                    }
                };
                let object = MovableId::new(
                    self.movables
                        .get(object, file, || format!("{item} object"))?,
                );
                let to = RegionId::new(self.regions.get(to, file, || format!("{item} to"))?);
                let from = match from {
                    Some(f) => Some(RegionId::new(
                        self.regions.get(f, file, || format!("{item} from"))?,
                    )),
                    None => None,
                };
                let name = |w: RegionId| self.region_names[w.index()];
                let oname = |m: MovableId| &self.objects[m.index()].name;
                let action = match (kind, previous) {
                    (ActionKind::Transit, None) => {
                        if let Some(f) = from {
                            return Err(self.err(&item, K::BrokenChain(format!(
                                "a robot's first action starts from its start configuration, not from a region: leave out `from: {:?}`",
                                name(f)
                            ))));
                        }
                        AbstractAction {
                            robot: RobotId::new(r),
                            index,
                            kind,
                            object,
                            from: None,
                            to,
                        }
                    }
                    (ActionKind::Transit, Some(p)) if p.kind == ActionKind::Transfer => {
                        if let Some(f) = from.filter(|&f| f != p.to) {
                            return Err(self.err(&item, K::BrokenChain(format!(
                                "it starts from {:?}, but the robot's previous action ends in {:?}",
                                name(f),
                                name(p.to)
                            ))));
                        }
                        AbstractAction {
                            robot: RobotId::new(r),
                            index,
                            kind,
                            object,
                            from: Some(p.to),
                            to,
                        }
                    }
                    (ActionKind::Transfer, Some(p)) if p.kind == ActionKind::Transit => {
                        if p.object != object {
                            return Err(self.err(
                                &item,
                                K::BrokenChain(format!(
                                    "it carries {:?}, but the transit before it grasped {:?}",
                                    oname(object),
                                    oname(p.object)
                                )),
                            ));
                        }
                        if let Some(f) = from.filter(|&f| f != p.to) {
                            return Err(self.err(&item, K::BrokenChain(format!(
                                "it takes {:?} from {:?}, but the transit before it grasped it in {:?}",
                                oname(object),
                                name(f),
                                name(p.to)
                            ))));
                        }
                        AbstractAction {
                            robot: RobotId::new(r),
                            index,
                            kind,
                            object,
                            from: Some(p.to),
                            to,
                        }
                    }
                    (ActionKind::Transfer, _) => {
                        return Err(self.err(&item, K::BrokenChain(format!(
                            "a transfer must follow a transit that grasped {:?} (the robot's hand is empty here)",
                            oname(object)
                        ))));
                    }
                    (ActionKind::Transit, Some(_)) => {
                        return Err(self.err(&item, K::BrokenChain(
                            "a transit must follow a transfer: the robot still holds the object of its previous transit".into(),
                        )));
                    }
                };
                ids.push(ActionId::new(actions.len()));
                actions.push(action);
                previous = Some(action);
            }
            if let Some(p) = previous.filter(|p| p.kind == ActionKind::Transit) {
                return Err(self.err(
                    format!("robot {:?} action {}", seq.robot, p.index),
                    K::BrokenChain(format!(
                        "the sequence ends holding {:?}: every transit needs its transfer",
                        self.objects[p.object.index()].name
                    )),
                ));
            }
            sequences[r] = Some(ids);
        }
        let sequences: Vec<Vec<ActionId>> = sequences
            .into_iter()
            .map(Option::unwrap_or_default)
            .collect();

        let mut orderings = Vec::with_capacity(spec.orderings.len());
        for (k, o) in spec.orderings.iter().enumerate() {
            let item = format!("plan ordering {k}");
            let resolve_end = |(robot, index): &(String, usize),
                               end: &str|
             -> Result<ActionId, LoadError> {
                let r = self.robots.get(robot, file, || format!("{item} {end}"))?;
                sequences[r].get(*index).copied().ok_or_else(|| {
                    self.err(&item, K::NoSuchAction(format!(
                        "{end} names action {index} of robot {robot:?}, which has {} actions (indices start at 0)",
                        sequences[r].len()
                    )))
                })
            };
            let before = resolve_end(&o.before, "before")?;
            let after = resolve_end(&o.after, "after")?;
            orderings.push(Ordering { before, after });
        }

        let initial: Vec<RegionId> = self.objects.iter().map(|m| m.initial_region).collect();
        let describe = |a: ActionId| {
            let x = &actions[a.index()];
            format!(
                "robot {:?} action {}",
                self.robot_names[x.robot.index()],
                x.index
            )
        };
        TaskPlan::new(actions.clone(), sequences, orderings, &initial).map_err(|d| match d {
            PlanDefect::Cycle(c) => self.err("plan", K::Cycle(c.into_iter().map(describe).collect())),
            PlanDefect::UnorderedMoves(m, first, second) => self.err(
                format!("movable object {:?}", self.objects[m.index()].name),
                K::UnorderedMoves(format!(
                    "neither the robots' sequences nor the orderings say whether {} (a transfer of it) ends before {} (a transit to it) begins, or the other way round: add an ordering from the transfer of the earlier move to the transit of the later",
                    describe(first),
                    describe(second)
                )),
            ),
            PlanDefect::WrongPickRegion { transit, actual } => {
                let a = &actions[transit.index()];
                self.err(
                    describe(transit),
                    K::BrokenChain(format!(
                        "it picks {:?} in {:?}, but at that point of the plan {:?} is in {:?}",
                        self.objects[a.object.index()].name,
                        self.region_names[a.to.index()],
                        self.objects[a.object.index()].name,
                        self.region_names[actual.index()]
                    )),
                )
            }
        })
    }
}

/// The goal's first unmet object in words, if the plan leaves one outside its goal regions.
fn check_goal(problem: &Problem, file: &Path) -> Result<(), LoadError> {
    let Some(goal) = &problem.goal else {
        return Ok(());
    };
    let finals = problem.final_regions();
    if let Some((m, w)) = goal.first_unmet(&finals) {
        let allowed: Vec<&str> = goal
            .regions_of(m)
            .unwrap_or_default()
            .iter()
            .map(|&g| problem.region(g).name.as_str())
            .collect();
        return Err(LoadError::new(
            file,
            format!("goal for {:?}", problem.object(m).name),
            K::GoalUnmet(format!(
                "the plan leaves it in {:?}, but the goal wants it in {}",
                problem.region(w).name,
                allowed
                    .iter()
                    .map(|n| format!("{n:?}"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            )),
        ));
    }
    Ok(())
}

impl Problem {
    /// A task plan for this problem from its written form (names as strings), checked by the
    /// rules and with the errors of a problem file's `plan:` (`file` names it in errors):
    /// what [`set_plan_from_spec`](Self::set_plan_from_spec) builds before it checks the goal.
    pub fn plan_from_spec(&self, spec: &PlanSpec, file: &Path) -> Result<TaskPlan, LoadError> {
        let ctx = PlanContext {
            file,
            robot_names: self.robots.iter().map(|r| r.name.as_str()).collect(),
            region_names: self.regions.iter().map(|w| w.name.as_str()).collect(),
            robots: Names::new("robot", self.robots.iter().map(|r| r.name.as_str()), file)?,
            regions: Names::new("region", self.regions.iter().map(|w| w.name.as_str()), file)?,
            movables: Names::new(
                "movable object",
                self.movable.iter().map(|m| m.name.as_str()),
                file,
            )?,
            objects: &self.movable,
        };
        ctx.count(spec)?;
        ctx.plan(spec)
    }

    /// Sets the task plan from its written form: how a task planner hands its plan over. It is
    /// checked by [`plan_from_spec`](Self::plan_from_spec) and against the goal, and refused
    /// (the problem unchanged) if it breaks a rule or does not meet the goal.
    pub fn set_plan_from_spec(&mut self, spec: &PlanSpec, file: &Path) -> Result<(), LoadError> {
        let plan = self.plan_from_spec(spec, file)?;
        let previous = (std::mem::replace(&mut self.plan, plan), self.plan_given);
        self.plan_given = true;
        if let Err(e) = check_goal(self, file) {
            (self.plan, self.plan_given) = previous;
            return Err(e);
        }
        Ok(())
    }
}

fn resolve(dir: &Path, model: &str) -> PathBuf {
    let p = Path::new(model);
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        dir.join(p)
    }
}
