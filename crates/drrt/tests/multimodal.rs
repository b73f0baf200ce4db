//! Multi-modal composite search: a placed object stays an obstacle for the other robots (its
//! pose depends on how far its holder has got), and three robots of the Fig. 1 scene.

#![allow(clippy::unwrap_used)] // tests may unwrap

mod common;

use common::*;
use drrt::{CompositeProblem, Options, RobotTrack, Segment};
use geom::{Attachment, ObjectLayout};
use hcsp_core::{BasePose, Pose, Shape};
use prm::BaseRoadmap;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn track<'a>(sc: &'a kin::Scenario, r: usize, segments: Vec<Segment<'a>>) -> RobotTrack<'a> {
    RobotTrack {
        robot: robot(r),
        model: sc.model(robot(r)),
        geometry: sc.geometry(robot(r)),
        start: segments[0].config(segments[0].start),
        segments,
    }
}

#[test]
fn a_placed_object_blocks_the_other_robot_from_then_on() {
    // r1 carries a tall box in front of it (+y), drives up x = −1.2 and puts it down at
    // (−1.2, 1.2): its first segment completes its transfer. Then it backs off. r2 drives along
    // y = 1.3 from x = 2.5 to x = −2.5, through where the box will stand.
    let sc = scenario("crossing.ron");
    let box_shape = Shape::cuboid(0.1, 0.3, 0.35);
    let object = sc.problem().movable_by_name("a").unwrap();
    // Only the box, held at time 0 (absent from the world).
    let layout = ObjectLayout::new(&[(object, box_shape)]).unwrap();
    let held = Attachment {
        object,
        shape: box_shape,
        link: sc.model(robot(0)).link_index("base_link").unwrap(),
        link_from_object: Pose::translation(0.0, 0.7, 0.5),
    };
    let (p0, p1, p2) = (
        BasePose::new(-1.2, -2.0, 0.0),
        BasePose::new(-1.2, 0.5, 0.0),
        BasePose::new(-1.2, -2.0, 0.0),
    );
    let (q0, q1) = (BasePose::new(2.5, 1.3, PI), BasePose::new(-2.5, 1.3, PI));
    let maps: Vec<BaseRoadmap> = vec![
        straight(&sc, robot(0), p0, p1),
        straight(&sc, robot(0), p1, p2),
        straight(&sc, robot(1), q0, q1),
    ];
    let seq = |r: usize| sc.problem().plan.sequence(robot(r)).to_vec();
    let home = sc.problem().robot(robot(0)).home;
    let tracks = vec![
        track(
            &sc,
            0,
            vec![
                Segment::base(&maps[0], home, seq(0)[1])
                    .holding(held)
                    .completing(),
                Segment::base(&maps[1], home, seq(0)[1]),
            ],
        ),
        track(
            &sc,
            1,
            vec![Segment::base(&maps[2], home, seq(1)[0]).completing()],
        ),
    ];
    let problem = CompositeProblem::new(tracks, sc.scene(), &layout, &[]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let plan = drrt::plan(&problem, &Options::default(), &mut rng).unwrap();
    let (hit, _) = dense_recheck(&sc, &problem, &plan);
    assert_eq!(hit, None);
    // Once the box stands at x = −1.2 nobody can pass it on y = 1.3, so r2 must be past it
    // before r1 puts it down: r1 waits for r2.
    let placed = plan.segment_ends[0][0];
    // When r2 crosses x = −1.65 (between waypoints: a straight motion may span the spot).
    let past = plan.trajectories[1]
        .waypoints
        .windows(2)
        .find(|w| w[1].q.base.x < -1.65)
        .map(|w| {
            let (a, b) = (&w[0], &w[1]);
            let f = ((a.q.base.x + 1.65) / (a.q.base.x - b.q.base.x)).clamp(0.0, 1.0);
            a.t + f * (b.t - a.t)
        })
        .unwrap();
    println!(
        "r2 past the spot at {past:.2} s, box placed at {placed:.2} s, makespan {:.2} s",
        plan.makespan
    );
    assert!(
        past <= placed,
        "r2 at x < −1.65 at {past} s, box placed at {placed} s"
    );
    assert!(
        placed > 5.0 + 0.5,
        "r1 waited: placed at {placed} s instead of 5 s"
    );
    // The recheck sees the placed box: r2 driving through after the placement would hit it.
    let mut late = plan.clone();
    let shift = placed + 1.0 - plan.trajectories[1].waypoints[0].t;
    let w = &mut late.trajectories[1].waypoints;
    for p in w.iter_mut() {
        p.t += shift;
    }
    w.insert(0, hcsp_core::Waypoint { t: 0.0, q: w[0].q });
    late.makespan = late
        .trajectories
        .iter()
        .map(|t| t.end_time())
        .fold(0.0, f64::max);
    let (hit, _) = dense_recheck(&sc, &problem, &late);
    let c = hit.unwrap().1;
    assert!(
        c.a == geom::Body::Movable(object) || c.b == geom::Body::Movable(object),
        "{c:?}"
    );
}

#[test]
fn three_robots_of_fig1_swap_and_move_without_collision() {
    // r2 and r3 swap places in the right room (head on); r1 moves in the left room.
    let sc = scenario("fig1.ron");
    let starts: Vec<BasePose> = (0..3)
        .map(|r| sc.problem().robot(robot(r)).start.base)
        .collect();
    let goals = [BasePose::new(-4.0, -3.0, 0.0), starts[2], starts[1]];
    let maps: Vec<BaseRoadmap> = (0..3)
        .map(|r| base_roadmap(&sc, robot(r), starts[r], goals[r], 10 + r as u64))
        .collect();
    let home = sc.problem().robot(robot(0)).home;
    let tracks = (0..3)
        .map(|r| {
            let a = sc.problem().plan.sequence(robot(r))[0];
            track(&sc, r, vec![Segment::base(&maps[r], home, a).completing()])
        })
        .collect();
    let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let plan = drrt::plan(&problem, &Options::default(), &mut rng).unwrap();
    println!(
        "fig1: makespan {:.2} s ({} steps), {:?}",
        plan.makespan, plan.makespan_steps, plan.stats
    );
    let (hit, checked) = dense_recheck(&sc, &problem, &plan);
    assert_eq!(hit, None);
    assert!(checked > 240);
    for (traj, goal) in plan.trajectories.iter().zip(&goals) {
        let end = traj.waypoints.last().unwrap().q.base;
        assert!((end.x - goal.x).abs() < 1e-9 && (end.y - goal.y).abs() < 1e-9);
    }
    assert_eq!(plan.schedule.len(), 3);
}

#[test]
fn a_grasp_switches_hold_and_arm_motions_are_timed_by_joint_velocity() {
    // r1's transit: drive 1 m, reach out (the grasp happens there: the object floats at the
    // tcp, exempt during the approach), then its transfer: arm back home holding the object.
    // r2 drives in the other room meanwhile.
    use hcsp_core::ArmConfig;
    use prm::{ArmRoadmap, ArmSpace, Params};
    let sc = scenario("crossing.ron");
    let model = sc.model(robot(0));
    let home = sc.problem().robot(robot(0)).home;
    let reach = ArmConfig([0.5, -0.7, 0.0, -2.0, 0.0, 1.5, 0.785]);
    let (b0, b1) = (
        BasePose::new(-2.0, -2.0, 0.0),
        BasePose::new(-1.0, -2.0, 0.0),
    );
    let object = sc.problem().movable_by_name("a").unwrap();
    let tcp = model.tcp_pose(&hcsp_core::RobotConfig {
        base: b1,
        arm: reach,
    });
    let mut layout = sc.initial_layout().clone();
    layout.set_pose(object, &tcp);
    let grasp = Attachment {
        object,
        shape: layout.shape(object),
        link: model.tcp_link(),
        link_from_object: Pose::identity(),
    };
    let space = ArmSpace::of_model(model);
    let free = &mut |_: &[f64; 7]| true;
    let out = ArmRoadmap::new(space, home.0, reach.0, Params::default(), free).unwrap();
    let back = ArmRoadmap::new(space, reach.0, home.0, Params::default(), free).unwrap();
    let drive = straight(&sc, robot(0), b0, b1);
    let other = straight(
        &sc,
        robot(1),
        BasePose::new(-6.0, -2.5, 0.0),
        BasePose::new(-4.0, -2.5, 0.0),
    );
    let seq = |r: usize| sc.problem().plan.sequence(robot(r)).to_vec();
    let (transit, transfer) = (seq(0)[0], seq(0)[1]);
    let tracks = vec![
        track(
            &sc,
            0,
            vec![
                Segment::base(&drive, home, transit).exempting(&[object]),
                Segment::arm(&out, b1, transit)
                    .exempting(&[object])
                    .completing(),
                Segment::arm(&back, b1, transfer).holding(grasp),
            ],
        ),
        track(
            &sc,
            1,
            vec![Segment::base(&other, home, seq(1)[0]).completing()],
        ),
    ];
    let problem = CompositeProblem::new(tracks, sc.scene(), &layout, &[]).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let plan = drrt::plan(&problem, &Options::default(), &mut rng).unwrap();
    // Drive 1 m at 0.5 m/s; the arm takes as long as its slowest joint at the URDF's limits.
    let vmax = model.velocity_limits();
    let arm_time = (0..7)
        .map(|j| (reach.0[j] - home.0[j]).abs() / vmax[3 + j])
        .fold(0.0, f64::max);
    assert!(arm_time > 0.3);
    let ends = &plan.segment_ends[0];
    assert!((ends[0] - 2.0).abs() < 1e-9, "{ends:?}");
    assert!((ends[1] - (2.0 + arm_time)).abs() < 1e-9, "{ends:?}");
    assert!((ends[2] - (2.0 + 2.0 * arm_time)).abs() < 1e-9, "{ends:?}");
    let span = |a| *plan.schedule.iter().find(|s| s.action == a).unwrap();
    assert_eq!((span(transit).start, span(transit).end), (0.0, ends[1]));
    assert_eq!(
        (span(transfer).start, span(transfer).end),
        (ends[1], ends[2])
    );
    // The object went with the hand: at the end it is held at the tcp over the folded arm, and
    // nothing collides along the way (the re-check holds it from the grasp on).
    assert_eq!(dense_recheck(&sc, &problem, &plan).0, None);
    assert!(
        (plan.makespan - 4.0).abs() < 1e-9,
        "r2's 2 m take longest: {}",
        plan.makespan
    );
}
