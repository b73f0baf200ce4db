//! The priority tree: which robot gives way to which, found from conflicts rather than by
//! enumerating priority orders.
//!
//! After Priority-Based Search (Ma, Harabor, Stuckey, Li and Koenig, AAAI 2019). A node of
//! the tree holds a partial order of the robots (*priority pairs* "s above r") and, per robot,
//! its fastest timed path against the robots ranked above it (SIPP, `sipp.rs`); robots with no
//! pair between them do not see each other. The root holds only the fixed pairs: a robot is
//! ranked below every robot whose actions it waits for (≺, the task plan's and Step 1's added
//! orderings). Expanding a node checks its whole timeline once, densely (`check_timeline`,
//! also at the validator's 240 Hz instants), and looks at the earliest contact:
//!
//! - none: the node is a plan; the shortest one found is kept, and nodes that cannot beat it
//!   (their makespan is already as long) are cut;
//! - between two robots with no pair between them: two children, one with each robot ranked
//!   above the other; in a child only the robot ranked lower and those ranked below it are
//!   planned again, when the child is taken. Depth first, the child in which the robot that
//!   finishes later keeps its path comes first;
//! - otherwise (a robot against the world between prm's samples, or two robots already ranked,
//!   which the coarse search margin should exclude): a *repair* — the roadmap edge the robot
//!   was on is banned for good and the robot re-planned (in a node whose plan of the robot
//!   predates a ban made in another branch, only re-planned). A node is dropped after
//!   `MAX_SAME_CONTACT` repairs in a row for the same two bodies, and all nodes share
//!   `MAX_REPAIRS` bans.
//!
//! The tree is bounded by work: [`PriorityOptions::max_nodes`] expansions, each robot search by
//! [`PriorityOptions::max_expansions`]. The wall clock only ends it (the outer limit, with
//! [`DrrtError::TimeLimit`], even with a plan in hand: a plan found by then may not be the
//! one the budget gives, and the same seed must give the same plan on any machine). A robot's plan depends
//! only on the plans of the robots ranked above it, so plans are memoized by those (each plan
//! has an id) and shared between nodes; so are its world verdicts per edge and object layout.

use super::ban::Ban;
use super::cache::RobotCache;
use super::cull::SlotDiscs;
use super::options::PriorityOptions;
use super::sipp::{Above, RobotSearch};
use crate::check::CompositeChecker;
use crate::error::DrrtError;
use crate::plan::SearchStats;
use crate::problem::CompositeProblem;
use crate::timeline::{Piece, check_timeline};
use geom::{Body, Contact};
use hcsp_core::RobotId;
use std::collections::HashMap;
use std::rc::Rc;

/// Bans allowed in one tree: each bans one roadmap edge that the dense check found touching
/// the world between prm's samples (or another robot it should have kept clear of).
const MAX_REPAIRS: u64 = 16;

/// Repairs of one node in a row for contacts between the same two bodies before the node is
/// dropped. Where a held object brushes a neighbouring object near a tight placement, the
/// roadmap often has many similar edges that all touch it; another branch of the tree may let
/// the robot wait until the neighbour has been taken away.
const MAX_SAME_CONTACT: usize = 2;

/// The edge robot `r`'s timed path was on at time `t`, if it was moving along one.
fn edge_at(pieces: &[Piece], r: usize, t: f64) -> Option<Ban> {
    pieces
        .iter()
        .find(|x| x.moving() && x.t0 <= t && t <= x.t1)
        .map(|x| Ban {
            robot: r,
            segment: x.segment,
            a: x.from,
            b: x.to,
        })
}

/// One robot's plan in the tree: its timed path, its culling discs, and an id that names it in
/// the memo keys of the robots ranked below it.
#[derive(Clone, Debug)]
struct Planned {
    id: u64,
    pieces: Vec<Piece>,
    discs: Rc<SlotDiscs>,
}

/// A node of the priority tree.
#[derive(Clone, Debug)]
struct Node {
    /// Per robot: the robots ranked directly above it.
    above: Vec<Vec<usize>>,
    /// Per robot: its timed path.
    pieces: Vec<Vec<Piece>>,
    /// Per robot: the id of its plan, 0 before it has one.
    ids: Vec<u64>,
    /// Per robot: the culling discs of its plan.
    discs: Vec<Option<Rc<SlotDiscs>>>,
    /// The last repair's contact bodies and how many repairs in a row had them.
    same: Option<((Body, Body), usize)>,
    /// A robot (and those below it) to plan again before the node is looked at: a child is
    /// created with its new pair and planned only when it is taken.
    pending: Option<usize>,
}

