//! Timed composite paths: per robot a sequence of pieces (straight motions and waits, time-linear),
//! checked against each other at the edge resolution; re-timing that removes unneeded waits.

use crate::DrrtError;
use crate::check::CompositeChecker;
use crate::leg::Leg;
use crate::problem::{CompositeProblem, interpolate};
use geom::Contact;
use hcsp_core::Deadline;
use hcsp_core::RobotConfig;
use prm::VertexId;

/// One piece of a robot's timed path: from `from` at `t0` to `to` at `t1`, linear in time (a
/// wait if they are equal), in segment `segment`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Piece {
    pub(crate) t0: f64,
    pub(crate) t1: f64,
    pub(crate) segment: usize,
    pub(crate) from: RobotConfig,
    pub(crate) to: RobotConfig,
    /// Whether the robot reaches the goal of `segment` at `t1`.
    pub(crate) arrives: bool,
}

impl Piece {
    pub(crate) fn moving(&self) -> bool {
        self.from != self.to
    }
    pub(crate) fn at(&self, t: f64) -> RobotConfig {
        if self.t1 <= self.t0 {
            return self.to;
        }
        interpolate(
            &self.from,
            &self.to,
            ((t - self.t0) / (self.t1 - self.t0)).clamp(0.0, 1.0),
        )
    }
}

/// Pieces of the path of tree states with arrival times: on each composite edge a robot moves
/// at its own full speed, then waits for the edge to end.
pub(crate) fn pieces_of(p: &CompositeProblem, timeline: &[(f64, Vec<u32>)]) -> Vec<Vec<Piece>> {
    let nr = p.robots.len();
    let mut out = vec![Vec::new(); nr];
    for w in timeline.windows(2) {
        let ((t0, s0), (t1, s1)) = (&w[0], &w[1]);
        for (r, pieces) in out.iter_mut().enumerate() {
            let (k0, v0) = (s0[2 * r] as usize, VertexId::new(s0[2 * r + 1] as usize));
            let (k1, v1) = (s1[2 * r] as usize, VertexId::new(s1[2 * r + 1] as usize));
            let (q0, q1) = (p.config_at(r, k0, v0), p.config_at(r, k1, v1));
            if (k0, v0) == (k1, v1) {
                pieces.push(Piece {
                    t0: *t0,
                    t1: *t1,
                    segment: k0,
                    from: q0,
                    to: q0,
                    arrives: false,
                });
                continue;
            }
            let arrive = (t0 + p.duration(r, &q0, &q1)).min(*t1);
            pieces.push(Piece {
                t0: *t0,
                t1: arrive,
                segment: k0,
                from: q0,
                to: q1,
                arrives: k1 != k0 || p.done_at(r, k1, v1),
            });
            if arrive < *t1 {
                pieces.push(Piece {
                    t0: arrive,
                    t1: *t1,
                    segment: k1,
                    from: q1,
                    to: q1,
                    arrives: false,
                });
            }
        }
    }
    out
}

/// Per robot, per segment: when its goal is reached (`NaN` if never).
pub(crate) fn segment_ends(p: &CompositeProblem, pieces: &[Vec<Piece>]) -> Vec<Vec<f64>> {
    pieces
        .iter()
        .zip(&p.robots)
        .map(|(ps, track)| {
            let mut ends = vec![f64::NAN; track.segments.len()];
            for piece in ps.iter().filter(|x| x.arrives) {
                if let Some(e) = ends.get_mut(piece.segment) {
                    *e = piece.t1;
                }
            }
            ends
        })
        .collect()
}

/// Whether the segment ends respect every ordering (`after` reaches its goal no earlier than
/// `before` does).
pub(crate) fn orderings_hold(p: &CompositeProblem, ends: &[Vec<f64>]) -> bool {
    p.waits_for.iter().enumerate().all(|(r, segs)| {
        segs.iter().enumerate().all(|(k, befores)| {
            befores
                .iter()
                .all(|&(rb, kb)| ends[r][k] >= ends[rb][kb] - 1e-12)
        })
    })
}

