//! Robot–robot checks that hold *between* the checked instants, not only at them.
//!
//! Sampling a motion at prm's configuration-space resolutions (2 cm, 0.02 rad, 0.05 rad per
//! robot) can step over a short contact: two bases passing each other at 0.5 m/s each close
//! 4 cm between samples, and a corner clipping a corner touches for only a few milliseconds
//! (the independent validator, sampling at 240 Hz, found such 8–17 ms contacts in re-timed
//! plans). So robot–robot checks are made sound instead:
//!
//! - every robot's geometry (and what it holds) is inflated by `ROBOT_MARGIN / 2`, so a check
//!   that passes means the real bodies are more than [`ROBOT_MARGIN`] apart at that instant;
//! - a motion is sampled so densely that between consecutive samples the points of the two
//!   robots together move less than `2 · ROBOT_MARGIN`; every instant lies within half a sample
//!   interval of a checked one, where the bodies were more than `ROBOT_MARGIN` apart, so they
//!   cannot touch at any instant (in particular not at the validator's);
//! - how far a point can move is bounded from the kinematic chain ([`Reach`]): along a straight
//!   joint-space motion a point moves at most `|Δxy| + ρ·|Δyaw| + Σ_j R_j·|Δq_j|`, with ρ the
//!   robot's horizontal radius about its yaw axis and R_j the distance from arm joint j's axis
//!   to the farthest point it moves (configuration-independent chain bounds, held object
//!   included);
//! - a pair whose swept discs (base path ± radius) stay more than the margin apart is not
//!   sampled at all, which keeps the cost where robots are near each other.

use crate::leg::Leg;
use geom::{Attachment, RobotGeometry};
use hcsp_core::{ARM_DOF, Pose, ROBOT_DOF, RobotConfig, RobotId};
use kin::RobotModel;

/// The clearance (m) kept between any two robots (and what they hold) at every instant.
pub(crate) const ROBOT_MARGIN: f64 = 0.005;

/// The clearance (m) the prioritized search keeps between robots: wider, so that its many
/// robot–robot checks need a tenth of the samples (a plan that keeps it keeps
/// [`ROBOT_MARGIN`] too).
pub(crate) const PRIORITY_MARGIN: f64 = 0.05;

/// Index of the base yaw in a configuration array, and of the first arm joint.
const YAW: usize = 2;
const ARM0: usize = 3;

/// The robot's collision geometry inflated by half the margin `margin`.
pub(crate) fn inflated_geometry(
    model: &RobotModel,
    robot: RobotId,
    margin: f64,
) -> Result<RobotGeometry, geom::GeomError> {
    let links = model
        .collision_links()
        .iter()
        .map(|prims| {
            prims
                .iter()
                .map(|(s, pose)| (s.inflated(0.5 * margin), *pose))
                .collect()
        })
        .collect();
    RobotGeometry::new(
        robot,
        links,
        model.allowed_collision_pairs(),
        model.gripper_links(),
    )
}

/// The attachment with its object inflated by half the margin `margin`.
pub(crate) fn inflated_attachment(att: &Attachment, margin: f64) -> Attachment {
    Attachment {
        shape: att.shape.inflated(0.5 * margin),
        ..*att
    }
}

/// How far a robot's points can move for a given joint-space motion (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct Reach {
    /// Per arm joint: the distance from its axis to the farthest point it moves.
    arm: [f64; ARM_DOF],
    /// An upper bound on the horizontal distance of any point from the yaw axis, in any arm
    /// configuration.
    radius_max: f64,
    /// Per link: the radius about its origin of its primitives (and held objects).
    link_radius: Vec<f64>,
    /// The link whose origin lies on the yaw axis.
    yaw_link: usize,
}