impl Node {
    fn makespan(&self) -> f64 {
        self.pieces
            .iter()
            .flatten()
            .map(|x| x.t1)
            .fold(0.0, f64::max)
    }

    /// Per robot: whether it is ranked above `r`, directly or through others.
    fn ranked_above(&self, r: usize) -> Vec<bool> {
        let mut mark = vec![false; self.above.len()];
        let mut todo = self.above[r].clone();
        while let Some(s) = todo.pop() {
            if !mark[s] {
                mark[s] = true;
                todo.extend(self.above[s].iter().copied());
            }
        }
        mark
    }

    /// Whether `a` is ranked above `b` or `b` above `a`.
    fn related(&self, a: usize, b: usize) -> bool {
        self.ranked_above(b)[a] || self.ranked_above(a)[b]
    }

    /// The robots in an order that puts every robot after those ranked above it (smallest
    /// index first among the free ones), or `None` if the pairs form a cycle.
    fn topological(&self) -> Option<Vec<usize>> {
        let n = self.above.len();
        let mut left: Vec<usize> = self.above.iter().map(Vec::len).collect();
        let mut done = vec![false; n];
        let mut out = Vec::with_capacity(n);
        while out.len() < n {
            let r = (0..n).find(|&r| !done[r] && left[r] == 0)?;
            done[r] = true;
            out.push(r);
            for (s, above) in self.above.iter().enumerate() {
                left[s] -= above.iter().filter(|&&a| a == r).count();
            }
        }
        Some(out)
    }
}

/// The priority tree's search state: see the module docs.
pub(super) struct Tree<'s, 'a> {
    p: &'s CompositeProblem<'a>,
    options: &'s PriorityOptions,
    checker: &'s mut CompositeChecker,
    stats: &'s mut SearchStats,
    banned: Vec<Ban>,
    /// Plans by (robot, ids of the robots ranked above it, in index order); `None`: no path.
    memo: HashMap<(usize, Vec<u64>), Option<Planned>>,
    /// Per robot: its world verdicts per edge and object layout, and its verdicts against
    /// single plans of robots ranked above it.
    caches: Vec<RobotCache>,
    next_id: u64,
    /// The first robot that found no path, for the error.
    blocked: Option<usize>,
    /// The last contact that dropped a node, for the error.
    rejected: Option<(f64, Contact)>,
}

impl<'s, 'a> Tree<'s, 'a> {
    pub(super) fn new(
        p: &'s CompositeProblem<'a>,
        options: &'s PriorityOptions,
        checker: &'s mut CompositeChecker,
        stats: &'s mut SearchStats,
    ) -> Self {
        Self {
            p,
            options,
            checker,
            stats,
            banned: Vec::new(),
            memo: HashMap::new(),
            caches: (0..p.robots.len()).map(|_| RobotCache::default()).collect(),
            next_id: 1,
            blocked: None,
            rejected: None,
        }
    }

