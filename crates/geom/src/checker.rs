//! The collision queries of the planner: robot vs world, self-collision, robot vs robot.
//!
//! Collision rule (see also [`RESTING_TOLERANCE`](crate::RESTING_TOLERANCE)):
//! - a robot link collides with anything it touches or overlaps (parry's `intersection_test`);
//! - a held object is a rigid part of its robot: it collides, as a link does, with anything it
//!   touches (fixed objects, movable objects, other robots and what they hold) except its
//!   holder's gripper links (issue 15: a held box allowed the resting tolerance was dragged
//!   1.4 mm deep across the shelf it was lifted off). The planner therefore grasps and places
//!   an object a little above its support (refine's Step 2), never touching it;
//! - two objects at rest (fixed or movable) collide only if they interpenetrate by more than
//!   `RESTING_TOLERANCE` (objects rest on surfaces and on each other).
//!
//! A planner's checker ([`Checker::planning`]) also keeps every robot *link*
//! [`PLANNING_CLEARANCE`] away from the fixed scene and the movable objects: a plan that the
//! exact rule passes may still graze a surface by micrometres, and another collision checker
//! (PyBullet's, with its own numerics and forward kinematics) then reports a contact of a
//! hundredth of a millimetre (docs/pybullet-crosscheck.md).
//! Held objects keep the exact rule (they are taken off and put down a fraction of a millimetre
//! above their support), and so do robot-robot and self-collision queries. The validator checks
//! with the exact rule ([`Checker::new`]), so the margin is the planner's alone.

use crate::body::{Body, Contact};
use crate::convert::{aabbs_overlap, grown_aabb, intersects};
use crate::objects::{ObjectLayout, ObjectSlot};
use crate::placed::Placed;
use crate::robot::{RobotGeometry, RobotState};
use crate::scene::StaticScene;
use hcsp_core::MovableId;

/// How far (m) a planner keeps robot links from the fixed scene and the movable objects
/// ([`Checker::planning`]; see the [module docs](self)): well above the hundredths of a
/// millimetre by which Bullet and parry disagree, well below what makes tight placements (a
/// cabinet shelf) unreachable; docs/EXPERIMENTS.md has the values tried and what each cost.
pub const PLANNING_CLEARANCE: f64 = 3e-4;

/// Which movable objects a robot query must consider.
#[derive(Clone, Copy, Debug)]
pub enum ObjectFilter<'a> {
    /// Every present object.
    All,
    /// Only these objects (absent ones among them are skipped).
    Only(&'a [MovableId]),
    /// No movable object (fixed scene only).
    None,
}

/// How many queries and narrow-phase tests a [`Checker`] ran (for statistics).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CheckCounters {
    /// Calls to `robot_vs_world`, `self_collision` and `robot_vs_robot`.
    pub queries: u64,
    /// Exact shape-pair tests run after the AABB tests passed.
    pub narrow_phase: u64,
}

impl hcsp_core::Counters for CheckCounters {
    fn add(&mut self, other: &Self) {
        self.queries += other.queries;
        self.narrow_phase += other.narrow_phase;
    }
}

impl std::fmt::Display for CheckCounters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} queries, {} narrow-phase tests",
            self.queries, self.narrow_phase
        )
    }
}

/// The smallest distance between the surfaces of a sphere of `a` and one of `b` (infinite if
/// either has none), or `None` if two of them meet by [`spheres_meet`]'s test (the same
/// comparison, so that the two never disagree).
fn sphere_gap(a: &[([f64; 3], f64)], b: &[([f64; 3], f64)]) -> Option<f64> {
    let mut gap = f64::INFINITY;
    for (ca, ra) in a {
        for (cb, rb) in b {
            let d2: f64 = (0..3).map(|i| (ca[i] - cb[i]).powi(2)).sum();
            let touch = ra + rb;
            if d2 <= touch * touch {
                return None;
            }
            // Only a pair nearer than the best so far needs its square root.
            let beat = gap + touch;
            if d2 < beat * beat {
                gap = d2.sqrt() - touch;
            }
        }
    }
    Some(gap)
}

