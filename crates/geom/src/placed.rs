//! A robot state made ready for the queries of [`Checker`](crate::Checker): link bounds first,
//! primitives only for the links a query cannot cull.
//!
//! Placing a primitive (composing its pose with its link's and computing its world AABB) was
//! the largest single cost of planning (a quarter of a Fig. 1 run): every query placed all of
//! the robot's primitives, although most links of a robot lie far from any obstacle, from the
//! other robot and from the links they could hit. So a state is loaded in two stages:
//! - [`Placed::load`] computes, per link, the world sphere that contains its primitives (one
//!   point transform) and the box around it, and places the held object;
//! - [`Placed::ensure`] places a link's primitives when a query finds that the link's box
//!   meets something.
//!
//! The queries visit primitives in the same order as when everything was placed up front and
//! only skip links whose box meets nothing, so every verdict and every reported contact is what
//! it was (the box contains every primitive's world AABB).

use crate::body::{Body, Contact};
use crate::convert::{LocalPrim, Prim, aabb_is_finite, empty_aabb, merge, to_parry};
use crate::robot::{Attachment, RobotGeometry, RobotState};
use hcsp_core::{MovableId, Pose, RobotId};
use parry3d::bounding_volume::Aabb;
use parry3d::math::{Pose as PPose, Vector};

/// Slack added to a link's box around its f64 sphere (metres): the primitives' AABBs are
/// computed in f32 from an f32 pose, a few ulp (≈ 1 µm at 10 m) away from the f64 sphere. A
/// looser box only culls less; it never changes a verdict.
const BOX_SLACK: f64 = 1e-4;

/// One primitive of a robot placed in the world.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WorldPrim {
    pub(crate) prim: Prim,
    pub(crate) pose: PPose,
    pub(crate) aabb: Aabb,
    pub(crate) link: usize,
}

/// The held object placed in the world.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WorldHeld {
    pub(crate) object: MovableId,
    pub(crate) link: usize,
    pub(crate) prim: Prim,
    pub(crate) pose: PPose,
    pub(crate) aabb: Aabb,
}

/// A robot state converted for the queries, reused across them (no allocation once grown).
#[derive(Debug)]
pub(crate) struct Placed {
    pub(crate) robot: RobotId,
    /// Per link with primitives, then the held object: world bounding spheres (centre,
    /// radius), for the robot-vs-robot pre-test.
    pub(crate) spheres: Vec<([f64; 3], f64)>,
    /// Per link: the box around its world sphere (empty for a link without primitives).
    pub(crate) bounds: Vec<Aabb>,
    /// Per link: whether its primitives in `prims` and its `link_aabbs` entry are current.
    placed: Vec<bool>,
    /// All primitives, indexed as the geometry's; only those of placed links are current.
    pub(crate) prims: Vec<WorldPrim>,
    /// Per link: the union of its placed primitives' AABBs (current once placed).
    pub(crate) link_aabbs: Vec<Aabb>,
    pub(crate) held: Option<WorldHeld>,
    /// Bounds every link box and the held object.
    pub(crate) aabb: Aabb,
    /// The loaded state's link poses.
    link_poses: Vec<Pose>,
    /// The loaded state's geometry (its address) and held object, when it loaded cleanly: a
    /// query on the same state again (world, then self-collision) reuses the links already
    /// placed.
    last: Option<(usize, Option<Attachment>)>,
}

impl Default for Placed {
    fn default() -> Self {
        Self {
            robot: RobotId::new(0),
            spheres: Vec::new(),
            bounds: Vec::new(),
            placed: Vec::new(),
            prims: Vec::new(),
            link_aabbs: Vec::new(),
            held: None,
            aabb: empty_aabb(),
            link_poses: Vec::new(),
            last: None,
        }
    }
}

