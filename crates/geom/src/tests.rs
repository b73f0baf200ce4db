//! Behaviour tests of the collision world (unit tests live here so every module's
//! `pub(crate)` items are reachable, but they only use the public API).

#![allow(clippy::unwrap_used)] // tests may unwrap

use crate::*;
use hcsp_core::{FixedId, MovableId, RobotId};
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

/// The table's id in [`scene`].
#[allow(non_snake_case)]
fn TABLE() -> FixedId {
    FixedId::new(0)
}

fn fixed(i: usize) -> FixedId {
    FixedId::new(i)
}
fn obj(i: usize) -> MovableId {
    MovableId::new(i)
}

/// A table top (1.2 × 0.8 × 0.04, top face at z = 0.74) centred at (2, 0), and a wall at x = 5.
fn scene() -> StaticScene {
    StaticScene::new(&[
        (
            fixed(0),
            Shape::cuboid(1.2, 0.8, 0.04),
            Pose::translation(2.0, 0.0, 0.72),
        ),
        (
            fixed(1),
            Shape::cuboid(0.1, 6.0, 2.5),
            Pose::translation(5.0, 0.0, 1.25),
        ),
    ])
    .unwrap()
}

/// Three links: 0 = base box, 1 = upper-arm capsule, 2 = hand box (gripper), 3 = finger (gripper).
fn robot(id: usize) -> RobotGeometry {
    RobotGeometry::new(
        RobotId::new(id),
        vec![
            vec![(
                Shape::cuboid(0.5, 0.5, 0.3),
                Pose::translation(0.0, 0.0, 0.15),
            )],
            vec![(
                Shape::Capsule {
                    radius: 0.05,
                    half_height: 0.2,
                },
                Pose::identity(),
            )],
            vec![(Shape::cuboid(0.04, 0.16, 0.04), Pose::identity())],
            vec![(
                Shape::cuboid(0.01, 0.01, 0.04),
                Pose::translation(0.0, 0.0, -0.04),
            )],
        ],
        &[(0, 1), (1, 2), (2, 3)],
        &[2, 3],
    )
    .unwrap()
}

/// Link poses with the base at `(x, y)`, the arm upright above it and the hand at `hand`.
fn poses(x: f64, y: f64, hand: Pose) -> [Pose; 4] {
    [
        Pose::translation(x, y, 0.0),
        Pose::translation(x, y, 0.6),
        hand,
        hand,
    ]
}

fn no_objects() -> ObjectLayout {
    ObjectLayout::new(&[]).unwrap()
}

#[test]
fn hand_inside_table_collides_with_the_table() {
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    let p = poses(1.0, 0.0, Pose::translation(2.0, 0.1, 0.72));
    let s = RobotState::new(&g, &p, None).unwrap();
    let hit = c
        .robot_vs_world(&s, &scene, &no_objects(), ObjectFilter::All)
        .unwrap();
    assert_eq!(
        hit,
        Contact {
            a: Body::Link {
                robot: RobotId::new(0),
                link: 2
            },
            b: Body::Fixed(TABLE())
        }
    );
}

#[test]
fn free_space_is_free_and_counted() {
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    let p = poses(1.0, 0.0, Pose::translation(1.5, 0.0, 1.0));
    let s = RobotState::new(&g, &p, None).unwrap();
    assert_eq!(
        c.robot_vs_world(&s, &scene, &no_objects(), ObjectFilter::All),
        None
    );
    assert_eq!(c.self_collision(&s), None);
    assert_eq!(c.counters().queries, 2);
    c.reset_counters();
    assert_eq!(c.counters(), CheckCounters::default());
}

#[test]
fn base_near_the_wall_collides_only_when_it_reaches_it() {
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    // Wall face at x = 4.95, base half width 0.25.
    for (x, expect) in [(4.69, None), (4.71, Some(Body::Fixed(fixed(1))))] {
        let p = poses(x, 2.0, Pose::translation(x, 2.0, 1.0));
        let s = RobotState::new(&g, &p, None).unwrap();
        assert_eq!(
            c.robot_vs_world(&s, &scene, &no_objects(), ObjectFilter::All)
                .map(|k| k.b),
            expect,
            "x = {x}"
        );
    }
}

#[test]
fn links_collide_on_any_touch_but_objects_may_rest() {
    // Half a millimetre into the table top (top face z = 0.74).
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    let hand_bottom = 0.74 - 0.0005;
    let p = poses(1.0, 0.0, Pose::translation(2.0, 0.0, hand_bottom + 0.02));
    let s = RobotState::new(&g, &p, None).unwrap();
    assert!(
        c.robot_vs_world(&s, &scene, &no_objects(), ObjectFilter::None)
            .is_some()
    );

    let mut objects = ObjectLayout::new(&[(obj(0), Shape::cuboid(0.1, 0.1, 0.1))]).unwrap();
    objects.set_pose(obj(0), &Pose::translation(2.0, 0.0, hand_bottom + 0.05));
    assert_eq!(objects.object_vs_scene(obj(0), &scene), None);
    objects.set_pose(obj(0), &Pose::translation(2.0, 0.0, 0.74 + 0.05)); // exactly touching
    assert_eq!(objects.object_vs_scene(obj(0), &scene), None);
    objects.set_pose(obj(0), &Pose::translation(2.0, 0.0, 0.74 + 0.05 - 0.003)); // 3 mm in
    assert_eq!(objects.object_vs_scene(obj(0), &scene), Some(TABLE()));
}

