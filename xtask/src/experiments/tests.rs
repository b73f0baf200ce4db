//! Tests of the experiment machinery: the runner against the real planner on
//! the small `single` and `crossing` fixtures (a few seconds in the dev
//! profile), against a fixture no run can solve, and against stand-in "planners" (shell scripts)
//! that crash, hang or write garbage; the scale command end to end on one-
//! and two-robot generated problems, and its table on made-up records.

use super::pool::{ProgressMode, run_all};
use super::record::{Outcome, Record, Schedule, Variant};
use super::runner::{Planner, RunSpec};
use super::*;
use std::sync::OnceLock;

/// The refine binary of the dev profile, built once per test process through
/// `$CARGO` (cargo releases its build lock before it runs the tests, so the
/// nested build does not wait on it; under `cargo test --workspace` it is
/// already built for refine's own CLI tests and this is a no-op).
fn refine_bin() -> PathBuf {
    static BIN: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    BIN.get_or_init(|| {
        let status = std::process::Command::new(cargo())
            .args(["build", "--quiet", "-p", "refine", "--bin", "refine"])
            .current_dir(workspace_root())
            .status()
            .map_err(|e| format!("running cargo: {e}"))?;
        if !status.success() {
            return Err(format!("cargo build -p refine failed: {status}"));
        }
        let bin = target_dir()
            .join("debug")
            .join(format!("refine{}", std::env::consts::EXE_SUFFIX));
        Ok(bin)
    })
    .clone()
    .unwrap_or_else(|e| panic!("{e}"))
}

