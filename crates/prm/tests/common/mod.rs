//! Motion problems in the Fig. 1 scene shared by the integration tests and the benches, and an
//! independent re-checker (own FK buffer, own interpolation, geom's checker directly).

#![allow(dead_code, unreachable_pub, clippy::unwrap_used)] // shared test helpers; tests may unwrap

use geom::{Attachment, Checker, ObjectFilter, ObjectLayout, RobotState};
use hcsp_core::{ARM_DOF, ArmConfig, BaseLimits, BasePose, Pose, RobotConfig, RobotId, wrap_angle};
use kin::{IkOptions, IkSolver, Scenario};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use prm::{RobotValidity, RobotWorld};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// The Fig. 1 scenario (three mobile Pandas, shelf in the opening between the rooms).
pub fn fig1() -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/fig1.ron");
    Scenario::load(&path).unwrap()
}

/// Robot r1.
pub fn r1() -> RobotId {
    RobotId::new(0)
}

/// Where r1 parks in front of the shelf, facing it (+x).
pub const SHELF_BASE: BasePose = BasePose::new(-3.45, -1.5, 0.0);

/// Robot r2.
pub fn r2() -> RobotId {
    RobotId::new(1)
}

/// The tcp pointing down (its z axis along world −z).
pub fn down() -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0)
}

/// Where the arm reaches: over the shelf top (z = 0.6, back face x = −2.9) and down behind it,
/// the tcp at (−2.8, −1.5, 0.5) pointing down. A collision-free IK solution (kin, deterministic
/// seed, first attempt from home) whose straight motion from home collides, so that the roadmap
/// has to find its way round the shelf.
pub fn shelf_reach(sc: &Scenario) -> ArmConfig {
    let target = Isometry3::from_parts(Translation3::new(-2.8, -1.5, 0.5), down());
    try_reach(sc, r1(), SHELF_BASE, &target, |a| {
        blocked_from_home(sc, r1(), SHELF_BASE, a)
    })
    .expect("no IK solution behind the shelf")
}

/// Where r2 parks in front of the cabinet (open towards −y), facing it (+y).
pub const CABINET_BASE: BasePose = BasePose::new(0.0, 1.1, std::f64::consts::FRAC_PI_2);

/// r2's hand inside the cabinet (inside x −0.5..0.5, y 1.8..2.0, z 0.6..1.0): the tcp at
/// (0.1, 1.88, 0.72) pointing into it (+y), fingers vertical; straight motion from home collides.
pub fn cabinet_reach(sc: &Scenario) -> ArmConfig {
    // z → +y (approach), x → −z.
    let rot = UnitQuaternion::from_euler_angles(-std::f64::consts::FRAC_PI_2, 0.0, 0.0)
        * UnitQuaternion::from_euler_angles(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    let target = Isometry3::from_parts(Translation3::new(0.1, 1.88, 0.72), rot);
    try_reach(sc, r2(), CABINET_BASE, &target, |a| {
        blocked_from_home(sc, r2(), CABINET_BASE, a)
    })
    .expect("no IK solution inside the cabinet")
}

/// Whether the straight arm motion from home to `arm` collides somewhere (checked at 201 points).
pub fn blocked_from_home(sc: &Scenario, robot: RobotId, base: BasePose, arm: &ArmConfig) -> bool {
    let home = sc.problem().robot(robot).home;
    (0..=200).any(|k| {
        let t = k as f64 / 200.0;
        let arm = ArmConfig(std::array::from_fn(|j| {
            home.0[j] + t * (arm.0[j] - home.0[j])
        }));
        !free(sc, robot, &RobotConfig { base, arm })
    })
}

/// A collision-free IK solution for r1's tcp at `xyz`, pointing down.
pub fn reach(sc: &Scenario, base: BasePose, xyz: [f64; 3]) -> ArmConfig {
    let target = Isometry3::from_parts(Translation3::new(xyz[0], xyz[1], xyz[2]), down());
    try_reach(sc, r1(), base, &target, |_| true).expect("no collision-free IK solution")
}

/// The first collision-free IK solution (kin; first attempt from home, then from the seeded
/// random restarts) for the tcp at `target` that `accept`s.
pub fn try_reach(
    sc: &Scenario,
    robot: RobotId,
    base: BasePose,
    target: &Pose,
    mut accept: impl FnMut(&ArmConfig) -> bool,
) -> Option<ArmConfig> {
    let model = sc.model(robot);
    let home = sc.problem().robot(robot).home;
    let mut solver = IkSolver::new();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let opts = IkOptions::default();
    for attempt in 0..200 {
        let seed = (attempt == 0).then_some(&home);
        if let Ok(arm) = solver.solve(model, &base, target, seed, &mut rng, &opts) {
            let q = RobotConfig { base, arm };
            if free(sc, robot, &q) && accept(&arm) {
                return Some(arm);
            }
        }
    }
    None
}

/// The world of robot r1 with the movable objects at their initial poses.
pub fn world(sc: &Scenario, robot: RobotId) -> RobotWorld<'_> {
    RobotWorld {
        model: sc.model(robot),
        geometry: sc.geometry(robot),
        scene: sc.scene(),
        objects: sc.initial_layout(),
        filter: ObjectFilter::All,
        held: None,
    }
}