#[test]
fn objects_resting_on_the_table_or_each_other_do_not_collide_but_overlapping_ones_do() {
    let scene = scene();
    let cube = Shape::cuboid(0.1, 0.1, 0.1);
    let can = Shape::Cylinder {
        radius: 0.04,
        half_height: 0.06,
    };
    let mut objects = ObjectLayout::new(&[(obj(0), cube), (obj(1), cube), (obj(2), can)]).unwrap();
    objects.set_pose(obj(0), &Pose::translation(2.0, 0.0, 0.79));
    objects.set_pose(obj(1), &Pose::translation(2.0, 0.0, 0.89)); // stacked on obj 0
    objects.set_pose(obj(2), &Pose::translation(2.3, 0.0, 0.80)); // upright can on the table
    for i in 0..3 {
        assert_eq!(objects.object_vs_scene(obj(i), &scene), None, "object {i}");
    }
    assert!(!objects.objects_collide(obj(0), obj(1)));
    assert_eq!(objects.object_vs_objects(obj(2)), None);

    objects.set_pose(obj(1), &Pose::translation(2.05, 0.0, 0.79)); // half inside obj 0
    assert!(objects.objects_collide(obj(0), obj(1)));
    assert!(objects.objects_collide(obj(1), obj(0)));
    assert_eq!(objects.object_vs_objects(obj(0)), Some(obj(1)));
    assert!(!objects.objects_collide(obj(0), obj(0)));

    // Absent objects collide with nothing.
    objects.remove(obj(1));
    assert!(!objects.is_present(obj(1)));
    assert!(!objects.objects_collide(obj(0), obj(1)));
}

#[test]
fn cylinder_axis_is_local_z() {
    // A 30 cm can: upright, 1 cm into the table; lying along world x 2 cm above it, clear (if
    // the axis were mixed up, the lying can would reach 10 cm into the table).
    let scene = scene();
    let can = Shape::Cylinder {
        radius: 0.03,
        half_height: 0.15,
    };
    let mut objects = ObjectLayout::new(&[(obj(0), can)]).unwrap();
    objects.set_pose(obj(0), &Pose::translation(2.0, 0.0, 0.74 + 0.15 - 0.01)); // 1 cm into the table
    assert_eq!(objects.object_vs_scene(obj(0), &scene), Some(TABLE()));
    let lying = Pose::from_parts(
        Vector3::new(2.0, 0.0, 0.74 + 0.05).into(),
        UnitQuaternion::from_euler_angles(0.0, FRAC_PI_2, 0.0),
    );
    objects.set_pose(obj(0), &lying); // axis along world x, 2 cm above the table
    assert_eq!(objects.object_vs_scene(obj(0), &scene), None);
    assert!((objects.pose(obj(0)).translation.vector - lying.translation.vector).norm() < 1e-12);
    assert_eq!(objects.shape(obj(0)), can);
}

#[test]
fn filter_only_excludes_other_objects() {
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    let cube = Shape::cuboid(0.1, 0.1, 0.1);
    let mut objects = ObjectLayout::new(&[(obj(0), cube), (obj(1), cube)]).unwrap();
    objects.set_pose(obj(0), &Pose::translation(1.5, 0.0, 1.0));
    objects.set_pose(obj(1), &Pose::translation(3.0, 3.0, 1.0));
    let p = poses(1.0, 0.0, Pose::translation(1.5, 0.0, 1.0)); // hand inside obj 0
    let s = RobotState::new(&g, &p, None).unwrap();
    let link2 = Body::Link {
        robot: RobotId::new(0),
        link: 2,
    };
    assert_eq!(
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::All),
        Some(Contact {
            a: link2,
            b: Body::Movable(obj(0))
        })
    );
    assert_eq!(
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::Only(&[obj(0)]))
            .map(|k| k.b),
        Some(Body::Movable(obj(0)))
    );
    assert_eq!(
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::Only(&[obj(1)])),
        None
    );
    assert_eq!(
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::None),
        None
    );
    objects.remove(obj(0));
    assert_eq!(
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::All),
        None
    );
}

fn grasp(object: MovableId) -> Attachment {
    // A 10 cm cube held 7 cm below the hand's frame: it touches the fingers (gripper links).
    Attachment {
        object,
        shape: Shape::cuboid(0.1, 0.1, 0.1),
        link: 2,
        link_from_object: Pose::translation(0.0, 0.0, -0.07),
    }
}

