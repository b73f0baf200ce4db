//! The SVG plots (plotters' SVG backend; text is left to the SVG viewer, so
//! no font library is needed): planning time per variant, makespan async
//! against sync per seed, a Gantt chart of one seed under both schedules,
//! and the scale experiment's quantities against team size.

use super::Meta;
use super::record::{Outcome, Record, Schedule, Variant};
use super::stats::{Summary, wilson95};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

const SOLVED: RGBColor = RGBColor(31, 119, 180);
const FAILED: RGBColor = RGBColor(214, 39, 40);
const SYNC: RGBColor = RGBColor(255, 127, 14);
const TRANSIT: RGBColor = RGBColor(158, 202, 225);
const TRANSFER: RGBColor = RGBColor(49, 130, 189);

fn err(e: impl std::fmt::Display) -> String {
    format!("plot: {e}")
}

/// The series' labels in a framed box at `position`, as every plot here has them.
fn legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(position)
        .draw()
        .map_err(err)
}

/// A deterministic horizontal offset per seed, so that a strip plot's points
/// do not sit on each other.
fn jitter(seed: u64) -> f64 {
    ((seed as f64 * 0.618_033_988_75).fract() - 0.5) * 0.4
}

/// `planning_time.svg`: one point per run (filled: solved; cross: not solved,
/// at the time it stopped), the mean and its 95 % CI beside each strip, and
/// the time limit.
pub(crate) fn ablation(
    meta: &Meta,
    records: &[Record],
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let path = out.join("planning_time.svg");
    let time = |r: &Record| r.planning_time_s.unwrap_or(r.wall_time_s);
    let ymax = records.iter().map(time).fold(meta.time_limit_s, f64::max) * 1.08;
    let root = SVGBackend::new(&path, (760, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Planning time per variant ({}, {} seeds)",
                meta.problem,
                meta.seeds.len()
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(-0.5f64..2.5f64, 0f64..ymax)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(7)
        .x_label_formatter(&|x| {
            let i = x.round();
            if (x - i).abs() < 1e-9 && (0.0..3.0).contains(&i) {
                Variant::ALL[i as usize].name().to_string()
            } else {
                String::new()
            }
        })
        .y_desc("planning time (s)")
        .draw()
        .map_err(err)?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(-0.5, meta.time_limit_s), (2.5, meta.time_limit_s)],
            BLACK.mix(0.4),
        )))
        .map_err(err)?
        .label(format!("time limit ({} s)", meta.time_limit_s))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.mix(0.4)));
    let x_of = |v: Variant| Variant::ALL.iter().position(|&w| w == v).unwrap_or(0) as f64;
    let solved: Vec<(f64, f64)> = records
        .iter()
        .filter(|r| r.outcome == Outcome::Solved)
        .map(|r| (x_of(r.variant) + jitter(r.seed) - 0.1, time(r)))
        .collect();
    let failed: Vec<(f64, f64)> = records
        .iter()
        .filter(|r| r.outcome != Outcome::Solved)
        .map(|r| (x_of(r.variant) + jitter(r.seed) - 0.1, time(r)))
        .collect();
    chart
        .draw_series(solved.iter().map(|&p| Circle::new(p, 4, SOLVED.filled())))
        .map_err(err)?
        .label("solved")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, SOLVED.filled()));
    chart
        .draw_series(
            failed
                .iter()
                .map(|&p| Cross::new(p, 4, FAILED.stroke_width(2))),
        )
        .map_err(err)?
        .label("not solved")
        .legend(|(x, y)| Cross::new((x + 8, y), 4, FAILED.stroke_width(2)));
    // Mean and its 95 % CI beside each strip, as one legend entry.
    let mut bars = Vec::new();
    for v in Variant::ALL {
        let times: Vec<f64> = records
            .iter()
            .filter(|r| r.variant == v && r.outcome == Outcome::Solved)
            .map(time)
            .collect();
        let Some(s) = Summary::of(&times) else {
            continue;
        };
        let x = x_of(v) + 0.3;
        let ci = s.ci95.unwrap_or(0.0);
        bars.push(vec![(x, s.mean - ci), (x, s.mean + ci)]);
        bars.push(vec![(x - 0.05, s.mean), (x + 0.05, s.mean)]);
    }
    chart
        .draw_series(
            bars.into_iter()
                .map(|line| PathElement::new(line, BLACK.stroke_width(2))),
        )
        .map_err(err)?
        .label("mean ± 95% CI (solved)")
        .legend(|(x, y)| PathElement::new(vec![(x + 2, y), (x + 14, y)], BLACK.stroke_width(2)));
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(err)?;
    Ok(vec![path.clone()])
}

