//! `cargo xtask peers`: our kinematics and collision figures beside PyBullet's
//! and ikpy's, measured on this machine in the same run.
//!
//! Steps: a venv under `target/peers-venv` with `bench/peers/requirements.txt`
//! (pip runs only when the requirements changed), the peer script
//! `bench/peers/kin_collision_peers.py` (JSON on stdout) on the Panda and again on the
//! KUKA iiwa (`mobile_iiwa14.urdf`; its figures under `"iiwa14"`), kin's criterion benches
//! `fk`, `ik` and `robot_collision` one after the other (criterion's results
//! go to `target/peers/criterion`, away from other people's bench runs), then
//! the table. Peers first, then ours, never at the same time: the machine has
//! two cores.

mod criterion;
mod table;

use crate::{cargo, target_dir, venv, workspace_root};
use serde_json::Value;
use std::fs;
use std::path::Path;
use std::process::{Command, Stdio};

/// Options of `cargo xtask peers`.
#[derive(clap::Args, Debug)]
pub(crate) struct Args {
    /// Smaller peer samples (about 5 s of peer time instead of about 25 s).
    #[arg(long)]
    quick: bool,
    /// Reuse the peers' JSON from the last run (target/peers/peers.json).
    #[arg(long)]
    reuse_peers: bool,
    /// Python used to create the venv.
    #[arg(long, default_value = "python3")]
    python: String,
}

/// One of our benches and what it produced in this run.
#[derive(Debug)]
pub(crate) struct BenchRun {
    /// `cargo bench -p <package> --bench <name>`.
    pub(crate) package: &'static str,
    /// The bench target.
    pub(crate) name: &'static str,
    /// Criterion's estimates written by this run.
    pub(crate) estimates: Vec<criterion::Estimate>,
    /// What the bench printed on stdout (kin's `ik` prints its success rate there).
    pub(crate) stdout: String,
}

pub(crate) fn run(args: &Args) -> Result<(), String> {
    let root = workspace_root();
    let target = target_dir();
    let out_dir = target.join("peers");
    fs::create_dir_all(&out_dir).map_err(|e| format!("creating {}: {e}", out_dir.display()))?;
    let peers_json = out_dir.join("peers.json");

    // The machine is shared: the load each phase started under goes in the report.
    let mut loads = Vec::new();
    if !args.reuse_peers {
        loads.push(("peers", load_average()));
    }
    let peers = if args.reuse_peers {
        read_json(&peers_json)?
    } else {
        let python = venv::ensure(
            &target.join("peers-venv"),
            &args.python,
            &root.join("bench/peers/requirements.txt"),
        )?;
        let mut v = run_peer_script(&root, &python, args.quick, &[])?;
        // The second model, for kin's IK bench on it: the same script on its URDF.
        v["iiwa14"] = run_peer_script(
            &root,
            &python,
            args.quick,
            &[
                "--urdf",
                "fixtures/robots/mobile_iiwa14.urdf",
                "--tcp",
                "iiwa_tcp",
            ],
        )?;
        fs::write(&peers_json, format!("{v:#}\n"))
            .map_err(|e| format!("writing {}: {e}", peers_json.display()))?;
        v
    };

    loads.push(("our benches", load_average()));
    // A criterion home of our own: other engineers' benches, running at the
    // same time, write to target/criterion and must not be read as ours.
    let criterion_home = out_dir.join("criterion");
    let mut ours = Vec::new();
    for name in ["fk", "ik", "robot_collision"] {
        ours.push(run_bench(&root, &criterion_home, "kin", name)?);
    }
    // kin's robot_collision bench may still be a stub: then geom's own
    // robot-vs-world bench is the nearest figure we have (a different robot
    // and scene, and labelled so in the table).
    if ours.last().is_some_and(|b| b.estimates.is_empty()) {
        eprintln!(
            "xtask: kin's robot_collision bench gave no figure; running geom's collision bench instead"
        );
        ours.push(run_bench(&root, &criterion_home, "geom", "collision")?);
    }

    loads.push(("end", load_average()));
    let mut report = table::render(&ours, &peers, &loads);
    if args.reuse_peers {
        report.push_str(&format!(
            "Peers' figures reused from {} (an earlier run, not this one).\n",
            peers_json.display()
        ));
    }
    println!("{report}");
    let report_path = out_dir.join("report.md");
    fs::write(&report_path, &report)
        .map_err(|e| format!("writing {}: {e}", report_path.display()))?;
    eprintln!(
        "xtask: wrote {} and {}",
        report_path.display(),
        peers_json.display()
    );
    Ok(())
}

/// Runs the peer script with `extra` arguments (a model other than the Panda) and returns its
/// JSON.
fn run_peer_script(
    root: &Path,
    python: &Path,
    quick: bool,
    extra: &[&str],
) -> Result<Value, String> {
    let script = root.join("bench/peers/kin_collision_peers.py");
    let mut cmd = Command::new(python);
    cmd.arg(&script)
        .args(extra)
        .current_dir(root)
        .stderr(Stdio::null());
    if quick {
        cmd.args([
            "--fk",
            "5000",
            "--ik",
            "60",
            "--ikpy",
            "10",
            "--collision",
            "5000",
        ]);
    }
    eprintln!(
        "xtask: running {} (peers; takes a minute)",
        script.display()
    );
    let out = cmd
        .output()
        .map_err(|e| format!("running {}: {e}", script.display()))?;
    if !out.status.success() {
        return Err(format!(
            "{} failed ({}); run it by hand to see its messages",
            script.display(),
            out.status
        ));
    }
    serde_json::from_slice(&out.stdout)
        .map_err(|e| format!("{} printed no valid JSON: {e}", script.display()))
}

fn run_bench(
    root: &Path,
    criterion_home: &Path,
    package: &'static str,
    name: &'static str,
) -> Result<BenchRun, String> {
    let before = criterion::stamps(criterion_home)?;
    eprintln!("xtask: cargo bench -p {package} --bench {name}");
    let out = Command::new(cargo())
        .args(["bench", "-p", package, "--bench", name])
        .current_dir(root)
        .env("CRITERION_HOME", criterion_home)
        .stderr(Stdio::inherit())
        .output()
        .map_err(|e| format!("running cargo bench -p {package} --bench {name}: {e}"))?;
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    eprint!("{stdout}");
    if !out.status.success() {
        return Err(format!(
            "cargo bench -p {package} --bench {name} failed ({})",
            out.status
        ));
    }
    let estimates = criterion::written_since(criterion_home, &before)?;
    Ok(BenchRun {
        package,
        name,
        estimates,
        stdout,
    })
}

fn read_json(path: &Path) -> Result<Value, String> {
    let text = fs::read_to_string(path).map_err(|e| format!("reading {}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: not valid JSON: {e}", path.display()))
}

/// The 1-minute load average (`/proc/loadavg`), if the system has one.
fn load_average() -> Option<f64> {
    fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}