#[test]
fn held_object_moves_with_its_link() {
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    let held = grasp(obj(0));
    let mut objects = ObjectLayout::new(&[(obj(0), held.shape)]).unwrap();
    // The held object's own layout entry (its pick pose, not yet removed) is never an obstacle.
    objects.set_pose(obj(0), &Pose::translation(1.5, 0.0, 0.93));
    let p = poses(1.0, 0.0, Pose::translation(1.5, 0.0, 1.0));
    let s = RobotState::new(&g, &p, Some(&held)).unwrap();
    assert_eq!(
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::All),
        None
    );
    assert_eq!(
        c.self_collision(&s),
        None,
        "the held cube touches only gripper links"
    );

    // Move only the hand: the cube (bottom 12 cm below the hand frame) goes 5 cm into the table.
    let p = poses(1.0, 0.0, Pose::translation(2.0, 0.0, 0.74 + 0.12 - 0.05));
    let s = RobotState::new(&g, &p, Some(&held)).unwrap();
    let hit = c
        .robot_vs_world(&s, &scene, &objects, ObjectFilter::All)
        .unwrap();
    assert_eq!(
        hit,
        Contact {
            a: Body::Held {
                robot: RobotId::new(0),
                object: obj(0)
            },
            b: Body::Fixed(TABLE())
        }
    );

    // Held resting exactly on the table top, or 1 mm into it (within the resting tolerance
    // objects at rest get), it collides: a held object is part of its robot.
    for sunk in [0.0, 0.001] {
        let p = poses(1.0, 0.0, Pose::translation(2.0, 0.0, 0.74 + 0.12 - sunk));
        let s = RobotState::new(&g, &p, Some(&held)).unwrap();
        let hit = c.robot_vs_world(&s, &scene, &objects, ObjectFilter::All);
        assert_eq!(hit.map(|h| h.b), Some(Body::Fixed(TABLE())), "sunk {sunk}");
    }
    // Half a millimetre above it: free.
    let p = poses(1.0, 0.0, Pose::translation(2.0, 0.0, 0.74 + 0.12 + 0.0005));
    let s = RobotState::new(&g, &p, Some(&held)).unwrap();
    assert_eq!(
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::All),
        None
    );
    // The same cube at rest on the table, or 1 mm into it, does not collide with it.
    let mut resting = ObjectLayout::new(&[(obj(0), held.shape)]).unwrap();
    for sunk in [0.0, 0.001] {
        resting.set_pose(obj(0), &Pose::translation(2.0, 0.0, 0.74 + 0.05 - sunk));
        assert_eq!(resting.object_vs_scene(obj(0), &scene), None, "sunk {sunk}");
        // ... unless asked under the strict rule (a validator's held object), and not when
        // that rule spares the table (its support at a grasp).
        let strict = resting.object_vs_scene_by(obj(0), &scene, |_| crate::Meeting::Touch);
        assert_eq!(strict, Some(TABLE()), "sunk {sunk}");
        let spared = resting.object_vs_scene_by(obj(0), &scene, |f| {
            if f == TABLE() {
                crate::Meeting::Rest
            } else {
                crate::Meeting::Touch
            }
        });
        assert_eq!(spared, None, "sunk {sunk}");
    }
}

#[test]
fn held_object_collides_with_non_gripper_links() {
    let (g, mut c) = (robot(0), Checker::new());
    let held = grasp(obj(0));
    // Hand folded down onto the base: the cube goes into the base box (top at z = 0.3).
    // (Beside the arm, so only the cube reaches the base.)
    let p = poses(1.0, 0.0, Pose::translation(1.15, 0.0, 0.3 + 0.12 - 0.02));
    let s = RobotState::new(&g, &p, Some(&held)).unwrap();
    assert_eq!(
        c.self_collision(&s),
        Some(Contact {
            a: Body::Held {
                robot: RobotId::new(0),
                object: obj(0)
            },
            b: Body::Link {
                robot: RobotId::new(0),
                link: 0
            }
        })
    );
}

#[test]
fn allowed_pairs_are_skipped_in_self_collision() {
    let mut c = Checker::new();
    // Hand beside the upper arm, 1 cm into it: only links 1 and 2 overlap.
    let hand = Pose::translation(1.0, 0.12, 0.7);
    let allowed = robot(0);
    let p = poses(1.0, 0.0, hand);
    let s = RobotState::new(&allowed, &p, None).unwrap();
    assert_eq!(c.self_collision(&s), None);
    assert!(allowed.is_allowed(2, 1));

    let strict = RobotGeometry::new(
        RobotId::new(0),
        (0..4)
            .map(|l| {
                if l == 0 {
                    vec![]
                } else {
                    vec![(Shape::Sphere { radius: 0.05 }, Pose::identity())]
                }
            })
            .collect(),
        &[(2, 3)],
        &[],
    )
    .unwrap();
    // One sphere per link 1..3, links 2 and 3 at the same place (allowed), link 1 5 cm away.
    let p = poses(1.0, 0.0, Pose::translation(1.0, 0.0, 0.65));
    let s = RobotState::new(&strict, &p, None).unwrap();
    let hit = c.self_collision(&s).unwrap();
    assert_eq!(
        (hit.a, hit.b),
        (
            Body::Link {
                robot: RobotId::new(0),
                link: 1
            },
            Body::Link {
                robot: RobotId::new(0),
                link: 2
            }
        )
    );
}

