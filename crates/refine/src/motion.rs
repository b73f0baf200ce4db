//! Step 3 — individual motion planning (Section III-D).
//!
//! Each robot alone (the other robots ignored), action by action in its
//! sequence, solves three motion problems on prm roadmaps and takes Step 2's
//! two straight lines ([`ApproachRetreat`]) between them:
//!
//! 1. **base**: from where the robot stands (its start, or the base pose of
//!    its previous action) to the base pose of the action's transition
//!    configuration, the arm at home, carrying the object in a transfer;
//! 2. **approach**: the arm from home to the start of the straight approach
//!    (the pre-grasp configuration, or above the placement), the base fixed;
//! 3. **enter**: the straight approach itself, a chain roadmap
//!    ([`prm::Roadmap::chain`]) through Step 2's IK points; the grasp
//!    (transit) or the placement (transfer) happens at its goal, so this
//!    segment *completes* the action;
//! 4. **leave**: the straight retreat, a chain too: the object lifted off its
//!    support, or the empty hand backing out from it;
//! 5. **retract**: the arm back home from the retreat's end — holding the
//!    object after a grasp, empty-handed after a placement.
//!
//! Step 4 follows the two chains as they are ([`drrt::Segment::keep_path`]).
//!
//! A robot with `return_to_start` then drives back to its start; any other
//! robot that would stand in the way of another robot's transition
//! configuration still to come (touching it, or within 1.5 m of it) drives to
//! the nearest spot clear of those and of the other robots' starts: a *park*
//! segment, which Step 4 may leave out where nobody passes the robot standing.
//! (A robot whose start arm is not at home first folds it: a *stow* segment.)
//!
//! Collisions are checked against the fixed scene and the movable objects
//! Step 1 cached for the action ([`ActionObstacles`]), where an object the
//! plan may leave in either of two places counts in both (one "layer" of
//! objects per alternative). The object the action grasps or places is an
//! obstacle to every segment but the two straight lines, which check it
//! without margin (the fingers pass it as closely as Step 2's IK put them);
//! the hand meets it only at the grasp or release instant, at the end of the
//! approach and the start of the retreat. The held object is never an
//! obstacle of its holder.
//!
//! Base roadmaps are grown past their first solution
//! ([`MotionOptions::base_growth`]) so that Step 4 can detour, not only wait;
//! then the shortest path is validated again, because drrt's synchronous mode
//! follows it and trusts prm's edges. Every roadmap draws from its own stream,
//! derived from (seed, action, segment, attempt): re-planning one action after
//! a backtrack changes nothing else.
//!
//! On failure the step names the action and segment, with a
//! [`ConstraintKind::Motion`] cause, so that the orchestrator can ask Step 2
//! for another transition configuration of that action.

use crate::placements::{ActionObstacles, Placements, obstacle_layers};
use crate::streams::{Purpose, stream};
use crate::transitions::{ApproachRetreat, Transitions};
use geom::{Attachment, GeomError, ObjectFilter, ObjectLayout};
use hcsp_core::{
    ActionId, ActionKind, ArmConfig, BasePose, Cause, ConstraintKind, MovableId, Pose, RobotConfig,
    RobotId, Shape, StepStats, Subject,
};
use kin::Scenario;
use prm::{
    ArmRoadmap, ArmSpace, BaseRoadmap, BaseSpace, Counters, Limits, Params, PrmError, Roadmap,
    RobotValidity, RobotWorld, Space, Validity,
};
use rand::RngExt;
use std::collections::{BTreeMap, HashMap};
use std::sync::Arc;
use std::time::Instant;

/// How Step 3 builds its roadmaps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionOptions {
    /// Roadmap construction (degree, batch sizes).
    pub params: Params,
    /// Samples a base roadmap may draw before it gives up.
    pub base_samples: usize,
    /// Samples an arm roadmap may draw before it gives up.
    pub arm_samples: usize,
    /// Samples added to a base roadmap after its first solution, so that Step 4
    /// has detours to choose from.
    pub base_growth: usize,
    /// The same for arm roadmaps.
    pub arm_growth: usize,
    /// Fraction of an arm roadmap's samples drawn near its start or goal
    /// ([`Params::near_ends`]): transition configurations sit in pockets (a
    /// hand inside a shelf or a cabinet) that uniform samples rarely reach.
    pub arm_near_ends: f64,
    /// Half-width (rad per joint) of the box those samples are drawn in.
    pub arm_near_radius: f64,
    /// Edge resolution of arm roadmaps (rad per joint). Finer than prm's
    /// [`ARM_RESOLUTION`](prm::ARM_RESOLUTION): near a grasp the fingers pass
    /// the object with millimetres to spare, and the validator looks every
    /// 1/240 s (about 0.01 rad at the arm's joint speeds).
    pub arm_resolution: f64,
    /// Whether every edge of an arm roadmap is validated (not only those of the
    /// shortest path and those at its start and goal): drrt checks the edges
    /// it uses at prm's coarser resolution, so ideally it only finds edges
    /// already known free here. Costly (seconds per problem), so off by default.
    pub validate_arm_edges: bool,
    /// How much (m) the object a hand grasps or leaves is inflated for the arm
    /// segments next to it: the hand passes it with millimetres to spare,
    /// and checks at discrete points (here, in drrt, in the validator) only
    /// agree with some clearance. Dropped for a segment whose end would collide.
    pub grasp_margin: f64,
    /// Whether a robot that does not return to its start drives out of the
    /// way after its last action when it would stand in another robot's
    /// transition configuration ([`SegmentKind::Park`]).
    pub park: bool,
    /// Base poses drawn when looking for a parking spot (after the start).
    pub park_candidates: usize,
    /// Wall-clock deadline for the whole step.
    pub deadline: Option<Instant>,
}