    /// The shortest plan the tree finds within its budget: per robot its timed path.
    pub(super) fn solve(&mut self) -> Result<Vec<Vec<Piece>>, DrrtError> {
        let nr = self.p.robots.len();
        // The fixed pairs: a robot below every robot whose actions it waits for.
        let mut above: Vec<Vec<usize>> = vec![Vec::new(); nr];
        for (r, segs) in self.p.waits_for.iter().enumerate() {
            for &(rb, _) in segs.iter().flatten() {
                if rb != r && !above[r].contains(&rb) {
                    above[r].push(rb);
                }
            }
        }
        let mut root = Node {
            above,
            pieces: vec![Vec::new(); nr],
            ids: vec![0; nr],
            discs: vec![None; nr],
            same: None,
            pending: None,
        };
        let order = root.topological().ok_or(DrrtError::NoPriorityOrder)?;
        let mut stack = Vec::new();
        let mut nodes = 0_usize;
        if self.plan_in_order(&mut root, &order)? {
            stack.push(root);
        }
        let mut best: Option<(f64, Node)> = None;
        while let Some(mut node) = stack.pop() {
            // A child is planned when it is taken. Its robots are planned against more robots
            // than in its parent, so it is taken to be no shorter (SIPP over slots is near
            // but not exactly optimal): a child cut here costs no search.
            if best.as_ref().is_some_and(|(m, _)| *m <= node.makespan()) {
                continue;
            }
            if nodes >= self.options.max_nodes.max(1) {
                stack.push(node);
                break;
            }
            if let Some(lo) = node.pending.take() {
                match self.replan_below(&mut node, lo) {
                    Ok(true) => {}
                    Ok(false) => continue,
                    Err(e) => return Err(e),
                }
            }
            let makespan = node.makespan();
            if best.as_ref().is_some_and(|(m, _)| *m <= makespan) {
                continue;
            }
            if self.options.deadline.passed() {
                return Err(DrrtError::TimeLimit {
                    iterations: self.stats.counters.iterations as usize,
                    nodes,
                });
            }
            nodes += 1;
            self.stats.counters.priority_nodes += 1;
            self.checker.dense = true;
            let hit = check_timeline(self.p, self.checker, &node.pieces, 0.0);
            self.checker.dense = false;
            let Some((t, contact)) = hit else {
                best = Some((makespan, node));
                continue;
            };
            match self.robots_of(&node, &contact, t) {
                (Some(i), Some(j)) if i != j && !node.related(i, j) => {
                    // Depth first. The robot that finishes later keeps its path in the child
                    // taken first (pushed last): making it wait would lengthen the plan.
                    let end = |r: usize| node.pieces[r].last().map_or(0.0, |x| x.t1);
                    let first = if end(j) > end(i) { (j, i) } else { (i, j) };
                    for (hi, lo) in [(first.1, first.0), first] {
                        let mut child = node.clone();
                        child.above[lo].push(hi);
                        child.same = None;
                        child.pending = Some(lo);
                        stack.push(child);
                    }
                }
                (i, j) => match self.repair(&mut node, (i, j), t, &contact) {
                    Ok(true) => stack.push(node),
                    Ok(false) => {}
                    Err(e) => return Err(e),
                },
            }
        }
        match best {
            Some((_, node)) => Ok(node.pieces),
            None if !stack.is_empty() => Err(DrrtError::PriorityBudget { nodes }),
            None => Err(match (self.blocked, self.rejected) {
                (None, Some((time, contact))) => DrrtError::PriorityRejected {
                    nodes,
                    time,
                    contact,
                },
                _ => DrrtError::PriorityFailed {
                    robot: self
                        .blocked
                        .map_or(RobotId::new(0), |r| self.p.robots[r].robot),
                    nodes,
                },
            }),
        }
    }

    /// The robots a contact at time `t` is between: the robot of a link or of a held object,
    /// and for a movable object the robot that last put it where it is (none for an object
    /// still at its initial pose, or put there by the other robot of the contact itself).
    fn robots_of(&self, node: &Node, c: &Contact, t: f64) -> (Option<usize>, Option<usize>) {
        let p = self.p;
        let robot = |body: Body| match body {
            Body::Link { robot, .. } | Body::Held { robot, .. } => {
                p.robots.iter().position(|x| x.robot == robot)
            }
            Body::Fixed(_) => None,
            Body::Movable(m) => {
                let slot = p.movables.iter().position(|&x| x == m)?;
                let mut last: Option<(f64, usize)> = None;
                for (r, ps) in node.pieces.iter().enumerate() {
                    for x in ps.iter().filter(|x| x.arrives && x.t1 <= t) {
                        if let Some((s, _)) = p.releases[r].get(x.segment).copied().flatten()
                            && s == slot
                            && last.is_none_or(|(when, _)| x.t1 > when)
                        {
                            last = Some((x.t1, r));
                        }
                    }
                }
                last.map(|(_, r)| r)
            }
        };
        let (a, b) = (robot(c.a), robot(c.b));
        match (a, b) {
            (Some(i), Some(j)) if i == j => (Some(i), None),
            (None, Some(j)) => (Some(j), None),
            other => other,
        }
    }

