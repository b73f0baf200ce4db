//! The tables, in Markdown, in the form of the paper's Table I, with the
//! paper's published figures as fixed, labelled reference rows; and the
//! scale experiment's table, one row per team size.

use super::Meta;
use super::record::{Outcome, Record, Schedule, Variant};
use super::stats::{self, Summary, wilson95};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The paper's Table I, planning time (s), mean ± 95 % CI; merge123 timed
/// out (over 10 minutes).
const PAPER_PLANNING: [(&str, &str); 3] = [
    ("full", "324.7 ± 40.2"),
    ("merge12", "371.2 ± 54.6"),
    ("merge123", "— (over 10 min)"),
];
/// The paper's Table I, makespan (240 Hz steps), mean ± 95 % CI.
const PAPER_MAKESPAN: [(&str, &str); 2] = [("async", "5118.3 ± 148.4"), ("sync", "7432.1 ± 211.8")];
/// 5118.3 / 7432.1.
const PAPER_RATIO: &str = "0.69";

fn header(meta: &Meta, title: &str, records: &[Record]) -> String {
    let mut s = format!("## {title}\n\n");
    let _ = writeln!(
        s,
        "Problem `{}`, {} seed(s) ({}), per-run time limit {} s (killed as hung {} s after it). \
         Outcomes of all {} runs: {}.\n",
        meta.problem,
        meta.seeds.len(),
        seed_list(&meta.seeds),
        meta.time_limit_s,
        meta.kill_margin_s,
        records.len(),
        outcome_counts(records.iter())
    );
    s
}

/// `1–25` or `1, 3, 5`.
fn seed_list(seeds: &[u64]) -> String {
    match (seeds.first(), seeds.last()) {
        (Some(&a), Some(&b)) if seeds.len() as u64 == b - a + 1 && seeds.len() > 2 => {
            format!("{a}–{b}")
        }
        _ => seeds
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(", "),
    }
}

