//! The movable objects and where they are now.

use crate::convert::{LocalPrim, aabbs_overlap, empty_aabb, intersects, penetrates, to_parry};
use crate::error::GeomError;
use crate::scene::StaticScene;
use hcsp_core::{FixedId, MovableId, Pose, Shape};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Pose as PPose;

/// How deep (m) two objects may interpenetrate and still count as resting on each other.
///
/// Applies to every pair of *objects* (fixed, movable, held): an object placed on a table, a held
/// object being put down or lifted, a box stacked on a box. Anything that involves a robot link
/// uses the strict rule instead: any touch is a collision. It is the Contain constraint's own
/// tolerance ([`hcsp_core::SURFACE_TOLERANCE`], 2 mm), so that every pose Contain accepts also
/// rests without collision; it is far above f32 round-off at our scales (~1 µm).
pub const RESTING_TOLERANCE: f64 = hcsp_core::SURFACE_TOLERANCE;

/// How two bodies may meet: the two halves of the collision rule (see the [crate docs](crate)).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Meeting {
    /// Any touch collides: robot links, and held objects (rigid parts of their robot).
    Touch,
    /// Interpenetration up to [`RESTING_TOLERANCE`] is resting contact: objects at rest.
    Rest,
}

impl Meeting {
    /// Whether two placed primitives collide under this rule.
    fn collide(
        self,
        p1: &PPose,
        a: &crate::convert::Prim,
        p2: &PPose,
        b: &crate::convert::Prim,
    ) -> bool {
        match self {
            Meeting::Touch => intersects(p1, a, p2, b),
            Meeting::Rest => penetrates(p1, a, p2, b, RESTING_TOLERANCE as f32),
        }
    }
}

/// One movable object: its shape, its current pose and whether it takes part in queries.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ObjectSlot {
    pub(crate) shape: Shape,
    pub(crate) prim: LocalPrim,
    pub(crate) pose: Pose,
    /// World pose of the parry primitive (`pose` with the shape's fix-up folded in).
    pub(crate) world: PPose,
    pub(crate) aabb: Aabb,
    pub(crate) present: bool,
}

/// The movable objects and where they are now.
///
/// An object is *present* once it has a pose ([`set_pose`](Self::set_pose)) and until it is
/// [`remove`](Self::remove)d (e.g. while a robot holds it). Absent objects are never obstacles.
///
/// Ids index a dense table, so ids must come from the problem the layout was built for.
///
/// # Example
/// ```
/// use geom::{ObjectLayout, Pose, Shape};
/// use hcsp_core::MovableId;
/// let (a, b) = (MovableId::new(0), MovableId::new(1));
/// let cube = Shape::cuboid(0.1, 0.1, 0.1);
/// let mut layout = ObjectLayout::new(&[(a, cube), (b, cube)]).unwrap();
/// layout.set_pose(a, &Pose::translation(0.0, 0.0, 0.05));
/// layout.set_pose(b, &Pose::translation(0.05, 0.0, 0.05)); // overlaps a by 5 cm
/// assert!(layout.objects_collide(a, b));
/// layout.set_pose(b, &Pose::translation(0.0, 0.0, 0.15)); // stacked on a: resting contact
/// assert!(!layout.objects_collide(a, b));
/// ```
#[derive(Clone, Debug)]
pub struct ObjectLayout {
    slots: Vec<Option<ObjectSlot>>,
}

impl ObjectLayout {
    /// A layout of the given objects, all absent until placed with [`set_pose`](Self::set_pose).
    ///
    /// Fails on a bad shape size or an id listed twice.
    pub fn new(objects: &[(MovableId, Shape)]) -> Result<Self, GeomError> {
        let len = objects
            .iter()
            .map(|(id, _)| id.index() + 1)
            .max()
            .unwrap_or(0);
        let mut slots = vec![None; len];
        for (id, shape) in objects {
            let prim = LocalPrim::new(shape, &Pose::identity(), || format!("{id:?}"))?;
            let slot = &mut slots[id.index()];
            if slot.is_some() {
                return Err(GeomError::DuplicateId {
                    item: format!("{id:?}"),
                });
            }
            *slot = Some(ObjectSlot {
                shape: *shape,
                prim,
                pose: Pose::identity(),
                world: prim.local,
                aabb: empty_aabb(),
                present: false,
            });
        }
        Ok(Self { slots })
    }