#[test]
fn robot_vs_robot_finds_link_link_held_link_and_held_held_contacts() {
    let (ga, gb, mut c) = (robot(0), robot(1), Checker::new());
    let (ra, rb) = (RobotId::new(0), RobotId::new(1));
    // Far apart: free.
    let pa = poses(0.0, 0.0, Pose::translation(0.3, 0.0, 1.0));
    let pb = poses(3.0, 0.0, Pose::translation(2.7, 0.0, 1.0));
    let a = RobotState::new(&ga, &pa, None).unwrap();
    let b = RobotState::new(&gb, &pb, None).unwrap();
    assert_eq!(c.robot_vs_robot(&a, &b), None);

    // Bases overlapping.
    let pb2 = poses(0.4, 0.0, Pose::translation(0.1, 0.0, 1.0));
    let b2 = RobotState::new(&gb, &pb2, None).unwrap();
    let hit = c.robot_vs_robot(&a, &b2).unwrap();
    assert_eq!(hit.a, Body::Link { robot: ra, link: 0 });
    assert!(matches!(hit.b, Body::Link { robot, .. } if robot == rb));

    // Hands 7 cm apart at the same height: the hands are clear of each other, but the 10 cm
    // cubes they hold overlap by 3 cm.
    let (ha, hb) = (grasp(obj(0)), grasp(obj(1)));
    let pa = poses(0.0, 0.0, Pose::translation(1.4, 0.0, 1.0));
    let pb = poses(3.0, 0.0, Pose::translation(1.47, 0.0, 1.0));
    let a = RobotState::new(&ga, &pa, Some(&ha)).unwrap();
    let b = RobotState::new(&gb, &pb, Some(&hb)).unwrap();
    assert_eq!(
        c.robot_vs_robot(&a, &b),
        Some(Contact {
            a: Body::Held {
                robot: ra,
                object: obj(0)
            },
            b: Body::Held {
                robot: rb,
                object: obj(1)
            }
        })
    );
    // Held by a, hitting b's hand.
    let pb = poses(3.0, 0.0, Pose::translation(1.4, 0.05, 0.90));
    let b = RobotState::new(&gb, &pb, None).unwrap();
    let hit = c.robot_vs_robot(&a, &b).unwrap();
    assert_eq!(
        hit.a,
        Body::Held {
            robot: ra,
            object: obj(0)
        }
    );
    assert!(matches!(hit.b, Body::Link { robot, link: 2 | 3 } if robot == rb));
    // And the other way round: b's held cube hits a's hand.
    let a2 = RobotState::new(&ga, &pa, None).unwrap();
    let pb = poses(3.0, 0.0, Pose::translation(1.4, 0.05, 1.09));
    let b = RobotState::new(&gb, &pb, Some(&hb)).unwrap();
    let hit = c.robot_vs_robot(&a2, &b).unwrap();
    assert!(matches!(hit.a, Body::Link { robot, link: 2 | 3 } if robot == ra));
    assert_eq!(
        hit.b,
        Body::Held {
            robot: rb,
            object: obj(1)
        }
    );
}

#[test]
fn non_finite_link_pose_is_never_free() {
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    let mut p = poses(1.0, 0.0, Pose::translation(1.5, 0.0, 1.0));
    p[1].translation.vector.x = f64::NAN;
    let s = RobotState::new(&g, &p, None).unwrap();
    let link1 = Body::Link {
        robot: RobotId::new(0),
        link: 1,
    };
    assert_eq!(
        c.robot_vs_world(&s, &scene, &no_objects(), ObjectFilter::All),
        Some(Contact { a: link1, b: link1 })
    );
    assert!(c.self_collision(&s).is_some());
}

#[test]
fn construction_errors_name_the_item() {
    let bad = StaticScene::new(&[(fixed(3), Shape::cuboid(1.0, -1.0, 1.0), Pose::identity())])
        .unwrap_err();
    assert_eq!(
        bad,
        GeomError::InvalidShape {
            item: "fixed#3".into(),
            field: "half_extents.y"
        }
    );
    assert!(bad.to_string().contains("fixed#3"));

    let err =
        RobotGeometry::new(RobotId::new(1), vec![vec![], vec![]], &[(0, 2)], &[]).unwrap_err();
    assert!(
        matches!(
            err,
            GeomError::LinkOutOfRange {
                link: 2,
                link_count: 2,
                ..
            }
        ),
        "{err}"
    );
    let err = RobotGeometry::new(RobotId::new(1), vec![vec![]], &[], &[1]).unwrap_err();
    assert!(err.to_string().contains("gripper link"), "{err}");
    let err = RobotGeometry::new(
        RobotId::new(1),
        vec![vec![(Shape::Sphere { radius: 0.0 }, Pose::identity())]],
        &[],
        &[],
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("robot#1 link 0 primitive 0"),
        "{err}"
    );

    let cube = Shape::cuboid(0.1, 0.1, 0.1);
    assert!(matches!(
        ObjectLayout::new(&[(obj(1), cube), (obj(1), cube)]),
        Err(GeomError::DuplicateId { .. })
    ));

    let g = robot(0);
    let p = [Pose::identity(); 3];
    assert!(matches!(
        RobotState::new(&g, &p, None),
        Err(GeomError::LinkCountMismatch {
            given: 3,
            link_count: 4,
            ..
        })
    ));
    let p = [Pose::identity(); 4];
    let bad_grasp = Attachment {
        link: 7,
        ..grasp(obj(0))
    };
    assert!(matches!(
        RobotState::new(&g, &p, Some(&bad_grasp)),
        Err(GeomError::LinkOutOfRange { link: 7, .. })
    ));
}

