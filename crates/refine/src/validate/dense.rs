//! The dense collision check: every robot and every object at every 240 Hz
//! instant of the plan, with long contacts folded into one report per run.

use super::motion::Motions;
use super::timeline::{Holder, ObjectAt, Timeline};
use super::{DT, MAX_COLLISION_REPORTS_PER_PAIR, MAX_MAKESPAN, Violation};
use geom::{Attachment, Body, Checker, Contact, ObjectFilter, RobotState, StaticScene};
use hcsp_core::{ActionSpan, MovableId, Pose, RobotId, SIMULATION_HZ};
use kin::Scenario;

/// The instants the check looks at: k·DT from 0 to the makespan, each
/// trajectory's end and each span's end, sorted and without duplicates.
pub(crate) fn sample_times(
    motions: &Motions,
    robots: usize,
    spans: &[Option<ActionSpan>],
) -> Vec<f64> {
    let makespan = motions.makespan();
    let steps = steps_in(makespan);
    let mut times: Vec<f64> = (0..=steps).map(|k| k as f64 / SIMULATION_HZ).collect();
    times.extend((0..robots).map(|r| motions.end(RobotId::new(r))));
    times.extend(
        spans
            .iter()
            .flatten()
            .map(|s| s.end)
            .filter(|t| t.is_finite() && *t >= 0.0 && *t <= makespan),
    );
    times.sort_by(f64::total_cmp);
    times.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
    times
}

/// The number of whole 240 Hz steps in `seconds` (rounded down, ignoring
/// floating-point noise far below a step).
pub(crate) fn steps_in(seconds: f64) -> usize {
    (seconds / DT + 1e-6).floor().max(0.0) as usize
}

/// A pair of bodies colliding over consecutive samples.
#[derive(Clone, Copy, Debug)]
struct Run {
    a: Body,
    b: Body,
    first: f64,
    last: f64,
    /// Index of the last sample it was seen in.
    last_sample: usize,
    samples: usize,
    runs: usize,
}

/// Folds per-sample contacts into runs, at most
/// [`MAX_COLLISION_REPORTS_PER_PAIR`] reports per pair.
#[derive(Debug, Default)]
struct Runs {
    open: Vec<Run>,
    reported: Vec<Run>,
}

impl Runs {
    fn see(&mut self, c: Contact, t: f64, sample: usize) {
        if let Some(r) = self.open.iter_mut().find(|r| r.a == c.a && r.b == c.b) {
            if r.last_sample != sample {
                r.last = t;
                r.last_sample = sample;
                r.samples += 1;
            }
            return;
        }
        self.open.push(Run {
            a: c.a,
            b: c.b,
            first: t,
            last: t,
            last_sample: sample,
            samples: 1,
            runs: 1,
        });
    }

    /// Closes the runs not seen in `sample` (all of them with `None`).
    fn close_unseen(&mut self, sample: Option<usize>) {
        let mut i = 0;
        while i < self.open.len() {
            if Some(self.open[i].last_sample) == sample {
                i += 1;
                continue;
            }
            let run = self.open.swap_remove(i);
            let same = |r: &&mut Run| r.a == run.a && r.b == run.b;
            let earlier = self
                .reported
                .iter()
                .filter(|r| r.a == run.a && r.b == run.b)
                .count();
            if earlier >= MAX_COLLISION_REPORTS_PER_PAIR
                && let Some(last) = self.reported.iter_mut().rev().find(same)
            {
                last.last = run.last;
                last.samples += run.samples;
                last.runs += 1;
            } else {
                self.reported.push(run);
            }
        }
    }
}

