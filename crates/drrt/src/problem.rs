//! The input of the composite search: per robot an ordered list of motion segments on prm
//! roadmaps, with what the robot holds and which abstract action each segment belongs to; the
//! world; the ordering constraints. Checked and indexed once in [`CompositeProblem::new`].

use crate::clearance::{
    PRIORITY_MARGIN, ROBOT_MARGIN, Reach, inflated_attachment, inflated_geometry,
};
use crate::error::DrrtError;
use geom::{Attachment, ObjectLayout, RobotGeometry, RobotState, StaticScene};
use hcsp_core::{ActionId, ArmConfig, BasePose, MovableId, Ordering, Pose, RobotConfig, RobotId};
use kin::RobotModel;
use prm::{ArmRoadmap, BaseRoadmap, EdgeData, EdgeId, EdgeState, RoadmapRef, Space, VertexId};
use std::collections::{BinaryHeap, HashMap};

/// One motion segment ("mode") of a robot: a roadmap with a start and a goal vertex, the fixed
/// part of the configuration, what is held, and the abstract action it belongs to.
#[derive(Clone, Debug)]
pub struct Segment<'a> {
    /// The roadmap.
    pub map: RoadmapRef<'a>,
    /// Where the segment starts (by default the roadmap's start).
    pub start: VertexId,
    /// Where it ends (by default the roadmap's goal).
    pub goal: VertexId,
    /// The configuration the roadmap's moving part is combined with (arm for base segments,
    /// base for arm segments; the other half is ignored).
    pub rest: RobotConfig,
    /// The object held during the segment (a transfer), attached to a link.
    pub hold: Option<Attachment>,
    /// The abstract action the segment belongs to.
    pub action: ActionId,
    /// Whether reaching the goal completes the action (the grasp or the placement happens
    /// there). A completing segment that holds an object releases it at the goal, where it then
    /// stays (until grasped again).
    pub completes: bool,
    /// Whether this is a *gate*: a segment of its action that does not complete it, whose goal
    /// the robot enters only once the `before` actions of its action's orderings are complete,
    /// as it would the goal of the completing segment. At the start of an action, a
    /// zero-length gate holds the robot where it stands until its predecessors are done,
    /// instead of next to the object it is to grasp, in the way of whoever still has to put
    /// it there. A gate is a pause before the action, not part of it: the action's span
    /// starts after its gates.
    pub gate: bool,
    /// Movable objects this robot may touch during the segment: the object it is about to grasp
    /// (the fingers close round it) and, in the arm-back-home segment after a placement, the
    /// object just put down (the fingers open round it). All other present objects are
    /// obstacles.
    pub exempt: Vec<MovableId>,
    /// Whether the robot may stop before this segment, which must then be its last and
    /// complete nothing: a drive out of the others' way after its last action (refine's
    /// parking), needed only if someone would otherwise pass where it stands. Prioritized
    /// planning, finding no timed path through it, keeps the robot where the segment starts
    /// if it can stand there for good.
    pub optional: bool,
    /// Whether the robot follows the segment's roadmap path as it is, never shortcut: a
    /// straight-line approach or retreat that refine solved by IK step by step (a chain
    /// roadmap), which a straight motion in joint space between its ends would bend.
    pub keep_path: bool,
}

impl<'a> Segment<'a> {
    /// A base segment on `map` from its start to its goal, the arm at `arm` (usually home).
    pub fn base(map: &'a BaseRoadmap, arm: ArmConfig, action: ActionId) -> Self {
        Self {
            start: map.start(),
            goal: map.goal(),
            map: RoadmapRef::Base(map),
            rest: RobotConfig {
                base: *map.config(map.start()),
                arm,
            },
            hold: None,
            action,
            completes: false,
            gate: false,
            exempt: Vec::new(),
            optional: false,
            keep_path: false,
        }
    }