/// The arm problem: r1 at the shelf, home → over the shelf top and down behind it.
pub fn arm_problem(sc: &Scenario) -> (RobotValidity<'_>, [f64; ARM_DOF], [f64; ARM_DOF]) {
    let home = sc.problem().robot(r1()).home;
    let goal = shelf_reach(sc);
    let rest = RobotConfig {
        base: SHELF_BASE,
        arm: home,
    };
    (
        RobotValidity::new(world(sc, r1()), rest).unwrap(),
        home.0,
        goal.0,
    )
}

/// Base limits for r1 widened into the right room, so that it may cross the opening.
pub fn widened_r1_limits() -> BaseLimits {
    BaseLimits {
        x: [-6.9, -0.5],
        y: [-3.9, -0.1],
    }
}

pub const CROSS_START: BasePose = BasePose::new(-5.0, -1.0, 0.0);
pub const CROSS_GOAL: BasePose = BasePose::new(-1.0, -1.0, 0.0);

/// The cabinet arm problem: r2 in front of the cabinet, home → inside it.
pub fn cabinet_problem(sc: &Scenario) -> (RobotValidity<'_>, [f64; ARM_DOF], [f64; ARM_DOF]) {
    let home = sc.problem().robot(r2()).home;
    let goal = cabinet_reach(sc);
    let rest = RobotConfig {
        base: CABINET_BASE,
        arm: home,
    };
    (
        RobotValidity::new(world(sc, r2()), rest).unwrap(),
        home.0,
        goal.0,
    )
}

/// The base problem: r1 with the arm at home, from the left room (−5, −1, 0) through the opening
/// to (−1, −1, 0) in the right room.
pub fn base_problem(sc: &Scenario) -> RobotValidity<'_> {
    let home = sc.problem().robot(r1()).home;
    let rest = RobotConfig {
        base: CROSS_START,
        arm: home,
    };
    RobotValidity::new(world(sc, r1()), rest).unwrap()
}

/// Independent check of one whole configuration: FK into a fresh buffer, geom directly.
pub fn free(sc: &Scenario, robot: RobotId, q: &RobotConfig) -> bool {
    free_holding(sc, robot, q, sc.initial_layout(), None)
}

/// [`free`] with a held object and the layout it was taken from.
pub fn free_holding(
    sc: &Scenario,
    robot: RobotId,
    q: &RobotConfig,
    objects: &ObjectLayout,
    held: Option<&Attachment>,
) -> bool {
    let model = sc.model(robot);
    let mut poses = vec![Pose::identity(); model.link_count()];
    model.fk(q, &mut poses);
    let state = RobotState::new(sc.geometry(robot), &poses, held).unwrap();
    let mut checker = Checker::new();
    checker
        .robot_vs_world(&state, sc.scene(), objects, ObjectFilter::All)
        .is_none()
        && checker.self_collision(&state).is_none()
}

/// Re-checks an arm path (base fixed) vertex by vertex and along every edge at `step` rad per
/// joint, with linear interpolation written here. Returns the number of configurations checked.
pub fn recheck_arm(
    sc: &Scenario,
    robot: RobotId,
    base: BasePose,
    path: &[[f64; ARM_DOF]],
    step: f64,
) -> usize {
    recheck_arm_holding(sc, robot, base, path, step, sc.initial_layout(), None)
}

/// [`recheck_arm`] with a held object.
pub fn recheck_arm_holding(
    sc: &Scenario,
    robot: RobotId,
    base: BasePose,
    path: &[[f64; ARM_DOF]],
    step: f64,
    objects: &ObjectLayout,
    held: Option<&Attachment>,
) -> usize {
    let mut n = 0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let linf = (0..ARM_DOF)
            .map(|j| (b[j] - a[j]).abs())
            .fold(0.0, f64::max);
        let steps = (linf / step).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let arm = ArmConfig(std::array::from_fn(|j| a[j] + t * (b[j] - a[j])));
            let q = RobotConfig { base, arm };
            assert!(
                free_holding(sc, robot, &q, objects, held),
                "collision at {arm:?} (t = {t})"
            );
            n += 1;
        }
    }
    n
}

/// Re-checks a base path (arm fixed) at `step` m / rad, yaw interpolated the short way round.
pub fn recheck_base(sc: &Scenario, arm: ArmConfig, path: &[BasePose], step: f64) -> usize {
    let mut n = 0;
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let dyaw = wrap_angle(b.yaw - a.yaw);
        let len = (b.x - a.x).hypot(b.y - a.y).max(dyaw.abs());
        let steps = (len / step).ceil().max(1.0) as usize;
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            let base = BasePose::new(
                a.x + t * (b.x - a.x),
                a.y + t * (b.y - a.y),
                a.yaw + t * dyaw,
            );
            assert!(
                free(sc, r1(), &RobotConfig { base, arm }),
                "collision at {base:?} (t = {t})"
            );
            n += 1;
        }
    }
    n
}
