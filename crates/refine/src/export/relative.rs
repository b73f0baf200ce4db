//! The path of a file relative to a folder, so that a JSON plan names its
//! robot models wherever the two are moved together.

use super::ExportError;
use std::path::{Component, Path, PathBuf};

/// The path that leads from the folder `from_dir` to the file `to`, both
/// resolved on disk first (so both must exist; symbolic links are followed).
///
/// # Example
/// ```
/// use std::path::Path;
/// let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
/// let rel = refine::export::relative_path(&root.join("docs"), &root.join("fixtures/single.ron"))?;
/// assert_eq!(rel, Path::new("../fixtures/single.ron"));
/// # Ok::<(), refine::export::ExportError>(())
/// ```
pub fn relative_path(from_dir: &Path, to: &Path) -> Result<PathBuf, ExportError> {
    let canonical = |p: &Path| {
        p.canonicalize().map_err(|source| ExportError::Io {
            path: p.to_path_buf(),
            source,
        })
    };
    let (from, target) = (canonical(from_dir)?, canonical(to)?);
    let a: Vec<Component<'_>> = from.components().collect();
    let b: Vec<Component<'_>> = target.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    if common == 0 {
        // Different roots (drives): no relative path exists.
        return Err(ExportError::NoRelativePath { from, to: target });
    }
    let mut rel = PathBuf::new();
    for _ in common..a.len() {
        rel.push("..");
    }
    for c in &b[common..] {
        rel.push(c.as_os_str());
    }
    Ok(rel)
}