/// `23 solved, 2 no plan (2 at the time limit)`; every outcome that occurs.
fn outcome_counts<'a>(records: impl Iterator<Item = &'a Record>) -> String {
    let mut counts: BTreeMap<Outcome, usize> = BTreeMap::new();
    let mut at_limit = 0;
    for r in records {
        *counts.entry(r.outcome).or_default() += 1;
        if r.outcome == Outcome::NoPlan && hit_limit(r) {
            at_limit += 1;
        }
    }
    if counts.is_empty() {
        return "none".into();
    }
    counts
        .iter()
        .map(|(o, n)| {
            let name = o.name().replace('_', " ");
            if *o == Outcome::NoPlan && at_limit > 0 {
                format!("{n} {name} ({at_limit} at the time limit)")
            } else {
                format!("{n} {name}")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// The planner stopped because its time limit ran out.
pub(crate) fn hit_limit(r: &Record) -> bool {
    r.error.as_deref().is_some_and(|e| e.contains("time limit"))
}

fn mean_ci(s: Option<&Summary>, digits: usize) -> String {
    match s {
        None => "—".into(),
        Some(s) => match s.ci95 {
            Some(ci) => format!("{:.digits$} ± {:.digits$}", s.mean, ci),
            None => format!("{:.digits$} (n = 1)", s.mean),
        },
    }
}

/// `1.23 ± 0.04` (mean ± sample sd), `1.23 (n = 1)`, or `—` for no values.
fn mean_sd(s: Option<&Summary>, digits: usize) -> String {
    match s {
        None => "—".into(),
        Some(s) => match s.sd {
            Some(sd) => format!("{:.digits$} ± {:.digits$}", s.mean, sd),
            None => format!("{:.digits$} (n = 1)", s.mean),
        },
    }
}

/// Makespan ÷ lower bound of the solved runs that report one, mean ± sd.
fn lower_bound_ratio(records: &[&Record]) -> String {
    let ratios: Vec<f64> = records
        .iter()
        .filter(|r| r.outcome == Outcome::Solved)
        .filter_map(|r| r.makespan_ratio())
        .collect();
    mean_sd(Summary::of(&ratios).as_ref(), 3)
}

fn median(s: Option<&Summary>, digits: usize) -> String {
    s.map_or("—".into(), |s| format!("{:.digits$}", s.median))
}

fn range(s: Option<&Summary>, digits: usize) -> String {
    s.map_or("—".into(), |s| {
        format!("{:.digits$}–{:.digits$}", s.min, s.max)
    })
}

fn solved(records: &[&Record]) -> Vec<f64> {
    records
        .iter()
        .filter(|r| r.outcome == Outcome::Solved)
        .filter_map(|r| r.planning_time_s)
        .collect()
}

/// Per-step shares of the time of the solved runs (or of every run that
/// reported step times, when none solved), as `12 %`.
fn step_shares(records: &[&Record]) -> [String; 4] {
    let pick = |only_solved: bool| -> Vec<[f64; 4]> {
        records
            .iter()
            .filter(|r| !only_solved || r.outcome == Outcome::Solved)
            .filter_map(|r| r.step_times_s)
            .collect()
    };
    let mut rows = pick(true);
    if rows.is_empty() {
        rows = pick(false);
    }
    let sums: [f64; 4] = std::array::from_fn(|i| rows.iter().map(|r| r[i]).sum());
    let total: f64 = sums.iter().sum();
    std::array::from_fn(|i| {
        if total > 0.0 {
            format!("{:.0} %", 100.0 * sums[i] / total)
        } else {
            "—".into()
        }
    })
}

/// The ablation table: planning time per variant.
pub(crate) fn ablation(meta: &Meta, records: &[Record]) -> String {
    let mut s = header(meta, "Ablation: planning time per variant (async)", records);
    s.push_str(
        "| variant | solved | planning time (s), mean ± 95% CI | median | min–max | \
         Step 1 | Step 2 | Step 3 | Step 4 | backtracks, mean | not solved |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    for v in Variant::ALL {
        let rs: Vec<&Record> = records.iter().filter(|r| r.variant == v).collect();
        if rs.is_empty() {
            continue;
        }
        let times = solved(&rs);
        let sum = Summary::of(&times);
        let shares = step_shares(&rs);
        let backtracks: Vec<f64> = rs
            .iter()
            .filter(|r| r.outcome == Outcome::Solved)
            .filter_map(|r| r.backtracks.map(|b| b as f64))
            .collect();
        let failed: Vec<&Record> = rs
            .iter()
            .copied()
            .filter(|r| r.outcome != Outcome::Solved)
            .collect();
        let all_at_limit = times.is_empty()
            && rs
                .iter()
                .all(|r| hit_limit(r) || r.outcome == Outcome::Hung);
        let time = if all_at_limit {
            format!("— (all over {} s)", meta.time_limit_s)
        } else {
            mean_ci(sum.as_ref(), 2)
        };
        let _ = writeln!(
            s,
            "| {} | {}/{} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            v.name(),
            times.len(),
            rs.len(),
            time,
            median(sum.as_ref(), 2),
            range(sum.as_ref(), 2),
            shares[0],
            shares[1],
            shares[2],
            shares[3],
            Summary::of(&backtracks).map_or("—".into(), |b| format!("{:.1}", b.mean)),
            if failed.is_empty() {
                "—".into()
            } else {
                outcome_counts(failed.into_iter())
            }
        );
    }
    for (name, figure) in PAPER_PLANNING {
        let _ = writeln!(
            s,
            "| *paper, published:* {name} | — | {figure} | | | | | | | | |"
        );
    }
    s.push_str(
        "\nPlanning time is the planner's own (`planning_time_s`, validation excluded) over \
         the solved runs; the step columns are each step's share of that time; \
         the paper's rows are its Table I, not re-measured.\n",
    );
    s
}

/// The makespan table: async against sync, and their paired ratio.
pub(crate) fn makespan(meta: &Meta, records: &[Record]) -> String {
    let mut s = header(
        meta,
        "Makespan: asynchronous against synchronous (full)",
        records,
    );
    s.push_str(
        "| schedule | solved | makespan (240 Hz steps), mean ± 95% CI | median | min–max | \
         makespan (s), mean | makespan ÷ lower bound, mean ± sd | planning time (s), mean | \
         not solved |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    let full: Vec<&Record> = records
        .iter()
        .filter(|r| r.variant == Variant::Full)
        .collect();
    let by_seed = |schedule: Schedule| -> BTreeMap<u64, &Record> {
        full.iter()
            .filter(|r| r.schedule == schedule && r.outcome == Outcome::Solved)
            .map(|r| (r.seed, *r))
            .collect()
    };
    for schedule in [Schedule::Async, Schedule::Sync] {
        let rs: Vec<&Record> = full
            .iter()
            .copied()
            .filter(|r| r.schedule == schedule)
            .collect();
        let ok: Vec<&Record> = rs
            .iter()
            .copied()
            .filter(|r| r.outcome == Outcome::Solved)
            .collect();
        let steps: Vec<f64> = ok
            .iter()
            .filter_map(|r| r.makespan_steps.map(|m| m as f64))
            .collect();
        let secs: Vec<f64> = ok.iter().filter_map(|r| r.makespan_s).collect();
        let plan: Vec<f64> = ok.iter().filter_map(|r| r.planning_time_s).collect();
        let sum = Summary::of(&steps);
        let failed: Vec<&Record> = rs
            .iter()
            .copied()
            .filter(|r| r.outcome != Outcome::Solved)
            .collect();
        let _ = writeln!(
            s,
            "| {} | {}/{} | {} | {} | {} | {} | {} | {} | {} |",
            schedule.name(),
            ok.len(),
            rs.len(),
            mean_ci(sum.as_ref(), 1),
            median(sum.as_ref(), 1),
            range(sum.as_ref(), 0),
            Summary::of(&secs).map_or("—".into(), |x| format!("{:.2}", x.mean)),
            lower_bound_ratio(&ok),
            Summary::of(&plan).map_or("—".into(), |x| format!("{:.2}", x.mean)),
            if failed.is_empty() {
                "—".into()
            } else {
                outcome_counts(failed.into_iter())
            }
        );
    }
    for (name, figure) in PAPER_MAKESPAN {
        let _ = writeln!(
            s,
            "| *paper, published:* {name} | — | {figure} | | | | | | |"
        );
    }

    // Pairs: seeds solved under both schedules; truly paired when Step 4
    // started from the same Steps 1–3 result (equal digests).
    let (a, b) = (by_seed(Schedule::Async), by_seed(Schedule::Sync));
    let mut pairs = Vec::new();
    let mut true_pairs = Vec::new();
    for (seed, ra) in &a {
        let Some(rb) = b.get(seed) else { continue };
        let (Some(ma), Some(mb)) = (ra.makespan_steps, rb.makespan_steps) else {
            continue;
        };
        let pair = (ma as f64, mb as f64);
        pairs.push(pair);
        if ra.steps123_digest.is_some() && ra.steps123_digest == rb.steps123_digest {
            true_pairs.push(pair);
        }
    }
    s.push_str(
        "\n| async / sync | pairs | mean ± 95% CI | median | min–max |\n\
         | --- | --- | --- | --- | --- |\n",
    );
    for (label, ps) in [
        ("per-seed ratio, seeds solved by both", &pairs),
        (
            "per-seed ratio, truly paired (same Steps 1–3 digest)",
            &true_pairs,
        ),
    ] {
        let r = Summary::of(&stats::ratios(ps));
        let _ = writeln!(
            s,
            "| {label} | {} | {} | {} | {} |",
            ps.len(),
            mean_ci(r.as_ref(), 3),
            median(r.as_ref(), 3),
            range(r.as_ref(), 3)
        );
    }
    let ratio_of_means = if pairs.is_empty() {
        "—".to_string()
    } else {
        let (sa, sb) = pairs
            .iter()
            .fold((0.0, 0.0), |(x, y), (a, b)| (x + a, y + b));
        format!("{:.3}", sa / sb)
    };
    let _ = writeln!(
        s,
        "| ratio of the means, seeds solved by both | {} | {ratio_of_means} | | |",
        pairs.len()
    );
    let _ = writeln!(
        s,
        "| *paper, published:* ratio of the means | — | {PAPER_RATIO} | | |"
    );
    let _ = writeln!(
        s,
        "\n{} of {} pairs are truly paired: the same seed gives the same Steps 1–3 \
         inputs to both schedules unless Step 4 backtracked into Steps 1–3 on one of them. \
         The paper's rows are its Table I, not re-measured.",
        true_pairs.len(),
        pairs.len()
    );
    s.push_str(&paired_on_sync_values(&full));
    if meta.improve_s > 0.0 {
        s.push_str(&improvement(meta, &full));
    }
    s
}

/// The pairs made on purpose (`refine solve --paired` on the synchronous runs): per seed the
/// synchronous plan and the asynchronous Step 4 on that run's very Steps 1–3 values, so the
/// lockstep is the only difference. Empty when no record carries one.
fn paired_on_sync_values(full: &[&Record]) -> String {
    let sync: Vec<&Record> = full
        .iter()
        .copied()
        .filter(|r| r.schedule == Schedule::Sync && r.outcome == Outcome::Solved)
        .collect();
    let with: Vec<(&Record, &super::record::Paired)> = sync
        .iter()
        .filter_map(|r| r.paired.as_ref().map(|p| (*r, p)))
        .collect();
    if with.is_empty() {
        return String::new();
    }
    let pairs: Vec<(f64, f64)> = with
        .iter()
        .filter_map(|(r, p)| Some((p.makespan_steps? as f64, r.makespan_steps? as f64)))
        .collect();
    let failed = with.len() - pairs.len();
    let r = Summary::of(&stats::ratios(&pairs));
    let (sa, sb) = pairs
        .iter()
        .fold((0.0, 0.0), |(x, y), (a, b)| (x + a, y + b));
    let async_steps: Vec<f64> = pairs.iter().map(|p| p.0).collect();
    let sync_steps: Vec<f64> = pairs.iter().map(|p| p.1).collect();
    let mut s = String::from(
        "\n**Truly paired by construction** (`refine solve --schedule sync --paired`): on each \
         synchronous run's own final Steps 1–3 values, the asynchronous Step 4 as well, its plan \
         validated.\n\n\
         | async / sync on the same Steps 1–3 values | pairs | mean ± 95% CI | median | min–max |\n\
         | --- | --- | --- | --- | --- |\n",
    );
    let _ = writeln!(
        s,
        "| per-seed ratio | {} | {} | {} | {} |",
        pairs.len(),
        mean_ci(r.as_ref(), 3),
        median(r.as_ref(), 3),
        range(r.as_ref(), 3)
    );
    let _ = writeln!(
        s,
        "| ratio of the means | {} | {} | | |",
        pairs.len(),
        if pairs.is_empty() {
            "—".to_string()
        } else {
            format!("{:.3}", sa / sb)
        }
    );
    let _ = writeln!(
        s,
        "| makespan (steps), async on sync's values | {} | {} | {} | {} |",
        pairs.len(),
        mean_ci(Summary::of(&async_steps).as_ref(), 1),
        median(Summary::of(&async_steps).as_ref(), 1),
        range(Summary::of(&async_steps).as_ref(), 0)
    );
    let _ = writeln!(
        s,
        "| makespan (steps), sync | {} | {} | {} | {} |",
        pairs.len(),
        mean_ci(Summary::of(&sync_steps).as_ref(), 1),
        median(Summary::of(&sync_steps).as_ref(), 1),
        range(Summary::of(&sync_steps).as_ref(), 0)
    );
    if failed > 0 {
        let _ = writeln!(
            s,
            "\nThe asynchronous Step 4 found no valid plan on {failed} synchronous run(s)' values."
        );
    }
    s
}

/// With `--improve`: per schedule, the first plans against the improved ones (seeds solved).
fn improvement(meta: &Meta, full: &[&Record]) -> String {
    let mut s = format!(
        "\n### Anytime improvement (`--improve {}`)\n\n\
         | schedule | solved | first plan (steps), mean ± 95% CI | improved (steps), mean ± 95% CI | \
         improved ÷ first, mean | rounds completed after the first plan, mean | improved ÷ lower bound, mean ± sd |\n\
         | --- | --- | --- | --- | --- | --- | --- |\n",
        meta.improve_s
    );
    for schedule in [Schedule::Async, Schedule::Sync] {
        let ok: Vec<&Record> = full
            .iter()
            .copied()
            .filter(|r| r.schedule == schedule && r.outcome == Outcome::Solved)
            .collect();
        let steps = |m: Option<f64>| m.map(|x| hcsp_core::seconds_to_steps(x) as f64);
        let first: Vec<f64> = ok
            .iter()
            .filter_map(|r| steps(r.first_makespan_s()))
            .collect();
        let improved: Vec<f64> = ok
            .iter()
            .filter_map(|r| r.makespan_steps.map(|m| m as f64))
            .collect();
        let ratios: Vec<f64> = ok
            .iter()
            .filter_map(|r| Some(r.makespan_s? / r.first_makespan_s()?))
            .collect();
        let rounds: Vec<f64> = ok
            .iter()
            .map(|r| r.completed_rounds().unwrap_or(0) as f64)
            .collect();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} |",
            schedule.name(),
            ok.len(),
            mean_ci(Summary::of(&first).as_ref(), 1),
            mean_ci(Summary::of(&improved).as_ref(), 1),
            Summary::of(&ratios).map_or("—".into(), |x| format!("{:.3}", x.mean)),
            Summary::of(&rounds).map_or("—".into(), |x| format!("{:.1}", x.mean)),
            lower_bound_ratio(&ok),
        );
    }
    s.push_str(
        "\nEach round is a whole refinement with a seed of its own (the same seeds for both \
         schedules); the lower bound is that of the kept plan's Steps 1–3 values. How many \
         rounds fit depends on the machine's speed and load.\n",
    );
    s
}

/// The scale table: one row per team size (full, async), the problem's size
/// beside the planner's success, time and makespan.
pub(crate) fn scale(meta: &Meta, records: &[Record]) -> String {
    let mut s = header(
        meta,
        "Scale: planning time and makespan against team size (full, async)",
        records,
    );
    s.push_str(
        "| robots | objects | actions | ≺ | solved | success rate (95% CI) | \
         planning time (s), mean ± 95% CI | median | makespan (240 Hz steps), mean ± 95% CI | \
         makespan (s), mean | makespan ÷ lower bound, mean ± sd | backtracks, mean | not solved |\n\
         | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n",
    );
    let mut teams: Vec<u32> = meta.problems.iter().map(|p| p.robots).collect();
    teams.extend(records.iter().filter_map(|r| r.team_size));
    teams.sort_unstable();
    teams.dedup();
    for n in teams {
        let rs: Vec<&Record> = records.iter().filter(|r| r.team_size == Some(n)).collect();
        let ok: Vec<&Record> = rs
            .iter()
            .copied()
            .filter(|r| r.outcome == Outcome::Solved)
            .collect();
        let problem = meta.problems.iter().find(|p| p.robots == n);
        let count =
            |f: fn(&super::Generated) -> usize| problem.map_or("?".into(), |p| f(p).to_string());
        let times: Vec<f64> = ok.iter().filter_map(|r| r.planning_time_s).collect();
        let steps: Vec<f64> = ok
            .iter()
            .filter_map(|r| r.makespan_steps.map(|m| m as f64))
            .collect();
        let secs: Vec<f64> = ok.iter().filter_map(|r| r.makespan_s).collect();
        let backtracks: Vec<f64> = ok
            .iter()
            .filter_map(|r| r.backtracks.map(|b| b as f64))
            .collect();
        let rate = match wilson95(ok.len(), rs.len()) {
            Some((lo, hi)) => format!(
                "{:.0} % ({:.0}–{:.0} %)",
                100.0 * ok.len() as f64 / rs.len() as f64,
                100.0 * lo,
                100.0 * hi
            ),
            None => "—".into(),
        };
        let time_sum = Summary::of(&times);
        let all_at_limit = times.is_empty()
            && !rs.is_empty()
            && rs
                .iter()
                .all(|r| hit_limit(r) || r.outcome == Outcome::Hung);
        let time = if all_at_limit {
            format!("— (all over {} s)", meta.time_limit_s)
        } else {
            mean_ci(time_sum.as_ref(), 2)
        };
        let failed: Vec<&Record> = rs
            .iter()
            .copied()
            .filter(|r| r.outcome != Outcome::Solved)
            .collect();
        let _ = writeln!(
            s,
            "| {n} | {} | {} | {} | {}/{} | {rate} | {time} | {} | {} | {} | {} | {} | {} |",
            count(|p| p.objects),
            count(|p| p.actions),
            count(|p| p.orderings),
            ok.len(),
            rs.len(),
            median(time_sum.as_ref(), 2),
            mean_ci(Summary::of(&steps).as_ref(), 1),
            Summary::of(&secs).map_or("—".into(), |x| format!("{:.2}", x.mean)),
            lower_bound_ratio(&ok),
            Summary::of(&backtracks).map_or("—".into(), |b| format!("{:.1}", b.mean)),
            if failed.is_empty() {
                "—".into()
            } else {
                outcome_counts(failed.into_iter())
            }
        );
    }
    s.push_str(
        "\nOne generated problem per team size (`cargo xtask gen`, the same generator seed for \
         every size; the files and the commands that wrote them are in experiment.json), \
         solved by `full` with the asynchronous schedule; the planner's seed varies. \
         Planning time, makespan and backtracks are over the solved runs; the success rate's \
         interval is Wilson's; makespan ÷ lower bound is over the solved runs whose report \
         gives a lower bound (— when none does).\n",
    );
    s
}
