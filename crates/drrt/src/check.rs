//! Collision checking of composite motions: all robots move simultaneously, each along a
//! straight motion in its own configuration space at its own full speed (arriving early and
//! waiting for the slowest), all parameterised by the same time, so the check matches what will
//! be executed.

use crate::clearance::{PRIORITY_MARGIN, ROBOT_MARGIN, Sweep, may_meet, pair_samples};
use crate::leg::Leg;
use crate::problem::{ABSENT, CompositeProblem, interpolate, samples};
use geom::{Checker, Contact, ObjectFilter, ObjectLayout, RobotState};
use hcsp_core::{MovableId, Pose, RobotConfig, SIMULATION_HZ};
use std::collections::HashMap;

/// Reusable scratch for composite checks: FK buffers, a geom checker, the object layout.
#[derive(Debug)]
pub(crate) struct CompositeChecker {
    checker: Checker,
    fk: Vec<Vec<Pose>>,
    layout: ObjectLayout,
    /// Configuration checks run (one per robot state placed).
    pub(crate) checks: u64,
    /// Scratch: per robot its sweep over the edge being checked.
    sweeps: Vec<Sweep>,
    /// Scratch: the robot pairs that may meet, with their interior sample counts.
    pairs: Vec<(usize, usize, usize)>,
    /// Per robot: the configuration its `fk` buffer holds, if known (a robot that stands
    /// still through many checks is not placed again).
    fk_of: Vec<Option<RobotConfig>>,
    /// Whether robot–robot checks keep the prioritized search's wider margin
    /// ([`PRIORITY_MARGIN`]) instead of [`ROBOT_MARGIN`].
    pub(crate) coarse: bool,
    /// Whether [`check_window`](crate::timeline::check_window) also checks every robot against
    /// the world and itself at each 240 Hz instant, the instants the validator and an export
    /// sample: a contact shorter than prm's edge resolution may fall on one of those and on
    /// none of the resolution's samples.
    pub(crate) dense: bool,
}

impl CompositeChecker {
    /// A checker with geom's planning clearance between links and objects
    /// ([`Checker::planning`]).
    pub(crate) fn new(p: &CompositeProblem) -> Self {
        Self::with(p, Checker::planning())
    }

    /// A checker with the exact rule ([`Checker::new`], the validator's): for tests of what
    /// the sampling catches, apart from the clearance.
    #[cfg(test)]
    pub(crate) fn exact(p: &CompositeProblem) -> Self {
        Self::with(p, Checker::new())
    }

    fn with(p: &CompositeProblem, checker: Checker) -> Self {
        Self {
            checker,
            fk: p
                .robots
                .iter()
                .map(|t| vec![Pose::identity(); t.model.link_count()])
                .collect(),
            layout: p.layout.clone(),
            checks: 0,
            sweeps: Vec::with_capacity(p.robots.len()),
            pairs: Vec::new(),
            fk_of: vec![None; p.robots.len()],
            coarse: false,
            dense: false,
        }
    }

    /// The robot–robot margin in force.
    fn margin(&self) -> f64 {
        if self.coarse {
            PRIORITY_MARGIN
        } else {
            ROBOT_MARGIN
        }
    }

    /// geom's query counter.
    pub(crate) fn queries(&self) -> u64 {
        self.checker.counters().queries
    }

    /// Puts the objects where `objects` says, held ones (by the legs' segments) out of the
    /// world.
    fn place_objects(&mut self, p: &CompositeProblem, legs: &[Leg], objects: &[u32]) {
        for (i, &m) in p.movables.iter().enumerate() {
            let held = legs.iter().enumerate().any(|(r, l)| {
                p.robots[r].segments.len() > l.segment && p.held_slot[r][l.segment] == Some(i)
            });
            let idx = objects[i];
            if held || idx == ABSENT {
                self.layout.remove(m);
            } else {
                self.layout.set_pose(m, &p.poses[idx as usize]);
            }
        }
    }

