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
pub fn plan_from_ron_str(text: &str, path: &Path) -> Result<Plan, ExportError> {
    ron::from_str(text).map_err(|source| ExportError::RonDecode {
        path: path.to_path_buf(),
        source: Box::new(source),
    })
}

/// Writes the plan to `path` as RON.
pub fn write_plan_ron(plan: &Plan, path: impl AsRef<Path>) -> Result<(), ExportError> {
    let path = path.as_ref();
    let text = plan_to_ron_string(plan)?;
    std::fs::write(path, text).map_err(|source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a plan written by [`write_plan_ron`].
pub fn read_plan_ron(path: impl AsRef<Path>) -> Result<Plan, ExportError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    plan_from_ron_str(&text, path)
}
