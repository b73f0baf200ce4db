//! Step 2 — transition configurations (Section III-C).
//!
//! For each transit–transfer pair of a robot (grasp m, then place it), with
//! Motion, Hold and the other robots still ignored: try grasps of m in a
//! random order (the Grasp constraint), for each sample base poses around the
//! object facing it and solve IK for the grasping configuration (Kin), check
//! it against the fixed scene and the objects Step 1 cached for the transit
//! (CFree, with m attached to the hand); then, with the *same* grasp, find the
//! placing configuration at m's Step-1 placement the same way.
//!
//! Around each transition configuration it also solves the straight-line approach and retreat
//! ([`ApproachRetreat`], module `lines`): in to the grasp along the grasp's axis and the object
//! lifted straight off its support, down onto the placement and back out along the axis, by IK
//! step by step, each point checked like the configuration itself. A side whose lines cannot be
//! solved fails like one whose configuration collides (Kin for IK, CFree for a collision). The
//! configuration holds the object [`LineOptions::support_clearance`] above where it rests, so
//! that the held object, a rigid part of the robot, is clear of its support.
//!
//! On failure the step names what blocked it: the constraint (Kin when IK
//! never succeeded, CFree when configurations were found but collided), the
//! body hit most often, and the Step-1 placement sample involved, so that
//! Step 1 can discard exactly that sample and keep the rest.

pub(crate) mod cost;
mod lines;
mod memo;
mod world;

/// The Grasp constraint's candidates live in kin, beside the kinematics they serve (the task
/// planner's reachability test uses them too).
pub use kin::{GripperSpec, grasp_candidates};
pub use lines::LineOptions;
pub use memo::PairMemo;

use crate::placements::{Placements, SampleRef};
use crate::streams::{Purpose, stream};
use geom::{Attachment, Body};
use hcsp_core::Deadline;
use hcsp_core::{
    ActionId, ActionKind, ArmConfig, Cause, ConstraintKind, Grasp, Pose, RobotConfig, RobotId,
    StepStats, Subject,
};
use kin::{BaseSampler, BaseSamplerOptions, IkOptions, IkSolver, Scenario};
use nalgebra::{Translation3, Vector3};
use rand::seq::SliceRandom;
use std::collections::BTreeMap;
use world::ActionWorld;

/// How Step 2 samples.
#[derive(Clone, Debug, PartialEq)]
pub struct TransitionOptions {
    /// The gripper, for grasp generation.
    pub gripper: GripperSpec,
    /// Base-pose sampling around the object.
    pub base: BaseSamplerOptions,
    /// Base poses tried per grasp, for the pick and for the place.
    pub bases_per_grasp: usize,
    /// Feasible pick–place pairs drawn per transit–transfer pair before the one with the
    /// shortest straight-line duration of the robot's work is kept (see `transitions/cost.rs`);
    /// 1 takes the first, as Step 2 without a cost would.
    pub candidates: usize,
    /// Inverse kinematics. Its tolerances apply to the tcp, while the validator's Hold
    /// tolerances ([`HOLD_POSITION_TOLERANCE`](crate::validate::HOLD_POSITION_TOLERANCE),
    /// [`HOLD_ANGLE_TOLERANCE`](crate::validate::HOLD_ANGLE_TOLERANCE)) apply to the object's
    /// frame, which the tcp's orientation error moves by the grasp's lever arm: the default
    /// keeps both well inside the validator's.
    pub ik: IkOptions,
    /// The straight-line approach and retreat around each transition configuration.
    pub lines: LineOptions,
    /// Deadline for the step (wall clock or stop flag): past it, [`solve`] stops between two
    /// pairs and fails with [`TransitionFailure::timed_out`] set. Only the outer
    /// limit: it never changes a result the step returns in time.
    pub deadline: Deadline,
}