    /// Checks the composite motion: the end point first (it is a new composite vertex), then the
    /// interior against the world and itself at prm's resolutions in bisection order, then each
    /// pair of robots that may meet densely enough that no contact can hide between samples
    /// ([`clearance`](crate::clearance)). Returns the first collision with its time fraction.
    pub(crate) fn check_motion(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        objects: &[u32],
    ) -> Option<(f64, Contact)> {
        self.place_objects(p, legs, objects);
        // Robots that stay are placed once.
        for (r, leg) in legs.iter().enumerate() {
            if !leg.moving {
                self.fk_to(p, r, &leg.from);
            }
        }
        // Each robot needs its own interior samples within its span of the edge.
        let n = legs
            .iter()
            .filter(|l| l.moving)
            .map(|l| match samples(&l.from, &l.to) {
                // A zero-length move (into a goal that repeats its start) needs no samples
                // of its own, however short its span.
                0 => 0,
                own => ((own as f64 + 1.0) / l.span.clamp(1e-9, 1.0)).ceil() as usize - 1,
            })
            .max()?;
        // The sweeps of the robots over the edge (from their start poses), and the pairs that
        // may come within the margin of each other.
        self.place(p, legs, 0.0);
        self.sweeps.clear();
        for (r, leg) in legs.iter().enumerate() {
            self.sweeps.push(p.reach[r].sweep(leg, &self.fk[r]));
        }
        self.pairs.clear();
        let margin = self.margin();
        for a in 0..legs.len() {
            for b in a + 1..legs.len() {
                if !(legs[a].moving || legs[b].moving) {
                    continue;
                }
                let (sa, sb) = (&self.sweeps[a], &self.sweeps[b]);
                if let Some(m) = pair_count((sa, &legs[a]), (sb, &legs[b]), margin) {
                    self.pairs.push((a, b, m));
                }
            }
        }
        self.place(p, legs, 1.0);
        if let Some(c) = self.world_at(p, legs) {
            return Some((1.0, c));
        }
        for i in 0..self.pairs.len() {
            let (a, b, _) = self.pairs[i];
            if let Some(c) = self.pair_at(p, legs, a, b) {
                return Some((1.0, c));
            }
        }
        if let Some(hit) = geom::check_edge(n, |t| {
            self.place(p, legs, t);
            self.world_at(p, legs)
        }) {
            return Some(hit);
        }
        for i in 0..self.pairs.len() {
            let (a, b, m) = self.pairs[i];
            let hit = geom::check_edge(m, |t| {
                for r in [a, b] {
                    self.place_one(p, legs, r, t);
                }
                self.pair_at(p, legs, a, b)
            });
            if hit.is_some() {
                return hit;
            }
        }
        None
    }

    /// Checks robot `me`'s leg against the legs of the robots `against` marks (each moving as
    /// its leg says, a robot that stays included) and, if `world`, against the world and
    /// itself; the other robots are not checked against the world or each other (they are already known to be
    /// free: the prioritized search plans one robot against robots planned before). Both ends
    /// are checked too (a leg here is a piece of a timed path, not a tree edge from a checked
    /// vertex). Same samples as [`check_motion`](Self::check_motion) and the same verdict;
    /// robot pairs are sampled in time order, skipping samples at which their bounding
    /// spheres provably stay apart (`pair_samples_in_order`).
    pub(crate) fn check_against(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        objects: &[u32],
        me: usize,
        against: &[bool],
        world: bool,
    ) -> Option<(f64, Contact)> {
        self.place_objects(p, legs, objects);
        // Only this robot and those it is checked against are placed.
        let involved = |r: usize| r == me || against[r];
        self.sweeps.clear();
        for (r, leg) in legs.iter().enumerate() {
            if involved(r) {
                self.fk_to(p, r, &leg.from);
                self.sweeps.push(p.reach[r].sweep(leg, &self.fk[r]));
            } else {
                self.sweeps.push(Sweep::default());
            }
        }
        self.pairs.clear();
        let margin = self.margin();
        for other in (0..legs.len()).filter(|&o| o != me && against[o]) {
            let (sm, so) = (&self.sweeps[me], &self.sweeps[other]);
            if let Some(m) = pair_count((sm, &legs[me]), (so, &legs[other]), margin) {
                self.pairs.push((me.min(other), me.max(other), m));
            }
        }
        let world = world && legs[me].moving;
        let world_samples = if world {
            samples(&legs[me].from, &legs[me].to)
        } else {
            0
        };
        for t in [0.0, 1.0] {
            if t > 0.0 {
                for r in (0..legs.len()).filter(|&r| involved(r)) {
                    self.place_one(p, legs, r, t);
                }
            }
            if world && let Some(c) = self.world_one(p, legs, me) {
                return Some((t, c));
            }
            for i in 0..self.pairs.len() {
                let (a, b, _) = self.pairs[i];
                if let Some(c) = self.pair_at(p, legs, a, b) {
                    return Some((t, c));
                }
            }
        }
        if world
            && let Some(hit) = geom::check_edge(world_samples, |t| {
                self.place_one(p, legs, me, t);
                self.world_one(p, legs, me)
            })
        {
            return Some(hit);
        }
        for i in 0..self.pairs.len() {
            let (a, b, m) = self.pairs[i];
            let speed = per_unit(&self.sweeps[a], &legs[a]) + per_unit(&self.sweeps[b], &legs[b]);
            if let Some(hit) = self.pair_samples_in_order(p, legs, (a, b), m, speed) {
                return Some(hit);
            }
        }
        None
    }

