//! A robot's collision geometry (primitives per link), what it holds, and one robot state.

use crate::convert::{LocalPrim, check_pose, empty_aabb, merge};
use crate::error::GeomError;
use hcsp_core::{MovableId, Pose, RobotId, Shape};
use std::ops::Range;

/// The collision geometry of one robot: per link, primitives in the link frame.
///
/// Built once per robot model (kin builds it from the URDF's collision elements).
///
/// # Example
/// ```
/// use geom::{Pose, RobotGeometry, Shape};
/// use hcsp_core::RobotId;
/// let base = vec![(Shape::cuboid(0.6, 0.5, 0.3), Pose::translation(0.0, 0.0, 0.15))];
/// let arm = vec![(Shape::Capsule { radius: 0.06, half_height: 0.2 }, Pose::identity())];
/// let robot = RobotGeometry::new(RobotId::new(0), vec![base, arm], &[(0, 1)], &[1]).unwrap();
/// assert_eq!(robot.link_count(), 2);
/// ```
#[derive(Clone, Debug)]
pub struct RobotGeometry {
    robot: RobotId,
    /// All primitives, link after link.
    pub(crate) prims: Vec<LocalPrim>,
    /// For each link, its primitives' range in `prims`.
    pub(crate) link_prims: Vec<Range<usize>>,
    /// `allowed[i * n + j]`: the link pair is never checked for self-collision.
    allowed: Vec<bool>,
    /// The link pairs `(i, j)`, `i < j` in that order, that self-collision checks: both links
    /// have primitives and the pair is not allowed (listed once, so that a query does not
    /// walk all n² pairs).
    pub(crate) self_pairs: Vec<(usize, usize)>,
    /// Links allowed to touch the held object.
    gripper: Vec<bool>,
    /// Per link with primitives: a sphere (centre in the link frame, radius) containing them
    /// all — a cheap bound that lets robot-vs-robot queries skip far-apart robots without
    /// placing a single primitive.
    pub(crate) link_spheres: Vec<Option<([f64; 3], f64)>>,
}

impl RobotGeometry {
    /// `links[i]` = primitives (shape, pose in link i's frame) of link i (may be empty).
    /// `allowed` = link pairs never checked for self-collision (adjacent links etc.), either order.
    /// `gripper_links` = links allowed to touch the object this robot holds (hand, fingers).
    ///
    /// Fails on a bad shape size, a non-finite pose or an out-of-range link index.
    pub fn new(
        robot: RobotId,
        links: Vec<Vec<(Shape, Pose)>>,
        allowed: &[(usize, usize)],
        gripper_links: &[usize],
    ) -> Result<Self, GeomError> {
        let n = links.len();
        let mut prims = Vec::new();
        let mut link_prims = Vec::with_capacity(n);
        for (li, link) in links.iter().enumerate() {
            let start = prims.len();
            for (pi, (shape, pose)) in link.iter().enumerate() {
                prims.push(LocalPrim::new(shape, pose, || {
                    format!("{robot:?} link {li} primitive {pi}")
                })?);
            }
            link_prims.push(start..prims.len());
        }
        let out_of_range = |context, link| GeomError::LinkOutOfRange {
            robot,
            context,
            link,
            link_count: n,
        };
        let mut allowed_m = vec![false; n * n];
        for &(i, j) in allowed {
            for k in [i, j] {
                if k >= n {
                    return Err(out_of_range("allowed pair", k));
                }
            }
            allowed_m[i * n + j] = true;
            allowed_m[j * n + i] = true;
        }
        let mut gripper = vec![false; n];
        for &g in gripper_links {
            *gripper
                .get_mut(g)
                .ok_or_else(|| out_of_range("gripper link", g))? = true;
        }
        let link_spheres = link_prims
            .iter()
            .map(|range| {
                let mut bound = empty_aabb();
                for p in &prims[range.clone()] {
                    merge(&mut bound, &p.prim.aabb(&p.local));
                }
                (!range.is_empty()).then(|| {
                    let (lo, hi) = (bound.mins, bound.maxs);
                    let centre = [0, 1, 2].map(|i| 0.5 * (f64::from(lo[i]) + f64::from(hi[i])));
                    let half = [0, 1, 2].map(|i| 0.5 * (f64::from(hi[i]) - f64::from(lo[i])));
                    let radius = half.iter().map(|h| h * h).sum::<f64>().sqrt();
                    // f32 primitives: pad by a micrometre so that the bound stays a bound.
                    (centre, radius + 1e-6 * (1.0 + radius))
                })
            })
            .collect();
        let self_pairs = (0..n)
            .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
            .filter(|&(i, j)| {
                !allowed_m[i * n + j] && !link_prims[i].is_empty() && !link_prims[j].is_empty()
            })
            .collect();
        Ok(Self {
            robot,
            prims,
            link_prims,
            self_pairs,
            allowed: allowed_m,
            gripper,
            link_spheres,
        })
    }

