//! Makespan: shortening each robot's path against the other robots' timed paths.
//!
//! The composite search returns the first path it finds; along it a robot often zig-zags over
//! its roadmap (the oracle's steps towards random samples, turns taken while another robot
//! passes). Here, robot by robot and segment by segment, a stretch of the path between two of
//! its waypoints is replaced by the straight motion between them (at the robot's own full
//! speed: time is implicit in the velocity limits), and the robot waits at the stretch's end
//! for the time it saved — so everybody else's timing is untouched and only the window of the
//! stretch needs re-checking (scene, objects, itself, the other robots, orderings ≺). The
//! waits created that way are then removed by [`shorten_waits`](crate::timeline::shorten_waits)
//! where the whole re-timed plan allows it.
//!
//! Deterministic (no randomness; candidates in a fixed order) and bounded: at most a handful
//! of candidate stretches per waypoint. The deadline does not cut the work short (the plan would
//! then depend on the machine's speed): it ends it with [`DrrtError::TimeLimit`].

use crate::DrrtError;
use crate::check::CompositeChecker;
use crate::problem::CompositeProblem;
use crate::timeline::{Piece, check_window, orderings_hold, segment_ends};
use hcsp_core::Deadline;

/// Candidate ends `j` (waypoint indices, `i + 2 ..= m`) for a stretch starting at waypoint
/// `i`: the farthest first, then halving the distance.
fn candidates(i: usize, m: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut span = m - i;
    while span >= 2 {
        out.push(i + span);
        span /= 2;
    }
    out
}

/// Moves pieces by `dt` in time; a wait at their front absorbs it (the piece before them
/// ends where they begin).
fn shift(pieces: &mut [Piece], dt: f64) {
    let Some((wait, rest)) = pieces.split_first_mut() else {
        return;
    };
    // `wait` is the wait that follows the straight motion: it shrinks, and the rest moves.
    wait.t1 -= dt;
    for x in rest {
        x.t0 -= dt;
        x.t1 -= dt;
    }
}

/// Whether the timed paths respect every ordering and are collision-free in `[from, until)`.
fn valid(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &[Vec<Piece>],
    from: f64,
    until: f64,
) -> bool {
    orderings_hold(p, &segment_ends(p, pieces))
        && check_window(p, checker, pieces, from, until).is_none()
}

/// Replaces stretches of the robots' paths by straight motions where the plan stays valid.
/// Returns how many were replaced; [`DrrtError::TimeLimit`] if the deadline passes first (the
/// deadline never shortens the work: a plan does not depend on the machine's speed).
pub(crate) fn shortcut(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &mut [Vec<Piece>],
    deadline: &Deadline,
) -> Result<u64, DrrtError> {
    shortcut_with(p, checker, pieces, deadline, Timing::MayMoveOn)
}

/// Whether a shortcut robot may go on earlier with the time it saved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Timing<'a> {
    /// The rest of its path earlier by the time saved (or a half or a quarter of it) where
    /// the whole rest stays valid, else waiting at the stretch's end.
    MayMoveOn,
    /// Always waiting at the stretch's end: every segment ends when it ended (the lockstep
    /// of the synchronous baseline is kept), and no stretch spans two of these phases
    /// `(start, end)` (a robot that moved on to make room in one phase goes on along the same
    /// segment in a later one, `sync/aside.rs`: a stretch across would move in both).
    Keep(&'a [(f64, f64)]),
}

/// The index of the phase of `bounds` that `t` falls in (`bounds` in time order).
fn phase_at(bounds: &[(f64, f64)], t: f64) -> usize {
    bounds.partition_point(|&(_, end)| end <= t)
}