/// Checks the timed paths for collisions from time `from` on (objects placed by what happened
/// before). Between consecutive piece boundaries of all robots every robot moves linearly; each
/// such interval is checked at the edge resolution.
pub(crate) fn check_timeline(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &[Vec<Piece>],
    from: f64,
) -> Option<(f64, Contact)> {
    check_window(p, checker, pieces, from, f64::INFINITY)
}

/// [`check_timeline`] over the intervals that overlap `[from, until)` only: enough when the
/// timed paths changed only inside that window (objects are placed by the whole history).
pub(crate) fn check_window(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &[Vec<Piece>],
    from: f64,
    until: f64,
) -> Option<(f64, Contact)> {
    check_window_of(p, checker, pieces, (from, until), None)
}

/// [`check_window`], of robot `only` if given: it against the world, itself and every other
/// robot ([`CompositeChecker::check_against`]), the others not against the world or each other.
/// Enough when only that robot's timing changed and the rest was free before (their motions
/// are the same, and so are the objects they meet, if the robot places nothing at another
/// time: see [`shorten_waits`]).
pub(crate) fn check_window_of(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &[Vec<Piece>],
    (from, until): (f64, f64),
    only: Option<usize>,
) -> Option<(f64, Contact)> {
    let nr = p.robots.len();
    let against: Vec<bool> = (0..nr).map(|o| Some(o) != only).collect();
    let mut times: Vec<f64> = pieces.iter().flatten().flat_map(|x| [x.t0, x.t1]).collect();
    times.push(from);
    times.sort_by(f64::total_cmp);
    times.dedup();
    let mut objects = p.initial_objects.clone();
    let mut cursor = vec![0usize; nr];
    let mut legs: Vec<Leg> = Vec::with_capacity(nr);
    for w in times.windows(2) {
        let (a, b) = (w[0], w[1]);
        if b <= a {
            continue;
        }
        if a >= until {
            break;
        }
        legs.clear();
        for r in 0..nr {
            let ps = &pieces[r];
            // Apply releases of the pieces that ended by `a`, then find the piece over [a, b].
            while cursor[r] < ps.len() && ps[cursor[r]].t1 <= a {
                let x = &ps[cursor[r]];
                if x.arrives
                    && let Some((slot, pose)) = p.releases[r].get(x.segment).copied().flatten()
                {
                    objects[slot] = pose;
                }
                cursor[r] += 1;
            }
            let leg = match ps.get(cursor[r]) {
                Some(x) => Leg {
                    segment: x.segment,
                    from: x.at(a),
                    to: x.at(b),
                    moving: x.moving(),
                    self_check: x.moving()
                        && p.robots[r]
                            .segments
                            .get(x.segment)
                            .is_some_and(|s| s.needs_self_check(prm::EdgeState::Unknown)),
                    span: 1.0,
                },
                None => resting_leg(p, ps, r),
            };
            legs.push(leg);
        }
        if b <= from || legs.iter().all(|l| !l.moving) {
            continue;
        }
        let hit = match only {
            None => checker.check_motion(p, &legs, &objects),
            Some(r) => checker.check_against(p, &legs, &objects, r, &against, true),
        };
        if let Some((s, c)) = hit {
            return Some((a + s * (b - a), c));
        }
        if checker.dense
            && let Some((s, c)) = checker.check_instants(p, &legs, &objects, (a, b))
        {
            return Some((a + s * (b - a), c));
        }
    }
    None
}

/// Robot `r` after its timed path `ps` (or before it, if empty): standing where the path ends,
/// in its last segment once it has arrived there (holding what that segment holds).
pub(crate) fn resting_leg(p: &CompositeProblem, ps: &[Piece], r: usize) -> Leg {
    let (segment, q) = match ps.last() {
        Some(x) => (
            if x.arrives {
                p.robots[r].segments.len().saturating_sub(1).max(x.segment)
            } else {
                x.segment
            },
            x.to,
        ),
        None => (0, p.robots[r].start),
    };
    Leg {
        segment,
        from: q,
        to: q,
        moving: false,
        self_check: false,
        span: 1.0,
    }
}