/// `makespan.svg` (both schedules' makespan per seed, pairs joined) and
/// `gantt.svg` (one seed's abstract actions per robot under both schedules).
pub(crate) fn makespan(
    meta: &Meta,
    records: &[Record],
    out: &Path,
) -> Result<Vec<PathBuf>, String> {
    let mut paths = vec![makespan_per_seed(meta, records, out)?];
    if let Some(p) = gantt(records, out)? {
        paths.push(p);
    }
    if let Some(p) = improvement(meta, records, out)? {
        paths.push(p);
    }
    Ok(paths)
}

/// `improvement.svg` (with `--improve`): per run, the shortest makespan found so far against
/// the time since the run began, a step at every round that found a shorter plan; `None`
/// when no run improved.
fn improvement(meta: &Meta, records: &[Record], out: &Path) -> Result<Option<PathBuf>, String> {
    let curve = |r: &Record| -> Vec<(f64, f64)> {
        let mut points: Vec<(f64, f64)> = Vec::new();
        for p in &r.improvement {
            let Some(best) = p.best_makespan_s else {
                continue;
            };
            let best = hcsp_core::seconds_to_steps(best) as f64;
            if let Some(&(_, before)) = points.last() {
                points.push((p.ended_at_s, before));
            }
            points.push((p.ended_at_s, best));
        }
        points
    };
    let runs: Vec<(Schedule, Vec<(f64, f64)>)> = records
        .iter()
        .filter(|r| r.variant == Variant::Full && r.outcome == Outcome::Solved)
        .map(|r| (r.schedule, curve(r)))
        .filter(|(_, c)| c.len() > 1)
        .collect();
    if runs.is_empty() {
        return Ok(None);
    }
    let path = out.join("improvement.svg");
    let points = runs.iter().flat_map(|(_, c)| c);
    let (xmax, ymax) = points.fold((1.0f64, 1.0f64), |(x, y), p| (x.max(p.0), y.max(p.1)));
    let root = SVGBackend::new(&path, (760, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "Anytime improvement, --improve {} s ({}, {} runs)",
                meta.improve_s,
                meta.problem,
                runs.len()
            ),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0f64..xmax * 1.05, 0f64..ymax * 1.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time since the run began (s)")
        .y_desc("shortest makespan so far (240 Hz steps)")
        .y_label_formatter(&|y| format!("{y:.0}"))
        .draw()
        .map_err(err)?;
    for (schedule, colour) in [(Schedule::Async, SOLVED), (Schedule::Sync, SYNC)] {
        let mut first = true;
        for (_, c) in runs.iter().filter(|(s, _)| *s == schedule) {
            let series = chart
                .draw_series(std::iter::once(PathElement::new(
                    c.clone(),
                    colour.mix(0.45),
                )))
                .map_err(err)?;
            if first {
                series
                    .label(schedule.name())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], colour));
                first = false;
            }
        }
    }
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(err)?;
    Ok(Some(path.clone()))
}