    /// The interior samples [`check_against`](Self::check_against) takes of the pair (`me`,
    /// `other`) on `legs`, or `None` if their sweeps keep them apart (no sample is checked).
    pub(crate) fn pair_sample_count(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        me: usize,
        other: usize,
    ) -> Option<usize> {
        let mut sweep = |r: usize| {
            self.fk_to(p, r, &legs[r].from);
            p.reach[r].sweep(&legs[r], &self.fk[r])
        };
        let (a, b) = (sweep(me), sweep(other));
        pair_count((&a, &legs[me]), (&b, &legs[other]), self.margin())
    }

    /// The pair (`me`, `other`) at fraction `t` of their legs, as
    /// [`check_against`](Self::check_against) checks it: the contact, or a lower bound on
    /// their distance ([`geom::Checker::robot_vs_robot_gap`]).
    pub(crate) fn pair_sample(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        (me, other): (usize, usize),
        t: f64,
    ) -> Result<f64, Contact> {
        for r in [me, other] {
            if legs[r].moving {
                self.place_one(p, legs, r, t);
            } else {
                self.fk_to(p, r, &legs[r].from);
            }
        }
        self.pair_gap_at(p, legs, me.min(other), me.max(other))
    }

    /// Robots `a` and `b` (placed by their legs) at the `m` interior samples `k / (m + 1)` of
    /// the legs, in time order; the first contact with its fraction.
    ///
    /// Samples at which the two robots' bounding spheres provably stay apart are skipped: their
    /// points together move at most `speed` per unit of the legs' fraction, so after a sample
    /// with sphere gap `g` ([`geom::Checker::robot_vs_robot_gap`]) the samples within `g` of
    /// relative motion would find the spheres apart, where the pair check answers "free"
    /// without looking further. The verdict is that of checking every sample (in whatever
    /// order); only which of several contacts is reported may differ, and the callers of
    /// [`check_against`](Self::check_against) use only whether there is one.
    fn pair_samples_in_order(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        (a, b): (usize, usize),
        m: usize,
        speed: f64,
    ) -> Option<(f64, Contact)> {
        // Rounding slack on the gap (metres): sphere tests are f64 at metre scale.
        const SLACK: f64 = 1e-9;
        let n = (m + 1) as f64;
        let mut k = 1;
        while k <= m {
            let t = k as f64 / n;
            for r in [a, b] {
                self.place_one(p, legs, r, t);
            }
            let gap = match self.pair_gap_at(p, legs, a, b) {
                Err(c) => return Some((t, c)),
                Ok(gap) => gap - SLACK,
            };
            // The next sample at which the points may have closed the gap.
            let skip = if gap > 0.0 && speed > 0.0 {
                (gap * n / speed).ceil().min(n) as usize
            } else {
                1
            };
            k += skip.max(1);
        }
        None
    }