    /// A segment on `map` (base or arm) from its start to its goal, the other half of the
    /// configuration fixed at `rest`'s (its moving half is ignored).
    pub fn on(map: RoadmapRef<'a>, rest: RobotConfig, action: ActionId) -> Self {
        match map {
            RoadmapRef::Base(m) => Self::base(m, rest.arm, action),
            RoadmapRef::Arm(m) => Self::arm(m, rest.base, action),
        }
    }

    /// An arm segment on `map` from its start to its goal, the base fixed at `base`.
    pub fn arm(map: &'a ArmRoadmap, base: BasePose, action: ActionId) -> Self {
        Self {
            start: map.start(),
            goal: map.goal(),
            map: RoadmapRef::Arm(map),
            rest: RobotConfig {
                base,
                arm: ArmConfig(*map.config(map.start())),
            },
            hold: None,
            action,
            completes: false,
            gate: false,
            exempt: Vec::new(),
            optional: false,
            keep_path: false,
        }
    }

    /// This segment, holding `attachment`.
    pub fn holding(mut self, attachment: Attachment) -> Self {
        self.hold = Some(attachment);
        self
    }

    /// This segment, completing its action at the goal.
    pub fn completing(mut self) -> Self {
        self.completes = true;
        self
    }

    /// This segment, a gate of its action (see [`Segment::gate`]).
    pub fn gating(mut self) -> Self {
        self.gate = true;
        self
    }

    /// Whether the robot enters this segment's goal only after the `before` actions of its
    /// action's orderings: a completing segment, or a gate.
    pub fn waits(&self) -> bool {
        self.completes || self.gate
    }

    /// This segment, one the robot may leave out (see [`Segment::optional`]).
    pub fn optional(mut self) -> Self {
        self.optional = true;
        self
    }

    /// This segment, followed as its roadmap has it (see [`Segment::keep_path`]).
    pub fn keeping_path(mut self) -> Self {
        self.keep_path = true;
        self
    }

    /// This segment, allowed to touch `objects`.
    pub fn exempting(mut self, objects: &[MovableId]) -> Self {
        self.exempt.extend_from_slice(objects);
        self
    }

    /// The full configuration at a vertex of the segment's roadmap.
    ///
    /// # Panics
    /// If the vertex is not of this roadmap.
    pub fn config(&self, v: VertexId) -> RobotConfig {
        self.map.config(v, &self.rest)
    }

    pub(crate) fn edge_count(&self) -> usize {
        self.map.edge_count()
    }

    pub(crate) fn vertex_count(&self) -> usize {
        self.map.vertex_count()
    }

    /// Neighbours of `v` over edges not known to be blocked: (vertex, edge, edge length, state).
    pub(crate) fn for_each_neighbor(
        &self,
        v: VertexId,
        mut f: impl FnMut(VertexId, EdgeId, f64, EdgeState),
    ) {
        self.map
            .for_each_edge(v, |(u, e, w): (VertexId, EdgeId, EdgeData)| {
                if w.state != EdgeState::Blocked {
                    f(u, e, w.length, w.state);
                }
            });
    }

    /// Whether an edge of this segment's roadmap must be self-collision checked by the
    /// composite checker: arm motions on edges prm has not validated. (Base motions keep the
    /// arm fixed, so self-collision cannot change along them.)
    pub(crate) fn needs_self_check(&self, state: EdgeState) -> bool {
        self.map.is_arm() && state != EdgeState::Free
    }

    /// A random point of the segment's space (from `rng`), as a tangent-space target.
    pub(crate) fn sample<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> Point {
        match self.map {
            RoadmapRef::Base(m) => {
                let q = m.space().sample(rng);
                [q.x, q.y, q.yaw, 0.0, 0.0, 0.0, 0.0]
            }
            RoadmapRef::Arm(m) => m.space().sample(rng),
        }
    }

    /// The point of a vertex in the same coordinates as [`sample`](Self::sample).
    pub(crate) fn point(&self, v: VertexId) -> Point {
        match self.map {
            RoadmapRef::Base(m) => {
                let q = m.config(v);
                [q.x, q.y, q.yaw, 0.0, 0.0, 0.0, 0.0]
            }
            RoadmapRef::Arm(m) => *m.config(v),
        }
    }