/// Runs the dense check, appending a [`Violation::Collision`] per run to
/// `out`. Returns the number of instants checked.
pub(crate) fn check(
    scenario: &Scenario,
    motions: &Motions,
    spans: &[Option<ActionSpan>],
    timeline: &Timeline,
    out: &mut Vec<Violation>,
) -> usize {
    if motions.makespan() > MAX_MAKESPAN {
        return 0; // reported by the structure check; too long to sample
    }
    let p = scenario.problem();
    let robots: Vec<RobotId> = p.robot_ids().collect();
    let scene = scenario.scene();
    // Movable objects are queried against an empty fixed scene, so that a
    // robot touching a table does not hide it touching an object as well.
    let no_fixed = StaticScene::new(&[]).ok();
    let mut layout = scenario.initial_layout().clone();
    let shapes: Vec<_> = p.movable.iter().map(|m| m.shape).collect();
    // Scratch, sized once.
    let mut poses: Vec<Vec<Pose>> = robots
        .iter()
        .map(|&r| vec![Pose::identity(); scenario.model(r).link_count()])
        .collect();
    let mut tcp = vec![Pose::identity(); robots.len()];
    let mut objects = vec![ObjectAt::default(); p.movable.len()];
    let mut attached: Vec<Option<Attachment>> = vec![None; robots.len()];
    let mut contacts: Vec<Contact> = Vec::with_capacity(16);
    let mut checker = Checker::new();
    let mut runs = Runs::default();

    let times = sample_times(motions, robots.len(), spans);
    for (k, &t) in times.iter().enumerate() {
        for &r in &robots {
            let model = scenario.model(r);
            model.fk(&motions.at(r, t), &mut poses[r.index()]);
            tcp[r.index()] = poses[r.index()][model.tcp_link()];
        }
        timeline.objects_at(t, &tcp, &mut objects);
        attached.iter_mut().for_each(|a| *a = None);
        for (m, o) in objects.iter().enumerate() {
            let id = MovableId::new(m);
            match o.holder {
                Holder::Nobody => layout.set_pose(id, &o.pose),
                Holder::Held(r) | Holder::Touching(r) => {
                    layout.remove(id);
                    attached[r.index()] = Some(Attachment {
                        object: id,
                        shape: shapes[m],
                        link: scenario.model(r).tcp_link(),
                        link_from_object: o.tcp_from_object,
                    });
                }
            }
        }
        contacts.clear();
        let state = |r: RobotId| RobotState {
            geometry: scenario.geometry(r),
            link_poses: &poses[r.index()],
            held: attached[r.index()].as_ref(),
        };
        for (i, &r) in robots.iter().enumerate() {
            let s = state(r);
            contacts.extend(checker.self_collision(&s));
            contacts.extend(checker.robot_vs_world(&s, scene, &layout, ObjectFilter::None));
            contacts.extend(checker.robot_vs_world(
                &s,
                no_fixed.as_ref().unwrap_or(scene),
                &layout,
                ObjectFilter::All,
            ));
            for &other in &robots[i + 1..] {
                contacts.extend(checker.robot_vs_robot(&s, &state(other)));
            }
        }
        // Objects at rest against the scene and each other (held ones were
        // checked with their holder).
        for m in p.movable_ids() {
            if !layout.is_present(m) {
                continue;
            }
            if let Some(f) = layout.object_vs_scene(m, scene) {
                contacts.push(Contact {
                    a: Body::Movable(m),
                    b: Body::Fixed(f),
                });
            }
            for o in p.movable_ids().skip(m.index() + 1) {
                if layout.objects_collide(m, o) {
                    contacts.push(Contact {
                        a: Body::Movable(m),
                        b: Body::Movable(o),
                    });
                }
            }
        }
        for &c in &contacts {
            runs.see(c, t, k);
        }
        runs.close_unseen(Some(k));
    }
    runs.close_unseen(None);
    let mut reported = runs.reported;
    reported.sort_by(|x, y| x.first.total_cmp(&y.first));
    out.extend(reported.into_iter().map(|r| Violation::Collision {
        first: r.first,
        last: r.last,
        samples: r.samples,
        runs: r.runs,
        a: r.a,
        b: r.b,
        a_name: scenario.describe(r.a),
        b_name: scenario.describe(r.b),
    }));
    times.len()
}
