//! The repository's own rules, checked under plain `cargo test` (after
//! rust-analyzer's `tidy.rs`): the README's two commands exist and CI runs
//! them, the docs the project promises exist, every crate has crate docs,
//! crates depend only on the layers below them, the validator never names the
//! planners, every ignored test says why, every test asserts something, no
//! module imports another in a circle, every file opens with `//!` docs, and
//! no comment cites a commit hash.

mod modules;
mod source;

use source::{code_only, functions, read, rust_files};
use std::path::Path;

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

const LAYERS: [&str; 8] = [
    "hcsp-core",
    "geom",
    "kin",
    "taskplan",
    "prm",
    "drrt",
    "refine",
    "hcsp-py",
];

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

/// The independent validator shares nothing with the planners: no module of
/// `validate/` names drrt, prm, Step 3's `motion` or Step 4's `composite`
/// (its own `validate::motion` is fine).
#[test]
fn the_validator_never_imports_the_planners() {
    let files: Vec<_> = rust_files()
        .into_iter()
        .filter(|(p, _)| p.starts_with("crates/refine/src/validate/"))
        .collect();
    assert!(files.len() >= 5, "validate/ not found: {files:?}");
    let forbidden = [
        "drrt::",
        "prm::",
        "crate::motion",
        "crate::composite",
        "crate::refinement",
        "refine::motion",
        "refine::composite",
    ];
    for (path, text) in &files {
        let code = code_only(text);
        for word in forbidden {
            assert!(
                !code.contains(word),
                "{path} uses `{word}`: the validator must stay independent of the planners"
            );
        }
        for line in code.lines() {
            let l = line.trim_start();
            for krate in ["drrt", "prm"] {
                assert!(
                    !(l.starts_with(&format!("use {krate}"))
                        || l.starts_with(&format!("extern crate {krate}"))),
                    "{path}: `{l}`: the validator must stay independent of the planners"
                );
            }
        }
    }
}

/// An ignored test says why: `#[ignore = "open: …"]` (an open question, with
/// what is open) or `#[ignore = "timing: …"]` (a wall-clock bound, run one at
/// a time by .ci/run with `--ignored`, which must name the test file).
#[test]
fn every_ignored_test_names_its_reason() {
    let ci = read(".ci/run");
    let mut timing = 0;
    for (path, text) in rust_files() {
        if path.starts_with("tests/tidy/") {
            continue; // these files quote the attribute
        }
        for (n, line) in text.lines().enumerate() {
            let l = line.trim();
            if !l.starts_with("#[ignore") {
                continue;
            }
            let reason = l
                .strip_prefix("#[ignore = \"")
                .and_then(|r| r.strip_suffix("\"]"))
                .unwrap_or_else(|| panic!("{path}:{}: `{l}` gives no reason", n + 1));
            let (kind, why) = reason.split_once(": ").unwrap_or(("", ""));
            assert!(
                matches!(kind, "open" | "timing") && why.len() >= 10,
                "{path}:{}: the reason must start with \"open: \" or \"timing: \" and say what: {reason:?}",
                n + 1
            );
            if kind == "timing" {
                timing += 1;
                let stem = Path::new(&path)
                    .file_stem()
                    .map(|s| s.to_string_lossy().into_owned())
                    .unwrap_or_default();
                assert!(
                    ci.lines()
                        .any(|c| c.contains("--ignored") && c.contains(&format!("--test {stem}"))),
                    "{path}: timing tests must run in .ci/run (`cargo test ... --test {stem} ... -- --ignored`)"
                );
            }
        }
    }
    // The timing tests exist (else the CI step runs nothing).
    assert!(
        timing > 0,
        "no timing tests found: is .ci/run's timing step still needed?"
    );
}