#[test]
fn bisection_order_visits_every_index_once_midpoint_first() {
    for n in 0..300 {
        let order: Vec<usize> = BisectionOrder::new(n).collect();
        assert_eq!(order.len(), n);
        let mut seen = vec![false; n + 1];
        for &k in &order {
            assert!((1..=n).contains(&k), "n = {n}: index {k} out of range");
            assert!(!seen[k], "n = {n}: index {k} twice");
            seen[k] = true;
        }
        if n > 0 {
            assert_eq!(
                order[0],
                n.div_ceil(2),
                "n = {n}: midpoint first (index (n + 1) / 2)"
            );
        }
        if n >= 3 {
            // Then the two quarter points, one in each half.
            let mid = order[0];
            assert!(
                order[1] < mid && order[2] > mid,
                "n = {n}: {:?}",
                &order[..3]
            );
        }
    }
    assert_eq!(
        BisectionOrder::new(15).collect::<Vec<_>>(),
        [8, 4, 12, 2, 6, 10, 14, 1, 3, 5, 7, 9, 11, 13, 15]
    );
    assert_eq!(BisectionOrder::new(5).len(), 5);
}

#[test]
fn edge_sample_counts() {
    assert_eq!(edge_sample_count(1.0, 0.1), 9);
    assert_eq!(edge_sample_count(1.05, 0.1), 10);
    assert_eq!(edge_sample_count(0.05, 0.1), 0);
    assert_eq!(edge_sample_count(0.0, 0.1), 0);
    assert!(
        edge_sample_count(1.0, 0.0) > 0,
        "a bad resolution must not leave the edge unchecked"
    );
    assert!(matches!(
        try_edge_sample_count(1.0, -0.1),
        Err(GeomError::InvalidResolution { .. })
    ));
    assert_eq!(try_edge_sample_count(2.0, 0.5), Ok(3));
}

#[test]
fn check_edge_finds_a_collision_in_the_middle_of_an_edge_first() {
    // A hand moving along x through the table's edge region: free at both ends, blocked near t = 0.5.
    let (scene, g, mut c) = (scene(), robot(0), Checker::new());
    let objects = no_objects();
    // The diagonal crosses the table top (x ∈ [1.4, 2.6], y ∈ [-0.4, 0.4]) for t ∈ [0.2, 0.8].
    let start = Vector3::new(1.0, -1.0, 0.72);
    let end = Vector3::new(3.0, 1.0, 0.72);
    let n = edge_sample_count((end - start).norm(), 0.01);
    let mut calls = 0;
    let hit = check_edge(n, |t| {
        calls += 1;
        let h = start + (end - start) * t;
        let p = poses(-1.0, 0.0, Pose::translation(h.x, h.y, h.z));
        let s = RobotState::new(&g, &p, None).ok()?;
        c.robot_vs_world(&s, &scene, &objects, ObjectFilter::All)
    });
    let (t, contact) = hit.unwrap();
    assert_eq!(contact.b, Body::Fixed(TABLE()));
    assert!((t - 0.5).abs() < 0.01, "midpoint first, got t = {t}");
    assert_eq!(calls, 1);
    // A free edge checks every sample.
    let mut calls = 0;
    assert_eq!(
        check_edge(n, |_| {
            calls += 1;
            None
        }),
        None
    );
    assert_eq!(calls, n);
}

