//! The URDF parser never panics: mutated and truncated robot models always
//! give either a model or an error naming the URDF (issue 22's fuzz target
//! for URDFs; `PROPTEST_CASES` sets the number of cases).

use kin::RobotModel;
use proptest::prelude::*;

fn fixture() -> String {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../fixtures/robots/mobile_panda.urdf"
    );
    std::fs::read_to_string(path).expect("fixture readable")
}

/// What URDFs are made of, and the hostile values issue 22 found.
fn fragment() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("<".to_string()),
        Just(">".to_string()),
        Just("/>".to_string()),
        Just("\"".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-1e308".to_string()),
        Just("1e39".to_string()),
        Just("0".to_string()),
        Just("<geometry/>".to_string()),
        Just("<link name=\"panda_link3\"/>".to_string()),
        Just("</robot>".to_string()),
        Just("<a><a><a><a><a><a><a><a>".to_string()),
        Just("\u{feff}".to_string()),
        "[a-z0-9\"<>/=. -]{0,8}",
    ]
}

fn load(text: &str) {
    if let Err(e) = RobotModel::from_urdf_str(text, "panda_tcp", "fuzz.urdf") {
        assert!(e.to_string().starts_with("fuzz.urdf"), "{e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn truncated_urdfs_never_panic(cut in 0usize..30_000) {
        let src = fixture();
        let mut cut = cut % (src.len() + 1);
        while !src.is_char_boundary(cut) {
            cut -= 1;
        }
        load(&src[..cut]);
    }

    #[test]
    fn mutated_urdfs_never_panic(
        edits in proptest::collection::vec((0usize..30_000, 0usize..12, fragment()), 1..4)
    ) {
        let mut src = fixture();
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
        load(&src);
    }
}
