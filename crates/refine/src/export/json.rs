//! Writing the `hcsp-plan/2` JSON document (docs/plan-format.md; the types are in
//! [`super::plan_doc`]): the plan's trajectories, grasps, placements and orderings, and with
//! [`JsonSamples::Dense`] the state of everything every 1/240 s, streamed to the file.

use super::plan_doc::{
    ActionJson, ActionKindJson, FORMAT, FixedJson, KnotJson, MovableJson, OrderingJson, PlanJson,
    RegionJson, RobotJson, SampleJson,
};
use super::{ExportError, relative_path};
use crate::validate::DT;
use crate::validate::dense::steps_in;
use crate::validate::motion::Motions;
use crate::validate::timeline::{Holder, ObjectAt, Timeline};
use hcsp_core::{ActionKind, ActionSpan, Plan, Pose, SIMULATION_HZ};
use kin::Scenario;
use serde::Serialize;
use std::path::Path;

/// Whether the document carries dense samples (`refine solve --json-samples`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum JsonSamples {
    /// The trajectories' knots only (tens of kilobytes for a Fig. 1 plan).
    #[default]
    None,
    /// Also `dt` and one sample of every robot and object every 1/240 s (megabytes per plan:
    /// docs/plan-format.md): for tools that replay without kinematics of their own.
    Dense,
}

/// The largest JSON document [`write_json`] writes (bytes): 4 GiB, room for
/// a Fig. 1-sized plan of the longest supported duration
/// ([`MAX_PLAN_DURATION_S`](hcsp_core::input::MAX_PLAN_DURATION_S)). The
/// document holds one sample of every robot and object per 240 Hz instant,
/// so its size is duration × (robots + objects); past the cap the plan file
/// (`--out`), which holds only waypoints, is the way to keep the plan.
pub const MAX_JSON_BYTES: u64 = 4 << 30;

/// The `hcsp-plan/2` document of `plan`, with robot model paths relative to
/// `json_dir` (the folder the JSON file will be in; it must exist), and the dense samples
/// if asked for.
///
/// Fails if an action has no span in the schedule or lacks the value of one of its
/// variables (a transit's grasp, a transfer's placement), a robot model has no relative path
/// from `json_dir`, or (with samples) the plan lasts longer than the supported maximum. The
/// whole document is in memory: [`write_json`] streams the samples.
pub fn plan_json(
    scenario: &Scenario,
    plan: &Plan,
    json_dir: &Path,
    samples: JsonSamples,
) -> Result<PlanJson, ExportError> {
    let mut doc = head(scenario, plan, json_dir)?;
    if samples == JsonSamples::Dense {
        let (_, spans) = action_rows(scenario.problem(), plan)?;
        let motions = Motions::new(scenario.problem(), &plan.trajectories);
        let timeline = Timeline::new(scenario, plan, &motions, &spans);
        let samples = Samples::new(scenario, &motions, &timeline)?;
        let mut all = Vec::with_capacity(samples.steps + 1);
        samples
            .for_each(|s| {
                all.push(s);
                Ok::<(), std::convert::Infallible>(())
            })
            .unwrap_or_else(|e| match e {});
        doc.dt = Some(DT);
        doc.samples = Some(all);
    }
    Ok(doc)
}

