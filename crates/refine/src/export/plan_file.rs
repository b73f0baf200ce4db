//! The plan itself as RON (`plan.ron`): `hcsp_core::Plan` through serde, so
//! that a saved plan can be validated or exported again later.

use super::ExportError;
use hcsp_core::{Plan, Pose, RobotConfig};
use std::path::Path;

/// The plan as pretty-printed RON.
pub fn plan_to_ron_string(plan: &Plan) -> Result<String, ExportError> {
    ron::ser::to_string_pretty(plan, ron::ser::PrettyConfig::default())
        .map_err(|e| ExportError::RonEncode(Box::new(e)))
}

/// A plan from RON text; `path` names the source in errors.
///
/// As strict as a problem file: unknown fields are refused (every plan type
/// denies them), a leading byte-order mark is ignored, a finite number outside
/// the supported range of problem files (coordinates within ±1000 m, joint
/// values within ±1e4 rad: `hcsp_core::input`) is refused, naming the item
/// (collision geometry is f32: such values give wrong answers, not errors), and an added ordering
/// of an action before itself is refused (it can never be satisfied, and the
/// validator's ordering check would compare a span with itself).
pub fn plan_from_ron_str(text: &str, path: &Path) -> Result<Plan, ExportError> {
    let plan: Plan = ron::from_str(hcsp_core::input::strip_bom(text)).map_err(|source| {
        ExportError::RonDecode {
            path: path.to_path_buf(),
            source: Box::new(source),
        }
    })?;
    check_range(&plan, path)?;
    if let Some((k, o)) = plan
        .added_orderings
        .iter()
        .enumerate()
        .find(|(_, o)| o.before == o.after)
    {
        return Err(ExportError::InvalidPlan {
            path: path.to_path_buf(),
            item: format!("added_orderings[{k}]"),
            detail: format!(
                "orders action {} before itself (before and after must differ)",
                o.before.index()
            ),
        });
    }
    Ok(plan)
}

/// The first finite value of the plan outside the supported range, as an error naming the
/// item. Non-finite values are left to the validator, which reports them as violations.
fn check_range(plan: &Plan, path: &Path) -> Result<(), ExportError> {
    use hcsp_core::input::{MAX_COORDINATE, MAX_JOINT_LIMIT};
    let out = |v: f64, max: f64| v.is_finite() && v.abs() > max;
    let config = |q: &RobotConfig| -> Option<String> {
        let a = q.to_array();
        let names = ["base x", "base y", "base yaw"];
        a.iter().enumerate().find_map(|(j, &v)| {
            let (max, unit) = if j < 2 {
                (MAX_COORDINATE, "m")
            } else {
                (MAX_JOINT_LIMIT, "rad")
            };
            out(v, max).then(|| {
                let name = names
                    .get(j)
                    .map_or(format!("arm joint {}", j - 3), |n| (*n).to_string());
                format!("{name} = {v} lies outside the supported range ±{max} {unit}")
            })
        })
    };
    let position = |p: &Pose| -> Option<String> {
        let t = p.translation.vector;
        [t.x, t.y, t.z]
            .iter()
            .find(|&&v| out(v, MAX_COORDINATE))
            .map(|v| {
                format!("translation {v} lies outside the supported range ±{MAX_COORDINATE} m")
            })
    };
    let err = |item: String, detail: String| ExportError::InvalidPlan {
        path: path.to_path_buf(),
        item,
        detail,
    };
    for (r, traj) in plan.trajectories.iter().enumerate() {
        for (k, w) in traj.waypoints.iter().enumerate() {
            if let Some(d) = config(&w.q) {
                return Err(err(format!("trajectories[{r}].waypoints[{k}].q"), d));
            }
        }
    }
    let a = &plan.assignment;
    for (id, q) in &a.configs {
        if let Some(d) = config(q) {
            return Err(err(format!("assignment.configs[{}]", id.index()), d));
        }
    }
    for (id, p) in &a.placements {
        if let Some(d) = position(p) {
            return Err(err(format!("assignment.placements[{}]", id.index()), d));
        }
    }
    for (id, g) in &a.grasps {
        if let Some(d) = position(&g.tcp_from_object) {
            return Err(err(
                format!("assignment.grasps[{}].tcp_from_object", id.index()),
                d,
            ));
        }
    }
    Ok(())
}

/// Writes the plan to `path` as RON, atomically ([`super::write_atomic`]).
pub fn write_plan_ron(plan: &Plan, path: impl AsRef<Path>) -> Result<(), ExportError> {
    let text = plan_to_ron_string(plan)?;
    super::write_atomic(path.as_ref(), text.as_bytes())
}

/// Reads a plan written by [`write_plan_ron`]: a regular file of at most
/// [`MAX_PLAN_BYTES`](hcsp_core::input::MAX_PLAN_BYTES).
pub fn read_plan_ron(path: impl AsRef<Path>) -> Result<Plan, ExportError> {
    let path = path.as_ref();
    let text =
        hcsp_core::input::read_text(path, hcsp_core::input::MAX_PLAN_BYTES).map_err(|source| {
            ExportError::Read {
                path: path.to_path_buf(),
                source,
            }
        })?;
    plan_from_ron_str(&text, path)
}