fn makespan_per_seed(meta: &Meta, records: &[Record], out: &Path) -> Result<PathBuf, String> {
    let path = out.join("makespan.svg");
    let point = |schedule: Schedule| -> Vec<(f64, f64)> {
        records
            .iter()
            .filter(|r| r.schedule == schedule && r.outcome == Outcome::Solved)
            .filter_map(|r| Some((r.seed as f64, r.makespan_steps? as f64)))
            .collect()
    };
    let (a, s) = (point(Schedule::Async), point(Schedule::Sync));
    let ymax = a.iter().chain(&s).map(|p| p.1).fold(1.0, f64::max) * 1.1;
    let xmax = meta.seeds.iter().copied().max().unwrap_or(1) as f64 + 0.5;
    let root = SVGBackend::new(&path, (760, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("Makespan per seed, async vs sync ({})", meta.problem),
            ("sans-serif", 18),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(0.5f64..xmax, 0f64..ymax)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("seed")
        .y_desc("makespan (240 Hz steps)")
        .x_label_formatter(&|x| {
            if (x - x.round()).abs() < 1e-9 {
                format!("{x:.0}")
            } else {
                String::new()
            }
        })
        .y_label_formatter(&|y| format!("{y:.0}"))
        .draw()
        .map_err(err)?;
    for &(seed, ma) in &a {
        if let Some(&(_, ms)) = s.iter().find(|p| p.0 == seed) {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(seed, ma), (seed, ms)],
                    BLACK.mix(0.3),
                )))
                .map_err(err)?;
        }
    }
    chart
        .draw_series(a.iter().map(|&p| Circle::new(p, 4, SOLVED.filled())))
        .map_err(err)?
        .label("async")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, SOLVED.filled()));
    chart
        .draw_series(s.iter().map(|&p| TriangleMarker::new(p, 5, SYNC.filled())))
        .map_err(err)?
        .label("sync")
        .legend(|(x, y)| TriangleMarker::new((x + 8, y), 5, SYNC.filled()));
    legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    root.present().map_err(err)?;
    Ok(path.clone())
}

/// The seed the Gantt chart shows: the lowest seed solved under both
/// schedules, preferring truly paired ones (same Steps 1–3 digest); failing
/// that, the lowest seed solved asynchronously, beside whatever its sync run
/// did (the chart then says it found no plan).
fn gantt_seed(records: &[Record]) -> Option<(&Record, Option<&Record>)> {
    let solved = |schedule: Schedule| {
        records.iter().filter(move |r| {
            r.schedule == schedule && r.outcome == Outcome::Solved && !r.actions.is_empty()
        })
    };
    let pairs: Vec<(&Record, &Record)> = solved(Schedule::Async)
        .filter_map(|a| Some((a, solved(Schedule::Sync).find(|s| s.seed == a.seed)?)))
        .collect();
    let pair = pairs
        .iter()
        .find(|(a, s)| a.steps123_digest.is_some() && a.steps123_digest == s.steps123_digest)
        .or(pairs.first())
        .map(|&(a, s)| (a, Some(s)));
    pair.or_else(|| {
        let a = solved(Schedule::Async).next()?;
        let s = records
            .iter()
            .find(|r| r.schedule == Schedule::Sync && r.seed == a.seed);
        Some((a, s))
    })
}

