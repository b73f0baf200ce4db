//! What is safe for the robot being searched: the world along an edge (checked once per edge
//! against the fixed scene and every pose each object takes, so that any object layout's
//! verdict is a lookup), the robots ranked above it along a timed piece, and the safe
//! intervals of a roadmap vertex (the runs of time slots in which it may stand there).

use super::cache::PairVerdicts;
use super::cull::Disc;
use super::legs::{frozen_leg, still_leg};
use super::sipp::RobotSearch;
use crate::leg::Leg;
use crate::problem::CompositeProblem;
use crate::timeline::Piece;
use hcsp_core::{Pose, RobotConfig};
use prm::VertexId;
use std::rc::Rc;

/// What the time-ordered sweep of one vertex against one robot ranked above knows so far
/// ([`RobotSearch::stays_clear_swept`]).
struct PairSweep {
    /// No sample before this time can touch: the last checked sample's sphere gap, spent at
    /// the other robot's top speed.
    free_until: f64,
    /// The other robot's segment and configuration at the last checked sample, and whether it
    /// touched there (a robot that waits gives the same verdict throughout its wait).
    last: Option<(usize, RobotConfig, bool)>,
}

/// The time until which robot `s`, from time `t` in its piece `piece` of `ps`, cannot have
/// moved any of its points by `gap` (less a rounding slack), capped where its segment (and
/// so what it holds) changes and where its path ends; `t` itself if the gap is none.
fn free_until(p: &CompositeProblem, ps: &[Piece], s: usize, piece: usize, t: f64, gap: f64) -> f64 {
    // Sphere tests are f64 at metre scale.
    const SLACK: f64 = 1e-9;
    let mut budget = gap - SLACK;
    let Some(first) = ps.get(piece) else {
        return t;
    };
    if budget <= 0.0 {
        return t;
    }
    let mut at = t;
    for x in &ps[piece..] {
        if x.segment != first.segment {
            return at;
        }
        let from = at.max(x.t0);
        if x.moving() {
            if x.t1 <= x.t0 {
                return from;
            }
            let speed = p.reach[s].length_bound(&x.from, &x.to) / (x.t1 - x.t0);
            let spent = speed * (x.t1 - from);
            if spent >= budget {
                return from + budget / speed;
            }
            budget -= spent;
        }
        at = x.t1;
    }
    at
}

/// `a`, the ends of the pieces of `ps` strictly between, `b`: the stretches over which that
/// robot moves linearly.
fn piece_cuts(ps: &[Piece], a: f64, b: f64) -> Vec<f64> {
    let lo = ps.partition_point(|x| x.t1 <= a);
    let mut cuts = vec![a];
    cuts.extend(ps[lo..].iter().map(|x| x.t1).take_while(|&t| t < b));
    cuts.push(b);
    cuts
}

impl RobotSearch<'_, '_> {
    /// The objects where they are at time `t` for the robot in segment `k`: the planned
    /// robots' releases by then, and this robot's own releases before segment `k`.
    pub(super) fn objects_at(&self, k: usize, t: f64) -> Vec<u32> {
        let p = self.p;
        let mut objects = p.initial_objects.clone();
        for &(when, slot, pose) in &self.releases {
            if when > t {
                break;
            }
            objects[slot] = pose;
        }
        for j in 0..k {
            if let Some((slot, pose)) = p.releases[self.r][j] {
                objects[slot] = pose;
            }
        }
        objects
    }

    /// The objects as this robot's world check sees them at time `t`: where they are, and
    /// absent while a planned robot holds one (so that a verdict cached by this layout holds
    /// whenever it recurs).
    fn world_at(&self, k: usize, t: f64) -> Vec<u32> {
        let p = self.p;
        let mut objects = self.objects_at(k, t);
        for s in (0..p.robots.len()).filter(|&s| self.dynamic[s]) {
            let leg = frozen_leg(p, &self.frozen[s], s, t, t);
            if let Some(Some(slot)) = p.held_slot[s].get(leg.segment) {
                objects[*slot] = crate::problem::ABSENT;
            }
        }
        objects
    }

    /// Whether the robot's `piece` (in segment `k`) keeps clear of the planned robots, checked
    /// on each stretch between the planned robots' piece boundaries; with the world too if
    /// `world`.
    fn piece_free(&mut self, k: usize, piece: &Piece, world: bool) -> bool {
        let me = self.disc_of(piece);
        self.piece_free_in(k, piece, world, &me)
    }