impl Default for TransitionOptions {
    fn default() -> Self {
        Self {
            gripper: GripperSpec::default(),
            base: BaseSamplerOptions::default(),
            bases_per_grasp: 4,
            candidates: 4,
            // A fifth of the validator's position tolerance, and 0.1° (0.35 mm at a lever arm
            // of 0.2 m): at most about 0.55 mm at the object. IK's own defaults (the
            // validator's 1 mm and 0.5°) add up past the validator's 1 mm at the object: the
            // orientation error alone moves a point 0.2 m out by 1.75 mm.
            ik: IkOptions {
                position_tolerance: 2e-4,
                orientation_tolerance: 0.1_f64.to_radians(),
                ..IkOptions::default()
            },
            lines: LineOptions::default(),
            deadline: Deadline::none(),
        }
    }
}

/// What Step 2 is asked to solve.
#[derive(Clone, Debug)]
pub struct TransitionRequest<'a> {
    /// The run's seed.
    pub seed: u64,
    /// Sampling options.
    pub options: TransitionOptions,
    /// Step 1's answer: placements and the per-action obstacle cache.
    pub placements: &'a Placements,
    /// Per transit, which attempt this is (0 first): Step 3 asks for a new
    /// transition configuration of one action by bumping its attempt, which
    /// changes that pair's random stream and no other.
    pub attempts: &'a BTreeMap<ActionId, u64>,
}

/// The straight-line motions of the arm around one action's transition configuration, the
/// base standing at the configuration's base (see the [module docs](self)): what Step 3's
/// roadmaps connect to instead of the configuration itself, and what Step 4 follows as it is.
#[derive(Clone, Debug, PartialEq)]
pub struct ApproachRetreat {
    /// Into the transition configuration, which is its last point: for a grasp, along the
    /// grasp's approach axis from the pre-grasp configuration; for a placement, the held object
    /// straight down onto it from above. The action completes at its end.
    pub approach: Vec<ArmConfig>,
    /// Out of the transition configuration, which is its first point: for a grasp, the object
    /// lifted straight off its support; for a placement, the empty hand back along the
    /// approach axis.
    pub retreat: Vec<ArmConfig>,
}

/// The transition configuration and grasp of one transit–transfer pair.
#[derive(Clone, Debug, PartialEq)]
pub struct PairTransition {
    /// The grasp (γ), shared by the pick and the place.
    pub grasp: Grasp,
    /// Where the transit ends: the grasping configuration.
    pub pick: RobotConfig,
    /// Where the transfer ends: the placing configuration.
    pub place: RobotConfig,
    /// The approach to the grasp and the lift after it.
    pub pick_lines: ApproachRetreat,
    /// The descent onto the placement and the retreat after it.
    pub place_lines: ApproachRetreat,
}

/// Step 2's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct Transitions {
    /// v^q: the transition configuration at the end of each action.
    pub configs: BTreeMap<ActionId, RobotConfig>,
    /// v^g: the grasp of each transit (its transfer uses the same).
    pub grasps: BTreeMap<ActionId, Grasp>,
    /// The straight approach and retreat around each action's transition configuration.
    pub lines: BTreeMap<ActionId, ApproachRetreat>,
    /// IK calls, samples, collision checks, time spent.
    pub stats: StepStats,
}

/// Why Step 2 found no transition configuration for a pair.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Step 2 (transition configurations) failed: {detail}")]
pub struct TransitionFailure {
    /// The constraint, the action and the body that blocked it.
    pub cause: Cause,
    /// The Step-1 placement sample involved (where the object was to be
    /// picked from or placed), for Step 1 to discard.
    pub placement: Option<SampleRef>,
    /// Other Step-1 samples that may be to blame, most likely first: for a
    /// failed place, where the object was picked (its pose there decides
    /// which grasps, shared with the place, are possible) and the placements
    /// of movable objects the placing configurations hit. When discarding
    /// [`placement`](Self::placement) keeps failing, Step 1 discards these.
    pub alternatives: Vec<SampleRef>,
    /// The cause in words.
    pub detail: String,
    /// What the step did before giving up.
    pub stats: StepStats,
    /// Whether the step stopped at its [deadline](TransitionOptions::deadline)
    /// rather than for want of a configuration: `cause` then names the transit
    /// it had reached (its constraint kind means nothing), no sample is to
    /// blame, and the caller reports the time limit.
    pub timed_out: bool,
}

