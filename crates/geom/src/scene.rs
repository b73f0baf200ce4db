//! The fixed objects (walls, tables, shelves): built once per problem, queried by every step.

use crate::convert::{LocalPrim, Prim, check_pose, to_parry};
use crate::error::GeomError;
use hcsp_core::{FixedId, Pose, Shape};
use parry3d::bounding_volume::Aabb;
use parry3d::math::Pose as PPose;
use parry3d::partitioning::{Bvh, BvhBuildStrategy};

/// One fixed primitive at its world pose, with its world AABB.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FixedPrim {
    pub(crate) id: FixedId,
    pub(crate) prim: Prim,
    pub(crate) pose: PPose,
    pub(crate) aabb: Aabb,
}

/// The fixed objects of a problem, with parry's [`Bvh`] over their AABBs as broad phase.
///
/// Fixed objects never move, so the tree is built once and only traversed afterwards.
///
/// # Example
/// ```
/// use geom::{Pose, Shape, StaticScene};
/// use hcsp_core::FixedId;
/// let table = (FixedId::new(0), Shape::cuboid(1.2, 0.8, 0.04), Pose::translation(2.0, 1.0, 0.72));
/// let scene = StaticScene::new(&[table]).unwrap();
/// assert_eq!(scene.len(), 1);
/// ```
#[derive(Debug)]
pub struct StaticScene {
    prims: Vec<FixedPrim>,
    bvh: Bvh,
}

impl StaticScene {
    /// Builds the scene from `(id, shape, world pose)` of every fixed object.
    ///
    /// Fails if a shape has a bad size or a pose is not finite (the error names the `fixed#i`).
    pub fn new(items: &[(FixedId, Shape, Pose)]) -> Result<Self, GeomError> {
        let mut prims = Vec::with_capacity(items.len());
        for (id, shape, pose) in items {
            let name = || format!("{id:?}");
            check_pose(pose, name)?;
            let lp = LocalPrim::new(shape, &Pose::identity(), name)?;
            let world = to_parry(pose) * lp.local;
            prims.push(FixedPrim {
                id: *id,
                prim: lp.prim,
                pose: world,
                aabb: lp.prim.aabb(&world),
            });
        }
        let aabbs: Vec<Aabb> = prims.iter().map(|p| p.aabb).collect();
        let bvh = Bvh::from_leaves(BvhBuildStrategy::Binned, &aabbs);
        Ok(Self { prims, bvh })
    }

    /// Number of fixed objects.
    pub fn len(&self) -> usize {
        self.prims.len()
    }

    /// Whether the scene has no fixed object.
    pub fn is_empty(&self) -> bool {
        self.prims.is_empty()
    }

    /// The ids of the fixed objects, in the order given to [`new`](Self::new).
    pub fn ids(&self) -> impl Iterator<Item = FixedId> + '_ {
        self.prims.iter().map(|p| p.id)
    }

    /// Appends to `out` the indices of the fixed primitives whose AABB overlaps `aabb` (the
    /// robot-level broad phase: one traversal, then flat AABB tests per link primitive).
    #[inline]
    pub(crate) fn candidates(&self, aabb: &Aabb, out: &mut Vec<u32>) {
        if !self.prims.is_empty() {
            out.extend(self.bvh.intersect_aabb(aabb));
        }
    }

    /// The fixed primitive at a candidate index.
    #[inline]
    pub(crate) fn prim(&self, index: u32) -> &FixedPrim {
        &self.prims[index as usize]
    }

    /// Calls `hit` for every fixed primitive whose AABB overlaps `aabb` until it returns `true`;
    /// returns the id of that primitive. No allocation: parry's traversal uses an inline stack.
    #[inline]
    pub(crate) fn find(
        &self,
        aabb: &Aabb,
        mut hit: impl FnMut(&FixedPrim) -> bool,
    ) -> Option<FixedId> {
        if self.prims.is_empty() {
            return None;
        }
        for leaf in self.bvh.intersect_aabb(aabb) {
            let p = &self.prims[leaf as usize];
            if hit(p) {
                return Some(p.id);
            }
        }
        None
    }
}
