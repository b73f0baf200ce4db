//! Step 1 — placements of movable objects, region by region (Section III-B).
//!
//! Only CFree among objects and Contain are kept: robots are ignored and
//! objects "teleport" between regions. For each region the task plan says
//! which objects stay in it and when (an [`Occupancy`]: from the transfer that
//! adds an object, or from the start, until the transit that removes it, or for
//! ever). Every transfer into the region gets a fixed number of placement
//! samples drawn uniformly in the region (upright, any yaw, resting on the
//! surface, free of fixed objects). Then:
//!
//! 1. the most constrained problem is tried first: every pair of occupancies
//!    that may coexist in time must be collision-free. If that has a solution
//!    no ordering is added (least commitment);
//! 2. only where it has none, orderings "m is added after m' is removed"
//!    (the transit removing m' ≺ the transfer adding m) are added, one
//!    conflict at a time, each checked to keep precedence acyclic.
//!
//! When no assignment exists among the samples (for example an object larger
//! than its region) the step reports the cause before any IK is tried.
//!
//! The result also caches, for each action, which movable objects (at which
//! poses) and which fixed objects its later collision checks must consider.

mod occupancy;
mod search;

pub use occupancy::{ActionObstacles, Occupancy, Placement, obstacle_layers};

use crate::streams::{Purpose, stream};
use geom::{ObjectLayout, StaticScene};
use hcsp_core::Deadline;
use hcsp_core::{
    ActionId, ActionKind, Cause, ConstraintKind, FixedId, Ordering, Pose, Problem, Region,
    RegionId, Shape, StepStats, Subject,
};
use kin::Scenario;
use nalgebra::Vector3;
use occupancy::occupancies;
use rand::RngExt;
use std::collections::{BTreeMap, BTreeSet};
use std::f64::consts::TAU;

/// How Step 1 samples.
#[derive(Clone, Debug, PartialEq)]
pub struct PlacementOptions {
    /// Placement samples drawn per transfer.
    pub samples_per_transfer: usize,
    /// Draws allowed per transfer to find those samples (rejected draws:
    /// footprint outside the region at that yaw, or colliding with a fixed object).
    pub max_draws_per_transfer: usize,
    /// Fixed objects within this horizontal distance (m) of a region's
    /// rectangle are cached as relevant to the actions in that region.
    pub fixed_neighbourhood: f64,
    /// Deadline for the step (wall clock or stop flag): past it, [`solve`] stops between two
    /// transfers (or regions) and fails; the caller tells a failure from the
    /// clock by looking at it. Only the outer limit: it never changes a result
    /// the step returns in time.
    pub deadline: Deadline,
}

impl PlacementOptions {
    /// Whether the deadline has passed.
    pub(crate) fn out_of_time(&self) -> bool {
        self.deadline.passed()
    }
}

impl Default for PlacementOptions {
    fn default() -> Self {
        Self {
            samples_per_transfer: 12,
            max_draws_per_transfer: 600,
            fixed_neighbourhood: 1.0,
            deadline: Deadline::none(),
        }
    }
}

/// One placement sample: the transfer it is for and its index among that
/// transfer's samples. Causes from later steps name samples this way.
pub type SampleRef = (ActionId, usize);

/// What Step 1 is asked to solve.
#[derive(Clone, Debug)]
pub struct PlacementRequest<'a> {
    /// The run's seed.
    pub seed: u64,
    /// Sampling options.
    pub options: PlacementOptions,
    /// Samples later steps have ruled out (backtracking): never chosen again.
    pub discarded: &'a BTreeSet<SampleRef>,
    /// Orderings later steps asked for (backtracking), kept from the start.
    pub required: &'a [Ordering],
}

/// Step 1's answer.
#[derive(Clone, Debug, PartialEq)]
pub struct Placements {
    /// v^p: the chosen placement of each transfer, with its sample index.
    pub chosen: BTreeMap<ActionId, Placement>,
    /// Orderings added to make the placements collision-free (plus the required ones).
    pub added_orderings: Vec<Ordering>,
    /// Every stay of an object in a region, initial ones included.
    pub occupancies: Vec<Occupancy>,
    /// Per action: the objects its collision checks must consider.
    pub obstacles: BTreeMap<ActionId, ActionObstacles>,
    /// Samples drawn, collision checks made, time spent.
    pub stats: StepStats,
}