/// Runs Step 2 on every transit–transfer pair of the plan. (The failure is boxed: it is rare and large.)
///
/// Every call starts with an empty memo: for one-shot use and tests. A caller that runs Step 2
/// again after a backtrack (as the refinement does) should pass one memo to every run with
/// [`solve_remembering`], which returns the same answers with less work.
pub fn solve(
    scenario: &Scenario,
    request: &TransitionRequest<'_>,
) -> Result<Transitions, Box<TransitionFailure>> {
    solve_remembering(scenario, request, &mut PairMemo::new())
}

/// [`solve`], taking the pairs whose inputs have not changed since an earlier run from `memo`
/// and keeping the newly solved ones there: the refinement passes the same memo to every
/// Step-2 run of a solve. The answer is [`solve`]'s, bit for bit (see [`PairMemo`]).
pub fn solve_remembering(
    scenario: &Scenario,
    request: &TransitionRequest<'_>,
    memo: &mut PairMemo,
) -> Result<Transitions, Box<TransitionFailure>> {
    solve_with(scenario, request, Collisions::Checked, memo)
}

/// Whether Step 2 checks its samples for collisions as it draws them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Collisions {
    /// Base poses and IK solutions are checked (CFree) before one is taken:
    /// Step 2 as in the full refinement.
    Checked,
    /// The first IK solution is taken unchecked (the MERGE 1–3 variant, whose
    /// candidates reach the motion planner before Step 2's collision checks;
    /// [`check`] runs them later).
    Unchecked,
}

/// [`solve`], with or without the collision checks of the samples.
/// `memo` must only ever be used with one `collisions` mode (its keys leave the mode out).
pub(crate) fn solve_with(
    scenario: &Scenario,
    request: &TransitionRequest<'_>,
    collisions: Collisions,
    memo: &mut PairMemo,
) -> Result<Transitions, Box<TransitionFailure>> {
    let started = std::time::Instant::now();
    let problem = scenario.problem();
    let mut stats = StepStats::default();
    let mut configs = BTreeMap::new();
    let mut grasps = BTreeMap::new();
    let mut lines = BTreeMap::new();
    let mut ik = IkSolver::new();
    for transit in problem.plan.action_ids() {
        if problem.plan.action(transit).kind != ActionKind::Transit {
            continue;
        }
        let Some(transfer) = problem.plan.partner(transit) else {
            continue;
        };
        // The clock between pairs: each pair's sampling is bounded by its draws.
        if request.options.deadline.passed() {
            stats.wall_time_s = started.elapsed().as_secs_f64();
            return Err(Box::new(TransitionFailure {
                cause: Cause::new(ConstraintKind::Kin).at_action(transit),
                placement: None,
                alternatives: Vec::new(),
                detail: format!(
                    "stopped at its deadline at action {}",
                    problem.describe_action(transit)
                ),
                stats,
                timed_out: true,
            }));
        }
        match solve_pair(
            scenario,
            request,
            (transit, transfer),
            &configs,
            collisions,
            (&mut ik, memo),
            &mut stats,
        ) {
            Ok(pair) => {
                configs.insert(transit, pair.pick);
                configs.insert(transfer, pair.place);
                grasps.insert(transit, pair.grasp);
                lines.insert(transit, pair.pick_lines);
                lines.insert(transfer, pair.place_lines);
            }
            Err(PairError {
                cause,
                placement,
                alternatives,
            }) => {
                stats.wall_time_s = started.elapsed().as_secs_f64();
                stats.failures += 1;
                let detail = cause.describe(problem).to_string();
                return Err(Box::new(TransitionFailure {
                    cause,
                    placement,
                    alternatives,
                    detail,
                    stats,
                    timed_out: false,
                }));
            }
        }
    }
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(Transitions {
        configs,
        grasps,
        lines,
        stats,
    })
}

/// What blocked the samples of one side (pick or place) of a pair: bodies
/// hit by configurations IK found, and (only as a fallback) bodies that
/// ruled out every sampled base pose.
#[derive(Default)]
struct Blockers {
    ik_failures: u64,
    hits: BTreeMap<Subject, u64>,
    base_hits: BTreeMap<Subject, u64>,
}

