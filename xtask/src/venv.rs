//! Python virtual environments under `target/` for the commands that drive
//! Python tools (`peers`, `pybullet`): created once, and `pip install -r`
//! run again only when the requirements file changed since the last install.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Creates the venv at `dir` with `python` if it does not exist (or is not a working venv:
/// its python missing or unable to run pip) and installs
/// `requirements` into it unless the same file was the last one installed
/// there (a copy is kept as `dir/installed-requirements.txt`). Returns the
/// venv's python.
pub(crate) fn ensure(dir: &Path, python: &str, requirements: &Path) -> Result<PathBuf, String> {
    let py = dir.join("bin").join("python");
    // A venv left half-made (interrupted while created, or its python gone) is made
    // again: one whose python cannot run pip would fail every later install.
    let healthy = py.exists()
        && Command::new(&py)
            .args(["-m", "pip", "--version"])
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
    if !healthy && dir.exists() {
        eprintln!(
            "xtask: {} is not a working venv: making it again",
            dir.display()
        );
        fs::remove_dir_all(dir).map_err(|e| format!("removing {}: {e}", dir.display()))?;
    }
    if !healthy {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A venv folder whose python is broken (as an interrupted creation leaves it) is made
    /// again instead of failing every later install.
    #[test]
    fn a_half_made_venv_is_made_again() {
        let dir = std::env::temp_dir().join(format!("xtask-venv-test-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("bin")).expect("dir");
        // A "python" that cannot run anything.
        fs::write(dir.join("bin").join("python"), "not a program").expect("write");
        let requirements = dir.with_extension("requirements.txt");
        fs::write(&requirements, "# nothing to install\n").expect("write");
        let py = ensure(&dir, "python3", &requirements).expect("a working venv");
        let ok = Command::new(&py)
            .args(["-m", "pip", "--version"])
            .output()
            .expect("runs");
        assert!(
            ok.status.success(),
            "{}",
            String::from_utf8_lossy(&ok.stderr)
        );
        let _ = fs::remove_dir_all(&dir);
        let _ = fs::remove_file(&requirements);
    }
}
