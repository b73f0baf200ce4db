//! The dense collision check: every robot and every object at every 240 Hz
//! instant of the plan, with long contacts folded into one report per run.

use super::motion::Motions;
use super::timeline::{Holder, ObjectAt, Timeline};
use super::{DT, MAX_COLLISION_REPORTS_PER_PAIR, Violation};
use geom::{
    Attachment, Body, Checker, Contact, Meeting, ObjectFilter, ObjectLayout, RobotState,
    StaticScene,
};
use hcsp_core::Deadline;
use hcsp_core::{ActionSpan, FixedId, MovableId, Pose, RobotId, SIMULATION_HZ};
use kin::Scenario;

/// The instants the check looks at: k·DT from 0 to the makespan, each
/// trajectory's end and each span's end, in increasing order and without
/// duplicates. Produced one at a time: a plan's duration comes from a file,
/// so nothing is allocated in proportion to it (a plan ending at t = 1e7 asked
/// for 19 GB up front).
pub(crate) fn sample_times(
    motions: &Motions,
    robots: usize,
    spans: &[Option<ActionSpan>],
) -> SampleTimes {
    let makespan = motions.makespan();
    let mut extra: Vec<f64> = (0..robots).map(|r| motions.end(RobotId::new(r))).collect();
    extra.extend(
        spans
            .iter()
            .flatten()
            .map(|s| s.end)
            .filter(|t| t.is_finite() && *t >= 0.0 && *t <= makespan),
    );
    extra.sort_by(f64::total_cmp);
    SampleTimes {
        k: 0,
        steps: steps_in(makespan),
        extra,
        next_extra: 0,
        last: None,
    }
}

/// The merge of the 240 Hz grid with the sorted extra instants, as sorting
/// both together and dropping each value within 1e-12 of the one kept before
/// it would give.
#[derive(Debug)]
pub(crate) struct SampleTimes {
    /// The next grid index.
    k: usize,
    /// The last grid index.
    steps: usize,
    extra: Vec<f64>,
    next_extra: usize,
    last: Option<f64>,
}

impl Iterator for SampleTimes {
    type Item = f64;

