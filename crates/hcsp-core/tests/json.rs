//! Problems in JSON: the RON file's structure, the same rules and the same errors.

use hcsp_core::Problem;
use hcsp_core::format::{LoadErrorKind, read_spec};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn ron_fixtures() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = std::fs::read_dir(fixtures())
        .expect("fixtures")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "ron"))
        .collect();
    out.sort();
    out
}

#[test]
fn every_fixture_written_as_json_loads_to_the_same_problem() {
    let paths = ron_fixtures();
    assert!(paths.len() >= 6, "{paths:?}");
    for path in paths {
        let from_ron = Problem::load(&path).expect("the RON fixture loads");
        let json = read_spec(&path)
            .expect("spec")
            .to_json()
            .expect("serialises");
        // Read against the RON file's path, so that model paths resolve alike.
        let from_json = Problem::from_json_str(&json, &path)
            .unwrap_or_else(|e| panic!("{}: {e}\n{json}", path.display()));
        assert_eq!(from_json, from_ron, "{}", path.display());
        // And back: JSON to RON to the same problem.
        let spec: hcsp_core::format::spec::ProblemSpec =
            serde_json::from_str(&json).expect("spec from JSON");
        let ron = spec.to_ron().expect("RON");
        assert_eq!(
            Problem::from_ron_str(&ron, &path).expect("RON again"),
            from_ron,
            "{}",
            path.display()
        );
    }
}

/// fig1.ron as JSON, edited by `edit`, loaded as `fig1.json` beside the fixture.
fn fig1_json_with(
    edit: impl Fn(String) -> String,
) -> Result<Problem, hcsp_core::format::LoadError> {
    let path = fixtures().join("fig1.ron");
    let json = read_spec(&path).expect("spec").to_json().expect("json");
    Problem::from_json_str(&edit(json), &fixtures().join("fig1.json"))
}

#[test]
fn a_json_syntax_error_names_the_file_line_and_column() {
    let e = fig1_json_with(|j| j.replacen("\"robots\": [", "\"robots\": [,", 1))
        .expect_err("a stray comma");
    let position = e.position.expect("JSON gives a position");
    assert_eq!(position.line, 3, "{e}");
    assert!(position.column > 1, "{e}");
    assert!(matches!(e.kind, LoadErrorKind::Syntax(_)), "{e}");
    let text = e.to_string();
    assert!(text.contains("fig1.json"), "{text}");
    assert!(
        !text.contains(" at line "),
        "the position is not repeated: {text}"
    );
}

#[test]
fn json_gets_the_same_rules_and_errors_as_ron() {
    // An unknown field.
    let e =
        fig1_json_with(|j| j.replacen("\"tcp_link\"", "\"tcp\"", 1)).expect_err("unknown field");
    assert!(matches!(e.kind, LoadErrorKind::Syntax(_)), "{e}");
    assert!(e.to_string().contains("tcp"), "{e}");
    // A region no object can be in: the same error as in RON, naming the same item.
    let ron = std::fs::read_to_string(fixtures().join("fig1.ron")).expect("fig1");
    let ron_error = Problem::from_ron_str(
        &ron.replacen("region: \"w1\"", "region: \"nowhere\"", 1),
        &fixtures().join("fig1.ron"),
    )
    .expect_err("unknown region");
    let json_error =
        fig1_json_with(|j| j.replacen("\"region\": \"w1\"", "\"region\": \"nowhere\"", 1))
            .expect_err("unknown region");
    assert_eq!(json_error.item, ron_error.item);
    assert_eq!(json_error.kind, ron_error.kind);
}

#[test]
fn the_json_example_of_the_format_doc_is_single_ron() {
    let doc = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/problem-format.md"),
    )
    .expect("docs/problem-format.md");
    let start = doc.find("```json\n").expect("a JSON block") + "```json\n".len();
    let block = &doc[start..start + doc[start..].find("```").expect("its end")];
    let ron = fixtures().join("single.ron");
    let from_doc = Problem::from_json_str(block, &ron).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(from_doc, Problem::load(&ron).expect("single.ron"));
}

/// A fixed base in JSON is `"base": "Fixed"` (a unit variant is its name), with no
/// `base_limits`; a mobile one writes neither `base` nor anything new.
#[test]
fn a_fixed_base_in_json_is_the_variant_name() {
    let path = fixtures().join("fixed_arm.ron");
    let json = read_spec(&path).expect("spec").to_json().expect("json");
    let value: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    let robot = &value["robots"][0];
    assert_eq!(robot["base"], "Fixed", "{json}");
    assert!(robot.get("base_limits").is_none(), "{json}");
    assert!(Problem::from_json_str(&json, &path).expect("loads").robots[0].is_fixed());
    let single = read_spec(&fixtures().join("single.ron"))
        .expect("spec")
        .to_json()
        .expect("json");
    let value: serde_json::Value = serde_json::from_str(&single).expect("JSON");
    assert!(value["robots"][0].get("base").is_none(), "{single}");
}
