//! The collision queries of the planner: robot vs world, self-collision, robot vs robot.
//!
//! Collision rule (see also [`RESTING_TOLERANCE`]):
//! - a robot link collides with anything it touches or overlaps (parry's `intersection_test`);
//! - an object (fixed, movable or held) collides with another object only if they interpenetrate
//!   by more than `RESTING_TOLERANCE` (objects rest on surfaces and on each other).
//!
//! A held object is an object, so it may rest on a table while being grasped or placed, but it
//! collides with any robot link it touches except its holder's gripper links.

use crate::body::{Body, Contact};
use crate::convert::{
    LocalPrim, Prim, aabb_is_finite, aabbs_overlap, empty_aabb, intersects, merge, penetrates,
    to_parry,
};
use crate::objects::{ObjectLayout, ObjectSlot, RESTING_TOLERANCE};
use crate::robot::{Attachment, RobotGeometry, RobotState};
use crate::scene::StaticScene;
use hcsp_core::{MovableId, Pose, RobotId};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Pose as PPose;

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

/// One primitive of a robot placed in the world.
#[derive(Clone, Copy, Debug)]
struct WorldPrim {
    prim: Prim,
    pose: PPose,
    aabb: Aabb,
    link: usize,
}

/// The held object placed in the world.
#[derive(Clone, Copy, Debug)]
struct WorldHeld {
    object: MovableId,
    link: usize,
    prim: Prim,
    pose: PPose,
    aabb: Aabb,
}

/// A robot state converted to parry poses and world AABBs, reused across queries.
#[derive(Debug)]
struct Placed {
    robot: RobotId,
    prims: Vec<WorldPrim>,
    link_aabbs: Vec<Aabb>,
    held: Option<WorldHeld>,
    /// Bounds all primitives and the held object.
    aabb: Aabb,
    /// What was loaded last (geometry address, link poses, held object), when it loaded
    /// cleanly: a query on the same state again (world, then self-collision) reuses it.
    last: Option<(usize, Vec<Pose>, Option<Attachment>)>,
}

impl Default for Placed {
    fn default() -> Self {
        Self {
            robot: RobotId::new(0),
            prims: Vec::new(),
            link_aabbs: Vec::new(),
            held: None,
            aabb: empty_aabb(),
            last: None,
        }
    }
}

impl Placed {
    /// Converts the state's link poses once and places every primitive. Returns a contact of
    /// the robot with itself if a pose is not finite (NaN from upstream must never read "free").
    fn load(&mut self, state: &RobotState) -> Option<Contact> {
        let g: &RobotGeometry = state.geometry;
        let address = std::ptr::from_ref(g) as usize;
        if let Some((a, poses, held)) = &self.last
            && *a == address
            && held.as_ref() == state.held
            && poses.as_slice() == state.link_poses
        {
            return None;
        }
        let contact = self.place(state);
        match (&mut self.last, contact) {
            (_, Some(_)) => self.last = None,
            (Some((a, poses, held)), None) => {
                *a = address;
                poses.clear();
                poses.extend_from_slice(state.link_poses);
                *held = state.held.copied();
            }
            (last @ None, None) => {
                *last = Some((address, state.link_poses.to_vec(), state.held.copied()));
            }
        }
        contact
    }

    fn place(&mut self, state: &RobotState) -> Option<Contact> {
        let g: &RobotGeometry = state.geometry;
        let robot = g.robot();
        assert_eq!(
            state.link_poses.len(),
            g.link_count(),
            "{robot:?}: one link pose per link of the geometry"
        );
        self.robot = robot;
        self.prims.clear();
        self.link_aabbs.clear();
        self.aabb = empty_aabb();
        for (link, (range, pose)) in g.link_prims.iter().zip(state.link_poses).enumerate() {
            let lp = to_parry(pose);
            let mut link_aabb = empty_aabb();
            for p in &g.prims[range.clone()] {
                let pose = lp * p.local;
                let aabb = p.prim.aabb(&pose);
                merge(&mut link_aabb, &aabb);
                self.prims.push(WorldPrim {
                    prim: p.prim,
                    pose,
                    aabb,
                    link,
                });
            }
            if !range.is_empty() && !aabb_is_finite(&link_aabb) {
                let body = Body::Link { robot, link };
                return Some(Contact { a: body, b: body });
            }
            merge(&mut self.aabb, &link_aabb);
            self.link_aabbs.push(link_aabb);
        }
        self.held = None;
        if let Some(att) = state.held {
            let held = place_held(att, state);
            if !aabb_is_finite(&held.aabb) {
                let body = Body::Held {
                    robot,
                    object: att.object,
                };
                return Some(Contact { a: body, b: body });
            }
            merge(&mut self.aabb, &held.aabb);
            self.held = Some(held);
        }
        None
    }

