//! Plans made by hand for the fixtures, to test the validator and the export
//! without the planner: straight joint-space segments timed by the velocity
//! limits, grasp and place configurations from kin's IK.

#![allow(dead_code, clippy::unwrap_used)] // helpers for two test files; tests may unwrap

use hcsp_core::{
    ActionId, ActionSpan, ArmConfig, Assignment, BasePose, Grasp, MovableId, Plan, Pose,
    RobotConfig, RobotId, Trajectory, Waypoint,
};
use kin::{IkOptions, IkSolver, RobotModel, Scenario};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// A fixture's path.
pub(crate) fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(name)
}

/// A trajectory under construction: each new waypoint comes as soon as the
/// slowest joint allows.
pub(crate) struct Builder<'a> {
    model: &'a RobotModel,
    pub(crate) waypoints: Vec<Waypoint>,
}

impl<'a> Builder<'a> {
    pub(crate) fn new(model: &'a RobotModel, start: RobotConfig) -> Self {
        Self {
            model,
            waypoints: vec![Waypoint { t: 0.0, q: start }],
        }
    }

    /// Moves in a straight joint-space line to `q`, at the velocity limits.
    pub(crate) fn go(&mut self, q: RobotConfig) -> f64 {
        let last = *self.waypoints.last().unwrap();
        let (a, b) = (last.q.to_array(), q.to_array());
        let v = self.model.velocity_limits();
        let dt = (0..a.len())
            .map(|k| (b[k] - a[k]).abs() / v[k])
            .fold(0.0, f64::max);
        if dt > 0.0 {
            // A nanosecond of slack, so that rounding in `t` never makes a
            // segment faster than its limit.
            let t = last.t + dt * (1.0 + 1e-9) + 1e-9;
            self.waypoints.push(Waypoint { t, q });
        }
        self.now()
    }

    pub(crate) fn now(&self) -> f64 {
        self.waypoints.last().unwrap().t
    }
}

fn ik(model: &RobotModel, base: &BasePose, tcp: &Pose, seed: Option<&ArmConfig>) -> ArmConfig {
    let opts = IkOptions {
        position_tolerance: 1e-7,
        orientation_tolerance: 1e-7,
        max_iterations: 300,
        max_restarts: 100,
        ..IkOptions::default()
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    IkSolver::new()
        .solve(model, base, tcp, seed, &mut rng, &opts)
        .expect("IK reaches the hand-made target")
}

/// The top grasp of an object resting at `object` with its top `top` above
/// its centre: tcp above the centre, pointing down (tcp z = −world z),
/// fingers along world y, 25 mm below the top so that the fingers (which
/// reach 9 mm past the tcp) hold the top 34 mm of the object and the hand
/// (which ends 33 mm before the tcp) clears it by 8 mm.
fn top_grasp_tcp(object: &Pose, top: f64, depth: f64) -> Pose {
    Pose::from_parts(
        Translation3::from(object.translation.vector + Vector3::new(0.0, 0.0, top - depth)),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), PI),
    )
}

fn lifted(p: &Pose, dz: f64) -> Pose {
    Pose::from_parts(
        Translation3::from(p.translation.vector + Vector3::new(0.0, 0.0, dz)),
        p.rotation,
    )
}

/// The hand-made plan for fixtures/single.ron and what it is made of.
pub(crate) struct Single {
    pub(crate) scenario: Scenario,
    pub(crate) plan: Plan,
    pub(crate) transit: ActionId,
    pub(crate) transfer: ActionId,
    /// γ.
    pub(crate) grasp: Pose,
}

/// One robot carries "box" from table "a" to table "b": it drives up to
/// table a with the arm tucked, reaches over the box, grasps it from the
/// top, lifts it, drives to table b (turning round) with the arm still out,
/// puts the box down at `(u, v)` of region b (turned by π), lifts the hand
/// and tucks the arm.
pub(crate) fn single(place_at: [f64; 2]) -> Single {
    single_with(place_at, 0.025)
}

/// [`single`], with the tcp `depth` below the top of the box at the grasp
/// (more than 33 mm puts the hand into the box).
pub(crate) fn single_with(place_at: [f64; 2], depth: f64) -> Single {
    single_in(fixture("single.ron"), place_at, depth)
}