impl Default for MotionOptions {
    /// prm's default parameters, 20 000 samples per base roadmap and 4 000 per
    /// arm roadmap (an arm goal that needs more sits in a narrow pocket: a cheap
    /// failure lets Step 2 pick another transition configuration), 300 extra
    /// base samples (what drrt's tests use), no extra arm samples, 30 % of arm
    /// samples within 0.3 rad of the roadmap's ends (a hand deep in a shelf finds
    /// its way out from samples there; docs/PERFORMANCE.md), arm edges at
    /// 0.01 rad validated lazily, parking on (200 candidate poses), no deadline.
    fn default() -> Self {
        Self {
            params: Params::default(),
            base_samples: 20_000,
            arm_samples: 4_000,
            base_growth: 300,
            arm_growth: 0,
            arm_near_ends: 0.3,
            arm_near_radius: 0.3,
            arm_resolution: 0.01,
            validate_arm_edges: false,
            grasp_margin: 0.002,
            park: true,
            park_candidates: 200,
            deadline: None,
        }
    }
}

/// Smallest distance (m) from a parking spot's base centre — and from where a robot ends
/// without parking — to the base of another robot's start or of its transition
/// configurations that may still come: two base widths (0.6 m each) and an arm's reach in
/// between.
const PARK_CLEARANCE: f64 = 1.5;

/// What Step 3 is asked to solve.
#[derive(Clone, Copy, Debug)]
pub struct MotionRequest<'a> {
    /// The run's seed.
    pub seed: u64,
    /// Roadmap options.
    pub options: MotionOptions,
    /// Step 1's answer: placements and the per-action obstacle cache.
    pub placements: &'a Placements,
    /// Step 2's answer: transition configurations and grasps.
    pub transitions: &'a Transitions,
    /// Per action, which attempt this is (0 first); a different attempt draws
    /// different roadmaps for that action's segments only.
    pub attempts: &'a BTreeMap<ActionId, u64>,
}

/// Which of an action's motion problems a segment is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SegmentKind {
    /// The base drives to the action's base pose, the arm at home.
    Base,
    /// The arm moves from home to the start of the straight approach.
    Approach,
    /// The straight approach into the transition configuration (completes the action).
    Enter,
    /// The straight retreat out of the transition configuration.
    Leave,
    /// The arm moves back home from the end of the straight retreat.
    Retract,
    /// The base drives back to the robot's start (after its last action).
    Return,
    /// The arm folds from its start configuration to home (before the first action).
    Stow,
    /// After its last action, the base drives out of the way: to a pose where
    /// it does not stand in the transition configuration of another robot's
    /// action that may still come (a finished robot stays where it stops).
    Park,
}

impl SegmentKind {
    /// The index naming the segment in the random streams.
    fn stream_index(self) -> usize {
        match self {
            SegmentKind::Base => 0,
            SegmentKind::Approach => 1,
            SegmentKind::Retract => 2,
            SegmentKind::Return => 3,
            SegmentKind::Stow => 4,
            SegmentKind::Park => 5,
            SegmentKind::Enter => 6,
            SegmentKind::Leave => 7,
        }
    }
}

impl std::fmt::Display for SegmentKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SegmentKind::Base => "base motion",
            SegmentKind::Approach => "arm approach",
            SegmentKind::Enter => "straight approach",
            SegmentKind::Leave => "straight retreat",
            SegmentKind::Retract => "arm retract",
            SegmentKind::Return => "return to start",
            SegmentKind::Stow => "arm stow",
            SegmentKind::Park => "drive out of the way",
        })
    }
}

/// A segment's roadmap: base (arm fixed) or arm (base fixed).
#[derive(Debug)]
pub enum SegmentRoadmap {
    /// A base motion.
    Base(BaseRoadmap),
    /// An arm motion.
    Arm(ArmRoadmap),
}

impl SegmentRoadmap {
    /// Vertices of the roadmap.
    pub fn vertex_count(&self) -> usize {
        match self {
            SegmentRoadmap::Base(m) => m.vertex_count(),
            SegmentRoadmap::Arm(m) => m.vertex_count(),
        }
    }

    /// Edges of the roadmap.
    pub fn edge_count(&self) -> usize {
        match self {
            SegmentRoadmap::Base(m) => m.edge_count(),
            SegmentRoadmap::Arm(m) => m.edge_count(),
        }
    }

    fn counters(&self) -> Counters {
        match self {
            SegmentRoadmap::Base(m) => m.counters(),
            SegmentRoadmap::Arm(m) => m.counters(),
        }
    }
}

