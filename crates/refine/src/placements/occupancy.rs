//! Who is in which region when: occupancies derived from the task plan, and
//! the per-action obstacle cache.

use geom::ObjectLayout;
use hcsp_core::{ActionId, FixedId, MovableId, Pose, Precedence, Problem, RegionId};
use kin::Scenario;
use std::collections::BTreeMap;

/// A chosen placement: the sample's index among its transfer's samples, and its pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Index of the sample (stable across runs with the same seed).
    pub sample: usize,
    /// The object's pose once placed.
    pub pose: Pose,
}

/// One stay of an object in a region: from the transfer that adds it (or the
/// start) until the transit that removes it (or the end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Occupancy {
    /// The object.
    pub object: MovableId,
    /// The region.
    pub region: RegionId,
    /// Where it rests: its initial pose, or its transfer's chosen placement.
    pub pose: Pose,
    /// The transfer that puts it there; `None` for the initial state.
    pub added_by: Option<ActionId>,
    /// The transit that grasps it there; `None` if it stays to the end.
    pub removed_by: Option<ActionId>,
}

/// The objects an action's collision checks (Steps 2 and 3) must consider:
/// every object that may be resting somewhere when the action reaches its
/// transition configuration, at the pose it would have, and the fixed objects
/// near the region the action works in. The object the action grasps or
/// carries is not in the list.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ActionObstacles {
    /// Movable objects and where they may be (an object may appear twice when
    /// the plan leaves open which of two places it is in at that time).
    pub movable: Vec<(MovableId, Pose)>,
    /// Fixed objects near the action's region.
    pub fixed: Vec<FixedId>,
}

/// Every occupancy the plan implies, object by object in plan order. Poses of
/// occupancies added by a transfer are the identity until Step 1 fills them.
pub(super) fn occupancies(problem: &Problem) -> Vec<Occupancy> {
    let mut out = Vec::new();
    for m in problem.movable_ids() {
        let object = problem.object(m);
        let mut current = Occupancy {
            object: m,
            region: object.initial_region,
            pose: object.initial_pose,
            added_by: None,
            removed_by: None,
        };
        for mv in problem.plan.moves_of(m) {
            current.removed_by = Some(mv.transit);
            out.push(current);
            current = Occupancy {
                object: m,
                region: mv.to,
                pose: Pose::identity(),
                added_by: Some(mv.transfer),
                removed_by: None,
            };
        }
        out.push(current);
    }
    out
}

/// Whether `a` is surely gone before `b` arrives: the transit removing `a`
/// precedes the transfer adding `b`.
fn gone_before(precedence: &Precedence, a: &Occupancy, b: &Occupancy) -> bool {
    match (a.removed_by, b.added_by) {
        (Some(removed), Some(added)) => precedence.precedes(removed, added),
        _ => false,
    }
}

/// Whether two occupancies of different objects may overlap in time.
pub(super) fn may_coexist(precedence: &Precedence, a: &Occupancy, b: &Occupancy) -> bool {
    a.object != b.object && !gone_before(precedence, a, b) && !gone_before(precedence, b, a)
}

/// Which occupancies an action's obstacle cache lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Presence {
    /// Those that may hold at the action (Step 1's cache: a superset of what
    /// is there in any execution).
    May,
    /// Only those that surely hold (the merged variants' unchecked
    /// candidates, before Step 1's check has settled the orderings).
    Sure,
}