/// [`single_with`] in another problem with single.ron's robot, tables and
/// box (object 0), e.g. `tests/hand_plans/single_blocked.ron`.
pub(crate) fn single_in(file: impl AsRef<Path>, place_at: [f64; 2], depth: f64) -> Single {
    let file = file.as_ref();
    let scenario = Scenario::load(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let c = carry_a_to_b(&scenario, place_at, depth);
    let plan = Plan {
        problem: scenario.problem().name.clone(),
        seed: 0,
        assignment: c.assignment,
        added_orderings: vec![],
        trajectories: vec![Trajectory {
            robot: RobotId::new(0),
            waypoints: c.waypoints,
        }],
        schedule: c.schedule,
        stats: Default::default(),
    };
    Single {
        scenario,
        plan,
        transit: c.transit,
        transfer: c.transfer,
        grasp: c.grasp,
    }
}

/// Robot 0's part of [`single`] in any problem with single.ron's tables
/// "a" and "b" and box 0: its trajectory, spans and assigned values.
struct Carry {
    waypoints: Vec<Waypoint>,
    schedule: Vec<ActionSpan>,
    assignment: Assignment,
    transit: ActionId,
    transfer: ActionId,
    grasp: Pose,
}

fn carry_a_to_b(scenario: &Scenario, place_at: [f64; 2], depth: f64) -> Carry {
    let p = scenario.problem();
    let r = RobotId::new(0);
    let model = scenario.model(r);
    let robot = p.robot(r);
    let boxed = MovableId::new(0);
    let shape = p.object(boxed).shape;
    let rest = p.object(boxed).initial_pose;
    let home = robot.home;

    let base_a = BasePose::new(-0.95, 0.0, PI);
    // Stand before the placement as before the box at table a (0.55 m
    // short of it along x), so the same arm configuration reaches it.
    let base_b = BasePose::new(0.95 + place_at[0], place_at[1], 0.0);
    let grasp_tcp = top_grasp_tcp(&rest, shape.aabb_half_extents(&rest).z, depth);
    let grasp_arm = ik(model, &base_a, &grasp_tcp, None);
    let pre_grasp_arm = ik(model, &base_a, &lifted(&grasp_tcp, 0.15), Some(&grasp_arm));
    let q_grasp = RobotConfig {
        base: base_a,
        arm: grasp_arm,
    };
    // γ from the configuration actually reached, so the grasp is exact.
    let gamma = model.tcp_pose(&q_grasp).inverse() * rest;

    let region_b = p.region(p.region_by_name("b").unwrap());
    let target = region_b.resting_pose(&shape, place_at[0], place_at[1], PI);
    let place_tcp = target * gamma.inverse();
    let place_arm = ik(model, &base_b, &place_tcp, Some(&grasp_arm));
    let pre_place_arm = ik(model, &base_b, &lifted(&place_tcp, 0.15), Some(&place_arm));
    let q_place = RobotConfig {
        base: base_b,
        arm: place_arm,
    };
    let placement = model.tcp_pose(&q_place) * gamma;

    let at = |base, arm| RobotConfig { base, arm };
    let mut b = Builder::new(model, robot.start);
    b.go(at(base_a, home));
    b.go(at(base_a, pre_grasp_arm));
    let grasped = b.go(q_grasp);
    b.go(at(base_a, pre_grasp_arm));
    b.go(at(base_b, pre_grasp_arm));
    b.go(at(base_b, pre_place_arm));
    let placed = b.go(q_place);
    b.go(at(base_b, pre_place_arm));
    b.go(at(base_b, home));

    let transit = p.plan.sequence(r)[0];
    let transfer = p.plan.sequence(r)[1];
    let mut assignment = Assignment::default();
    assignment.grasps.insert(
        transit,
        Grasp {
            object: boxed,
            tcp_from_object: gamma,
        },
    );
    assignment.placements.insert(transfer, placement);
    assignment.configs.insert(transit, q_grasp);
    assignment.configs.insert(transfer, q_place);
    Carry {
        waypoints: b.waypoints,
        schedule: vec![
            ActionSpan {
                action: transit,
                start: 0.0,
                end: grasped,
            },
            ActionSpan {
                action: transfer,
                start: grasped,
                end: placed,
            },
        ],
        assignment,
        transit,
        transfer,
        grasp: gamma,
    }
}

/// The hand-made plan for tests/hand_plans/relay.ron and what it is made of.
pub(crate) struct Relay {
    pub(crate) scenario: Scenario,
    pub(crate) plan: Plan,
    /// r1's transfer (it lets go of the box on table b).
    pub(crate) r1_transfer: ActionId,
    /// r2's transit (it takes the box on table b).
    pub(crate) r2_transit: ActionId,
    /// γ of r1's grasp.
    pub(crate) r1_grasp: Pose,
}

/// relay.ron by hand: r1 does [`single`]'s plan (the box from table a to the
/// centre of table b); r2, standing east of table b, stays at home until
/// `r2_starts` (s), then reaches over the box from the top, grasps it
/// (where r1 put it), lifts it, drives 1.5 m north to table c, puts it down
/// in the same place on that table, lifts the hand and tucks the arm. With
/// `r2_starts` after r1's last waypoint the plan is valid.
pub(crate) fn relay(r2_starts: f64) -> Relay {
    let scenario =
        Scenario::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hand_plans/relay.ron"))
            .expect("relay.ron loads");
    let c = carry_a_to_b(&scenario, [0.0, 0.0], 0.025);
    let p = scenario.problem();
    let r2 = RobotId::new(1);
    let model = scenario.model(r2);
    let robot = p.robot(r2);
    let shape = p.object(MovableId::new(0)).shape;
    let on_b = c.assignment.placements[&c.transfer];
    let base = robot.start.base;
    let grasp_tcp = top_grasp_tcp(&on_b, shape.aabb_half_extents(&on_b).z, 0.025);
    let grasp_arm = ik(model, &base, &grasp_tcp, None);
    let pre_grasp_arm = ik(model, &base, &lifted(&grasp_tcp, 0.15), Some(&grasp_arm));
    let q_grasp = RobotConfig {
        base,
        arm: grasp_arm,
    };
    let gamma = model.tcp_pose(&q_grasp).inverse() * on_b;
    // Table c is table b moved 1.5 m north: the same arm reaches the same
    // place on it from a base moved 1.5 m north.
    let base_c = BasePose::new(base.x, base.y + 1.5, base.yaw);
    let q_place = RobotConfig {
        base: base_c,
        arm: grasp_arm,
    };
    let placement = model.tcp_pose(&q_place) * gamma;
    let at = |base, arm| RobotConfig { base, arm };
    let mut b = Builder::new(model, robot.start);
    if r2_starts > 0.0 {
        b.waypoints.push(Waypoint {
            t: r2_starts,
            q: robot.start,
        });
    }
    b.go(at(base, pre_grasp_arm));
    let grasped = b.go(q_grasp);
    b.go(at(base, pre_grasp_arm));
    b.go(at(base_c, pre_grasp_arm));
    let placed = b.go(q_place);
    b.go(at(base_c, pre_grasp_arm));
    b.go(at(base_c, robot.home));

    let transit = p.plan.sequence(r2)[0];
    let transfer = p.plan.sequence(r2)[1];
    let mut assignment = c.assignment;
    assignment.grasps.insert(
        transit,
        Grasp {
            object: MovableId::new(0),
            tcp_from_object: gamma,
        },
    );
    assignment.placements.insert(transfer, placement);
    assignment.configs.insert(transit, q_grasp);
    assignment.configs.insert(transfer, q_place);
    let mut schedule = c.schedule;
    schedule.extend([
        ActionSpan {
            action: transit,
            start: 0.0,
            end: grasped,
        },
        ActionSpan {
            action: transfer,
            start: grasped,
            end: placed,
        },
    ]);
    let plan = Plan {
        problem: p.name.clone(),
        seed: 0,
        assignment,
        added_orderings: vec![],
        trajectories: vec![
            Trajectory {
                robot: RobotId::new(0),
                waypoints: c.waypoints,
            },
            Trajectory {
                robot: r2,
                waypoints: b.waypoints,
            },
        ],
        schedule,
        stats: Default::default(),
    };
    Relay {
        scenario,
        plan,
        r1_transfer: c.transfer,
        r2_transit: transit,
        r1_grasp: c.grasp,
    }
}
