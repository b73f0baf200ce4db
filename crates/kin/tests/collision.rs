//! The model's collision geometry through geom: self-collision with the
//! allowed pairs, held objects following the gripper.

#![allow(clippy::unwrap_used)] // tests may unwrap

use geom::{Attachment, Body, Checker, ObjectFilter, ObjectLayout, RobotState, StaticScene};
use hcsp_core::{ArmConfig, BasePose, FixedId, MovableId, Pose, RobotConfig, RobotId, Shape};
use kin::{GripperSpec, IkOptions, IkSolver, MOBILE_PANDA_HOME, RobotModel, grasp_candidates};
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

fn model() -> RobotModel {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/mobile_panda.urdf");
    RobotModel::from_urdf_file(&path, "panda_tcp").unwrap()
}

fn pair(m: &RobotModel, a: &str, b: &str) -> (usize, usize) {
    let (i, j) = (m.link_index(a).unwrap(), m.link_index(b).unwrap());
    (i.min(j), i.max(j))
}

#[test]
fn allowed_pairs_are_adjacent_links_not_distant_ones() {
    let m = model();
    let allowed = m.allowed_collision_pairs();
    for (a, b) in [
        ("base_link", "panda_link0"),
        ("panda_link1", "panda_link2"),
        ("panda_link6", "panda_link7"),
        ("panda_hand", "panda_leftfinger"),
        ("panda_link7", "panda_hand"),
    ] {
        assert!(
            allowed.contains(&pair(&m, a, b)),
            "{a}–{b} should be allowed"
        );
    }
    for (a, b) in [
        ("panda_link3", "panda_hand"),
        ("base_link", "panda_hand"),
        ("panda_link2", "panda_link5"),
    ] {
        assert!(
            !allowed.contains(&pair(&m, a, b)),
            "{a}–{b} must be checked"
        );
    }
    assert!(allowed.iter().all(|&(i, j)| i < j && j < m.link_count()));
}

/// The bundled models: (URDF, tcp link, first arm link, home as the fixtures write it, the
/// gripper's opening and depth as the fixtures give them).
const MODELS: [(&str, &str, &str, [f64; 7], GripperSpec); 2] = [
    (
        "mobile_panda.urdf",
        "panda_tcp",
        "panda_link0",
        MOBILE_PANDA_HOME.0,
        GripperSpec {
            max_opening: 0.08,
            pad_clearance: 0.002,
            depth: 0.022,
            side_height: 0.0,
            round_azimuths: 8,
        },
    ),
    (
        "mobile_iiwa14.urdf",
        "iiwa_tcp",
        "iiwa_link_0",
        [0.0, 0.1, 0.0, 2.0, 0.0, -1.3, 0.0],
        GripperSpec {
            max_opening: 0.085,
            pad_clearance: 0.002,
            depth: 0.025,
            side_height: 0.0,
            round_azimuths: 8,
        },
    ),
];

