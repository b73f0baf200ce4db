//! The per-region search: a depth-first assignment of placement samples,
//! strict first (no new orderings), then allowing "added after removed"
//! orderings one conflict at a time.

use super::occupancy::{Occupancy, Placement, may_coexist};
use geom::ObjectLayout;
use hcsp_core::{
    ActionId, Cause, ConstraintKind, MovableId, Ordering, Pose, Precedence, Problem, StepStats,
    Subject,
};
use std::collections::BTreeMap;

struct Search<'a> {
    problem: &'a Problem,
    occs: &'a [Occupancy],
    /// Occupancies of this region whose pose is fixed (initial ones).
    fixed: Vec<usize>,
    /// Occupancies of this region added by a transfer, in plan order.
    vars: Vec<usize>,
    candidates: &'a BTreeMap<ActionId, Vec<(usize, Pose)>>,
    layout: ObjectLayout,
    orders: Vec<Ordering>,
    precedence: Precedence,
    assigned: Vec<Option<(usize, Pose)>>,
    allow_orderings: bool,
    stats: &'a mut StepStats,
    /// The last conflict seen, for the failure's cause: (transfer, sample, object, other object).
    last_conflict: Option<(ActionId, usize, MovableId, MovableId)>,
}

pub(super) fn solve_region(
    problem: &Problem,
    occs: &[Occupancy],
    region_occs: &[usize],
    candidates: &BTreeMap<ActionId, Vec<(usize, Pose)>>,
    layout: &ObjectLayout,
    added: &mut Vec<Ordering>,
    stats: &mut StepStats,
) -> Result<BTreeMap<ActionId, Placement>, Cause> {
    let precedence = problem
        .plan
        .precedence_with(added)
        .map_err(|_| Cause::new(ConstraintKind::CFree))?;
    let rank: BTreeMap<ActionId, usize> = precedence
        .topological_order()
        .iter()
        .enumerate()
        .map(|(i, &a)| (a, i))
        .collect();
    let (mut vars, fixed): (Vec<usize>, Vec<usize>) = region_occs
        .iter()
        .partition(|&&i| occs[i].added_by.is_some());
    vars.sort_by_key(|&i| occs[i].added_by.map(|a| rank[&a]));
    let mut search = Search {
        problem,
        occs,
        fixed,
        assigned: vec![None; vars.len()],
        vars,
        candidates,
        layout: layout.clone(),
        orders: added.clone(),
        precedence,
        allow_orderings: false,
        stats,
        last_conflict: None,
    };
    // The most constrained problem first: if it is solvable, no ordering is needed.
    if !search.assign(0) {
        search.allow_orderings = true;
        if !search.assign(0) {
            let cause = match search.last_conflict {
                Some((transfer, sample, a, b)) => Cause::new(ConstraintKind::CFree)
                    .with(Subject::Movable(a))
                    .with(Subject::Movable(b))
                    .at_action(transfer)
                    .sample(sample),
                None => Cause::new(ConstraintKind::CFree),
            };
            return Err(cause);
        }
    }
    *added = search.orders;
    Ok(search
        .vars
        .iter()
        .zip(&search.assigned)
        .filter_map(|(&v, a)| {
            let transfer = occs[v].added_by?;
            a.map(|(sample, pose)| (transfer, Placement { sample, pose }))
        })
        .collect())
}

impl Search<'_> {
    /// The pose of an occupancy of this region, if known yet.
    fn pose_of(&self, occ: usize) -> Option<Pose> {
        match self.vars.iter().position(|&v| v == occ) {
            Some(k) => self.assigned[k].map(|(_, p)| p),
            None => Some(self.occs[occ].pose),
        }
    }

    /// The occupancies (fixed, or assigned before var `k`) that var `k` at
    /// `pose` collides with while they may coexist.
    fn conflicts(&mut self, k: usize, pose: &Pose) -> Vec<usize> {
        let me = self.occs[self.vars[k]];
        let others: Vec<usize> = self
            .fixed
            .iter()
            .copied()
            .chain(self.vars[..k].iter().copied())
            .collect();
        let mut out = Vec::new();
        for o in others {
            let other = self.occs[o];
            if !may_coexist(&self.precedence, &me, &other) {
                continue;
            }
            let Some(other_pose) = self.pose_of(o) else {
                continue;
            };
            self.layout.set_pose(me.object, pose);
            self.layout.set_pose(other.object, &other_pose);
            self.stats.collision_checks += 1;
            if self.layout.objects_collide(me.object, other.object) {
                out.push(o);
            }
        }
        out
    }

    /// An ordering that keeps `a` and `b` apart in time, if one exists without a cycle.
    fn separate(&self, me: &Occupancy, other: &Occupancy) -> Option<Ordering> {
        let options = [
            // The other object is removed before this one is added …
            other
                .removed_by
                .zip(me.added_by)
                .map(|(before, after)| Ordering { before, after }),
            // … or this one is removed before the other is added.
            me.removed_by
                .zip(other.added_by)
                .map(|(before, after)| Ordering { before, after }),
        ];
        options.into_iter().flatten().find(|o| {
            let mut trial = self.orders.clone();
            trial.push(*o);
            self.problem.plan.precedence_with(&trial).is_ok()
        })
    }

    fn set_orders(&mut self, orders: Vec<Ordering>) {
        self.orders = orders;
        // Orders only ever come from `separate`, which checked acyclicity.
        if let Ok(p) = self.problem.plan.precedence_with(&self.orders) {
            self.precedence = p;
        }
    }

    fn assign(&mut self, k: usize) -> bool {
        if k == self.vars.len() {
            return true;
        }
        let me = self.occs[self.vars[k]];
        let Some(transfer) = me.added_by else {
            return false;
        };
        let samples: Vec<(usize, Pose)> =
            self.candidates.get(&transfer).cloned().unwrap_or_default();
        // Candidates that need no new ordering first (least commitment), then the others.
        let passes: &[bool] = if self.allow_orderings {
            &[false, true]
        } else {
            &[false]
        };
        for &with_orderings in passes {
            for &(sample, pose) in &samples {
                let conflicts = self.conflicts(k, &pose);
                if let Some(&c) = conflicts.first() {
                    self.last_conflict = Some((transfer, sample, me.object, self.occs[c].object));
                }
                if conflicts.is_empty() == with_orderings {
                    continue;
                }
                let saved = self.orders.clone();
                if with_orderings {
                    let mut ok = true;
                    for c in conflicts {
                        let other = self.occs[c];
                        // An earlier ordering may already have separated this pair.
                        if !may_coexist(&self.precedence, &me, &other) {
                            continue;
                        }
                        match self.separate(&me, &other) {
                            Some(o) => {
                                let mut next = self.orders.clone();
                                next.push(o);
                                self.set_orders(next);
                            }
                            None => {
                                ok = false;
                                break;
                            }
                        }
                    }
                    if !ok {
                        self.set_orders(saved);
                        continue;
                    }
                }
                self.assigned[k] = Some((sample, pose));
                if self.assign(k + 1) {
                    return true;
                }
                self.assigned[k] = None;
                self.set_orders(saved);
            }
        }
        false
    }
}
