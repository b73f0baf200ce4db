//! The `refine` binary: exit codes and output of `refine inspect`.

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::path::{Path, PathBuf};
use std::process::Command;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

fn refine(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_refine"))
        .args(args)
        .output()
        .expect("refine runs")
}

#[test]
fn inspect_summarises_fig1_and_exits_0() {
    let out = refine(&["inspect".as_ref(), fixture("fig1.ron").as_os_str()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("fig1: 3 robots, 16 fixed objects, 4 regions, 4 movable objects, 16 abstract actions, 4 orderings"), "{stdout}");
    assert!(
        stdout.contains("m1   w1 → w3 (r1 actions 0–1) → w4 (r2 actions 0–1)"),
        "{stdout}"
    );
    assert!(stdout.contains("motion problems: 48"), "{stdout}");
    assert!(stdout.contains("initial state: collision-free"), "{stdout}");
}

#[test]
fn inspect_of_a_bad_file_exits_2_naming_file_and_item() {
    let dir = std::env::temp_dir().join(format!("refine-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bad = dir.join("bad.ron");
    let src = std::fs::read_to_string(fixture("single.ron")).expect("fixture");
    std::fs::write(&bad, src.replace("region: \"a\")", "region: \"nowhere\")")).expect("write");
    let out = refine(&["inspect".as_ref(), bad.as_os_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.ron")
            && stderr.contains("movable object \"box\"")
            && stderr.contains("\"nowhere\""),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inspect_of_a_missing_file_exits_2() {
    let out = refine(&["inspect".as_ref(), "no/such/problem.ron".as_ref()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/problem.ron"));
}

mod hand_plans;

#[test]
fn validate_accepts_a_valid_plan_and_lists_the_violations_of_a_broken_one() {
    let dir = std::env::temp_dir().join(format!("refine-cli-validate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let single = hand_plans::single([0.0, 0.0]);
    let good = dir.join("good.ron");
    refine::export::write_plan_ron(&single.plan, &good).expect("write");
    let out = refine(&[
        "validate".as_ref(),
        fixture("single.ron").as_os_str(),
        good.as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );

    // Drive 0.2 m further towards table "a" than the plan's stop there: the
    // base's front (0.3 m from its centre) ends 0.15 m inside the table.
    let mut broken = single.plan.clone();
    broken.trajectories[0].waypoints[1].q.base.x -= 0.2;
    let report = refine::validate::validate(&single.scenario, &broken);
    assert!(
        report
            .violations
            .iter()
            .any(|v| v.to_string().contains("\"table_a\"")),
        "{report}"
    );
    let bad = dir.join("bad.ron");
    refine::export::write_plan_ron(&broken, &bad).expect("write");
    let out = refine(&[
        "validate".as_ref(),
        fixture("single.ron").as_os_str(),
        bad.as_os_str(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    // The command lists every violation the validator finds in the plan it
    // read back from the file.
    for v in &report.violations {
        assert!(
            stdout.contains(&v.to_string()),
            "{v} missing from: {stdout}"
        );
    }

    // A plan file that is not a plan is bad input.
    let junk = dir.join("junk.ron");
    std::fs::write(&junk, "Plan(").expect("write");
    let out = refine(&[
        "validate".as_ref(),
        fixture("single.ron").as_os_str(),
        junk.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("junk.ron"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn solve_refuses_an_unusable_time_limit_as_bad_input() {
    for limit in ["0", "-3", "nan", "1e300"] {
        let out = refine(&[
            "solve".as_ref(),
            fixture("single.ron").as_os_str(),
            "--time-limit".as_ref(),
            limit.as_ref(),
        ]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "--time-limit {limit}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("time-limit"), "{limit}: {stderr}");
    }
}

#[test]
fn solve_writes_a_run_record_whether_or_not_it_finds_a_plan() {
    let dir = std::env::temp_dir().join(format!("refine-cli-report-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let solved = dir.join("solved.json");
    let out = refine(&[
        "solve".as_ref(),
        fixture("single.ron").as_os_str(),
        "--report".as_ref(),
        solved.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&solved).expect("record")).expect("json");
    assert_eq!(record["format"], "hcsp-run/1");
    assert_eq!(record["solved"], true);
    assert_eq!(record["valid"], true);
    assert_eq!(record["variant"], "full");
    assert_eq!(record["schedule"], "async");
    assert_eq!(record["error"], serde_json::Value::Null);
    assert_eq!(record["step_times_s"].as_array().map(Vec::len), Some(4));
    assert_eq!(record["actions"].as_array().map(Vec::len), Some(2));
    let steps = record["makespan_steps"]
        .as_u64()
        .expect("makespan in steps");
    let seconds = record["makespan_s"].as_f64().expect("makespan in seconds");
    assert_eq!(steps, (seconds * 240.0).ceil() as u64);
    assert_eq!(record["steps123_digest"].as_str().map(str::len), Some(16));

    // A run that finds nothing still leaves its record, naming the step.
    let failed = dir.join("failed.json");
    let out = refine(&[
        "solve".as_ref(),
        fixture("fig1.ron").as_os_str(),
        "--time-limit".as_ref(),
        "0.05".as_ref(),
        "--report".as_ref(),
        failed.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(1));
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&failed).expect("record")).expect("json");
    assert_eq!(record["solved"], false);
    assert_eq!(record["makespan_steps"], serde_json::Value::Null);
    let error = record["error"].as_str().expect("an error");
    assert!(error.contains("time limit"), "{error}");
    assert!((1..=4).contains(&record["error_step"].as_u64().expect("a step")));
    std::fs::remove_dir_all(&dir).ok();
}

/// Ctrl-C (SIGINT) stops `refine solve` where it checks its time limit: exit 130, the
/// summary says where it stopped, and `--report` records the run (MERGE 1–3 on Fig. 1 would
/// run to its 120 s limit).
#[cfg(unix)]
#[test]
#[ignore = "timing: run serially by .ci/run (cargo test ... -- --ignored --test-threads=1)"]
fn timing_ctrl_c_stops_a_solve_with_exit_130_and_its_record() {
    use std::time::{Duration, Instant};
    let dir = std::env::temp_dir().join(format!("refine-cli-stop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let report = dir.join("stopped.json");
    let mut child = Command::new(env!("CARGO_BIN_EXE_refine"))
        .args(["solve".as_ref(), fixture("fig1.ron").as_os_str()])
        .args(["--variant", "merge123", "--time-limit", "120", "--quiet"])
        .arg("--report")
        .arg(&report)
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("refine runs");
    std::thread::sleep(Duration::from_millis(1500));
    let sent = Instant::now();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(kill.success());
    let out = loop {
        if let Some(status) = child.try_wait().expect("wait") {
            break status;
        }
        if sent.elapsed() > Duration::from_secs(10) {
            child.kill().ok();
            panic!("still running 10 s after Ctrl-C");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let lag = sent.elapsed();
    let mut stdout = String::new();
    std::io::Read::read_to_string(&mut child.stdout.take().expect("stdout"), &mut stdout)
        .expect("stdout");
    assert_eq!(out.code(), Some(130), "{stdout}");
    assert!(lag < Duration::from_secs(2), "stopped {lag:?} after Ctrl-C");
    assert!(
        stdout.contains("no plan (seed 1, merge123 variant): stopped during Step"),
        "{stdout}"
    );
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("record")).expect("json");
    assert_eq!(record["solved"], false);
    let error = record["error"].as_str().expect("an error");
    assert!(error.starts_with("stopped during Step"), "{error}");
    std::fs::remove_dir_all(&dir).ok();
}

// ---- issue 22: outputs never clobber inputs or each other, and the record tells the truth

/// A fresh folder with a copy of single.ron and its robot model.
fn sandbox(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("refine-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("robots")).expect("temp dir");
    std::fs::copy(fixture("single.ron"), dir.join("single.ron")).expect("copy");
    std::fs::copy(
        fixture("robots/mobile_panda.urdf"),
        dir.join("robots/mobile_panda.urdf"),
    )
    .expect("copy");
    dir
}

#[test]
fn solve_refuses_an_output_that_is_an_input_or_another_output() {
    let dir = sandbox("clobber");
    let problem = dir.join("single.ron");
    let before = std::fs::read(&problem).expect("problem");
    #[cfg(unix)]
    std::os::unix::fs::symlink(&problem, dir.join("link.ron")).expect("symlink");
    let dot = dir.join(".").join("single.ron");
    let plan = dir.join("plan.ron");
    let cases: Vec<(&str, PathBuf, &str, PathBuf, &str)> = vec![
        (
            "--out",
            problem.clone(),
            "--report",
            dir.join("r.json"),
            "the problem file",
        ),
        (
            "--json",
            dot,
            "--report",
            dir.join("r.json"),
            "the problem file",
        ),
        (
            "--report",
            dir.join("link.ron"),
            "--out",
            dir.join("p.ron"),
            "the problem file",
        ),
        (
            "--out",
            dir.join("robots/mobile_panda.urdf"),
            "--report",
            dir.join("r.json"),
            "robot \"r1\"'s model",
        ),
        (
            "--json",
            plan.clone(),
            "--out",
            plan.clone(),
            "the same file as --out",
        ),
        (
            "--out",
            dir.join("nowhere/plan.ron"),
            "--report",
            dir.join("r.json"),
            "cannot be used",
        ),
    ];
    for (first, a, second, b, expected) in cases {
        // The refused option is the later one when two outputs clash.
        let (args, expect_option) = if expected.starts_with("the same file") {
            (
                vec![
                    second,
                    b.to_str().expect("utf-8 path"),
                    first,
                    a.to_str().expect("utf-8 path"),
                ],
                first,
            )
        } else {
            (
                vec![
                    first,
                    a.to_str().expect("utf-8 path"),
                    second,
                    b.to_str().expect("utf-8 path"),
                ],
                first,
            )
        };
        let mut argv: Vec<&std::ffi::OsStr> = vec!["solve".as_ref(), problem.as_os_str()];
        argv.extend(args.iter().map(|s| -> &std::ffi::OsStr { s.as_ref() }));
        let out = refine(&argv);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(expect_option) && stderr.contains(expected),
            "{args:?}: {stderr}"
        );
        assert!(
            !stderr.contains("Step 1"),
            "refused before planning: {stderr}"
        );
    }
    assert_eq!(
        std::fs::read(&problem).expect("problem"),
        before,
        "the problem is intact"
    );
    assert!(!dir.join("r.json").exists() && !plan.exists());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_run_record_says_when_an_output_could_not_be_written() {
    // /proc accepts no new files, even from root, and passes the up-front check
    // (its folder exists): the write itself fails, after planning.
    let dir = sandbox("record");
    let report = dir.join("run.json");
    let out = refine(&[
        "solve".as_ref(),
        dir.join("single.ron").as_os_str(),
        "--out".as_ref(),
        "/proc/refine-cannot-write-here.ron".as_ref(),
        "--report".as_ref(),
        report.as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).expect("record")).expect("json");
    let error = record["error"]
        .as_str()
        .expect("the record names the failure");
    assert!(error.contains("--out not written"), "{error}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn inspect_escapes_names_in_its_summary() {
    let dir = sandbox("escape");
    let problem = dir.join("single.ron");
    let src = std::fs::read_to_string(&problem).expect("problem");
    std::fs::write(
        &problem,
        src.replace("name: \"r1\"", "name: \"\\u{1b}[2J\\rerror: fake\"")
            .replace("robot: \"r1\"", "robot: \"\\u{1b}[2J\\rerror: fake\""),
    )
    .expect("write");
    let out = refine(&["inspect".as_ref(), problem.as_os_str()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !stdout.contains('\u{1b}') && !stdout.contains('\r'),
        "{stdout:?}"
    );
    assert!(stdout.contains("\\u{1b}[2J\\rerror: fake"), "{stdout}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn validate_refuses_plan_files_looser_than_problem_files() {
    let dir = sandbox("strict");
    let problem = dir.join("single.ron");
    let plan = dir.join("plan.ron");
    let out = refine(&[
        "solve".as_ref(),
        problem.as_os_str(),
        "--out".as_ref(),
        plan.as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&plan).expect("plan");
    assert!(text.contains("added_orderings: [],"), "{text}");
    let edits = [
        ("seed:", "colour: \"red\",\n    seed:", "colour"),
        (
            "added_orderings: [],",
            "added_orderings: [(before: 0, after: 0)],",
            "before itself",
        ),
    ];
    for (from, to, expected) in edits {
        std::fs::write(&plan, text.replacen(from, to, 1)).expect("write");
        let out = refine(&["validate".as_ref(), problem.as_os_str(), plan.as_os_str()]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{to}: {stderr}");
        assert!(
            stderr.contains(expected) && stderr.contains("plan.ron"),
            "{stderr}"
        );
    }
    let out = refine(&[
        "validate".as_ref(),
        problem.as_os_str(),
        "/dev/zero".as_ref(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("not a regular file"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

// ---- issue 15: what a user trips over

/// Solves the sandbox's single.ron quietly into `dir/plan.ron` and returns that path.
fn solved_single(dir: &Path) -> PathBuf {
    let plan = dir.join("plan.ron");
    let out = refine(&[
        "solve".as_ref(),
        dir.join("single.ron").as_os_str(),
        "--out".as_ref(),
        plan.as_os_str(),
        "-q".as_ref(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    plan
}

#[test]
fn the_schedule_is_printed_as_the_cli_spells_it_and_either_case_is_accepted() {
    let dir = sandbox("schedule");
    let out = refine(&[
        "solve".as_ref(),
        dir.join("single.ron").as_os_str(),
        "--schedule".as_ref(),
        "ASYNC".as_ref(),
        "--variant".as_ref(),
        "Full".as_ref(),
        "--quiet".as_ref(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(
        stdout.contains("(seed 1, full variant, async schedule)"),
        "{stdout}"
    );
    // Quiet: no progress on stderr.
    assert!(
        out.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn help_documents_the_exit_codes() {
    let out = refine(&["--help".as_ref()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0));
    for line in [
        "Exit codes:",
        "  0  success",
        "  1  no plan",
        "  2  bad input",
    ] {
        assert!(stdout.contains(line), "{line:?} missing from {stdout}");
    }
}

#[test]
fn a_plan_for_another_problem_is_bad_input() {
    let dir = sandbox("other-problem");
    let plan = solved_single(&dir);
    let out = refine(&[
        "validate".as_ref(),
        fixture("fig1.ron").as_os_str(),
        plan.as_os_str(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("plan.ron: the plan is for problem \"single\", not \"fig1\""),
        "{stderr}"
    );
    assert!(out.stdout.is_empty(), "no violations listed");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn counts_of_one_are_singular() {
    let out = refine(&["inspect".as_ref(), fixture("single.ron").as_os_str()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.starts_with(
            "single: 1 robot, 6 fixed objects, 2 regions, 1 movable object, 2 abstract actions, 0 orderings"
        ),
        "{stdout}"
    );
    assert!(
        stdout.contains("(1 robot at their starts, 1 object at their initial poses)"),
        "{stdout}"
    );
    assert_eq!(
        refine::counted(1, "roadmap vertex", "roadmap vertices"),
        "1 roadmap vertex"
    );
    assert_eq!(refine::counted(2, "failure", "failures"), "2 failures");
}

#[test]
fn progress_goes_on_through_backtracking_and_the_error_names_the_real_cause() {
    // Table b lies 0.84 m beyond the base's reach of x ≤ 0.46: every placement there is
    // discarded by Step 2 (Kin), 600 backtracks.
    let dir = sandbox("backtracks");
    let problem = dir.join("single.ron");
    let text = std::fs::read_to_string(&problem).expect("read");
    std::fs::write(
        &problem,
        text.replace(
            "start: (base: (0.0, -1.5, 1.5708))",
            "start: (base: (-1.0, -1.5, 1.5708))",
        )
        .replace("x: (-2.6, 2.6)", "x: (-2.6, 0.46)"),
    )
    .expect("write");
    let out = refine(&["solve".as_ref(), problem.as_os_str()]);
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    // Not a terminal: a plain line per 100 backtracks.
    for n in [100, 200, 600] {
        let line = format!("{n} backtracks (Kin {n});");
        assert!(stderr.contains(&line), "{line:?} missing from {stderr}");
    }
    assert!(
        stdout
            .contains("Kin at r1 action 1 (transfer box from a to b): 600 of 600 Step-2 failures"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_model_without_moving_joints_is_named_without_a_dangling_colon() {
    let dir = sandbox("no-joints");
    std::fs::write(
        dir.join("robots/mobile_panda.urdf"),
        "<robot name=\"x\"><link name=\"a\"/></robot>",
    )
    .expect("write");
    let out = refine(&["inspect".as_ref(), dir.join("single.ron").as_os_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.trim_end().ends_with("found 0: none"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

// ---- issue 17: problems in JSON

#[test]
fn a_problem_converted_to_json_inspects_and_solves_as_the_ron_file_does() {
    let dir = sandbox("json");
    let (ron, json, back) = (
        dir.join("single.ron"),
        dir.join("single.json"),
        dir.join("back.ron"),
    );
    let out = refine(&["convert".as_ref(), ron.as_os_str(), json.as_os_str()]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&json).expect("written");
    assert!(
        text.trim_start().starts_with('{') && text.contains("\"name\": \"single\""),
        "{text}"
    );
    let inspect = |p: &Path| refine(&["inspect".as_ref(), p.as_os_str()]).stdout;
    assert_eq!(inspect(&json), inspect(&ron));
    // Solved alike: the same summary line, to the planning time.
    let solve = |p: &Path| {
        let out = refine(&["solve".as_ref(), p.as_os_str(), "-q".as_ref()]);
        assert_eq!(out.status.code(), Some(0));
        let stdout = String::from_utf8_lossy(&out.stdout).to_string();
        let first = stdout.lines().next().unwrap_or_default().to_string();
        first[..first.find("; planned in").expect("summary")].to_string()
    };
    assert_eq!(solve(&json), solve(&ron));
    // And back to RON: the same problem again.
    let out = refine(&["convert".as_ref(), json.as_os_str(), back.as_os_str()]);
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(inspect(&back), inspect(&ron));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn convert_refuses_bad_input_and_its_own_input_as_output() {
    let dir = sandbox("convert-bad");
    let ron = dir.join("single.ron");
    let out = refine(&["convert".as_ref(), ron.as_os_str(), ron.as_os_str()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!out.stderr.is_empty());
    let json = dir.join("bad.json");
    std::fs::write(&json, "{\"name\": \"x\",\n  \"robots\": [,]}").expect("write");
    let out = refine(&["inspect".as_ref(), json.as_os_str()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("bad.json") && stderr.contains(":2:"),
        "{stderr}"
    );
    let out = refine(&[
        "convert".as_ref(),
        json.as_os_str(),
        dir.join("x.ron").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!dir.join("x.ron").exists(), "nothing written");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_plan_file_without_stats_validates_and_a_broken_one_names_line_and_column() {
    let dir = sandbox("no-stats");
    let plan = solved_single(&dir);
    let text = std::fs::read_to_string(&plan).expect("plan");
    let cut = text.find("    stats: (").expect("a stats field");
    let end = text.rfind(')').expect("the plan's close");
    let without = format!("{}{}", &text[..cut], &text[end..]);
    let bare = dir.join("bare.ron");
    std::fs::write(&bare, &without).expect("write");
    let out = refine(&[
        "validate".as_ref(),
        dir.join("single.ron").as_os_str(),
        bare.as_os_str(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.starts_with("valid: no violation"), "{stdout}");
    // A syntax error: file, line and column.
    let broken = dir.join("broken.ron");
    std::fs::write(&broken, without.replacen("seed:", "seed::", 1)).expect("write");
    let out = refine(&[
        "validate".as_ref(),
        dir.join("single.ron").as_os_str(),
        broken.as_os_str(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("broken.ron: not a valid plan file: 3:"),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

// ---- issue 17: hcsp-plan/2 in and out

#[test]
fn a_json_plan_validates_and_a_broken_one_lists_its_violations() {
    let dir = sandbox("json-validate");
    let (json, dense) = (dir.join("plan.json"), dir.join("dense.json"));
    for (file, extra) in [(&json, None), (&dense, Some("--json-samples"))] {
        let problem = dir.join("single.ron");
        let mut args: Vec<&std::ffi::OsStr> = vec![
            "solve".as_ref(),
            problem.as_os_str(),
            "--json".as_ref(),
            file.as_os_str(),
            "-q".as_ref(),
        ];
        args.extend(extra.map(std::ffi::OsStr::new));
        let out = refine(&args);
        assert_eq!(
            out.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(doc["format"], "hcsp-plan/2");
    assert!(doc.get("samples").is_none() && doc.get("dt").is_none());
    let with: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&dense).unwrap()).unwrap();
    assert!(with["samples"].as_array().unwrap().len() > 1000);
    // Both validate: the samples are derived data and ignored.
    for file in [&json, &dense] {
        let out = refine(&[
            "validate".as_ref(),
            dir.join("single.ron").as_os_str(),
            file.as_os_str(),
        ]);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{stdout}");
        assert!(
            stdout.starts_with("valid: no violation (single)"),
            "{stdout}"
        );
    }
    // The placement moved 30 cm off the table: Contain (and Hold at the release) fail.
    let mut broken = doc.clone();
    let x = broken["actions"][1]["placement"]["xyz"][0]
        .as_f64()
        .unwrap();
    broken["actions"][1]["placement"]["xyz"][0] = serde_json::json!(x + 0.3);
    let file = dir.join("broken.json");
    std::fs::write(&file, serde_json::to_string(&broken).unwrap()).unwrap();
    let out = refine(&[
        "validate".as_ref(),
        dir.join("single.ron").as_os_str(),
        file.as_os_str(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("violation"), "{stdout}");
    // A document that does not fit is bad input, naming file and item.
    broken["robots"][0]["name"] = serde_json::json!("r7");
    std::fs::write(&file, serde_json::to_string(&broken).unwrap()).unwrap();
    let out = refine(&[
        "validate".as_ref(),
        dir.join("single.ron").as_os_str(),
        file.as_os_str(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("broken.json: robots[0].name: no robot \"r7\""),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn json_samples_needs_json_and_schema_prints_the_committed_schema() {
    let out = refine(&[
        "solve".as_ref(),
        fixture("single.ron").as_os_str(),
        "--json-samples".as_ref(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--json"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = refine(&["schema".as_ref()]);
    assert_eq!(out.status.code(), Some(0));
    let committed = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/hcsp-plan-2.schema.json"),
    )
    .unwrap();
    assert_eq!(out.stdout, committed);
}

/// `--improve-rounds`: every round in the record, the shortest plan kept, and the kept
/// round's seed gives that plan again on its own.
#[test]
fn improvement_keeps_the_shortest_round_and_its_seed_reproduces_it() {
    let dir = std::env::temp_dir().join(format!("refine-cli-improve-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let read = |path: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(path).expect("record")).expect("json")
    };
    let improved = dir.join("improved.json");
    let out = refine(&[
        "solve".as_ref(),
        fixture("single.ron").as_os_str(),
        "--improve-rounds".as_ref(),
        "3".as_ref(),
        "--report".as_ref(),
        improved.as_os_str(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "{stdout}");
    assert!(stdout.contains("improved over 3 rounds"), "{stdout}");
    let record = read(&improved);
    let rounds = record["improvement"].as_array().expect("rounds");
    assert_eq!(rounds.len(), 4, "{rounds:?}");
    let makespans: Vec<f64> = rounds
        .iter()
        .map(|r| {
            r["makespan_s"]
                .as_f64()
                .expect("every round of single.ron solves")
        })
        .collect();
    let shortest = makespans.iter().copied().fold(f64::INFINITY, f64::min);
    assert_eq!(record["makespan_s"].as_f64(), Some(shortest));
    // The curve is the running minimum, at increasing times.
    let mut best = f64::INFINITY;
    let mut at = 0.0;
    for (r, m) in rounds.iter().zip(&makespans) {
        best = best.min(*m);
        assert_eq!(r["best_makespan_s"].as_f64(), Some(best));
        let t = r["ended_at_s"].as_f64().expect("time");
        assert!(t >= at, "{rounds:?}");
        at = t;
    }
    assert_eq!(rounds[0]["seed"], 1);
    // The first round with the shortest makespan is the one kept; its seed alone gives it.
    let kept = rounds
        .iter()
        .zip(&makespans)
        .find(|(_, m)| **m == shortest)
        .map(|(r, _)| r["seed"].as_u64().expect("seed"))
        .expect("a kept round");
    let alone = dir.join("alone.json");
    let out = refine(&[
        "solve".as_ref(),
        fixture("single.ron").as_os_str(),
        "--seed".as_ref(),
        kept.to_string().as_ref(),
        "--report".as_ref(),
        alone.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(0));
    let alone = read(&alone);
    assert_eq!(alone["makespan_s"], record["makespan_s"]);
    assert_eq!(alone["steps123_digest"], record["steps123_digest"]);
    assert_eq!(alone["improvement"].as_array().map(Vec::len), Some(0));

    for bad in ["-1", "nan"] {
        let out = refine(&[
            "solve".as_ref(),
            fixture("single.ron").as_os_str(),
            "--improve".as_ref(),
            bad.as_ref(),
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--improve {bad}: {stderr}");
        assert!(stderr.contains("--improve"), "{stderr}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

// Goals: `refine solve` plans the task first; `refine plan-task` writes it.

/// `refine solve FIXTURE --quiet --report …`, which must succeed: its stdout and run record.
fn solve_goal_with_report(name: &str) -> (String, serde_json::Value) {
    let tag = name.trim_end_matches(".ron");
    let dir = std::env::temp_dir().join(format!("refine-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let report = dir.join("run.json");
    let out = refine(&[
        "solve".as_ref(),
        fixture(name).as_os_str(),
        "--quiet".as_ref(),
        "--report".as_ref(),
        report.as_os_str(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let record = serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    (stdout, record)
}

#[test]
fn solve_of_a_goal_plans_the_task_prints_it_and_records_it() {
    let (stdout, record) = solve_goal_with_report("fig1_goal.ron");
    assert!(
        stdout.starts_with("task plan 1 (estimated makespan"),
        "{stdout}"
    );
    assert!(
        stdout.contains("r1 action 1 (transfer m1 from w1 to w3)"),
        "{stdout}"
    );
    assert!(
        stdout.contains("fig1_goal: solved and validated"),
        "{stdout}"
    );
    let tried = record["task_plans"].as_array().unwrap();
    assert_eq!(tried.len(), 1, "{record}");
    assert_eq!(tried[0]["solved"], true);
    assert_eq!(tried[0]["plan"]["orderings"].as_array().unwrap().len(), 4);
    assert!(record["task_planning_s"].as_f64().unwrap() >= 0.0);
}

/// The feedback loop on a real failure (fixtures/feedback_goal.ron): the reachability test
/// says r1 reaches the bench, Step 2 cannot make r1 pick the box at its far end, r1 is banned
/// from the bench and the relay through the middle table solves.
#[test]
fn a_task_plan_step_2_cannot_refine_is_replaced_by_one_around_the_ban() {
    let (stdout, record) = solve_goal_with_report("feedback_goal.ron");
    assert!(
        stdout.contains(
            "task plan 1 not refined: Step 2 (transition configurations) found no solution: Kin"
        ) && stdout.contains("  planning the task again with r1 banned from bench")
            && stdout.contains("r2 action 1 (transfer box from bench to mid)")
            && stdout.contains("feedback_goal: solved and validated"),
        "{stdout}"
    );
    let tried = record["task_plans"].as_array().unwrap();
    assert_eq!(tried.len(), 2, "{record}");
    assert_eq!(tried[0]["solved"], false);
    assert_eq!(tried[0]["ban"], "r1 banned from bench");
    assert!(
        tried[0]["error"].as_str().unwrap().contains("Kin"),
        "{record}"
    );
    assert_eq!(tried[1]["solved"], true);
    // The relay: one ordering, r2's place on the middle table before r1's pick there.
    assert_eq!(tried[1]["plan"]["orderings"].as_array().unwrap().len(), 1);
    assert!(tried[1]["estimate_s"].as_f64() > tried[0]["estimate_s"].as_f64());
}

#[test]
fn plan_task_writes_a_problem_with_the_task_plan_that_loads() {
    // Written beside the fixture, so that the relative robot model paths still resolve.
    let written = fixture(&format!("plan-task-test-{}.ron", std::process::id()));
    let out = refine(&[
        "plan-task".as_ref(),
        fixture("fig1_goal.ron").as_os_str(),
        "--out".as_ref(),
        written.as_os_str(),
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("r1 reaches w1, w2, w3"), "{stdout}");
    let inspect = refine(&["inspect".as_ref(), written.as_os_str()]);
    let text = String::from_utf8_lossy(&inspect.stdout);
    std::fs::remove_file(&written).ok();
    assert_eq!(inspect.status.code(), Some(0), "{text}");
    assert!(text.contains("16 abstract actions, 4 orderings"), "{text}");
    assert!(
        text.contains("goal:") && text.contains("m1   in w4"),
        "{text}"
    );
    // A file that already gives a plan is not a goal to plan.
    let again = refine(&["plan-task".as_ref(), fixture("fig1.ron").as_os_str()]);
    assert_eq!(again.status.code(), Some(2));
}

#[test]
fn a_goal_no_robot_can_reach_exits_1_naming_object_region_and_robots() {
    let dir = std::env::temp_dir().join(format!("refine-cli-unreachable-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = std::fs::read_to_string(fixture("fig1_goal.ron")).unwrap();
    // Absolute model paths, since the file moves; r2 and r3 kept west of the cabinet.
    let models = fixture("robots/mobile_panda.urdf");
    let src = src
        .replace("\"robots/mobile_panda.urdf\"", &format!("{:?}", models.display().to_string()))
        .replace(
            "start: (base: (-1.0, 0.0, 0.5)),\n            base_limits: (x: (-4.5, 2.8), y: (-2.8, 2.8)),",
            "start: (base: (-2.2, -0.6, 0.5)),\n            base_limits: (x: (-4.5, -1.5), y: (-2.8, -0.1)),",
        )
        .replace(
            "start: (base: (1.0, -1.0, 3.5)),\n            base_limits: (x: (-4.5, 2.8), y: (-2.8, 2.8)),",
            "start: (base: (-2.2, -2.4, 3.5)),\n            base_limits: (x: (-4.5, -1.5), y: (-2.8, -0.1)),",
        );
    let goal = dir.join("unreachable.ron");
    std::fs::write(&goal, src).unwrap();
    let out = refine(&["solve".as_ref(), goal.as_os_str(), "--quiet".as_ref()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("no plan: task planning: no robot can put \"m1\" in its goal region \"w4\": r1, r2, r3 cannot reach it"),
        "{stdout}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `refine … | head -0`: a reader that closes the pipe stops nothing — no panic, the plan
/// file is still written and the exit code is the run's.
#[test]
fn a_closed_stdout_pipe_is_no_panic_and_the_outputs_are_still_written() {
    let dir = std::env::temp_dir().join(format!("refine-cli-pipe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.ron");
    let mut child = Command::new(env!("CARGO_BIN_EXE_refine"))
        .args([
            "solve".as_ref(),
            fixture("single.ron").as_os_str(),
            "--quiet".as_ref(),
        ])
        .args(["--out".as_ref(), plan.as_os_str()])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("refine runs");
    // Close the reading end at once: the process has not printed yet (it loads the URDF and
    // plans first), so every line it prints meets a closed pipe.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(plan.is_file());
    std::fs::remove_dir_all(&dir).ok();
}