/// Whether some sphere of `a` overlaps some sphere of `b`.
fn spheres_meet(a: &[([f64; 3], f64)], b: &[([f64; 3], f64)]) -> bool {
    a.iter().any(|(ca, ra)| {
        b.iter().any(|(cb, rb)| {
            let d2: f64 = (0..3).map(|i| (ca[i] - cb[i]).powi(2)).sum();
            d2 <= (ra + rb) * (ra + rb)
        })
    })
}

/// The first contact of the loaded robot `a` (links, then its held object) with object `id`,
/// unless it holds that object; links count as touching within `clearance` of it.
fn object_contact(
    a: &mut Placed,
    g: &RobotGeometry,
    (id, o): (MovableId, &ObjectSlot),
    clearance: f32,
    counters: &mut CheckCounters,
) -> Option<Contact> {
    let held_id = a.held.as_ref().map(|h| h.object);
    let near = grown_aabb(&o.aabb, clearance);
    if Some(id) == held_id || !aabbs_overlap(&a.aabb, &near) {
        return None;
    }
    let grown = o.prim.prim.grown(clearance);
    for link in 0..g.link_count() {
        if !aabbs_overlap(&a.bounds[link], &near) {
            continue;
        }
        a.ensure(g, link);
        for wp in &a.prims[g.link_prims[link].clone()] {
            if aabbs_overlap(&wp.aabb, &near) {
                counters.narrow_phase += 1;
                if intersects(&wp.pose, &wp.prim, &o.world, &grown) {
                    return Some(Contact {
                        a: a.link_body(wp.link),
                        b: Body::Movable(id),
                    });
                }
            }
        }
    }
    if let Some(h) = &a.held
        && aabbs_overlap(&h.aabb, &o.aabb)
    {
        counters.narrow_phase += 1;
        if intersects(&h.pose, &h.prim, &o.world, &o.prim.prim) {
            return Some(Contact {
                a: a.held_body(h),
                b: Body::Movable(id),
            });
        }
    }
    None
}

/// The world bounding spheres (centre, radius) of the robot's links that have primitives and
/// of its held object, as the queries see them; `None` if a pose is not finite.
#[cfg(test)]
pub(crate) fn world_spheres(state: &RobotState) -> Option<Vec<([f64; 3], f64)>> {
    let mut placed = Placed::default();
    placed.load(state).is_none().then_some(placed.spheres)
}

/// Runs the collision queries, with reusable scratch (converted poses, AABBs, broad-phase
/// candidates): no allocation per query once the buffers have grown to the robot's size.
///
/// # Example
/// ```
/// use geom::{Checker, ObjectFilter, ObjectLayout, Pose, RobotGeometry, RobotState, Shape, StaticScene};
/// use hcsp_core::{FixedId, RobotId};
/// let scene = StaticScene::new(&[(FixedId::new(0), Shape::cuboid(1.0, 1.0, 0.7), Pose::translation(2.0, 0.0, 0.35))]).unwrap();
/// let objects = ObjectLayout::new(&[]).unwrap();
/// let robot = RobotGeometry::new(RobotId::new(0), vec![vec![(Shape::Sphere { radius: 0.2 }, Pose::identity())]], &[], &[]).unwrap();
/// let mut checker = Checker::new();
/// let far = [Pose::translation(0.0, 0.0, 0.5)];
/// let state = RobotState::new(&robot, &far, None).unwrap();
/// assert!(checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::All).is_none());
/// let inside = [Pose::translation(2.0, 0.0, 0.5)];
/// let state = RobotState::new(&robot, &inside, None).unwrap();
/// assert!(checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::All).is_some());
/// ```
#[derive(Debug, Default)]
pub struct Checker {
    a: Placed,
    b: Placed,
    candidates: Vec<u32>,
    counters: CheckCounters,
    /// How far links must stay from the fixed scene and the movable objects (m); 0 for the
    /// exact rule.
    clearance: f64,
}

