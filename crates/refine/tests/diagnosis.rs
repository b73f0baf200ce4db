//! A failed run says why: a region beyond a robot's reach is refused before any sampling, and
//! a step that runs out of options names the failures that used them up.

use hcsp_core::ConstraintKind;
use kin::Scenario;
use refine::refinement::{self, Silent, SolveError, SolveOptions, Step};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// single.ron with the robot's start and base limits replaced, written where integration
/// tests may write (the model path made absolute).
fn single_with(start: &str, limits: &str, tag: &str) -> PathBuf {
    let text = std::fs::read_to_string(fixture("single.ron")).expect("single.ron");
    let model = fixture("robots/mobile_panda.urdf");
    let replaced = text
        .replace(
            "\"robots/mobile_panda.urdf\"",
            &format!("{:?}", model.to_str().expect("utf-8 path")),
        )
        .replace("start: (base: (0.0, -1.5, 1.5708))", start)
        .replace("base_limits: (x: (-2.6, 2.6), y: (-2.6, 2.6))", limits);
    assert_ne!(replaced, text, "the fixture changed: nothing replaced");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("diagnosis");
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join(format!("{tag}.ron"));
    std::fs::write(&path, replaced).expect("write");
    path
}

fn solve(path: &Path) -> (Scenario, Box<SolveError>) {
    let s = Scenario::load(path).expect("scenario");
    let options = SolveOptions {
        time_limit: Duration::from_secs(120),
        ..SolveOptions::default()
    };
    let e = refinement::solve(&s, &options, &mut Silent).expect_err("no plan");
    (s, e)
}

#[test]
fn a_region_beyond_the_robots_reach_is_refused_before_any_sampling() {
    // Table a spans x -1.7..-1.3; the base may not go below x = 0.5 (1.8 m away).
    let path = single_with(
        "start: (base: (1.0, -1.5, 1.5708))",
        "base_limits: (x: (0.5, 2.6), y: (-2.6, 2.6))",
        "far",
    );
    let (s, e) = solve(&path);
    let SolveError::Infeasible { step, cause, .. } = &*e else {
        panic!("expected infeasible, got {e}");
    };
    assert_eq!(*step, Step::Transitions, "{e}");
    assert_eq!(cause.constraint, ConstraintKind::Kin, "{e}");
    let p = s.problem();
    assert_eq!(
        cause.action,
        Some(p.plan.action_ids().next().expect("action"))
    );
    assert_eq!(cause.region, p.region_by_name("a"), "{e}");
    let text = e.to_string();
    assert!(text.contains("r1 cannot reach region a"), "{text}");
    assert!(text.contains("1.80 m"), "{text}");
    // Refused before sampling anything.
    assert!(e.stats().steps.iter().all(|st| st.samples == 0), "{text}");
}

#[test]
fn no_bundled_fixture_is_refused_by_the_reachability_check() {
    let radius = SolveOptions::default().transition.base.max_radius;
    let mut checked = 0;
    for entry in std::fs::read_dir(fixture("")).expect("fixtures") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|x| x == "ron") {
            let s = Scenario::load(&path).expect("scenario");
            let found = refine::reachability::first_unreachable(s.problem(), radius);
            assert!(found.is_none(), "{}: {found:?}", path.display());
            checked += 1;
        }
    }
    assert!(checked >= 6, "only {checked} fixtures");
}

#[test]
fn running_out_of_placements_names_the_failures_that_discarded_them() {
    // Table b (x 1.3..1.7) lies 0.84 m beyond the base's x limit of 0.46: within the 0.85 m
    // Step 2 may sample at, so it is not refused up front, but no base there reaches a
    // placement, and Step 2 discards every one Step 1 draws.
    let path = single_with(
        "start: (base: (-1.0, -1.5, 1.5708))",
        "base_limits: (x: (-2.6, 0.46), y: (-2.6, 2.6))",
        "near",
    );
    let (s, e) = solve(&path);
    let SolveError::Infeasible { step, cause, .. } = &*e else {
        panic!("expected infeasible, got {e}");
    };
    assert_eq!(*step, Step::Placements, "{e}");
    // The cause is the failures behind it, not Step 1's last one (CFree).
    assert_eq!(cause.constraint, ConstraintKind::Kin, "{e}");
    let transfer = s.problem().plan.action_ids().nth(1).expect("transfer");
    assert_eq!(cause.action, Some(transfer), "{e}");
    let backtracks = &e.stats().backtracks;
    let text = e.to_string();
    assert!(
        text.contains(&format!(
            "Kin at r1 action 1 (transfer box from a to b): {n} of {n} Step-2 failures",
            n = backtracks.len()
        )),
        "{text}"
    );
    let counts = refine::diagnosis::counts(backtracks);
    assert_eq!(counts.len(), 1, "{counts:?}");
    assert_eq!(
        (counts[0].from, counts[0].to),
        (Step::Transitions, Step::Placements)
    );
    assert_eq!(counts[0].count, backtracks.len());
}
