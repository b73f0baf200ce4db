//! The ablation variants (MERGE 1&2, MERGE 1–3) against the full refinement:
//! each solves the small fixtures with plans the independent validator
//! accepts, is deterministic per seed, and pays for the lost decomposition
//! where the paper says it should — IK on placements Step 1 would have
//! rejected (MERGE 1&2), motion planning on unchecked candidates (MERGE 1–3).

use hcsp_core::{ConstraintKind, Plan};
use kin::Scenario;
use refine::refinement::{self, Silent, SolveError, SolveOptions, Step, Variant};
use std::path::{Path, PathBuf};
use std::time::Duration;

const VARIANTS: [Variant; 3] = [Variant::Full, Variant::Merge12, Variant::Merge123];

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// Two robots each bring a box to one small pad (18 × 18 cm) where both stay:
/// random placements of the two often overlap, and no ordering can help.
fn shared_pad() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/variants/shared_pad.ron")
}

fn solve(s: &Scenario, variant: Variant, seed: u64) -> Result<Plan, Box<SolveError>> {
    let options = SolveOptions {
        variant,
        seed,
        time_limit: Duration::from_secs(120),
        ..SolveOptions::default()
    };
    refinement::solve(s, &options, &mut Silent)
}

fn solved(s: &Scenario, variant: Variant, seed: u64) -> Plan {
    let plan = solve(s, variant, seed).unwrap_or_else(|e| panic!("{variant}: {e}"));
    let report = refine::validate::validate(s, &plan);
    assert!(report.is_valid(), "{variant}: {report}");
    plan
}

/// Backtracks of a run from `step` (a rejected candidate, for a merged variant).
fn rejections_from(plan: &Plan, step: Step) -> usize {
    plan.stats
        .backtracks
        .iter()
        .filter(|b| b.from == step)
        .count()
}

#[test]
fn every_variant_solves_the_small_fixtures_and_validates() {
    for name in ["single.ron", "crossing.ron"] {
        let s = Scenario::load(fixture(name)).expect("scenario");
        for variant in VARIANTS {
            let plan = solved(&s, variant, 1);
            assert_eq!(plan.schedule.len(), s.problem().plan.actions().len());
            // A merged variant sends every failure back to Step 1 (a new candidate).
            if variant != Variant::Full {
                assert!(
                    plan.stats
                        .backtracks
                        .iter()
                        .all(|b| b.to == Step::Placements
                            || (b.from, b.to) == (Step::Composite, Step::Composite)),
                    "{variant} on {name}: {:?}",
                    plan.stats.backtracks
                );
            }
        }
    }
}

#[test]
fn the_merged_steps_add_the_ordering_a_tiny_region_needs() {
    let s = Scenario::load(fixture("tiny_region.ron")).expect("scenario");
    let p = s.problem();
    let r = |n: &str| p.robot_by_name(n).expect("robot");
    let (removal, addition) = (p.plan.sequence(r("r2"))[0], p.plan.sequence(r("r1"))[1]);
    for variant in VARIANTS {
        let plan = solved(&s, variant, 1);
        assert_eq!(plan.added_orderings.len(), 1, "{variant}");
        assert_eq!(plan.added_orderings[0].before, removal, "{variant}");
        assert_eq!(plan.added_orderings[0].after, addition, "{variant}");
        let end = |a| {
            plan.schedule
                .iter()
                .find(|x| x.action == a)
                .expect("span")
                .end
        };
        assert!(end(removal) <= end(addition), "{variant}: the plan waits");
    }
}

#[test]
fn the_same_seed_gives_the_same_plan_for_every_variant() {
    let s = Scenario::load(fixture("crossing.ron")).expect("scenario");
    for variant in VARIANTS {
        let (a, b) = (solved(&s, variant, 4), solved(&s, variant, 4));
        assert_eq!(a.assignment, b.assignment, "{variant}");
        assert_eq!(a.trajectories, b.trajectories, "{variant}");
        assert_eq!(a.stats.backtracks, b.stats.backtracks, "{variant}");
        assert_eq!(
            a.stats.step(Step::Transitions).ik_calls,
            b.stats.step(Step::Transitions).ik_calls
        );
    }
}