impl Placements {
    /// The placement pose of a transfer.
    pub fn pose(&self, transfer: ActionId) -> Option<Pose> {
        self.chosen.get(&transfer).map(|p| p.pose)
    }
}

/// Why Step 1 found no placements.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Step 1 (placements) found no assignment: {detail}")]
pub struct PlacementFailure {
    /// The constraint and objects that blocked it.
    pub cause: Cause,
    /// The cause in words, with the problem's names.
    pub detail: String,
    /// What the step did before giving up.
    pub stats: StepStats,
    /// Whether the step stopped at its [deadline](PlacementOptions::deadline)
    /// rather than for want of an assignment: `cause` then names the action it
    /// had reached (its constraint kind means nothing), and the caller reports
    /// the time limit.
    pub timed_out: bool,
}

/// Runs Step 1 on a scenario. (The failure is boxed: it is rare and large.)
pub fn solve(
    scenario: &Scenario,
    request: &PlacementRequest<'_>,
) -> Result<Placements, Box<PlacementFailure>> {
    let started = std::time::Instant::now();
    let problem = scenario.problem();
    let mut stats = StepStats::default();
    let fail = |cause: Cause, stats: StepStats| {
        let detail = cause.describe(problem).to_string();
        PlacementFailure {
            detail,
            cause,
            stats,
            timed_out: false,
        }
    };
    let mut layout = scenario.initial_layout().clone();
    let mut candidates: BTreeMap<ActionId, Vec<(usize, Pose)>> = BTreeMap::new();
    for a in problem.plan.action_ids() {
        let action = problem.plan.action(a);
        if action.kind != ActionKind::Transfer {
            continue;
        }
        // The clock between transfers: each one's sampling is bounded by its draws.
        if request.options.out_of_time() {
            return Err(Box::new(out_of_time(problem, a, stats, started)));
        }
        let samples = sample_transfer(
            problem,
            scenario.scene(),
            &mut layout,
            a,
            request,
            &mut stats,
        )
        .map_err(|cause| fail(cause, stats.clone()))?;
        candidates.insert(a, samples);
    }
    let mut placements =
        assemble(scenario, request, &candidates, &layout, &mut stats).map_err(|e| match e {
            Assembly::Blocked(cause) => fail(cause, stats.clone()),
            Assembly::OutOfTime(a) => out_of_time(problem, a, stats.clone(), started),
        })?;
    stats.wall_time_s = started.elapsed().as_secs_f64();
    placements.stats = stats;
    Ok(placements)
}

/// The failure of a step stopped at its deadline when it had reached `action`.
fn out_of_time(
    problem: &Problem,
    action: ActionId,
    mut stats: StepStats,
    started: std::time::Instant,
) -> PlacementFailure {
    stats.wall_time_s = started.elapsed().as_secs_f64();
    PlacementFailure {
        detail: format!(
            "stopped at its deadline at action {}",
            problem.describe_action(action)
        ),
        cause: Cause::new(ConstraintKind::Contain).at_action(action),
        stats,
        timed_out: true,
    }
}

/// Why [`assemble`] returned no placements.
enum Assembly {
    /// A region's search found no assignment.
    Blocked(Cause),
    /// The deadline passed before the region of the transfer (any of its transfers) was searched.
    OutOfTime(ActionId),
}

/// The per-region search over the drawn `candidates` (samples per transfer)
/// and the obstacle cache of its answer: everything of Step 1 after sampling.
fn assemble(
    scenario: &Scenario,
    request: &PlacementRequest<'_>,
    candidates: &BTreeMap<ActionId, Vec<(usize, Pose)>>,
    layout: &ObjectLayout,
    stats: &mut StepStats,
) -> Result<Placements, Assembly> {
    let problem = scenario.problem();
    let occs = occupancies(problem);
    let mut added: Vec<Ordering> = request.required.to_vec();
    let mut chosen = BTreeMap::new();
    // Occupancies by region, in one pass (not one pass per region).
    let mut by_region: BTreeMap<RegionId, Vec<usize>> = BTreeMap::new();
    for (i, o) in occs.iter().enumerate() {
        by_region.entry(o.region).or_default().push(i);
    }
    for (&w, region_occs) in &by_region {
        let Some(first) = region_occs.iter().find_map(|&i| occs[i].added_by) else {
            continue;
        };
        if request.options.out_of_time() {
            return Err(Assembly::OutOfTime(first));
        }
        let solved = search::solve_region(
            problem,
            &occs,
            region_occs,
            candidates,
            layout,
            &mut added,
            stats,
        )
        .map_err(|cause| Assembly::Blocked(cause.in_region(w)))?;
        chosen.extend(solved);
    }
    let occupancies = with_poses(occs, &chosen);
    let precedence = problem
        .plan
        .precedence_with(&added)
        .map_err(|_| Assembly::Blocked(Cause::new(ConstraintKind::CFree)))?;
    let obstacles = occupancy::obstacle_cache(
        problem,
        &occupancies,
        &precedence,
        request.options.fixed_neighbourhood,
        occupancy::Presence::May,
    );
    Ok(Placements {
        chosen,
        added_orderings: added,
        occupancies,
        obstacles,
        stats: StepStats::default(),
    })
}