/// The constraint subject a geom body stands for.
pub(crate) fn subject(body: Body) -> Subject {
    match body {
        Body::Fixed(f) => Subject::Fixed(f),
        Body::Movable(m) | Body::Held { object: m, .. } => Subject::Movable(m),
        Body::Link { robot, link } => Subject::RobotLink(robot, link),
    }
}

impl Blockers {
    fn record(&mut self, body: Body) {
        *self.hits.entry(subject(body)).or_default() += 1;
    }

    fn record_base(&mut self, body: Body) {
        *self.base_hits.entry(subject(body)).or_default() += 1;
    }

    fn cause(&self, action: ActionId, robot: RobotId, sample: Option<usize>) -> Cause {
        // The body hit most often (ties: the first in order) names the conflict.
        // Collisions of IK solutions say more than rejected base poses, which are
        // common near any table; those count only when no base pose was found at all.
        let most = |m: &BTreeMap<Subject, u64>| {
            m.iter()
                .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
                .map(|(s, _)| *s)
        };
        let no_base = self.ik_failures == 0 && self.hits.is_empty();
        let top = if no_base {
            most(&self.base_hits)
        } else {
            most(&self.hits)
        };
        let mut cause = match top {
            Some(s) => Cause::new(ConstraintKind::CFree)
                .with(Subject::Robot(robot))
                .with(s),
            None => Cause::new(ConstraintKind::Kin).with(Subject::Robot(robot)),
        }
        .at_action(action);
        cause.sample = sample;
        cause
    }
}

/// Why one pair failed: the cause, the sample to blame first, the others.
struct PairError {
    cause: Cause,
    placement: Option<SampleRef>,
    alternatives: Vec<SampleRef>,
}

impl PairError {
    fn new(cause: Cause) -> Self {
        Self {
            cause,
            placement: None,
            alternatives: vec![],
        }
    }
}

/// Where the robot of `transit` comes from (its previous action's transition configuration,
/// solved already because a robot's actions have increasing ids, or its start) and where its
/// next pick is, for [`cost::pair_cost`].
fn pair_context(
    problem: &hcsp_core::Problem,
    placements: &Placements,
    configs: &BTreeMap<ActionId, RobotConfig>,
    transit: ActionId,
) -> cost::Context {
    let action = problem.plan.action(transit);
    let spec = problem.robot(action.robot);
    let sequence = problem.plan.sequence(action.robot);
    let from = action
        .index
        .checked_sub(1)
        .and_then(|i| configs.get(&sequence[i]))
        .copied()
        .unwrap_or(spec.start);
    let next = sequence.get(action.index + 2).and_then(|&next| {
        let stay = placements
            .occupancies
            .iter()
            .find(|o| o.removed_by == Some(next))?;
        Some((stay.pose.translation.x, stay.pose.translation.y))
    });
    let others = configs
        .iter()
        .filter(|(a, _)| problem.plan.action(**a).robot != action.robot)
        .map(|(_, q)| (q.base.x, q.base.y))
        .collect();
    cost::Context {
        from,
        next,
        home: spec.home,
        others,
    }
}

