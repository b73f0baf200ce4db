//! The files `refine solve` writes, checked before planning: none may be an
//! input (the problem file, a robot model) or another output.
//!
//! Paths are compared as the files they name: canonicalised (so `./x`,
//! `a/../x` and a symbolic link to `x` are `x`), and an existing file by its
//! device and inode as well (a hard link). An output that does not exist yet
//! is its canonical folder joined with its file name, so its folder must
//! exist — which also refuses, before any planning, an output that could never
//! be written.

use std::path::{Path, PathBuf};

/// What an output path names.
#[derive(Debug, PartialEq, Eq)]
struct Identity {
    path: PathBuf,
    /// Device and inode of an existing file (Unix).
    inode: Option<(u64, u64)>,
}

impl Identity {
    fn same(&self, other: &Identity) -> bool {
        self.path == other.path || (self.inode.is_some() && self.inode == other.inode)
    }
}

fn inode(meta: &std::fs::Metadata) -> Option<(u64, u64)> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        Some((meta.dev(), meta.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        None
    }
}

/// The file an existing path names.
fn existing(path: &Path) -> std::io::Result<Identity> {
    Ok(Identity {
        path: std::fs::canonicalize(path)?,
        inode: inode(&std::fs::metadata(path)?),
    })
}

/// The file an output path names or will name; `Err` says why it cannot be
/// written.
fn output(path: &Path) -> Result<Identity, String> {
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => Err("is a directory".into()),
        Ok(_) => existing(path).map_err(|e| e.to_string()),
        Err(_) => {
            let name = path
                .file_name()
                .ok_or_else(|| "does not name a file".to_string())?;
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d,
                _ => Path::new("."),
            };
            let dir = std::fs::canonicalize(dir)
                .map_err(|e| format!("its folder {} cannot be used: {e}", dir.display()))?;
            if !dir.is_dir() {
                return Err(format!("{} is not a folder", dir.display()));
            }
            Ok(Identity {
                path: dir.join(name),
                inode: None,
            })
        }
    }
}

/// Checks that each given output (option name, path) can be written and is
/// neither an input (description, path) nor another output. The message
/// names the option and the file it clashes with.
pub fn check_outputs(
    inputs: &[(String, &Path)],
    outputs: &[(&str, Option<&Path>)],
) -> Result<(), String> {
    let inputs: Vec<(&str, Identity)> = inputs
        .iter()
        .filter_map(|(what, p)| existing(p).ok().map(|id| (what.as_str(), id)))
        .collect();
    let mut seen: Vec<(&str, Identity)> = Vec::new();
    for &(option, path) in outputs {
        let Some(path) = path else { continue };
        let id = output(path).map_err(|why| format!("{option} {}: {why}", path.display()))?;
        if let Some((what, _)) = inputs.iter().find(|(_, i)| i.same(&id)) {
            return Err(format!(
                "{option} {} is {what}: refusing to overwrite an input",
                path.display()
            ));
        }
        if let Some((other, _)) = seen.iter().find(|(_, i)| i.same(&id)) {
            return Err(format!(
                "{option} {} is the same file as {other}: each output needs its own file",
                path.display()
            ));
        }
        seen.push((option, id));
    }
    Ok(())
}