/// Removes waits that are not needed: for each robot, each wait is shortened (fully, else by
/// a half, a quarter or an eighth) if the whole re-timed plan stays collision-free and respects
/// the orderings. Later pieces of that robot move earlier with it. [`DrrtError::TimeLimit`] if
/// the deadline passes first (it never cuts the work short: that would make the plan depend on
/// the machine's speed).
pub(crate) fn shorten_waits(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &mut [Vec<Piece>],
    deadline: &Deadline,
) -> Result<u64, DrrtError> {
    let mut removed = 0;
    for r in 0..pieces.len() {
        let mut i = 0;
        while i < pieces[r].len() {
            if deadline.passed() {
                return Err(DrrtError::TimeLimit {
                    iterations: removed as usize,
                    nodes: 0,
                });
            }
            let x = pieces[r][i];
            let is_last = i + 1 == pieces[r].len();
            if x.moving() || x.t1 <= x.t0 || is_last {
                i += 1;
                continue;
            }
            let wait = x.t1 - x.t0;
            // Where the robot puts an object down after the wait: it lies there `cut` earlier.
            let releases: Vec<f64> = pieces[r][i + 1..]
                .iter()
                .filter(|y| y.arrives && p.releases[r].get(y.segment).is_some_and(Option::is_some))
                .map(|y| y.t1)
                .collect();
            for cut in [wait, 0.5 * wait, 0.25 * wait, 0.125 * wait] {
                let saved = pieces[r].clone();
                pieces[r][i].t1 -= cut;
                for y in &mut pieces[r][i + 1..] {
                    y.t0 -= cut;
                    y.t1 -= cut;
                }
                // Only this robot moved in time: it is checked against everything from the
                // wait on, and the others against the world only where an object it places
                // now lies earlier than before (everything else they meet is as it was).
                let free = orderings_hold(p, &segment_ends(p, pieces))
                    && check_window_of(p, checker, pieces, (x.t0, f64::INFINITY), Some(r))
                        .is_none()
                    && releases
                        .iter()
                        .all(|&t| check_window(p, checker, pieces, t - cut, t).is_none());
                if free {
                    removed += 1;
                    break;
                }
                pieces[r] = saved;
            }
            i += 1;
        }
        // Zero-length waits left by full cuts (not an arrival: a zero-length gate's crossing
        // is one, and the segment ends, hence the orderings, are read from arrivals).
        pieces[r].retain(|x| x.t1 > x.t0 || x.moving() || x.arrives);
    }
    Ok(removed)
}

#[cfg(test)]
pub(crate) mod tests {
    #![allow(clippy::unwrap_used)] // tests may unwrap

    use super::*;
    use crate::{RobotTrack, Segment};
    use geom::{Checker, ObjectFilter, RobotState};
    use hcsp_core::{BasePose, Pose, RobotConfig, RobotId, SIMULATION_HZ};
    use prm::{BaseRoadmap, BaseSpace, Params};
    use std::f64::consts::FRAC_PI_2;

    /// Two straight base motions across the crossing's right room, at right angles.
    pub(crate) const LINES: [(BasePose, BasePose); 2] = [
        (BasePose::new(-2.2, 1.0, 0.0), BasePose::new(0.8, 1.0, 0.0)),
        (
            BasePose::new(-0.7, 2.2, -FRAC_PI_2),
            BasePose::new(-0.7, -0.2, -FRAC_PI_2),
        ),
    ];