/// Everything of the document but its samples.
fn head(scenario: &Scenario, plan: &Plan, json_dir: &Path) -> Result<PlanJson, ExportError> {
    let p = scenario.problem();
    let mut robots = Vec::with_capacity(p.robots.len());
    for r in p.robot_ids() {
        let robot = p.robot(r);
        let model = scenario.model(r);
        let links = model.link_names();
        let urdf = relative_path(json_dir, &robot.model)?;
        let trajectory = plan
            .trajectories
            .iter()
            .find(|t| t.robot == r)
            .ok_or_else(|| ExportError::Incomplete(format!("{} has no trajectory", robot.name)))?
            .waypoints
            .iter()
            .map(|w| KnotJson {
                t: w.t,
                q: w.q.to_array().to_vec(),
            })
            .collect();
        robots.push(RobotJson {
            name: robot.name.clone(),
            joints: model.joint_names().to_vec(),
            trajectory,
            urdf: Some(urdf.to_string_lossy().replace('\\', "/")),
            gripper_link: Some(robot.tcp_link.clone()),
            velocity_limits: model.velocity_limits().to_vec(),
            allowed_collisions: model
                .allowed_collision_pairs()
                .iter()
                .map(|&(a, b)| [links[a].clone(), links[b].clone()])
                .collect(),
        });
    }
    let fixed = p
        .fixed
        .iter()
        .map(|f| FixedJson {
            name: f.name.clone(),
            shape: (&f.shape).into(),
            pose: (&f.pose).into(),
        })
        .collect();
    let movable = p
        .movable
        .iter()
        .map(|m| MovableJson {
            name: m.name.clone(),
            shape: (&m.shape).into(),
            initial_pose: (&m.initial_pose).into(),
        })
        .collect();
    let regions = p
        .regions
        .iter()
        .map(|w| RegionJson {
            name: w.name.clone(),
            pose: (&w.frame).into(),
            half_extents: w.half_extents,
        })
        .collect();
    let (mut actions, _) = action_rows(p, plan)?;
    for (id, action) in p.plan.action_ids().zip(&mut actions) {
        let missing = |what: &str| {
            ExportError::Incomplete(format!("{} has no {what}", p.describe_action(id)))
        };
        action.config = plan
            .assignment
            .configs
            .get(&id)
            .map(|q| q.to_array().to_vec());
        match p.plan.action(id).kind {
            ActionKind::Transit => {
                let g = plan
                    .assignment
                    .grasps
                    .get(&id)
                    .ok_or_else(|| missing("grasp"))?;
                action.grasp = Some((&g.tcp_from_object).into());
            }
            ActionKind::Transfer => {
                let pose: &Pose = plan
                    .assignment
                    .placements
                    .get(&id)
                    .ok_or_else(|| missing("placement"))?;
                action.placement = Some(pose.into());
            }
        }
    }
    let added_orderings = plan
        .added_orderings
        .iter()
        .map(|o| OrderingJson {
            before: o.before.index(),
            after: o.after.index(),
        })
        .collect();
    Ok(PlanJson {
        format: FORMAT.to_string(),
        problem: p.name.clone(),
        seed: plan.seed,
        makespan_s: Some(plan.makespan()),
        makespan_lower_bound_s: plan.stats.makespan_lower_bound_s,
        robots,
        fixed,
        movable,
        regions,
        actions,
        added_orderings,
        dt: None,
        samples: None,
    })
}

/// The samples of a plan, computed one at a time (never all in memory).
struct Samples<'a> {
    scenario: &'a Scenario,
    motions: &'a Motions,
    timeline: &'a Timeline,
    /// The last sample's index: samples 0..=steps.
    steps: usize,
}

impl<'a> Samples<'a> {
    /// The samples of the plan the motions and timeline are of; fails if it
    /// lasts longer than the validator checks, rather than write (or loop)
    /// without bound.
    fn new(
        scenario: &'a Scenario,
        motions: &'a Motions,
        timeline: &'a Timeline,
    ) -> Result<Self, ExportError> {
        let makespan = motions.makespan();
        if makespan > hcsp_core::input::MAX_PLAN_DURATION_S {
            return Err(ExportError::Incomplete(format!(
                "the plan lasts {makespan} s, more than the supported maximum of {} s",
                hcsp_core::input::MAX_PLAN_DURATION_S
            )));
        }
        Ok(Self {
            scenario,
            motions,
            timeline,
            steps: steps_in(makespan),
        })
    }

    /// Calls `f` with every sample in time order, until it fails.
    fn for_each<E>(&self, mut f: impl FnMut(SampleJson) -> Result<(), E>) -> Result<(), E> {
        let mut scratch = self.scratch();
        (0..=self.steps).try_for_each(|k| f(self.sample(k, &mut scratch)))
    }

    /// Buffers for [`sample`](Self::sample): tcp poses and object states.
    fn scratch(&self) -> (Vec<Pose>, Vec<ObjectAt>) {
        let p = self.scenario.problem();
        (
            vec![Pose::identity(); p.robots.len()],
            vec![ObjectAt::default(); p.movable.len()],
        )
    }

