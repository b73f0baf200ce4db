//! Which of several feasible transition configurations of a pair to keep.
//!
//! Step 2 ignores the other robots and the motions, so any pair of configurations that passes
//! Kin, Grasp and CFree will do for correctness. They differ in what they cost later: a base
//! pose on the far side of a shelf means a detour for this robot and, where two robots share a
//! region, standing where the other has to reach. Step 2 therefore draws a few feasible pairs
//! and keeps the one with the shortest *straight-line duration* of what the robot does around
//! it — a lower bound on the motions Step 3 will plan, from the velocity limits alone (no
//! collision checks, no roadmaps):
//!
//! - the base from where the robot was (its previous transition configuration, or its start)
//!   to the pick, and from the pick to the place;
//! - the arm from home to each transition configuration and back (each action's arm motions);
//! - the base from the place towards the object its next transit picks, if any;
//! - and, so that robots sharing a region spread out instead of taking turns at one spot, the
//!   crowding of the other robots' transition configurations chosen so far ([`crowding`]).
//!
//! Each leg is timed by [`drrt::duration`], the composite plan's own time model
//! (`max_j |Δq_j| / vmax_j`, yaw the short way round).

use hcsp_core::{ArmConfig, BasePose, ROBOT_DOF, RobotConfig};

/// Straight-line duration of a base move at the velocity limits (the arm still).
pub(crate) fn base_time(velocity: &[f64; ROBOT_DOF], a: &BasePose, b: &BasePose) -> f64 {
    let at = |base| RobotConfig {
        base,
        arm: ArmConfig::default(),
    };
    drrt::duration(velocity, &at(*a), &at(*b))
}

/// Straight-line duration of the arm between `a` and `b` (the base still).
pub(crate) fn arm_time(velocity: &[f64; ROBOT_DOF], a: &ArmConfig, b: &ArmConfig) -> f64 {
    let at = |arm| RobotConfig {
        base: BasePose::default(),
        arm,
    };
    drrt::duration(velocity, &at(*a), &at(*b))
}

/// Where the robot is around a pair: where it comes from, and (if it has a next transit) the
/// horizontal position of the object that transit picks.
#[derive(Clone, Debug)]
pub(crate) struct Context {
    /// The robot's configuration before the transit.
    pub from: RobotConfig,
    /// The next pick's object position (x, y), if the robot has another pair after this one.
    pub next: Option<(f64, f64)>,
    /// The robot's home arm configuration.
    pub home: ArmConfig,
    /// Base positions (x, y) of the other robots' transition configurations chosen so far.
    pub others: Vec<(f64, f64)>,
}

/// Within this distance (m) of another robot's transition configuration a base pose counts as
/// crowding it: two bases (0.6 m wide) with their arms out need about this much to work side
/// by side.
pub(crate) const CROWDING_RADIUS: f64 = 1.2;

/// The crowding of a base position: for every other robot's transition configuration within
/// [`CROWDING_RADIUS`], the time the base needs to cover the missing distance. Robots that
/// share a region (Fig. 1: r2 and r3 at the shelf and the cabinet) would otherwise all pick
/// the spot nearest to where they come from, and then take turns at it.
fn crowding(velocity: &[f64; ROBOT_DOF], others: &[(f64, f64)], x: f64, y: f64) -> f64 {
    let v = velocity[0].min(velocity[1]);
    others
        .iter()
        .map(|&(ox, oy)| (CROWDING_RADIUS - (x - ox).hypot(y - oy)).max(0.0) / v)
        .sum()
}

/// The straight-line duration of the robot's work for a pair (see the module docs): lower is
/// better. `velocity` is the robot's velocity limits in q order.
pub(crate) fn pair_cost(
    velocity: &[f64; ROBOT_DOF],
    context: &Context,
    pick: &RobotConfig,
    place: &RobotConfig,
) -> f64 {
    let arms = 2.0
        * (arm_time(velocity, &context.home, &pick.arm)
            + arm_time(velocity, &context.home, &place.arm));
    let next = context.next.map_or(0.0, |(x, y)| {
        ((x - place.base.x).abs() / velocity[0]).max((y - place.base.y).abs() / velocity[1])
    });
    let crowd = crowding(velocity, &context.others, pick.base.x, pick.base.y)
        + crowding(velocity, &context.others, place.base.x, place.base.y);
    base_time(velocity, &context.from.base, &pick.base)
        + base_time(velocity, &pick.base, &place.base)
        + arms
        + next
        + crowd
}

#[cfg(test)]
mod tests {
    use super::*;

    const V: [f64; 10] = [0.5, 0.5, 1.0, 2.0, 2.0, 2.0, 2.0, 2.5, 2.5, 2.5];

    fn at(x: f64, y: f64, yaw: f64) -> RobotConfig {
        RobotConfig {
            base: BasePose::new(x, y, yaw),
            arm: ArmConfig([0.0; 7]),
        }
    }

    #[test]
    fn base_time_is_the_slowest_axis_and_yaw_goes_the_short_way() {
        // 1 m along x at 0.5 m/s: 2 s; yaw from 3.0 to -3.0 is 0.28 rad the short way.
        let t = base_time(
            &V,
            &BasePose::new(0.0, 0.0, 3.0),
            &BasePose::new(1.0, 0.2, -3.0),
        );
        assert!((t - 2.0).abs() < 1e-12, "{t}");
        // A half turn at 1 rad/s outlasts 0.5 m of travel.
        let t = base_time(
            &V,
            &BasePose::new(0.0, 0.0, 0.0),
            &BasePose::new(0.5, 0.0, 3.0),
        );
        assert!((t - 3.0).abs() < 1e-12, "{t}");
    }

    #[test]
    fn the_pair_nearer_to_where_the_robot_comes_from_and_goes_next_costs_less() {
        let context = Context {
            from: at(0.0, 0.0, 0.0),
            next: Some((0.0, 0.0)),
            home: ArmConfig([0.0; 7]),
            others: vec![],
        };
        let (near_pick, far_pick) = (at(1.0, 0.0, 0.0), at(3.0, 0.0, 0.0));
        let place = at(1.0, 1.0, 0.0);
        let near = pair_cost(&V, &context, &near_pick, &place);
        let far = pair_cost(&V, &context, &far_pick, &place);
        // Near: 2 s there, 2 s to the place, 2 s back towards the next object.
        assert!((near - 6.0).abs() < 1e-12, "{near}");
        // Far: 6 + 4 + 2 s.
        assert!((far - 12.0).abs() < 1e-12, "{far}");
        // An arm far from home counts twice (out and back).
        let mut reaching = place;
        reaching.arm.0[0] = 1.0;
        let reach = pair_cost(&V, &context, &near_pick, &reaching);
        assert!((reach - (near + 1.0)).abs() < 1e-12, "{reach}");
        // Another robot's transition configuration 0.2 m from the place: 1 m short of the
        // crowding radius, 2 s at 0.5 m/s.
        let crowded = Context {
            others: vec![(1.0, 1.2), (5.0, 5.0)],
            ..context
        };
        let c = pair_cost(&V, &crowded, &near_pick, &place);
        assert!((c - (near + 2.0)).abs() < 1e-9, "{c}");
    }
}