impl Placed {
    /// Loads a state's link bounds and held object (its primitives are placed on demand, by
    /// [`ensure`](Self::ensure)). Returns a contact of the robot with itself if a pose is not
    /// finite (NaN from upstream must never read "free").
    pub(crate) fn load(&mut self, state: &RobotState) -> Option<Contact> {
        let g: &RobotGeometry = state.geometry;
        let address = std::ptr::from_ref(g) as usize;
        if let Some((a, held)) = &self.last
            && *a == address
            && held.as_ref() == state.held
            && self.link_poses.as_slice() == state.link_poses
        {
            return None;
        }
        let contact = self.bound(state);
        self.last = match contact {
            Some(_) => None,
            None => Some((address, state.held.copied())),
        };
        contact
    }

    fn bound(&mut self, state: &RobotState) -> Option<Contact> {
        let g: &RobotGeometry = state.geometry;
        let robot = g.robot();
        let n = g.link_count();
        assert_eq!(
            state.link_poses.len(),
            n,
            "{robot:?}: one link pose per link of the geometry"
        );
        self.robot = robot;
        self.link_poses.clear();
        self.link_poses.extend_from_slice(state.link_poses);
        if self.prims.len() != g.prims.len() {
            // Placeholders, overwritten before use (`placed` says which are current).
            let blank = |p: &LocalPrim| WorldPrim {
                prim: p.prim,
                pose: p.local,
                aabb: empty_aabb(),
                link: 0,
            };
            self.prims = g.prims.iter().map(blank).collect();
        }
        self.placed.clear();
        self.placed.resize(n, false);
        // Written by `ensure` before any query reads them.
        self.link_aabbs.resize(n, empty_aabb());
        self.bounds.clear();
        self.spheres.clear();
        self.aabb = empty_aabb();
        for (link, (sphere, pose)) in g.link_spheres.iter().zip(state.link_poses).enumerate() {
            let Some((centre, radius)) = sphere else {
                self.bounds.push(empty_aabb());
                continue;
            };
            let c = pose * nalgebra::Point3::from(*centre);
            let r = radius + BOX_SLACK;
            let lo = Vector::new((c.x - r) as f32, (c.y - r) as f32, (c.z - r) as f32);
            let hi = Vector::new((c.x + r) as f32, (c.y + r) as f32, (c.z + r) as f32);
            let aabb = Aabb::new(lo, hi);
            if !aabb_is_finite(&aabb) {
                let body = Body::Link { robot, link };
                return Some(Contact { a: body, b: body });
            }
            merge(&mut self.aabb, &aabb);
            self.bounds.push(aabb);
            self.spheres.push(([c.x, c.y, c.z], *radius));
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
            // The link exists: `place_held` put a missing one at NaN, refused above.
            if let Some(link) = state.link_poses.get(att.link) {
                let c = (link * att.link_from_object).translation.vector;
                let radius = att.shape.bounding_radius() * (1.0 + 1e-6) + 1e-6;
                self.spheres.push(([c.x, c.y, c.z], radius));
            }
        }
        None
    }

    /// Places the primitives of `link` (once per loaded state).
    #[inline]
    pub(crate) fn ensure(&mut self, g: &RobotGeometry, link: usize) {
        if self.placed[link] {
            return;
        }
        self.placed[link] = true;
        let range = g.link_prims[link].clone();
        let lp = to_parry(&self.link_poses[link]);
        let mut link_aabb = empty_aabb();
        for (p, out) in g.prims[range.clone()].iter().zip(&mut self.prims[range]) {
            let pose = lp * p.local;
            let aabb = p.prim.aabb(&pose);
            merge(&mut link_aabb, &aabb);
            *out = WorldPrim {
                prim: p.prim,
                pose,
                aabb,
                link,
            };
        }
        self.link_aabbs[link] = link_aabb;
    }

    pub(crate) fn link_body(&self, link: usize) -> Body {
        Body::Link {
            robot: self.robot,
            link,
        }
    }

    pub(crate) fn held_body(&self, h: &WorldHeld) -> Body {
        Body::Held {
            robot: self.robot,
            object: h.object,
        }
    }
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
                Vector::splat(f32::NAN),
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