    /// The displacement `a → b` in the segment's metric coordinates (base: dx, dy, w·Δyaw the
    /// short way round; arm: the joint differences).
    pub(crate) fn delta(&self, a: &Point, b: &Point) -> Point {
        match self.map {
            RoadmapRef::Base(m) => [
                b[0] - a[0],
                b[1] - a[1],
                m.space().yaw_weight * prm::yaw_difference(a[2], b[2]),
                0.0,
                0.0,
                0.0,
                0.0,
            ],
            RoadmapRef::Arm(_) => std::array::from_fn(|i| b[i] - a[i]),
        }
    }
}

/// A point of a segment's space: 7 arm joints, or (x, y, yaw) padded with zeros.
pub(crate) type Point = [f64; 7];

/// One robot's part of the composite problem.
#[derive(Clone, Debug)]
pub struct RobotTrack<'a> {
    /// The robot.
    pub robot: RobotId,
    /// Its kinematic model (FK, velocity limits).
    pub model: &'a RobotModel,
    /// Its collision geometry.
    pub geometry: &'a RobotGeometry,
    /// Where it is at time 0 (the first segment must start here). A robot without segments
    /// stays here.
    pub start: RobotConfig,
    /// Its segments, in execution order.
    pub segments: Vec<Segment<'a>>,
}

impl<'a> RobotTrack<'a> {
    /// The track of `robot` in a loaded scenario: its model and geometry, starting where the
    /// problem's initial state puts it.
    pub fn of_scenario(sc: &'a kin::Scenario, robot: RobotId, segments: Vec<Segment<'a>>) -> Self {
        Self {
            robot,
            model: sc.model(robot),
            geometry: sc.geometry(robot),
            start: sc.problem().robot(robot).start,
            segments,
        }
    }
}

/// Tolerance for "the same configuration" where segments meet.
const SAME: f64 = 1e-9;

fn same_config(a: &RobotConfig, b: &RobotConfig) -> bool {
    let (qa, qb) = (a.to_array(), b.to_array());
    (0..qa.len()).all(|k| {
        let d = if k == 2 {
            prm::yaw_difference(qa[k], qb[k])
        } else {
            qb[k] - qa[k]
        };
        d.abs() <= SAME
    })
}

