//! Reading and validating a plan file never panics: mutated and truncated
//! plan files (plan.ron and hcsp-plan/2 JSON) give either an error naming the
//! file or a plan the validator reports on (issue 22's fuzz target for plan
//! files; `PROPTEST_CASES` sets the number of cases).

#![allow(clippy::unwrap_used)] // tests may unwrap

mod hand_plans;

use proptest::prelude::*;
use refine::export::{JsonSamples, plan_from_json_str, plan_from_ron_str, plan_to_ron_string};
use std::path::Path;
use std::sync::OnceLock;

fn base() -> &'static (hand_plans::Single, String) {
    static BASE: OnceLock<(hand_plans::Single, String)> = OnceLock::new();
    BASE.get_or_init(|| {
        let s = hand_plans::single([0.0, 0.0]);
        let text = plan_to_ron_string(&s.plan).unwrap();
        (s, text)
    })
}

/// The same plan as hcsp-plan/2 JSON (pretty-printed, so edits land in every field).
fn json_base() -> &'static String {
    static BASE: OnceLock<String> = OnceLock::new();
    BASE.get_or_init(|| {
        let s = &base().0;
        let doc = refine::export::plan_json(
            &s.scenario,
            &s.plan,
            Path::new(env!("CARGO_TARGET_TMPDIR")),
            JsonSamples::None,
        )
        .unwrap();
        serde_json::to_string_pretty(&doc).unwrap()
    })
}

fn json_fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("1e300".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("99".to_string()),
        Just("null".to_string()),
        Just("[".to_string()),
        Just("]".to_string()),
        Just("{".to_string()),
        Just(",".to_string()),
        Just("\"r1\"".to_string()),
        Just("{\"before\": 0, \"after\": 1}".to_string()),
        "[a-z0-9\"\\[\\]{},:. -]{0,6}",
    ]
}

/// Applies `(at, remove, insert)` edits to `src` (positions wrap, char boundaries kept).
fn edited(src: &str, edits: Vec<(usize, usize, String)>) -> String {
    let mut src = src.to_string();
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
    src
}

fn read_and_validate_json(text: &str) {
    let s = &base().0;
    match plan_from_json_str(text, Path::new("fuzz.json"), &s.scenario) {
        Ok(plan) => {
            if plan.makespan() <= 30.0 {
                let _ = refine::validate::validate(&s.scenario, &plan);
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.json"), "{e}"),
    }
}

fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("1e300".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("99".to_string()),
        Just("(".to_string()),
        Just(")".to_string()),
        Just(",".to_string()),
        Just("colour: 1,".to_string()),
        Just("(before: 0, after: 0)".to_string()),
        "[a-z0-9\"(),:. -]{0,6}",
    ]
}

fn read_and_validate(text: &str) {
    match plan_from_ron_str(text, Path::new("fuzz.ron")) {
        Ok(plan) => {
            // Long plans are validated in time proportional to their length;
            // keep the cases quick (the cap itself is tested elsewhere).
            if plan.makespan() <= 30.0 {
                let _ = refine::validate::validate(&base().0.scenario, &plan);
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.ron"), "{e}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn truncated_plans_never_panic(cut in 0usize..100_000) {
        let src = &base().1;
        let mut cut = cut % (src.len() + 1);
        while !src.is_char_boundary(cut) {
            cut -= 1;
        }
        read_and_validate(&src[..cut]);
    }

    #[test]
    fn mutated_plans_never_panic(
        edits in proptest::collection::vec((0usize..100_000, 0usize..12, fragment()), 1..4)
    ) {
        read_and_validate(&edited(&base().1, edits));
    }

    #[test]
    fn truncated_json_plans_never_panic(cut in 0usize..100_000) {
        let src = json_base();
        let mut cut = cut % (src.len() + 1);
        while !src.is_char_boundary(cut) {
            cut -= 1;
        }
        read_and_validate_json(&src[..cut]);
    }

    #[test]
    fn mutated_json_plans_never_panic(
        edits in proptest::collection::vec((0usize..100_000, 0usize..12, json_fragment()), 1..4)
    ) {
        read_and_validate_json(&edited(json_base(), edits));
    }
}
