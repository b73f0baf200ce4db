//! The repository's own rules, checked under plain `cargo test` (after
//! rust-analyzer's `tidy.rs`): the README's two commands exist and CI runs
//! them, the docs the project promises exist, every crate has crate docs, and
//! crates depend only on the layers below them.

use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: impl AsRef<Path>) -> String {
    let p = root().join(path);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// The README's shell commands (lines of its ```sh blocks that are not comments).
fn readme_commands() -> Vec<String> {
    let readme = read("README.md");
    let mut commands = Vec::new();
    let mut in_sh = false;
    for line in readme.lines() {
        match line.trim() {
            "```sh" => in_sh = true,
            "```" => in_sh = false,
            l if in_sh && !l.is_empty() && !l.starts_with('#') => commands.push(l.to_string()),
            _ => {}
        }
    }
    commands
}

#[test]
fn readme_has_exactly_two_commands_and_ci_runs_both() {
    let commands = readme_commands();
    assert_eq!(
        commands.len(),
        2,
        "README must give exactly two commands (main job, tests): {commands:?}"
    );
    let ci = read(".ci/run");
    for c in &commands {
        assert!(
            ci.lines().any(|l| l.trim() == c),
            ".ci/run must run the README command `{c}`"
        );
    }
    assert!(
        commands.iter().any(|c| c.starts_with("cargo test")),
        "one README command runs the tests"
    );
}

#[test]
fn promised_docs_exist() {
    for doc in [
        "docs/ARCHITECTURE.md",
        "docs/PERFORMANCE.md",
        "docs/problem-format.md",
        "fixtures/README.md",
    ] {
        assert!(read(doc).len() > 200, "{doc} is missing or nearly empty");
    }
}

const LAYERS: [&str; 6] = ["hcsp-core", "geom", "kin", "prm", "drrt", "refine"];

#[test]
fn every_crate_has_crate_docs() {
    for krate in LAYERS {
        let lib = read(format!("crates/{krate}/src/lib.rs"));
        let doc_lines = lib.lines().take_while(|l| l.starts_with("//!")).count();
        assert!(
            doc_lines >= 5,
            "crates/{krate}/src/lib.rs must open with crate docs saying what it is for"
        );
    }
}

#[test]
fn crates_depend_only_on_layers_below() {
    for (i, krate) in LAYERS.iter().enumerate() {
        let manifest = read(format!("crates/{krate}/Cargo.toml"));
        let deps = manifest
            .split("[dependencies]")
            .nth(1)
            .unwrap_or("")
            .split("\n[")
            .next()
            .unwrap_or("");
        for above in &LAYERS[i..] {
            let uses = deps.lines().any(|l| {
                l.trim_start().starts_with(&format!("{above}."))
                    || l.trim_start().starts_with(&format!("{above} "))
            });
            assert!(
                !uses,
                "{krate} must not depend on {above} (itself or a layer above it)"
            );
        }
    }
}