/// A composite problem, checked and indexed: what [`plan`](crate::plan) and
/// [`synchronous`](crate::synchronous) search.
#[derive(Debug)]
pub struct CompositeProblem<'a> {
    pub(crate) robots: Vec<RobotTrack<'a>>,
    pub(crate) scene: &'a StaticScene,
    pub(crate) layout: ObjectLayout,
    pub(crate) orderings: Vec<Ordering>,
    /// The movable objects of the layout, in id order (object slot i ↔ `movables[i]`).
    pub(crate) movables: Vec<MovableId>,
    /// Object poses: the initial ones (slot i at index i), then one per releasing segment.
    pub(crate) poses: Vec<Pose>,
    /// Per robot, per segment: index into `poses` of the pose a releasing segment leaves its
    /// object at, with the object's slot.
    pub(crate) releases: Vec<Vec<Option<(usize, u32)>>>,
    /// Per robot, per segment: slot of the held object.
    pub(crate) held_slot: Vec<Vec<Option<usize>>>,
    /// Per robot, per segment: the movable objects that are obstacles.
    pub(crate) obstacles: Vec<Vec<Vec<MovableId>>>,
    /// Per robot, per segment: cost to the segment goal of every roadmap vertex.
    pub(crate) cost_to_go: Vec<Vec<Vec<f64>>>,
    /// Per robot, per segment: time (s) to the segment goal of every roadmap vertex at full
    /// speed ([`CompositeProblem::time_to_go`]).
    time_to_go: Vec<Vec<Vec<f64>>>,
    /// Per robot, per segment: the `before` sides of the orderings on its action, if the
    /// segment completes it or is one of its gates ([`Segment::waits`]), as (robot index,
    /// segment index) of their completing segments.
    pub(crate) waits_for: Vec<Vec<Vec<(usize, usize)>>>,
    /// Per robot: velocity limits in q order.
    pub(crate) velocity: Vec<[f64; hcsp_core::ROBOT_DOF]>,
    /// Initial object state: per slot, index into `poses` (or [`ABSENT`]).
    pub(crate) initial_objects: Vec<u32>,
    /// Every pose each object takes in the problem, each as an object of its own: what a
    /// robot's edge is checked against once for every object layout
    /// ([`CompositeChecker::world_hits_of`](crate::check::CompositeChecker::world_hits_of)).
    pub(crate) pose_layout: ObjectLayout,
    /// Per object slot: its poses (indices into `poses`) with their ids in `pose_layout`.
    pub(crate) pose_ids: PoseIds,
    /// Per robot: its geometry grown by half the robot–robot margin (robot–robot checks only).
    pub(crate) inflated: Vec<RobotGeometry>,
    /// Per robot, per segment: the held object grown likewise.
    pub(crate) inflated_holds: Vec<Vec<Option<Attachment>>>,
    /// The same grown by half of the prioritized search's wider margin.
    pub(crate) coarse: Vec<RobotGeometry>,
    pub(crate) coarse_holds: Vec<Vec<Option<Attachment>>>,
    /// Per robot: how far its points can move for a joint-space motion.
    pub(crate) reach: Vec<Reach>,
}

/// An object slot's pose index when the object is not in the world.
pub(crate) const ABSENT: u32 = u32::MAX;

/// Per object slot: the poses it takes (indices into [`CompositeProblem::poses`]), each with
/// its id in [`CompositeProblem::pose_layout`].
pub(crate) type PoseIds = Vec<Vec<(u32, MovableId)>>;

