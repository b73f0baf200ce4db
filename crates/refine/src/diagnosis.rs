//! What a run's backtracks say about why it failed: the cause behind most of them, and the
//! counts by cause that the run record keeps.
//!
//! A step that runs out of options reports its own last failure (Step 1: "no placement of m1
//! in w3 left"), but that is rarely why: the placements were discarded one by one because a
//! later step failed on them for a reason of its own (a robot that cannot reach the region).
//! The failures are all in the run's backtrack record; the dominant one names it.

use hcsp_core::{ActionId, Backtrack, Cause, ConstraintKind, Problem, RegionId, Step};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The most frequent kind of failure among a run's backtracks.
#[derive(Clone, Debug, PartialEq)]
pub struct Dominant {
    /// The step that failed.
    pub from: Step,
    /// The constraint it could not satisfy.
    pub constraint: ConstraintKind,
    /// The action it failed on, if named.
    pub action: Option<ActionId>,
    /// The region most of these failures name, if any.
    pub region: Option<RegionId>,
    /// How many backtracks had this (step, constraint, action).
    pub count: usize,
    /// How many backtracks came from that step in all.
    pub of: usize,
}

impl Dominant {
    /// The failure as a cause to report.
    pub fn cause(&self) -> Cause {
        let mut c = Cause::new(self.constraint);
        c.action = self.action;
        c.region = self.region;
        c
    }

    /// The finding in words: "Kin at r2 action 2 (transit to m1 in w3): 600 of 600 Step-2
    /// failures".
    pub fn describe(&self, problem: &Problem) -> String {
        let mut s = self.constraint.to_string();
        if let Some(a) = self.action {
            s += &format!(" at {}", problem.describe_action(a));
        }
        if let Some(w) = self.region {
            s += &format!(" in region {}", problem.region(w).name);
        }
        let failures = if self.of == 1 { "failure" } else { "failures" };
        format!(
            "{s}: {} of {} Step-{} {failures}",
            self.count,
            self.of,
            self.from.number()
        )
    }
}

/// The (step, constraint, action) most backtracks share; ties go to the one that came first.
/// `None` without backtracks.
pub fn dominant(backtracks: &[Backtrack]) -> Option<Dominant> {
    // Per key: (count, first index, regions named and how often).
    type Key = (Step, ConstraintKind, Option<ActionId>);
    let mut groups: BTreeMap<Key, (usize, usize, BTreeMap<RegionId, usize>)> = BTreeMap::new();
    for (i, b) in backtracks.iter().enumerate() {
        let key = (b.from, b.cause.constraint, b.cause.action);
        let g = groups.entry(key).or_insert((0, i, BTreeMap::new()));
        g.0 += 1;
        if let Some(w) = b.cause.region {
            *g.2.entry(w).or_default() += 1;
        }
    }
    let (&(from, constraint, action), (count, _, regions)) = groups
        .iter()
        .max_by(|a, b| a.1.0.cmp(&b.1.0).then(b.1.1.cmp(&a.1.1)))?;
    let region = regions
        .iter()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
        .map(|(&w, _)| w);
    let of = backtracks.iter().filter(|b| b.from == from).count();
    Some(Dominant {
        from,
        constraint,
        action,
        region,
        count: *count,
        of,
    })
}

/// How many backtracks went from one step to another for one constraint.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CauseCount {
    /// The step that failed (`from_step`, its number, in run records).
    #[serde(rename = "from_step")]
    pub from: Step,
    /// The step that changed something in answer (`to_step` in run records).
    #[serde(rename = "to_step")]
    pub to: Step,
    /// The constraint, as `CFree`, `Kin`, … .
    pub constraint: String,
    /// How many.
    pub count: usize,
}

/// The backtracks counted by (from step, to step, constraint), in that order.
pub fn counts(backtracks: &[Backtrack]) -> Vec<CauseCount> {
    let mut by: BTreeMap<(Step, Step, ConstraintKind), usize> = BTreeMap::new();
    for b in backtracks {
        *by.entry((b.from, b.to, b.cause.constraint)).or_default() += 1;
    }
    by.into_iter()
        .map(|((from, to, c), count)| CauseCount {
            from,
            to,
            constraint: c.to_string(),
            count,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may unwrap

    use super::*;

    fn backtrack(from: Step, constraint: ConstraintKind, action: usize) -> Backtrack {
        Backtrack {
            from,
            to: Step::Placements,
            cause: Cause::new(constraint)
                .at_action(ActionId::new(action))
                .in_region(RegionId::new(action % 2)),
        }
    }

    #[test]
    fn the_dominant_cause_is_the_most_frequent_and_ties_go_to_the_first() {
        let mut b = vec![backtrack(Step::Transitions, ConstraintKind::CFree, 1)];
        b.extend((0..5).map(|_| backtrack(Step::Transitions, ConstraintKind::Kin, 3)));
        b.extend((0..2).map(|_| backtrack(Step::Motion, ConstraintKind::Motion, 3)));
        let d = dominant(&b).unwrap();
        assert_eq!(
            (d.from, d.constraint, d.action, d.count, d.of),
            (
                Step::Transitions,
                ConstraintKind::Kin,
                Some(ActionId::new(3)),
                5,
                6
            )
        );
        assert_eq!(d.region, Some(RegionId::new(1)));
        // A tie: the one seen first.
        let tie = [
            backtrack(Step::Motion, ConstraintKind::Motion, 0),
            backtrack(Step::Transitions, ConstraintKind::Kin, 1),
        ];
        assert_eq!(dominant(&tie).unwrap().constraint, ConstraintKind::Motion);
        assert!(dominant(&[]).is_none());
    }

    #[test]
    fn counts_are_by_step_pair_and_constraint() {
        let b = [
            backtrack(Step::Transitions, ConstraintKind::Kin, 0),
            backtrack(Step::Transitions, ConstraintKind::Kin, 1),
            backtrack(Step::Motion, ConstraintKind::Motion, 0),
        ];
        let c = counts(&b);
        assert_eq!(c.len(), 2);
        assert_eq!(
            (c[0].from, c[0].constraint.as_str(), c[0].count),
            (Step::Transitions, "Kin", 2)
        );
        assert_eq!(
            (c[1].from, c[1].constraint.as_str(), c[1].count),
            (Step::Motion, "Motion", 1)
        );
    }
}
