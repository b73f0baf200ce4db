//! Toy-world tests: a point in the unit square among boxes, and the base space's yaw wrap.

#![allow(clippy::unwrap_used)] // tests may unwrap

use crate::*;
use hcsp_core::{BaseLimits, BasePose};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::cell::Cell;
use std::f64::consts::PI;
use std::time::Instant;

type Toy = Roadmap<JointSpace<2>, 2>;

fn square() -> JointSpace<2> {
    JointSpace::new([0.0, 0.0], [1.0, 1.0], 0.01)
}

/// Axis-aligned boxes `[x0, y0, x1, y1]`.
fn in_boxes(q: &[f64; 2], boxes: &[[f64; 4]]) -> bool {
    boxes
        .iter()
        .any(|b| (b[0]..=b[2]).contains(&q[0]) && (b[1]..=b[3]).contains(&q[1]))
}

/// The wall x ∈ [0.45, 0.55], y ≤ 0.8.
const WALL: [[f64; 4]; 1] = [[0.45, 0.0, 0.55, 0.8]];

/// A ring of four boxes enclosing the goal (0.8, 0.8): free inside, unreachable.
const RING: [[f64; 4]; 4] = [
    [0.7, 0.7, 0.9, 0.72],
    [0.7, 0.88, 0.9, 0.9],
    [0.7, 0.7, 0.72, 0.9],
    [0.88, 0.7, 0.9, 0.9],
];

fn wall_free(q: &[f64; 2]) -> bool {
    !in_boxes(q, &WALL)
}

fn solve_wall(seed: u64, params: Params) -> (Toy, Path) {
    let mut free = wall_free;
    let mut map = Toy::new(square(), [0.1, 0.1], [0.9, 0.1], params, &mut free).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let path = map
        .solve(&mut free, &mut rng, Limits::samples(5_000))
        .unwrap();
    (map, path)
}

/// Every point of every path edge, sampled at a tenth of the resolution, is free.
fn assert_path_free(map: &Toy, path: &Path, free: impl Fn(&[f64; 2]) -> bool) {
    assert_eq!(path.edges.len() + 1, path.vertices.len());
    for (i, &e) in path.edges.iter().enumerate() {
        assert_eq!(map.edge(e).state, EdgeState::Free);
        let (a, b) = (
            *map.config(path.vertices[i]),
            *map.config(path.vertices[i + 1]),
        );
        let ends = map.endpoints(e).unwrap();
        assert!(
            ends == (path.vertices[i], path.vertices[i + 1])
                || ends == (path.vertices[i + 1], path.vertices[i])
        );
        for k in 0..=1000 {
            let t = k as f64 / 1000.0;
            let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            assert!(free(&q), "edge {i} passes through {q:?}");
        }
    }
}

#[test]
fn start_and_goal_connect_around_a_wall() {
    let (map, path) = solve_wall(1, Params::default());
    assert_eq!(path.vertices.first(), Some(&map.start()));
    assert_eq!(path.vertices.last(), Some(&map.goal()));
    assert_path_free(&map, &path, wall_free);
    // Around the wall's top (0.5, 0.8): at least twice the distance to it from each side.
    let detour = 2.0 * (0.4f64.hypot(0.7));
    assert!(path.cost >= detour - 1e-9, "cost {}", path.cost);
    let sum: f64 = path.edges.iter().map(|&e| map.edge(e).length).sum();
    assert!((sum - path.cost).abs() < 1e-9);
    // The path passes above the wall.
    assert!(map.configs(&path).iter().any(|q| q[1] > 0.8));
}

#[test]
fn fixed_degree_and_prm_star_both_solve() {
    for degree in [Degree::Fixed(4), Degree::Fixed(15), Degree::PrmStar] {
        let (map, path) = solve_wall(
            3,
            Params {
                degree,
                ..Params::default()
            },
        );
        assert_path_free(&map, &path, wall_free);
    }
}

#[test]
fn prm_star_degree_grows_with_the_roadmap() {
    let mut free = |_: &[f64; 2]| true;
    let params = Params {
        degree: Degree::PrmStar,
        ..Params::default()
    };
    let mut map = Toy::new(square(), [0.1, 0.1], [0.9, 0.9], params, &mut free).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    map.grow(1000, &mut free, &mut rng);
    // The last vertex connected to ⌈e · 1.5 · ln 1002⌉ = 29 older vertices.
    let last = VertexId::new(map.vertex_count() - 1);
    let newer_or_older = map.neighbors(last).count();
    assert_eq!(newer_or_older, 29);
}

