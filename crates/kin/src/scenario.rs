//! A problem together with its loaded robot models and collision world: what
//! every planning step starts from.

use crate::model::RobotModel;
use geom::{
    Body, Checker, Contact, ObjectFilter, ObjectLayout, RobotGeometry, RobotState, StaticScene,
};
use hcsp_core::{LoadError, LoadErrorKind, Pose, Problem, RobotId};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A checked problem with one robot model and one collision geometry per
/// robot, and the static scene. Loading it checks what `hcsp-core` cannot:
/// the robot model files, `home` and `start.arm` against the joint limits,
/// and that the initial state s0 is collision-free.
#[derive(Debug)]
pub struct Scenario {
    problem: Problem,
    file: PathBuf,
    models: Vec<Arc<RobotModel>>,
    geometries: Vec<RobotGeometry>,
    scene: StaticScene,
    layout: ObjectLayout,
}

impl Scenario {
    /// Loads a problem file and its robot models, and checks s0.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, LoadError> {
        let path = path.as_ref();
        Self::new(Problem::load(path)?, path)
    }

    /// Loads the robot models of an already loaded `problem` (read from
    /// `file`, which names it in errors) and checks s0.
    pub fn new(mut problem: Problem, file: &Path) -> Result<Self, LoadError> {
        let err = |item: String, kind: LoadErrorKind| LoadError::new(file, item, kind);
        // Robots sharing a model file share one parsed model.
        let mut models: Vec<Arc<RobotModel>> = Vec::with_capacity(problem.robots.len());
        for (i, robot) in problem.robots.iter().enumerate() {
            let item = format!("robot {:?} model", robot.name);
            let shared = problem.robots[..i]
                .iter()
                .position(|o| o.model == robot.model && o.tcp_link == robot.tcp_link)
                .map(|j| Arc::clone(&models[j]));
            let model = match shared {
                Some(m) => m,
                None => Arc::new(
                    RobotModel::from_urdf_file(&robot.model, &robot.tcp_link)
                        .map_err(|e| err(item, LoadErrorKind::RobotModel(e.to_string())))?,
                ),
            };
            for (field, arm) in [("home", &robot.home), ("start.arm", &robot.start.arm)] {
                if let Err((joint, value, lo, hi)) = model.arm_within_limits(arm) {
                    return Err(err(
                        format!("robot {:?}", robot.name),
                        LoadErrorKind::OutsideLimits(format!(
                            "{field}[{joint}] = {value} lies outside the limits [{lo}, {hi}] of joint {:?}",
                            model.joint_names()[3 + joint]
                        )),
                    ));
                }
            }
            models.push(model);
        }
        // The base may go where both the problem's base_limits and the URDF's
        // base_x / base_y joint limits allow: the problem narrows the
        // workspace, the URDF says how far the joints reach. Planner and
        // validator both read the problem's limits, so they are narrowed here.
        for (robot, model) in problem.robots.iter_mut().zip(&models) {
            let (lo, hi) = (model.lower(), model.upper());
            if robot.is_fixed() {
                // A fixed base's limits are its one point: it must lie within the joints' reach.
                let b = robot.start.base;
                if !(lo[0]..=hi[0]).contains(&b.x) || !(lo[1]..=hi[1]).contains(&b.y) {
                    return Err(err(
                        format!("robot {:?}", robot.name),
                        LoadErrorKind::OutsideLimits(format!(
                            "the fixed base's start.base ({}, {}) lies outside the model's base joint limits x [{}, {}], y [{}, {}]",
                            b.x, b.y, lo[0], hi[0], lo[1], hi[1]
                        )),
                    ));
                }
                continue;
            }
            let limits = &mut robot.base_limits;
            for (k, axis) in [(0, "x"), (1, "y")] {
                let range = if k == 0 { &mut limits.x } else { &mut limits.y };
                let (a, b) = (range[0].max(lo[k]), range[1].min(hi[k]));
                if a >= b {
                    return Err(err(
                        format!("robot {:?}", robot.name),
                        LoadErrorKind::InvalidLimits(format!(
                            "base_limits.{axis} = ({}, {}) does not overlap the limits [{}, {}] of the model's joint {:?}",
                            range[0],
                            range[1],
                            lo[k],
                            hi[k],
                            model.joint_names()[k]
                        )),
                    ));
                }
                *range = [a, b];
            }
            if !limits.contains(&robot.start.base) {
                return Err(err(
                    format!("robot {:?}", robot.name),
                    LoadErrorKind::OutsideLimits(format!(
                        "start.base ({}, {}) lies outside the model's base joint limits x {:?}, y {:?} (base_limits narrowed to them)",
                        robot.start.base.x, robot.start.base.y, limits.x, limits.y
                    )),
                ));
            }
        }
        let geometries = problem
            .robot_ids()
            .map(|r| {
                let m = &models[r.index()];
                RobotGeometry::new(
                    r,
                    m.collision_links().to_vec(),
                    m.allowed_collision_pairs(),
                    m.gripper_links(),
                )
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| {
                err(
                    "robot geometry".into(),
                    LoadErrorKind::RobotModel(e.to_string()),
                )
            })?;
        let fixed: Vec<_> = problem
            .fixed_ids()
            .map(|f| {
                (
                    f,
                    problem.fixed_object(f).shape,
                    problem.fixed_object(f).pose,
                )
            })
            .collect();
        let scene = StaticScene::new(&fixed).map_err(|e| {
            err(
                "fixed objects".into(),
                LoadErrorKind::Geometry(e.to_string()),
            )
        })?;
        let shapes: Vec<_> = problem
            .movable_ids()
            .map(|m| (m, problem.object(m).shape))
            .collect();
        let mut layout = ObjectLayout::new(&shapes).map_err(|e| {
            err(
                "movable objects".into(),
                LoadErrorKind::Geometry(e.to_string()),
            )
        })?;
        for m in problem.movable_ids() {
            layout.set_pose(m, &problem.object(m).initial_pose);
        }
        let scenario = Self {
            problem,
            file: file.to_path_buf(),
            models,
            geometries,
            scene,
            layout,
        };
        scenario.check_initial_state()?;
        Ok(scenario)
    }

    /// Sets the task plan of a problem that gives a goal (a task planner's, in the problem
    /// format's terms), checked as the loader checks a file's plan and against the goal;
    /// `file` names it in errors. The scenario is unchanged on error.
    pub fn set_plan_from_spec(
        &mut self,
        plan: &hcsp_core::format::spec::PlanSpec,
        file: &Path,
    ) -> Result<(), LoadError> {
        self.problem.set_plan_from_spec(plan, file)
    }

    /// The problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }
    /// The file it was loaded from.
    pub fn file(&self) -> &Path {
        &self.file
    }
    /// The robot model of a robot.
    pub fn model(&self, robot: RobotId) -> &RobotModel {
        &self.models[robot.index()]
    }
    /// The collision geometry of a robot.
    pub fn geometry(&self, robot: RobotId) -> &RobotGeometry {
        &self.geometries[robot.index()]
    }
    /// The fixed objects as a collision scene.
    pub fn scene(&self) -> &StaticScene {
        &self.scene
    }
    /// The movable objects at their initial poses (clone it to move them).
    pub fn initial_layout(&self) -> &ObjectLayout {
        &self.layout
    }

    /// Describes a body by the problem's names (and the model's link names).
    pub fn describe(&self, body: Body) -> String {
        let p = &self.problem;
        match body {
            Body::Fixed(f) => format!("fixed object {:?}", p.fixed_object(f).name),
            Body::Movable(m) => format!("movable object {:?}", p.object(m).name),
            Body::Link { robot, link } => {
                format!(
                    "robot {:?} link {:?}",
                    p.robot(robot).name,
                    self.model(robot).link_names()[link]
                )
            }
            Body::Held { robot, object } => format!(
                "{:?} held by robot {:?}",
                p.object(object).name,
                p.robot(robot).name
            ),
        }
    }

    fn check_initial_state(&self) -> Result<(), LoadError> {
        let p = &self.problem;
        let layout = &self.layout;
        let collision = |c: Contact| {
            LoadError::new(
                &self.file,
                "initial state",
                LoadErrorKind::InCollision(format!(
                    "{} collides with {}",
                    self.describe(c.a),
                    self.describe(c.b)
                )),
            )
        };
        // The lowest object that collides with the scene or with another
        // object is reported (the scene first), as a loop over the objects
        // asking each in turn would, but in O(n log n): that loop was O(n²).
        let with_scene = p
            .movable_ids()
            .find_map(|m| layout.object_vs_scene(m, &self.scene).map(|f| (m, f)));
        let with_object = layout.first_collision();
        match (with_scene, with_object) {
            (Some((m, f)), o) if o.is_none_or(|(a, _)| m <= a) => {
                return Err(collision(Contact {
                    a: Body::Movable(m),
                    b: Body::Fixed(f),
                }));
            }
            (_, Some((a, b))) => {
                return Err(collision(Contact {
                    a: Body::Movable(a),
                    b: Body::Movable(b),
                }));
            }
            _ => {}
        }
        let poses: Vec<Vec<Pose>> = p
            .robot_ids()
            .map(|r| {
                let model = self.model(r);
                let mut out = vec![Pose::identity(); model.link_count()];
                model.fk(&p.robot(r).start, &mut out);
                out
            })
            .collect();
        let states: Vec<RobotState<'_>> = p
            .robot_ids()
            .map(|r| RobotState {
                geometry: self.geometry(r),
                link_poses: &poses[r.index()],
                held: None,
            })
            .collect();
        let mut checker = Checker::new();
        for (i, a) in states.iter().enumerate() {
            if let Some(c) = checker.self_collision(a) {
                return Err(collision(c));
            }
            if let Some(c) = checker.robot_vs_world(a, &self.scene, layout, ObjectFilter::All) {
                return Err(collision(c));
            }
            for b in &states[i + 1..] {
                if let Some(c) = checker.robot_vs_robot(a, b) {
                    return Err(collision(c));
                }
            }
        }
        // The planners keep links a clearance from objects (geom's `Checker::planning`): a
        // start closer than that is free but unplannable, so it is refused here, saying so,
        // rather than by a motion planner that cannot leave it.
        let mut planning = Checker::planning();
        for a in &states {
            if let Some(c) = planning.robot_vs_world(a, &self.scene, layout, ObjectFilter::All) {
                return Err(LoadError::new(
                    &self.file,
                    "initial state",
                    LoadErrorKind::InCollision(format!(
                        "{} is within {} mm of {} (the planners keep robot links that far from \
                         fixed and movable objects: geom::PLANNING_CLEARANCE)",
                        self.describe(c.a),
                        planning.clearance() * 1e3,
                        self.describe(c.b)
                    )),
                ));
            }
        }
        Ok(())
    }
}