impl Checker {
    /// A checker with the exact rule (see the [module docs](self)) and empty scratch (it
    /// grows on first use): the validator's.
    pub fn new() -> Self {
        Self::default()
    }

    /// A planner's checker: [`robot_vs_world`](Self::robot_vs_world) and
    /// [`objects_touched`](Self::objects_touched) count a link within [`PLANNING_CLEARANCE`] of
    /// a fixed or movable object as touching it.
    ///
    /// # Example
    /// ```
    /// use geom::{Checker, ObjectFilter, ObjectLayout, Pose, RobotGeometry, RobotState, Shape, StaticScene};
    /// use hcsp_core::{FixedId, RobotId};
    /// let wall = (FixedId::new(0), Shape::cuboid(0.2, 2.0, 1.0), Pose::translation(1.0, 0.0, 0.5));
    /// let scene = StaticScene::new(&[wall]).unwrap();
    /// let objects = ObjectLayout::new(&[]).unwrap();
    /// let ball = RobotGeometry::new(RobotId::new(0), vec![vec![(Shape::Sphere { radius: 0.1 }, Pose::identity())]], &[], &[]).unwrap();
    /// // The ball's surface 0.2 mm from the wall's face at x = 0.9.
    /// let near = [Pose::translation(0.7998, 0.0, 0.5)];
    /// let state = RobotState::new(&ball, &near, None).unwrap();
    /// assert!(Checker::new().robot_vs_world(&state, &scene, &objects, ObjectFilter::All).is_none());
    /// assert!(Checker::planning().robot_vs_world(&state, &scene, &objects, ObjectFilter::All).is_some());
    /// ```
    pub fn planning() -> Self {
        Self::with_clearance(PLANNING_CLEARANCE)
    }

    /// A checker that keeps links `clearance` metres from the fixed scene and the movable
    /// objects (0: the exact rule of [`new`](Self::new)).
    pub fn with_clearance(clearance: f64) -> Self {
        Self {
            clearance: clearance.max(0.0),
            ..Self::default()
        }
    }

    /// The clearance this checker keeps between links and objects (m).
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// Robot (and its held object) vs the fixed scene and the movable objects the filter admits.
    /// The held object itself is never an obstacle. `None` = free.
    ///
    /// Links and the held object use the strict rule (any touch collides); see the
    /// [module docs](crate::checker).
    pub fn robot_vs_world(
        &mut self,
        robot: &RobotState,
        scene: &StaticScene,
        objects: &ObjectLayout,
        filter: ObjectFilter,
    ) -> Option<Contact> {
        self.counters.queries += 1;
        if let Some(c) = self.a.load(robot) {
            return Some(c);
        }
        let g = robot.geometry;
        let Self {
            a,
            candidates,
            counters,
            clearance,
            ..
        } = self;
        // f32, as the primitives.
        let clearance = *clearance as f32;
        // Fixed scene: one BVH traversal with the whole robot's box, then flat AABB tests; a
        // link whose box meets no candidate is never placed. Links are tested against the
        // fixed primitives grown by the clearance (none for the exact rule).
        candidates.clear();
        scene.candidates(&grown_aabb(&a.aabb, clearance), candidates);
        if !candidates.is_empty() {
            for link in 0..g.link_count() {
                let bound = grown_aabb(&a.bounds[link], clearance);
                if !candidates
                    .iter()
                    .any(|&c| aabbs_overlap(&bound, &scene.prim(c).aabb))
                {
                    continue;
                }
                a.ensure(g, link);
                for wp in &a.prims[g.link_prims[link].clone()] {
                    let near = grown_aabb(&wp.aabb, clearance);
                    for &c in candidates.iter() {
                        let f = scene.prim(c);
                        if aabbs_overlap(&near, &f.aabb) {
                            counters.narrow_phase += 1;
                            let grown = f.prim.grown(clearance);
                            if intersects(&wp.pose, &wp.prim, &f.pose, &grown) {
                                return Some(Contact {
                                    a: a.link_body(wp.link),
                                    b: Body::Fixed(f.id),
                                });
                            }
                        }
                    }
                }
            }
            if let Some(h) = &a.held {
                for &c in candidates.iter() {
                    let f = scene.prim(c);
                    if aabbs_overlap(&h.aabb, &f.aabb) {
                        counters.narrow_phase += 1;
                        if intersects(&h.pose, &h.prim, &f.pose, &f.prim) {
                            return Some(Contact {
                                a: a.held_body(h),
                                b: Body::Fixed(f.id),
                            });
                        }
                    }
                }
            }
        }
        // Movable objects: few, so a flat list with AABB tests.
        let mut check =
            |id: MovableId, o: &ObjectSlot| object_contact(a, g, (id, o), clearance, counters);
        match filter {
            ObjectFilter::All => objects.present().find_map(|(id, o)| check(id, o)),
            ObjectFilter::Only(ids) => ids
                .iter()
                .find_map(|&id| objects.get_present(id).and_then(|o| check(id, o))),
            ObjectFilter::None => None,
        }
    }