    fn next(&mut self) -> Option<f64> {
        loop {
            let grid = (self.k <= self.steps).then(|| self.k as f64 / SIMULATION_HZ);
            let extra = self.extra.get(self.next_extra).copied();
            let t = match (grid, extra) {
                (Some(g), Some(e)) if e.total_cmp(&g).is_lt() => {
                    self.next_extra += 1;
                    e
                }
                (Some(g), _) => {
                    self.k += 1;
                    g
                }
                (None, Some(e)) => {
                    self.next_extra += 1;
                    e
                }
                (None, None) => return None,
            };
            if self.last.is_some_and(|l| (t - l).abs() <= 1e-12) {
                continue;
            }
            self.last = Some(t);
            return Some(t);
        }
    }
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

/// The objects attached to a robot at `t` against the fixed objects and the other objects
/// (`everything` has each object where it is at `t`).
///
/// A held object is a rigid part of its robot: any touch collides (a link's rule), with one
/// exception, the support it was picked from, which it may rest on (within the resting
/// tolerance) at the grasp instant itself. (At the release instant the object already rests:
/// [`Timeline::objects_at`].) An object only touching its robot, within the grasp window
/// before a grasp or after a release, is at rest and keeps the resting rule. Two attached
/// objects are left to `robot_vs_robot`, which is strict for them.
fn attached_objects(
    scenario: &Scenario,
    timeline: &Timeline,
    t: f64,
    objects: &[ObjectAt],
    everything: &ObjectLayout,
    contacts: &mut Vec<Contact>,
) {
    let p = scenario.problem();
    let scene = scenario.scene();
    for (m, o) in objects.iter().enumerate() {
        let (robot, held) = match o.holder {
            Holder::Nobody => continue,
            Holder::Held(r) => (r, true),
            Holder::Touching(r) => (r, false),
        };
        let id = MovableId::new(m);
        let body = Body::Held { robot, object: id };
        let support: Option<FixedId> = timeline.holds[m]
            .iter()
            .find(|h| (t - h.grasp_t).abs() <= super::TIME_TOLERANCE)
            .map(|h| p.region(p.plan.action(h.transit).to).on);
        let rule = |f: FixedId| {
            if !held || Some(f) == support {
                Meeting::Rest
            } else {
                Meeting::Touch
            }
        };
        if let Some(f) = everything.object_vs_scene_by(id, scene, rule) {
            contacts.push(Contact {
                a: body,
                b: Body::Fixed(f),
            });
        }
        for (n, other) in objects.iter().enumerate() {
            let other_id = MovableId::new(n);
            if n == m || other.holder != Holder::Nobody {
                continue;
            }
            let meeting = if held { Meeting::Touch } else { Meeting::Rest };
            if everything.objects_meet(id, other_id, meeting) {
                contacts.push(Contact {
                    a: body,
                    b: Body::Movable(other_id),
                });
            }
        }
    }
}

/// How many instants the dense check samples between looks at the clock.
const CLOCK_EVERY: usize = 32;

/// Runs the dense check, appending a [`Violation::Collision`] per run to
/// `out`. Returns the number of instants checked: `Err` with those done so
/// far when `deadline` passed first (the clock is read every
/// [`CLOCK_EVERY`] instants).
pub(crate) fn check(
    scenario: &Scenario,
    motions: &Motions,
    spans: &[Option<ActionSpan>],
    timeline: &Timeline,
    out: &mut Vec<Violation>,
    deadline: &Deadline,
) -> Result<usize, usize> {
    let p = scenario.problem();
    let robots: Vec<RobotId> = p.robot_ids().collect();
    let scene = scenario.scene();
    // Movable objects are queried against an empty fixed scene, so that a
    // robot touching a table does not hide it touching an object as well.
    let no_fixed = StaticScene::new(&[]).ok();
    let mut layout = scenario.initial_layout().clone();
    // Every object where it is, held or not: the held ones are checked here as rigid parts of
    // their robots, against the scene and the other objects.
    let mut everything = scenario.initial_layout().clone();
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

    let mut instants = 0;
    let mut timed_out = false;
    for (k, t) in sample_times(motions, robots.len(), spans).enumerate() {
        if k % CLOCK_EVERY == 0 && deadline.passed() {
            timed_out = true;
            break;
        }
        instants = k + 1;
        for &r in &robots {
            let model = scenario.model(r);
            model.fk(&motions.at(r, t), &mut poses[r.index()]);
            tcp[r.index()] = poses[r.index()][model.tcp_link()];
        }
        timeline.objects_at(t, &tcp, &mut objects);
        attached.iter_mut().for_each(|a| *a = None);
        for (m, o) in objects.iter().enumerate() {
            let id = MovableId::new(m);
            everything.set_pose(id, &o.pose);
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
            // The links alone against the world: what the robot holds (or touches at a grasp
            // or release) is checked below, by the validator's own rule.
            let links = RobotState { held: None, ..s };
            contacts.extend(checker.self_collision(&s));
            contacts.extend(checker.robot_vs_world(&links, scene, &layout, ObjectFilter::None));
            contacts.extend(checker.robot_vs_world(
                &links,
                no_fixed.as_ref().unwrap_or(scene),
                &layout,
                ObjectFilter::All,
            ));
            for &other in &robots[i + 1..] {
                contacts.extend(checker.robot_vs_robot(&s, &state(other)));
            }
        }
        attached_objects(scenario, timeline, t, &objects, &everything, &mut contacts);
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
    if timed_out {
        Err(instants)
    } else {
        Ok(instants)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The instants as they were computed before streaming: all of them in
    /// one vector, sorted, close ones dropped.
    fn collected(steps: usize, extra: &[f64]) -> Vec<f64> {
        let mut times: Vec<f64> = (0..=steps).map(|k| k as f64 / SIMULATION_HZ).collect();
        times.extend_from_slice(extra);
        times.sort_by(f64::total_cmp);
        times.dedup_by(|a, b| (*a - *b).abs() <= 1e-12);
        times
    }

    #[test]
    fn streamed_instants_are_the_collected_ones() {
        let cases: [&[f64]; 4] = [
            &[],
            &[0.0, 0.5, 0.5, 1.0 / 240.0, 0.123, 2.0],
            &[1e-13, 1.0 / 240.0 + 1e-13, 0.999_999_999_999_9, 1.0],
            &[0.25, 0.0, 0.75, 0.3, 0.3 + 1e-12, 0.3 + 2e-12],
        ];
        for extra in cases {
            let mut sorted = extra.to_vec();
            sorted.sort_by(f64::total_cmp);
            let streamed: Vec<f64> = SampleTimes {
                k: 0,
                steps: 480,
                extra: sorted,
                next_extra: 0,
                last: None,
            }
            .collect();
            assert_eq!(streamed, collected(480, extra), "{extra:?}");
        }
    }
}