fn gantt(records: &[Record], out: &Path) -> Result<Option<PathBuf>, String> {
    let Some((a, sync)) = gantt_seed(records) else {
        return Ok(None);
    };
    let none = Vec::new();
    let s_actions = sync.map_or(&none, |s| &s.actions);
    let same_digest = sync.is_some_and(|s| {
        s.outcome == Outcome::Solved
            && a.steps123_digest.is_some()
            && a.steps123_digest == s.steps123_digest
    });
    let path = out.join("gantt.svg");
    let mut robots = a.robots.clone();
    for act in a.actions.iter().chain(s_actions) {
        if !robots.contains(&act.robot) {
            robots.push(act.robot.clone());
        }
    }
    let n = robots.len().max(1) as f64;
    let tmax = a
        .actions
        .iter()
        .chain(s_actions)
        .map(|x| x.end)
        .fold(1e-9, f64::max)
        * 1.02;
    let root = SVGBackend::new(&path, (900, 200 + 110 * robots.len() as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let panels = root.split_evenly((2, 1));
    for (panel, (schedule, r)) in panels
        .iter()
        .zip([(Schedule::Async, Some(a)), (Schedule::Sync, sync)])
    {
        let caption = match r {
            Some(r) if r.outcome == Outcome::Solved => format!(
                "seed {}, {}: makespan {:.1} s = {} steps{}",
                r.seed,
                r.schedule.name(),
                r.makespan_s.unwrap_or(f64::NAN),
                r.makespan_steps.unwrap_or(0),
                match (sync.map(|s| s.outcome), same_digest) {
                    (Some(Outcome::Solved), true) => " (same Steps 1–3)",
                    (Some(Outcome::Solved), false) => " (Steps 1–3 differ)",
                    _ => "",
                }
            ),
            Some(r) => format!(
                "seed {}, {}: {}{}",
                r.seed,
                r.schedule.name(),
                r.outcome.name().replace('_', " "),
                r.error_step
                    .map_or(String::new(), |k| format!(" (stopped in Step {k})"))
            ),
            None => format!("seed {}, {}: not run", a.seed, schedule.name()),
        };
        let actions = r.map_or(&none, |r| &r.actions);
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 16))
            .margin(8)
            .x_label_area_size(30)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..tmax, -0.5f64..n - 0.5)
            .map_err(err)?;
        let names = robots.clone();
        chart
            .configure_mesh()
            .disable_y_mesh()
            .y_labels(2 * robots.len() + 2)
            .y_label_formatter(&move |y| {
                let i = y.round();
                if (y - i).abs() < 1e-9 && i >= 0.0 && (i as usize) < names.len() {
                    names[names.len() - 1 - i as usize].clone()
                } else {
                    String::new()
                }
            })
            .x_desc("time (s)")
            .draw()
            .map_err(err)?;
        // The first robot on top.
        let row = |name: &str| {
            let i = robots.iter().position(|x| x == name).unwrap_or(0);
            (robots.len() - 1 - i) as f64
        };
        chart
            .draw_series(actions.iter().map(|act| {
                let y = row(&act.robot);
                let color = if act.kind == "transfer" {
                    TRANSFER
                } else {
                    TRANSIT
                };
                Rectangle::new([(act.start, y - 0.35), (act.end, y + 0.35)], color.filled())
            }))
            .map_err(err)?;
        chart
            .draw_series(actions.iter().map(|act| {
                let y = row(&act.robot);
                Rectangle::new(
                    [(act.start, y - 0.35), (act.end, y + 0.35)],
                    WHITE.stroke_width(1),
                )
            }))
            .map_err(err)?;
        // Object names on the bars wide enough to hold them.
        chart
            .draw_series(
                actions
                    .iter()
                    .filter(|act| act.end - act.start > tmax / 40.0)
                    .map(|act| {
                        Text::new(
                            act.object.clone(),
                            (
                                act.start + (act.end - act.start) * 0.1,
                                row(&act.robot) + 0.1,
                            ),
                            ("sans-serif", 11).into_font().color(&BLACK),
                        )
                    }),
            )
            .map_err(err)?;
    }
    // Legend: a strip at the top right of the whole figure.
    let legend = [("transit", TRANSIT), ("transfer", TRANSFER)];
    for (i, (label, color)) in legend.iter().enumerate() {
        let x = 700 + 90 * i as i32;
        root.draw(&Rectangle::new([(x, 4), (x + 14, 16)], color.filled()))
            .map_err(err)?;
        root.draw(&Text::new(
            *label,
            (x + 18, 4),
            ("sans-serif", 12).into_font(),
        ))
        .map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(Some(path.clone()))
}

/// One quantity against team size: a point per run (filled: solved;
/// cross: not solved), and per team size a summary bar (mean with a
/// low–high interval) joined across team sizes.
struct ByTeam {
    file: &'static str,
    title: String,
    y_desc: &'static str,
    /// (team size + seed jitter, value, solved).
    points: Vec<(f64, f64, bool)>,
    /// (team size, centre, low, high).
    bars: Vec<(f64, f64, f64, f64)>,
    bar_label: &'static str,
    /// A horizontal reference line and its label.
    line: Option<(f64, String)>,
    /// A fixed y range (else 0 to the largest value, with room).
    y_range: Option<(f64, f64)>,
    /// No y labels above this (the headroom of a fixed range).
    y_label_max: f64,
    /// Shown in the middle when there is nothing to plot.
    empty_note: &'static str,
}