/// One solved motion problem of a robot: what drrt's [`drrt::Segment`] needs.
#[derive(Debug)]
pub struct MotionSegment {
    /// The action it belongs to.
    pub action: ActionId,
    /// Which of the action's motions it is.
    pub kind: SegmentKind,
    /// The roadmap, from its start vertex to its goal vertex (shared with the
    /// [`MotionCache`] that may hand it out again after a backtrack).
    pub roadmap: Arc<SegmentRoadmap>,
    /// The fixed half of the configuration: the arm for a base motion, the
    /// base for an arm motion (the other half is the roadmap's start).
    pub rest: RobotConfig,
    /// The object held during the segment.
    pub hold: Option<Attachment>,
    /// Whether its goal completes the action (grasp or placement).
    pub completes: bool,
    /// Length of the shortest validated path, in the roadmap's metric.
    pub path_cost: f64,
}

impl MotionSegment {
    /// The segment as drrt's input.
    pub fn segment(&self) -> drrt::Segment<'_> {
        let seg = match self.roadmap.as_ref() {
            SegmentRoadmap::Base(m) => drrt::Segment::base(m, self.rest.arm, self.action),
            SegmentRoadmap::Arm(m) => drrt::Segment::arm(m, self.rest.base, self.action),
        };
        let seg = match self.hold {
            Some(att) => seg.holding(att),
            None => seg,
        };
        let seg = if self.completes {
            seg.completing()
        } else {
            seg
        };
        // Parking only keeps the robot out of the way: Step 4 may leave it out where nobody
        // would pass the robot standing after its last action.
        match self.kind {
            SegmentKind::Park => seg.optional(),
            // A straight line solved by IK: a shortcut in joint space would bend it.
            SegmentKind::Enter | SegmentKind::Leave => seg.keeping_path(),
            _ => seg,
        }
    }
}

/// One robot's segments, in execution order.
#[derive(Debug)]
pub struct RobotMotions {
    /// The robot.
    pub robot: RobotId,
    /// Its segments (none for a robot without actions).
    pub segments: Vec<MotionSegment>,
}

/// Step 3's answer: every robot's roadmaps.
#[derive(Debug)]
pub struct Roadmaps {
    /// Per robot, in [`RobotId`] order.
    pub robots: Vec<RobotMotions>,
    /// Samples, configuration checks, roadmap sizes, time.
    pub stats: StepStats,
}

impl Roadmaps {
    /// The robots' tracks for drrt, in robot order.
    pub fn tracks<'a>(&'a self, scenario: &'a Scenario) -> Vec<drrt::RobotTrack<'a>> {
        self.robots
            .iter()
            .map(|r| {
                drrt::RobotTrack::of_scenario(
                    scenario,
                    r.robot,
                    r.segments.iter().map(MotionSegment::segment).collect(),
                )
            })
            .collect()
    }

    /// Segments over all robots.
    pub fn segment_count(&self) -> usize {
        self.robots.iter().map(|r| r.segments.len()).sum()
    }
}

