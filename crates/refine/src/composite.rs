//! Step 4 — composite motion planning (Section III-E).
//!
//! Step 3's roadmaps become one drrt [`CompositeProblem`](drrt::CompositeProblem):
//! per robot its segments in order, the fixed scene, the movable objects at
//! their initial poses (drrt moves them as robots grasp and place them), and
//! the orderings ≺ of the task plan together with those Step 1 added. Then
//! either the asynchronous search ([`drrt::plan`]: robots move independently,
//! waiting only where they must) or the synchronous baseline
//! ([`drrt::synchronous`]: the k-th actions of all robots start and end
//! together) turns them into timed trajectories and an action schedule.
//!
//! A failure is typed: the search ran out of iterations or time, the lockstep
//! execution collides (the colliding bodies are named in the cause) or cannot
//! meet an ordering, or the composite problem is malformed (a bug upstream).

use crate::motion::Roadmaps;
use crate::placements::Placements;
use crate::streams::{Purpose, stream};
use drrt::{CompositeProblem, DrrtError, SearchStats};
use geom::Body;
use hcsp_core::{ActionSpan, Cause, ConstraintKind, Ordering, StepStats, Subject, Trajectory};
use kin::Scenario;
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
}

impl Default for CompositeOptions {
    /// Asynchronous, drrt's defaults (20 000 iterations, greedy, re-timed), no deadline.
    fn default() -> Self {
        let d = drrt::Options::default();
        Self {
            schedule: Schedule::Async,
            max_iterations: d.max_iterations,
            deadline: None,
            greedy: d.greedy,
            retime: d.retime,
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
    /// What drrt did.
    pub search: SearchStats,
    /// The step's statistics (samples = search iterations, collision checks = geom queries).
    pub stats: StepStats,
}

/// Why Step 4 found no plan.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Step 4 (composite motion, {schedule:?}) failed: {error}")]
pub struct CompositeFailure {
    /// The schedule that was tried.
    pub schedule: Schedule,
    /// drrt's error.
    pub error: DrrtError,
    /// The cause for backtracking: Motion (limits, orderings), or CFree with the
    /// colliding bodies (synchronous collision).
    pub cause: Cause,
    /// What the step did before giving up.
    pub stats: StepStats,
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

fn cause_of(error: &DrrtError) -> Cause {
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
    let fail = |error: DrrtError, mut stats: StepStats| {
        stats.failures += 1;
        stats.wall_time_s = started.elapsed().as_secs_f64();
        Box::new(CompositeFailure {
            schedule: options.schedule,
            cause: cause_of(&error),
            error,
            stats,
        })
    };
    let problem = match CompositeProblem::new(
        request.roadmaps.tracks(scenario),
        scenario.scene(),
        scenario.initial_layout(),
        &orderings,
    ) {
        Ok(p) => p,
        Err(e) => return Err(fail(e, stats)),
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
        Schedule::Sync => drrt::synchronous(&problem),
    };
    let plan = match result {
        Ok(p) => p,
        Err(e) => return Err(fail(e, stats)),
    };
    stats.samples = plan.stats.iterations;
    stats.collision_checks = plan.stats.geom_queries;
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(Composite {
        trajectories: plan.trajectories,
        schedule: plan.schedule,
        makespan: plan.makespan,
        makespan_steps: plan.makespan_steps,
        segment_ends: plan.segment_ends,
        orderings,
        search: plan.stats,
        stats,
    })
}