#[test]
fn sphere_bounds_contain_every_primitive_and_the_held_object() {
    // Off-centre primitives of every kind on two links, at many poses.
    let at = |x, y, z, roll| {
        Pose::from_parts(
            nalgebra::Translation3::new(x, y, z),
            UnitQuaternion::from_euler_angles(roll, 0.3, -0.2),
        )
    };
    let geometry = RobotGeometry::new(
        RobotId::new(0),
        vec![
            vec![
                (Shape::cuboid(0.6, 0.4, 0.2), at(0.3, -0.1, 0.1, 0.0)),
                (
                    Shape::Capsule {
                        radius: 0.05,
                        half_height: 0.2,
                    },
                    at(-0.2, 0.2, 0.5, 1.0),
                ),
            ],
            vec![],
            vec![(
                Shape::Cylinder {
                    radius: 0.04,
                    half_height: 0.1,
                },
                at(0.0, 0.0, 0.1, 0.5),
            )],
        ],
        &[],
        &[2],
    )
    .unwrap();
    let held = Attachment {
        object: obj(0),
        shape: Shape::cuboid(0.07, 0.05, 0.15),
        link: 2,
        link_from_object: at(0.0, 0.02, 0.1, 0.7),
    };
    for k in 0..50 {
        let f = f64::from(k);
        let poses = [
            at(f * 0.1, -f * 0.05, 0.2, f),
            Pose::identity(),
            at(1.0, f * 0.03, 0.8, -f),
        ];
        let state = RobotState::new(&geometry, &poses, Some(&held)).unwrap();
        // Every primitive's exact world AABB lies inside its link's box (what the queries cull
        // links by, before placing their primitives), and every box inside the robot's.
        let mut placed = crate::placed::Placed::default();
        assert!(placed.load(&state).is_none());
        let within = |inner: &parry3d::bounding_volume::Aabb,
                      outer: &parry3d::bounding_volume::Aabb| {
            (0..3).all(|i| inner.mins[i] >= outer.mins[i] && inner.maxs[i] <= outer.maxs[i])
        };
        for (link, (range, pose)) in geometry.link_prims.iter().zip(&poses).enumerate() {
            for p in &geometry.prims[range.clone()] {
                let world = crate::convert::to_parry(pose) * p.local;
                let aabb = p.prim.aabb(&world);
                assert!(within(&aabb, &placed.bounds[link]), "pose {k} link {link}");
                assert!(
                    within(&placed.bounds[link], &placed.aabb),
                    "pose {k} link {link}"
                );
            }
        }
        let held_box = placed.held.expect("the held object is placed").aabb;
        assert!(within(&held_box, &placed.aabb), "pose {k}: held object");
        // Link by link (robot_vs_robot culls pairs of these): every corner of a primitive's
        // box in its link's frame lies inside the link's world sphere; the held object's
        // corners inside the last sphere.
        let spheres = crate::checker::world_spheres(&state).expect("finite poses");
        let mut next = spheres.iter();
        let inside = |(c, r): &([f64; 3], f64), p: nalgebra::Point3<f64>| {
            (0..3).map(|i| (p[i] - c[i]).powi(2)).sum::<f64>().sqrt() <= r + 1e-9
        };
        for (range, pose) in geometry.link_prims.iter().zip(&poses) {
            if range.is_empty() {
                continue;
            }
            let sphere = next.next().expect("a sphere per link with primitives");
            for p in &geometry.prims[range.clone()] {
                let local = p.prim.aabb(&p.local);
                for corner in 0..8 {
                    let pick = |b: usize, i: usize| {
                        f64::from(if corner >> b & 1 == 1 {
                            local.maxs[i]
                        } else {
                            local.mins[i]
                        })
                    };
                    let q = nalgebra::Point3::new(pick(0, 0), pick(1, 1), pick(2, 2));
                    assert!(inside(sphere, pose * q), "pose {k}: link corner {corner}");
                }
            }
        }
        let held_sphere = next.next().expect("the held object's sphere");
        assert!(next.next().is_none());
        let object = poses[2] * held.link_from_object;
        for corner in 0..8 {
            let sign = |b: usize| if corner >> b & 1 == 1 { 1.0 } else { -1.0 };
            let local = nalgebra::Point3::new(0.035 * sign(0), 0.025 * sign(1), 0.075 * sign(2));
            assert!(
                inside(held_sphere, object * local),
                "pose {k}: held corner {corner}"
            );
        }
        for corner in 0..8 {
            let sign = |b: usize| if corner >> b & 1 == 1 { 1.0 } else { -1.0 };
            let local = nalgebra::Point3::new(0.035 * sign(0), 0.025 * sign(1), 0.075 * sign(2));
            let p = object * local;
            for i in 0..3 {
                assert!(
                    f64::from(held_box.mins[i]) <= p[i] + 1e-6
                        && p[i] - 1e-6 <= f64::from(held_box.maxs[i]),
                    "pose {k}: held corner {corner}"
                );
            }
        }
    }
}

#[test]
fn a_reused_checker_answers_like_a_fresh_one() {
    // The checker skips re-placing a robot whose state it placed last: the verdicts must not
    // depend on what it was asked before.
    let geometry = RobotGeometry::new(
        RobotId::new(0),
        vec![vec![(Shape::Sphere { radius: 0.2 }, Pose::identity())]],
        &[],
        &[],
    )
    .unwrap();
    let scene = scene();
    let objects = ObjectLayout::new(&[]).unwrap();
    let mut reused = Checker::new();
    for k in 0..40 {
        let x = 1.0 + 0.05 * f64::from(k % 20);
        let poses = [Pose::translation(x, 0.0, 0.8)];
        let state = RobotState::new(&geometry, &poses, None).unwrap();
        for _ in 0..2 {
            let fresh = Checker::new().robot_vs_world(&state, &scene, &objects, ObjectFilter::All);
            let again = reused.robot_vs_world(&state, &scene, &objects, ObjectFilter::All);
            assert_eq!(fresh.is_some(), again.is_some(), "x = {x}");
        }
    }
}

