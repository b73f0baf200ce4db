//! A human-readable summary of a loaded problem (`refine inspect`).

use hcsp_core::{ActionKind, Problem};
use kin::Scenario;
use std::borrow::Cow;
use std::fmt::{self, Write as _};

/// What `refine inspect` prints: the world, the task plan, each object's
/// journey and the state of s0.
#[derive(Debug)]
pub struct Summary<'a> {
    scenario: &'a Scenario,
}

impl<'a> Summary<'a> {
    /// A summary of this scenario.
    pub fn new(scenario: &'a Scenario) -> Self {
        Self { scenario }
    }
}

/// `text` safe to print on a terminal: control characters (an escape
/// sequence that clears the screen, a carriage return that overwrites a line
/// with a fake `error:`) and invisible format characters (bidirectional
/// overrides) written as Rust escapes, as error messages write names with
/// `{:?}`; everything else, so every ordinary name, unchanged.
pub fn printable(text: &str) -> Cow<'_, str> {
    let unsafe_char = |c: char| c.is_control() || is_format(c);
    if !text.chars().any(unsafe_char) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if unsafe_char(c) {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// Unicode format characters (category Cf) that can reorder or hide text.
fn is_format(c: char) -> bool {
    matches!(c, '\u{ad}' | '\u{200b}'..='\u{200f}' | '\u{2028}'..='\u{202e}' | '\u{2060}'..='\u{206f}' | '\u{feff}' | '\u{fff9}'..='\u{fffb}')
}

/// `n` and the noun, singular for one: `1 robot`, `3 robots`; `plural` is the noun's plural.
pub fn counted(n: usize, singular: &str, plural: &str) -> String {
    format!("{n} {}", if n == 1 { singular } else { plural })
}

/// [`counted`] for a noun whose plural ends in "s".
fn counted_s(n: usize, noun: &str) -> String {
    counted(n, noun, &format!("{noun}s"))
}

fn region_list(p: &Problem, objects: impl Iterator<Item = hcsp_core::MovableId>) -> String {
    let names: Vec<Cow<'_, str>> = objects.map(|m| printable(&p.object(m).name)).collect();
    if names.is_empty() {
        "—".into()
    } else {
        names.join(" ")
    }
}

impl fmt::Display for Summary<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.scenario;
        let p = s.problem();
        writeln!(
            f,
            "{}: {}, {}, {}, {}, {}, {}",
            printable(&p.name),
            counted_s(p.robots.len(), "robot"),
            counted_s(p.fixed.len(), "fixed object"),
            counted_s(p.regions.len(), "region"),
            counted_s(p.movable.len(), "movable object"),
            counted_s(p.plan.actions().len(), "abstract action"),
            counted_s(p.plan.orderings().len(), "ordering")
        )?;
        writeln!(f, "robots:")?;
        for r in p.robot_ids() {
            let robot = p.robot(r);
            let model = s.model(r);
            let b = robot.start.base;
            let l = robot.base_limits;
            let base = if robot.is_fixed() {
                "base fixed".to_string()
            } else {
                format!("base x [{}, {}] y [{}, {}]", l.x[0], l.x[1], l.y[0], l.y[1])
            };
            writeln!(
                f,
                "  {:<4} {} ({}, {}), start ({:.2}, {:.2}, {:.2}), {base}, {}{}",
                printable(&robot.name),
                printable(model.name()),
                counted_s(model.joint_names().len(), "joint"),
                counted_s(model.link_count(), "link"),
                b.x,
                b.y,
                b.yaw,
                counted_s(p.plan.sequence(r).len(), "action"),
                if robot.return_to_start {
                    ", returns to start"
                } else {
                    ""
                }
            )?;
        }
        writeln!(f, "regions:")?;
        let finals = p.final_regions();
        // The objects of each region, initially and finally, in one pass over the
        // objects (not one per region: 10,000 of each would be 10⁸ steps).
        let mut initial: Vec<Vec<hcsp_core::MovableId>> = vec![Vec::new(); p.regions.len()];
        let mut last: Vec<Vec<hcsp_core::MovableId>> = vec![Vec::new(); p.regions.len()];
        for m in p.movable_ids() {
            initial[p.object(m).initial_region.index()].push(m);
            last[finals[m.index()].index()].push(m);
        }
        for w in p.region_ids() {
            let region = p.region(w);
            let initially = region_list(p, initial[w.index()].iter().copied());
            let finally = region_list(p, last[w.index()].iter().copied());
            writeln!(
                f,
                "  {:<4} on {}, {:.2} × {:.2} m; initially {initially}; finally {finally}",
                printable(&region.name),
                printable(&p.fixed_object(region.on).name),
                2.0 * region.half_extents[0],
                2.0 * region.half_extents[1],
            )?;
        }
        writeln!(f, "objects:")?;
        for m in p.movable_ids() {
            let object = p.object(m);
            let mut line = format!(
                "  {:<4} {}",
                printable(&object.name),
                printable(&p.region(object.initial_region).name)
            );
            for mv in p.plan.moves_of(m) {
                let t = p.plan.action(mv.transit);
                let _ = write!(
                    line,
                    " → {} ({} actions {}–{})",
                    printable(&p.region(mv.to).name),
                    printable(&p.robot(t.robot).name),
                    t.index,
                    t.index + 1
                );
            }
            writeln!(f, "{line}")?;
        }
        if let Some(goal) = &p.goal {
            writeln!(f, "goal:")?;
            for m in p.movable_ids() {
                if let Some(regions) = goal.regions_of(m) {
                    let names: Vec<Cow<'_, str>> = regions
                        .iter()
                        .map(|&w| printable(&p.region(w).name))
                        .collect();
                    writeln!(
                        f,
                        "  {:<4} in {}",
                        printable(&p.object(m).name),
                        names.join(" or ")
                    )?;
                }
            }
            for robot in &p.robots {
                if let Some(b) = robot.end_base {
                    writeln!(
                        f,
                        "  {:<4} ends at ({:.2}, {:.2}, {:.2}), arm at home",
                        printable(&robot.name),
                        b.x,
                        b.y,
                        b.yaw
                    )?;
                }
            }
            if p.needs_task_plan() {
                writeln!(
                    f,
                    "  no task plan in the file: `refine solve` plans one (`refine plan-task` writes it)"
                )?;
            }
        }
        writeln!(f, "orderings (≺):")?;
        if p.plan.orderings().is_empty() {
            writeln!(f, "  none")?;
        }
        for o in p.plan.orderings() {
            writeln!(
                f,
                "  {}  ≺  {}",
                printable(&p.describe_action(o.before)),
                printable(&p.describe_action(o.after))
            )?;
        }
        let transits = p
            .plan
            .actions()
            .iter()
            .filter(|a| a.kind == ActionKind::Transit)
            .count();
        writeln!(
            f,
            "motion problems: {} (3 per abstract action: base, arm to the transition configuration, arm home; {}, {})",
            3 * p.plan.actions().len(),
            counted_s(transits, "transit"),
            counted_s(p.plan.actions().len() - transits, "transfer")
        )?;
        write!(
            f,
            "initial state: collision-free ({} at their starts, {} at their initial poses)",
            counted_s(p.robots.len(), "robot"),
            counted_s(p.movable.len(), "object")
        )
    }
}

/// The problem's task plan in words: each robot's actions in order, then ≺ (what `refine
/// solve` prints of a task plan the task planner proposes).
pub fn task_plan_text(p: &Problem) -> String {
    let mut out = String::new();
    for r in p.robot_ids() {
        let seq = p.plan.sequence(r);
        if seq.is_empty() {
            let _ = writeln!(out, "  {}: no action", printable(&p.robot(r).name));
            continue;
        }
        let _ = writeln!(out, "  {}:", printable(&p.robot(r).name));
        for &a in seq {
            let _ = writeln!(out, "    {}", printable(&p.describe_action(a)));
        }
    }
    if p.plan.orderings().is_empty() {
        let _ = writeln!(out, "  ≺: none");
    }
    for o in p.plan.orderings() {
        let _ = writeln!(
            out,
            "  ≺ {}  before  {}",
            printable(&p.describe_action(o.before)),
            printable(&p.describe_action(o.after))
        );
    }
    out
}
