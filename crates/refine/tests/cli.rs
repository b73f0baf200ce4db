//! The `refine` binary: exit codes and output of `refine inspect`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn refine(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_refine"))
        .args(args)
        .output()
        .expect("refine runs")
}

#[test]
fn inspect_summarises_fig1_and_exits_0() {
    let out = refine(&["inspect".as_ref(), fixture("fig1.ron").as_os_str()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("fig1: 3 robots, 16 fixed objects, 4 regions, 4 movable objects, 16 abstract actions, 4 orderings"), "{stdout}");
    assert!(
        stdout.contains("m1   w1 → w3 (r1 actions 0–1) → w4 (r2 actions 0–1)"),
        "{stdout}"
    );
    assert!(stdout.contains("motion problems: 48"), "{stdout}");
    assert!(stdout.contains("initial state: collision-free"), "{stdout}");
}

#[test]
fn inspect_of_a_bad_file_exits_2_naming_file_and_item() {
    let dir = std::env::temp_dir().join(format!("refine-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("bad.ron");
    let src = std::fs::read_to_string(fixture("single.ron")).expect("fixture");
    std::fs::write(&bad, src.replace("region: \"a\")", "region: \"nowhere\")")).expect("write");
    let out = refine(&["inspect".as_ref(), bad.as_os_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.ron")
            && stderr.contains("movable object \"box\"")
            && stderr.contains("\"nowhere\""),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inspect_of_a_missing_file_exits_2() {
    let out = refine(&["inspect".as_ref(), "no/such/problem.ron".as_ref()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/problem.ron"));
}