/// The queries place a link's primitives only when its box meets something (crate::placed).
/// Against a brute-force reference that places every primitive and tests every pair, with the
/// same collision rules, they must give the same verdict and report a contact the reference
/// also finds, over many random robots, poses and scenes.
#[test]
fn lazy_placement_answers_like_testing_every_pair() {
    use crate::convert::intersects;
    use parry3d::math::Pose as PPose;

    // A deterministic stream (no rand dependency in geom).
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let pose = |spread: f64, next: &mut dyn FnMut() -> f64| {
        Pose::from_parts(
            nalgebra::Translation3::new(
                spread * (next() - 0.5),
                spread * (next() - 0.5),
                spread * next(),
            ),
            UnitQuaternion::from_euler_angles(6.0 * next(), 6.0 * next(), 6.0 * next()),
        )
    };
    let shape = |next: &mut dyn FnMut() -> f64| match (next() * 4.0) as u32 {
        0 => Shape::cuboid(
            0.05 + 0.3 * next(),
            0.05 + 0.3 * next(),
            0.05 + 0.3 * next(),
        ),
        1 => Shape::Sphere {
            radius: 0.03 + 0.15 * next(),
        },
        2 => Shape::Capsule {
            radius: 0.03 + 0.1 * next(),
            half_height: 0.05 + 0.2 * next(),
        },
        _ => Shape::Cylinder {
            radius: 0.03 + 0.1 * next(),
            half_height: 0.05 + 0.2 * next(),
        },
    };
    let (mut hits, mut cases) = ([0usize; 3], 0usize);
    for round in 0..60 {
        let fixed_items: Vec<(FixedId, Shape, Pose)> = (0..6)
            .map(|i| (fixed(i), shape(&mut next), pose(3.0, &mut next)))
            .collect();
        let scene = StaticScene::new(&fixed_items).unwrap();
        let object_shapes: Vec<(MovableId, Shape)> =
            (0..3).map(|i| (obj(i), shape(&mut next))).collect();
        let mut objects = ObjectLayout::new(&object_shapes).unwrap();
        for i in 0..3 {
            objects.set_pose(obj(i), &pose(3.0, &mut next));
        }
        let robot = |id: usize, next: &mut dyn FnMut() -> f64| {
            // Five links, one without primitives; adjacent links allowed to touch.
            let links: Vec<Vec<(Shape, Pose)>> = (0..5)
                .map(|l| {
                    let count = if l == 2 {
                        0
                    } else {
                        1 + (next() * 3.0) as usize
                    };
                    (0..count).map(|_| (shape(next), pose(0.4, next))).collect()
                })
                .collect();
            RobotGeometry::new(RobotId::new(id), links, &[(0, 1), (3, 4)], &[4]).unwrap()
        };
        let (ga, gb) = (robot(0, &mut next), robot(1, &mut next));
        let held = Attachment {
            object: obj(0),
            shape: shape(&mut next),
            link: 4,
            link_from_object: pose(0.3, &mut next),
        };
        for _ in 0..40 {
            cases += 1;
            // A robot's links lie near each other, around a random place.
            let links = |next: &mut dyn FnMut() -> f64| -> Vec<Pose> {
                let centre = pose(3.0, next).translation.vector;
                (0..5)
                    .map(|_| {
                        let mut p = pose(0.8, next);
                        p.translation.vector += centre;
                        p
                    })
                    .collect()
            };
            let poses_a = links(&mut next);
            let poses_b = links(&mut next);
            let (ha, hb) = (
                (next() < 0.5).then_some(&held),
                (next() < 0.3).then_some(&held),
            );
            let sa = RobotState::new(&ga, &poses_a, ha).unwrap();
            let sb = RobotState::new(&gb, &poses_b, hb).unwrap();
            // The reference: every primitive placed, every pair tested.
            let placed =
                |g: &RobotGeometry, poses: &[Pose]| -> Vec<(usize, PPose, crate::convert::Prim)> {
                    let mut out = Vec::new();
                    for (link, (range, p)) in g.link_prims.iter().zip(poses).enumerate() {
                        for lp in &g.prims[range.clone()] {
                            out.push((link, crate::convert::to_parry(p) * lp.local, lp.prim));
                        }
                    }
                    out
                };
            let held_of = |h: Option<&Attachment>, poses: &[Pose]| {
                h.map(|h| {
                    let lp = crate::convert::LocalPrim::build(
                        &h.shape,
                        crate::convert::to_parry(&(poses[h.link] * h.link_from_object)),
                    );
                    (lp.local, lp.prim)
                })
            };
            let (pa, pb) = (placed(&ga, &poses_a), placed(&gb, &poses_b));
            let (wa, wb) = (held_of(ha, &poses_a), held_of(hb, &poses_b));
            let fixed_prims: Vec<_> = (0..scene.len() as u32).map(|i| *scene.prim(i)).collect();
            let world_ref = pa.iter().any(|(_, p, s)| {
                fixed_prims
                    .iter()
                    .any(|f| intersects(p, s, &f.pose, &f.prim))
                    || objects.present().any(|(id, o)| {
                        Some(id) != ha.map(|h| h.object) && intersects(p, s, &o.world, &o.prim.prim)
                    })
            }) || wa.is_some_and(|(p, s)| {
                // A held object is part of its robot: any touch collides.
                fixed_prims
                    .iter()
                    .any(|f| intersects(&p, &s, &f.pose, &f.prim))
                    || objects.present().any(|(id, o)| {
                        id != held.object && intersects(&p, &s, &o.world, &o.prim.prim)
                    })
            });
            let self_ref = pa.iter().enumerate().any(|(i, (li, p, s))| {
                pa[i + 1..].iter().any(|(lj, q, t)| {
                    li != lj && !ga.is_allowed(*li, *lj) && intersects(p, s, q, t)
                })
            }) || wa.is_some_and(|(p, s)| {
                pa.iter().any(|(l, q, t)| {
                    *l != held.link && !ga.is_gripper(*l) && intersects(&p, &s, q, t)
                })
            });
            let pair_ref = pa
                .iter()
                .any(|(_, p, s)| pb.iter().any(|(_, q, t)| intersects(p, s, q, t)))
                || wa.is_some_and(|(p, s)| pb.iter().any(|(_, q, t)| intersects(&p, &s, q, t)))
                || wb.is_some_and(|(p, s)| pa.iter().any(|(_, q, t)| intersects(q, t, &p, &s)))
                || wa
                    .zip(wb)
                    .is_some_and(|((p, s), (q, t))| intersects(&p, &s, &q, &t));
            let mut checker = Checker::new();
            let world = checker.robot_vs_world(&sa, &scene, &objects, ObjectFilter::All);
            let selfc = checker.self_collision(&sa);
            let pair = checker.robot_vs_robot(&sa, &sb);
            assert_eq!(world.is_some(), world_ref, "round {round}: robot vs world");
            assert_eq!(selfc.is_some(), self_ref, "round {round}: self-collision");
            assert_eq!(pair.is_some(), pair_ref, "round {round}: robot vs robot");
            for (k, hit) in [world_ref, self_ref, pair_ref].into_iter().enumerate() {
                hits[k] += usize::from(hit);
            }
        }
    }
    // The random cases exercise both verdicts of every query.
    for (k, h) in hits.iter().enumerate() {
        assert!(
            *h > cases / 20 && *h < cases - cases / 20,
            "query {k}: {h} hits of {cases}"
        );
    }
}