    /// The moving robots of `legs` against the world and themselves at each 240 Hz instant
    /// strictly inside `(a, b)`, the legs' times (all spans 1): what [`dense`](Self::dense) adds.
    /// Returns the first contact with its fraction of the legs.
    pub(crate) fn check_instants(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        objects: &[u32],
        (a, b): (f64, f64),
    ) -> Option<(f64, Contact)> {
        if !legs.iter().any(|l| l.moving) || b <= a {
            return None;
        }
        self.place_objects(p, legs, objects);
        // The validator's instants are k / SIMULATION_HZ, computed the same way here.
        let first = (a * SIMULATION_HZ).floor() as u64;
        let last = (b * SIMULATION_HZ).ceil() as u64;
        for k in first..=last {
            let t = k as f64 / SIMULATION_HZ;
            if t <= a || t >= b {
                continue;
            }
            let f = (t - a) / (b - a);
            self.place(p, legs, f);
            if let Some(c) = self.world_at(p, legs) {
                return Some((f, c));
            }
        }
        None
    }

    /// Checks robot `me`'s leg against the world (objects as in `objects`, those held by any
    /// leg's segment removed) and, if its leg asks, itself: both ends and the interior at prm's
    /// resolutions. The other robots are not placed. The reference that
    /// [`world_hits_of`](Self::world_hits_of) is tested against.
    #[cfg(test)]
    pub(crate) fn check_world_of(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        objects: &[u32],
        me: usize,
    ) -> Option<(f64, Contact)> {
        self.place_objects(p, legs, objects);
        let leg = legs[me];
        let at = |t: f64, this: &mut Self| {
            let q = interpolate(&leg.from, &leg.to, t);
            this.fk_to(p, me, &q);
            this.world_one(p, legs, me)
        };
        for t in [0.0, 1.0] {
            if let Some(c) = at(t, self) {
                return Some((t, c));
            }
        }
        geom::check_edge(samples(&leg.from, &leg.to), |t| at(t, self))
    }

    /// Robot `me`'s leg against the world for every object layout at once: `None` if it meets
    /// the fixed scene (or itself, if its leg asks), else the (object slot, pose index) pairs
    /// it touches among the poses that each obstacle of its segment takes in the problem (its
    /// own held object is none). With a layout, the leg is free exactly when none of those is
    /// present there: the verdict of a check with that layout (`check_world_of`, kept for the
    /// tests), at the same samples,
    /// for one check of the edge instead of one per layout it is seen with.
    pub(crate) fn world_hits_of(
        &mut self,
        p: &CompositeProblem,
        leg: &Leg,
        me: usize,
    ) -> Option<Vec<(usize, u32)>> {
        let track = &p.robots[me];
        let held = track
            .segments
            .get(leg.segment)
            .and_then(|s| s.hold.as_ref());
        let held_slot = p.held_slot[me].get(leg.segment).copied().flatten();
        let obstacles = p.obstacles[me].get(leg.segment);
        // The poses not yet touched, by id in `pose_layout`, and those touched.
        let mut open: Vec<MovableId> = Vec::new();
        let mut pose_of: HashMap<MovableId, (usize, u32)> = HashMap::new();
        for (slot, poses) in p.pose_ids.iter().enumerate() {
            let obstacle = obstacles.is_none_or(|ids| ids.contains(&p.movables[slot]));
            if Some(slot) == held_slot || !obstacle {
                continue;
            }
            for &(idx, id) in poses {
                open.push(id);
                pose_of.insert(id, (slot, idx));
            }
        }
        let mut hits: Vec<(usize, u32)> = Vec::new();
        let mut touched: Vec<MovableId> = Vec::new();
        let mut at = |t: f64, this: &mut Self| {
            let q = interpolate(&leg.from, &leg.to, t);
            this.fk_to(p, me, &q);
            let s = RobotState {
                geometry: track.geometry,
                link_poses: &this.fk[me],
                held,
            };
            let blocked = this
                .checker
                .robot_vs_world(&s, p.scene, &p.pose_layout, ObjectFilter::None)
                .or_else(|| {
                    leg.self_check
                        .then(|| this.checker.self_collision(&s))
                        .flatten()
                });
            if blocked.is_some() {
                return blocked;
            }
            if !open.is_empty() {
                let only = ObjectFilter::Only(&open);
                this.checker
                    .objects_touched(&s, &p.pose_layout, only, &mut touched);
                open.retain(|id| !touched.contains(id));
                hits.extend(touched.iter().filter_map(|id| pose_of.get(id).copied()));
            }
            None
        };
        for t in [0.0, 1.0] {
            if at(t, self).is_some() {
                return None;
            }
        }
        if geom::check_edge(samples(&leg.from, &leg.to), |t| at(t, self)).is_some() {
            return None;
        }
        hits.sort_unstable();
        Some(hits)
    }

