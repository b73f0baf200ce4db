//! Step 4 — composite motion planning (Section III-E).
//!
//! Step 3's roadmaps become one drrt [`CompositeProblem`](drrt::CompositeProblem):
//! per robot its segments in order, the fixed scene, the movable objects at
//! their initial poses (drrt moves them as robots grasp and place them), and
//! the orderings ≺ of the task plan together with those Step 1 added. Then
//! either the asynchronous plan — drrt's prioritized planning
//! ([`drrt::prioritized`]: robot by robot, each timed around those ranked
//! above it where their paths meet; within 80 % of the step's time; kept only where it is no
//! longer than the synchronous plan), else the synchronous plan of the same problem (a
//! lockstep plan is an asynchronous plan too), else its composite search
//! ([`drrt::plan`]: robots move independently, waiting only where they must) —
//! or the synchronous baseline
//! ([`drrt::synchronous`]: the k-th actions of all robots start and end
//! together) turns them into timed trajectories and an action schedule.
//!
//! A failure is typed: the search ran out of iterations or time, the lockstep
//! execution collides (the colliding bodies are named in the cause) or cannot
//! meet an ordering, or the composite problem is malformed (a bug upstream).

use crate::motion::Roadmaps;
use crate::placements::Placements;
use crate::standing::Standing;
use crate::streams::{Purpose, stream};
use drrt::{CompositeProblem, DrrtError, SearchStats};
use geom::{Body, Checker, Contact, GeomError};
use hcsp_core::{
    ActionId, ActionKind, ActionSpan, BasePose, Cause, ConstraintKind, Counters, Ordering, RobotId,
    StepStats, Subject, Trajectory,
};
use kin::Scenario;
use prm::{BaseRoadmap, BaseSpace, Params};
use std::time::Instant;

/// How the robots are scheduled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Schedule {
    /// Each robot at its own pace, waiting only for collisions and orderings.
    #[default]
    Async,
    /// All robots start and end their k-th action together (the baseline).
    Sync,
}

impl Schedule {
    /// The name the CLI and the run record use: `async` or `sync`.
    pub fn name(self) -> &'static str {
        match self {
            Schedule::Async => "async",
            Schedule::Sync => "sync",
        }
    }
}

impl std::fmt::Display for Schedule {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How Step 4 searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompositeOptions {
    /// Asynchronous search or synchronous baseline.
    pub schedule: Schedule,
    /// Iterations of the asynchronous search before giving up.
    pub max_iterations: usize,
    /// Wall-clock deadline of the asynchronous search.
    pub deadline: Option<Instant>,
    /// drrt's greedy expansion along the individual shortest paths.
    pub greedy: bool,
    /// drrt's re-timing of waits after the search.
    pub retime: bool,
    /// Whether the asynchronous schedule first tries drrt's prioritized planning
    /// ([`drrt::prioritized`]: robots one after another, each timed around those
    /// planned before it), and searches the composite roadmap only if that fails.
    /// It has no gates: a waiting robot may wait anywhere clear of the others.
    pub prioritized: bool,
    /// Whether a transit that must wait for another action (≺) waits *before*
    /// driving off, not only at the end of its approach. drrt holds a robot back
    /// only on entering the goal of a completing segment, i.e. with its hand
    /// next to the object it is to grasp, where it is in the way of the robot
    /// that still has to put the object there. A gate is an extra zero-length
    /// base segment at the start of the transit that completes a stand-in action
    /// ordered after the same actions.
    pub gate_transits: bool,
    /// Nodes of prioritized planning's priority tree at most
    /// ([`drrt::PriorityOptions::max_nodes`]): a bound on its work, not its time.
    pub priority_nodes: usize,
}

impl Default for CompositeOptions {
    /// Asynchronous, prioritized planning first, drrt's defaults (20 000
    /// iterations, greedy, re-timed), no deadline, gated transits.
    fn default() -> Self {
        let d = drrt::Options::default();
        Self {
            schedule: Schedule::Async,
            max_iterations: d.max_iterations,
            deadline: None,
            greedy: d.greedy,
            retime: d.retime,
            prioritized: true,
            gate_transits: true,
            priority_nodes: drrt::PriorityOptions::default().max_nodes,
        }
    }
}

/// What Step 4 is asked to solve.
#[derive(Clone, Copy, Debug)]
pub struct CompositeRequest<'a> {
    /// The run's seed.
    pub seed: u64,
    /// Which attempt of Step 4 this is (a different one draws a different search).
    pub attempt: u64,
    /// Search options.
    pub options: CompositeOptions,
    /// Step 1's answer (for its added orderings).
    pub placements: &'a Placements,
    /// Step 3's answer.
    pub roadmaps: &'a Roadmaps,
}