    /// Every movable object the filter admits that the robot or its held object touches (by
    /// the rules of [`robot_vs_world`](Self::robot_vs_world)), into `out` (cleared first); the
    /// fixed scene is not checked. One query for a planner that asks which of many possible
    /// object poses a robot state meets. Returns `false` (and `out` empty) if a pose of the
    /// robot is not finite.
    pub fn objects_touched(
        &mut self,
        robot: &RobotState,
        objects: &ObjectLayout,
        filter: ObjectFilter,
        out: &mut Vec<MovableId>,
    ) -> bool {
        self.counters.queries += 1;
        out.clear();
        if self.a.load(robot).is_some() {
            return false;
        }
        let g = robot.geometry;
        let Self {
            a,
            counters,
            clearance,
            ..
        } = self;
        // f32, as the primitives.
        let clearance = *clearance as f32;
        let mut check = |id: MovableId, o: &ObjectSlot| {
            if object_contact(a, g, (id, o), clearance, counters).is_some() {
                out.push(id);
            }
        };
        match filter {
            ObjectFilter::All => objects.present().for_each(|(id, o)| check(id, o)),
            ObjectFilter::Only(ids) => ids.iter().for_each(|&id| {
                if let Some(o) = objects.get_present(id) {
                    check(id, o);
                }
            }),
            ObjectFilter::None => {}
        }
        true
    }

    /// Self-collision of a robot, skipping allowed link pairs; the held object against the
    /// robot's links other than its gripper links and the link it is attached to (strict rule).
    pub fn self_collision(&mut self, robot: &RobotState) -> Option<Contact> {
        self.counters.queries += 1;
        if let Some(c) = self.a.load(robot) {
            return Some(c);
        }
        let g = robot.geometry;
        let Self { a, counters, .. } = self;
        let n = g.link_count();
        for &(i, j) in &g.self_pairs {
            // Link boxes first (a link pair far apart is never placed), then the placed links'
            // tight boxes, then primitive pairs.
            if !aabbs_overlap(&a.bounds[i], &a.bounds[j]) {
                continue;
            }
            a.ensure(g, i);
            a.ensure(g, j);
            if !aabbs_overlap(&a.link_aabbs[i], &a.link_aabbs[j]) {
                continue;
            }
            for pa in &a.prims[g.link_prims[i].clone()] {
                for pb in &a.prims[g.link_prims[j].clone()] {
                    if aabbs_overlap(&pa.aabb, &pb.aabb) {
                        counters.narrow_phase += 1;
                        if intersects(&pa.pose, &pa.prim, &pb.pose, &pb.prim) {
                            return Some(Contact {
                                a: a.link_body(i),
                                b: a.link_body(j),
                            });
                        }
                    }
                }
            }
        }
        if let Some(h) = a.held {
            for link in 0..n {
                if link == h.link || g.is_gripper(link) || !aabbs_overlap(&a.bounds[link], &h.aabb)
                {
                    continue;
                }
                a.ensure(g, link);
                for wp in &a.prims[g.link_prims[link].clone()] {
                    if !aabbs_overlap(&wp.aabb, &h.aabb) {
                        continue;
                    }
                    counters.narrow_phase += 1;
                    if intersects(&h.pose, &h.prim, &wp.pose, &wp.prim) {
                        return Some(Contact {
                            a: a.held_body(&h),
                            b: a.link_body(wp.link),
                        });
                    }
                }
            }
        }
        None
    }

