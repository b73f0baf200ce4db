//! The plan itself as RON (`plan.ron`): `hcsp_core::Plan` through serde, so
//! that a saved plan can be validated or exported again later.

use super::ExportError;
use hcsp_core::Plan;
use std::path::Path;

/// The plan as pretty-printed RON.
pub fn plan_to_ron_string(plan: &Plan) -> Result<String, ExportError> {
    ron::ser::to_string_pretty(plan, ron::ser::PrettyConfig::default())
        .map_err(|e| ExportError::RonEncode(Box::new(e)))
}

/// A plan from RON text; `path` names the source in errors.
///
/// As strict as a problem file: unknown fields are refused (every plan type
/// denies them), a leading byte-order mark is ignored, and an added ordering
/// of an action before itself is refused (it can never be satisfied, and the
/// validator's ordering check would compare a span with itself).
pub fn plan_from_ron_str(text: &str, path: &Path) -> Result<Plan, ExportError> {
    let plan: Plan = ron::from_str(hcsp_core::input::strip_bom(text)).map_err(|source| {
        ExportError::RonDecode {
            path: path.to_path_buf(),
            source: Box::new(source),
        }
    })?;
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