    /// A disc that contains this robot along `piece`.
    fn disc_of(&mut self, piece: &Piece) -> Disc {
        let r = self.r;
        let leg = Leg {
            from: piece.from,
            to: piece.to,
            moving: piece.moving(),
            ..still_leg(piece.from)
        };
        self.fk
            .resize(self.p.robots[r].model.link_count(), Pose::identity());
        self.p.robots[r].model.fk(&piece.from, &mut self.fk);
        let sw = self.p.reach[r].sweep(&leg, &self.fk);
        Disc::around([sw.from, sw.to].into_iter(), sw.radius)
    }

    /// Whether any planned robot's disc meets `me` in a slot of `[t0, t1]`.
    fn near(&self, me: &Disc, t0: f64, t1: f64) -> bool {
        let tau = self.options.slot;
        let first = ((t0 / tau).floor() as usize).min(self.horizon);
        let last = ((t1 / tau).floor() as usize).min(self.horizon);
        (0..self.p.robots.len())
            .filter(|&s| self.dynamic[s])
            .any(|s| {
                self.discs[s]
                    .as_ref()
                    .is_some_and(|d| d.any_meets(me, first, last))
            })
    }

    /// [`piece_free`](Self::piece_free) with the robot's disc along the piece given.
    fn piece_free_in(&mut self, k: usize, piece: &Piece, world: bool, me: &Disc) -> bool {
        let (t0, t1) = (piece.t0, piece.t1);
        if !world && !self.near(me, t0, t1) {
            return true;
        }
        let cuts = self.cuts(t0, t1);
        for w in cuts.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b <= a && cuts.len() > 2 {
                continue;
            }
            let objects = self.objects_at(k, a);
            self.set_legs(k, piece, a, b);
            let dynamic = std::mem::take(&mut self.dynamic);
            let hit = self
                .checker
                .check_against(self.p, &self.legs, &objects, self.r, &dynamic, world);
            self.dynamic = dynamic;
            if hit.is_some() {
                return false;
            }
        }
        true
    }

    /// Whether crossing the edge `v → u` of segment `k` as `piece` is free: not banned, the
    /// world once per edge (cached across this robot's searches), the robots ranked above
    /// every time.
    pub(super) fn move_free(
        &mut self,
        k: usize,
        v: VertexId,
        u: VertexId,
        piece: &Piece,
        validated: bool,
    ) -> bool {
        let r = self.r;
        if self
            .banned
            .iter()
            .any(|b| b.forbids(r, k, &piece.from, &piece.to))
        {
            return false;
        }
        // The object layouts the piece sees: at its start and after each change of the robots
        // ranked above (objects are placed or taken only at their piece boundaries).
        let mut layouts = vec![self.world_at(k, piece.t0)];
        let lo = self.boundaries.partition_point(|&b| b <= piece.t0);
        let hi = self.boundaries.partition_point(|&b| b < piece.t1);
        // Empty for a zero-length piece at a boundary (lo > hi): a gate's edge.
        let changes: Vec<f64> = self.boundaries.get(lo..hi).unwrap_or_default().to_vec();
        for t in changes.into_iter().chain([piece.t1]) {
            let o = self.world_at(k, t);
            if !layouts.contains(&o) {
                layouts.push(o);
            }
        }
        if layouts.len() > 1 {
            // Free of every layout along the whole edge (each verdict cached) is free of the
            // layout at each instant; else check the world stretch by stretch.
            let free = layouts
                .into_iter()
                .all(|o| self.world_free(k, (v, u), o, piece, false));
            return self.piece_free(k, piece, !free);
        }
        let o = layouts.pop().unwrap_or_default();
        self.world_free(k, (v, u), o, piece, validated) && self.piece_free(k, piece, false)
    }

    /// The edge `v → u` of segment `k`, crossed as `piece`, against the world with the
    /// objects as `objects` say. The edge is checked once against the fixed scene and every
    /// pose each object takes (cached); a layout's verdict is then whether any of the poses it
    /// touches is where an object is in `objects`.
    fn world_free(
        &mut self,
        k: usize,
        (v, u): (VertexId, VertexId),
        objects: Vec<u32>,
        piece: &Piece,
        validated: bool,
    ) -> bool {
        if validated {
            return true;
        }
        let key = (k, v, u);
        if !self.world.contains_key(&key) {
            self.set_legs(k, piece, piece.t0, piece.t1);
            let hits = self
                .checker
                .world_hits_of(self.p, &self.legs[self.r], self.r);
            self.world.insert(key, hits);
        }
        match self.world.get(&key) {
            Some(Some(hits)) => hits.iter().all(|&(slot, pose)| objects[slot] != pose),
            _ => false,
        }
    }

    /// Fills `self.legs` for the stretch `[a, b]`: this robot along `piece`, the planned robots
    /// along theirs, the others at their starts.
    fn set_legs(&mut self, k: usize, piece: &Piece, a: f64, b: f64) {
        let p = self.p;
        self.legs.clear();
        for s in 0..p.robots.len() {
            let leg = if s == self.r {
                let moving = piece.moving();
                Leg {
                    segment: k,
                    from: piece.at(a),
                    to: piece.at(b),
                    moving,
                    self_check: moving
                        && p.robots[s].segments[k].needs_self_check(prm::EdgeState::Unknown),
                    span: 1.0,
                }
            } else if self.planned[s] {
                frozen_leg(p, &self.frozen[s], s, a, b)
            } else {
                still_leg(p.robots[s].start)
            };
            self.legs.push(leg);
        }
    }

    /// `t0`, the planned robots' piece boundaries strictly between, `t1`: the stretches over
    /// which every robot moves linearly.
    fn cuts(&self, t0: f64, t1: f64) -> Vec<f64> {
        let lo = self.boundaries.partition_point(|&b| b <= t0);
        let hi = self.boundaries.partition_point(|&b| b < t1);
        std::iter::once(t0)
            .chain(self.boundaries[lo..hi].iter().copied())
            .chain(std::iter::once(t1))
            .collect()
    }

    /// The robot standing at vertex `v` of segment `k` over `[a, b]`, as a piece.
    fn standing(&self, k: usize, v: VertexId, (a, b): (f64, f64)) -> Piece {
        let q = self.p.robots[self.r].segments[k].config(v);
        Piece {
            t0: a,
            t1: b,
            segment: k,
            from: q,
            to: q,
            arrives: false,
        }
    }

    /// Whether the robot, standing at vertex `v` of segment `k` over `[a, b]`, keeps clear of
    /// robot `s` alone, checked stretch by stretch between `s`'s piece boundaries (so the
    /// verdict depends on nobody else).
    fn stay_clear_of(&mut self, k: usize, v: VertexId, s: usize, (a, b): (f64, f64)) -> bool {
        let stay = self.standing(k, v, (a, b));
        let cuts = piece_cuts(&self.frozen[s], a, b);
        self.one.clear();
        self.one.extend((0..self.p.robots.len()).map(|o| o == s));
        // Robot against robot only: where the objects lie does not enter the verdict.
        let objects = &self.p.initial_objects;
        for w in cuts.windows(2) {
            self.set_legs(k, &stay, w[0], w[1]);
            if self
                .checker
                .check_against(self.p, &self.legs, objects, self.r, &self.one, false)
                .is_some()
            {
                return false;
            }
        }
        true
    }

    /// [`stay_clear_of`](Self::stay_clear_of)'s verdict over `[a, b]`, from the same samples
    /// (per stretch between `s`'s piece boundaries, the pair's end points and interior samples
    /// of [`CompositeChecker::check_against`](crate::check::CompositeChecker::check_against))
    /// taken in time order, carrying `sweep` from one call to the next (later `[a, b]` only):
    /// a sample before `sweep.free_until` is not checked (the two robots' bounding spheres
    /// provably stay apart there, where the pair check answers "free" without looking
    /// further), nor one where `s` stands as it stood at the last checked sample.
    fn stays_clear_swept(
        &mut self,
        k: usize,
        v: VertexId,
        s: usize,
        (a, b): (f64, f64),
        sweep: &mut PairSweep,
    ) -> bool {
        let stay = self.standing(k, v, (a, b));
        let frozen = self.frozen;
        let ps = &frozen[s];
        let cuts = piece_cuts(ps, a, b);
        for w in cuts.windows(2) {
            let (w0, w1) = (w[0], w[1]);
            self.set_legs(k, &stay, w0, w1);
            let Some(m) = self
                .checker
                .pair_sample_count(self.p, &self.legs, self.r, s)
            else {
                continue;
            };
            let leg = self.legs[s];
            let piece = ps.partition_point(|x| x.t1 <= w0);
            let denom = m as f64 + 1.0;
            for j in 0..=m + 1 {
                let f = j as f64 / denom;
                let t = w0 + f * (w1 - w0);
                if t < sweep.free_until {
                    continue;
                }
                let at = if leg.moving {
                    crate::problem::interpolate(&leg.from, &leg.to, f)
                } else {
                    leg.from
                };
                let touches = match sweep.last {
                    Some((segment, q, touches)) if segment == leg.segment && q == at => touches,
                    _ => {
                        let out = self.checker.pair_sample(self.p, &self.legs, (self.r, s), f);
                        if let Ok(gap) = out {
                            sweep.free_until = free_until(self.p, ps, s, piece, t, gap);
                        }
                        sweep.last = Some((leg.segment, at, out.is_err()));
                        out.is_err()
                    }
                };
                if touches {
                    return false;
                }
            }
        }
        true
    }

    /// Where the robot may stand at vertex `v` of segment `k` as far as robot `s` alone is
    /// concerned, slot by slot along `s`'s timed path and once for where `s` rests. Cached
    /// by `s`'s plan id across this robot's searches: most searches of the priority tree
    /// re-plan a robot against robots whose plans did not change.
    fn verdicts_against(&mut self, k: usize, v: VertexId, s: usize) -> Rc<PairVerdicts> {
        let key = (k, v, self.ids[s]);
        if let Some(x) = self.pairs.get(&key) {
            return x.clone();
        }
        let tau = self.options.slot;
        let q = self.p.robots[self.r].segments[k].config(v);
        let me = self.disc_of(&Piece {
            t0: 0.0,
            t1: tau,
            segment: k,
            from: q,
            to: q,
            arrives: false,
        });
        let Some(discs) = self.discs[s].clone() else {
            return Rc::new(PairVerdicts::default());
        };
        let ps = &self.frozen[s];
        let end = ps.last().map_or(0.0, |x| x.t1);
        let n = (end / tau).ceil() as usize;
        // One sweep forward in time over the slots whose discs meet: a sample's sphere gap
        // spares the samples after it, in this slot and the next ones, that `s` cannot reach
        // in time to close it.
        let mut sweep = PairSweep {
            free_until: f64::NEG_INFINITY,
            last: None,
        };
        let mut unsafe_slots = Vec::with_capacity(n);
        for i in 0..n {
            if !discs.at(i).meets(&me) {
                unsafe_slots.push(false);
                continue;
            }
            let (a, b) = (i as f64 * tau, (i + 1) as f64 * tau);
            unsafe_slots.push(!self.stays_clear_swept(k, v, s, (a, b), &mut sweep));
        }
        let rest_unsafe = discs.at(n).meets(&me)
            && !self.stay_clear_of(k, v, s, (n as f64 * tau, (n + 1) as f64 * tau));
        let out = Rc::new(PairVerdicts {
            unsafe_slots,
            rest_unsafe,
        });
        self.pairs.insert(key, out.clone());
        out
    }

    /// The safe intervals of vertex `v` of segment `k` (computed on first use): the runs of
    /// slots that are safe against every robot ranked above.
    pub(super) fn intervals_of(&mut self, k: usize, v: VertexId) -> Vec<(f64, f64)> {
        if let Some(x) = self.intervals.get(&(k, v)) {
            return x.clone();
        }
        let tau = self.options.slot;
        let above: Vec<usize> = (0..self.p.robots.len())
            .filter(|&s| self.dynamic[s])
            .collect();
        let verdicts: Vec<Rc<PairVerdicts>> = above
            .into_iter()
            .map(|s| self.verdicts_against(k, v, s))
            .collect();
        let mut out: Vec<(f64, f64)> = Vec::new();
        let mut open: Option<f64> = None;
        for i in 0..=self.horizon {
            let a = i as f64 * tau;
            let safe = verdicts.iter().all(|x| !x.unsafe_at(i));
            match (safe, open) {
                (true, None) => open = Some(a),
                (false, Some(from)) => {
                    out.push((from, a));
                    open = None;
                }
                _ => {}
            }
        }
        if let Some(from) = open {
            out.push((from, f64::INFINITY));
        }
        self.intervals.insert((k, v), out.clone());
        out
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may unwrap

    use super::super::PriorityOptions;
    use super::super::cache::RobotCache;
    use super::super::cull::SlotDiscs;
    use super::super::sipp::Above;
    use super::*;
    use crate::check::CompositeChecker;
    use crate::timeline::tests::with_crossing;
    use hcsp_core::{ArmConfig, BasePose};
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The time-ordered sweep over a vertex's slots (samples spared by sphere gaps, across
    /// slots, and where the other robot stands as it stood) gives the verdict of checking
    /// every slot on its own: robot 1 of the crossing drives random timed paths around robot
    /// 0's two vertices (base and arm moving, with waits), and each slot whose discs meet is
    /// checked both ways.
    #[test]
    fn the_swept_verdicts_are_those_of_every_slot_checked_alone() {
        with_crossing(&[], |p| {
            let mut rng = ChaCha8Rng::seed_from_u64(41);
            let mut next = move || rng.random::<f64>();
            let options = PriorityOptions::default();
            let seg = &p.robots[0].segments[0];
            let spots = [seg.config(seg.start), seg.config(seg.goal)];
            let (mut safe, mut blocked) = (0, 0);
            for path in 0..12 {
                // Waypoints within 1.6 m of one of robot 0's vertices, arm swung at random.
                let around = spots[path % 2].base;
                let home = p.robots[1].start.arm;
                let waypoint = |next: &mut dyn FnMut() -> f64| RobotConfig {
                    base: BasePose::new(
                        around.x + 3.2 * (next() - 0.5),
                        around.y + 3.2 * (next() - 0.5),
                        6.0 * next(),
                    ),
                    arm: ArmConfig(std::array::from_fn(|j| home.0[j] + 0.6 * (next() - 0.5))),
                };
                let mut pieces = Vec::new();
                let (mut t, mut q) = (0.0, waypoint(&mut next));
                for leg in 0..6 {
                    let to = waypoint(&mut next);
                    let d = p.duration(1, &q, &to);
                    pieces.push(Piece {
                        t0: t,
                        t1: t + d,
                        segment: 0,
                        from: q,
                        to,
                        arrives: false,
                    });
                    (t, q) = (t + d, to);
                    if leg % 2 == 1 {
                        pieces.push(Piece {
                            t0: t,
                            t1: t + 0.3 + 2.0 * next(),
                            segment: 0,
                            from: q,
                            to: q,
                            arrives: false,
                        });
                        t = pieces[pieces.len() - 1].t1;
                    }
                }
                let frozen = vec![Vec::new(), pieces];
                let discs = Rc::new(SlotDiscs::of(p, 1, &frozen[1], options.slot));
                let mut checker = CompositeChecker::new(p);
                checker.coarse = true;
                let mut cache = RobotCache::default();
                let above = Above {
                    pieces: &frozen,
                    planned: &[false, true],
                    discs: vec![None, Some(discs.clone())],
                    ids: &[1, 2],
                };
                let mut search =
                    RobotSearch::new(p, &mut checker, above, &mut cache, 0, 0..1, 0.0, &options);
                for v in [seg.start, seg.goal] {
                    let swept = search.verdicts_against(0, v, 1);
                    let q = seg.config(v);
                    let me = search.disc_of(&Piece {
                        t0: 0.0,
                        t1: options.slot,
                        segment: 0,
                        from: q,
                        to: q,
                        arrives: false,
                    });
                    for (i, &unsafe_swept) in swept.unsafe_slots.iter().enumerate() {
                        if !discs.at(i).meets(&me) {
                            assert!(!unsafe_swept, "path {path}, slot {i}: culled yet unsafe");
                            continue;
                        }
                        let tau = options.slot;
                        let window = (i as f64 * tau, (i + 1) as f64 * tau);
                        let alone = !search.stay_clear_of(0, v, 1, window);
                        assert_eq!(unsafe_swept, alone, "path {path}, vertex {v:?}, slot {i}");
                        if alone {
                            blocked += 1;
                        } else {
                            safe += 1;
                        }
                    }
                }
            }
            // Both verdicts occur among the slots checked, so the comparison means something.
            assert!(
                safe > 30 && blocked > 30,
                "{safe} safe, {blocked} unsafe slots"
            );
        });
    }
}