impl<'a> CompositeProblem<'a> {
    /// Checks and indexes a composite problem.
    ///
    /// - `robots`: one track per robot, in [`RobotId`] order of the problem (robot `i` of the
    ///   list is the `i`-th robot of the composite configuration);
    /// - `scene`: the fixed objects;
    /// - `objects`: the movable objects at their poses at time 0 (absent ones are not in the
    ///   world; an object held at time 0 is absent there and held by its first segment);
    /// - `orderings`: the constraints ≺ (task plan and added ones). An ordering whose actions
    ///   are not completed by any segment is ignored if neither side is known; otherwise each
    ///   side must be completed by exactly one segment.
    ///
    /// Fails (naming the robot and segment) if segments do not meet, a vertex is unknown, a goal
    /// is not connected on its roadmap, an attachment does not fit, a velocity limit is bad, or
    /// an ordering's action is not completed by exactly one segment.
    pub fn new(
        robots: Vec<RobotTrack<'a>>,
        scene: &'a StaticScene,
        objects: &ObjectLayout,
        orderings: &[Ordering],
    ) -> Result<Self, DrrtError> {
        let movables: Vec<MovableId> = objects.ids().collect();
        let slot_of = |m: MovableId| movables.iter().position(|&x| x == m);
        let mut poses: Vec<Pose> = movables.iter().map(|&m| objects.pose(m)).collect();
        let initial_objects: Vec<u32> = movables
            .iter()
            .enumerate()
            .map(|(i, &m)| {
                if objects.is_present(m) {
                    i as u32
                } else {
                    ABSENT
                }
            })
            .collect();
        let mut completion: HashMap<ActionId, Vec<(usize, usize)>> = HashMap::new();
        let mut gates: HashMap<ActionId, Vec<(usize, usize)>> = HashMap::new();
        let (mut releases, mut held_slot, mut obstacles, mut cost_to_go, mut velocity) =
            (vec![], vec![], vec![], vec![], vec![]);
        let (mut inflated, mut inflated_holds, mut reach) = (vec![], vec![], vec![]);
        let (mut coarse, mut coarse_holds) = (vec![], vec![]);
        for (ri, track) in robots.iter().enumerate() {
            let robot = track.robot;
            for (margin, out) in [
                (ROBOT_MARGIN, &mut inflated),
                (PRIORITY_MARGIN, &mut coarse),
            ] {
                out.push(inflated_geometry(track.model, robot, margin).map_err(|e| {
                    DrrtError::BadGeometry {
                        robot,
                        why: e.to_string(),
                    }
                })?);
            }
            // Per segment: what it holds, grown by half of a margin.
            let grown = |margin: f64| -> Vec<Option<Attachment>> {
                track
                    .segments
                    .iter()
                    .map(|s| s.hold.as_ref().map(|a| inflated_attachment(a, margin)))
                    .collect()
            };
            coarse_holds.push(grown(PRIORITY_MARGIN));
            let holds: Vec<&Attachment> = track
                .segments
                .iter()
                .filter_map(|s| s.hold.as_ref())
                .collect();
            reach.push(Reach::new(track.model, &holds));
            inflated_holds.push(grown(ROBOT_MARGIN));
            let vel = *track.model.velocity_limits();
            if let Some((joint, &value)) = vel
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && **v > 0.0))
            {
                return Err(DrrtError::BadVelocity {
                    robot,
                    joint,
                    value,
                });
            }
            velocity.push(vel);
            let mut at = track.start;
            let (mut rel, mut held, mut obs, mut costs) = (vec![], vec![], vec![], vec![]);
            let mut fk = vec![Pose::identity(); track.model.link_count()];
            for (k, seg) in track.segments.iter().enumerate() {
                let n = seg.vertex_count();
                for v in [seg.start, seg.goal] {
                    if v.index() >= n {
                        return Err(DrrtError::UnknownVertex {
                            robot,
                            segment: k,
                            vertex: v.index(),
                        });
                    }
                }
                if seg.start == seg.goal {
                    return Err(DrrtError::EmptySegment { robot, segment: k });
                }
                let first = seg.config(seg.start);
                if !same_config(&at, &first) {
                    return Err(DrrtError::Discontinuous {
                        robot,
                        segment: k,
                        expected: format!("{at:?}"),
                        found: format!("{first:?}"),
                    });
                }
                at = seg.config(seg.goal);
                let c = dijkstra(seg, seg.goal);
                if !c[seg.start.index()].is_finite() {
                    return Err(DrrtError::Disconnected { robot, segment: k });
                }
                costs.push(c);
                let mut slot = None;
                if let Some(att) = &seg.hold {
                    slot = Some(slot_of(att.object).ok_or(DrrtError::UnknownObject {
                        robot,
                        segment: k,
                        object: att.object,
                    })?);
                    track.model.fk(&at, &mut fk);
                    RobotState::new(track.geometry, &fk, Some(att)).map_err(|e| {
                        DrrtError::BadAttachment {
                            robot,
                            segment: k,
                            why: e.to_string(),
                        }
                    })?;
                }
                held.push(slot);
                rel.push(match (seg.completes, slot, &seg.hold) {
                    (true, Some(s), Some(att)) => {
                        // Released where the gripper leaves it: the held pose at the goal.
                        poses.push(fk[att.link] * att.link_from_object);
                        Some((s, (poses.len() - 1) as u32))
                    }
                    _ => None,
                });
                obs.push(
                    movables
                        .iter()
                        .copied()
                        .filter(|m| !seg.exempt.contains(m))
                        .collect(),
                );
                if seg.completes {
                    completion.entry(seg.action).or_default().push((ri, k));
                } else if seg.gate {
                    gates.entry(seg.action).or_default().push((ri, k));
                }
            }
            releases.push(rel);
            held_slot.push(held);
            obstacles.push(obs);
            cost_to_go.push(costs);
        }
        let mut waits_for: Vec<Vec<Vec<(usize, usize)>>> = robots
            .iter()
            .map(|t| vec![Vec::new(); t.segments.len()])
            .collect();
        let one = |a: ActionId| -> Result<(usize, usize), DrrtError> {
            match completion.get(&a).map(Vec::as_slice) {
                Some([x]) => Ok(*x),
                other => Err(DrrtError::Completion {
                    action: a,
                    count: other.map_or(0, <[_]>::len),
                }),
            }
        };
        for o in orderings {
            if !completion.contains_key(&o.before) && !completion.contains_key(&o.after) {
                continue;
            }
            let before = one(o.before)?;
            let (ra, ka) = one(o.after)?;
            waits_for[ra][ka].push(before);
            for &(rg, kg) in gates.get(&o.after).into_iter().flatten() {
                waits_for[rg][kg].push(before);
            }
        }
        let object_poses = |e: geom::GeomError| DrrtError::ObjectPoses { why: e.to_string() };
        let (pose_layout, pose_ids) =
            pose_objects(objects, &movables, &poses, &initial_objects, &releases)
                .map_err(object_poses)?;
        let mut problem = Self {
            robots,
            scene,
            layout: objects.clone(),
            orderings: orderings.to_vec(),
            movables,
            poses,
            releases,
            held_slot,
            obstacles,
            cost_to_go,
            waits_for,
            velocity,
            initial_objects,
            pose_layout,
            pose_ids,
            inflated,
            inflated_holds,
            coarse,
            coarse_holds,
            reach,
            time_to_go: Vec::new(),
        };
        // Once per problem: the roadmaps do not change during Step 4, and every robot search
        // of prioritized planning (and the lockstep baseline) descends these.
        problem.time_to_go = (0..problem.robots.len())
            .map(|r| {
                let segments = &problem.robots[r].segments;
                segments
                    .iter()
                    .map(|seg| time_to_goal(&problem, r, seg))
                    .collect()
            })
            .collect();
        Ok(problem)
    }

    /// The robots' tracks.
    pub fn robots(&self) -> &[RobotTrack<'a>] {
        &self.robots
    }

    /// The ordering constraints.
    pub fn orderings(&self) -> &[Ordering] {
        &self.orderings
    }

    /// The movable objects at time 0.
    pub fn initial_layout(&self) -> &ObjectLayout {
        &self.layout
    }

    /// The fixed scene.
    pub fn scene(&self) -> &StaticScene {
        self.scene
    }

    /// How long robot `r` needs from `a` to `b` at its velocity limits:
    /// `max_j |Δq_j| / vmax_j` (yaw the short way round).
    pub fn duration(&self, r: usize, a: &RobotConfig, b: &RobotConfig) -> f64 {
        duration(&self.velocity[r], a, b)
    }

    /// Per vertex of robot `r`'s segment `k`: the time (s) to the segment's goal at full speed
    /// over its roadmap (edges known blocked skipped), the cost-to-go of prioritized planning's
    /// robot searches and the descent of the synchronous baseline's paths.
    pub(crate) fn time_to_go(&self, r: usize, k: usize) -> &[f64] {
        &self.time_to_go[r][k]
    }
}

