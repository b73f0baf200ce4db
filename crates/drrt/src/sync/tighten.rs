//! The synchronous plan with the same finish as the asynchronous one: every robot's path
//! shortcut (straight motions between its waypoints where they are free, as
//! [`shortcut`](crate::shortcut) does for asynchronous plans), then each phase as short as its
//! slowest robot allows.
//!
//! A lockstep plan must not lose to an asynchronous one for want of the same post-processing:
//! with one robot, the two schedules are the same plan (issue 14). Shortcutting keeps every
//! segment's end time (the time saved becomes a wait at the stretch's end), so the phases stay
//! in lockstep; tightening then takes a phase's waits out, all robots' at once, so that it ends
//! when its slowest robot has done its motions — if the phase so re-timed is still free (its
//! robots' relative timing changed) — and moves every later phase earlier by the same amount
//! for every robot, which changes nothing within them.

use crate::DrrtError;
use crate::check::CompositeChecker;
use crate::problem::CompositeProblem;
use crate::shortcut::{Timing, shortcut_with};
use crate::timeline::{Piece, check_window, orderings_hold, segment_ends};
use hcsp_core::Deadline;

/// Shortcuts the robots' paths and tightens every phase `bounds[i] = (start, end)` (in time
/// order, contiguous; each robot's pieces of a phase start within its bounds). Returns
/// (stretches shortcut, phases tightened); [`DrrtError::TimeLimit`] if the deadline passes
/// first (never a plan cut short by the machine's speed).
pub(super) fn tighten(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &mut [Vec<Piece>],
    bounds: &[(f64, f64)],
    deadline: &Deadline,
) -> Result<(u64, u64), DrrtError> {
    // Densely (every 240 Hz instant too), as prioritized planning shortcuts: a straight arm
    // stretch past a 1 cm cabinet wall slips between the composite checks' samples.
    checker.dense = true;
    let shortcuts = shortcut_with(p, checker, pieces, deadline, Timing::Keep(bounds));
    let shortcuts = match shortcuts {
        Ok(n) => n,
        Err(e) => {
            checker.dense = false;
            return Err(e);
        }
    };
    let mut tightened = 0;
    // How much earlier everything from the current phase on runs now.
    let mut shift = 0.0;
    for &(a, b) in bounds {
        if deadline.passed() {
            checker.dense = false;
            return Err(DrrtError::TimeLimit {
                iterations: tightened as usize,
                nodes: 0,
            });
        }
        if let Some(saved) = tightened_phase(p, checker, pieces, a - shift, b - shift) {
            tightened += 1;
            shift += saved;
        }
    }
    checker.dense = false;
    Ok((shortcuts, tightened))
}

/// The phase `[a, b]` with its waits taken out: each robot's motions back to back from `a`,
/// then holding still until the slowest robot is done. Applied (every later piece moved
/// earlier by the time saved) if that is shorter and still free and ordered; returns the time
/// saved.
fn tightened_phase(
    p: &CompositeProblem,
    checker: &mut CompositeChecker,
    pieces: &mut [Vec<Piece>],
    a: f64,
    b: f64,
) -> Option<f64> {
    // Per robot: its pieces before the phase, in it, and after it (by start time).
    let split = |ps: &[Piece]| {
        let i0 = ps.partition_point(|x| x.t0 < a);
        let i1 = ps.partition_point(|x| x.t0 < b);
        (i0, i1)
    };
    let mut motions: Vec<Vec<Piece>> = Vec::with_capacity(pieces.len());
    let mut end = a;
    for ps in pieces.iter() {
        let (i0, i1) = split(ps);
        let mut t = a;
        let mut mine = Vec::new();
        for x in ps[i0..i1].iter().filter(|x| x.moving() || x.arrives) {
            let d = x.t1 - x.t0;
            mine.push(Piece {
                t0: t,
                t1: t + d,
                ..*x
            });
            t += d;
        }
        end = end.max(t);
        motions.push(mine);
    }
    let saved = b - end;
    if saved <= 1e-9 {
        return None;
    }
    let mut candidate: Vec<Vec<Piece>> = Vec::with_capacity(pieces.len());
    for (r, (ps, mine)) in pieces.iter().zip(motions).enumerate() {
        let (i0, i1) = split(ps);
        // Holding still until the new end in the segment it held still in before (what it
        // holds while idle), else in the segment it goes on with.
        let hold = ps[i0..i1]
            .last()
            .filter(|x| !x.moving() && !x.arrives)
            .or(ps.get(i1))
            .or(ps[..i1].last())
            .map_or(0, |x| x.segment);
        let (t, q) = mine
            .last()
            .or(ps[..i0].last())
            .map_or((a, p.robots[r].start), |x| (x.t1.max(a), x.to));
        let mut out: Vec<Piece> = ps[..i0].to_vec();
        out.extend(mine);
        if t < end {
            out.push(Piece {
                t0: t,
                t1: end,
                segment: hold,
                from: q,
                to: q,
                arrives: false,
            });
        }
        out.extend(ps[i1..].iter().map(|x| Piece {
            t0: x.t0 - saved,
            t1: x.t1 - saved,
            ..*x
        }));
        candidate.push(out);
    }
    let free = orderings_hold(p, &segment_ends(p, &candidate))
        && check_window(p, checker, &candidate, a, end).is_none();
    if !free {
        return None;
    }
    pieces.clone_from_slice(&candidate);
    Some(saved)
}