#[test]
fn home_is_free_and_inside_the_footprint_and_random_configs_sometimes_self_collide() {
    for (file, tcp, first_arm, home, gripper) in MODELS {
        let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/robots")
            .join(file);
        let m = RobotModel::from_urdf_file(&path, tcp).unwrap();
        let home = ArmConfig(home);
        let g = m.geometry(RobotId::new(0)).unwrap();
        let mut checker = Checker::new();
        let mut poses = vec![Pose::identity(); m.link_count()];
        assert!(m.arm_within_limits(&home).is_ok(), "{file}");
        m.fk(
            &RobotConfig {
                base: BasePose::default(),
                arm: home,
            },
            &mut poses,
        );
        let state = RobotState::new(&g, &poses, None).unwrap();
        assert_eq!(checker.self_collision(&state), None, "{file}");
        // Every arm primitive stays above the base's 0.6 × 0.6 footprint.
        let first_arm = m.link_index(first_arm).unwrap();
        for (l, prims) in m.collision_links().iter().enumerate().skip(first_arm) {
            for (shape, local) in prims {
                let world = poses[l] * local;
                let h = shape.aabb_half_extents(&world);
                let c = world.translation.vector;
                assert!(
                    c.x.abs() + h.x <= 0.3 && c.y.abs() + h.y <= 0.3,
                    "{file}: {} sticks out",
                    m.link_names()[l]
                );
            }
        }
        // The fixtures' box, held at home in each grasp the gripper can make (top and side),
        // is clear of the robot and inside the footprint: a robot carrying it drives like one
        // without.
        let boxed = Shape::cuboid(0.035, 0.025, 0.075);
        let grasps = grasp_candidates(&boxed, &gripper);
        assert!(grasps.len() >= 8, "{file}: {} grasps", grasps.len());
        for link_from_object in grasps {
            let held = Attachment {
                object: MovableId::new(0),
                shape: boxed,
                link: m.tcp_link(),
                link_from_object,
            };
            let state = RobotState::new(&g, &poses, Some(&held)).unwrap();
            assert_eq!(checker.self_collision(&state), None, "{file}: held box");
            // The control: the same box held where it would sit inside the base (0.1 m above
            // the floor, under the base's centre) touches it: the check sees held objects.
            let sunk = Attachment {
                link_from_object: poses[held.link].inverse() * Pose::translation(0.0, 0.0, 0.1),
                ..held
            };
            let state = RobotState::new(&g, &poses, Some(&sunk)).unwrap();
            assert!(
                checker.self_collision(&state).is_some(),
                "{file}: a box inside the base must touch it"
            );
            let world = poses[held.link] * link_from_object;
            let h = boxed.aabb_half_extents(&world);
            let c = world.translation.vector;
            assert!(
                c.x.abs() + h.x <= 0.3 && c.y.abs() + h.y <= 0.3,
                "{file}: the held box sticks out"
            );
        }
        // The same with the base moved: self-collision does not depend on the base.
        m.fk(
            &RobotConfig {
                base: BasePose::new(2.0, -1.0, 0.7),
                arm: home,
            },
            &mut poses,
        );
        assert_eq!(
            checker.self_collision(&RobotState::new(&g, &poses, None).unwrap()),
            None,
            "{file}"
        );

        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let (lo, hi) = (m.arm_lower(), m.arm_upper());
        let n = 1000;
        let colliding = (0..n)
            .filter(|_| {
                let arm = ArmConfig(std::array::from_fn(|k| rng.random_range(lo[k]..hi[k])));
                m.fk(
                    &RobotConfig {
                        base: BasePose::default(),
                        arm,
                    },
                    &mut poses,
                );
                checker
                    .self_collision(&RobotState::new(&g, &poses, None).unwrap())
                    .is_some()
            })
            .count();
        assert!(
            colliding > n / 50 && colliding < n / 2,
            "{file}: {colliding} of {n} random configurations self-collide"
        );
    }
}