/// [`shortcut`] with the timing of what follows a stretch chosen.
pub(crate) fn shortcut_with(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &mut [Vec<Piece>],
    deadline: &Deadline,
    timing: Timing<'_>,
) -> Result<u64, DrrtError> {
    let mut replaced = 0;
    for r in 0..pieces.len() {
        let segments = p.robots[r].segments.len();
        for k in 0..segments {
            // A segment that may touch an object (the approach to a grasp, the retract after a
            // placement) keeps its roadmap path: prm kept its edges clear of that object (but
            // at the grasp), whereas the checks here exempt the object for the whole segment,
            // so a straight stretch could sweep the fingers through it unseen (it did, in the
            // lockstep variant of this shortcut: the validator found the contact).
            // A straight-line approach or retreat keeps its IK-solved path too.
            let segment = &p.robots[r].segments[k];
            if !segment.exempt.is_empty() || segment.keep_path {
                continue;
            }
            // Waypoint w_0 is the start of the segment's first motion; waypoint w_{n+1} the
            // end of its n-th motion piece.
            let mut i = 0;
            loop {
                if deadline.passed() {
                    return Err(DrrtError::TimeLimit {
                        iterations: replaced as usize,
                        nodes: 0,
                    });
                }
                let moving: Vec<usize> = pieces[r]
                    .iter()
                    .enumerate()
                    .filter(|(_, x)| x.segment == k && x.from != x.to)
                    .map(|(n, _)| n)
                    .collect();
                let m = moving.len();
                if i + 2 > m {
                    break;
                }
                for j in candidates(i, m) {
                    let (first, last) = (moving[i], moving[j - 1]);
                    let (a, b) = (pieces[r][first], pieces[r][last]);
                    if let Timing::Keep(bounds) = timing
                        && phase_at(bounds, a.t0) != phase_at(bounds, b.t1 - 1e-9)
                    {
                        continue;
                    }
                    let end = a.t0 + p.duration(r, &a.from, &b.to);
                    if end >= b.t1 - 1e-9 {
                        continue;
                    }
                    // After arriving at the segment goal the robot is in the next segment.
                    let after = if b.arrives && k + 1 < segments {
                        k + 1
                    } else {
                        k
                    };
                    let straight = [
                        Piece {
                            t0: a.t0,
                            t1: end,
                            segment: k,
                            from: a.from,
                            to: b.to,
                            arrives: b.arrives,
                        },
                        Piece {
                            t0: end,
                            t1: b.t1,
                            segment: after,
                            from: b.to,
                            to: b.to,
                            arrives: false,
                        },
                    ];
                    let saved: Vec<Piece> = pieces[r].splice(first..=last, straight).collect();
                    // The robot goes on at once (the rest of its path earlier by the time
                    // saved, or by a half or a quarter of it: the whole rest must be
                    // re-checked), else it waits at the end of the stretch for the time saved
                    // (only the stretch's window changes).
                    let gain = b.t1 - end;
                    let mut ok = false;
                    let fractions: &[f64] = match timing {
                        Timing::MayMoveOn => &[1.0, 0.5, 0.25],
                        Timing::Keep(_) => &[],
                    };
                    for &fraction in fractions {
                        shift(&mut pieces[r][first + 1..], fraction * gain);
                        ok = valid(p, checker, pieces, a.t0, f64::INFINITY);
                        if ok {
                            break;
                        }
                        shift(&mut pieces[r][first + 1..], -fraction * gain);
                    }
                    if ok || valid(p, checker, pieces, a.t0, b.t1) {
                        replaced += 1;
                        break;
                    }
                    pieces[r].splice(first..first + 2, saved);
                }
                i += 1;
            }
        }
    }
    Ok(replaced)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn candidates_go_from_the_farthest_end_down_to_the_next_but_one() {
        assert_eq!(candidates(0, 9), vec![9, 4, 2]);
        assert_eq!(candidates(3, 5), vec![5]);
        assert!(candidates(3, 4).is_empty());
    }

    #[test]
    fn a_time_falls_in_the_phase_whose_end_is_after_it() {
        let bounds = [(0.0, 2.0), (2.0, 5.0), (5.0, 9.0)];
        assert_eq!(phase_at(&bounds, 0.0), 0);
        assert_eq!(phase_at(&bounds, 1.999), 0);
        assert_eq!(phase_at(&bounds, 2.0), 1);
        assert_eq!(phase_at(&bounds, 8.0), 2);
        assert_eq!(phase_at(&bounds, 9.5), 3);
    }
}
