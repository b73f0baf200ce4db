//! Python virtual environments under `target/` for the commands that drive
//! Python tools (`peers`, `pybullet`): created once, and `pip install -r`
//! run again only when the requirements file changed since the last install.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Creates the venv at `dir` with `python` if it does not exist and installs
/// `requirements` into it unless the same file was the last one installed
/// there (a copy is kept as `dir/installed-requirements.txt`). Returns the
/// venv's python.
pub(crate) fn ensure(dir: &Path, python: &str, requirements: &Path) -> Result<PathBuf, String> {
    let py = dir.join("bin").join("python");
    if !py.exists() {
        eprintln!("xtask: creating {}", dir.display());
        status(
            Command::new(python).arg("-m").arg("venv").arg(dir),
            &format!("{python} -m venv"),
        )?;
    }
    let wanted = fs::read_to_string(requirements)
        .map_err(|e| format!("reading {}: {e}", requirements.display()))?;
    let stamp = dir.join("installed-requirements.txt");
    if fs::read_to_string(&stamp).ok().as_deref() != Some(wanted.as_str()) {
        eprintln!("xtask: pip install -r {}", requirements.display());
        status(
            Command::new(&py)
                .args(["-m", "pip", "install", "--quiet", "-r"])
                .arg(requirements),
            "pip install",
        )?;
        fs::write(&stamp, &wanted).map_err(|e| format!("writing {}: {e}", stamp.display()))?;
    }
    Ok(py)
}

/// Runs `cmd`, turning a failure to start or a non-zero exit into an error
/// that says `what` failed.
pub(crate) fn status(cmd: &mut Command, what: &str) -> Result<(), String> {
    let s = cmd.status().map_err(|e| format!("{what}: {e}"))?;
    if s.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({s})"))
    }
}