/// Why a motion problem of Step 3 has no solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MotionError {
    /// The roadmap found no path (or its start or goal collides).
    #[error(transparent)]
    Roadmap(#[from] PrmError),
    /// Step 2's answer lacks something this action needs.
    #[error("missing input: {0}")]
    Missing(&'static str),
    /// geom refused a robot state or an object layout (a held object that
    /// does not fit the robot, a link count that does not match, a bad shape).
    #[error("bad geometry: {0}")]
    Geometry(#[from] GeomError),
}

/// Why Step 3 failed: the action and segment, and the cause for backtracking.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Step 3 (motion) failed on the {segment} of {detail}: {error}")]
pub struct MotionFailure {
    /// [`ConstraintKind::Motion`], the action, the robot.
    pub cause: Cause,
    /// The action whose motion failed.
    pub action: ActionId,
    /// Which of its motions.
    pub segment: SegmentKind,
    /// What went wrong.
    pub error: MotionError,
    /// The action in words.
    pub detail: String,
    /// What the step did before giving up.
    pub stats: StepStats,
}

/// A remembered roadmap with its path cost, or why it could not be built.
type CachedSegment = Result<(Arc<SegmentRoadmap>, f64), MotionError>;

/// Step 3's memory across backtracks: every roadmap it built (or failed to
/// build), keyed by everything that determines it — robot, action, segment,
/// attempt (the random stream), start, goal, the fixed half of the
/// configuration, the objects in the way, the held object and the margin.
/// A backtrack usually changes one action's transition configuration; the
/// other actions' roadmaps are then the same and need not be drawn again.
#[derive(Debug, Default)]
pub struct MotionCache {
    entries: HashMap<Vec<u64>, CachedSegment>,
    hits: u64,
}

impl MotionCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Roadmaps (or failures) remembered.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether nothing is remembered yet.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// How many segments were answered from the cache.
    pub fn hits(&self) -> u64 {
        self.hits
    }
}

/// Runs Step 3 for every robot. (The failure is boxed: it is rare and large.)
pub fn solve(
    scenario: &Scenario,
    request: &MotionRequest<'_>,
) -> Result<Roadmaps, Box<MotionFailure>> {
    solve_cached(scenario, request, &mut MotionCache::new())
}

/// [`solve`], reusing (and adding to) the roadmaps in `cache`: the answer is
/// the same as without it, only cheaper when a segment's inputs repeat.
pub fn solve_cached(
    scenario: &Scenario,
    request: &MotionRequest<'_>,
    cache: &mut MotionCache,
) -> Result<Roadmaps, Box<MotionFailure>> {
    let started = Instant::now();
    let problem = scenario.problem();
    let mut stats = StepStats::default();
    let mut robots = Vec::with_capacity(problem.robots.len());
    for (i, spec) in problem.robots.iter().enumerate() {
        let robot = RobotId::new(i);
        let mut planner = Planner {
            scenario,
            request,
            robot,
            segments: Vec::new(),
            at: spec.start.base,
            stats: &mut stats,
            cache: &mut *cache,
        };
        let home = spec.home;
        let result = (|| {
            let sequence = problem.plan.sequence(robot);
            if let Some(&first) = sequence.first()
                && spec.start.arm != home
            {
                planner.arm(first, SegmentKind::Stow, spec.start.arm, home, None, None)?;
            }
            for &a in sequence {
                planner.action(a)?;
            }
            if spec.return_to_start
                && let Some(&last) = sequence.last()
            {
                planner.base(last, SegmentKind::Return, spec.start.base, None)?;
            } else if request.options.park
                && let Some(&last) = sequence.last()
                && let Some(spot) = planner
                    .parking(last)
                    .map_err(|e| (last, SegmentKind::Park, e))?
            {
                planner.base(last, SegmentKind::Park, spot, None)?;
            }
            Ok(())
        })();
        if let Err((action, segment, error)) = result {
            stats.failures += 1;
            stats.wall_time_s = started.elapsed().as_secs_f64();
            let cause = Cause::new(ConstraintKind::Motion)
                .at_action(action)
                .with(Subject::Robot(robot));
            return Err(Box::new(MotionFailure {
                cause,
                action,
                segment,
                error,
                detail: problem.describe_action(action).to_string(),
                stats,
            }));
        }
        let segments = planner.segments;
        robots.push(RobotMotions { robot, segments });
    }
    stats.wall_time_s = started.elapsed().as_secs_f64();
    Ok(Roadmaps { robots, stats })
}

type SegmentError = (ActionId, SegmentKind, MotionError);

/// Plans one robot's segments in order, tracking where its base stands.
struct Planner<'a, 's> {
    scenario: &'a Scenario,
    request: &'a MotionRequest<'a>,
    robot: RobotId,
    segments: Vec<MotionSegment>,
    /// Where the base stands after the segments so far (the arm is at home between actions).
    at: BasePose,
    stats: &'s mut StepStats,
    cache: &'s mut MotionCache,
}

impl<'a> Planner<'a, '_> {
    fn home(&self) -> ArmConfig {
        self.scenario.problem().robot(self.robot).home
    }

    /// The three segments of action `a`.
    fn action(&mut self, a: ActionId) -> Result<(), SegmentError> {
        let problem = self.scenario.problem();
        let action = problem.plan.action(a);
        let missing = |what| (a, SegmentKind::Base, MotionError::Missing(what));
        let q = *self
            .request
            .transitions
            .configs
            .get(&a)
            .ok_or(missing("no transition configuration (Step 2)"))?;
        let transit = match action.kind {
            ActionKind::Transit => a,
            ActionKind::Transfer => problem
                .plan
                .partner(a)
                .ok_or(missing("a transfer without its transit"))?,
        };
        let grasp = self
            .request
            .transitions
            .grasps
            .get(&transit)
            .ok_or(missing("no grasp (Step 2)"))?;
        let attachment = Attachment {
            object: action.object,
            shape: problem.object(action.object).shape,
            link: self.scenario.model(self.robot).tcp_link(),
            link_from_object: grasp.tcp_from_object,
        };
        let home = self.home();
        let lines = self
            .request
            .transitions
            .lines
            .get(&a)
            .ok_or(missing("no approach and retreat (Step 2)"))?;
        let ends = |l: &[ArmConfig]| l.first().copied().zip(l.last().copied());
        let (Some((pre, into)), Some((out, post))) = (ends(&lines.approach), ends(&lines.retreat))
        else {
            return Err(missing("an empty approach or retreat (Step 2)"));
        };
        if into != q.arm || out != q.arm {
            return Err(missing(
                "an approach or retreat not through the transition configuration (Step 2)",
            ));
        }
        match action.kind {
            ActionKind::Transit => {
                // The object to grasp stands where its stay ends: an obstacle to the base.
                let stay = self
                    .request
                    .placements
                    .occupancies
                    .iter()
                    .find(|o| o.removed_by == Some(a))
                    .map(|o| (o.object, o.pose));
                self.base(a, SegmentKind::Base, q.base, stay)?;
                self.arm(a, SegmentKind::Approach, home, pre, None, stay)?;
                self.line(a, SegmentKind::Enter, lines, None, stay)?;
                self.line(a, SegmentKind::Leave, lines, Some(attachment), None)?;
                self.arm(a, SegmentKind::Retract, post, home, Some(attachment), None)?;
            }
            ActionKind::Transfer => {
                let placed = self.request.placements.pose(a).map(|p| (action.object, p));
                self.base_holding(a, q.base, attachment)?;
                self.arm(a, SegmentKind::Approach, home, pre, Some(attachment), None)?;
                self.line(a, SegmentKind::Enter, lines, Some(attachment), None)?;
                self.line(a, SegmentKind::Leave, lines, None, placed)?;
                self.arm(a, SegmentKind::Retract, post, home, None, placed)?;
            }
        }
        Ok(())
    }

    /// Where the robot should drive after its last action `last`, if where it
    /// stands (arm at home) collides with another robot at the transition
    /// configuration of an action not known to come before `last`, or lies within
    /// [`PARK_CLEARANCE`] of one or of another robot's start: the nearest
    /// (straight-line base time) free one of its start and
    /// [`MotionOptions::park_candidates`] poses drawn within its base limits.
    /// `None` if it is not in the way (or no spot was found: Step 4 then
    /// reports the conflict).
    fn parking(&mut self, last: ActionId) -> Result<Option<BasePose>, MotionError> {
        let scenario = self.scenario;
        let problem = scenario.problem();
        let Ok(precedence) = problem
            .plan
            .precedence_with(&self.request.placements.added_orderings)
        else {
            return Ok(None);
        };
        let mut others: Vec<(RobotId, RobotConfig)> = Vec::new();
        for (&b, q) in &self.request.transitions.configs {
            let robot = problem.plan.action(b).robot;
            if robot != self.robot && !precedence.precedes(b, last) {
                others.push((robot, *q));
            }
        }
        let mut checker = geom::Checker::new();
        let mut links: Vec<Pose> = Vec::new();
        let state_of = |robot: RobotId, q: &RobotConfig, links: &mut Vec<Pose>| {
            links.clear();
            links.resize(scenario.model(robot).link_count(), Pose::identity());
            scenario.model(robot).fk(q, links);
        };
        let home = self.home();
        let mut other_links: Vec<(RobotId, Vec<Pose>)> = Vec::with_capacity(others.len());
        for (robot, q) in &others {
            let mut l = Vec::new();
            state_of(*robot, q, &mut l);
            other_links.push((*robot, l));
        }
        let mut in_way = |base: BasePose, links: &mut Vec<Pose>| -> Result<bool, MotionError> {
            state_of(self.robot, &RobotConfig { base, arm: home }, links);
            let me = geom::RobotState::new(scenario.geometry(self.robot), links, None)?;
            for (robot, l) in &other_links {
                let them = geom::RobotState::new(scenario.geometry(*robot), l, None)?;
                if checker.robot_vs_robot(&me, &them).is_some() {
                    return Ok(true);
                }
            }
            Ok(false)
        };
        // Clear of the others' transition configurations by more than not touching them: a
        // robot standing beside one is in the way of the arm and base motions there (Fig. 1
        // seed 16: r1 left standing at the shelf blocked r3's arm taking m4 off it; seed 17:
        // r1 parked next to the shelf blocked r3's way to it).
        // The other robots' starts count too: a robot that has not set off yet stands there
        // (and prioritized planning has the robots it has not planned yet stand there).
        let starts: Vec<BasePose> = problem
            .robots
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != self.robot.index())
            .map(|(_, spec)| spec.start.base)
            .collect();
        let clear = |c: &BasePose| {
            others
                .iter()
                .map(|(_, q)| q.base)
                .chain(starts.iter().copied())
                .all(|b| (b.x - c.x).hypot(b.y - c.y) >= PARK_CLEARANCE)
        };
        if clear(&self.at) && !in_way(self.at, &mut links)? {
            return Ok(None);
        }
        let action = problem.plan.action(last);
        let placed = self
            .request
            .placements
            .pose(last)
            .filter(|_| action.kind == ActionKind::Transfer)
            .map(|p| (action.object, p));
        let layers = self.layers(last, placed);
        let rest = RobotConfig {
            base: self.at,
            arm: home,
        };
        let mut validity = self.validity(&layers, None, rest)?;
        let spec = problem.robot(self.robot);
        let limits = spec.base_limits;
        let mut rng = self.rng(last, SegmentKind::Park);
        let candidates = std::iter::once(spec.start.base).chain(
            std::iter::repeat_with(|| BasePose {
                x: rng.random_range(limits.x[0]..=limits.x[1]),
                y: rng.random_range(limits.y[0]..=limits.y[1]),
                yaw: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            })
            .take(self.request.options.park_candidates),
        );
        // The nearest free spot (by the base's straight-line time; the first of equals): the
        // drive out of the way is on the makespan whenever this robot finishes last.
        let velocity = scenario.model(self.robot).velocity_limits();
        let mut best: Option<(f64, BasePose)> = None;
        for c in candidates {
            if clear(&c) && !in_way(c, &mut links)? && validity.is_free(&c) {
                let t = crate::transitions::cost::base_time(velocity, &self.at, &c);
                if best.is_none_or(|(b, _)| t < b) {
                    best = Some((t, c));
                }
            }
        }
        self.stats.collision_checks += validity.checks();
        Ok(best.map(|(_, c)| c))
    }

    fn obstacles(&self, a: ActionId) -> Option<&ActionObstacles> {
        self.request.placements.obstacles.get(&a)
    }

    /// The cached objects of action `a` (plus `extra`), one layer per alternative pose.
    fn layers(&self, a: ActionId, extra: Option<(MovableId, Pose)>) -> Vec<ObjectLayout> {
        let cached = self.obstacles(a).map_or(&[][..], |o| o.movable.as_slice());
        obstacle_layers(self.scenario, cached.iter().copied().chain(extra))
    }

    /// The stream of one segment's roadmap.
    fn rng(&self, a: ActionId, kind: SegmentKind) -> rand_chacha::ChaCha8Rng {
        let attempt = self.request.attempts.get(&a).copied().unwrap_or(0);
        stream(
            self.request.seed,
            Purpose::Motion {
                action: a.index(),
                segment: kind.stream_index(),
            },
            attempt,
        )
    }

    fn base_holding(
        &mut self,
        a: ActionId,
        goal: BasePose,
        held: Attachment,
    ) -> Result<(), SegmentError> {
        self.base_with(a, SegmentKind::Base, goal, None, Some(held))
    }

    fn base(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        goal: BasePose,
        extra: Option<(MovableId, Pose)>,
    ) -> Result<(), SegmentError> {
        // After its last transfer the robot returns without the object, which then rests at
        // its placement (not in that transfer's cache, which leaves out what it carries).
        let extra = match (kind, extra) {
            (SegmentKind::Return | SegmentKind::Park, None) => {
                let action = self.scenario.problem().plan.action(a);
                self.request
                    .placements
                    .pose(a)
                    .filter(|_| action.kind == ActionKind::Transfer)
                    .map(|p| (action.object, p))
            }
            (_, e) => e,
        };
        self.base_with(a, kind, goal, extra, None)
    }

    fn base_with(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        goal: BasePose,
        extra: Option<(MovableId, Pose)>,
        held: Option<Attachment>,
    ) -> Result<(), SegmentError> {
        let layers = self.layers(a, extra);
        let rest = RobotConfig {
            base: self.at,
            arm: self.home(),
        };
        let key = self.key(
            a,
            kind,
            (&base_q(self.at), &base_q(goal)),
            rest,
            extra,
            held,
            0.0,
        );
        if let Some(hit) = self.cached(&key) {
            let (map, cost) = hit.map_err(|e| (a, kind, e))?;
            self.push(a, kind, map, rest, held, cost);
            self.at = goal;
            return Ok(());
        }
        let space = BaseSpace::new(self.scenario.problem().robot(self.robot).base_limits);
        let mut validity = self
            .validity(&layers, held, rest)
            .map_err(|e| (a, kind, e))?;
        let o = self.request.options;
        let mut rng = self.rng(a, kind);
        let built = roadmap(
            space,
            self.at,
            goal,
            &o,
            (o.base_samples, o.base_growth),
            &mut validity,
            &mut rng,
        );
        self.stats.collision_checks += validity.checks();
        let (map, cost) = self
            .remember(key, built.map(|(m, c)| (SegmentRoadmap::Base(m), c)))
            .map_err(|e| (a, kind, e))?;
        self.push(a, kind, map, rest, held, cost);
        self.at = goal;
        Ok(())
    }

    fn arm(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        from: ArmConfig,
        to: ArmConfig,
        held: Option<Attachment>,
        touched: Option<(MovableId, Pose)>,
    ) -> Result<(), SegmentError> {
        let margin = self.request.options.grasp_margin;
        match self.arm_with(a, kind, from, to, held, touched, margin) {
            Err((
                _,
                _,
                MotionError::Roadmap(PrmError::InvalidStart { .. } | PrmError::InvalidGoal { .. }),
            )) if touched.is_some() && margin > 0.0 => {
                self.arm_with(a, kind, from, to, held, touched, 0.0)
            }
            other => other,
        }
    }

    #[allow(clippy::too_many_arguments)] // `arm` with the margin, for its fallback
    fn arm_with(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        from: ArmConfig,
        to: ArmConfig,
        held: Option<Attachment>,
        touched: Option<(MovableId, Pose)>,
        margin: f64,
    ) -> Result<(), SegmentError> {
        let mut layers = self.layers(a, None);
        if let Some((m, pose)) = touched {
            // Its own layer, inflated by the margin.
            let shape = inflate(self.scenario.problem().object(m).shape, margin);
            let mut layer = ObjectLayout::new(&[(m, shape)])
                .map_err(|e| (a, kind, MotionError::Geometry(e)))?;
            layer.set_pose(m, &pose);
            layers.push(layer);
        }
        let rest = RobotConfig {
            base: self.at,
            arm: from,
        };
        let key = self.key(a, kind, (&from.0, &to.0), rest, touched, held, margin);
        if let Some(hit) = self.cached(&key) {
            let (map, cost) = hit.map_err(|e| (a, kind, e))?;
            self.push(a, kind, map, rest, held, cost);
            return Ok(());
        }
        let space = ArmSpace {
            resolution: self.request.options.arm_resolution,
            ..ArmSpace::of_model(self.scenario.model(self.robot))
        };
        let mut validity = self
            .validity(&layers, held, rest)
            .map_err(|e| (a, kind, e))?;
        let o = self.request.options;
        let mut rng = self.rng(a, kind);
        let arm_options = MotionOptions {
            params: Params {
                near_ends: o.arm_near_ends,
                near_radius: o.arm_near_radius,
                ..o.params
            },
            ..o
        };
        let built = roadmap(
            space,
            from.0,
            to.0,
            &arm_options,
            (o.arm_samples, o.arm_growth),
            &mut validity,
            &mut rng,
        );
        let (mut map, cost) = match built {
            Ok(b) => b,
            Err(e) => {
                self.stats.collision_checks += validity.checks();
                return self
                    .remember(key, Err(e))
                    .map(|_| ())
                    .map_err(|e| (a, kind, e));
            }
        };
        if o.validate_arm_edges {
            for e in 0..map.edge_count() {
                map.check_edge(prm::EdgeId::new(e), &mut validity);
            }
        } else {
            // The edges at the ends are where the hand is closest to what it grasps or
            // leaves: validate those at least (a few dozen), so that drrt's coarser check
            // only finds ones known free there.
            for v in [map.start(), map.goal()] {
                let incident: Vec<prm::EdgeId> = map.neighbors(v).map(|(_, e)| e).collect();
                for e in incident {
                    map.check_edge(e, &mut validity);
                }
            }
        }
        self.stats.collision_checks += validity.checks();
        let (map, cost) = self
            .remember(key, Ok((SegmentRoadmap::Arm(map), cost)))
            .map_err(|e| (a, kind, e))?;
        self.push(a, kind, map, rest, held, cost);
        Ok(())
    }

    /// One of Step 2's straight lines around action `a`'s transition configuration as a
    /// chain roadmap (`Enter`: the approach, `Leave`: the retreat), the base where it stands:
    /// every point and the motion between them validated against the action's objects, and
    /// `touched` (the object at rest the empty hand goes in to or backs out from) without
    /// margin — the fingers pass it as closely as Step 2's IK put them.
    fn line(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        lines: &ApproachRetreat,
        held: Option<Attachment>,
        touched: Option<(MovableId, Pose)>,
    ) -> Result<(), SegmentError> {
        let path: Vec<[f64; hcsp_core::ARM_DOF]> = match kind {
            SegmentKind::Enter => &lines.approach,
            _ => &lines.retreat,
        }
        .iter()
        .map(|q| q.0)
        .collect();
        let (Some(&first), Some(&last)) = (path.first(), path.last()) else {
            return Err((
                a,
                kind,
                MotionError::Missing("an empty straight line (Step 2)"),
            ));
        };
        let layers = self.layers(a, touched);
        let rest = RobotConfig {
            base: self.at,
            arm: ArmConfig(first),
        };
        // The key holds every point of the line, not only its ends.
        let flat: Vec<f64> = path.iter().flatten().copied().collect();
        let key = self.key(a, kind, (&flat, &last), rest, touched, held, 0.0);
        if let Some(hit) = self.cached(&key) {
            let (map, cost) = hit.map_err(|e| (a, kind, e))?;
            self.push(a, kind, map, rest, held, cost);
            return Ok(());
        }
        let space = ArmSpace {
            resolution: self.request.options.arm_resolution,
            ..ArmSpace::of_model(self.scenario.model(self.robot))
        };
        let mut validity = self
            .validity(&layers, held, rest)
            .map_err(|e| (a, kind, e))?;
        let built = ArmRoadmap::chain(space, &path, self.request.options.params, &mut validity)
            .map(|mut m| {
                // The chain is its own shortest path.
                let (s, g) = (m.start(), m.goal());
                let cost = m.shortest_path(s, g).map_or(0.0, |p| p.cost);
                (m, cost)
            });
        self.stats.collision_checks += validity.checks();
        let (map, cost) = self
            .remember(key, built.map(|(m, c)| (SegmentRoadmap::Arm(m), c)))
            .map_err(|e| (a, kind, e))?;
        self.push(a, kind, map, rest, held, cost);
        Ok(())
    }

    /// The cache key of a segment (see [`MotionCache`]): every input that
    /// determines its roadmap, as bits.
    #[allow(clippy::too_many_arguments)] // exactly the inputs of `base_with` and `arm_with`
    fn key(
        &self,
        a: ActionId,
        kind: SegmentKind,
        (from, to): (&[f64], &[f64]),
        rest: RobotConfig,
        extra: Option<(MovableId, Pose)>,
        held: Option<Attachment>,
        margin: f64,
    ) -> Vec<u64> {
        let attempt = self.request.attempts.get(&a).copied().unwrap_or(0);
        let mut key = vec![
            self.robot.index() as u64,
            a.index() as u64,
            kind.stream_index() as u64,
            attempt,
            margin.to_bits(),
        ];
        let mut floats = |xs: &[f64]| key.extend(xs.iter().map(|x| x.to_bits()));
        floats(from);
        floats(to);
        floats(&base_q(rest.base));
        floats(&rest.arm.0);
        let cached = self.obstacles(a).map_or(&[][..], |o| o.movable.as_slice());
        let pose = |key: &mut Vec<u64>, m: MovableId, p: &Pose| {
            key.push(m.index() as u64);
            let (t, r) = (p.translation.vector, p.rotation.coords);
            key.extend([t.x, t.y, t.z, r.x, r.y, r.z, r.w].map(f64::to_bits));
        };
        key.push(cached.len() as u64);
        for (m, p) in cached {
            pose(&mut key, *m, p);
        }
        if let Some((m, p)) = extra {
            pose(&mut key, m, &p);
        }
        key.push(u64::MAX);
        if let Some(h) = held {
            key.push(h.link as u64);
            pose(&mut key, h.object, &h.link_from_object);
        }
        key
    }

    /// The roadmap (or failure) remembered under `key`, counted as a hit.
    fn cached(&mut self, key: &[u64]) -> Option<CachedSegment> {
        let hit = self.cache.entries.get(key)?.clone();
        self.cache.hits += 1;
        Some(hit)
    }

    /// Stores a freshly built roadmap (or its failure) under `key`. A failure
    /// because the deadline passed is not stored: with time it might succeed.
    fn remember(
        &mut self,
        key: Vec<u64>,
        built: Result<(SegmentRoadmap, f64), PrmError>,
    ) -> CachedSegment {
        let entry = built
            .map(|(m, c)| (Arc::new(m), c))
            .map_err(MotionError::from);
        let timed_out = self
            .request
            .options
            .deadline
            .is_some_and(|d| Instant::now() >= d);
        if entry.is_ok() || !timed_out {
            self.cache.entries.insert(key, entry.clone());
        }
        entry
    }

    #[allow(clippy::too_many_arguments)] // one call site per segment shape; a struct would only rename them
    fn push(
        &mut self,
        action: ActionId,
        kind: SegmentKind,
        roadmap: Arc<SegmentRoadmap>,
        rest: RobotConfig,
        hold: Option<Attachment>,
        path_cost: f64,
    ) {
        let c = roadmap.counters();
        self.stats.samples += c.samples;
        self.stats.roadmap_vertices += roadmap.vertex_count() as u64;
        self.stats.roadmap_edges += roadmap.edge_count() as u64;
        self.segments.push(MotionSegment {
            action,
            kind,
            roadmap,
            rest,
            hold,
            completes: kind == SegmentKind::Enter,
            path_cost,
        });
    }

    fn validity<'w>(
        &self,
        layers: &'w [ObjectLayout],
        held: Option<Attachment>,
        rest: RobotConfig,
    ) -> Result<Layered<'w>, MotionError>
    where
        'a: 'w,
    {
        let scenario: &'a Scenario = self.scenario;
        let (model, geometry) = (scenario.model(self.robot), scenario.geometry(self.robot));
        let oracles = layers
            .iter()
            .map(|objects| {
                RobotValidity::new(
                    RobotWorld {
                        model,
                        geometry,
                        scene: scenario.scene(),
                        objects,
                        filter: ObjectFilter::All,
                        held,
                    },
                    rest,
                )
                .map_err(MotionError::Geometry)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Layered(oracles))
    }
}