    fn slot(&self, id: MovableId) -> &ObjectSlot {
        match self.slots.get(id.index()) {
            Some(Some(s)) => s,
            _ => panic!("{id:?} is not in this ObjectLayout"),
        }
    }

    fn slot_mut(&mut self, id: MovableId) -> &mut ObjectSlot {
        match self.slots.get_mut(id.index()) {
            Some(Some(s)) => s,
            _ => panic!("{id:?} is not in this ObjectLayout"),
        }
    }

    /// Places an object at `pose` (world from object) and makes it present.
    ///
    /// A non-finite pose makes the object absent (it could not be tested meaningfully); callers
    /// produce poses from sampling and IK, which never yield NaN for valid input.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn set_pose(&mut self, id: MovableId, pose: &Pose) {
        let s = self.slot_mut(id);
        s.pose = *pose;
        s.world = to_parry(pose) * s.prim.local;
        s.aabb = s.prim.prim.aabb(&s.world);
        s.present = crate::convert::aabb_is_finite(&s.aabb);
    }

    /// Takes an object out of the world (held by a robot, or not to be considered); its last
    /// pose is kept.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn remove(&mut self, id: MovableId) {
        self.slot_mut(id).present = false;
    }

    /// Whether the object currently takes part in queries.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn is_present(&self, id: MovableId) -> bool {
        self.slot(id).present
    }

    /// The object's current (or last) pose.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn pose(&self, id: MovableId) -> Pose {
        self.slot(id).pose
    }

    /// The object's shape.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn shape(&self, id: MovableId) -> Shape {
        self.slot(id).shape
    }

    /// The ids of all objects of the layout, present or not, in increasing order.
    pub fn ids(&self) -> impl Iterator<Item = MovableId> + '_ {
        self.slots
            .iter()
            .enumerate()
            .filter(|(_, s)| s.is_some())
            .map(|(i, _)| MovableId::new(i))
    }

    /// Are these two objects, at their current poses, interpenetrating by more than
    /// [`RESTING_TOLERANCE`]? Absent objects collide with nothing; an object does not collide
    /// with itself.
    ///
    /// # Panics
    /// If an id was not given to [`new`](Self::new).
    pub fn objects_collide(&self, a: MovableId, b: MovableId) -> bool {
        let (sa, sb) = (self.slot(a), self.slot(b));
        a != b
            && sa.present
            && sb.present
            && aabbs_overlap(&sa.aabb, &sb.aabb)
            && penetrates(
                &sa.world,
                &sa.prim.prim,
                &sb.world,
                &sb.prim.prim,
                RESTING_TOLERANCE as f32,
            )
    }

    /// [`objects_collide`](Self::objects_collide) under a given rule: with [`Meeting::Touch`]
    /// any touch of the two collides (for a validator that treats a held object, placed in a
    /// layout of its own, as part of its robot).
    ///
    /// # Panics
    /// If an id was not given to [`new`](Self::new).
    pub fn objects_meet(&self, a: MovableId, b: MovableId, rule: Meeting) -> bool {
        let (sa, sb) = (self.slot(a), self.slot(b));
        a != b
            && sa.present
            && sb.present
            && aabbs_overlap(&sa.aabb, &sb.aabb)
            && rule.collide(&sa.world, &sa.prim.prim, &sb.world, &sb.prim.prim)
    }

    /// The first present object other than `id` that `id` collides with (object rule), if any.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn object_vs_objects(&self, id: MovableId) -> Option<MovableId> {
        self.ids().find(|&other| self.objects_collide(id, other))
    }

    /// The first pair of present objects that collide (object rule), lowest
    /// id first: the `a` that [`object_vs_objects`](Self::object_vs_objects)
    /// would find first over the ids in increasing order, and its `b`. One
    /// bounding-volume tree over the objects, so O(n log n) for objects that
    /// do not pile up, where asking each object in turn is O(n²) (100,000
    /// objects took over a minute to load).
    pub fn first_collision(&self) -> Option<(MovableId, MovableId)> {
        use parry3d::partitioning::{Bvh, BvhBuildStrategy};
        let present: Vec<(MovableId, &ObjectSlot)> = self.present().collect();
        let aabbs: Vec<Aabb> = present.iter().map(|(_, s)| s.aabb).collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        let mut best: Option<(MovableId, MovableId)> = None;
        for &(a, sa) in &present {
            if best.is_some_and(|(first, _)| first < a) {
                break;
            }
            for leaf in bvh.intersect_aabb(&sa.aabb) {
                let b = present[leaf as usize].0;
                if b > a && best.is_none_or(|(_, nb)| b < nb) && self.objects_collide(a, b) {
                    best = Some((a, b));
                }
            }
        }
        best
    }

    /// The first fixed object that the (present) object `id` interpenetrates by more than
    /// [`RESTING_TOLERANCE`], if any. An object resting on a table — touching it, or sunk into it
    /// by less than the tolerance — does not collide with it, so there is no need to name the
    /// support to ignore. Absent objects collide with nothing.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn object_vs_scene(&self, id: MovableId, scene: &StaticScene) -> Option<FixedId> {
        let s = self.slot(id);
        if !s.present {
            return None;
        }
        scene.find(&s.aabb, |f| {
            penetrates(
                &s.world,
                &s.prim.prim,
                &f.pose,
                &f.prim,
                RESTING_TOLERANCE as f32,
            )
        })
    }

    /// [`object_vs_scene`](Self::object_vs_scene) with a rule per fixed object: the first fixed
    /// object that `id` collides with by `rule(fixed)`. [`Meeting::Touch`] everywhere treats
    /// the object as rigid part of a robot; a validator may let it rest on one support.
    ///
    /// # Panics
    /// If `id` was not given to [`new`](Self::new).
    pub fn object_vs_scene_by(
        &self,
        id: MovableId,
        scene: &StaticScene,
        rule: impl Fn(FixedId) -> Meeting,
    ) -> Option<FixedId> {
        let s = self.slot(id);
        if !s.present {
            return None;
        }
        scene.find(&s.aabb, |f| {
            rule(f.id).collide(&s.world, &s.prim.prim, &f.pose, &f.prim)
        })
    }

    /// Iterates over present objects (for the checker).
    pub(crate) fn present(&self) -> impl Iterator<Item = (MovableId, &ObjectSlot)> + '_ {
        self.slots.iter().enumerate().filter_map(|(i, s)| {
            s.as_ref()
                .filter(|s| s.present)
                .map(|s| (MovableId::new(i), s))
        })
    }

    /// A present object by id, or `None` if absent or unknown (for the checker's filters).
    pub(crate) fn get_present(&self, id: MovableId) -> Option<&ObjectSlot> {
        self.slots
            .get(id.index())
            .and_then(|s| s.as_ref())
            .filter(|s| s.present)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `first_collision` finds what asking each object in turn finds, on
    /// layouts of cubes on a grid with a few overlapping (a small LCG, no rand).
    #[test]
    fn first_collision_is_the_first_of_the_per_object_loop() {
        let mut state = 12345u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as f64 / (1u64 << 31) as f64
        };
        let mut colliding = 0;
        for _ in 0..50 {
            let n = 60;
            let cube = Shape::cuboid(0.1, 0.1, 0.1);
            let ids: Vec<(MovableId, Shape)> = (0..n).map(|i| (MovableId::new(i), cube)).collect();
            let mut layout = ObjectLayout::new(&ids).expect("cubes");
            for i in 0..n {
                let (x, y) = ((i % 8) as f64 * 0.3, (i / 8) as f64 * 0.3);
                // Now and then an object is moved onto another one.
                let jitter = if next() < 0.05 {
                    0.3 * (next() * 3.0).floor()
                } else {
                    0.0
                };
                layout.set_pose(MovableId::new(i), &Pose::translation(x + jitter, y, 0.05));
                if next() < 0.1 {
                    layout.remove(MovableId::new(i));
                }
            }
            let expected = layout
                .ids()
                .find_map(|m| layout.object_vs_objects(m).map(|o| (m, o)));
            assert_eq!(layout.first_collision(), expected);
            colliding += usize::from(expected.is_some());
        }
        assert!(
            (10..50).contains(&colliding),
            "{colliding} of 50 layouts collide"
        );
    }
}