/// The occupancies with the chosen placements filled in.
fn with_poses(occs: Vec<Occupancy>, chosen: &BTreeMap<ActionId, Placement>) -> Vec<Occupancy> {
    occs.into_iter()
        .map(|mut o| {
            if let Some(t) = o.added_by {
                o.pose = chosen.get(&t).map_or(o.pose, |p| p.pose);
            }
            o
        })
        .collect()
}

/// Draws the placement samples of one transfer: uniform position and yaw in
/// the region, resting on its surface, footprint inside it, free of fixed
/// objects. Samples are numbered in the order drawn (the stream is fixed per
/// transfer), so a number names the same pose on every run; discarded ones
/// keep their number and are not offered, and more are drawn in their place.
fn sample_transfer(
    problem: &Problem,
    scene: &StaticScene,
    layout: &mut ObjectLayout,
    transfer: ActionId,
    request: &PlacementRequest<'_>,
    stats: &mut StepStats,
) -> Result<Vec<(usize, Pose)>, Cause> {
    let action = problem.plan.action(transfer);
    let (object, w) = (action.object, action.to);
    let region = problem.region(w);
    let shape = problem.object(object).shape;
    let options = &request.options;
    let mut rng = stream(
        request.seed,
        Purpose::Placement {
            transfer: transfer.index(),
        },
        0,
    );
    let mut samples = Vec::with_capacity(options.samples_per_transfer);
    let mut fits_somewhere = false;
    let mut blocked_by: Option<FixedId> = None;
    let saved = layout.is_present(object).then(|| layout.pose(object));
    let mut index = 0;
    for _ in 0..options.max_draws_per_transfer {
        if samples.len() == options.samples_per_transfer {
            break;
        }
        let (pose, fits) = draw_pose(&mut rng, region, &shape);
        stats.samples += 1;
        if !fits {
            continue;
        }
        fits_somewhere = true;
        layout.set_pose(object, &pose);
        stats.collision_checks += 1;
        if let Some(f) = layout.object_vs_scene(object, scene) {
            blocked_by = Some(f);
            continue;
        }
        if !request.discarded.contains(&(transfer, index)) {
            samples.push((index, pose));
        }
        index += 1;
    }
    match saved {
        Some(p) => layout.set_pose(object, &p),
        None => layout.remove(object),
    }
    if samples.is_empty() {
        let base = Cause::new(if fits_somewhere {
            ConstraintKind::CFree
        } else {
            ConstraintKind::Contain
        })
        .at_action(transfer)
        .with(Subject::Movable(object));
        let cause = match blocked_by {
            Some(f) if fits_somewhere => base.with(Subject::Fixed(f)),
            _ => base,
        };
        return Err(cause.in_region(w));
    }
    Ok(samples)
}

/// One placement draw: a yaw uniform in [0, 2π), then a position uniform in
/// the part of the region where the footprint at that yaw stays inside,
/// resting on the surface. `false` when the footprint is wider than the
/// region at that yaw (the pose is then not contained).
fn draw_pose(rng: &mut impl RngExt, region: &Region, shape: &Shape) -> (Pose, bool) {
    let yaw = rng.random_range(0.0..TAU);
    let turn = Pose::new(Vector3::zeros(), Vector3::new(0.0, 0.0, yaw));
    let footprint = shape.aabb_half_extents(&turn);
    let (rx, ry) = (
        region.half_extents[0] - footprint.x,
        region.half_extents[1] - footprint.y,
    );
    let (u, v) = (
        rng.random_range(-1.0..=1.0) * rx,
        rng.random_range(-1.0..=1.0) * ry,
    );
    (
        region.resting_pose(shape, u, v, yaw),
        rx >= 0.0 && ry >= 0.0,
    )
}