impl Reach {
    /// The bounds of a robot model at any configuration; `holds` are the objects it may carry.
    pub(crate) fn new(model: &RobotModel, holds: &[&Attachment]) -> Self {
        let n = model.link_count();
        let mut link_radius: Vec<f64> = model
            .collision_links()
            .iter()
            .map(|prims| {
                prims
                    .iter()
                    .map(|(s, pose)| pose.translation.vector.norm() + s.bounding_radius())
                    .fold(0.0, f64::max)
            })
            .collect();
        link_radius.resize(n, 0.0);
        for att in holds {
            if let Some(r) = link_radius.get_mut(att.link) {
                let held = att.link_from_object.translation.vector.norm()
                    + att.shape.bounding_radius()
                    + 0.5 * ROBOT_MARGIN;
                *r = r.max(held);
            }
        }
        for r in &mut link_radius {
            *r += 0.5 * ROBOT_MARGIN;
        }
        // Which links each joint moves: perturb it at the home configuration. Links are stored
        // parents first, so the first moved link is the joint's child, whose origin lies on the
        // joint's axis; the origins of consecutive children are a fixed distance apart.
        let q0 = RobotConfig::default();
        let mut base = vec![Pose::identity(); n];
        model.fk(&q0, &mut base);
        let mut moved_v: Vec<Vec<bool>> = vec![vec![false; n]; ROBOT_DOF];
        let mut buf = vec![Pose::identity(); n];
        for (j, mv) in moved_v.iter_mut().enumerate() {
            let mut a = q0.to_array();
            a[j] += 1e-3;
            model.fk(&RobotConfig::from_array(&a), &mut buf);
            for l in 0..n {
                let d = (buf[l].translation.vector - base[l].translation.vector).norm()
                    + buf[l].rotation.angle_to(&base[l].rotation);
                mv[l] = d > 1e-9;
            }
        }
        let child = |j: usize| moved_v[j].iter().position(|&m| m).unwrap_or(0);
        let origin = |l: usize| base[l].translation.vector;
        // Distance from arm joint j's axis to a point of link l: along the children of the
        // joints between, then to l's origin, then within l.
        let deepest = |l: usize| (ARM0..ROBOT_DOF).rev().find(|&j| moved_v[j][l]);
        let chain = |from: usize, to: usize| -> f64 {
            (from..to)
                .map(|j| (origin(child(j + 1)) - origin(child(j))).norm())
                .sum()
        };
        let mut arm = [0.0; ARM_DOF];
        for (i, r) in arm.iter_mut().enumerate() {
            let j = ARM0 + i;
            *r = (0..n)
                .filter(|&l| moved_v[j][l])
                .map(|l| {
                    let k = deepest(l).unwrap_or(j);
                    chain(j, k) + (origin(l) - origin(child(k))).norm() + link_radius[l]
                })
                .fold(0.0, f64::max);
        }
        let yaw_link = child(YAW);
        let yc = origin(yaw_link);
        let radius_max = (0..n)
            .map(|l| match deepest(l) {
                None => {
                    let v = origin(l) - yc;
                    planar(v.x, v.y) + link_radius[l]
                }
                Some(k) => {
                    let v = origin(child(ARM0)) - yc;
                    planar(v.x, v.y)
                        + chain(ARM0, k)
                        + (origin(l) - origin(child(k))).norm()
                        + link_radius[l]
                }
            })
            .fold(0.0, f64::max);
        Self {
            arm,
            radius_max,
            link_radius,
            yaw_link,
        }
    }

    /// The horizontal radius about the yaw axis at one configuration, from its link poses, and
    /// the axis' position.
    fn radius_at(&self, fk: &[Pose]) -> (f64, [f64; 2]) {
        let c = fk[self.yaw_link].translation.vector;
        let r = fk
            .iter()
            .zip(&self.link_radius)
            .filter(|(_, r)| **r > 0.5 * ROBOT_MARGIN)
            .map(|(p, r)| planar(p.translation.vector.x - c.x, p.translation.vector.y - c.y) + r)
            .fold(0.0, f64::max);
        (r.min(self.radius_max), [c.x, c.y])
    }

    /// An upper bound on the path length of any point of the robot along the straight motion
    /// `a → b`, whatever the arm's configuration (the yaw term at the largest radius). Each
    /// term grows linearly along the motion, so a stretch of it moves no point by more than
    /// its share of the bound.
    pub(crate) fn length_bound(&self, a: &RobotConfig, b: &RobotConfig) -> f64 {
        let (a, b) = (a.to_array(), b.to_array());
        let lin = planar(b[0] - a[0], b[1] - a[1]);
        let dyaw = prm::yaw_difference(a[YAW], b[YAW]).abs();
        let arm_move: f64 = (0..ARM_DOF)
            .map(|i| self.arm[i] * (b[ARM0 + i] - a[ARM0 + i]).abs())
            .sum();
        lin + self.radius_max * dyaw + arm_move
    }

