//! A lower bound on the makespan of any plan of a composite problem.
//!
//! Every robot has to drive each of its segments from the segment's start to its goal, one
//! after another, and cannot complete an action before the actions it waits for (≺) are
//! complete. However it moves, a segment lasts at least its *straight-line solo duration*: the
//! time of the straight joint-space motion from start to goal at the velocity limits (the time
//! metric `max_j |Δq_j| / vmax_j`, yaw the short way, obeys the triangle inequality, so no path
//! is faster). The earliest a robot can finish is then the longest path through the precedence
//! graph of the robots' segment sequences and ≺, each segment weighted by that duration, and
//! the bound is the latest of these finishes. Other robots, the world and the roadmaps are
//! ignored: it is a bound, not an estimate, and it holds for the composite search's plans, the
//! prioritized plans after shortcutting and the synchronous baseline alike.
//!
//! A segment the robot may leave out ([`Segment::optional`](crate::Segment::optional)) weighs
//! nothing.

use crate::problem::CompositeProblem;

impl CompositeProblem<'_> {
    /// The makespan lower bound (s): see the module docs.
    pub fn makespan_lower_bound(&self) -> f64 {
        let weight: Vec<Vec<f64>> = self
            .robots
            .iter()
            .enumerate()
            .map(|(r, track)| {
                track
                    .segments
                    .iter()
                    .map(|seg| {
                        if seg.optional {
                            0.0
                        } else {
                            self.duration(r, &seg.config(seg.start), &seg.config(seg.goal))
                        }
                    })
                    .collect()
            })
            .collect();
        // Earliest finish per (robot, segment), relaxed until nothing changes. Each pass only
        // raises values that are already lower bounds, so even where ≺ forms a cycle (no plan
        // exists; the searches say so) stopping after the pass limit leaves a valid bound.
        let mut finish: Vec<Vec<f64>> = weight.iter().map(|w| vec![0.0; w.len()]).collect();
        let passes = weight.iter().map(Vec::len).sum::<usize>() + 1;
        for _ in 0..passes {
            let mut changed = false;
            for r in 0..weight.len() {
                let mut t = 0.0_f64;
                for k in 0..weight[r].len() {
                    t += weight[r][k];
                    for &(rb, kb) in &self.waits_for[r][k] {
                        t = t.max(finish[rb][kb]);
                    }
                    if t > finish[r][k] {
                        finish[r][k] = t;
                        changed = true;
                    }
                }
            }
            if !changed {
                break;
            }
        }
        finish
            .iter()
            .filter_map(|f| f.last().copied())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)] // tests may unwrap

    use crate::timeline::tests::with_crossing;

    /// Two robots on straight lines: alone, the bound is the slower robot's drive; when one
    /// must finish after the other (≺), it is still that drive (the later one may arrive at
    /// once), and it never exceeds what the planners return.
    #[test]
    fn the_bound_is_the_longest_solo_drive_and_no_plan_beats_it() {
        for orderings in [&[][..], &[(0, 1)][..], &[(1, 0)][..]] {
            with_crossing(orderings, |p| {
                // 3 m and 2.4 m at the base's 0.5 m/s.
                let alone: [f64; 2] = [6.0, 4.8];
                let bound = p.makespan_lower_bound();
                assert!(
                    (bound - alone[0].max(alone[1])).abs() < 1e-9,
                    "{bound} {alone:?}"
                );
                let plan = crate::prioritized(p, &crate::PriorityOptions::default()).unwrap();
                assert!(plan.makespan >= bound - 1e-9, "{} < {bound}", plan.makespan);
                // The baseline's own bound: at least the slower drive (one phase here), and
                // no longer than the baseline's plan.
                let sync_bound = crate::synchronous_lower_bound(p).unwrap();
                let sync = crate::synchronous(p).unwrap();
                assert!(sync_bound >= bound - 1e-9, "{sync_bound} < {bound}");
                assert!(
                    sync.makespan >= sync_bound - 1e-9,
                    "{} < {sync_bound}",
                    sync.makespan
                );
            });
        }
    }
}