/// For the merged variants ([`crate::merged`]): candidate `k`'s placement of
/// a transfer, one draw from the transfer's Step-1 stream for attempt `k`,
/// with none of Step 1's checks (fixed objects, other objects, Contain).
pub(crate) fn draw_candidate(problem: &Problem, seed: u64, transfer: ActionId, k: u64) -> Pose {
    let action = problem.plan.action(transfer);
    let mut rng = stream(
        seed,
        Purpose::Placement {
            transfer: transfer.index(),
        },
        k,
    );
    let shape = problem.object(action.object).shape;
    draw_pose(&mut rng, problem.region(action.to), &shape).0
}

/// For the merged variants: an unchecked candidate (one pose per transfer,
/// sample index `k`) as Step 2 and 3 read it. No ordering is known yet, so
/// each action's obstacle cache holds only the objects that are there
/// whatever orderings Step 1's check may add (put there before the action,
/// taken away after it, by the task plan alone): a subset of what the checked
/// candidate will cache, so whatever collides here collides there too.
pub(crate) fn unchecked(
    scenario: &Scenario,
    options: &PlacementOptions,
    poses: &BTreeMap<ActionId, Pose>,
    k: usize,
) -> Placements {
    let problem = scenario.problem();
    let chosen: BTreeMap<ActionId, Placement> = poses
        .iter()
        .map(|(&t, &pose)| (t, Placement { sample: k, pose }))
        .collect();
    let occupancies = with_poses(occupancies(problem), &chosen);
    let obstacles = occupancy::obstacle_cache(
        problem,
        &occupancies,
        problem.plan.precedence(),
        options.fixed_neighbourhood,
        occupancy::Presence::Sure,
    );
    Placements {
        chosen,
        added_orderings: Vec::new(),
        occupancies,
        obstacles,
        stats: StepStats::default(),
    }
}

/// For the merged variants: Step 1's check of one candidate (one pose per
/// transfer, sample index `k`) — each pose contained in its region and free
/// of the fixed objects, then the per-region search over these poses alone,
/// which adds the orderings the poses force (or fails) — and the obstacle
/// cache of the answer. The work is added to `stats`.
pub(crate) fn check_candidate(
    scenario: &Scenario,
    options: &PlacementOptions,
    poses: &BTreeMap<ActionId, Pose>,
    k: usize,
    stats: &mut StepStats,
) -> Result<Placements, Box<PlacementFailure>> {
    let problem = scenario.problem();
    let fail = |cause: Cause, stats: &StepStats| {
        let detail = cause.describe(problem).to_string();
        Box::new(PlacementFailure {
            detail,
            cause,
            stats: stats.clone(),
            timed_out: false,
        })
    };
    let mut layout = scenario.initial_layout().clone();
    for (&t, pose) in poses {
        let action = problem.plan.action(t);
        let shape = problem.object(action.object).shape;
        let base = |kind| {
            Cause::new(kind)
                .at_action(t)
                .with(Subject::Movable(action.object))
                .in_region(action.to)
                .sample(k)
        };
        if problem
            .region(action.to)
            .contains(&shape, pose, 1e-6)
            .is_err()
        {
            return Err(fail(base(ConstraintKind::Contain), stats));
        }
        let saved = layout
            .is_present(action.object)
            .then(|| layout.pose(action.object));
        layout.set_pose(action.object, pose);
        stats.collision_checks += 1;
        let hit = layout.object_vs_scene(action.object, scenario.scene());
        match saved {
            Some(p) => layout.set_pose(action.object, &p),
            None => layout.remove(action.object),
        }
        if let Some(f) = hit {
            return Err(fail(
                base(ConstraintKind::CFree).with(Subject::Fixed(f)),
                stats,
            ));
        }
    }
    let candidates: BTreeMap<ActionId, Vec<(usize, Pose)>> =
        poses.iter().map(|(&t, &p)| (t, vec![(k, p)])).collect();
    let request = PlacementRequest {
        seed: 0,
        options: options.clone(),
        discarded: &BTreeSet::new(),
        required: &[],
    };
    let started = std::time::Instant::now();
    assemble(scenario, &request, &candidates, &layout, stats).map_err(|e| match e {
        Assembly::Blocked(cause) => fail(cause, stats),
        Assembly::OutOfTime(a) => Box::new(out_of_time(problem, a, stats.clone(), started)),
    })
}
