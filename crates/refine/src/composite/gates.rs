//! Gates: a transit that must wait for another action (≺) waits where it sets off from, not
//! with its hand next to the object it is to grasp ([`CompositeOptions::gate_transits`]).
//!
//! A gate is drrt's ([`drrt::Segment::gating`]): a segment of the transit's own action whose
//! goal the robot enters only once the transit's `before` actions are complete. Here it is
//! zero-length (a base roadmap of two vertices at the pose the transit starts from), inserted
//! before the transit's first segment. Only the asynchronous search is given gates: in
//! lockstep phases an action already waits for the phase of its `before` actions.
//!
//! [`CompositeOptions::gate_transits`]: super::CompositeOptions::gate_transits

use drrt::RobotTrack;
use hcsp_core::{ActionId, ActionKind, BasePose, Ordering};
use kin::Scenario;
use prm::{BaseRoadmap, BaseSpace, Params};

/// The gates of one Step-4 search, owning their roadmaps.
#[derive(Debug, Default)]
pub(super) struct Gates {
    /// In track order, then segment order.
    gates: Vec<Gate>,
}

/// One gate: before segment `segment` of track `track`, on `map`.
#[derive(Debug)]
struct Gate {
    track: usize,
    segment: usize,
    action: ActionId,
    map: BaseRoadmap,
}

impl Gates {
    /// A gate before the first segment of every transit that is the `after` side of an
    /// ordering. A transit whose start lies outside its robot's base limits gets none (the
    /// composite problem refuses the track with its own error).
    pub(super) fn new(
        scenario: &Scenario,
        tracks: &[RobotTrack<'_>],
        orderings: &[Ordering],
    ) -> Self {
        let plan = &scenario.problem().plan;
        let mut gated: Vec<ActionId> = orderings
            .iter()
            .map(|o| o.after)
            .filter(|&a| plan.action(a).kind == ActionKind::Transit)
            .collect();
        gated.sort();
        gated.dedup();
        let mut gates = Vec::new();
        for (track, t) in tracks.iter().enumerate() {
            let space = BaseSpace::new(scenario.problem().robot(t.robot).base_limits);
            for (segment, seg) in t.segments.iter().enumerate() {
                let first = segment == 0 || t.segments[segment - 1].action != seg.action;
                if !(first && gated.contains(&seg.action)) {
                    continue;
                }
                let at = seg.config(seg.start).base;
                let stay = &mut |_: &BasePose| true;
                if let Ok(map) = BaseRoadmap::new(space, at, at, Params::default(), stay) {
                    gates.push(Gate {
                        track,
                        segment,
                        action: seg.action,
                        map,
                    });
                }
            }
        }
        Self { gates }
    }

    /// Inserts the gates into `tracks` (the tracks [`Gates::new`] was given).
    pub(super) fn insert<'a>(&'a self, tracks: &mut [RobotTrack<'a>]) {
        // From the back, so that the earlier indices stay valid.
        for g in self.gates.iter().rev() {
            let segments = &mut tracks[g.track].segments;
            let arm = segments[g.segment].config(segments[g.segment].start).arm;
            let gate = drrt::Segment::base(&g.map, arm, g.action).gating();
            segments.insert(g.segment, gate);
        }
    }

    /// Per track the segment end times of a plan of the gated tracks, without the gates'.
    pub(super) fn remove_ends(&self, segment_ends: &mut [Vec<f64>]) {
        for (i, g) in self.gates.iter().enumerate().rev() {
            // Where `insert` put it: after the gates inserted before it in the same track.
            let earlier = self.gates[..i]
                .iter()
                .filter(|h| h.track == g.track)
                .count();
            segment_ends[g.track].remove(g.segment + earlier);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hcsp_core::BaseLimits;

    fn gate(track: usize, segment: usize) -> Gate {
        let at = BasePose::new(0.0, 0.0, 0.0);
        let space = BaseSpace::new(BaseLimits {
            x: [-1.0, 1.0],
            y: [-1.0, 1.0],
        });
        let map = BaseRoadmap::new(space, at, at, Params::default(), &mut |_: &BasePose| true)
            .expect("a gate roadmap");
        Gate {
            track,
            segment,
            action: ActionId::new(segment),
            map,
        }
    }

    #[test]
    fn the_ends_of_the_gates_go_and_every_segment_keeps_its_own() {
        // Track 0: gates before segments 1 and 3; track 1: before segment 0.
        let gates = Gates {
            gates: vec![gate(0, 1), gate(0, 3), gate(1, 0)],
        };
        let gate_end = -1.0;
        let mut ends = vec![
            vec![0.0, gate_end, 1.0, 2.0, gate_end, 3.0, 4.0],
            vec![gate_end, 10.0, 11.0],
        ];
        gates.remove_ends(&mut ends);
        assert_eq!(ends, vec![vec![0.0, 1.0, 2.0, 3.0, 4.0], vec![10.0, 11.0]]);
    }
}
