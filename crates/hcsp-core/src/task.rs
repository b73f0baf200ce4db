//! The task plan ⟨{a_r}, ≺⟩: per robot an ordered list of abstract actions,
//! and the ordering constraints between actions of different robots.

use crate::ids::{ActionId, MovableId, RegionId, RobotId};
use petgraph::algo::{tarjan_scc, toposort};
use petgraph::graph::{DiGraph, NodeIndex};
use serde::{Deserialize, Serialize};

/// The two modes an abstract action can be in (Section II-B of the paper).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ActionKind {
    /// σ^S: the robot moves empty-handed to grasp an object.
    Transit,
    /// σ^F: the robot carries the object it holds and places it.
    Transfer,
}

/// One abstract action: Transit(r, m, w, w') or Transfer(r, m, w', w'').
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AbstractAction {
    /// The robot that carries it out.
    pub robot: RobotId,
    /// Its position in that robot's sequence (0 is the first).
    pub index: usize,
    /// Transit or transfer.
    pub kind: ActionKind,
    /// The object grasped (transit) or carried (transfer).
    pub object: MovableId,
    /// Transit: the region the robot comes from (`None` for its first action);
    /// transfer: the region the object is taken from.
    pub from: Option<RegionId>,
    /// Transit: the region where the object is grasped; transfer: where it is placed.
    pub to: RegionId,
}

/// An ordering constraint `before ≺ after`: `after` may not reach its goal
/// (its transition configuration) until `before` is finished.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ordering {
    /// The action that must be finished first.
    pub before: ActionId,
    /// The action that waits for it.
    pub after: ActionId,
}

/// One move of an object: the transit that grasps it and the transfer that
/// places it, with where from and where to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ObjectMove {
    /// The transit that grasps the object.
    pub transit: ActionId,
    /// The transfer that places it.
    pub transfer: ActionId,
    /// The region it is taken from.
    pub from: RegionId,
    /// The region it is placed in.
    pub to: RegionId,
}

/// The task plan ⟨{a_r}, ≺⟩, with what follows from it: each object's moves in
/// order, and the precedence relation (robot sequences and ≺, transitively).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TaskPlan {
    actions: Vec<AbstractAction>,
    sequences: Vec<Vec<ActionId>>,
    orderings: Vec<Ordering>,
    moves: Vec<Vec<ObjectMove>>,
    #[serde(skip)]
    precedence: Precedence,
}

/// Why a set of actions and orderings is not a valid task plan.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PlanDefect {
    /// The robot sequences and ≺ together contain a cycle through these actions.
    Cycle(Vec<ActionId>),
    /// These two moves of the same object are not ordered by the precedence relation.
    UnorderedMoves(MovableId, ActionId, ActionId),
    /// This transit grasps its object from a region where the object is not
    /// at that point of the plan (it is in the given region).
    WrongPickRegion {
        /// The transit.
        transit: ActionId,
        /// Where the object is at that point.
        actual: RegionId,
    },
}

impl TaskPlan {
    /// Builds a task plan from its actions (ids are positions in `actions`),
    /// per-robot sequences and orderings, checking that precedence is acyclic
    /// and that every object's moves form one chain that starts in its
    /// `initial_regions` entry. The caller (the loader) has already checked
    /// each robot's own sequence (transit and transfer alternate and agree).
    pub fn new(
        actions: Vec<AbstractAction>,
        sequences: Vec<Vec<ActionId>>,
        orderings: Vec<Ordering>,
        initial_regions: &[RegionId],
    ) -> Result<Self, PlanDefect> {
        let precedence = Precedence::build(actions.len(), &sequences, &orderings)?;
        let moves = object_moves(&actions, &sequences, &precedence, initial_regions)?;
        Ok(Self {
            actions,
            sequences,
            orderings,
            moves,
            precedence,
        })
    }