    /// The robot this geometry belongs to.
    pub fn robot(&self) -> RobotId {
        self.robot
    }

    /// Number of links (the length [`RobotState::link_poses`] must have).
    pub fn link_count(&self) -> usize {
        self.link_prims.len()
    }

    /// Whether the pair of links is skipped by self-collision checks.
    ///
    /// # Panics
    /// If a link index is out of range.
    pub fn is_allowed(&self, i: usize, j: usize) -> bool {
        self.allowed[i * self.link_count() + j]
    }

    /// Whether the link may touch the held object.
    ///
    /// # Panics
    /// If the link index is out of range.
    pub fn is_gripper(&self, link: usize) -> bool {
        self.gripper[link]
    }

    /// Checks an attachment against this geometry (link in range, shape and pose valid).
    pub fn check_attachment(&self, attachment: &Attachment) -> Result<(), GeomError> {
        if attachment.link >= self.link_count() {
            return Err(GeomError::LinkOutOfRange {
                robot: self.robot,
                context: "attachment",
                link: attachment.link,
                link_count: self.link_count(),
            });
        }
        let item = || format!("{:?} held by {:?}", attachment.object, self.robot);
        attachment
            .shape
            .check_sizes()
            .map_err(|field| GeomError::InvalidShape {
                item: item(),
                field,
            })?;
        check_pose(&attachment.link_from_object, item)
    }
}

/// Hold: an object attached to a link of a robot. It moves with that link, does not collide with
/// the robot's gripper links (nor with the link it is attached to), but does collide with the
/// robot's other links and with everything else.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Attachment {
    /// The held object (it is never an obstacle to its holder while held).
    pub object: MovableId,
    /// Its shape.
    pub shape: Shape,
    /// The link it is attached to (usually the hand).
    pub link: usize,
    /// The object's pose in that link's frame (the grasp).
    pub link_from_object: Pose,
}

/// One robot at one configuration: its geometry, its link poses in the world (from kin's FK, one
/// per link, same indexing as [`RobotGeometry`]) and what it holds.
///
/// Fields are public for cheap construction in inner loops; [`RobotState::new`] checks the
/// lengths once. The [`Checker`](crate::Checker) panics on a length mismatch (a programming
/// error, not an input error).
#[derive(Clone, Copy, Debug)]
pub struct RobotState<'a> {
    /// The robot's collision geometry.
    pub geometry: &'a RobotGeometry,
    /// World pose of every link.
    pub link_poses: &'a [Pose],
    /// The held object, if any.
    pub held: Option<&'a Attachment>,
}

impl<'a> RobotState<'a> {
    /// A robot state, checking that there is one pose per link and that the attachment fits.
    pub fn new(
        geometry: &'a RobotGeometry,
        link_poses: &'a [Pose],
        held: Option<&'a Attachment>,
    ) -> Result<Self, GeomError> {
        if link_poses.len() != geometry.link_count() {
            return Err(GeomError::LinkCountMismatch {
                robot: geometry.robot(),
                given: link_poses.len(),
                link_count: geometry.link_count(),
            });
        }
        if let Some(att) = held {
            geometry.check_attachment(att)?;
        }
        Ok(Self {
            geometry,
            link_poses,
            held,
        })
    }
}
