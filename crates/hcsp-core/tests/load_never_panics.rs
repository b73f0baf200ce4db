//! Loading never panics: mutated and truncated problem files always give
//! either a problem or an error.

use hcsp_core::Problem;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn fig1() -> (PathBuf, String) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/fig1.ron");
    let src = std::fs::read_to_string(&path).expect("fixture readable");
    (path, src)
}

/// Text that RON files are made of, so that mutations often stay parseable
/// and reach the semantic checks rather than dying in the parser.
fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0.0".to_string()),
        Just("-1.0".to_string()),
        Just("1e9".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("\"m1\"".to_string()),
        Just("\"w3\"".to_string()),
        Just("\"r2\"".to_string()),
        Just("(".to_string()),
        Just(")".to_string()),
        Just(",".to_string()),
        Just("Transit".to_string()),
        Just("Transfer".to_string()),
        Just("99".to_string()),
        "[a-z0-9\"(),:. -]{0,6}",
    ]
}

/// Applies the edits (at, characters removed, text inserted), each position taken modulo the
/// text's length and moved to a character boundary.
fn apply(src: &mut String, edits: Vec<(usize, usize, String)>) {
    for (at, remove, insert) in edits {
        let mut at = at % (src.len() + 1);
        while !src.is_char_boundary(at) {
            at -= 1;
        }
        let mut end = (at + remove).min(src.len());
        while !src.is_char_boundary(end) {
            end += 1;
        }
        src.replace_range(at..end, &insert);
    }
}

/// Text that JSON problem files are made of.
fn json_fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0.0".to_string()),
        Just("-1e308".to_string()),
        Just("1e999".to_string()),
        Just("null".to_string()),
        Just("\"m1\"".to_string()),
        Just("\"w3\"".to_string()),
        Just("{".to_string()),
        Just("}".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just(",".to_string()),
        Just("{\"Transit\": {\"object\": \"m2\", \"to\": \"w1\"}}".to_string()),
        "[a-z0-9\"{}\\[\\],:. -]{0,6}",
    ]
}

/// Checks what a loaded problem promises: ids in range everywhere.
fn check_invariants(p: &Problem) {
    for a in p.plan.actions() {
        assert!(a.robot.index() < p.robots.len());
        assert!(a.object.index() < p.movable.len());
        assert!(a.to.index() < p.regions.len());
    }
    for w in &p.regions {
        assert!(w.on.index() < p.fixed.len());
    }
    let _ = p.final_regions();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn truncated_files_never_panic(cut in 0usize..20_000) {
        let (path, src) = fig1();
        let mut cut = cut % (src.len() + 1);
        while !src.is_char_boundary(cut) {
            cut -= 1;
        }
        match Problem::from_ron_str(&src[..cut], &path) {
            Ok(p) => check_invariants(&p),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn mutated_files_never_panic(
        edits in proptest::collection::vec((0usize..20_000, 0usize..12, fragment()), 1..4)
    ) {
        let (path, mut src) = fig1();
        apply(&mut src, edits);
        match Problem::from_ron_str(&src, &path) {
            Ok(p) => check_invariants(&p),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn mutated_json_files_never_panic(
        edits in proptest::collection::vec((0usize..40_000, 0usize..12, json_fragment()), 1..4)
    ) {
        let (path, _) = fig1();
        let spec = hcsp_core::format::read_spec(&path).expect("fig1 spec");
        let mut src = spec.to_json().expect("json");
        apply(&mut src, edits);
        match Problem::from_json_str(&src, &path) {
            Ok(p) => check_invariants(&p),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn replaced_numbers_never_panic(index in 0usize..400, value in prop_oneof![any::<f64>(), Just(0.0), Just(-0.0)]) {
        // Replace the index-th number of the file by an arbitrary float.
        let (path, src) = fig1();
        let numbers: Vec<(usize, usize)> = number_spans(&src);
        let (a, b) = numbers[index % numbers.len()];
        let text = format!("{}{:?}{}", &src[..a], value, &src[b..]);
        match Problem::from_ron_str(&text, &path) {
            Ok(p) => check_invariants(&p),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

/// Byte spans of the numeric literals in a RON text (outside comments).
fn number_spans(src: &str) -> Vec<(usize, usize)> {
    let bytes = src.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'/' && bytes.get(i + 1) == Some(&b'/') {
            while i < bytes.len() && bytes[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        let starts = bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if starts && !after_word {
            let a = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            spans.push((a, i));
        } else {
            i += 1;
        }
    }
    spans
}
