//! The repository's own rules, checked under plain `cargo test` (after
//! rust-analyzer's `tidy.rs`): the README's two commands exist and CI runs
//! them, the docs the project promises exist, every crate has crate docs,
//! crates depend only on the layers below them, the validator never names the
//! planners, every ignored test says why, and every test asserts something.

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

const LAYERS: [&str; 7] = [
    "hcsp-core",
    "geom",
    "kin",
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

/// Every `.rs` file under the workspace's code folders, as (path relative to
/// the root, text).
fn rust_files() -> Vec<(String, String)> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut paths = Vec::new();
    for dir in ["crates", "src", "tests", "xtask", "bench"] {
        walk(&root().join(dir), &mut paths);
    }
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(root())
                .unwrap_or(&p)
                .to_string_lossy()
                .into_owned();
            let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{rel}: {e}"));
            (rel, text)
        })
        .collect()
}

/// The text with comments, string and char literals blanked out (so that
/// braces and words inside them do not count), lengths kept.
fn code_only(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            while i < b.len() && !(b[i] == '*' && b.get(i + 1) == Some(&'/')) {
                out.push(if b[i] == '\n' { '\n' } else { ' ' });
                i += 1;
            }
            out.push_str("  ");
            i += 2;
        } else if c == 'r'
            && (next == Some('"') || next == Some('#'))
            && !b
                .get(i.wrapping_sub(1))
                .is_some_and(|p| p.is_alphanumeric() || *p == '_')
        {
            // Raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            let close: String = std::iter::once('"')
                .chain(std::iter::repeat_n('#', hashes))
                .collect();
            let rest: String = b[j + 1..].iter().collect();
            let inner = rest
                .find(&close)
                .map_or(rest.chars().count(), |k| rest[..k].chars().count());
            // r##" … "## becomes " … " with the same length, newlines kept.
            let total = ((j + 1 - i) + inner + close.chars().count()).min(b.len() - i);
            out.push('"');
            for k in 1..total.saturating_sub(1) {
                out.push(if b[i + k] == '\n' { '\n' } else { ' ' });
            }
            out.push('"');
            i += total;
        } else if c == '"' {
            out.push('"');
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < b.len() {
                    out.push(if b[i] == '\n' { '\n' } else { ' ' });
                    i += 1;
                }
            }
            out.push('"');
            i += 1;
        } else if c == '\''
            && (next == Some('{') || next == Some('}'))
            && b.get(i + 2) == Some(&'\'')
        {
            out.push_str("' '");
            i += 3;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

/// The functions of a file (code only): name, whether `#[test]` comes
/// right before it, and its body.
fn functions(code: &str) -> Vec<(String, bool, String)> {
    let mut out = Vec::new();
    let mut from = 0;
    while let Some(k) = code[from..].find("fn ") {
        let at = from + k;
        from = at + 3;
        let before = code[..at].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let name: String = code[at + 3..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        if name.is_empty() {
            continue;
        }
        // The attributes above: the text back to the previous `}` or `;`.
        let head_start = code[..at].rfind(['}', ';', '{']).map_or(0, |i| i + 1);
        let is_test = code[head_start..at].contains("#[test]");
        // The body: from the first `{` after the signature (a `;` first
        // means no body) to its matching `}`.
        let Some(open) = code[at..].find(['{', ';']).map(|i| at + i) else {
            continue;
        };
        if &code[open..=open] == ";" {
            continue;
        }
        let mut depth = 0usize;
        let mut end = open;
        for (i, c) in code[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + i;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.push((name, is_test, code[open..=end].to_string()));
    }
    out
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
        if path.ends_with("tests/tidy.rs") {
            continue; // this file quotes the attribute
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