    /// Runs `f` on the crossing scene's two robots, each on a two-vertex roadmap along its
    /// line of [`LINES`], with the given orderings (action of robot `before`, action of robot
    /// `after`).
    pub(crate) fn with_crossing(orderings: &[(usize, usize)], f: impl FnOnce(&CompositeProblem)) {
        let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/crossing.ron");
        let sc = kin::Scenario::load(file).unwrap();
        let maps: Vec<BaseRoadmap> = LINES
            .iter()
            .enumerate()
            .map(|(r, &(s, g))| {
                let space = BaseSpace::new(sc.problem().robots[r].base_limits);
                BaseRoadmap::new(space, s, g, Params::default(), &mut |_: &BasePose| true).unwrap()
            })
            .collect();
        let action = |r: usize| sc.problem().plan.sequence(RobotId::new(r))[0];
        let tracks = maps
            .iter()
            .enumerate()
            .map(|(r, map)| {
                let robot = RobotId::new(r);
                let seg =
                    Segment::base(map, sc.problem().robot(robot).home, action(r)).completing();
                RobotTrack {
                    start: seg.config(seg.start),
                    ..RobotTrack::of_scenario(&sc, robot, vec![seg])
                }
            })
            .collect();
        let orderings: Vec<hcsp_core::Ordering> = orderings
            .iter()
            .map(|&(b, a)| hcsp_core::Ordering {
                before: action(b),
                after: action(a),
            })
            .collect();
        let p = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &orderings).unwrap();
        f(&p);
    }

    /// Robot 0 waits `tau` then drives its line; robot 1 drives its line from t = 0.
    fn timeline(p: &CompositeProblem, tau: f64) -> Vec<Vec<Piece>> {
        (0..2)
            .map(|r| {
                let seg = &p.robots[r].segments[0];
                let (from, to) = (seg.config(seg.start), seg.config(seg.goal));
                let t0 = if r == 0 { tau } else { 0.0 };
                let mut pieces = Vec::new();
                if t0 > 0.0 {
                    pieces.push(Piece {
                        t0: 0.0,
                        t1: t0,
                        segment: 0,
                        from,
                        to: from,
                        arrives: false,
                    });
                }
                pieces.push(Piece {
                    t0,
                    t1: t0 + p.duration(r, &from, &to),
                    segment: 0,
                    from,
                    to,
                    arrives: true,
                });
                pieces
            })
            .collect()
    }

    /// A deadline that has passed ends re-timing with a time-out: it never returns a plan
    /// re-timed only as far as the clock allowed (which would depend on the machine).
    #[test]
    fn a_passed_deadline_ends_wait_removal_with_a_time_limit_not_a_partial_plan() {
        with_crossing(&[], |p| {
            // Robot 0 waits 60 s, far more than the crossing needs: removable.
            let mut checker = CompositeChecker::new(p);
            let mut pieces = timeline(p, 60.0);
            let before = pieces.clone();
            let late = Deadline::at(std::time::Instant::now());
            let out = shorten_waits(p, &mut checker, &mut pieces, &late);
            assert!(matches!(out, Err(DrrtError::TimeLimit { .. })), "{out:?}");
            assert_eq!(pieces, before, "nothing re-timed");
            // Without a deadline the wait is shortened.
            let removed = shorten_waits(p, &mut checker, &mut pieces, &Deadline::none()).unwrap();
            assert!(
                removed >= 1 && pieces != before,
                "{removed} waits shortened"
            );
        });
    }

    /// Wait removal checks only the robot it re-times (and the world where that robot places
    /// an object earlier): what it leaves must pass the check of every robot against
    /// everything, from any wait, with and without an ordering between the two.
    #[test]
    fn shortened_waits_pass_the_full_check() {
        for orderings in [&[][..], &[(1, 0)][..]] {
            with_crossing(orderings, |p| {
                let mut shortened = 0;
                for tau in [0.5, 2.0, 5.0, 20.0, 60.0] {
                    let mut pieces = timeline(p, tau);
                    let mut checker = CompositeChecker::new(p);
                    if check_timeline(p, &mut checker, &pieces, 0.0).is_some() {
                        continue; // the wait is too short to start from a free plan
                    }
                    let before = pieces.clone();
                    shortened +=
                        shorten_waits(p, &mut checker, &mut pieces, &Deadline::none()).unwrap();
                    let mut fresh = CompositeChecker::new(p);
                    assert_eq!(
                        check_timeline(p, &mut fresh, &pieces, 0.0),
                        None,
                        "tau {tau}"
                    );
                    assert!(orderings_hold(p, &segment_ends(p, &pieces)), "tau {tau}");
                    let end = |ps: &[Vec<Piece>]| ps[0].last().map_or(0.0, |x| x.t1);
                    assert!(end(&pieces) <= end(&before), "tau {tau}");
                }
                assert!(shortened > 0, "{orderings:?}: no wait was shortened");
            });
        }
    }

    /// The validator's view: exact geometry at every 1/240 s; how many instants touch.
    pub(crate) fn contacts_at_240_hz(p: &CompositeProblem, pieces: &[Vec<Piece>]) -> usize {
        let end = pieces.iter().flatten().map(|x| x.t1).fold(0.0, f64::max);
        let mut fk: Vec<Vec<Pose>> = p
            .robots
            .iter()
            .map(|t| vec![Pose::identity(); t.model.link_count()])
            .collect();
        let mut checker = Checker::new();
        let mut hits = 0;
        for k in 0..=(end * SIMULATION_HZ).ceil() as usize {
            let t = k as f64 / SIMULATION_HZ;
            for (r, ps) in pieces.iter().enumerate() {
                let x = ps.iter().find(|x| x.t1 >= t).unwrap_or(&ps[ps.len() - 1]);
                p.robots[r].model.fk(&x.at(t), &mut fk[r]);
            }
            let state = |r: usize| RobotState::new(p.robots[r].geometry, &fk[r], None).unwrap();
            hits += usize::from(checker.robot_vs_robot(&state(0), &state(1)).is_some());
        }
        hits
    }

    /// Bisection between a parameter value `free` at which nothing touches and one, `hit`, at
    /// which something does: the touching end of the final bracket, `tol` wide.
    fn first_touch(mut free: f64, mut hit: f64, tol: f64, touches: impl Fn(f64) -> bool) -> f64 {
        assert!(touches(hit) && !touches(free));
        while (hit - free).abs() > tol {
            let mid = 0.5 * (hit + free);
            if touches(mid) {
                hit = mid;
            } else {
                free = mid;
            }
        }
        hit
    }

    /// The validator's view of the world: exact geometry at every 1/240 s, each robot against
    /// the fixed scene and the objects where they start; how many instants touch.
    fn world_contacts_at_240_hz(p: &CompositeProblem, pieces: &[Vec<Piece>]) -> usize {
        let end = pieces.iter().flatten().map(|x| x.t1).fold(0.0, f64::max);
        let mut fk: Vec<Pose> = Vec::new();
        let mut checker = Checker::new();
        let mut hits = 0;
        for k in 0..=(end * SIMULATION_HZ).ceil() as usize {
            let t = k as f64 / SIMULATION_HZ;
            let touch = pieces.iter().enumerate().any(|(r, ps)| {
                let x = ps.iter().find(|x| x.t1 >= t).unwrap_or(&ps[ps.len() - 1]);
                fk.resize(p.robots[r].model.link_count(), Pose::identity());
                p.robots[r].model.fk(&x.at(t), &mut fk);
                let s = RobotState::new(p.robots[r].geometry, &fk, None).unwrap();
                checker
                    .robot_vs_world(&s, p.scene, &p.layout, ObjectFilter::All)
                    .is_some()
            });
            hits += usize::from(touch);
        }
        hits
    }

    /// Robot 0 waits `tau`, then turns its base on the spot at `(x, -0.6)` from yaw 0 to π/2,
    /// left of the crossing's right table: its front corner sweeps an arc whose apex points at
    /// the table. Robot 1 stands at the start of its line.
    fn spin(p: &CompositeProblem, x: f64, tau: f64) -> Vec<Vec<Piece>> {
        let arm = p.robots[0].start.arm;
        let from = RobotConfig {
            base: BasePose::new(x, -0.6, 0.0),
            arm,
        };
        let to = RobotConfig {
            base: BasePose::new(x, -0.6, FRAC_PI_2),
            arm,
        };
        let t1 = tau + p.duration(0, &from, &to);
        let wait = |t0: f64, t1: f64, q: RobotConfig| Piece {
            t0,
            t1,
            segment: 0,
            from: q,
            to: q,
            arrives: false,
        };
        let turn = Piece {
            t0: tau,
            t1,
            segment: 0,
            from,
            to,
            arrives: false,
        };
        let first = if tau > 0.0 {
            vec![wait(0.0, tau, from), turn]
        } else {
            vec![turn]
        };
        vec![first, vec![wait(0.0, t1, p.robots[1].start)]]
    }

    /// Regression: world checks at prm's resolutions alone accepted timed paths in which a
    /// robot clips the scene at one or two of the validator's 240 Hz instants, between two of
    /// the resolution's samples (Fig. 1: prioritized plans rejected by the validator). Near the
    /// spot where the turning base first reaches the table the contact is as brief as it gets;
    /// with [`CompositeChecker::dense`] every timeline the validator would reject is rejected,
    /// and without it some are not.
    #[test]
    fn brief_world_contacts_are_caught_when_dense() {
        with_crossing(&[], |p| {
            // The validator's exact rule, as `world_contacts_at_240_hz` counts contacts: with
            // the planning clearance the resolution's samples catch these cases too.
            let mut checker = CompositeChecker::exact(p);
            let touches = |x: f64| world_contacts_at_240_hz(p, &spin(p, x, 0.0)) > 0;
            let hit = first_touch(-0.5, 0.0, 1e-5, touches);
            let (mut brief, mut missed) = (0, 0);
            for i in 0..60 {
                // Just past the first contact, at different phases of the 240 Hz grid.
                let pieces = spin(p, hit + 2e-5 * (i % 6) as f64, 0.0007 * i as f64);
                let n = world_contacts_at_240_hz(p, &pieces);
                if n == 0 {
                    continue;
                }
                brief += usize::from(n <= 2);
                checker.dense = true;
                assert!(
                    check_timeline(p, &mut checker, &pieces, 0.0).is_some(),
                    "case {i}: {n} instants touch at 240 Hz, accepted by the dense check"
                );
                checker.dense = false;
                missed += usize::from(check_timeline(p, &mut checker, &pieces, 0.0).is_none());
            }
            assert!(brief > 0, "no case touched at only one or two instants");
            assert!(
                missed > 0,
                "the resolution's samples caught every case: nothing tested"
            );
        });
    }

    /// Regression: the re-timing check sampled robot–robot contacts at prm's 2 cm resolution and
    /// accepted timelines in which two bases clip each other for a few 240 Hz instants. Near
    /// the edge of the window of start offsets that collide, the contact is as brief as it gets;
    /// every offset whose timeline the validator would reject must be rejected here too.
    #[test]
    fn brief_contacts_between_passing_robots_are_caught() {
        with_crossing(&[], brief_contacts_are_caught);
    }

    fn brief_contacts_are_caught(p: &CompositeProblem) {
        let mut checker = CompositeChecker::new(p);
        let touches = |tau: f64| contacts_at_240_hz(p, &timeline(p, tau)) > 0;
        // Robot 1 crosses robot 0's line around t = 2.4 s: with no wait they collide, after a
        // long one robot 0 passes behind it.
        let hit = first_touch(3.0, 0.0, 1e-4, touches);
        // Offsets just inside the colliding window: contacts from one instant to a few dozen.
        let mut brief = 0;
        for i in 0..40 {
            let tau = hit - 0.0005 * i as f64;
            let pieces = timeline(p, tau);
            let n = contacts_at_240_hz(p, &pieces);
            if n == 0 {
                continue;
            }
            brief += usize::from(n <= 4);
            assert!(
                check_timeline(p, &mut checker, &pieces, 0.0).is_some(),
                "offset {tau:.4} s: {n} colliding instants at 240 Hz, accepted by check_timeline"
            );
        }
        assert!(brief > 0, "no offset gave a contact of at most 4 instants");
    }
}