    /// Checks one robot's motion alone against the fixed scene (held object included) and, if
    /// asked, itself: what prm checks of an edge, for edges prm has not validated. The verdict
    /// is permanent (the scene does not move), so the search caches it per edge.
    pub(crate) fn check_solo(&mut self, p: &CompositeProblem, r: usize, leg: &Leg) -> bool {
        let track = &p.robots[r];
        let held = track
            .segments
            .get(leg.segment)
            .and_then(|s| s.hold.as_ref());
        let n = samples(&leg.from, &leg.to);
        let denom = n as f64 + 1.0;
        let free = |t: f64, me: &mut Self| {
            let q = interpolate(&leg.from, &leg.to, t);
            me.fk_to(p, r, &q);
            let s = RobotState {
                geometry: track.geometry,
                link_poses: &me.fk[r],
                held,
            };
            me.checker
                .robot_vs_world(&s, p.scene, &me.layout, ObjectFilter::None)
                .is_none()
                && !(leg.self_check && me.checker.self_collision(&s).is_some())
        };
        free(1.0, self) && geom::BisectionOrder::new(n).all(|k| free(k as f64 / denom, self))
    }

    /// Checks one composite configuration (all robots placed as in `legs` at fraction 0), with
    /// every robot treated as moving: the start of a search.
    pub(crate) fn check_state(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        objects: &[u32],
    ) -> Option<Contact> {
        self.place_objects(p, legs, objects);
        let moving: Vec<Leg> = legs
            .iter()
            .map(|l| Leg {
                moving: true,
                self_check: true,
                span: 1.0,
                to: l.from,
                ..*l
            })
            .collect();
        self.place(p, &moving, 0.0);
        if let Some(c) = self.world_at(p, &moving) {
            return Some(c);
        }
        (0..legs.len())
            .flat_map(|a| (a + 1..legs.len()).map(move |b| (a, b)))
            .find_map(|(a, b)| self.pair_at(p, &moving, a, b))
    }

    /// Robot `r` at fraction `t` of its leg (if it moves; a robot that stays is placed once).
    fn place_one(&mut self, p: &CompositeProblem, legs: &[Leg], r: usize, t: f64) {
        let leg = &legs[r];
        if leg.moving {
            let q = interpolate(&leg.from, &leg.to, (t / leg.span).min(1.0));
            self.fk_to(p, r, &q);
        }
    }

    /// Robot `r`'s link poses at `q` in its buffer (not recomputed if already there).
    fn fk_to(&mut self, p: &CompositeProblem, r: usize, q: &RobotConfig) {
        if self.fk_of[r].as_ref() != Some(q) {
            p.robots[r].model.fk(q, &mut self.fk[r]);
            self.fk_of[r] = Some(*q);
            self.checks += 1;
        }
    }

    /// All moving robots at fraction `t` of their legs.
    fn place(&mut self, p: &CompositeProblem, legs: &[Leg], t: f64) {
        for r in 0..legs.len() {
            self.place_one(p, legs, r, t);
        }
    }

    /// The moving robots, as placed, against the world and (if asked) themselves.
    fn world_at(&mut self, p: &CompositeProblem, legs: &[Leg]) -> Option<Contact> {
        (0..legs.len())
            .filter(|&r| legs[r].moving)
            .find_map(|r| self.world_one(p, legs, r))
    }

    /// Robot `r`, as placed, against the world and (if its leg asks) itself.
    fn world_one(&mut self, p: &CompositeProblem, legs: &[Leg], r: usize) -> Option<Contact> {
        let leg = &legs[r];
        let track = &p.robots[r];
        let s = RobotState {
            geometry: track.geometry,
            link_poses: &self.fk[r],
            held: track
                .segments
                .get(leg.segment)
                .and_then(|s| s.hold.as_ref()),
        };
        let filter = match p.obstacles[r].get(leg.segment) {
            Some(ids) => ObjectFilter::Only(ids),
            None => ObjectFilter::All,
        };
        if let Some(c) = self
            .checker
            .robot_vs_world(&s, p.scene, &self.layout, filter)
        {
            return Some(c);
        }
        if leg.self_check
            && let Some(c) = self.checker.self_collision(&s)
        {
            return Some(c);
        }
        None
    }

