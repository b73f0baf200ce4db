//! Reading criterion's results: `<criterion home>/<group>/<function>/new/`
//! holds `benchmark.json` (the benchmark's id) and `estimates.json` (times in
//! nanoseconds). What one bench run wrote is told apart by the estimates files'
//! modification times before and after it (no clock comparison, so a run
//! that ends within the file system's timestamp resolution of the next one
//! starting is still attributed right).

use serde_json::Value;
use std::collections::HashMap;
use std::fs;
use std::path::Path;
use std::time::SystemTime;

/// One benchmark's latest estimate.
#[derive(Debug, Clone)]
pub(crate) struct Estimate {
    /// `group/function` as criterion prints it.
    pub(crate) id: String,
    /// Time per iteration (ns): the slope estimate when criterion has one, else
    /// the mean — the middle figure criterion prints.
    pub(crate) ns: f64,
}

/// When each benchmark's `new/estimates.json` was last written, by directory.
pub(crate) type Stamps = HashMap<std::path::PathBuf, SystemTime>;

/// The modification times of all estimates under `home` now.
pub(crate) fn stamps(home: &Path) -> Result<Stamps, String> {
    let mut out = Stamps::new();
    if home.is_dir() {
        walk(home, &mut out)?;
    }
    Ok(out)
}

/// The estimates (re)written since `before` was taken, sorted by id.
pub(crate) fn written_since(home: &Path, before: &Stamps) -> Result<Vec<Estimate>, String> {
    let mut out = Vec::new();
    for (dir, t) in stamps(home)? {
        if before.get(&dir) != Some(&t) {
            out.push(read_one(&dir)?);
        }
    }
    out.sort_by(|a, b| a.id.cmp(&b.id));
    Ok(out)
}

fn walk(dir: &Path, out: &mut Stamps) -> Result<(), String> {
    let entries = fs::read_dir(dir).map_err(|e| format!("reading {}: {e}", dir.display()))?;
    for entry in entries.flatten() {
        let path = entry.path();
        if !path.is_dir() {
            continue;
        }
        // Only `new/` is the latest run's; `base/` and `change/` are comparisons.
        if path.file_name().is_some_and(|n| n == "new") {
            if let Ok(t) = fs::metadata(path.join("estimates.json")).and_then(|m| m.modified()) {
                out.insert(path, t);
            }
        } else if path.file_name().is_none_or(|n| n != "report") {
            walk(&path, out)?;
        }
    }
    Ok(())
}

fn read_one(new_dir: &Path) -> Result<Estimate, String> {
    let bench = json(&new_dir.join("benchmark.json"))?;
    let est = json(&new_dir.join("estimates.json"))?;
    let id = bench["full_id"]
        .as_str()
        .ok_or_else(|| format!("{}: no full_id", new_dir.join("benchmark.json").display()))?
        .to_string();
    let ns = ["slope", "mean"]
        .iter()
        .find_map(|k| est[k]["point_estimate"].as_f64())
        .ok_or_else(|| {
            format!(
                "{}: no slope or mean",
                new_dir.join("estimates.json").display()
            )
        })?;
    Ok(Estimate { id, ns })
}

fn json(path: &Path) -> Result<Value, String> {
    let text = fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: not valid JSON: {e}", path.display()))
}