    /// Sample `k` (at t = k · dt).
    fn sample(&self, k: usize, (tcp, objects): &mut (Vec<Pose>, Vec<ObjectAt>)) -> SampleJson {
        let p = self.scenario.problem();
        let t = k as f64 / SIMULATION_HZ;
        let q: Vec<_> = p.robot_ids().map(|r| self.motions.at(r, t)).collect();
        for r in p.robot_ids() {
            tcp[r.index()] = self.scenario.model(r).tcp_pose(&q[r.index()]);
        }
        self.timeline.objects_at(t, tcp, objects);
        let held = p
            .robot_ids()
            .map(|r| {
                objects
                    .iter()
                    .position(|o| o.holder == Holder::Held(r))
                    .map(|m| p.movable[m].name.clone())
            })
            .collect();
        SampleJson {
            t,
            q: q.iter().map(|c| c.to_array().to_vec()).collect(),
            held,
            objects: objects.iter().map(|o| (&o.pose).into()).collect(),
        }
    }
}

/// Serialised as the JSON array of the samples, computed as they are written.
impl Serialize for Samples<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeSeq;
        let mut seq = serializer.serialize_seq(Some(self.steps + 1))?;
        self.for_each(|s| seq.serialize_element(&s))?;
        seq.end()
    }
}

/// The document as written with dense samples: [`PlanJson`]'s fields in its order (its
/// `dt` and `samples` are `None`, so they are left out of `head`), then the samples streamed.
#[derive(Serialize)]
struct Streamed<'a> {
    #[serde(flatten)]
    head: &'a PlanJson,
    dt: f64,
    samples: Samples<'a>,
}

/// A writer that fails once more than `left` bytes have gone through it.
struct Capped<'w> {
    inner: &'w mut dyn std::io::Write,
    cap: u64,
    left: u64,
}

impl std::io::Write for Capped<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = buf.len() as u64;
        if n > self.left {
            return Err(std::io::Error::other(format!(
                "the JSON document grows past the cap of {} bytes",
                self.cap
            )));
        }
        self.left -= n;
        self.inner.write_all(buf)?;
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.inner.flush()
    }
}

/// Writes the `hcsp-plan/2` document of `plan` to `path` (its folder must exist; robot
/// models are named relative to it), atomically. With [`JsonSamples::Dense`] the samples are
/// streamed: the memory used does not grow with the plan's duration.
///
/// Fails as [`plan_json`] does, and with samples before writing anything if the document
/// would be larger than [`MAX_JSON_BYTES`] (estimated from a few samples; the write also
/// stops at the cap, leaving `path` as it was).
pub fn write_json(
    scenario: &Scenario,
    plan: &Plan,
    path: impl AsRef<Path>,
    samples: JsonSamples,
) -> Result<(), ExportError> {
    write_json_within(scenario, plan, path.as_ref(), samples, MAX_JSON_BYTES)
}

/// [`write_json`] with the cap given.
fn write_json_within(
    scenario: &Scenario,
    plan: &Plan,
    path: &Path,
    with: JsonSamples,
    cap: u64,
) -> Result<(), ExportError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let doc = head(scenario, plan, dir)?;
    let json = |source| ExportError::Json {
        path: path.to_path_buf(),
        source,
    };
    if with == JsonSamples::None {
        return write_capped(path, cap, &doc);
    }
    let (_, spans) = action_rows(scenario.problem(), plan)?;
    let motions = Motions::new(scenario.problem(), &plan.trajectories);
    let timeline = Timeline::new(scenario, plan, &motions, &spans);
    let samples = Samples::new(scenario, &motions, &timeline)?;
    // The longest of nine samples spread over the plan, times the number of
    // samples: numbers differ in length (0.0 at the start, long fractions in
    // motion), so one sample alone says little.
    let mut scratch = samples.scratch();
    let mut longest = 0u64;
    for i in 0..=8 {
        let sample = samples.sample(samples.steps * i / 8, &mut scratch);
        longest = longest.max(serde_json::to_vec(&sample).map_err(json)?.len() as u64 + 1);
    }
    let estimate = longest.saturating_mul(samples.steps as u64 + 1);
    if estimate > cap {
        return Err(ExportError::TooLarge {
            path: path.to_path_buf(),
            estimate,
            samples: samples.steps as u64 + 1,
            cap,
        });
    }
    write_capped(
        path,
        cap,
        &Streamed {
            head: &doc,
            dt: DT,
            samples,
        },
    )
}