    /// The leg's sweep: how far any point moves over the whole leg (a path-length bound), and
    /// the disc path that contains the robot throughout (axis from, axis to, radius). `fk_from`
    /// are the link poses at the leg's start.
    pub(crate) fn sweep(&self, leg: &Leg, fk_from: &[Pose]) -> Sweep {
        let (a, b) = (leg.from.to_array(), leg.to.to_array());
        let (r0, c0) = self.radius_at(fk_from);
        let lin = planar(b[0] - a[0], b[1] - a[1]);
        let dyaw = prm::yaw_difference(a[YAW], b[YAW]).abs();
        let arm_move: f64 = (0..ARM_DOF)
            .map(|i| self.arm[i] * (b[ARM0 + i] - a[ARM0 + i]).abs())
            .sum();
        let arm_moves = arm_move > 0.0;
        // With the arm fixed the robot is rigid, and its radius is the one at the start.
        let radius = if arm_moves {
            (r0 + arm_move).min(self.radius_max)
        } else {
            r0
        };
        let c1 = [c0[0] + (b[0] - a[0]), c0[1] + (b[1] - a[1])];
        Sweep {
            length: lin + radius * dyaw + arm_move,
            from: c0,
            to: c1,
            radius,
        }
    }
}

/// The length of the planar vector (dx, dy). Not `f64::hypot`: libm's `hypot` guards
/// against overflow at a cost (12 % of a ten-robot run went to it, in these bounds), which
/// lengths of metres never need, and its last bit may differ between libm versions, whereas
/// `sqrt` is correctly rounded everywhere, so plans stay bit for bit the same on any machine.
#[inline]
pub(crate) fn planar(dx: f64, dy: f64) -> f64 {
    (dx * dx + dy * dy).sqrt()
}

/// One robot's sweep over a leg (see [`Reach::sweep`]).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Sweep {
    /// Upper bound on the path length of any point of the robot.
    pub(crate) length: f64,
    /// The yaw axis at the start and at the end (it moves on a straight line).
    pub(crate) from: [f64; 2],
    pub(crate) to: [f64; 2],
    /// The robot stays within this horizontal distance of its yaw axis.
    pub(crate) radius: f64,
}

/// Distance between two planar segments.
fn segment_distance(p0: [f64; 2], p1: [f64; 2], q0: [f64; 2], q1: [f64; 2]) -> f64 {
    fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        let t = if len2 > 0.0 {
            (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        planar(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let (d1, d2) = (cross(q0, q1, p0), cross(q0, q1, p1));
    let (d3, d4) = (cross(p0, p1, q0), cross(p0, p1, q1));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    point_segment(p0, q0, q1)
        .min(point_segment(p1, q0, q1))
        .min(point_segment(q0, p0, p1))
        .min(point_segment(q1, p0, p1))
}

/// Whether two robots' sweeps may bring them within `margin` of each other.
pub(crate) fn may_meet(a: &Sweep, b: &Sweep, margin: f64) -> bool {
    segment_distance(a.from, a.to, b.from, b.to) <= a.radius + b.radius + margin
}

/// Interior samples for a pair so that between consecutive samples their points together move
/// less than `2 · ROBOT_MARGIN`; `per_unit` is each robot's sweep length per unit of the
/// edge's time fraction (its length over its span).
pub(crate) fn pair_samples(per_unit_a: f64, per_unit_b: f64, margin: f64) -> usize {
    let total = per_unit_a + per_unit_b;
    if total <= 0.0 {
        return 0;
    }
    (total / (2.0 * margin)).floor() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segments_that_cross_touch_and_parallel_ones_keep_their_gap() {
        assert_eq!(
            segment_distance([0.0, 0.0], [2.0, 0.0], [1.0, -1.0], [1.0, 1.0]),
            0.0
        );
        let d = segment_distance([0.0, 0.0], [2.0, 0.0], [0.0, 1.5], [2.0, 1.5]);
        assert!((d - 1.5).abs() < 1e-12);
        // A point (a robot that stays) against a segment.
        let d = segment_distance([3.0, 4.0], [3.0, 4.0], [0.0, 0.0], [0.0, 0.0]);
        assert!((d - 5.0).abs() < 1e-12);
    }

    #[test]
    fn pair_samples_keep_the_joint_motion_per_interval_under_twice_the_margin() {
        assert_eq!(pair_samples(0.0, 0.0, ROBOT_MARGIN), 0);
        for (a, b) in [(1.0, 0.0), (0.3, 0.7), (2.0, 2.0), (0.004, 0.0)] {
            let n = pair_samples(a, b, ROBOT_MARGIN);
            assert!(
                (a + b) / (n as f64 + 1.0) < 2.0 * ROBOT_MARGIN,
                "{a} {b} {n}"
            );
        }
    }
}