/// Every test asserts something: its body (or a function it calls, found by
/// name anywhere in the workspace) contains an assertion, a panic, an
/// `expect_err` or a proptest assertion, or the test is `#[should_panic]`.
/// A simple lint: it reads names, not types.
#[test]
fn every_test_asserts_something() {
    let checks = [
        "assert",
        "panic!",
        "unreachable!",
        ".expect_err(",
        "prop_assert",
        "unwrap_err(",
    ];
    let mut fns: Vec<(String, String, bool, String)> = Vec::new();
    for (path, text) in rust_files() {
        let code = code_only(&text);
        for (name, is_test, body) in functions(&code) {
            let should_panic = is_test && {
                let at = code.find(&format!("fn {name}")).unwrap_or(0);
                let head = &code[code[..at].rfind(['}', ';']).map_or(0, |i| i + 1)..at];
                head.contains("should_panic")
            };
            fns.push((path.clone(), name, is_test && !should_panic, body));
        }
    }
    let mut asserting: std::collections::BTreeSet<String> = fns
        .iter()
        .filter(|(_, _, _, b)| checks.iter().any(|c| b.contains(c)))
        .map(|(_, n, _, _)| n.clone())
        .collect();
    // Functions that call an asserting function assert too (to a fixpoint).
    loop {
        let before = asserting.len();
        for (_, name, _, body) in &fns {
            if asserting.contains(name) {
                continue;
            }
            let calls = asserting.iter().any(|a| {
                body.match_indices(a.as_str()).any(|(i, _)| {
                    let prev = body[..i].chars().last();
                    let next = body[i + a.len()..].chars().next();
                    !prev.is_some_and(|c| c.is_alphanumeric() || c == '_') && next == Some('(')
                })
            });
            if calls {
                asserting.insert(name.clone());
            }
        }
        if asserting.len() == before {
            break;
        }
    }
    let tests = fns.iter().filter(|(_, _, t, _)| *t).count();
    assert!(
        tests > 100,
        "only {tests} tests found: is the lint reading the files?"
    );
    let silent: Vec<String> = fns
        .iter()
        .filter(|(_, name, t, _)| *t && !asserting.contains(name))
        .map(|(p, n, _, _)| format!("{p}: {n}"))
        .collect();
    assert!(
        silent.is_empty(),
        "tests without an assertion:\n  {}",
        silent.join("\n  ")
    );
}

/// No file-level import cycles inside a crate: a vocabulary type that two
/// files share lives in a file below both (see [`modules`] for what counts as
/// an import). A cycle means a type sits in the wrong file.
#[test]
fn no_module_imports_in_a_circle() {
    let mut found = Vec::new();
    let mut crates = 0;
    for dir in std::fs::read_dir(source::root().join("crates"))
        .expect("crates/")
        .flatten()
        .map(|e| e.path())
        .chain([source::root().join("xtask")])
    {
        let src = dir.join("src");
        let prefix = format!(
            "{}/",
            src.strip_prefix(source::root()).unwrap_or(&src).display()
        );
        let files: Vec<_> = rust_files()
            .into_iter()
            .filter_map(|(path, text)| {
                let rel = path.strip_prefix(&prefix)?;
                // A binary beside a library is a crate of its own.
                let bin_beside_lib = rel == "main.rs" && src.join("lib.rs").exists();
                (!bin_beside_lib).then(|| (modules::module_of(rel), code_only(&text)))
            })
            .collect();
        if files.is_empty() {
            continue;
        }
        crates += 1;
        let graph = modules::graph(&files);
        for cycle in modules::cycles(&graph) {
            let mut lines = Vec::new();
            for from in &cycle {
                for (to, via) in &graph.edges[from] {
                    if cycle.contains(to) {
                        lines.push(format!(
                            "    {} → {} (`{via}`)",
                            modules::name(from),
                            modules::name(to)
                        ));
                    }
                }
            }
            found.push(format!("{prefix}:\n{}", lines.join("\n")));
        }
    }
    assert!(crates >= 7, "only {crates} crates read");
    assert!(
        found.is_empty(),
        "module import cycles (move the shared type to a file both can use):\n{}",
        found.join("\n")
    );
}

/// Every source file says what it holds, in `//!` docs on its first line.
#[test]
fn every_source_file_opens_with_module_docs() {
    let files = rust_files();
    assert!(files.len() > 100, "only {} files read", files.len());
    let bare: Vec<&str> = files
        .iter()
        .filter(|(_, text)| !text.starts_with("//!"))
        .map(|(p, _)| p.as_str())
        .collect();
    assert!(
        bare.is_empty(),
        "files that do not open with `//!` docs:\n  {}",
        bare.join("\n  ")
    );
}

/// Comments carry rules and reasons, not a lab notebook: no commit hashes
/// (a word of 7–40 hex digits with both a digit and a letter). Measurements
/// and their history belong in docs/PERFORMANCE.md and docs/EXPERIMENTS.md.
#[test]
fn no_commit_hashes_in_comments() {
    fn is_hash(word: &str) -> bool {
        (7..=40).contains(&word.len())
            && word
                .chars()
                .all(|c| c.is_ascii_hexdigit() && !c.is_ascii_uppercase())
            && word.chars().any(|c| c.is_ascii_digit())
            && word.chars().any(|c| c.is_ascii_alphabetic())
    }
    assert!(is_hash("599e555") && !is_hash("1234567") && !is_hash("deadbee"));
    let mut found = Vec::new();
    for (path, text) in rust_files() {
        for (n, line) in text.lines().enumerate() {
            let Some(comment) = line.find("//").map(|i| &line[i..]) else {
                continue;
            };
            if let Some(w) = comment
                .split(|c: char| !c.is_ascii_alphanumeric())
                .find(|w| is_hash(w))
            {
                found.push(format!("{path}:{}: {w}", n + 1));
            }
        }
    }
    assert!(
        found.is_empty(),
        "commit hashes in comments:\n  {}",
        found.join("\n  ")
    );
}