/// Step 4's answer: the timed plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Composite {
    /// One trajectory per robot, in robot order.
    pub trajectories: Vec<Trajectory>,
    /// Start and end of every action, by action id.
    pub schedule: Vec<ActionSpan>,
    /// End time (s) of the last robot.
    pub makespan: f64,
    /// The makespan in 240 Hz steps.
    pub makespan_steps: u64,
    /// Per robot, per segment (Step 3's order): when its goal is reached (s).
    pub segment_ends: Vec<Vec<f64>>,
    /// The orderings the plan respects (task plan and added, without repeats).
    pub orderings: Vec<Ordering>,
    /// No plan of these Steps 1–3 values can be shorter (s): the longest path through the
    /// robots' sequences and ≺ of straight-line solo durations
    /// ([`drrt::CompositeProblem::makespan_lower_bound`]).
    pub makespan_lower_bound: f64,
    /// What drrt did.
    pub search: SearchStats,
    /// The step's statistics (samples = search iterations, collision checks = geom queries).
    pub stats: StepStats,
}

/// What went wrong in Step 4.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompositeError {
    /// The composite search (or the synchronous schedule) failed.
    #[error(transparent)]
    Drrt(#[from] DrrtError),
    /// geom refused a robot's state where it parks or where another robot
    /// ends an action (a held object that does not fit its robot).
    #[error("bad geometry: {0}")]
    Geometry(#[from] GeomError),
    /// A robot that has finished stays where its last action left it, and
    /// there it is in the way of another robot's later action (≺ says later):
    /// no schedule can solve that. Its last transition configuration must change.
    #[error(
        "{parked:?} parked after {last:?} blocks {blocked:?} of {other:?} (which must come later): {contact:?}"
    )]
    Parking {
        /// The robot that has finished.
        parked: RobotId,
        /// Its last action (whose transition configuration to change).
        last: ActionId,
        /// The robot in whose way it stands.
        other: RobotId,
        /// That robot's action.
        blocked: ActionId,
        /// The colliding pair.
        contact: Contact,
    },
}

/// Why Step 4 found no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Step 4 (composite motion, {schedule} schedule) failed: {error}")]
pub struct CompositeFailure {
    /// The schedule that was tried.
    pub schedule: Schedule,
    /// drrt's error, or the parking conflict found before searching.
    pub error: CompositeError,
    /// The cause for backtracking: Motion (limits, orderings), or CFree with the
    /// colliding bodies (synchronous collision).
    pub cause: Cause,
    /// What the step did before giving up.
    pub stats: StepStats,
}

impl CompositeFailure {
    /// Whether the run's deadline ended the step (not a cause to backtrack on: the run is out
    /// of time).
    pub fn timed_out(&self) -> bool {
        matches!(
            self.error,
            CompositeError::Drrt(DrrtError::TimeLimit { .. })
        )
    }
}

/// The orderings of the task plan followed by those Step 1 added, without repeats.
pub fn orderings(scenario: &Scenario, placements: &Placements) -> Vec<Ordering> {
    let mut all: Vec<Ordering> = scenario.problem().plan.orderings().to_vec();
    for o in &placements.added_orderings {
        if !all.contains(o) {
            all.push(*o);
        }
    }
    all
}