fn by_team(chart_spec: &ByTeam, teams: &[u32], out: &Path) -> Result<PathBuf, String> {
    let path = out.join(chart_spec.file);
    let (xmin, xmax) = match (teams.first(), teams.last()) {
        (Some(&a), Some(&b)) => (f64::from(a) - 0.7, f64::from(b) + 0.7),
        _ => (0.0, 1.0),
    };
    let (ymin, ymax) = chart_spec.y_range.unwrap_or_else(|| {
        let top = chart_spec
            .points
            .iter()
            .map(|p| p.1)
            .chain(chart_spec.bars.iter().map(|b| b.3))
            .chain(chart_spec.line.iter().map(|l| l.0))
            .fold(1e-9, f64::max);
        // Headroom above the data for the legend in the upper left corner.
        (0.0, top * 1.35)
    });
    let root = SVGBackend::new(&path, (760, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(&chart_spec.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(64)
        .build_cartesian_2d(xmin..xmax, ymin..ymax)
        .map_err(err)?;
    let labelled: Vec<u32> = teams.to_vec();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(4 * teams.len().max(1) + 4)
        .x_label_formatter(&move |x| {
            let i = x.round();
            if (x - i).abs() < 1e-9 && labelled.iter().any(|&n| f64::from(n) == i) {
                format!("{i:.0}")
            } else {
                String::new()
            }
        })
        .x_desc("robots")
        .y_desc(chart_spec.y_desc)
        .y_label_formatter(&|y| {
            if *y <= chart_spec.y_label_max + 1e-9 {
                // Ticks like 0.6 come out as 0.6000000000000001: print to
                // six decimals, without the trailing zeros.
                let t = format!("{y:.6}");
                t.trim_end_matches('0').trim_end_matches('.').to_string()
            } else {
                String::new()
            }
        })
        .draw()
        .map_err(err)?;
    if let Some((y, label)) = &chart_spec.line {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(xmin, *y), (xmax, *y)],
                BLACK.mix(0.4),
            )))
            .map_err(err)?
            .label(label.clone())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], BLACK.mix(0.4)));
    }
    let solved: Vec<(f64, f64)> = chart_spec
        .points
        .iter()
        .filter(|p| p.2)
        .map(|p| (p.0, p.1))
        .collect();
    let failed: Vec<(f64, f64)> = chart_spec
        .points
        .iter()
        .filter(|p| !p.2)
        .map(|p| (p.0, p.1))
        .collect();
    if !solved.is_empty() {
        chart
            .draw_series(solved.iter().map(|&p| Circle::new(p, 4, SOLVED.filled())))
            .map_err(err)?
            .label("solved")
            .legend(|(x, y)| Circle::new((x + 8, y), 4, SOLVED.filled()));
    }
    if !failed.is_empty() {
        chart
            .draw_series(
                failed
                    .iter()
                    .map(|&p| Cross::new(p, 4, FAILED.stroke_width(2))),
            )
            .map_err(err)?
            .label("not solved")
            .legend(|(x, y)| Cross::new((x + 8, y), 4, FAILED.stroke_width(2)));
    }
    if !chart_spec.bars.is_empty() {
        let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
        for &(x, _, lo, hi) in &chart_spec.bars {
            let x = x + 0.3;
            lines.push(vec![(x, lo), (x, hi)]);
            lines.push(vec![(x - 0.06, lo), (x + 0.06, lo)]);
            lines.push(vec![(x - 0.06, hi), (x + 0.06, hi)]);
        }
        lines.push(
            chart_spec
                .bars
                .iter()
                .map(|&(x, c, _, _)| (x + 0.3, c))
                .collect(),
        );
        chart
            .draw_series(
                lines
                    .into_iter()
                    .map(|line| PathElement::new(line, BLACK.stroke_width(2))),
            )
            .map_err(err)?
            .label(chart_spec.bar_label)
            .legend(|(x, y)| {
                PathElement::new(vec![(x + 2, y), (x + 14, y)], BLACK.stroke_width(2))
            });
        chart
            .draw_series(
                chart_spec
                    .bars
                    .iter()
                    .map(|&(x, c, _, _)| Circle::new((x + 0.3, c), 3, BLACK.filled())),
            )
            .map_err(err)?;
    }
    if chart_spec.points.is_empty() && chart_spec.bars.is_empty() {
        root.draw(&Text::new(
            chart_spec.empty_note,
            (200, 240),
            ("sans-serif", 16).into_font(),
        ))
        .map_err(err)?;
    } else {
        legend(&mut chart, SeriesLabelPosition::UpperLeft)?;
    }
    root.present().map_err(err)?;
    Ok(path.clone())
}