    fn link_body(&self, link: usize) -> Body {
        Body::Link {
            robot: self.robot,
            link,
        }
    }

    fn held_body(&self, h: &WorldHeld) -> Body {
        Body::Held {
            robot: self.robot,
            object: h.object,
        }
    }
}

/// The world bounding spheres (centre, radius) of the robot's links that have primitives and of
/// its held object, into `out`; `false` if a pose is not finite (the full query then reports
/// it). Every primitive lies inside its link's sphere.
pub(crate) fn world_spheres(state: &RobotState, out: &mut Vec<([f64; 3], f64)>) -> bool {
    out.clear();
    for (sphere, pose) in state.geometry.link_spheres.iter().zip(state.link_poses) {
        if let Some((centre, radius)) = sphere {
            let c = pose * nalgebra::Point3::from(*centre);
            out.push(([c.x, c.y, c.z], *radius));
        }
    }
    if let Some(att) = state.held {
        let Some(link) = state.link_poses.get(att.link) else {
            return false;
        };
        let c = (link * att.link_from_object).translation.vector;
        out.push((
            [c.x, c.y, c.z],
            att.shape.bounding_radius() * (1.0 + 1e-6) + 1e-6,
        ));
    }
    out.iter()
        .all(|(c, r)| c.iter().all(|x| x.is_finite()) && r.is_finite())
}