    /// Every action, indexed by [`ActionId`].
    pub fn actions(&self) -> &[AbstractAction] {
        &self.actions
    }
    /// The action with this id.
    pub fn action(&self, id: ActionId) -> &AbstractAction {
        &self.actions[id.index()]
    }
    /// All action ids.
    pub fn action_ids(&self) -> impl ExactSizeIterator<Item = ActionId> + '_ {
        (0..self.actions.len()).map(ActionId::new)
    }
    /// The actions of a robot, in its order.
    pub fn sequence(&self, robot: RobotId) -> &[ActionId] {
        &self.sequences[robot.index()]
    }
    /// The given ordering constraints ≺ (not the robot sequences).
    pub fn orderings(&self) -> &[Ordering] {
        &self.orderings
    }
    /// The moves of an object, in the order the plan makes them.
    pub fn moves_of(&self, object: MovableId) -> &[ObjectMove] {
        &self.moves[object.index()]
    }
    /// The transfer that follows a transit of the same robot (its partner).
    pub fn partner(&self, id: ActionId) -> Option<ActionId> {
        let a = self.action(id);
        let seq = self.sequence(a.robot);
        match a.kind {
            ActionKind::Transit => seq.get(a.index + 1).copied(),
            ActionKind::Transfer => a.index.checked_sub(1).map(|i| seq[i]),
        }
    }
    /// The precedence relation of the given plan.
    pub fn precedence(&self) -> &Precedence {
        &self.precedence
    }
    /// The precedence relation with extra orderings (those Step 1 adds), or
    /// the actions of the cycle they would close.
    pub fn precedence_with(&self, extra: &[Ordering]) -> Result<Precedence, Vec<ActionId>> {
        let all: Vec<Ordering> = self.orderings.iter().chain(extra).copied().collect();
        Precedence::build(self.actions.len(), &self.sequences, &all).map_err(|d| match d {
            PlanDefect::Cycle(c) => c,
            _ => Vec::new(),
        })
    }
}

/// The strict partial order "a must be finished before b" over actions: the
/// transitive closure of the robot sequences and ≺. Stored as a reachability
/// bit matrix, since plans have at most a few hundred actions.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Precedence {
    n: usize,
    words: usize,
    reach: Vec<u64>,
    topo: Vec<ActionId>,
}

impl Precedence {
    fn build(
        n: usize,
        sequences: &[Vec<ActionId>],
        orderings: &[Ordering],
    ) -> Result<Self, PlanDefect> {
        let mut g: DiGraph<(), ()> = DiGraph::with_capacity(n, n + orderings.len());
        for _ in 0..n {
            g.add_node(());
        }
        let node = |a: ActionId| NodeIndex::new(a.index());
        for seq in sequences {
            for w in seq.windows(2) {
                g.add_edge(node(w[0]), node(w[1]), ());
            }
        }
        for o in orderings {
            g.add_edge(node(o.before), node(o.after), ());
        }
        let order = match toposort(&g, None) {
            Ok(order) => order,
            Err(_) => {
                // Name the actions of a strongly connected component with a cycle.
                let mut cycle = tarjan_scc(&g)
                    .into_iter()
                    .find(|c| c.len() > 1 || g.contains_edge(c[0], c[0]))
                    .unwrap_or_default();
                cycle.sort();
                return Err(PlanDefect::Cycle(
                    cycle
                        .into_iter()
                        .map(|v| ActionId::new(v.index()))
                        .collect(),
                ));
            }
        };
        let words = n.div_ceil(64).max(1);
        let mut reach = vec![0u64; n * words];
        for &v in order.iter().rev() {
            let vi = v.index();
            let succ: Vec<usize> = g.neighbors(v).map(|s| s.index()).collect();
            for s in succ {
                reach[vi * words + s / 64] |= 1 << (s % 64);
                for w in 0..words {
                    let bits = reach[s * words + w];
                    reach[vi * words + w] |= bits;
                }
            }
        }
        let topo = order
            .into_iter()
            .map(|v| ActionId::new(v.index()))
            .collect();
        Ok(Self {
            n,
            words,
            reach,
            topo,
        })
    }

    /// Whether `a` must be finished before `b` (strictly; `precedes(a, a)` is false).
    pub fn precedes(&self, a: ActionId, b: ActionId) -> bool {
        debug_assert!(a.index() < self.n && b.index() < self.n);
        self.reach[a.index() * self.words + b.index() / 64] >> (b.index() % 64) & 1 == 1
    }

    /// Whether `a` and `b` are ordered one way or the other.
    pub fn ordered(&self, a: ActionId, b: ActionId) -> bool {
        self.precedes(a, b) || self.precedes(b, a)
    }

    /// The actions in an order compatible with the relation.
    pub fn topological_order(&self) -> &[ActionId] {
        &self.topo
    }
}