/// `scale_planning_time.svg`, `scale_success.svg`, `scale_makespan.svg` and
/// `scale_makespan_ratio.svg`: planning time, success rate, makespan and
/// makespan ÷ lower bound against team size.
pub(crate) fn scale(meta: &Meta, records: &[Record], out: &Path) -> Result<Vec<PathBuf>, String> {
    let mut teams: Vec<u32> = meta.problems.iter().map(|p| p.robots).collect();
    teams.extend(records.iter().filter_map(|r| r.team_size));
    teams.sort_unstable();
    teams.dedup();
    let of =
        |n: u32| -> Vec<&Record> { records.iter().filter(|r| r.team_size == Some(n)).collect() };
    let x = |r: &Record| f64::from(r.team_size.unwrap_or(0)) + jitter(r.seed) - 0.1;
    let solved = |r: &&Record| r.outcome == Outcome::Solved;
    // Mean ± 95 % CI of the solved runs' values, per team size.
    let mean_bars =
        |value: &dyn Fn(&Record) -> Option<f64>, ci: bool| -> Vec<(f64, f64, f64, f64)> {
            teams
                .iter()
                .filter_map(|&n| {
                    let xs: Vec<f64> = of(n).into_iter().filter(solved).filter_map(value).collect();
                    let s = Summary::of(&xs)?;
                    let half = if ci { s.ci95 } else { s.sd }.unwrap_or(0.0);
                    Some((f64::from(n), s.mean, s.mean - half, s.mean + half))
                })
                .collect()
        };
    let time = |r: &Record| r.planning_time_s.unwrap_or(r.wall_time_s);
    let ratios: Vec<(f64, f64, bool)> = records
        .iter()
        .filter(|r| r.outcome == Outcome::Solved)
        .filter_map(|r| Some((x(r), r.makespan_ratio()?, true)))
        .collect();
    let top_ratio = ratios.iter().map(|p| p.1).fold(1.0, f64::max);
    let what = format!(
        "{} seeds each, {} s limit",
        meta.seeds.len(),
        meta.time_limit_s
    );
    let charts = [
        ByTeam {
            file: "scale_planning_time.svg",
            title: format!("Planning time against team size ({what})"),
            y_desc: "planning time (s)",
            points: records
                .iter()
                .map(|r| (x(r), time(r), r.outcome == Outcome::Solved))
                .collect(),
            bars: mean_bars(&|r| r.planning_time_s, true),
            bar_label: "mean ± 95% CI (solved)",
            line: Some((
                meta.time_limit_s,
                format!("time limit ({} s)", meta.time_limit_s),
            )),
            y_range: None,
            y_label_max: f64::INFINITY,
            empty_note: "no runs",
        },
        ByTeam {
            file: "scale_success.svg",
            title: format!("Success rate against team size ({what})"),
            y_desc: "solved (%)",
            points: vec![],
            bars: teams
                .iter()
                .filter_map(|&n| {
                    let rs = of(n);
                    let k = rs.iter().filter(|r| r.outcome == Outcome::Solved).count();
                    let (lo, hi) = wilson95(k, rs.len())?;
                    let rate = k as f64 / rs.len() as f64;
                    Some((f64::from(n) - 0.3, 100.0 * rate, 100.0 * lo, 100.0 * hi))
                })
                .collect(),
            bar_label: "solved, with Wilson 95% interval",
            line: None,
            // Above 100 %: room for the legend.
            y_range: Some((0.0, 130.0)),
            y_label_max: 100.0,
            empty_note: "no runs",
        },
        ByTeam {
            file: "scale_makespan.svg",
            title: format!("Makespan against team size ({what})"),
            y_desc: "makespan (s)",
            points: records
                .iter()
                .filter(|r| r.outcome == Outcome::Solved)
                .filter_map(|r| Some((x(r), r.makespan_s?, true)))
                .collect(),
            bars: mean_bars(&|r| r.makespan_s, true),
            bar_label: "mean ± 95% CI",
            line: None,
            y_range: None,
            y_label_max: f64::INFINITY,
            empty_note: "no run was solved",
        },
        ByTeam {
            file: "scale_makespan_ratio.svg",
            title: format!("Makespan ÷ lower bound against team size ({what})"),
            y_desc: "makespan ÷ lower bound",
            points: ratios,
            bars: mean_bars(&|r| r.makespan_ratio(), false),
            bar_label: "mean ± sd",
            line: Some((1.0, "lower bound".into())),
            // From just below 1 (no plan beats its bound), room for the legend above.
            y_range: Some((0.9, 1.0 + (top_ratio - 1.0) * 1.6 + 0.05)),
            y_label_max: f64::INFINITY,
            empty_note: "no solved run reported a makespan lower bound",
        },
    ];
    charts.iter().map(|c| by_team(c, &teams, out)).collect()
}
