//! The real robot in the Fig. 1 scene: an arm motion reaching over the shelf top and a base

#![allow(clippy::unwrap_used)] // tests may unwrap
//! motion through the opening between the rooms, re-checked with geom directly.

mod common;

use common::*;
use geom::Attachment;
use hcsp_core::{Pose, RobotConfig};
use prm::{ARM_RESOLUTION, ArmRoadmap, ArmSpace, BASE_LINEAR_RESOLUTION, BaseRoadmap, BaseSpace};
use prm::{Limits, Params, RobotValidity, RobotWorld, Space, Validity};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

#[test]
fn arm_reaches_over_the_shelf_top() {
    let sc = fig1();
    let (mut validity, home, goal) = arm_problem(&sc);
    // The goal is behind the shelf, below its top (the straight motion from home collides: see
    // `shelf_reach`).
    let tcp = sc.model(r1()).tcp_pose(&RobotConfig {
        base: SHELF_BASE,
        arm: hcsp_core::ArmConfig(goal),
    });
    let p = tcp.translation.vector;
    assert!(
        (p.x + 2.8).abs() < 0.01 && (p.z - 0.5).abs() < 0.01,
        "{p:?}"
    );
    let space = ArmSpace::of_model(sc.model(r1()));
    let mut map = ArmRoadmap::new(space, home, goal, Params::default(), &mut validity).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let path = map
        .solve(&mut validity, &mut rng, Limits::samples(20_000))
        .unwrap();
    let short = map.shortcut(&path, &mut validity);
    println!(
        "arm: {} vertices, {} edges, path {} vertices ({} after shortcut), {:?}",
        map.vertex_count(),
        map.edge_count(),
        path.vertices.len(),
        short.vertices.len(),
        map.counters()
    );
    for p in [&path, &short] {
        let configs = map.configs(p);
        assert_eq!(configs.first(), Some(&home));
        assert_eq!(configs.last(), Some(&goal));
        assert!(configs.iter().all(|q| space.contains(q)));
        let n = recheck_arm(&sc, r1(), SHELF_BASE, &configs, ARM_RESOLUTION);
        assert!(n > configs.len());
    }
    assert!(short.cost <= path.cost + 1e-9);
}