/// How long a robot with velocity limits `vel` (q order) needs from `a` to `b` along the
/// straight line: `max_j |Δq_j| / vmax_j`, yaw the short way round. The one time model of
/// every plan (and of refine's Step-2 cost).
pub fn duration(vel: &[f64; hcsp_core::ROBOT_DOF], a: &RobotConfig, b: &RobotConfig) -> f64 {
    let (qa, qb) = (a.to_array(), b.to_array());
    (0..qa.len())
        .map(|k| {
            let d = if k == 2 {
                prm::yaw_difference(qa[k], qb[k])
            } else {
                qb[k] - qa[k]
            };
            d.abs() / vel[k]
        })
        .fold(0.0, f64::max)
}

/// The configuration a fraction `t` of the way from `a` to `b` (yaw the short way round, not
/// wrapped: trajectories keep yaw continuous).
pub(crate) fn interpolate(a: &RobotConfig, b: &RobotConfig, t: f64) -> RobotConfig {
    let dyaw = prm::yaw_difference(a.base.yaw, b.base.yaw);
    RobotConfig {
        base: BasePose::new(
            a.base.x + t * (b.base.x - a.base.x),
            a.base.y + t * (b.base.y - a.base.y),
            a.base.yaw + t * dyaw,
        ),
        arm: ArmConfig(std::array::from_fn(|j| {
            a.arm.0[j] + t * (b.arm.0[j] - a.arm.0[j])
        })),
    }
}

