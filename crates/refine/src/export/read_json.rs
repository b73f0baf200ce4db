//! Reading an `hcsp-plan/2` document back into a [`Plan`], so that `refine validate` checks
//! anyone's plan, not only ours, by the same rules.
//!
//! The document names things (robots, joints, objects, regions); the plan uses ids. Reading
//! maps names to the problem's ids and refuses, naming the item, anything that does not fit
//! the problem: another problem's plan, an unknown or missing robot, joints that are not the
//! model's, actions that are not the task plan's, a transit without a grasp or a transfer
//! without a placement, an ordering of an action that does not exist. What the plan *does*
//! (collisions, holds, timing) is the validator's business, not the reader's: a readable plan
//! that breaks the rules is read and then reported violation by violation.

use super::ExportError;
use super::plan_doc::{ActionKindJson, FORMAT, PlanJson, PoseJson};
use super::plan_file::{QUATERNION_NORM_TOLERANCE, config_out_of_range, pose_out_of_range};
use hcsp_core::{
    ActionId, ActionKind, ActionSpan, Assignment, Grasp, Ordering, Plan, Pose, ROBOT_DOF,
    RobotConfig, RobotId, Trajectory, Waypoint,
};
use kin::Scenario;
use std::path::Path;

/// The `hcsp-plan/1` format's value, recognised to say why it cannot be validated.
const FORMAT_V1: &str = "hcsp-plan/1";

/// A plan from `hcsp-plan/2` JSON text for `problem`; `path` names the source in errors.
///
/// A leading byte-order mark is ignored, unknown fields are refused, and a syntax or type
/// error names the line and column. See the module docs for what else is refused.
pub fn plan_from_json_str(
    text: &str,
    path: &Path,
    scenario: &Scenario,
) -> Result<Plan, ExportError> {
    let doc: PlanJson = serde_json::from_str(hcsp_core::input::strip_bom(text)).map_err(|e| {
        // serde_json appends the position to its message; the error carries it apart.
        let message = e.to_string();
        let suffix = format!(" at line {} column {}", e.line(), e.column());
        ExportError::JsonDecode {
            path: path.to_path_buf(),
            line: e.line(),
            column: e.column(),
            message: message
                .strip_suffix(&suffix)
                .unwrap_or(&message)
                .to_string(),
        }
    })?;
    Reader {
        path,
        scenario,
        problem: scenario.problem(),
        doc: &doc,
    }
    .plan()
}

/// Where a problem robot is in the document.
struct DocRobot {
    /// Its index in the document's `robots`.
    index: usize,
    /// For each of the model's joints, in q's order, its index in the document's `joints`.
    joints: [usize; ROBOT_DOF],
}

/// Maps one document onto one problem.
struct Reader<'a> {
    path: &'a Path,
    scenario: &'a Scenario,
    problem: &'a hcsp_core::Problem,
    doc: &'a PlanJson,
}