fn solve_pair(
    scenario: &Scenario,
    request: &TransitionRequest<'_>,
    (transit, transfer): (ActionId, ActionId),
    configs: &BTreeMap<ActionId, RobotConfig>,
    collisions: Collisions,
    (ik, memo): (&mut IkSolver, &mut PairMemo),
    stats: &mut StepStats,
) -> Result<PairTransition, PairError> {
    let problem = scenario.problem();
    let placements = request.placements;
    let options = &request.options;
    let action = problem.plan.action(transit);
    let (robot, object) = (action.robot, action.object);
    let shape = problem.object(object).shape;
    // Where the object is picked: the stay that this transit ends.
    let stay = placements
        .occupancies
        .iter()
        .find(|o| o.removed_by == Some(transit));
    let Some(stay) = stay else {
        return Err(PairError::new(
            Cause::new(ConstraintKind::Grasp)
                .at_action(transit)
                .with(Subject::Movable(object)),
        ));
    };
    let pick_object = stay.pose;
    let pick_sample = stay
        .added_by
        .and_then(|t| placements.chosen.get(&t).map(|p| (t, p.sample)));
    let Some(place) = placements.chosen.get(&transfer) else {
        return Err(PairError::new(
            Cause::new(ConstraintKind::Contain)
                .at_action(transfer)
                .with(Subject::Movable(object)),
        ));
    };
    let place_sample = Some((transfer, place.sample));

    let attempt = request.attempts.get(&transit).copied().unwrap_or(0);
    let context = pair_context(problem, placements, configs, transit);
    let key = memo::PairInputs {
        attempt,
        pick_object: &stay.pose,
        place_object: &place.pose,
        pick_obstacles: placements.obstacles.get(&transit),
        place_obstacles: placements.obstacles.get(&transfer),
        context: &context,
    }
    .key();
    if let Some(pair) = memo.get(transit, &key) {
        stats.reused += 1;
        return Ok(pair);
    }
    let mut rng = stream(
        request.seed,
        Purpose::Transition {
            transit: transit.index(),
        },
        attempt,
    );
    // The robot's own gripper when its file gives one (fixtures/mixed_models.ron).
    let gripper = options.gripper.for_robot(problem.robot(robot));
    let mut candidates = grasp_candidates(&shape, &gripper);
    if candidates.is_empty() {
        return Err(PairError::new(
            Cause::new(ConstraintKind::Grasp)
                .at_action(transit)
                .with(Subject::Movable(object)),
        ));
    }
    candidates.shuffle(&mut rng);

    let model = scenario.model(robot);
    let mut pick_world = ActionWorld::new(scenario, robot, placements.obstacles.get(&transit));
    let mut place_world = ActionWorld::new(scenario, robot, placements.obstacles.get(&transfer));
    // The empty hand goes in to the object at rest, and backs out from it once it is placed:
    // the object is an obstacle to those lines (the cache leaves out the object it moves).
    let mut pick_line_world = ActionWorld::with(
        scenario,
        robot,
        placements.obstacles.get(&transit),
        Some((object, pick_object)),
    );
    let mut place_line_world = ActionWorld::with(
        scenario,
        robot,
        placements.obstacles.get(&transfer),
        Some((object, place.pose)),
    );
    // Straight up off a support is along its region's normal.
    let up_at = |region| problem.region(region).frame.rotation * Vector3::z();
    let (pick_up, place_up) = (up_at(action.to), up_at(problem.plan.action(transfer).to));
    let sampler = BaseSampler::new(options.base);
    let (mut pick_blockers, mut place_blockers) = (Blockers::default(), Blockers::default());
    let spec = problem.robot(robot);
    let home = spec.home;
    let mut picked_any = false;
    let velocity = model.velocity_limits();
    let (mut best, mut found) = (None::<(f64, PairTransition)>, 0usize);

    for gamma in candidates {
        stats.samples += 1;
        let attachment = Attachment {
            object,
            shape,
            link: model.tcp_link(),
            link_from_object: gamma,
        };
        let grasp = Grasp {
            object,
            tcp_from_object: gamma,
        };
        // `world` is the action's (the configuration and the lines that hold the object),
        // `line_world` the same with the object at rest (the lines with the hand empty).
        let mut side = |world: &mut ActionWorld<'_>,
                        line_world: &mut ActionWorld<'_>,
                        object_pose: &Pose,
                        (which, up): (lines::Side, Vector3<f64>),
                        blockers: &mut Blockers,
                        stats: &mut StepStats| {
            let carrying = which == lines::Side::Place;
            // Held a little above where the object rests (LineOptions::support_clearance).
            let raised =
                Translation3::from(up.normalize() * options.lines.support_clearance) * object_pose;
            let target_tcp = raised * gamma.inverse();
            let target = object_pose.translation.vector.into();
            for _ in 0..options.bases_per_grasp {
                let held = carrying.then_some(&attachment);
                let base = sampler.sample_for(spec, &target, &mut rng, |b| {
                    stats.samples += 1;
                    if collisions == Collisions::Unchecked {
                        return true;
                    }
                    match world.free(
                        &RobotConfig {
                            base: *b,
                            arm: home,
                        },
                        held,
                    ) {
                        Ok(()) => true,
                        Err(c) => {
                            blockers.record_base(c.b);
                            false
                        }
                    }
                })?;
                stats.ik_calls += 1;
                let Ok(arm) = ik.solve(
                    model,
                    &base,
                    &target_tcp,
                    Some(&home),
                    &mut rng,
                    &options.ik,
                ) else {
                    blockers.ik_failures += 1;
                    continue;
                };
                let q = RobotConfig { base, arm };
                // At its transition configuration the robot holds the object (Hold): it may touch the fingers.
                if collisions == Collisions::Checked
                    && let Err(c) = world.free(&q, Some(&attachment))
                {
                    blockers.record(c.b);
                    continue;
                }
                let solved = lines::solve(
                    which,
                    model,
                    &base,
                    arm,
                    &target_tcp,
                    up,
                    &options.lines,
                    &options.ik,
                    ik,
                    &mut rng,
                );
                stats.ik_calls += ik_steps(&options.lines);
                let Ok(lines) = solved else {
                    // IK along the line failed or jumped: kinematics, like IK at the configuration.
                    blockers.ik_failures += 1;
                    continue;
                };
                if collisions == Collisions::Checked
                    && let Some(c) =
                        line_contact(world, line_world, which, &base, &lines, &attachment)
                {
                    blockers.record(c.b);
                    continue;
                }
                return Some((q, lines));
            }
            None
        };
        let Some((pick, pick_lines)) = side(
            &mut pick_world,
            &mut pick_line_world,
            &pick_object,
            (lines::Side::Pick, pick_up),
            &mut pick_blockers,
            stats,
        ) else {
            continue;
        };
        picked_any = true;
        let Some((place_q, place_lines)) = side(
            &mut place_world,
            &mut place_line_world,
            &place.pose,
            (lines::Side::Place, place_up),
            &mut place_blockers,
            stats,
        ) else {
            continue;
        };
        let cost = cost::pair_cost(velocity, &context, &pick, &place_q);
        // Strictly lower only: among equal costs the first drawn stays (determinism).
        if best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((
                cost,
                PairTransition {
                    grasp,
                    pick,
                    place: place_q,
                    pick_lines,
                    place_lines,
                },
            ));
        }
        found += 1;
        if found >= options.candidates.max(1) {
            break;
        }
    }
    stats.collision_checks += pick_world.checks()
        + place_world.checks()
        + pick_line_world.checks()
        + place_line_world.checks();
    if let Some((_, pair)) = best {
        memo.insert(transit, key, pair.clone());
        return Ok(pair);
    }
    // Placements of movable objects that the configurations hit, in the
    // region the side works in: moving them may free the way.
    let region_of = |a: ActionId| problem.plan.action(a).to;
    let blocking = |blockers: &Blockers, region| -> Vec<SampleRef> {
        let mut hit: Vec<(u64, SampleRef)> = placements
            .occupancies
            .iter()
            .filter(|o| o.region == region && o.object != object)
            .filter_map(|o| {
                let n = *blockers.hits.get(&Subject::Movable(o.object))?;
                let t = o.added_by?;
                Some((n, (t, placements.chosen.get(&t)?.sample)))
            })
            .collect();
        hit.sort_by(|a, b| b.0.cmp(&a.0).then(a.1.cmp(&b.1)));
        hit.into_iter().map(|(_, s)| s).collect()
    };
    Err(if picked_any {
        // Every grasp that works at the pick failed at the place. The pick's
        // placement decides which grasps those are, so it may be to blame too.
        let mut alternatives: Vec<SampleRef> = pick_sample.into_iter().collect();
        alternatives.extend(blocking(&place_blockers, region_of(transfer)));
        PairError {
            cause: place_blockers.cause(transfer, robot, Some(place.sample)),
            placement: place_sample,
            alternatives,
        }
    } else {
        PairError {
            cause: pick_blockers.cause(transit, robot, pick_sample.map(|(_, s)| s)),
            placement: pick_sample,
            alternatives: blocking(&pick_blockers, region_of(transit)),
        }
    })
}

