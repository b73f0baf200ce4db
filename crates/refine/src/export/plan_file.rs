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
/// values within ±1e4 rad: `hcsp_core::input`) or a rotation that is not a unit quaternion
/// is refused, naming the item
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

/// Whether `v` is a finite value beyond `max` in magnitude. Non-finite values are left to the
/// validator, which reports them as violations.
fn out(v: f64, max: f64) -> bool {
    v.is_finite() && v.abs() > max
}

/// Why a configuration (q in the model's order: base x, y, yaw, then the arm joints) lies
/// outside the supported range, or `None` if it does not.
pub(super) fn config_out_of_range(q: &[f64; hcsp_core::ROBOT_DOF]) -> Option<String> {
    use hcsp_core::input::{MAX_COORDINATE, MAX_JOINT_LIMIT};
    let names = ["base x", "base y", "base yaw"];
    q.iter().enumerate().find_map(|(j, &v)| {
        let (max, unit) = if j < 2 {
            (MAX_COORDINATE, "m")
        } else {
            (MAX_JOINT_LIMIT, "rad")
        };
        out(v, max).then(|| {
            // `names` covers the base; the rest are arm joints from 0.
            let name = names.get(j).map_or_else(
                || format!("arm joint {}", j - names.len()),
                |n| (*n).to_string(),
            );
            format!("{name} = {v:e} lies outside the supported range ±{max} {unit}")
        })
    })
}

/// How far a pose's quaternion norm may be from 1: a plan file's rotations are read as
/// written, and one far from unit length would scale the shapes it moves (parry's
/// penetration query fails on such, the fuzzer found).
pub(super) const QUATERNION_NORM_TOLERANCE: f64 = 1e-3;

/// Why a pose lies outside the supported range (its translation) or is not rigid (its
/// rotation's quaternion is not of unit length), or `None` if neither. A non-finite rotation
/// is left to the validator, like any non-finite value.
pub(super) fn pose_out_of_range(p: &Pose) -> Option<String> {
    use hcsp_core::input::MAX_COORDINATE;
    let t = p.translation.vector;
    let norm = p.rotation.quaternion().norm();
    [t.x, t.y, t.z]
        .iter()
        .find(|&&v| out(v, MAX_COORDINATE))
        .map(|v| format!("translation {v:e} lies outside the supported range ±{MAX_COORDINATE} m"))
        .or_else(|| {
            (norm.is_finite() && (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE)
                .then(|| format!("rotation is not a unit quaternion (norm {norm:.4})"))
        })
}

/// The first finite value of the plan outside the supported range, as an error naming the
/// item.
fn check_range(plan: &Plan, path: &Path) -> Result<(), ExportError> {
    let config = |q: &RobotConfig| config_out_of_range(&q.to_array());
    let position = pose_out_of_range;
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