/// The obstacle cache: for every action, the occupancies `presence` selects
/// (object by object, each object's in plan order) and the fixed objects near
/// its region.
///
/// `occupancies` must hold each object's stays together and in plan order, as
/// [`occupancies`] lists them. The plan orders an object's moves totally
/// (`PlanDefect::UnorderedMoves` refuses it otherwise), so the stays present
/// at an action form one run of that object's list, found by two binary
/// searches: O(actions × objects × log stays) rather than a test of every
/// stay for every action (5,000 actions of one object took 240 ms that way).
pub(super) fn obstacle_cache(
    problem: &Problem,
    occupancies: &[Occupancy],
    precedence: &Precedence,
    neighbourhood: f64,
    presence: Presence,
) -> BTreeMap<ActionId, ActionObstacles> {
    let near_region: Vec<Vec<FixedId>> = problem
        .region_ids()
        .map(|w| fixed_near(problem, w, neighbourhood))
        .collect();
    let chains: Vec<&[Occupancy]> = occupancies.chunk_by(|a, b| a.object == b.object).collect();
    problem
        .plan
        .action_ids()
        .map(|a| {
            let movable = chains
                .iter()
                .flat_map(|chain| &chain[present_run(precedence, chain, a, presence)])
                .map(|o| (o.object, o.pose))
                .collect();
            let fixed = near_region[problem.plan.action(a).to.index()].clone();
            (a, ActionObstacles { movable, fixed })
        })
        .collect()
}

/// The run of one object's stays (in plan order) that `presence` selects at
/// `action`. Along the chain, "removed by the time of the action" holds for a
/// prefix and "added after it" for a suffix (each stay's transit precedes the
/// next stay's transfer), and likewise for the sure variants; the stays
/// between are the answer.
fn present_run(
    precedence: &Precedence,
    chain: &[Occupancy],
    action: ActionId,
    presence: Presence,
) -> std::ops::Range<usize> {
    let (start, end) = match presence {
        Presence::May => (
            chain.partition_point(|o| {
                o.removed_by
                    .is_some_and(|r| r == action || precedence.precedes(r, action))
            }),
            chain.partition_point(|o| {
                o.added_by
                    .is_none_or(|t| t != action && !precedence.precedes(action, t))
            }),
        ),
        Presence::Sure => (
            chain.partition_point(|o| {
                o.removed_by
                    .is_some_and(|r| r == action || !precedence.precedes(action, r))
            }),
            chain.partition_point(|o| {
                o.added_by
                    .is_none_or(|t| t != action && precedence.precedes(t, action))
            }),
        ),
    };
    start..end.max(start)
}

/// Fixed objects whose bounding box comes within `reach` (horizontally) of a region's rectangle.
fn fixed_near(problem: &Problem, w: RegionId, reach: f64) -> Vec<FixedId> {
    let corners = problem.region(w).corners();
    let (lo_x, hi_x) = corners
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), p| (l.min(p.x), h.max(p.x)));
    let (lo_y, hi_y) = corners
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), p| (l.min(p.y), h.max(p.y)));
    problem
        .fixed_ids()
        .filter(|&f| {
            let fixed = problem.fixed_object(f);
            let h = fixed.shape.aabb_half_extents(&fixed.pose);
            let c = fixed.pose.translation.vector;
            let gap_x = (lo_x - (c.x + h.x)).max((c.x - h.x) - hi_x).max(0.0);
            let gap_y = (lo_y - (c.y + h.y)).max((c.y - h.y) - hi_y).max(0.0);
            gap_x.hypot(gap_y) <= reach
        })
        .collect()
}

/// The objects of an obstacle list as collision layouts: one layout per
/// "layer", since an object the plan may leave in either of two places at
/// that time appears twice and a layout holds one pose per object. Checking
/// a robot against every layer checks it against every listed pose. Always at
/// least one (possibly empty) layout.
pub fn obstacle_layers(
    scenario: &Scenario,
    objects: impl IntoIterator<Item = (MovableId, Pose)>,
) -> Vec<ObjectLayout> {
    let mut empty = scenario.initial_layout().clone();
    for m in scenario.problem().movable_ids() {
        empty.remove(m);
    }
    let mut layers: Vec<ObjectLayout> = Vec::new();
    for (m, pose) in objects {
        let layer = match layers.iter().position(|l| !l.is_present(m)) {
            Some(i) => i,
            None => {
                layers.push(empty.clone());
                layers.len() - 1
            }
        };
        layers[layer].set_pose(m, &pose);
    }
    if layers.is_empty() {
        layers.push(empty);
    }
    layers
}

