//! A cheap check before any sampling: an action whose region no base pose of its robot can
//! serve.
//!
//! Step 2 puts a robot's base within [`max_radius`](kin::BaseSamplerOptions::max_radius) of the
//! centre of the object it picks or places (kin's [`BaseSampler`](kin::BaseSampler): an annulus
//! around the object), inside the robot's base limits. The object's centre lies in the
//! action's region (Contain puts its footprint inside the rectangle; a pick from the initial
//! state is where the problem put the object). So when the base-limit rectangle is farther
//! than `max_radius` from every such point, Step 2 can never solve the action, whatever Step 1
//! places, and sampling until the time limit would only end with a misleading cause. The test
//! compares bounding boxes only: it refuses nothing Step 2 could solve.

use hcsp_core::{ActionId, ActionKind, Problem, RegionId, RobotId};

/// An action whose robot cannot stand close enough to its region.
#[derive(Clone, Debug, PartialEq)]
pub struct Unreachable {
    /// The robot.
    pub robot: RobotId,
    /// Its action.
    pub action: ActionId,
    /// The region the action picks from or places in.
    pub region: RegionId,
    /// The shortest horizontal distance (m) between the robot's base limits and the points
    /// where the object's centre can be.
    pub distance: f64,
    /// How far (m) from the object's centre Step 2 may put the base.
    pub radius: f64,
}

impl Unreachable {
    /// The finding in words, with the problem's names.
    pub fn describe(&self, problem: &Problem) -> String {
        format!(
            "{} cannot reach region {} for {}: its base limits keep its base {:.2} m from the \
             region, and Step 2 places a base at most {:.2} m from the object it picks or places",
            problem.robot(self.robot).name,
            problem.region(self.region).name,
            problem.describe_action(self.action),
            self.distance,
            self.radius,
        )
    }
}

/// The first action (in action order) that no base pose Step 2 may sample can serve, with
/// bases at most `radius` from the object's centre.
pub fn first_unreachable(problem: &Problem, radius: f64) -> Option<Unreachable> {
    problem.plan.action_ids().find_map(|id| {
        let a = problem.plan.action(id);
        let limits = problem.robot(a.robot).base_limits;
        let region = problem.region(a.to);
        // The rectangle's corners in the world, and for a pick the object where it starts.
        let [hx, hy] = region.half_extents;
        let mut points: Vec<[f64; 2]> = [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)]
            .iter()
            .map(|&(x, y)| {
                let p = region.frame * nalgebra::Point3::new(x, y, 0.0);
                [p.x, p.y]
            })
            .collect();
        let mut distance = box_distance(&points, limits.x, limits.y);
        if a.kind == ActionKind::Transit {
            let start = problem.object(a.object).initial_pose.translation.vector;
            points = vec![[start.x, start.y]];
            distance = distance.min(box_distance(&points, limits.x, limits.y));
        }
        (distance > radius).then_some(Unreachable {
            robot: a.robot,
            action: id,
            region: a.to,
            distance,
            radius,
        })
    })
}

/// Distance between the bounding box of `points` and the rectangle `x × y`.
fn box_distance(points: &[[f64; 2]], x: [f64; 2], y: [f64; 2]) -> f64 {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for i in 0..2 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let gap = |lo: f64, hi: f64, range: [f64; 2]| (range[0] - hi).max(lo - range[1]).max(0.0);
    gap(lo[0], hi[0], x).hypot(gap(lo[1], hi[1], y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_distance_is_between_the_boxes_and_zero_where_they_overlap() {
        let square = [[0.0, 0.0], [1.0, 1.0]];
        assert_eq!(box_distance(&square, [0.5, 3.0], [0.5, 3.0]), 0.0);
        assert!((box_distance(&square, [4.0, 5.0], [0.0, 1.0]) - 3.0).abs() < 1e-12);
        let d = box_distance(&square, [4.0, 5.0], [5.0, 6.0]);
        assert!((d - 5.0).abs() < 1e-12, "{d}");
    }
}