fn subject(body: Body) -> Subject {
    match body {
        Body::Fixed(f) => Subject::Fixed(f),
        Body::Movable(m) | Body::Held { object: m, .. } => Subject::Movable(m),
        Body::Link { robot, link } => Subject::RobotLink(robot, link),
    }
}

fn cause_of(error: &CompositeError) -> Cause {
    let error = match error {
        CompositeError::Drrt(e) => e,
        CompositeError::Geometry(_) => return Cause::new(ConstraintKind::Motion),
        CompositeError::Parking { last, contact, .. } => {
            return Cause::new(ConstraintKind::CFree)
                .at_action(*last)
                .with(subject(contact.a))
                .with(subject(contact.b));
        }
    };
    match error {
        DrrtError::SyncCollision { contact, .. } | DrrtError::StartInCollision { contact } => {
            Cause::new(ConstraintKind::CFree)
                .with(subject(contact.a))
                .with(subject(contact.b))
        }
        DrrtError::SyncOrdering { after, .. } => {
            Cause::new(ConstraintKind::Motion).at_action(*after)
        }
        DrrtError::Completion { action, .. } => {
            Cause::new(ConstraintKind::Motion).at_action(*action)
        }
        DrrtError::Discontinuous { robot, .. }
        | DrrtError::EmptySegment { robot, .. }
        | DrrtError::UnknownVertex { robot, .. }
        | DrrtError::Disconnected { robot, .. }
        | DrrtError::BadAttachment { robot, .. }
        | DrrtError::UnknownObject { robot, .. }
        | DrrtError::BadVelocity { robot, .. } => {
            Cause::new(ConstraintKind::Motion).with(Subject::Robot(*robot))
        }
        _ => Cause::new(ConstraintKind::Motion),
    }
}