#[test]
fn held_object_follows_the_gripper_and_hits_the_table() {
    let m = model();
    let robot = RobotId::new(0);
    let g = m.geometry(robot).unwrap();
    let table = FixedId::new(0);
    // A table whose top is at z = 0.6, in front of the robot.
    let scene = StaticScene::new(&[(
        table,
        Shape::cuboid(0.6, 1.0, 0.04),
        Pose::translation(0.85, 0.0, 0.58),
    )])
    .unwrap();
    let cube = MovableId::new(0);
    let shape = Shape::cuboid(0.05, 0.05, 0.05);
    let objects = ObjectLayout::new(&[(cube, shape)]).unwrap();
    // Held 6 cm beyond the tcp along its z (out of the fingers): its bottom
    // is 8.5 cm beyond the tcp, the fingertips only 0.9 cm.
    let grasp = Attachment {
        object: cube,
        shape,
        link: m.tcp_link(),
        link_from_object: Pose::translation(0.0, 0.0, 0.06),
    };
    let down = UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0);
    let mut solver = IkSolver::new();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let mut checker = Checker::new();
    let mut poses = vec![Pose::identity(); m.link_count()];
    let base = BasePose::default();
    let mut check_at = |tcp_z: f64| {
        let target = Isometry3::from_parts(Vector3::new(0.75, 0.0, tcp_z).into(), down);
        let arm = solver
            .solve(
                &m,
                &base,
                &target,
                Some(&MOBILE_PANDA_HOME),
                &mut rng,
                &IkOptions::default(),
            )
            .unwrap();
        m.fk(&RobotConfig { base, arm }, &mut poses);
        let held_world = poses[grasp.link] * grasp.link_from_object;
        let expect = Vector3::new(0.75, 0.0, tcp_z - 0.06);
        assert!(
            (held_world.translation.vector - expect).norm() < 1e-3,
            "object at {held_world}"
        );
        let state = RobotState::new(&g, &poses, Some(&grasp)).unwrap();
        checker.robot_vs_world(&state, &scene, &objects, ObjectFilter::All)
    };
    // High above the table: free.
    assert_eq!(check_at(0.80), None);
    // Lowered so that the cube sinks 1.5 cm into the table top.
    let contact = check_at(0.67).expect("the held cube must hit the table");
    let bodies = [contact.a, contact.b];
    assert!(
        bodies.contains(&Body::Held {
            robot,
            object: cube
        }),
        "{contact:?}"
    );
    assert!(bodies.contains(&Body::Fixed(table)), "{contact:?}");
}

/// Configurations of robot r1 in plans of `fixtures/fig1.ron` where PyBullet
/// (`tools/pybullet/replay.py --check`, the URDF loaded with PyBullet's
/// default flags) found the arm touching itself while geom, with the URDF's
/// cylinders taken as they are, found it 0.28 mm and 0.40 mm clear: Bullet
/// loads a cylinder as a 32-gon hull with a 1 mm margin around it
/// (docs/pybullet-crosscheck.md). Each must be reported, with the pair
/// PyBullet reported.
#[test]
fn configurations_pybullet_finds_self_colliding_are_self_collisions() {
    let cases = [
        // Seed 17, t = 20.2083 s: PyBullet -0.66 mm, geom before the fix +0.28 mm.
        (
            [
                -6.383621124231713,
                -1.2704094635557386,
                1.614149010020431,
                0.43552535152858873,
                -1.5995571196831253,
                -1.007581629372228,
                -3.02985106601155,
                -2.346797882866739,
                2.771819224451077,
                1.9972128651382466,
            ],
            ("panda_link2", "panda_link5"),
        ),
        // Seed 20, t = 45.3042 s: PyBullet -0.42 mm, geom before the fix +0.40 mm.
        (
            [
                -6.383996092666859,
                -2.512887109437551,
                -1.391681639799613,
                2.249131137665977,
                0.6267281904726545,
                -2.3445404665236222,
                -0.6757159993084483,
                0.5866249635982144,
                0.24114041426764346,
                0.05673145969003244,
            ],
            ("panda_link5", "panda_hand"),
        ),
    ];
    let m = model();
    let robot = RobotId::new(0);
    let g = m.geometry(robot).unwrap();
    let mut checker = Checker::new();
    let mut poses = vec![Pose::identity(); m.link_count()];
    for (q, (a, b)) in cases {
        let config = RobotConfig {
            base: BasePose::new(q[0], q[1], q[2]),
            arm: ArmConfig(std::array::from_fn(|k| q[3 + k])),
        };
        m.fk(&config, &mut poses);
        let contact = checker
            .self_collision(&RobotState::new(&g, &poses, None).unwrap())
            .unwrap_or_else(|| panic!("{a}–{b} touch in PyBullet but not in geom"));
        let link = |body| match body {
            Body::Link { robot: r, link } if r == robot => link,
            other => panic!("{other:?} is not a link of {robot:?}"),
        };
        let (i, j) = (link(contact.a), link(contact.b));
        assert_eq!((i.min(j), i.max(j)), pair(&m, a, b), "{contact:?}");
    }
}