#[cfg(test)]
mod tests {
    //! The binary-searched cache against the definition: every stay tested
    //! against every action.
    use super::*;
    use hcsp_core::Ordering;

    /// Whether an occupancy may hold when `action` reaches its transition configuration.
    fn present_at(precedence: &Precedence, o: &Occupancy, action: ActionId) -> bool {
        let removed_before = o
            .removed_by
            .is_some_and(|r| r == action || precedence.precedes(r, action));
        let added_after = o
            .added_by
            .is_some_and(|t| t == action || precedence.precedes(action, t));
        !removed_before && !added_after
    }

    /// Whether an occupancy surely holds when `action` reaches its transition
    /// configuration: the object was put there (or was there from the start)
    /// before the action, and is taken away (if ever) after it. Adding orderings
    /// never makes a sure occupancy absent.
    fn surely_present_at(precedence: &Precedence, o: &Occupancy, action: ActionId) -> bool {
        let added_before = o
            .added_by
            .is_none_or(|t| t != action && precedence.precedes(t, action));
        let removed_after = o
            .removed_by
            .is_none_or(|r| r != action && precedence.precedes(action, r));
        added_before && removed_after
    }

    fn naive(
        problem: &Problem,
        occupancies: &[Occupancy],
        precedence: &Precedence,
        presence: Presence,
    ) -> BTreeMap<ActionId, Vec<(MovableId, Pose)>> {
        problem
            .plan
            .action_ids()
            .map(|a| {
                let movable = occupancies
                    .iter()
                    .filter(|o| match presence {
                        Presence::May => present_at(precedence, o, a),
                        Presence::Sure => surely_present_at(precedence, o, a),
                    })
                    .map(|o| (o.object, o.pose))
                    .collect();
                (a, movable)
            })
            .collect()
    }

    /// Fixtures whose objects move more than once, between robots, with ≺:
    /// the plan's own precedence, and with every third pair of actions of
    /// different robots ordered as a topological order has them (orderings
    /// Step 1 could add, never a cycle).
    #[test]
    fn the_cache_lists_exactly_the_stays_present_at_each_action() {
        for name in [
            "fig1.ron",
            "scale6.ron",
            "scale10.ron",
            "crossing.ron",
            "single.ron",
        ] {
            let file = format!("{}/../../fixtures/{name}", env!("CARGO_MANIFEST_DIR"));
            let problem = Problem::load(&file).expect("fixture loads");
            let occs = occupancies(&problem);
            let mut rank: Vec<(usize, ActionId)> = Vec::new();
            let plain = problem.plan.precedence().clone();
            for a in problem.plan.action_ids() {
                let before = problem
                    .plan
                    .action_ids()
                    .filter(|&b| plain.precedes(b, a))
                    .count();
                rank.push((before, a));
            }
            rank.sort();
            let mut extra = Vec::new();
            for (i, &(_, a)) in rank.iter().enumerate() {
                for (j, &(_, b)) in rank.iter().enumerate().skip(i + 1) {
                    let robots = (problem.plan.action(a).robot, problem.plan.action(b).robot);
                    if (i + j) % 3 == 0 && robots.0 != robots.1 {
                        extra.push(Ordering {
                            before: a,
                            after: b,
                        });
                    }
                }
            }
            let tighter = problem.plan.precedence_with(&extra).expect("acyclic");
            for precedence in [&plain, &tighter] {
                for presence in [Presence::May, Presence::Sure] {
                    let fast: BTreeMap<ActionId, Vec<(MovableId, Pose)>> =
                        obstacle_cache(&problem, &occs, precedence, 0.5, presence)
                            .into_iter()
                            .map(|(a, o)| (a, o.movable))
                            .collect();
                    assert_eq!(
                        fast,
                        naive(&problem, &occs, precedence, presence),
                        "{name}, {presence:?}"
                    );
                }
            }
        }
    }
}
