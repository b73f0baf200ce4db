//! Each object's route: the regions it passes through from where it starts to a goal region,
//! each hop a transfer by a robot that reaches both of its ends.
//!
//! Regions are the nodes and a hop `w → w'` an edge wherever some robot reaches both; its cost
//! is the cheapest such robot's estimate (pick at `w`, carry, place at `w'`). Dijkstra from the
//! object's region to the nearest goal region gives the route; its intermediate regions (Fig.
//! 1's shelf) are where one robot hands the object to the next.

use crate::bans::Bans;
use crate::estimate::Estimates;
use crate::reach::Reachability;
use hcsp_core::{MovableId, Problem, RegionId, RobotId};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// One hop of a route: carry the object from `from` to `to`; `robots` can.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Hop {
    pub(crate) object: MovableId,
    pub(crate) from: RegionId,
    pub(crate) to: RegionId,
    pub(crate) robots: Vec<RobotId>,
}

/// The robots that may carry an object from `from` to `to` under `bans`.
pub(crate) fn carriers(
    reach: &Reachability,
    bans: &Bans,
    robots: usize,
    from: RegionId,
    to: RegionId,
) -> Vec<RobotId> {
    (0..robots)
        .map(RobotId::new)
        .filter(|&r| {
            reach.reaches(r, from)
                && reach.reaches(r, to)
                && !bans.robot_region.contains(&(r, from))
                && !bans.robot_region.contains(&(r, to))
        })
        .collect()
}

/// The cheapest hop estimate from `from` to `to` among `robots` (s).
fn hop_cost(estimates: &Estimates, robots: &[RobotId], from: RegionId, to: RegionId) -> f64 {
    robots
        .iter()
        .map(|&r| {
            estimates.handling(r, from)
                + estimates.travel(r, estimates.stand(r, from), estimates.stand(r, to))
                + estimates.handling(r, to)
        })
        .fold(f64::INFINITY, f64::min)
}

/// A Dijkstra queue entry: cost so far and region (smallest cost first, then lowest region).
#[derive(PartialEq)]
struct Entry(f64, RegionId);
impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then(other.1.cmp(&self.1))
    }
}

/// The cheapest route of `object` from where it starts to one of `goal`, as hops; `None` when
/// no chain of robots connects them. An object already in a goal region has no hops.
pub(crate) fn route(
    problem: &Problem,
    reach: &Reachability,
    estimates: &Estimates,
    bans: &Bans,
    object: MovableId,
    goal: &[RegionId],
) -> Option<Vec<Hop>> {
    let start = problem.object(object).initial_region;
    if goal.contains(&start) {
        return Some(Vec::new());
    }
    let n = problem.regions.len();
    let robots = problem.robots.len();
    let mut best = vec![f64::INFINITY; n];
    let mut previous: Vec<Option<RegionId>> = vec![None; n];
    let mut queue = BinaryHeap::new();
    best[start.index()] = 0.0;
    queue.push(Entry(0.0, start));
    let mut reached = None;
    while let Some(Entry(cost, w)) = queue.pop() {
        if cost > best[w.index()] {
            continue;
        }
        if goal.contains(&w) {
            reached = Some(w);
            break;
        }
        // An object passes through a region only to be handed over: not through a banned one.
        if w != start && bans.handover.contains(&w) {
            continue;
        }
        for next in problem.region_ids().filter(|&x| x != w) {
            let by = carriers(reach, bans, robots, w, next);
            if by.is_empty() {
                continue;
            }
            let c = cost + hop_cost(estimates, &by, w, next);
            if c < best[next.index()] {
                best[next.index()] = c;
                previous[next.index()] = Some(w);
                queue.push(Entry(c, next));
            }
        }
    }
    let mut w = reached?;
    let mut hops = Vec::new();
    while let Some(p) = previous[w.index()] {
        hops.push(Hop {
            object,
            from: p,
            to: w,
            robots: carriers(reach, bans, robots, p, w),
        });
        w = p;
    }
    hops.reverse();
    Some(hops)
}