/// The planning clearance (0.3 mm): a link 0.2 mm above the table or a box collides for a
/// planner's checker and is free by the exact rule; 0.4 mm above, free for both; a held box 0.1 mm above
/// the table is free for both (held objects keep the exact rule: they are put down just
/// above their support).
#[test]
fn a_planning_checker_keeps_links_its_clearance_from_fixed_and_movable_objects() {
    let scene = scene();
    let g = robot(0);
    let table_top = 0.74;
    let hand_over = |z: f64| poses(0.0, 0.0, Pose::translation(2.0, 0.0, z));
    // The finger is the lowest link: its bottom 0.06 below the hand's frame.
    let free =
        |c: &mut Checker, p: &[Pose; 4], objects: &ObjectLayout, held: Option<&Attachment>| {
            let s = RobotState::new(&g, p, held).unwrap();
            c.robot_vs_world(&s, &scene, objects, ObjectFilter::All)
        };
    let (mut exact, mut planning) = (Checker::new(), Checker::planning());
    assert_eq!(planning.clearance(), PLANNING_CLEARANCE);
    let near = hand_over(table_top + 0.06 + 0.0002);
    let clear = hand_over(table_top + 0.06 + 0.0004);
    assert_eq!(free(&mut exact, &near, &no_objects(), None), None);
    assert_eq!(
        free(&mut planning, &near, &no_objects(), None).map(|c| c.b),
        Some(Body::Fixed(TABLE()))
    );
    assert_eq!(free(&mut planning, &clear, &no_objects(), None), None);

    // The same above a 10 cm box standing on the floor at (0, 3).
    let mut objects = ObjectLayout::new(&[(obj(0), Shape::cuboid(0.1, 0.1, 0.1))]).unwrap();
    objects.set_pose(obj(0), &Pose::translation(0.0, 3.0, 0.05));
    let over_box = |z: f64| poses(0.0, 0.0, Pose::translation(0.0, 3.0, z));
    let near = over_box(0.1 + 0.06 + 0.0002);
    assert_eq!(free(&mut exact, &near, &objects, None), None);
    assert_eq!(
        free(&mut planning, &near, &objects, None).map(|c| c.b),
        Some(Body::Movable(obj(0)))
    );
    let mut touched = Vec::new();
    let s = RobotState::new(&g, &near, None).unwrap();
    assert!(planning.objects_touched(&s, &objects, ObjectFilter::All, &mut touched));
    assert_eq!(touched, vec![obj(0)]);
    assert_eq!(
        free(
            &mut planning,
            &over_box(0.1 + 0.06 + 0.0004),
            &objects,
            None
        ),
        None
    );

    // A held cube (7 cm below the hand, 10 cm tall) 0.1 mm above the table, then 0.1 mm into it.
    let held = grasp(obj(1));
    let holding = hand_over(table_top + 0.07 + 0.05 + 0.0001);
    assert_eq!(
        free(&mut planning, &holding, &no_objects(), Some(&held)),
        None
    );
    assert!(
        free(
            &mut planning,
            &hand_over(table_top + 0.07 + 0.05 - 0.0001),
            &no_objects(),
            Some(&held)
        )
        .is_some()
    );
}