#[test]
fn unreachable_goal_exhausts_the_sample_budget() {
    let mut free = |q: &[f64; 2]| !in_boxes(q, &RING);
    let mut map = Toy::new(
        square(),
        [0.1, 0.1],
        [0.8, 0.8],
        Params::default(),
        &mut free,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let err = map
        .solve(&mut free, &mut rng, Limits::samples(300))
        .unwrap_err();
    match err {
        PrmError::BudgetExhausted {
            budget, samples, ..
        } => {
            assert_eq!(budget, Budget::Samples);
            assert_eq!(samples, 300);
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().contains("sample budget"), "{err}");
    // The roadmap is kept: more budget continues from where it stopped.
    assert!(map.vertex_count() > 200);
    let err = map
        .solve(&mut free, &mut rng, Limits::samples(400))
        .unwrap_err();
    assert!(matches!(
        err,
        PrmError::BudgetExhausted { samples: 400, .. }
    ));
}

#[test]
fn a_past_deadline_exhausts_the_time_budget() {
    let mut free = |q: &[f64; 2]| !in_boxes(q, &RING);
    let mut map = Toy::new(
        square(),
        [0.1, 0.1],
        [0.8, 0.8],
        Params::default(),
        &mut free,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let limits = Limits {
        max_samples: usize::MAX,
        deadline: hcsp_core::Deadline::at(Instant::now()),
    };
    let err = map.solve(&mut free, &mut rng, limits).unwrap_err();
    assert!(
        matches!(
            err,
            PrmError::BudgetExhausted {
                budget: Budget::Time,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn bad_start_or_goal_is_refused() {
    let mut free = wall_free;
    let params = Params::default();
    let err = Toy::new(square(), [0.5, 0.5], [0.9, 0.1], params, &mut free).unwrap_err();
    assert!(matches!(
        err,
        PrmError::InvalidStart {
            why: "in collision",
            ..
        }
    ));
    let err = Toy::new(square(), [0.1, 0.1], [1.5, 0.1], params, &mut free).unwrap_err();
    assert!(matches!(
        err,
        PrmError::InvalidGoal {
            why: "outside the limits",
            ..
        }
    ));
    assert!(
        err.to_string().contains("goal configuration [1.5, 0.1]"),
        "{err}"
    );
}

#[test]
fn same_seed_same_roadmap_and_path() {
    let (a, pa) = solve_wall(9, Params::default());
    let (b, pb) = solve_wall(9, Params::default());
    assert_eq!(pa, pb);
    assert_eq!(a.vertex_count(), b.vertex_count());
    assert_eq!(a.edge_count(), b.edge_count());
    for v in 0..a.vertex_count() {
        let v = VertexId::new(v);
        assert_eq!(a.config(v), b.config(v));
        let na: Vec<_> = a.neighbors(v).collect();
        let nb: Vec<_> = b.neighbors(v).collect();
        assert_eq!(na, nb);
    }
    for e in 0..a.edge_count() {
        let e = EdgeId::new(e);
        assert_eq!(a.edge(e), b.edge(e));
    }
    assert_eq!(a.counters(), b.counters());
    let (c, _) = solve_wall(10, Params::default());
    assert_ne!(a.config(VertexId::new(2)), c.config(VertexId::new(2)));
}

#[test]
fn lazy_validation_checks_only_candidate_path_edges() {
    // Without obstacles the first candidate is the direct start–goal edge: one edge check,
    // however large the roadmap already is.
    let calls = Cell::new(0u64);
    let mut free = |_: &[f64; 2]| {
        calls.set(calls.get() + 1);
        true
    };
    let mut map = Toy::new(
        square(),
        [0.1, 0.1],
        [0.9, 0.9],
        Params::default(),
        &mut free,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    map.grow(300, &mut free, &mut rng);
    assert_eq!(map.counters().edge_checks, 0, "growing checks no edge");
    assert_eq!(calls.get(), 302, "only the vertices were checked");
    assert!(map.edge_count() > 2_000);
    let path = map
        .solve(&mut free, &mut rng, Limits::samples(300))
        .unwrap();
    assert_eq!(path.vertices, [map.start(), map.goal()]);
    let c = map.counters();
    assert_eq!(c.edge_checks, 1);
    // The 1.13 m diagonal at 0.01 per coordinate: 80 steps, 79 interior points.
    assert_eq!(calls.get(), 302 + 79);
    assert_eq!(c.config_checks, calls.get());
    let unknown = (0..map.edge_count())
        .filter(|&e| map.edge(EdgeId::new(e)).state == EdgeState::Unknown)
        .count();
    assert_eq!(unknown, map.edge_count() - 1);
}

#[test]
fn edge_verdicts_are_cached() {
    let calls = Cell::new(0u64);
    let mut free = |q: &[f64; 2]| {
        calls.set(calls.get() + 1);
        wall_free(q)
    };
    let mut map = Toy::new(
        square(),
        [0.1, 0.1],
        [0.9, 0.1],
        Params::default(),
        &mut free,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    // A dense roadmap first, so that most of its edges are never needed.
    map.grow(500, &mut free, &mut rng);
    let path = map
        .solve(&mut free, &mut rng, Limits::samples(5_000))
        .unwrap();
    let c = map.counters();
    // The direct edge start–goal crosses the wall and was found blocked.
    let direct = map
        .neighbors(map.goal())
        .find(|&(u, _)| u == map.start())
        .map(|(_, e)| e)
        .unwrap();
    assert_eq!(map.edge(direct).state, EdgeState::Blocked);
    // Checked edges = free + blocked ones; each validated once.
    let (mut free_n, mut blocked_n) = (0, 0);
    for e in 0..map.edge_count() {
        match map.edge(EdgeId::new(e)).state {
            EdgeState::Free => free_n += 1,
            EdgeState::Blocked => blocked_n += 1,
            EdgeState::Unknown => {}
        }
    }
    assert_eq!(c.edge_checks, free_n + blocked_n);
    assert_eq!(c.blocked_edges, blocked_n);
    assert!(c.edge_checks < map.edge_count() as u64 / 4, "{c:?}");
    // Asking again costs nothing.
    let before = calls.get();
    for &e in &path.edges {
        assert!(map.check_edge(e, &mut free));
    }
    assert!(!map.check_edge(direct, &mut free));
    assert_eq!(calls.get(), before);
    assert_eq!(map.counters().edge_checks, c.edge_checks);
}

#[test]
fn astar_agrees_with_petgraph_dijkstra() {
    let mut free = wall_free;
    let mut map = Toy::new(
        square(),
        [0.1, 0.1],
        [0.9, 0.1],
        Params::default(),
        &mut free,
    )
    .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    map.grow(400, &mut free, &mut rng);
    let (start, goal) = (map.start(), map.goal());
    let ours = map.shortest_path(start, goal).unwrap();
    let theirs = petgraph::algo::dijkstra(map.graph(), start, Some(goal), |e| e.weight().length);
    assert!((ours.cost - theirs[&goal]).abs() < 1e-9);
    let mut costs = Vec::new();
    map.costs_to(goal, &mut costs);
    assert!((costs[start.index()] - ours.cost).abs() < 1e-9);
    assert_eq!(costs[goal.index()], 0.0);
    let all = petgraph::algo::dijkstra(map.graph(), goal, None, |e| e.weight().length);
    for (v, c) in &all {
        assert!((costs[v.index()] - c).abs() < 1e-9);
    }
}

#[test]
fn shortcut_stays_on_the_roadmap_and_is_not_longer() {
    let (mut map, path) = solve_wall(11, Params::default());
    let mut free = wall_free;
    let edges_before = map.edge_count();
    let short = map.shortcut(&path, &mut free);
    assert!(short.cost <= path.cost + 1e-12);
    assert_eq!(short.vertices.first(), path.vertices.first());
    assert_eq!(short.vertices.last(), path.vertices.last());
    assert!(short.vertices.iter().all(|v| path.vertices.contains(v)));
    assert_path_free(&map, &short, wall_free);
    assert!(map.edge_count() >= edges_before);
    // A shortest path on the roadmap now costs at most the shortcut path.
    let again = map.shortest_path(map.start(), map.goal()).unwrap();
    assert!(again.cost <= short.cost + 1e-12);
}

fn base_space() -> BaseSpace {
    BaseSpace::new(BaseLimits {
        x: [-1.0, 1.0],
        y: [-1.0, 1.0],
    })
}

#[test]
fn base_metric_and_interpolation_take_yaw_the_short_way() {
    let s = base_space();
    let a = BasePose::new(0.0, 0.0, 3.0);
    let b = BasePose::new(0.0, 0.0, -3.0);
    // 2π − 6 ≈ 0.283 rad apart, not 6.
    let d = s.distance(&a, &b);
    assert!((d - YAW_WEIGHT * (2.0 * PI - 6.0)).abs() < 1e-12, "{d}");
    assert!((s.distance(&b, &a) - d).abs() < 1e-15);
    // Halfway is ±π, not 0.
    let mid = s.interpolate(&a, &b, 0.5);
    assert!((mid.yaw.abs() - PI).abs() < 1e-12, "{mid:?}");
    // Every interpolated yaw stays within the short arc (|yaw| ≥ 3).
    for k in 0..=100 {
        let q = s.interpolate(&a, &b, k as f64 / 100.0);
        assert!(q.yaw.abs() >= 3.0 - 1e-12, "{q:?}");
    }
    assert_eq!(s.interpolate(&a, &b, 0.0), a);
    assert!((s.interpolate(&a, &b, 1.0).yaw - b.yaw).abs() < 1e-12);
    // 0.283 rad at 0.02 rad: 15 steps, 14 interior points.
    assert_eq!(s.interior_samples(&a, &b), 14);
    // The embedding puts the two poses close together as well.
    let (ea, eb) = (s.embed(&a), s.embed(&b));
    let chord: f64 = ea
        .iter()
        .zip(&eb)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt();
    assert!(chord <= d && chord > 0.9 * d);
    assert_eq!(yaw_difference(-3.0, 3.0), -(2.0 * PI - 6.0));
}

#[test]
fn base_roadmap_turns_through_pi() {
    // A corridor robot that may only turn in place near yaw ±π: reaching yaw −3 from 3 must
    // not sweep through 0.
    let s = base_space();
    let mut free = |q: &BasePose| q.yaw.abs() >= 2.9;
    let (a, b) = (BasePose::new(0.0, 0.0, 3.0), BasePose::new(0.2, 0.0, -3.0));
    let mut map = BaseRoadmap::new(s, a, b, Params::default(), &mut free).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let path = map
        .solve(&mut free, &mut rng, Limits::samples(500))
        .unwrap();
    assert_eq!(path.vertices, [map.start(), map.goal()]);
    assert_eq!(map.counters().blocked_edges, 0);
}

#[test]
fn samples_near_a_point_stay_in_its_box_and_the_limits() {
    let space = square();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..1000 {
        let q = space.sample_near(&[0.95, 0.5], 0.1, &mut rng);
        assert!((0.85..=1.0).contains(&q[0]), "{q:?}");
        assert!((0.4..=0.6).contains(&q[1]), "{q:?}");
    }
}

#[test]
fn a_chain_is_the_given_path_validated_and_is_refused_where_it_collides() {
    let mut free = wall_free;
    // Around the wall's top (y ≤ 0.8): over it, free.
    let over = [[0.3, 0.5], [0.4, 0.85], [0.6, 0.85], [0.7, 0.5]];
    let mut map = Toy::chain(square(), &over, Params::default(), &mut free).unwrap();
    assert_eq!((map.vertex_count(), map.edge_count()), (4, 3));
    assert_eq!(*map.config(map.start()), over[0]);
    assert_eq!(*map.config(map.goal()), over[3]);
    // Every edge known free, and the only path is the chain itself.
    for e in 0..3 {
        assert_eq!(map.edge(EdgeId::new(e)).state, EdgeState::Free);
    }
    let (start, goal) = (map.start(), map.goal());
    let path = map.shortest_path(start, goal).unwrap();
    let configs = map.configs(&path);
    assert_eq!(configs, over);
    // Straight through the wall: every vertex is free, the motion between two is not.
    let through = [[0.3, 0.5], [0.4, 0.5], [0.6, 0.5], [0.7, 0.5]];
    let e = Toy::chain(square(), &through, Params::default(), &mut free).unwrap_err();
    assert!(
        matches!(
            e,
            PrmError::InvalidChain {
                vertex: 1,
                len: 4,
                ..
            }
        ),
        "{e}"
    );
    // A vertex in the wall, and a path too short.
    let into = [[0.3, 0.5], [0.5, 0.5]];
    let e = Toy::chain(square(), &into, Params::default(), &mut free).unwrap_err();
    assert!(
        matches!(
            e,
            PrmError::InvalidChain {
                vertex: 1,
                why: "in collision",
                ..
            }
        ),
        "{e}"
    );
    let e = Toy::chain(square(), &into[..1], Params::default(), &mut free).unwrap_err();
    assert!(matches!(e, PrmError::InvalidChain { vertex: 0, .. }), "{e}");
}