    /// Robot vs robot, including held objects both ways: links vs links, held vs the other
    /// robot's links and held vs held (strict rule: a held object is part of its robot). `Contact::a` is a body of `a`.
    pub fn robot_vs_robot(&mut self, a: &RobotState, b: &RobotState) -> Option<Contact> {
        self.counters.queries += 1;
        if let Some(c) = self.a.load(a) {
            return Some(c);
        }
        if let Some(c) = self.b.load(b) {
            return Some(c);
        }
        // Robots far apart (the common case) are told apart by their links' bounding
        // spheres before any primitive is placed: first the boxes around all of them, then
        // sphere by sphere (robots side by side, e.g. at a shared shelf, often get this far).
        if !aabbs_overlap(&self.a.aabb, &self.b.aabb)
            || !spheres_meet(&self.a.spheres, &self.b.spheres)
        {
            return None;
        }
        self.loaded_robots_contact(a.geometry, b.geometry)
    }

    /// [`robot_vs_robot`](Self::robot_vs_robot) with, when the robots are apart, a lower
    /// bound on the distance between them: `Ok(gap)`, the smallest gap between a link's (or
    /// held object's) bounding sphere of `a` and one of `b`, `0` where two of them meet.
    /// The verdict is `robot_vs_robot`'s; the gap lets a caller that knows how fast the
    /// robots' points move skip the instants at which the spheres provably stay apart, where
    /// `robot_vs_robot` would answer `None` without looking further.
    ///
    /// # Example
    /// ```
    /// use geom::{Checker, RobotGeometry, RobotState};
    /// use hcsp_core::{Pose, RobotId, Shape};
    /// let ball = |r: usize| {
    ///     let shape = Shape::Sphere { radius: 0.1 };
    ///     RobotGeometry::new(RobotId::new(r), vec![vec![(shape, Pose::identity())]], &[], &[])
    /// };
    /// let (a, b) = (ball(0).unwrap(), ball(1).unwrap());
    /// let at = |x: f64| [Pose::translation(x, 0.0, 0.0)];
    /// let (pa, pb) = (at(0.0), at(1.0));
    /// let mut checker = Checker::new();
    /// let gap = checker
    ///     .robot_vs_robot_gap(
    ///         &RobotState::new(&a, &pa, None).unwrap(),
    ///         &RobotState::new(&b, &pb, None).unwrap(),
    ///     )
    ///     .unwrap();
    /// // The balls' surfaces are 0.8 m apart; the bound is positive and no more than that.
    /// assert!(gap > 0.5 && gap <= 0.8, "{gap}");
    /// ```
    pub fn robot_vs_robot_gap(&mut self, a: &RobotState, b: &RobotState) -> Result<f64, Contact> {
        self.counters.queries += 1;
        if let Some(c) = self.a.load(a) {
            return Err(c);
        }
        if let Some(c) = self.b.load(b) {
            return Err(c);
        }
        // The same tests as `robot_vs_robot`, so that the verdicts agree to the bit (boxes
        // apart but spheres meeting, by rounding, gives a gap of 0: no sample skipped).
        let gap = sphere_gap(&self.a.spheres, &self.b.spheres);
        if !aabbs_overlap(&self.a.aabb, &self.b.aabb) {
            return Ok(gap.unwrap_or(0.0).max(0.0));
        }
        if let Some(gap) = gap {
            return Ok(gap.max(0.0));
        }
        match self.loaded_robots_contact(a.geometry, b.geometry) {
            Some(c) => Err(c),
            None => Ok(0.0),
        }
    }