/// A fresh scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = target_dir()
        .join("xtask-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

fn planner(bin: PathBuf, problem: &str, time_limit_s: f64, work_dir: PathBuf) -> Planner {
    Planner {
        bin,
        problem: workspace_root().join(problem),
        time_limit_s,
        kill_margin_s: 10.0,
        improve_s: 0.0,
        paired: false,
        work_dir,
    }
}

fn specs(kind: Kind, seeds: &[u64]) -> Vec<RunSpec> {
    seeds.iter().flat_map(|&s| kind.runs(s, &[])).collect()
}

fn meta(kind: Kind, problem: &str, seeds: Vec<u64>, time_limit_s: f64) -> Meta {
    Meta {
        format: META_FORMAT.into(),
        experiment: kind,
        problem: problem.into(),
        time_limit_s,
        kill_margin_s: 10.0,
        seeds,
        shard: None,
        problems: vec![],
        improve_s: 0.0,
    }
}

fn untimed(records: &[Record]) -> Vec<Record> {
    records.iter().map(Record::without_timing).collect()
}

#[test]
fn serial_and_parallel_ablation_give_identical_records() {
    let dir = scratch("ablation");
    let kind = Kind::Ablation;
    let specs = specs(kind, &[1, 2]);
    let serial = run_all(
        &planner(
            refine_bin(),
            "fixtures/single.ron",
            30.0,
            dir.join("serial"),
        ),
        &specs,
        1,
        ProgressMode::Quiet,
    );
    let parallel = run_all(
        &planner(
            refine_bin(),
            "fixtures/single.ron",
            30.0,
            dir.join("parallel"),
        ),
        &specs,
        3,
        ProgressMode::Quiet,
    );
    assert_eq!(serial.len(), 6, "one record per run");
    let keys: Vec<_> = serial.iter().map(Record::key).collect();
    let mut sorted = keys.clone();
    sorted.sort();
    assert_eq!(keys, sorted, "records sorted by (variant, schedule, seed)");
    assert_eq!(untimed(&serial), untimed(&parallel));
    // The fixture is easy: the full variant solves both seeds.
    for r in serial.iter().filter(|r| r.variant == Variant::Full) {
        assert_eq!(r.outcome, Outcome::Solved, "{r:?}");
        assert!(r.makespan_steps.is_some_and(|m| m > 0));
        assert!(!r.actions.is_empty());
    }
    // The written files agree too, once the wall-clock fields are cleared.
    let files = |records: &[Record], sub: &str| {
        let d = dir.join(sub).join("out");
        std::fs::create_dir_all(&d).expect("out dir");
        record::write_all(&untimed(records), &d).expect("write");
        (
            std::fs::read_to_string(d.join("runs.json")).expect("runs.json"),
            std::fs::read_to_string(d.join("runs.csv")).expect("runs.csv"),
        )
    };
    assert_eq!(files(&serial, "serial"), files(&parallel, "parallel"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Serial and parallel runs agree on a problem where robots interact
/// (crossing.ron: two robots through one 1 m passage, prioritized planning
/// and the lockstep baseline both at work), not only on single.ron.
#[test]
fn serial_and_parallel_makespan_on_crossing_give_identical_records() {
    let dir = scratch("crossing");
    let kind = Kind::Makespan;
    // Seed 1: the lockstep baseline solves it too (see refine's solve tests).
    let specs = specs(kind, &[1]);
    let run = |sub: &str, jobs: usize| {
        run_all(
            &planner(refine_bin(), "fixtures/crossing.ron", 120.0, dir.join(sub)),
            &specs,
            jobs,
            ProgressMode::Quiet,
        )
    };
    let serial = run("serial", 1);
    let parallel = run("parallel", 2);
    assert_eq!(serial.len(), 2, "async and sync");
    for r in &serial {
        assert_eq!(r.outcome, Outcome::Solved, "{r:?}");
        assert!(r.valid && r.makespan_steps.is_some_and(|m| m > 0), "{r:?}");
    }
    assert_eq!(untimed(&serial), untimed(&parallel));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn merged_shards_equal_the_whole_makespan_run() {
    let dir = scratch("makespan");
    let kind = Kind::Makespan;
    let problem = "fixtures/single.ron";
    let whole = run_all(
        &planner(refine_bin(), problem, 30.0, dir.join("whole")),
        &specs(kind, &shard_seeds(3, None)),
        2,
        ProgressMode::Quiet,
    );
    assert_eq!(whole.len(), 6);
    // Same seed, same Steps 1–3 under both schedules: truly paired.
    for seed in 1..=3 {
        let pair: Vec<&Record> = whole.iter().filter(|r| r.seed == seed).collect();
        assert_eq!(pair.len(), 2);
        assert_eq!(pair[0].schedule, Schedule::Async);
        assert!(pair[0].steps123_digest.is_some());
        assert_eq!(pair[0].steps123_digest, pair[1].steps123_digest);
    }
    let mut shard_dirs = Vec::new();
    for k in 1..=2 {
        let seeds = shard_seeds(3, Some((k, 2)));
        let out = dir.join(format!("shard-{k}"));
        let records = run_all(
            &planner(refine_bin(), problem, 30.0, out.clone()),
            &specs(kind, &seeds),
            1,
            ProgressMode::Quiet,
        );
        let mut m = meta(kind, problem, seeds, 30.0);
        m.shard = Some(format!("{k}/2"));
        write_outputs(&m, &records, &out).expect("shard outputs");
        shard_dirs.push(out);
    }
    assert_eq!(shard_seeds(3, Some((1, 2))), vec![1, 3]);
    let merged_dir = dir.join("merged");
    merge(&MergeArgs {
        dirs: shard_dirs.clone(),
        out: Some(merged_dir.clone()),
    })
    .expect("merge");
    let merged = record::read_json(&merged_dir.join("runs.json")).expect("merged runs.json");
    assert_eq!(untimed(&merged), untimed(&whole));
    let m: Meta = serde_json::from_str(
        &std::fs::read_to_string(merged_dir.join("experiment.json")).expect("experiment.json"),
    )
    .expect("meta");
    assert_eq!(m, meta(kind, problem, vec![1, 2, 3], 30.0));
    for f in ["table.md", "runs.csv", "makespan.svg", "gantt.svg"] {
        assert!(merged_dir.join(f).is_file(), "{f} written");
    }
    // A shard given twice is refused, not double-counted.
    let twice = merge(&MergeArgs {
        dirs: vec![shard_dirs[0].clone(), shard_dirs[0].clone()],
        out: Some(dir.join("twice")),
    });
    assert!(twice.is_err_and(|e| e.contains("same seed")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn runs_without_a_plan_are_counted_not_dropped() {
    let dir = scratch("unplaceable");
    let problem = "xtask/tests/fixtures/unplaceable.ron";
    let kind = Kind::Makespan;
    let records = run_all(
        &planner(refine_bin(), problem, 30.0, dir.clone()),
        &specs(kind, &[1, 2]),
        2,
        ProgressMode::Quiet,
    );
    assert_eq!(records.len(), 4);
    for r in &records {
        assert_eq!(r.outcome, Outcome::NoPlan, "{r:?}");
        assert_eq!(r.exit_code, Some(1));
        assert_eq!(r.error_step, Some(1));
        assert!(r.error.as_deref().is_some_and(|e| e.contains("Contain")));
    }
    let table = table::makespan(&meta(kind, problem, vec![1, 2], 30.0), &records);
    assert!(
        table.contains("Outcomes of all 4 runs: 4 no plan."),
        "{table}"
    );
    assert!(table.contains("| async | 0/2 | — |"), "{table}");
    write_outputs(&meta(kind, problem, vec![1, 2], 30.0), &records, &dir).expect("outputs");
    let csv = std::fs::read_to_string(dir.join("runs.csv")).expect("runs.csv");
    assert_eq!(csv.lines().filter(|l| l.contains(",no_plan,")).count(), 4);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Stand-in planners: each a shell script that misbehaves in one way.
#[cfg(unix)]
#[test]
fn crashes_hangs_and_garbage_are_recorded_as_such() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch("misbehaving");
    // Finds the --report argument, as the real planner would.
    let report_arg = r#"while [ $# -gt 0 ]; do [ "$1" = --report ] && report=$2; shift; done"#;
    let cases: [(&str, String, Outcome, &str); 7] = [
        (
            "segfault",
            "kill -SEGV $$".into(),
            Outcome::Crashed,
            "signal 11",
        ),
        (
            "exit7",
            "exit 7".into(),
            Outcome::Crashed,
            "unexpected exit code 7",
        ),
        (
            "panic",
            "printf \"thread 'main' (4242) panicked at src/x.rs:1:2:\\nindex out of bounds\\n\" >&2\nexit 101"
                .into(),
            Outcome::Crashed,
            "exit code 101 (panicked at src/x.rs:1:2: index out of bounds)",
        ),
        ("hang", "exec sleep 30".into(), Outcome::Hung, "killed"),
        (
            "garbage",
            format!("{report_arg}\necho 'not json' > \"$report\"\nexit 0"),
            Outcome::Crashed,
            "unreadable report",
        ),
        (
            "noreport",
            "echo 'error: out of luck' >&2\nexit 1".into(),
            Outcome::NoPlan,
            "without a report: error: out of luck",
        ),
        (
            // Exit 0 means solved and valid: a report saying otherwise is a bug.
            "liar",
            format!(
                "{report_arg}\ncat > \"$report\" <<EOF\n{{\"format\": \"hcsp-run/1\", \"seed\": 5, \
                 \"variant\": \"full\", \"schedule\": \"async\", \"solved\": false, \"valid\": false, \
                 \"planning_time_s\": 0.1, \"step_times_s\": [0.1, 0, 0, 0], \"backtracks\": 0, \
                 \"makespan_s\": null, \"makespan_steps\": null, \"error\": \"none\", \"error_step\": 1, \
                 \"steps123_digest\": null}}\nEOF\nexit 0"
            ),
            Outcome::Crashed,
            "contradicts the report",
        ),
    ];
    for (name, body, outcome, says) in cases {
        let script = dir.join(format!("{name}.sh"));
        std::fs::write(&script, format!("#!/bin/sh\n{body}\n")).expect("script");
        std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).expect("chmod");
        let mut p = planner(script, "fixtures/single.ron", 0.2, dir.join(name));
        p.kill_margin_s = 0.3;
        let spec = RunSpec {
            variant: Variant::Full,
            schedule: Schedule::Async,
            seed: 5,
            team: None,
        };
        let r = run_all(&p, &[spec], 1, ProgressMode::Quiet);
        assert_eq!(r.len(), 1, "{name}: recorded");
        let r = &r[0];
        assert_eq!(r.outcome, outcome, "{name}: {r:?}");
        let error = r.error.as_deref().unwrap_or("");
        assert!(
            error.contains(says),
            "{name}: {error:?} should say {says:?}"
        );
        assert!(!r.solved && r.makespan_steps.is_none(), "{name}");
        if name == "hang" {
            assert!(r.wall_time_s < 5.0, "killed soon after limit + margin");
        }
    }
    // The table counts them all.
    let records: Vec<Record> = ["hang", "segfault"]
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let mut p = planner(
                dir.join(format!("{name}.sh")),
                "fixtures/single.ron",
                0.2,
                dir.join("t"),
            );
            p.kill_margin_s = 0.3;
            p.run(RunSpec {
                variant: Variant::Full,
                schedule: Schedule::Async,
                seed: i as u64 + 1,
                team: None,
            })
        })
        .collect();
    let table = table::ablation(&meta(Kind::Ablation, "x", vec![1, 2], 0.2), &records);
    assert!(table.contains("| full | 0/2 |"), "{table}");
    assert!(table.contains("1 hung, 1 crashed"), "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn shards_and_their_parsing() {
    assert_eq!(parse_shard("2/8"), Ok((2, 8)));
    assert!(parse_shard("0/8").is_err());
    assert!(parse_shard("9/8").is_err());
    assert!(parse_shard("2").is_err());
    assert_eq!(shard_seeds(10, Some((2, 4))), vec![2, 6, 10]);
    // The shards of 1..=25 partition it.
    let mut all: Vec<u64> = (1..=4)
        .flat_map(|k| shard_seeds(25, Some((k, 4))))
        .collect();
    all.sort_unstable();
    assert_eq!(all, (1..=25).collect::<Vec<_>>());
}

#[test]
fn team_lists_and_ranges() {
    let teams = |s: &str| parse_teams(s).map(|t| t.0);
    assert_eq!(teams("2,4,6,8,10"), Ok(vec![2, 4, 6, 8, 10]));
    assert_eq!(
        teams("2..10"),
        Ok((2..=10).collect()),
        "ranges are inclusive"
    );
    assert_eq!(teams("2..=4"), Ok(vec![2, 3, 4]));
    assert_eq!(
        teams("8, 2-4,3"),
        Ok(vec![2, 3, 4, 8]),
        "sorted, no repeats"
    );
    assert!(teams("0,2").is_err());
    assert!(teams("5..2").is_err());
    assert!(teams("two").is_err());
    assert!(teams("").is_err());
    assert!(teams("2..99").is_err());
}

/// A solved scale record of `n` robots with makespan `m` and lower bound `lb` (steps).
fn scale_record(n: u32, seed: u64, outcome: Outcome, m: u64, lb: Option<u64>) -> Record {
    let solved = outcome == Outcome::Solved;
    Record {
        seed,
        team_size: Some(n),
        variant: Variant::Full,
        schedule: Schedule::Async,
        outcome,
        solved,
        valid: solved,
        planning_time_s: Some(if solved { 10.0 * f64::from(n) } else { 120.0 }),
        step_times_s: Some([0.0, 1.0, 2.0, 7.0]),
        wall_time_s: 11.0,
        backtracks: Some(2),
        makespan_s: solved.then_some(m as f64 / 240.0),
        makespan_steps: solved.then_some(m),
        makespan_lower_bound_s: lb.filter(|_| solved).map(|b| b as f64 / 240.0),
        makespan_lower_bound_steps: lb.filter(|_| solved),
        error: (!solved).then(|| "time limit of 120 s reached in Step 4".to_string()),
        error_step: (!solved).then_some(4),
        steps123_digest: None,
        exit_code: Some(if solved { 0 } else { 1 }),
        signal: None,
        robots: vec![],
        actions: vec![],
        improvement: vec![],
        task_planning_s: None,
        task_plans_tried: None,
        paired: None,
    }
}

#[test]
fn scale_table_rows_per_team_size_with_the_lower_bound_ratio() {
    let mut m = meta(
        Kind::Scale,
        "target/experiments/scale/problems/scale{N}.ron",
        vec![1, 2, 3],
        120.0,
    );
    m.problems = [(2, 4, 8, 0), (6, 12, 28, 2)]
        .iter()
        .map(|&(robots, objects, actions, orderings)| Generated {
            robots,
            objects,
            actions,
            orderings,
            file: format!("target/experiments/scale/problems/scale{robots}.ron"),
            command: String::new(),
        })
        .collect();
    let records = vec![
        // 2 robots: all solved, ratios 1.2, 1.5 and 1.8: mean 1.5, sd 0.3.
        scale_record(2, 1, Outcome::Solved, 1200, Some(1000)),
        scale_record(2, 2, Outcome::Solved, 1500, Some(1000)),
        scale_record(2, 3, Outcome::Solved, 1800, Some(1000)),
        // 6 robots: one solved without a lower bound, two at the limit.
        scale_record(6, 1, Outcome::Solved, 6000, None),
        scale_record(6, 2, Outcome::NoPlan, 0, None),
        scale_record(6, 3, Outcome::NoPlan, 0, None),
    ];
    let table = table::scale(&m, &records);
    let row = |n: &str| {
        table
            .lines()
            .find(|l| l.starts_with(&format!("| {n} |")))
            .unwrap_or_else(|| panic!("no row for {n}: {table}"))
            .to_string()
    };
    let two = row("2");
    assert!(
        two.starts_with("| 2 | 4 | 8 | 0 | 3/3 | 100 % (44–100 %) | 20.00 ± 0.00 |"),
        "{two}"
    );
    assert!(two.contains("| 1500.0 ± 745.2 |"), "{two}");
    assert!(two.contains("| 1.500 ± 0.300 |"), "{two}");
    let six = row("6");
    assert!(
        six.starts_with("| 6 | 12 | 28 | 2 | 1/3 | 33 % (6–79 %) | 60.00 (n = 1) |"),
        "{six}"
    );
    assert!(
        six.contains("| — | 2.0 | 2 no plan (2 at the time limit) |"),
        "{six}"
    );
    assert!(table.contains("Outcomes of all 6 runs: 4 solved, 2 no plan (2 at the time limit)."));

    // The makespan table's new column: the same ratio, and "—" without bounds.
    let mut runs = records.clone();
    for r in &mut runs {
        r.team_size = None;
    }
    let ms = table::makespan(&meta(Kind::Makespan, "x", vec![1, 2, 3], 120.0), &runs[..3]);
    assert!(ms.contains("makespan ÷ lower bound, mean ± sd"), "{ms}");
    assert!(ms.contains("| 1.500 ± 0.300 |"), "{ms}");
    let ms = table::makespan(&meta(Kind::Makespan, "x", vec![1], 120.0), &runs[3..4]);
    assert!(ms.contains("| 25.00 | — |"), "{ms}");

    // The plots are written, also when nothing reports a lower bound.
    let dir = scratch("scale-table");
    let svgs = plots::scale(&m, &records[3..], &dir).expect("plots");
    assert_eq!(svgs.len(), 4);
    for svg in svgs {
        assert!(svg.is_file(), "{}", svg.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `cargo xtask scale --robots 1,2 --seeds 1` on the dev planner: problems
/// generated, every run recorded with its team size, the files written.
#[test]
fn scale_runs_generated_problems_end_to_end() {
    let dir = scratch("scale");
    let args = ScaleArgs {
        robots: parse_teams("1,2").expect("teams"),
        seeds: 1,
        time_limit: 60.0,
        jobs: Some(2),
        gen_seed: 1,
        shard: None,
        out: Some(dir.clone()),
        refine: Some(refine_bin()),
        kill_margin: 15.0,
    };
    scale(&args).expect("scale");
    for f in [
        "problems/scale1.ron",
        "problems/scale2.ron",
        "table.md",
        "runs.csv",
        "scale_success.svg",
    ] {
        assert!(dir.join(f).is_file(), "{f} written");
    }
    let records = record::read_json(&dir.join("runs.json")).expect("runs.json");
    let teams: Vec<Option<u32>> = records.iter().map(|r| r.team_size).collect();
    assert_eq!(teams, vec![Some(1), Some(2)], "sorted by team size");
    for r in &records {
        assert_eq!(r.outcome, Outcome::Solved, "{r:?}");
        assert_eq!(r.robots.len(), r.team_size.unwrap_or(0) as usize);
    }
    let m: Meta = serde_json::from_str(
        &std::fs::read_to_string(dir.join("experiment.json")).expect("experiment.json"),
    )
    .expect("meta");
    assert_eq!(m.problems.len(), 2);
    assert!(
        m.problems[1]
            .command
            .starts_with("cargo xtask gen --robots 2 --objects 4 --seed 1 --out ")
    );
    let table = std::fs::read_to_string(dir.join("table.md")).expect("table.md");
    assert!(table.contains("| 1 | 2 | 4 | 0 | 1/1 |"), "{table}");
    assert!(table.contains("| 2 | 4 | 8 | 0 | 1/1 |"), "{table}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every team size the scale experiment may ask for gives a problem the
/// planner's own loader accepts (robot models, s0 collision-free).
#[test]
fn generated_problems_pass_refine_inspect() {
    let dir = scratch("inspect");
    for n in 1..=12 {
        for seed in [1, 2] {
            let file = dir.join(format!("scale{n}-{seed}.ron"));
            let spec = generator::Spec::new(n, None, seed).expect("spec");
            generator::write(&spec, &file).expect("write");
            let out = std::process::Command::new(refine_bin())
                .arg("inspect")
                .arg(&file)
                .output()
                .expect("refine inspect");
            assert!(
                out.status.success(),
                "{n} robots, seed {seed}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
            let text = String::from_utf8_lossy(&out.stdout);
            assert!(text.contains("initial state: collision-free"), "{text}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// `makespan --improve`: each run's curve recorded from its report (the first plan's run
/// first, the best makespan never rising), the improvement table and its plot.
#[test]
fn improvement_runs_are_recorded_with_their_curve_tabled_and_plotted() {
    let dir = scratch("improve");
    let problem = "fixtures/single.ron";
    let kind = Kind::Makespan;
    let mut p = planner(refine_bin(), problem, 30.0, dir.clone());
    p.improve_s = 1.0;
    let records = run_all(&p, &specs(kind, &[1]), 2, ProgressMode::Quiet);
    assert_eq!(records.len(), 2);
    for r in &records {
        assert_eq!(r.outcome, Outcome::Solved, "{r:?}");
        let curve = &r.improvement;
        assert!(curve.len() >= 2, "single.ron's rounds are quick: {curve:?}");
        assert!(r.completed_rounds().is_some_and(|n| n >= 1), "{curve:?}");
        let best: Vec<f64> = curve.iter().filter_map(|p| p.best_makespan_s).collect();
        assert_eq!(best.len(), curve.len());
        assert!(best.windows(2).all(|w| w[1] <= w[0]), "{best:?}");
        assert_eq!(best.last().copied(), r.makespan_s);
        assert!(r.first_makespan_s() >= r.makespan_s);
    }
    let mut m = meta(kind, problem, vec![1], 30.0);
    m.improve_s = 1.0;
    let table = table::makespan(&m, &records);
    assert!(
        table.contains("### Anytime improvement (`--improve 1`)"),
        "{table}"
    );
    let row = table
        .lines()
        .rfind(|l| l.starts_with("| async | 1 |"))
        .unwrap_or_else(|| panic!("no improvement row: {table}"));
    let first = records[0]
        .first_makespan_s()
        .map(hcsp_core::seconds_to_steps);
    assert!(
        row.contains(&format!("| {}.0 (n = 1) |", first.unwrap_or(0))),
        "{row}"
    );
    let svgs = plots::makespan(&m, &records, &dir).expect("plots");
    assert!(
        svgs.iter().any(|p| p.ends_with("improvement.svg")),
        "{svgs:?}"
    );
    // Without --improve there is neither the section nor the plot.
    let plain: Vec<Record> = records
        .iter()
        .map(|r| Record {
            improvement: vec![],
            ..r.clone()
        })
        .collect();
    assert!(!table::makespan(&meta(kind, problem, vec![1], 30.0), &plain).contains("Anytime"));
    let svgs = plots::makespan(&m, &plain, &dir).expect("plots");
    assert!(!svgs.iter().any(|p| p.ends_with("improvement.svg")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `cargo xtask goal` end to end on single.ron against the same world stated as a goal ("the
/// box on table b"), two seeds: both solve, the planned runs record their task planning, and
/// the table pairs them.
#[test]
fn goal_compares_the_planned_task_plan_with_the_hand_written_one() {
    let root = workspace_root();
    let dir = std::env::temp_dir().join(format!("xtask-goal-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let hand = root.join("fixtures/single.ron");
    let src = std::fs::read_to_string(&hand).expect("single.ron");
    let model = root.join("fixtures/robots/mobile_panda.urdf");
    let start = src.find("    plan: (").expect("single.ron's plan");
    let goal_src = format!(
        "{}    goal: (objects: [(object: \"box\", regions: [\"b\"])]),\n)\n",
        &src[..start]
    )
    .replace(
        "\"robots/mobile_panda.urdf\"",
        &format!("{:?}", model.display().to_string()),
    );
    let goal = dir.join("single_goal.ron");
    std::fs::write(&goal, goal_src).expect("write the goal");
    let out = dir.join("out");
    let args = goal::GoalArgs {
        seeds: 2,
        time_limit: 60.0,
        jobs: Some(2),
        goal: goal.clone(),
        hand,
        out: Some(out.clone()),
        refine: Some(refine_bin()),
        kill_margin: DEFAULT_KILL_MARGIN_S,
    };
    goal::run(&args).expect("the experiment runs");
    let table = std::fs::read_to_string(out.join("table.md")).expect("table.md");
    assert!(table.contains("| hand-written | 2/2 |"), "{table}");
    assert!(table.contains("| planned | 2/2 |"), "{table}");
    assert!(table.contains("ratio of means"), "{table}");
    let planned = record::read_json(&out.join("planned/runs.json")).expect("planned runs");
    assert!(
        planned
            .iter()
            .all(|r| r.task_planning_s.is_some() && r.task_plans_tried == Some(1))
    );
    let hand = record::read_json(&out.join("hand/runs.json")).expect("hand runs");
    assert!(hand.iter().all(|r| r.task_planning_s.is_none()));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn paired_sync_runs_carry_async_on_their_values_and_the_table_shows_the_pairs() {
    let dir = scratch("paired");
    let kind = Kind::Makespan;
    let problem = "fixtures/single.ron";
    let planner = Planner {
        paired: true,
        ..planner(refine_bin(), problem, 30.0, dir.clone())
    };
    let records = run_all(&planner, &specs(kind, &[1, 2]), 2, ProgressMode::Quiet);
    assert_eq!(records.len(), 4);
    for r in &records {
        assert_eq!(r.outcome, Outcome::Solved, "{r:?}");
        match r.schedule {
            // Only the synchronous runs are paired, with the asynchronous Step 4.
            Schedule::Async => assert_eq!(r.paired, None),
            Schedule::Sync => {
                let p = r.paired.as_ref().expect("--paired was passed");
                assert_eq!(p.schedule, "async");
                // One robot: nobody to wait for, the same plan length.
                assert_eq!(p.makespan_steps, r.makespan_steps);
            }
        }
    }
    let text = table::makespan(&meta(kind, problem, vec![1, 2], 30.0), &records);
    assert!(text.contains("**Truly paired by construction**"), "{text}");
    assert!(text.contains("| per-seed ratio | 2 | 1.000"), "{text}");
    // Without the pairs, no such section.
    let plain: Vec<Record> = records
        .iter()
        .map(|r| Record {
            paired: None,
            ..r.clone()
        })
        .collect();
    let text = table::makespan(&meta(kind, problem, vec![1, 2], 30.0), &plain);
    assert!(!text.contains("Truly paired by construction"), "{text}");
    std::fs::remove_dir_all(&dir).ok();
}