impl Reader<'_> {
    fn err(&self, item: impl Into<String>, detail: impl Into<String>) -> ExportError {
        ExportError::InvalidPlan {
            path: self.path.to_path_buf(),
            item: item.into(),
            detail: detail.into(),
        }
    }

    fn plan(&self) -> Result<Plan, ExportError> {
        let (doc, p) = (self.doc, self.problem);
        if doc.format != FORMAT {
            let why = if doc.format == FORMAT_V1 {
                format!(
                    "{FORMAT_V1} has no grasps or placements to validate; \
                     write the plan again with `refine solve --json` ({FORMAT})"
                )
            } else {
                format!("{:?} is not {FORMAT:?}", crate::printable(&doc.format))
            };
            return Err(self.err("format", why));
        }
        if doc.problem != p.name {
            return Err(ExportError::OtherProblem {
                path: self.path.to_path_buf(),
                plan: doc.problem.clone(),
                problem: p.name.clone(),
            });
        }
        let robots = self.robots()?;
        let trajectories = self.trajectories(&robots)?;
        let (assignment, schedule) = self.actions(&robots, &trajectories)?;
        let mut added_orderings = Vec::with_capacity(doc.added_orderings.len());
        let n = doc.actions.len();
        for (k, o) in doc.added_orderings.iter().enumerate() {
            let item = format!("added_orderings[{k}]");
            if o.before >= n || o.after >= n {
                return Err(self.err(
                    item,
                    format!(
                        "orders actions {} and {}, but there are {n} (indices into `actions`)",
                        o.before, o.after
                    ),
                ));
            }
            if o.before == o.after {
                return Err(self.err(item, format!("orders action {} before itself", o.before)));
            }
            added_orderings.push(Ordering {
                before: ActionId::new(o.before),
                after: ActionId::new(o.after),
            });
        }
        Ok(Plan {
            problem: doc.problem.clone(),
            seed: doc.seed,
            assignment,
            added_orderings,
            trajectories,
            schedule,
            stats: Default::default(),
        })
    }

    /// For each problem robot, where it is in the document's `robots` and how its joints
    /// map onto the model's (found by name: another planner may order both its own way).
    fn robots(&self) -> Result<Vec<DocRobot>, ExportError> {
        let (doc, p) = (self.doc, self.problem);
        let mut found: Vec<Option<usize>> = vec![None; p.robots.len()];
        for (i, r) in doc.robots.iter().enumerate() {
            let item = format!("robots[{i}].name");
            let Some(id) = p.robot_by_name(&r.name) else {
                return Err(self.err(
                    item,
                    format!(
                        "no robot {:?} in problem {:?}",
                        crate::printable(&r.name),
                        crate::printable(&p.name)
                    ),
                ));
            };
            if let Some(j) = found[id.index()].replace(i) {
                return Err(self.err(
                    item,
                    format!("robot {:?} is also robots[{j}]", crate::printable(&r.name)),
                ));
            }
        }
        p.robot_ids()
            .map(|id| {
                let index = found[id.index()].ok_or_else(|| {
                    self.err(
                        "robots",
                        format!("robot {:?} of the problem is missing", p.robot(id).name),
                    )
                })?;
                let joints = self.joint_order(index, id)?;
                Ok(DocRobot { index, joints })
            })
            .collect()
    }

    /// Each problem robot's trajectory, in the model's joint order.
    fn trajectories(&self, robots: &[DocRobot]) -> Result<Vec<Trajectory>, ExportError> {
        let p = self.problem;
        let mut trajectories = Vec::with_capacity(p.robots.len());
        for (id, r) in p.robot_ids().zip(robots) {
            let knots = &self.doc.robots[r.index].trajectory;
            let mut waypoints = Vec::with_capacity(knots.len());
            for (k, knot) in knots.iter().enumerate() {
                let item = format!("robots[{}].trajectory[{k}].q", r.index);
                let q = self.config(&item, &knot.q, &r.joints)?;
                waypoints.push(Waypoint { t: knot.t, q });
            }
            trajectories.push(Trajectory {
                robot: id,
                waypoints,
            });
        }
        Ok(trajectories)
    }

    /// For each joint of the model, in q's order, its index in the document's `joints`.
    fn joint_order(&self, i: usize, id: RobotId) -> Result<[usize; ROBOT_DOF], ExportError> {
        let r = &self.doc.robots[i];
        let model = self.scenario.model(id).joint_names();
        let item = format!("robots[{i}].joints");
        if r.joints.len() != model.len() {
            return Err(self.err(
                item,
                format!(
                    "{} joints, but {} has {} moving joints: {}",
                    r.joints.len(),
                    crate::printable(&r.name),
                    model.len(),
                    model.join(", ")
                ),
            ));
        }
        let mut order = [0; ROBOT_DOF];
        for (slot, name) in order.iter_mut().zip(model) {
            *slot = r.joints.iter().position(|j| j == name).ok_or_else(|| {
                self.err(
                    item.clone(),
                    format!(
                        "the model's joint {name:?} is missing (the model's joints: {})",
                        model.join(", ")
                    ),
                )
            })?;
        }
        Ok(order)
    }

    /// A configuration written in the document's joint order, in the model's, range-checked.
    fn config(
        &self,
        item: &str,
        q: &[f64],
        order: &[usize; ROBOT_DOF],
    ) -> Result<RobotConfig, ExportError> {
        if q.len() != ROBOT_DOF {
            return Err(self.err(
                item,
                format!("{} values, expected one per joint ({ROBOT_DOF})", q.len()),
            ));
        }
        let mut a = [0.0; ROBOT_DOF];
        for (v, &j) in a.iter_mut().zip(order) {
            *v = q[j];
        }
        if let Some(why) = config_out_of_range(&a) {
            return Err(self.err(item, why));
        }
        Ok(RobotConfig::from_array(&a))
    }

    /// A pose as written: a unit quaternion and a position in the supported range.
    fn pose(&self, item: &str, pose: &PoseJson) -> Result<Pose, ExportError> {
        let norm = pose.quaternion_norm();
        if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
            return Err(self.err(
                format!("{item}.quat_xyzw"),
                format!("not a unit quaternion (norm {norm:.4})"),
            ));
        }
        let pose = pose.to_pose();
        if let Some(why) = pose_out_of_range(&pose) {
            return Err(self.err(item, why));
        }
        Ok(pose)
    }

    /// The actions' spans and their variables' values, checked against the task plan.
    fn actions(
        &self,
        robots: &[DocRobot],
        trajectories: &[Trajectory],
    ) -> Result<(Assignment, Vec<ActionSpan>), ExportError> {
        let (doc, p) = (self.doc, self.problem);
        let n = p.plan.actions().len();
        if doc.actions.len() != n {
            return Err(self.err(
                "actions",
                format!(
                    "{} actions, but the task plan of {:?} has {n}",
                    doc.actions.len(),
                    p.name
                ),
            ));
        }
        let mut assignment = Assignment::default();
        let mut schedule = Vec::with_capacity(n);
        for (id, a) in p.plan.action_ids().zip(&doc.actions) {
            let k = id.index();
            let item = format!("actions[{k}]");
            let want = p.plan.action(id);
            let kind = match want.kind {
                ActionKind::Transit => ActionKindJson::Transit,
                ActionKind::Transfer => ActionKindJson::Transfer,
            };
            let region = |w: Option<hcsp_core::RegionId>| w.map(|w| p.region(w).name.clone());
            let fits = a.robot == p.robot(want.robot).name
                && a.kind == kind
                && a.object == p.object(want.object).name
                && a.to == p.region(want.to).name
                && a.from == region(want.from);
            if !fits {
                return Err(self.err(
                    item,
                    format!(
                        "says {} {} {} from {} to {}, but the task plan's action {k} is {}",
                        crate::printable(&a.robot),
                        match a.kind {
                            ActionKindJson::Transit => "transit",
                            ActionKindJson::Transfer => "transfer",
                        },
                        crate::printable(&a.object),
                        a.from.as_deref().map_or("(start)".into(), crate::printable),
                        crate::printable(&a.to),
                        p.describe_action(id)
                    ),
                ));
            }
            schedule.push(ActionSpan {
                action: id,
                start: a.start,
                end: a.end,
            });
            let robot = want.robot.index();
            let q = match &a.config {
                Some(q) => {
                    Some(self.config(&format!("{item}.config"), q, &robots[robot].joints)?)
                }
                // The trajectory's own configuration at the action's end.
                None => trajectories[robot].at(a.end),
            };
            if let Some(q) = q {
                assignment.configs.insert(id, q);
            }
            match (want.kind, &a.grasp, &a.placement) {
                (ActionKind::Transit, Some(g), None) => {
                    let tcp_from_object = self.pose(&format!("{item}.grasp"), g)?;
                    assignment.grasps.insert(
                        id,
                        Grasp {
                            object: want.object,
                            tcp_from_object,
                        },
                    );
                }
                (ActionKind::Transfer, None, Some(pose)) => {
                    let pose = self.pose(&format!("{item}.placement"), pose)?;
                    assignment.placements.insert(id, pose);
                }
                (ActionKind::Transit, None, _) => {
                    return Err(self.err(item, "a transit needs its `grasp`"));
                }
                (ActionKind::Transfer, _, None) => {
                    return Err(self.err(item, "a transfer needs its `placement`"));
                }
                (ActionKind::Transit, Some(_), Some(_)) => {
                    return Err(self.err(
                        format!("{item}.placement"),
                        "a transit places nothing (the placement belongs to its transfer)",
                    ));
                }
                (ActionKind::Transfer, Some(_), Some(_)) => {
                    return Err(self.err(
                        format!("{item}.grasp"),
                        "a transfer carries the grasp of the transit before it; give it there",
                    ));
                }
            }
        }
        Ok((assignment, schedule))
    }
}