    /// Bans the roadmap edge behind the contact (of the robot ranked lower, else of whichever
    /// robot was moving on an edge then) and re-plans that robot and those below it; an edge
    /// already banned (in another branch, after this node's plan of the robot was made) is
    /// only re-planned around. `false` if the node is dropped: no edge to ban, the budget
    /// spent, the same contact again, or no path any more.
    fn repair(
        &mut self,
        node: &mut Node,
        (i, j): (Option<usize>, Option<usize>),
        t: f64,
        contact: &Contact,
    ) -> Result<bool, DrrtError> {
        self.rejected = Some((t, *contact));
        // The robot ranked lower first: its search saw the other one.
        let candidates = match (i, j) {
            (Some(i), Some(j)) if node.ranked_above(i)[j] => vec![i, j],
            (Some(i), Some(j)) => vec![j, i],
            (Some(i), None) => vec![i],
            _ => Vec::new(),
        };
        let Some(ban) = candidates
            .iter()
            .find_map(|&r| edge_at(&node.pieces[r], r, t))
        else {
            return Ok(false);
        };
        let bodies = (contact.a, contact.b);
        let repeats = match node.same {
            Some((b, n)) if b == bodies => n,
            _ => 0,
        };
        if repeats >= MAX_SAME_CONTACT {
            return Ok(false);
        }
        if self.banned.contains(&ban) {
            // Banned in another branch after this node's plan of the robot was made (a
            // sibling keeps its parent's plans of the robots it does not re-plan): plan it
            // again, as the ban's own node did, instead of dropping the node.
            node.same = Some((bodies, repeats + 1));
            return self.replan_below(node, ban.robot);
        }
        if self.stats.counters.repairs >= MAX_REPAIRS {
            return Ok(false);
        }
        self.stats.counters.repairs += 1;
        self.banned.push(ban);
        self.memo.retain(|key, _| key.0 != ban.robot);
        node.same = Some((bodies, repeats + 1));
        self.replan_below(node, ban.robot)
    }

    /// Plans robot `r` and every robot ranked below it again, in an order that plans a robot
    /// after those ranked above it. `false` if one of them found no path.
    fn replan_below(&mut self, node: &mut Node, r: usize) -> Result<bool, DrrtError> {
        let Some(order) = node.topological() else {
            return Ok(false);
        };
        let todo: Vec<usize> = order
            .into_iter()
            .filter(|&s| s == r || node.ranked_above(s)[r])
            .collect();
        self.plan_in_order(node, &todo)
    }

    /// Plans the robots of `order` one after another (each against those ranked above it).
    fn plan_in_order(&mut self, node: &mut Node, order: &[usize]) -> Result<bool, DrrtError> {
        for &s in order {
            match self.plan_robot(node, s)? {
                Some(x) => {
                    node.pieces[s] = x.pieces;
                    node.ids[s] = x.id;
                    node.discs[s] = Some(x.discs);
                }
                None => {
                    self.blocked.get_or_insert(s);
                    return Ok(false);
                }
            }
        }
        Ok(true)
    }

    /// Robot `r`'s fastest timed path against the robots ranked above it in `node`.
    fn plan_robot(&mut self, node: &Node, r: usize) -> Result<Option<Planned>, DrrtError> {
        let planned = node.ranked_above(r);
        let key = (
            r,
            (0..planned.len())
                .filter(|&s| planned[s])
                .map(|s| node.ids[s])
                .collect::<Vec<u64>>(),
        );
        if let Some(x) = self.memo.get(&key) {
            return Ok(x.clone());
        }
        let discs = (0..planned.len())
            .map(|s| {
                if planned[s] {
                    node.discs[s].clone()
                } else {
                    None
                }
            })
            .collect();
        let p = self.p;
        let whole = 0..p.robots[r].segments.len();
        let above = Above {
            pieces: &node.pieces,
            planned: &planned,
            discs,
            ids: &node.ids,
        };
        let mut search = RobotSearch::new(
            p,
            self.checker,
            above,
            &mut self.caches[r],
            r,
            whole,
            0.0,
            self.options,
        );
        search.banned = &self.banned;
        search.checker.coarse = true;
        let found = search.run(self.stats);
        search.checker.coarse = false;
        let found = found?.map(|pieces| {
            self.next_id += 1;
            Planned {
                id: self.next_id,
                discs: Rc::new(SlotDiscs::of(p, r, &pieces, self.options.slot)),
                pieces,
            }
        });
        self.memo.insert(key, found.clone());
        Ok(found)
    }
}