#[test]
fn base_crosses_the_opening_between_the_rooms() {
    let sc = fig1();
    let mut validity = base_problem(&sc);
    let space = BaseSpace::new(widened_r1_limits());
    // The straight drive runs into the shelf (y −1.9..−1.1 at x = −3).
    let mut straight = 0;
    for k in 0..=100 {
        let q = space.interpolate(&CROSS_START, &CROSS_GOAL, k as f64 / 100.0);
        straight += usize::from(!validity.is_free(&q));
    }
    assert!(straight > 0, "the straight line should collide");
    let mut map = BaseRoadmap::new(
        space,
        CROSS_START,
        CROSS_GOAL,
        Params::default(),
        &mut validity,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let path = map
        .solve(&mut validity, &mut rng, Limits::samples(20_000))
        .unwrap();
    let short = map.shortcut(&path, &mut validity);
    println!(
        "base: {} vertices, {} edges, path {} vertices ({} after shortcut), {:?}",
        map.vertex_count(),
        map.edge_count(),
        path.vertices.len(),
        short.vertices.len(),
        map.counters()
    );
    let home = sc.problem().robot(r1()).home;
    for p in [&path, &short] {
        let configs = map.configs(p);
        assert_eq!(configs.first(), Some(&CROSS_START));
        assert_eq!(configs.last(), Some(&CROSS_GOAL));
        recheck_base(&sc, home, &configs, BASE_LINEAR_RESOLUTION);
        // It passes through one of the two gaps beside the shelf.
        let crossing = configs
            .windows(2)
            .find(|w| (w[0].x + 3.0) * (w[1].x + 3.0) <= 0.0)
            .unwrap();
        let t = (-3.0 - crossing[0].x) / (crossing[1].x - crossing[0].x);
        let y = crossing[0].y + t * (crossing[1].y - crossing[0].y);
        assert!(
            (-3.0..-1.9).contains(&y) || (-1.1..0.0).contains(&y),
            "crosses x = −3 at y = {y}"
        );
    }
}

#[test]
fn robot_roadmaps_are_deterministic() {
    let sc = fig1();
    let run = |seed| {
        let (mut validity, home, goal) = arm_problem(&sc);
        let space = ArmSpace::of_model(sc.model(r1()));
        let mut map = ArmRoadmap::new(space, home, goal, Params::default(), &mut validity).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let path = map
            .solve(&mut validity, &mut rng, Limits::samples(20_000))
            .unwrap();
        (
            map.configs(&path),
            map.vertex_count(),
            map.edge_count(),
            map.counters(),
        )
    };
    assert_eq!(run(5), run(5));
}

#[test]
fn a_held_object_collides_and_is_carried_round_the_shelf() {
    let sc = fig1();
    let m1 = sc.problem().movable_by_name("m1").unwrap();
    let mut objects = sc.initial_layout().clone();
    objects.remove(m1);
    let model = sc.model(r1());
    // Grasped at its centre: the 0.15 m tall box spans ±7.5 cm along the tcp's z.
    let held = Attachment {
        object: m1,
        shape: objects.shape(m1),
        link: model.tcp_link(),
        link_from_object: Pose::identity(),
    };
    let home = sc.problem().robot(r1()).home;
    let rest = RobotConfig {
        base: SHELF_BASE,
        arm: home,
    };
    let world = |held| RobotWorld {
        objects: &objects,
        held,
        ..common::world(&sc, r1())
    };
    // The tcp 5 cm above the shelf top: the arm alone is free, the box it holds is 2.5 cm deep in
    // the shelf.
    let above = reach(&sc, SHELF_BASE, [-3.0, -1.5, 0.65]);
    let mut empty = RobotValidity::new(world(None), rest).unwrap();
    let mut holding = RobotValidity::new(world(Some(held)), rest).unwrap();
    assert!(Validity::<[f64; 7]>::is_free(&mut empty, &above.0));
    assert!(!Validity::<[f64; 7]>::is_free(&mut holding, &above.0));
    // Carrying the box over the shelf top and down behind it.
    let goal = shelf_reach(&sc).0;
    let space = ArmSpace::of_model(model);
    let mut map = ArmRoadmap::new(space, home.0, goal, Params::default(), &mut holding).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let path = map
        .solve(&mut holding, &mut rng, Limits::samples(20_000))
        .unwrap();
    let configs = map.configs(&path);
    recheck_arm_holding(
        &sc,
        r1(),
        SHELF_BASE,
        &configs,
        ARM_RESOLUTION,
        &objects,
        Some(&held),
    );
}

#[test]
fn arm_reaches_into_the_cabinet() {
    let sc = fig1();
    let (mut validity, home, goal) = cabinet_problem(&sc);
    let tcp = sc.model(r2()).tcp_pose(&RobotConfig {
        base: CABINET_BASE,
        arm: hcsp_core::ArmConfig(goal),
    });
    let p = tcp.translation.vector;
    assert!(
        p.x.abs() < 0.49 && (1.81..1.99).contains(&p.y) && (0.61..0.99).contains(&p.z),
        "{p:?}"
    );
    let space = ArmSpace::of_model(sc.model(r2()));
    let mut map = ArmRoadmap::new(space, home, goal, Params::default(), &mut validity).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let path = map
        .solve(&mut validity, &mut rng, Limits::samples(20_000))
        .unwrap();
    println!(
        "cabinet: {} vertices, path {} vertices, {:?}",
        map.vertex_count(),
        path.vertices.len(),
        map.counters()
    );
    let configs = map.configs(&path);
    recheck_arm(&sc, r2(), CABINET_BASE, &configs, ARM_RESOLUTION);
}
