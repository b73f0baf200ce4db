//! Where a robot ranked above stands or moves over a stretch of time, as a
//! composite check's [`Leg`]: what the culling discs, the safety checks and
//! the search place it as.

use crate::leg::Leg;
use crate::problem::CompositeProblem;
use crate::timeline::{Piece, resting_leg};
use hcsp_core::RobotConfig;

/// A planned robot's leg over `[a, b]` (within one of its pieces, or standing where it ended).
pub(super) fn frozen_leg(p: &CompositeProblem, ps: &[Piece], s: usize, a: f64, b: f64) -> Leg {
    let i = ps.partition_point(|x| x.t1 <= a);
    match ps.get(i) {
        Some(x) => Leg {
            segment: x.segment,
            from: x.at(a),
            to: x.at(b),
            moving: x.moving(),
            self_check: false,
            span: 1.0,
        },
        None => resting_leg(p, ps, s),
    }
}

/// A leg that stays at `q` (segment 0; the caller sets what differs).
pub(super) fn still_leg(q: RobotConfig) -> Leg {
    Leg {
        segment: 0,
        from: q,
        to: q,
        moving: false,
        self_check: false,
        span: 1.0,
    }
}