    /// Robots `a` and `b`, as placed, against each other with the margin (both geometries and
    /// what they hold grown by half of it).
    fn pair_at(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        a: usize,
        b: usize,
    ) -> Option<Contact> {
        let (sa, sb) = (
            pair_state(p, legs, a, &self.fk[a], self.coarse),
            pair_state(p, legs, b, &self.fk[b], self.coarse),
        );
        self.checker.robot_vs_robot(&sa, &sb)
    }

    /// [`pair_at`](Self::pair_at) with a lower bound on the robots' distance when they are
    /// apart ([`geom::Checker::robot_vs_robot_gap`]).
    fn pair_gap_at(
        &mut self,
        p: &CompositeProblem,
        legs: &[Leg],
        a: usize,
        b: usize,
    ) -> Result<f64, Contact> {
        let (sa, sb) = (
            pair_state(p, legs, a, &self.fk[a], self.coarse),
            pair_state(p, legs, b, &self.fk[b], self.coarse),
        );
        self.checker.robot_vs_robot_gap(&sa, &sb)
    }
}

/// How far a robot's points move per unit of the legs' time fraction (it moves over `span` of
/// it); 0 for a leg that stays.
fn per_unit(sweep: &Sweep, leg: &Leg) -> f64 {
    if leg.moving {
        sweep.length / leg.span.clamp(1e-9, 1.0)
    } else {
        0.0
    }
}

/// The interior samples a robot pair needs over its legs (each robot's sweep and leg), or
/// `None` if their sweeps keep them apart and no sample is needed.
fn pair_count(a: (&Sweep, &Leg), b: (&Sweep, &Leg), margin: f64) -> Option<usize> {
    may_meet(a.0, b.0, margin).then(|| pair_samples(per_unit(a.0, a.1), per_unit(b.0, b.1), margin))
}