/// A base pose as numbers (for cache keys).
fn base_q(b: BasePose) -> [f64; 3] {
    [b.x, b.y, b.yaw]
}

/// `shape` grown by `margin` on every side.
fn inflate(shape: Shape, margin: f64) -> Shape {
    match shape {
        Shape::Box { half_extents: h } => Shape::Box {
            half_extents: h.map(|x| x + margin),
        },
        Shape::Cylinder {
            radius,
            half_height,
        } => Shape::Cylinder {
            radius: radius + margin,
            half_height: half_height + margin,
        },
        Shape::Sphere { radius } => Shape::Sphere {
            radius: radius + margin,
        },
        Shape::Capsule {
            radius,
            half_height,
        } => Shape::Capsule {
            radius: radius + margin,
            half_height,
        },
    }
}

/// prm's robot oracle over several layers of objects: free only if free in every layer.
struct Layered<'w>(Vec<RobotValidity<'w>>);

impl Layered<'_> {
    /// geom queries made so far.
    fn checks(&self) -> u64 {
        self.0.iter().map(|v| v.check_counters().queries).sum()
    }
}

impl<C> Validity<C> for Layered<'_>
where
    for<'w> RobotValidity<'w>: Validity<C>,
{
    fn is_free(&mut self, q: &C) -> bool {
        self.0.iter_mut().all(|v| v.is_free(q))
    }
}

/// A roadmap from `start` to `goal`: solved within the budget, grown by `growth` more samples,
/// and its (possibly new) shortest path validated again. Returns it with that path's cost.
fn roadmap<S: Space<K>, const K: usize, V: Validity<S::Config>>(
    space: S,
    start: S::Config,
    goal: S::Config,
    options: &MotionOptions,
    (budget, growth): (usize, usize),
    validity: &mut V,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<(Roadmap<S, K>, f64), PrmError> {
    let mut map = Roadmap::new(space, start, goal, options.params, validity)?;
    let limits = Limits {
        max_samples: budget,
        deadline: options.deadline,
    };
    let mut path = map.solve(validity, rng, limits)?;
    if growth > 0 {
        map.grow(growth, validity, rng);
        // A validated path exists, so this terminates without growing (no deadline needed).
        path = map.solve(validity, rng, Limits::samples(usize::MAX))?;
    }
    Ok((map, path.cost))
}