/// IK calls the lines of one side take at most (for the statistics: each step is one call).
fn ik_steps(o: &LineOptions) -> u64 {
    let steps = |d: f64| (d / o.step.max(1e-4)).ceil().max(1.0) as u64;
    steps(o.approach_distance) + steps(o.lift_height)
}

/// The first contact along a side's lines, the transition configuration (checked before)
/// left out: the points where the object is held checked in `world` holding it, those with
/// the hand empty in `line_world`, where the object rests.
fn line_contact(
    world: &mut ActionWorld<'_>,
    line_world: &mut ActionWorld<'_>,
    which: lines::Side,
    base: &hcsp_core::BasePose,
    lines: &ApproachRetreat,
    attachment: &Attachment,
) -> Option<geom::Contact> {
    let into = &lines.approach[..lines.approach.len().saturating_sub(1)];
    let out = lines.retreat.get(1..).unwrap_or(&[]);
    let (held, empty) = match which {
        lines::Side::Pick => (out, into),
        lines::Side::Place => (into, out),
    };
    let at = |arm: &ArmConfig| RobotConfig {
        base: *base,
        arm: *arm,
    };
    held.iter()
        .find_map(|arm| world.free(&at(arm), Some(attachment)).err())
        .or_else(|| {
            empty
                .iter()
                .find_map(|arm| line_world.free(&at(arm), None).err())
        })
}

