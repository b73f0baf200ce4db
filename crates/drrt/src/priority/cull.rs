//! Culling for the prioritized search: discs in the plane that contain a robot over a stretch
//! of time, so that most robot–robot checks end with one distance between two centres.
//!
//! A disc is built from the robot's [`Sweep`](crate::clearance::Sweep)s (where its base goes,
//! and how far any point of it can be from the base), so it is conservative: two robots whose
//! discs do not meet cannot touch. A planned robot's timed path gets one disc per time slot of
//! the safe-interval search ([`SlotDiscs`]), and one for where it rests once done.

use super::legs::{frozen_leg, still_leg};
use crate::clearance::planar;
use crate::leg::Leg;
use crate::problem::CompositeProblem;
use crate::timeline::Piece;
use hcsp_core::Pose;

/// Gap (m) added to the sum of two culling discs.
const DISC_GAP: f64 = 0.02;

/// A disc in the plane that contains a robot over some time: centre, radius.
#[derive(Clone, Copy, Debug)]
pub(super) struct Disc {
    c: [f64; 2],
    r: f64,
}

impl Disc {
    /// The disc of a robot (culling radius `r`) whose base stays within the bounding box of
    /// `points`.
    pub(super) fn around(points: impl Iterator<Item = [f64; 2]>, r: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for q in points {
            for i in 0..2 {
                lo[i] = lo[i].min(q[i]);
                hi[i] = hi[i].max(q[i]);
            }
        }
        let c = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        Self {
            c,
            r: r + 0.5 * planar(hi[0] - lo[0], hi[1] - lo[1]),
        }
    }

    /// Whether the two discs come within [`DISC_GAP`] of each other.
    pub(super) fn meets(&self, o: &Disc) -> bool {
        planar(self.c[0] - o.c[0], self.c[1] - o.c[1]) <= self.r + o.r + DISC_GAP
    }
}

/// The disc that contains robot `s` along every leg of `legs` (forward kinematics at each
/// leg's start, into the scratch `fk`).
pub(super) fn sweep_disc(p: &CompositeProblem, s: usize, legs: &[Leg], fk: &mut Vec<Pose>) -> Disc {
    let (mut points, mut rad) = (Vec::with_capacity(2 * legs.len()), 0.0_f64);
    for leg in legs {
        fk.resize(p.robots[s].model.link_count(), Pose::identity());
        p.robots[s].model.fk(&leg.from, fk);
        let sw = p.reach[s].sweep(leg, fk);
        points.extend([sw.from, sw.to]);
        rad = rad.max(sw.radius);
    }
    Disc::around(points.into_iter(), rad)
}

/// Per time slot of length `tau`, a disc that contains a robot following its timed path over
/// that slot; past the path's end, the disc of where it rests.
#[derive(Clone, Debug)]
pub(super) struct SlotDiscs {
    slots: Vec<Disc>,
    rest: Disc,
}

impl SlotDiscs {
    /// Robot `s` along `ps` (standing at `q` if `ps` is empty), in slots of `tau` seconds.
    pub(super) fn of(p: &CompositeProblem, s: usize, ps: &[Piece], tau: f64) -> Self {
        let mut fk = Vec::new();
        let end = ps.last().map_or(0.0, |x| x.t1);
        let n = (end / tau).ceil() as usize;
        let rest = match ps.last() {
            Some(_) => sweep_disc(p, s, &[frozen_leg(p, ps, s, end, end)], &mut fk),
            None => sweep_disc(p, s, &[still_leg(p.robots[s].start)], &mut fk),
        };
        let slots = (0..n)
            .map(|i| {
                let (a, b) = (i as f64 * tau, (i + 1) as f64 * tau);
                let lo = ps.partition_point(|x| x.t1 <= a);
                let mut legs: Vec<Leg> = ps[lo..]
                    .iter()
                    .take_while(|x| x.t0 < b)
                    .map(|x| {
                        let (t0, t1) = (a.max(x.t0), b.min(x.t1));
                        Leg {
                            from: x.at(t0),
                            to: x.at(t1),
                            ..still_leg(x.from)
                        }
                    })
                    .collect();
                if legs.is_empty() {
                    legs.push(frozen_leg(p, ps, s, a, b));
                }
                sweep_disc(p, s, &legs, &mut fk)
            })
            .collect();
        Self { slots, rest }
    }

    /// The disc over slot `i`.
    pub(super) fn at(&self, i: usize) -> &Disc {
        self.slots.get(i).unwrap_or(&self.rest)
    }

    /// Whether the disc over any slot of `first..=last` meets `me`.
    pub(super) fn any_meets(&self, me: &Disc, first: usize, last: usize) -> bool {
        (first..=last).any(|i| self.at(i).meets(me))
    }
}