/// Runs Step 4. (The failure is boxed: it is rare and large.)
pub fn solve(
    scenario: &Scenario,
    request: &CompositeRequest<'_>,
) -> Result<Composite, Box<CompositeFailure>> {
    let started = Instant::now();
    let options = request.options;
    let mut stats = StepStats::default();
    let orderings = orderings(scenario, request.placements);
    let fail = |error: CompositeError, mut stats: StepStats| {
        stats.failures += 1;
        stats.wall_time_s = started.elapsed().as_secs_f64();
        Box::new(CompositeFailure {
            schedule: options.schedule,
            cause: cause_of(&error),
            error,
            stats,
        })
    };
    match parking_conflict(scenario, request.roadmaps, &orderings) {
        Ok(None) => {}
        Ok(Some(conflict)) => return Err(fail(conflict, stats)),
        Err(e) => return Err(fail(e.into(), stats)),
    }
    // The problem without gates: prioritized planning's, and the one the lower bound is of
    // (gates are zero-length, so it bounds every schedule's plan).
    let plain = match CompositeProblem::new(
        request.roadmaps.tracks(scenario),
        scenario.scene(),
        scenario.initial_layout(),
        &orderings,
    ) {
        Ok(p) => p,
        Err(e) => return Err(fail(e.into(), stats)),
    };
    let makespan_lower_bound = plain.makespan_lower_bound();
    if options.schedule == Schedule::Async && options.prioritized {
        // Bounded by work (tree nodes, expansions per robot search), with the run's own
        // deadline as the outer limit only: a share of the remaining time would make the plan
        // depend on the machine's speed (which search ran out first).
        let priority = drrt::PriorityOptions {
            deadline: options.deadline,
            retime: options.retime,
            max_nodes: options.priority_nodes,
            ..drrt::PriorityOptions::default()
        };
        // Else (the tree found no plan within its budget) the synchronous plan of the same
        // problem, which is an asynchronous plan too; and failing that the composite search
        // below. Out of time, none of them.
        let plan = match drrt::prioritized(&plain, &priority) {
            Ok(plan) => no_longer_than_sync(&plain, options.deadline, plan),
            Err(e @ DrrtError::TimeLimit { .. }) => Err(e),
            Err(_) => drrt::synchronous_until(&plain, options.deadline),
        };
        match plan {
            Err(e @ DrrtError::TimeLimit { .. }) => return Err(fail(e.into(), stats)),
            Err(_) => {}
            Ok(plan) => {
                stats.samples = plan.stats.counters.iterations;
                stats.collision_checks = plan.stats.counters.geom_queries;
                stats.wall_time_s = started.elapsed().as_secs_f64();
                return Ok(Composite {
                    trajectories: plan.trajectories,
                    schedule: plan.schedule,
                    makespan: plan.makespan,
                    makespan_steps: plan.makespan_steps,
                    segment_ends: plan.segment_ends,
                    orderings,
                    makespan_lower_bound,
                    search: plan.stats,
                    stats,
                });
            }
        }
    }
    let n_actions = scenario.problem().plan.actions().len();
    let gate_of = |a: ActionId| ActionId::new(n_actions + a.index());
    // Gates are for the asynchronous search: in lockstep phases an action already waits for
    // the phase of its `before` actions (and a gate would be an extra phase of its own).
    let gated: Vec<ActionId> = if options.gate_transits && options.schedule == Schedule::Async {
        let mut g: Vec<ActionId> = orderings
            .iter()
            .map(|o| o.after)
            .filter(|&a| scenario.problem().plan.action(a).kind == ActionKind::Transit)
            .collect();
        g.sort();
        g.dedup();
        g
    } else {
        Vec::new()
    };
    let mut tracks = request.roadmaps.tracks(scenario);
    // Gate roadmaps: start and goal at the same configuration (two vertices).
    let mut gate_maps: Vec<(usize, usize, ActionId, BaseRoadmap)> = Vec::new();
    for (r, track) in tracks.iter().enumerate() {
        let spec = scenario.problem().robot(track.robot);
        for (k, seg) in track.segments.iter().enumerate() {
            let first = k == 0 || track.segments[k - 1].action != seg.action;
            if first && gated.contains(&seg.action) {
                let at = seg.config(seg.start).base;
                let space = BaseSpace::new(spec.base_limits);
                match BaseRoadmap::new(space, at, at, Params::default(), &mut |_: &BasePose| true) {
                    Ok(map) => gate_maps.push((r, k, seg.action, map)),
                    Err(_) => continue, // outside the limits: no gate, drrt will complain
                }
            }
        }
    }
    // Insert from the back so that earlier indices stay valid.
    for (r, k, action, map) in gate_maps.iter().rev() {
        let arm = tracks[*r].segments[*k]
            .config(tracks[*r].segments[*k].start)
            .arm;
        let gate = drrt::Segment::base(map, arm, gate_of(*action)).completing();
        tracks[*r].segments.insert(*k, gate);
    }
    let mut search_orderings = orderings.clone();
    for o in &orderings {
        if gated.contains(&o.after) {
            search_orderings.push(Ordering {
                before: o.before,
                after: gate_of(o.after),
            });
        }
    }
    let problem = match CompositeProblem::new(
        tracks,
        scenario.scene(),
        scenario.initial_layout(),
        &search_orderings,
    ) {
        Ok(p) => p,
        Err(e) => return Err(fail(e.into(), stats)),
    };
    let result = match options.schedule {
        Schedule::Async => {
            let mut rng = stream(request.seed, Purpose::Composite, request.attempt);
            let drrt_options = drrt::Options {
                max_iterations: options.max_iterations,
                deadline: options.deadline,
                greedy: options.greedy,
                retime: options.retime,
            };
            drrt::plan(&problem, &drrt_options, &mut rng)
        }
        Schedule::Sync => drrt::synchronous_until(&problem, options.deadline),
    };
    let plan = match result {
        Ok(p) => p,
        Err(e) => return Err(fail(e.into(), stats)),
    };
    let plan = match options.schedule {
        Schedule::Async => match no_longer_than_sync(&plain, options.deadline, plan) {
            Ok(p) => p,
            Err(e) => return Err(fail(e.into(), stats)),
        },
        Schedule::Sync => plan,
    };
    // The synchronous baseline's plan is of the problem without gates.
    let gates = if plan.stats.source == drrt::PlanSource::Synchronous {
        &[][..]
    } else {
        &gate_maps[..]
    };
    // Drop the gates again: spans of stand-in actions, and their segment ends.
    let schedule: Vec<ActionSpan> = plan
        .schedule
        .into_iter()
        .filter(|s| s.action.index() < n_actions)
        .collect();
    let mut segment_ends = plan.segment_ends;
    for (r, k, _, _) in gates.iter().rev() {
        segment_ends[*r].remove(*k);
    }
    stats.samples = plan.stats.counters.iterations;
    stats.collision_checks = plan.stats.counters.geom_queries;
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(Composite {
        trajectories: plan.trajectories,
        schedule,
        makespan: plan.makespan,
        makespan_steps: plan.makespan_steps,
        segment_ends,
        orderings,
        makespan_lower_bound,
        search: plan.stats,
        stats,
    })
}

