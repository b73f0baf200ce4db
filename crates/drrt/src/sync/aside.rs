//! A robot with no action in a phase makes room: it moves on along the path it will take next
//! and parks there.
//!
//! In the lockstep baseline a robot without an action in a phase holds still through it. Where
//! it stands in another robot's way, no order of the robots with work can plan the phase, and
//! Step 4 fails although the schedule is not at fault. On Fig. 1 that is most of the baseline's
//! failures: a robot that has placed its box in the cabinet stands in front of it, idle, while
//! the next robot must place its box there (and will stand there when the phase ends, so the
//! idle robot could not come back either). The strongest fair baseline lets the idle robot
//! drive a few vertices along its next segment's path and park there until its next phase,
//! which then sets off from where it parked. The phase still starts and ends for every robot
//! together, and the robot's next action is still run in its own phase.

use crate::check::CompositeChecker;
use crate::problem::CompositeProblem;
use crate::timeline::{Piece, check_window_of};
use prm::VertexId;

/// Robot `r`, idle in the phase from `t0` and standing at vertex `path[at]` of its segment
/// `seg`'s path, moves on along `path` (its fastest path, which its next phase follows on) to
/// the nearest vertex from which the phase, until it ends at `t_end` or the robot arrives if
/// later, is clear of the world and of every other robot's pieces in `pieces`; those pieces
/// are appended to `pieces[r]` (they never arrive: the segment is not done by parking).
/// Returns the index of the vertex it parks at and when it is there, or `None` (nothing
/// appended) if no vertex short of the segment's goal is clear or the robot does not stand at
/// `path[at]` (it is done with its last segment).
pub(super) fn park_ahead(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &mut [Vec<Piece>],
    (r, seg, path, at): (usize, usize, &[VertexId], usize),
    t0: f64,
    t_end: f64,
) -> Option<(usize, f64)> {
    let segment = &p.robots[r].segments[seg];
    // A robot done with its last segment stands at its goal, not on its path: it stays.
    let here = pieces[r].last().map_or(p.robots[r].start, |x| x.to);
    if path.get(at).is_none_or(|&v| segment.config(v) != here) {
        return None;
    }
    let kept = pieces[r].len();
    let mut t = t0;
    // Short of the goal: arriving there would complete the segment outside its phase.
    for k in at + 1..path.len().saturating_sub(1) {
        let (from, to) = (segment.config(path[k - 1]), segment.config(path[k]));
        let t1 = t + p.duration(r, &from, &to);
        pieces[r].push(Piece {
            t0: t,
            t1,
            segment: seg,
            from,
            to,
            arrives: false,
        });
        t = t1;
        if check_window_of(p, checker, pieces, (t0, t_end.max(t)), Some(r)).is_none() {
            return Some((k, t));
        }
    }
    pieces[r].truncate(kept);
    None
}