    /// The primitive tests of [`robot_vs_robot`](Self::robot_vs_robot) on the states loaded
    /// in `self.a` and `self.b`.
    fn loaded_robots_contact(&mut self, ga: &RobotGeometry, gb: &RobotGeometry) -> Option<Contact> {
        let Self { a, b, counters, .. } = self;
        // Links vs links: a's links that meet b's box, their primitives that meet it, then
        // b's links whose boxes meet that primitive.
        for la in 0..ga.link_count() {
            if !aabbs_overlap(&a.bounds[la], &b.aabb) {
                continue;
            }
            a.ensure(ga, la);
            for ia in ga.link_prims[la].clone() {
                let pa = a.prims[ia];
                if !aabbs_overlap(&pa.aabb, &b.aabb) {
                    continue;
                }
                for lb in 0..gb.link_count() {
                    if !aabbs_overlap(&b.bounds[lb], &pa.aabb) {
                        continue;
                    }
                    b.ensure(gb, lb);
                    for pb in &b.prims[gb.link_prims[lb].clone()] {
                        if aabbs_overlap(&pa.aabb, &pb.aabb) {
                            counters.narrow_phase += 1;
                            if intersects(&pa.pose, &pa.prim, &pb.pose, &pb.prim) {
                                return Some(Contact {
                                    a: a.link_body(pa.link),
                                    b: b.link_body(pb.link),
                                });
                            }
                        }
                    }
                }
            }
        }
        if let Some(h) = a.held {
            for lb in 0..gb.link_count() {
                if !aabbs_overlap(&b.bounds[lb], &h.aabb) {
                    continue;
                }
                b.ensure(gb, lb);
                for pb in &b.prims[gb.link_prims[lb].clone()] {
                    if aabbs_overlap(&h.aabb, &pb.aabb) {
                        counters.narrow_phase += 1;
                        if intersects(&h.pose, &h.prim, &pb.pose, &pb.prim) {
                            return Some(Contact {
                                a: a.held_body(&h),
                                b: b.link_body(pb.link),
                            });
                        }
                    }
                }
            }
        }
        if let Some(h) = b.held {
            for la in 0..ga.link_count() {
                if !aabbs_overlap(&a.bounds[la], &h.aabb) {
                    continue;
                }
                a.ensure(ga, la);
                for pa in &a.prims[ga.link_prims[la].clone()] {
                    if aabbs_overlap(&pa.aabb, &h.aabb) {
                        counters.narrow_phase += 1;
                        if intersects(&pa.pose, &pa.prim, &h.pose, &h.prim) {
                            return Some(Contact {
                                a: a.link_body(pa.link),
                                b: b.held_body(&h),
                            });
                        }
                    }
                }
            }
        }
        if let (Some(ha), Some(hb)) = (&a.held, &b.held)
            && aabbs_overlap(&ha.aabb, &hb.aabb)
        {
            counters.narrow_phase += 1;
            if intersects(&ha.pose, &ha.prim, &hb.pose, &hb.prim) {
                return Some(Contact {
                    a: a.held_body(ha),
                    b: b.held_body(hb),
                });
            }
        }
        None
    }

    /// Counters: how many queries / narrow-phase tests this checker ran.
    pub fn counters(&self) -> CheckCounters {
        self.counters
    }

    /// Sets the counters back to zero (e.g. at the start of a planning step).
    pub fn reset_counters(&mut self) {
        self.counters = CheckCounters::default();
    }
}