fn object_moves(
    actions: &[AbstractAction],
    sequences: &[Vec<ActionId>],
    precedence: &Precedence,
    initial_regions: &[RegionId],
) -> Result<Vec<Vec<ObjectMove>>, PlanDefect> {
    let mut moves: Vec<Vec<ObjectMove>> = vec![Vec::new(); initial_regions.len()];
    for seq in sequences {
        for pair in seq.chunks(2) {
            if let [transit, transfer] = *pair {
                let t = &actions[transfer.index()];
                let from = actions[transit.index()].to;
                moves[t.object.index()].push(ObjectMove {
                    transit,
                    transfer,
                    from,
                    to: t.to,
                });
            }
        }
    }
    let mut rank = vec![0usize; actions.len()];
    for (i, a) in precedence.topo.iter().enumerate() {
        rank[a.index()] = i;
    }
    for (object, list) in moves.iter_mut().enumerate() {
        // Order the moves by a topological order; then each move's transfer
        // must precede the next move's transit, or the order is not forced.
        list.sort_by_key(|m| rank[m.transit.index()]);
        for w in list.windows(2) {
            if !precedence.precedes(w[0].transfer, w[1].transit) {
                return Err(PlanDefect::UnorderedMoves(
                    MovableId::new(object),
                    w[0].transfer,
                    w[1].transit,
                ));
            }
        }
        let mut at = initial_regions[object];
        for m in list.iter() {
            if m.from != at {
                return Err(PlanDefect::WrongPickRegion {
                    transit: m.transit,
                    actual: at,
                });
            }
            at = m.to;
        }
    }
    Ok(moves)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn act(
        robot: usize,
        index: usize,
        kind: ActionKind,
        object: usize,
        from: Option<usize>,
        to: usize,
    ) -> AbstractAction {
        AbstractAction {
            robot: RobotId::new(robot),
            index,
            kind,
            object: MovableId::new(object),
            from: from.map(RegionId::new),
            to: RegionId::new(to),
        }
    }

    /// r0 carries m0 from w0 to w1; r1 then carries it from w1 to w2.
    fn relay(ordered: bool) -> Result<TaskPlan, PlanDefect> {
        let actions = vec![
            act(0, 0, ActionKind::Transit, 0, None, 0),
            act(0, 1, ActionKind::Transfer, 0, Some(0), 1),
            act(1, 0, ActionKind::Transit, 0, None, 1),
            act(1, 1, ActionKind::Transfer, 0, Some(1), 2),
        ];
        let ids = |v: &[usize]| v.iter().map(|&i| ActionId::new(i)).collect::<Vec<_>>();
        let orderings = if ordered {
            vec![Ordering {
                before: ActionId::new(1),
                after: ActionId::new(2),
            }]
        } else {
            vec![]
        };
        TaskPlan::new(
            actions,
            vec![ids(&[0, 1]), ids(&[2, 3])],
            orderings,
            &[RegionId::new(0)],
        )
    }

    #[test]
    fn precedence_is_transitive_through_orderings() {
        let plan = relay(true).expect("valid plan");
        let p = plan.precedence();
        let a = ActionId::new;
        assert!(p.precedes(a(0), a(3)));
        assert!(p.precedes(a(1), a(2)));
        assert!(!p.precedes(a(2), a(1)));
        assert!(!p.precedes(a(0), a(0)));
        let m = plan.moves_of(MovableId::new(0));
        assert_eq!(m.len(), 2);
        assert_eq!(m[1].to, RegionId::new(2));
        assert_eq!(plan.partner(a(2)), Some(a(3)));
        assert_eq!(plan.partner(a(3)), Some(a(2)));
    }

    #[test]
    fn unordered_moves_of_one_object_are_a_defect() {
        assert!(matches!(relay(false), Err(PlanDefect::UnorderedMoves(..))));
    }

    #[test]
    fn cycles_are_reported_with_their_actions() {
        let plan = relay(true).expect("valid plan");
        let back = Ordering {
            before: ActionId::new(3),
            after: ActionId::new(0),
        };
        let cycle = plan.precedence_with(&[back]).expect_err("cycle");
        assert_eq!(cycle, (0..4).map(ActionId::new).collect::<Vec<_>>());
    }
}