/// Step 2's collision check of transition configurations already drawn, for
/// the merged variants ([`crate::merged`]): every pick and place
/// configuration in `transitions`, holding its object, against the fixed
/// scene, itself and the objects `placements` caches for its action, and the points of its
/// approach and retreat — the checks [`solve`] makes of each IK solution before taking it. The first
/// configuration that collides names the cause.
pub(crate) fn check(
    scenario: &Scenario,
    placements: &Placements,
    transitions: &Transitions,
    stats: &mut StepStats,
) -> Result<(), Cause> {
    let problem = scenario.problem();
    for transit in problem.plan.action_ids() {
        let action = problem.plan.action(transit);
        if action.kind != ActionKind::Transit {
            continue;
        }
        let Some(transfer) = problem.plan.partner(transit) else {
            continue;
        };
        let robot = action.robot;
        let missing = Cause::new(ConstraintKind::Kin)
            .with(Subject::Robot(robot))
            .at_action(transit);
        let Some(grasp) = transitions.grasps.get(&transit) else {
            return Err(missing);
        };
        let attachment = Attachment {
            object: action.object,
            shape: problem.object(action.object).shape,
            link: scenario.model(robot).tcp_link(),
            link_from_object: grasp.tcp_from_object,
        };
        for (a, which) in [(transit, lines::Side::Pick), (transfer, lines::Side::Place)] {
            let (Some(q), Some(lines)) = (transitions.configs.get(&a), transitions.lines.get(&a))
            else {
                return Err(missing);
            };
            let obstacles = placements.obstacles.get(&a);
            let resting = match which {
                lines::Side::Pick => placements
                    .occupancies
                    .iter()
                    .find(|o| o.removed_by == Some(transit))
                    .map(|o| o.pose),
                lines::Side::Place => placements.pose(transfer),
            };
            let mut world = ActionWorld::new(scenario, robot, obstacles);
            let mut line_world = ActionWorld::with(
                scenario,
                robot,
                obstacles,
                resting.map(|p| (action.object, p)),
            );
            let verdict = world.free(q, Some(&attachment)).err().or_else(|| {
                line_contact(
                    &mut world,
                    &mut line_world,
                    which,
                    &q.base,
                    lines,
                    &attachment,
                )
            });
            stats.collision_checks += world.checks() + line_world.checks();
            if let Some(c) = verdict {
                return Err(Cause::new(ConstraintKind::CFree)
                    .with(Subject::Robot(robot))
                    .with(subject(c.b))
                    .at_action(a));
            }
        }
    }
    Ok(())
}