#[test]
fn merge12_solves_ik_on_placements_step_1_then_rejects() {
    let s = Scenario::load(shared_pad()).expect("scenario");
    let mut ik = (0, 0);
    for seed in [2, 3] {
        let full = solved(&s, Variant::Full, seed);
        let merged = solved(&s, Variant::Merge12, seed);
        // Full: Step 1 only offers placements that are collision-free, before any IK.
        assert_eq!(rejections_from(&full, Step::Placements), 0);
        // MERGE 1&2: candidates whose boxes overlap reach IK first, and Step 1's
        // check (CFree between the two boxes) throws them away afterwards.
        let overlaps = merged
            .stats
            .backtracks
            .iter()
            .filter(|b| b.from == Step::Placements && b.cause.constraint == ConstraintKind::CFree)
            .count();
        assert!(overlaps > 0, "seed {seed}: {:?}", merged.stats.backtracks);
        assert!(
            merged.stats.step(Step::Transitions).ik_calls
                > full.stats.step(Step::Transitions).ik_calls,
            "seed {seed}: IK calls {} (merge12) vs {} (full)",
            merged.stats.step(Step::Transitions).ik_calls,
            full.stats.step(Step::Transitions).ik_calls
        );
        ik.0 += full.stats.step(Step::Transitions).ik_calls;
        ik.1 += merged.stats.step(Step::Transitions).ik_calls;
    }
    assert!(
        ik.1 > 2 * ik.0,
        "IK calls {} (merge12) vs {} (full)",
        ik.1,
        ik.0
    );
}

#[test]
fn merge123_plans_motions_for_unchecked_candidates() {
    let s = Scenario::load(shared_pad()).expect("scenario");
    let full = solved(&s, Variant::Full, 1);
    let merged = solved(&s, Variant::Merge123, 1);
    // Step 2 took IK solutions without checking them; the motion planner met
    // the collisions instead (a start or goal in collision, or no path), and
    // each such candidate cost roadmaps before it was thrown away.
    assert!(rejections_from(&merged, Step::Motion) > 0);
    assert!(
        merged.stats.step(Step::Transitions).collision_checks
            < full.stats.step(Step::Transitions).collision_checks
    );
    assert!(merged.stats.step(Step::Motion).samples > full.stats.step(Step::Motion).samples);
    assert!(
        merged.stats.step(Step::Motion).roadmap_vertices
            > full.stats.step(Step::Motion).roadmap_vertices
    );
}

#[test]
fn the_merged_variants_honour_the_time_limit_with_a_typed_error() {
    let s = Scenario::load(fixture("fig1.ron")).expect("scenario");
    for variant in [Variant::Merge12, Variant::Merge123] {
        let limit = Duration::from_millis(300);
        let options = SolveOptions {
            variant,
            seed: 1,
            time_limit: limit,
            ..SolveOptions::default()
        };
        let e = refinement::solve(&s, &options, &mut Silent).expect_err("300 ms is too short");
        match *e {
            SolveError::TimeLimit { step, limit: l, .. } => {
                assert_eq!(l, limit);
                assert!(e.to_string().contains(&step.to_string()), "{e}");
            }
            ref other => panic!("{variant}: expected a time limit, got {other}"),
        }
        // The run's work so far is kept (every candidate drew its placements).
        assert!(e.stats().step(Step::Placements).samples > 0, "{variant}");
    }
}

/// The wall-clock half of the test above: ignored in the parallel suite
/// (flaky on a loaded machine), run one at a time by .ci/run's timing step.
#[test]
#[ignore = "timing: run serially by .ci/run (cargo test ... -- --ignored --test-threads=1)"]
fn timing_the_merged_variants_stop_soon_after_the_limit() {
    let s = Scenario::load(fixture("fig1.ron")).expect("scenario");
    for variant in [Variant::Merge12, Variant::Merge123] {
        let limit = Duration::from_millis(300);
        let options = SolveOptions {
            variant,
            seed: 1,
            time_limit: limit,
            ..SolveOptions::default()
        };
        let started = std::time::Instant::now();
        let e = refinement::solve(&s, &options, &mut Silent).expect_err("300 ms is too short");
        let took = started.elapsed();
        assert!(matches!(*e, SolveError::TimeLimit { .. }), "{e}");
        // Generous: the point is that the run stops.
        assert!(
            took < limit + Duration::from_secs(1),
            "{variant}: {took:?} for a limit of {limit:?}"
        );
    }
}

#[test]
fn refine_solve_takes_the_variant_and_names_it_in_the_summary() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_refine"))
        .arg("solve")
        .arg(fixture("tiny_region.ron"))
        .args(["--variant", "merge12", "--time-limit", "60"])
        .output()
        .expect("runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("solved and validated (seed 1, merge12 variant"),
        "{stdout}"
    );
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_refine"))
        .arg("solve")
        .arg(fixture("tiny_region.ron"))
        .args(["--variant", "merge4"])
        .output()
        .expect("runs");
    assert_eq!(
        bad.status.code(),
        Some(2),
        "an unknown variant is bad input"
    );
}