/// Interior samples of a robot motion `a → b` at prm's resolutions (base position, yaw, arm).
pub(crate) fn samples(a: &RobotConfig, b: &RobotConfig) -> usize {
    let lin = crate::clearance::planar(b.base.x - a.base.x, b.base.y - a.base.y);
    let ang = prm::yaw_difference(a.base.yaw, b.base.yaw).abs();
    let arm = (0..hcsp_core::ARM_DOF)
        .map(|j| (b.arm.0[j] - a.arm.0[j]).abs())
        .fold(0.0, f64::max);
    geom::edge_sample_count(lin, prm::BASE_LINEAR_RESOLUTION)
        .max(geom::edge_sample_count(ang, prm::BASE_ANGULAR_RESOLUTION))
        .max(geom::edge_sample_count(arm, prm::ARM_RESOLUTION))
}

/// Dijkstra's open-list entry: a min-heap by cost, then by vertex index.
#[derive(Clone, Copy, PartialEq)]
struct Open {
    /// Cost from the vertex to the target.
    cost: f64,
    /// The vertex's index.
    vertex: u32,
}
impl Eq for Open {}
impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Open {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.cost
            .total_cmp(&self.cost)
            .then(o.vertex.cmp(&self.vertex))
    }
}

/// Cost to `target` of every vertex over edges not known blocked (once per segment, at setup),
/// by the roadmap's edge lengths.
fn dijkstra(seg: &Segment, target: VertexId) -> Vec<f64> {
    dijkstra_by(seg, target, |_, _, len| len)
}

/// Per vertex of the segment's roadmap: the time (s) to its goal at full speed (Dijkstra over
/// edge durations, edges known blocked skipped), for [`CompositeProblem::time_to_go`].
fn time_to_goal(p: &CompositeProblem, r: usize, seg: &Segment) -> Vec<f64> {
    dijkstra_by(seg, seg.goal, |v, u, _| {
        p.duration(r, &seg.config(v), &seg.config(u))
    })
}

/// Cost to `target` of every vertex over edges not known blocked, an edge `v → u` costing
/// `weight(v, u, length)`.
pub(crate) fn dijkstra_by(
    seg: &Segment,
    target: VertexId,
    mut weight: impl FnMut(VertexId, VertexId, f64) -> f64,
) -> Vec<f64> {
    let mut cost = vec![f64::INFINITY; seg.vertex_count()];
    let mut heap = BinaryHeap::new();
    cost[target.index()] = 0.0;
    heap.push(Open {
        cost: 0.0,
        vertex: target.index() as u32,
    });
    while let Some(Open { cost: g, vertex: v }) = heap.pop() {
        if g > cost[v as usize] {
            continue;
        }
        let v = VertexId::new(v as usize);
        seg.for_each_neighbor(v, |u, _, len, _| {
            let gu = g + weight(v, u, len);
            if gu < cost[u.index()] {
                cost[u.index()] = gu;
                heap.push(Open {
                    cost: gu,
                    vertex: u.index() as u32,
                });
            }
        });
    }
    cost
}