/// The world box (`[min, max]`) around spheres.
fn bounds_of(spheres: &[([f64; 3], f64)]) -> [[f64; 3]; 2] {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for (c, r) in spheres {
        for i in 0..3 {
            lo[i] = lo[i].min(c[i] - r);
            hi[i] = hi[i].max(c[i] + r);
        }
    }
    [lo, hi]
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

/// A world box (`[min, max]`, f64) containing every primitive of the robot and its held
/// object, from the links' bounding spheres; `None` if a pose is not finite.
#[cfg(test)]
pub(crate) fn sphere_bounds(state: &RobotState) -> Option<[[f64; 3]; 2]> {
    let mut spheres = Vec::new();
    (world_spheres(state, &mut spheres) && !spheres.is_empty()).then(|| bounds_of(&spheres))
}

fn bounds_overlap(a: &[[f64; 3]; 2], b: &[[f64; 3]; 2]) -> bool {
    (0..3).all(|i| a[0][i] <= b[1][i] && b[0][i] <= a[1][i])
}

fn place_held(att: &Attachment, state: &RobotState) -> WorldHeld {
    let link_pose =
        state
            .link_poses
            .get(att.link)
            .map(to_parry)
            .unwrap_or(PPose::from_translation(
                // An attachment to a link that does not exist cannot be placed: put it at NaN so the
                // finiteness check reports it (RobotState::new rejects this case up front).
                parry3d::math::Vector::splat(f32::NAN),
            ));
    let lp = LocalPrim::build(&att.shape, link_pose * to_parry(&att.link_from_object));
    let aabb = lp.prim.aabb(&lp.local);
    WorldHeld {
        object: att.object,
        link: att.link,
        prim: lp.prim,
        pose: lp.local,
        aabb,
    }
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
    spheres_a: Vec<([f64; 3], f64)>,
    spheres_b: Vec<([f64; 3], f64)>,
    candidates: Vec<u32>,
    counters: CheckCounters,
}

impl Checker {
    /// A checker with empty scratch (it grows on first use).
    pub fn new() -> Self {
        Self::default()
    }

    /// Robot (and its held object) vs the fixed scene and the movable objects the filter admits.
    /// The held object itself is never an obstacle. `None` = free.
    ///
    /// Links use the strict rule (any touch collides), the held object the object rule (it may
    /// rest on a surface); see the [module docs](crate::checker).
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
        let Self {
            a,
            candidates,
            counters,
            ..
        } = self;
        // Fixed scene: one BVH traversal with the whole robot's AABB, then flat AABB tests.
        candidates.clear();
        scene.candidates(&a.aabb, candidates);
        if !candidates.is_empty() {
            for wp in &a.prims {
                for &c in candidates.iter() {
                    let f = scene.prim(c);
                    if aabbs_overlap(&wp.aabb, &f.aabb) {
                        counters.narrow_phase += 1;
                        if intersects(&wp.pose, &wp.prim, &f.pose, &f.prim) {
                            return Some(Contact {
                                a: a.link_body(wp.link),
                                b: Body::Fixed(f.id),
                            });
                        }
                    }
                }
            }
            if let Some(h) = &a.held {
                for &c in candidates.iter() {
                    let f = scene.prim(c);
                    if aabbs_overlap(&h.aabb, &f.aabb) {
                        counters.narrow_phase += 1;
                        if penetrates(&h.pose, &h.prim, &f.pose, &f.prim, RESTING_TOLERANCE as f32)
                        {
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
        let held_id = a.held.as_ref().map(|h| h.object);
        let mut check = |id: MovableId, o: &ObjectSlot| -> Option<Contact> {
            if Some(id) == held_id || !aabbs_overlap(&a.aabb, &o.aabb) {
                return None;
            }
            for wp in &a.prims {
                if aabbs_overlap(&wp.aabb, &o.aabb) {
                    counters.narrow_phase += 1;
                    if intersects(&wp.pose, &wp.prim, &o.world, &o.prim.prim) {
                        return Some(Contact {
                            a: a.link_body(wp.link),
                            b: Body::Movable(id),
                        });
                    }
                }
            }
            if let Some(h) = &a.held
                && aabbs_overlap(&h.aabb, &o.aabb)
            {
                counters.narrow_phase += 1;
                if penetrates(
                    &h.pose,
                    &h.prim,
                    &o.world,
                    &o.prim.prim,
                    RESTING_TOLERANCE as f32,
                ) {
                    return Some(Contact {
                        a: a.held_body(h),
                        b: Body::Movable(id),
                    });
                }
            }
            None
        };
        match filter {
            ObjectFilter::All => objects.present().find_map(|(id, o)| check(id, o)),
            ObjectFilter::Only(ids) => ids
                .iter()
                .find_map(|&id| objects.get_present(id).and_then(|o| check(id, o))),
            ObjectFilter::None => None,
        }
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
        for i in 0..n {
            for j in i + 1..n {
                if g.is_allowed(i, j) || !aabbs_overlap(&a.link_aabbs[i], &a.link_aabbs[j]) {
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
        }
        if let Some(h) = &a.held {
            for wp in &a.prims {
                if wp.link == h.link || g.is_gripper(wp.link) || !aabbs_overlap(&wp.aabb, &h.aabb) {
                    continue;
                }
                counters.narrow_phase += 1;
                if intersects(&h.pose, &h.prim, &wp.pose, &wp.prim) {
                    return Some(Contact {
                        a: a.held_body(h),
                        b: a.link_body(wp.link),
                    });
                }
            }
        }
        None
    }

    /// Robot vs robot, including held objects both ways: links vs links, held vs the other
    /// robot's links (strict rule), held vs held (object rule). `Contact::a` is a body of `a`.
    pub fn robot_vs_robot(&mut self, a: &RobotState, b: &RobotState) -> Option<Contact> {
        self.counters.queries += 1;
        // Robots far apart (the common case) are told apart by their links' bounding
        // spheres before any primitive is placed: first the boxes around all of them, then
        // pair by pair (robots side by side, e.g. at a shared shelf, often get this far).
        let (sa, sb) = (&mut self.spheres_a, &mut self.spheres_b);
        if world_spheres(a, sa)
            && world_spheres(b, sb)
            && (!bounds_overlap(&bounds_of(sa), &bounds_of(sb)) || !spheres_meet(sa, sb))
        {
            return None;
        }
        if let Some(c) = self.a.load(a) {
            return Some(c);
        }
        if let Some(c) = self.b.load(b) {
            return Some(c);
        }
        let Self { a, b, counters, .. } = self;
        if !aabbs_overlap(&a.aabb, &b.aabb) {
            return None;
        }
        // Links vs links, culled per link pair first.
        for pa in &a.prims {
            if !aabbs_overlap(&pa.aabb, &b.aabb) {
                continue;
            }
            for pb in &b.prims {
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
        if let Some(h) = &a.held {
            for pb in &b.prims {
                if aabbs_overlap(&h.aabb, &pb.aabb) {
                    counters.narrow_phase += 1;
                    if intersects(&h.pose, &h.prim, &pb.pose, &pb.prim) {
                        return Some(Contact {
                            a: a.held_body(h),
                            b: b.link_body(pb.link),
                        });
                    }
                }
            }
        }
        if let Some(h) = &b.held {
            for pa in &a.prims {
                if aabbs_overlap(&pa.aabb, &h.aabb) {
                    counters.narrow_phase += 1;
                    if intersects(&pa.pose, &pa.prim, &h.pose, &h.prim) {
                        return Some(Contact {
                            a: a.link_body(pa.link),
                            b: b.held_body(h),
                        });
                    }
                }
            }
        }
        if let (Some(ha), Some(hb)) = (&a.held, &b.held)
            && aabbs_overlap(&ha.aabb, &hb.aabb)
        {
            counters.narrow_phase += 1;
            if penetrates(
                &ha.pose,
                &ha.prim,
                &hb.pose,
                &hb.prim,
                RESTING_TOLERANCE as f32,
            ) {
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