/// A synchronous plan is an asynchronous plan too. Where the asynchronous `plan` is longer
/// than the synchronous baseline could be ([`drrt::synchronous_lower_bound`]), the baseline
/// is planned on the same problem without gates, `plain`, and the shorter of the two kept
/// (the work of both counted): so that an asynchronous plan is never longer than the
/// synchronous plan of the same Steps 1–3 values. Fails only out of time
/// ([`DrrtError::TimeLimit`]: keeping `plan` then would make the answer depend on
/// the machine's speed).
fn no_longer_than_sync(
    plain: &CompositeProblem,
    deadline: Option<Instant>,
    plan: drrt::CompositePlan,
) -> Result<drrt::CompositePlan, DrrtError> {
    let Ok(bound) = drrt::synchronous_lower_bound(plain) else {
        return Ok(plan);
    };
    if plan.makespan <= bound {
        return Ok(plan);
    }
    let sync = match drrt::synchronous_until(plain, deadline) {
        Ok(sync) => sync,
        Err(e @ DrrtError::TimeLimit { .. }) => return Err(e),
        Err(_) => return Ok(plan),
    };
    let (mut kept, other) = if sync.makespan < plan.makespan {
        (sync, plan.stats)
    } else {
        (plan, sync.stats)
    };
    kept.stats.counters.add(&other.counters);
    kept.stats.wall_time_s += other.wall_time_s;
    Ok(kept)
}

/// The first robot that, parked where its last segment ends (it stays there),
/// collides with another robot at the end of an action that must come after
/// that robot's last action; an error if geom refuses a robot's state.
fn parking_conflict(
    scenario: &Scenario,
    roadmaps: &Roadmaps,
    orderings: &[Ordering],
) -> Result<Option<CompositeError>, GeomError> {
    let plan = &scenario.problem().plan;
    // Orderings with a cycle order nothing here: the composite problem built
    // next refuses them with their own error.
    let Ok(precedence) = plan.precedence_with(orderings) else {
        return Ok(None);
    };
    let mut checker = Checker::new();
    for a in &roadmaps.robots {
        let Some(end) = a.segments.last() else {
            continue;
        };
        let parked = Standing::at(
            scenario,
            a.robot,
            &end.segment().config(end.segment().goal),
            None,
        );
        for b in roadmaps.robots.iter().filter(|b| b.robot != a.robot) {
            for s in b.segments.iter().filter(|s| s.completes) {
                if !precedence.precedes(end.action, s.action) {
                    continue;
                }
                let seg = s.segment();
                let there = Standing::at(scenario, b.robot, &seg.config(seg.goal), s.hold);
                if let Some(contact) = parked.touches(&there, scenario, &mut checker)? {
                    return Ok(Some(CompositeError::Parking {
                        parked: a.robot,
                        last: end.action,
                        other: b.robot,
                        blocked: s.action,
                        contact,
                    }));
                }
            }
        }
    }
    Ok(None)
}