/// Every pose each object slot takes (where it starts, where each releasing segment leaves
/// it) as an object of its own in one layout, with the ids per slot: ids past the problem's
/// own, so that none is taken for a held object.
fn pose_objects(
    layout: &ObjectLayout,
    movables: &[MovableId],
    poses: &[Pose],
    initial_objects: &[u32],
    releases: &[Vec<Option<(usize, u32)>>],
) -> Result<(ObjectLayout, PoseIds), geom::GeomError> {
    let mut per_slot: Vec<Vec<u32>> = initial_objects
        .iter()
        .map(|&i| if i == ABSENT { vec![] } else { vec![i] })
        .collect();
    for &(slot, idx) in releases.iter().flatten().flatten() {
        per_slot[slot].push(idx);
    }
    let base = movables.iter().map(|m| m.index() + 1).max().unwrap_or(0);
    let mut shapes = Vec::new();
    let ids: PoseIds = per_slot
        .into_iter()
        .enumerate()
        .map(|(slot, mut poses)| {
            poses.sort_unstable();
            poses.dedup();
            poses
                .into_iter()
                .map(|idx| {
                    let id = MovableId::new(base + shapes.len());
                    shapes.push((id, layout.shape(movables[slot]), idx));
                    (idx, id)
                })
                .collect()
        })
        .collect();
    let items: Vec<(MovableId, geom::Shape)> = shapes.iter().map(|&(id, s, _)| (id, s)).collect();
    let mut out = ObjectLayout::new(&items)?;
    for &(id, _, idx) in &shapes {
        out.set_pose(id, &poses[idx as usize]);
    }
    Ok((out, ids))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q(x: f64, y: f64, yaw: f64, j0: f64) -> RobotConfig {
        let mut arm = [0.0; 7];
        arm[0] = j0;
        RobotConfig {
            base: BasePose::new(x, y, yaw),
            arm: ArmConfig(arm),
        }
    }

    #[test]
    fn duration_is_the_slowest_joint_and_takes_yaw_the_short_way() {
        let mut vel = [1.0; hcsp_core::ROBOT_DOF];
        vel[0] = 0.5;
        vel[3] = 2.0;
        // 1 m in x at 0.5 m/s beats 1 rad of joint 1 at 2 rad/s.
        assert_eq!(
            duration(&vel, &q(0.0, 0.0, 0.0, 0.0), &q(1.0, 0.0, 0.0, 1.0)),
            2.0
        );
        // From yaw 3.1 to −3.1 is 0.083 rad, not 6.2.
        let d = duration(&vel, &q(0.0, 0.0, 3.1, 0.0), &q(0.0, 0.0, -3.1, 0.0));
        assert!(
            (d - (2.0 * std::f64::consts::PI - 6.2)).abs() < 1e-12,
            "{d}"
        );
    }

    #[test]
    fn interpolation_keeps_yaw_continuous_and_samples_meet_the_resolutions() {
        let (a, b) = (q(0.0, 0.0, 3.1, 0.0), q(1.0, 0.0, -3.1, 0.5));
        let mid = interpolate(&a, &b, 0.5);
        assert!((mid.base.yaw - (3.1 + 0.5 * (2.0 * std::f64::consts::PI - 6.2))).abs() < 1e-12);
        assert!((mid.base.x - 0.5).abs() < 1e-12 && (mid.arm.0[0] - 0.25).abs() < 1e-12);
        assert_eq!(interpolate(&a, &b, 1.0).base.x, 1.0);
        // 1 m at 2 cm: 50 steps, 49 interior points (the arm's 0.5 rad at 0.05 needs fewer).
        assert_eq!(samples(&a, &b), 49);
        assert_eq!(samples(&a, &a), 0);
    }

    #[test]
    fn same_config_compares_yaw_on_the_circle() {
        let a = q(1.0, 2.0, std::f64::consts::PI, 0.3);
        let b = q(1.0, 2.0, -std::f64::consts::PI, 0.3);
        assert!(same_config(&a, &b));
        assert!(!same_config(&a, &q(1.0, 2.0, 0.0, 0.3)));
    }
}