/// Robot `r` as the robot–robot checks see it: its geometry and what it holds, inflated by
/// half the margin in force (the prioritized search's wider one if `coarse`).
fn pair_state<'x>(
    p: &'x CompositeProblem,
    legs: &[Leg],
    r: usize,
    fk: &'x [Pose],
    coarse: bool,
) -> RobotState<'x> {
    let (geometry, holds) = if coarse {
        (&p.coarse[r], &p.coarse_holds[r])
    } else {
        (&p.inflated[r], &p.inflated_holds[r])
    };
    RobotState {
        geometry,
        link_poses: fk,
        held: holds.get(legs[r].segment).and_then(Option::as_ref),
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may unwrap

    use super::*;
    use crate::clearance::pair_samples;
    use crate::problem::interpolate;
    use crate::timeline::tests::LINES;
    use crate::{RobotTrack, Segment};
    use geom::Shape;
    use hcsp_core::{BasePose, RobotId};
    use prm::{BaseRoadmap, BaseSpace, Params};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// An edge's world hits, checked once, give for every object layout the verdict of the
    /// check with that layout: robot 0 of the crossing drives random stretches of its line
    /// among boxes strewn along it (some on its way, some beside, some far), with random
    /// subsets of them present.
    #[test]
    fn world_hits_give_every_layouts_verdict() {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/crossing.ron");
        let sc = kin::Scenario::load(file).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(13);
        let mut next = move || rng.random::<f64>();
        let n = 10;
        let shapes: Vec<(MovableId, Shape)> = (0..n)
            .map(|i| (MovableId::new(i), Shape::cuboid(0.1, 0.1, 0.1)))
            .collect();
        let mut layout = ObjectLayout::new(&shapes).unwrap();
        for i in 0..n {
            // Along robot 0's line (y = 1, x from -2.2 to 0.8), up to 0.8 m off it.
            let (x, y) = (-2.2 + 3.0 * next(), 1.0 + 1.6 * (next() - 0.5));
            layout.set_pose(MovableId::new(i), &Pose::translation(x, y, 0.3 * next()));
        }
        let (s, g) = LINES[0];
        let space = BaseSpace::new(sc.problem().robots[0].base_limits);
        let map =
            BaseRoadmap::new(space, s, g, Params::default(), &mut |_: &BasePose| true).unwrap();
        let robot = RobotId::new(0);
        let action = sc.problem().plan.sequence(robot)[0];
        let seg = Segment::base(&map, sc.problem().robot(robot).home, action).completing();
        let track = RobotTrack {
            start: seg.config(seg.start),
            ..RobotTrack::of_scenario(&sc, robot, vec![seg])
        };
        let p = CompositeProblem::new(vec![track], sc.scene(), &layout, &[]).unwrap();
        let mut checker = CompositeChecker::new(&p);
        let home = sc.problem().robot(robot).home;
        let (mut free, mut blocked) = (0, 0);
        for _ in 0..60 {
            let at = |f: f64| BasePose::new(s.x + (g.x - s.x) * f, s.y, s.yaw);
            let (a, b) = (next(), next());
            let leg = Leg {
                segment: 0,
                from: RobotConfig {
                    base: at(a),
                    arm: home,
                },
                to: RobotConfig {
                    base: at(b),
                    arm: home,
                },
                moving: true,
                self_check: false,
                span: 1.0,
            };
            let hits = checker.world_hits_of(&p, &leg, 0);
            for _ in 0..8 {
                let objects: Vec<u32> = (0..n as u32)
                    .map(|i| if next() < 0.5 { i } else { ABSENT })
                    .collect();
                let reference = checker.check_world_of(&p, &[leg], &objects, 0).is_none();
                let from_hits = hits
                    .as_ref()
                    .is_some_and(|h| h.iter().all(|&(slot, pose)| objects[slot] != pose));
                assert_eq!(from_hits, reference, "leg {leg:?}, layout {objects:?}");
                if reference {
                    free += 1;
                } else {
                    blocked += 1;
                }
            }
        }
        // Both verdicts occur, so the comparison means something.
        assert!(free > 40 && blocked > 40, "{free} free, {blocked} blocked");
    }

    /// Skipping the samples at which two robots' bounding spheres provably stay apart gives
    /// the verdict of checking every sample: the crossing's two robots drive random stretches
    /// of their lines (at random spans, with the fine and the coarse margin), and the pair is
    /// checked at all `m` interior samples one by one as the reference.
    #[test]
    fn skipping_samples_by_sphere_gaps_keeps_every_verdict() {
        crate::timeline::tests::with_crossing(&[], |p| {
            let mut checker = CompositeChecker::new(p);
            let mut rng = ChaCha8Rng::seed_from_u64(29);
            let mut next = move || rng.random::<f64>();
            let (mut free, mut blocked, mut skipped) = (0, 0, 0_u64);
            for i in 0..400 {
                checker.coarse = i % 2 == 0;
                let legs: Vec<Leg> = (0..2)
                    .map(|r| {
                        let seg = &p.robots[r].segments[0];
                        let (s, g) = (seg.config(seg.start), seg.config(seg.goal));
                        let at = |f: f64| interpolate(&s, &g, f);
                        Leg {
                            segment: 0,
                            from: at(next()),
                            to: at(next()),
                            moving: true,
                            self_check: false,
                            span: 0.2 + 0.8 * next(),
                        }
                    })
                    .collect();
                for (r, leg) in legs.iter().enumerate() {
                    checker.fk_to(p, r, &leg.from);
                }
                let per_unit = |r: usize| {
                    let sw = p.reach[r].sweep(&legs[r], &checker.fk[r]);
                    sw.length / legs[r].span
                };
                let (u0, u1) = (per_unit(0), per_unit(1));
                let m = pair_samples(u0, u1, checker.margin());
                let reference = (1..=m).any(|k| {
                    let t = k as f64 / (m + 1) as f64;
                    for r in 0..2 {
                        checker.place_one(p, &legs, r, t);
                    }
                    checker.pair_at(p, &legs, 0, 1).is_some()
                });
                let before = checker.queries();
                let hit = checker.pair_samples_in_order(p, &legs, (0, 1), m, u0 + u1);
                assert_eq!(hit.is_some(), reference, "legs {legs:?}, {m} samples");
                skipped += (m as u64).saturating_sub(checker.queries() - before);
                if reference {
                    blocked += 1;
                } else {
                    free += 1;
                }
            }
            // Both verdicts occur, and samples were skipped, so the comparison means something.
            assert!(free > 50 && blocked > 50, "{free} free, {blocked} blocked");
            assert!(skipped > 1000, "{skipped} samples skipped");
        });
    }
}