/// Writes `value` as compact JSON to `path`, atomically, failing past `cap` bytes.
fn write_capped(path: &Path, cap: u64, value: &impl Serialize) -> Result<(), ExportError> {
    super::write_atomic_with(path, |w| {
        let mut capped = Capped {
            inner: w,
            cap,
            left: cap,
        };
        serde_json::to_writer(&mut capped, value).map_err(|source| ExportError::Json {
            path: path.to_path_buf(),
            source,
        })
    })
}

/// The abstract actions of `plan` with their time spans, in the task plan's
/// order, and the span of each action indexed by [`hcsp_core::ActionId`].
pub(crate) fn action_rows(
    p: &hcsp_core::Problem,
    plan: &Plan,
) -> Result<(Vec<ActionJson>, Vec<Option<ActionSpan>>), ExportError> {
    let mut spans: Vec<Option<ActionSpan>> = vec![None; p.plan.actions().len()];
    for s in &plan.schedule {
        if let Some(slot) = spans.get_mut(s.action.index())
            && slot.is_none()
        {
            *slot = Some(*s);
        }
    }
    let mut actions = Vec::with_capacity(spans.len());
    for id in p.plan.action_ids() {
        let a = p.plan.action(id);
        let span = spans[id.index()].ok_or_else(|| {
            ExportError::Incomplete(format!(
                "{} has no span in the schedule",
                p.describe_action(id)
            ))
        })?;
        actions.push(ActionJson {
            robot: p.robot(a.robot).name.clone(),
            kind: match a.kind {
                ActionKind::Transit => ActionKindJson::Transit,
                ActionKind::Transfer => ActionKindJson::Transfer,
            },
            object: p.object(a.object).name.clone(),
            from: a.from.map(|w| p.region(w).name.clone()),
            to: p.region(a.to).name.clone(),
            start: span.start,
            end: span.end,
            config: None,
            grasp: None,
            placement: None,
        });
    }
    Ok((actions, spans))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::refinement::{self, Silent, SolveOptions};

    /// The streamed document is the in-memory one, byte for byte; one
    /// estimated above the cap is refused before anything is written, and one
    /// that grows past the cap as it is written leaves no file behind.
    #[test]
    fn the_json_is_streamed_and_capped() {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/single.ron");
        let scenario = Scenario::load(file).expect("scenario");
        let plan = refinement::solve(&scenario, &SolveOptions::default(), &mut Silent)
            .expect("single solves");
        let dir = std::env::temp_dir().join(format!("refine-json-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch");
        let path = dir.join("plan.json");
        let whole = serde_json::to_vec(
            &plan_json(&scenario, &plan, &dir, JsonSamples::Dense).expect("doc"),
        )
        .expect("encode");
        write_json(&scenario, &plan, &path, JsonSamples::Dense).expect("written");
        assert_eq!(std::fs::read(&path).expect("read"), whole);
        std::fs::remove_file(&path).expect("clean");

        let cap = whole.len() as u64 / 4;
        let e = write_json_within(&scenario, &plan, &path, JsonSamples::Dense, cap)
            .expect_err("too large");
        let ExportError::TooLarge {
            estimate, samples, ..
        } = e
        else {
            panic!("{e}")
        };
        assert_eq!(samples, steps_in(plan.makespan()) as u64 + 1);
        // The estimate is of the right size: within a factor of 2 of the truth.
        let size = whole.len() as f64;
        assert!(
            (size / 2.0..size * 2.0).contains(&(estimate as f64)),
            "{estimate} vs {size}"
        );
        assert!(!path.exists());

        // The write itself stops at the cap, whatever the estimate said.
        let mut sink = Vec::new();
        let mut capped = Capped {
            inner: &mut sink,
            cap: 1000,
            left: 1000,
        };
        let doc = plan_json(&scenario, &plan, &dir, JsonSamples::Dense).expect("doc");
        let e = serde_json::to_writer(&mut capped, &doc).expect_err("past the cap");
        assert!(e.to_string().contains("past the cap of 1000 bytes"), "{e}");
        assert!(sink.len() <= 1000, "{}", sink.len());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
