//! The solution: values of every variable, a timed trajectory per robot, the
//! schedule of the abstract actions, and statistics.

use crate::constraint::Cause;
use crate::counters::Counters;
use crate::geometry::RobotConfig;
use crate::ids::{ActionId, RobotId};
use crate::step::Step;
use crate::task::Ordering;
use crate::variables::Assignment;
use serde::{Deserialize, Serialize};

/// Simulation rate (Hz) in which the paper reports makespans.
pub const SIMULATION_HZ: f64 = 240.0;

/// A refined, executable plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// The name of the problem it solves.
    pub problem: String,
    /// The seed it was found with.
    pub seed: u64,
    /// Values of all variables: placements, grasps, transition configurations.
    pub assignment: Assignment,
    /// Orderings added by the refinement (Step 1's "m is added after m' is removed").
    pub added_orderings: Vec<Ordering>,
    /// One timed trajectory per robot, indexed by [`RobotId`].
    pub trajectories: Vec<Trajectory>,
    /// When each abstract action starts and ends.
    pub schedule: Vec<ActionSpan>,
    /// How the plan was found (empty when a plan file leaves it out: another planner's plan
    /// has none of ours).
    #[serde(default)]
    pub stats: Stats,
}

impl Plan {
    /// The end time (s) of the last robot: the makespan.
    pub fn makespan(&self) -> f64 {
        self.trajectories
            .iter()
            .map(Trajectory::end_time)
            .fold(0.0, f64::max)
    }
    /// The makespan in simulation steps at [`SIMULATION_HZ`], the paper's unit.
    pub fn makespan_steps(&self) -> u64 {
        seconds_to_steps(self.makespan())
    }
}

/// Seconds to whole simulation steps at [`SIMULATION_HZ`] (rounded up).
pub fn seconds_to_steps(seconds: f64) -> u64 {
    // Round first so that 1/240 s of floating-point noise does not add a step.
    let steps = (seconds * SIMULATION_HZ * 1e6).round() / 1e6;
    steps.ceil().max(0.0) as u64
}

/// A robot's configuration over time: piecewise linear between waypoints in
/// joint space (base yaw included, unwrapped), times strictly increasing.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trajectory {
    /// The robot it moves.
    pub robot: RobotId,
    /// The waypoints, first at t = 0.
    pub waypoints: Vec<Waypoint>,
}

/// A configuration at a time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Waypoint {
    /// Time (s) from the start of the plan.
    pub t: f64,
    /// The configuration at that time.
    pub q: RobotConfig,
}

impl Trajectory {
    /// The time of the last waypoint (0 for an empty trajectory).
    pub fn end_time(&self) -> f64 {
        self.waypoints.last().map_or(0.0, |w| w.t)
    }

    /// The configuration at time `t` (clamped to the trajectory's span), by
    /// linear interpolation between waypoints. `None` if there are none.
    pub fn at(&self, t: f64) -> Option<RobotConfig> {
        let w = &self.waypoints;
        let first = w.first()?;
        if t <= first.t {
            return Some(first.q);
        }
        let i = w.partition_point(|p| p.t <= t);
        if i >= w.len() {
            return w.last().map(|p| p.q);
        }
        let (a, b) = (&w[i - 1], &w[i]);
        let s = (t - a.t) / (b.t - a.t);
        let (qa, qb) = (a.q.to_array(), b.q.to_array());
        let mut q = [0.0; crate::ROBOT_DOF];
        for k in 0..q.len() {
            q[k] = qa[k] + s * (qb[k] - qa[k]);
        }
        Some(RobotConfig::from_array(&q))
    }
}

/// When an abstract action runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionSpan {
    /// The action.
    pub action: ActionId,
    /// Its start time (s).
    pub start: f64,
    /// Its end time (s): the robot reaches the action's transition configuration.
    pub end: f64,
}

/// What one step of the refinement did.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StepStats {
    /// Wall-clock time spent in the step (s), over all its attempts.
    pub wall_time_s: f64,
    /// Samples drawn (placements, grasps, base poses, roadmap vertices…).
    pub samples: u64,
    /// Inverse-kinematics calls.
    pub ik_calls: u64,
    /// Collision queries: calls into geom, one robot, object or pair query each (the unit of
    /// `geom_queries` elsewhere; see [`counters`](crate::counters)).
    pub collision_checks: u64,
    /// Roadmap vertices built.
    pub roadmap_vertices: u64,
    /// Roadmap edges built.
    pub roadmap_edges: u64,
    /// Times this step failed and sent a cause back.
    pub failures: u64,
    /// Answers taken from a memo instead of being searched again: Step 2's transit–transfer
    /// pairs whose inputs had not changed since an earlier run of the step in the same solve.
    /// Absent in older run records, where it reads as 0.
    #[serde(default)]
    pub reused: u64,
}

impl Counters for StepStats {
    /// Adds another run's figures to these (a step runs once per attempt).
    fn add(&mut self, other: &StepStats) {
        self.wall_time_s += other.wall_time_s;
        self.samples += other.samples;
        self.ik_calls += other.ik_calls;
        self.collision_checks += other.collision_checks;
        self.roadmap_vertices += other.roadmap_vertices;
        self.roadmap_edges += other.roadmap_edges;
        self.failures += other.failures;
        self.reused += other.reused;
    }
}

impl std::fmt::Display for StepStats {
    /// `0.144 s, 3496 samples, 7170 IK calls, 26239 collision checks, 0 roadmap vertices,
    /// 5 failures` (edges, which track the vertices, are in the run record), then `, 12 reused`
    /// when a memo answered; a width pads the time, so that the steps of a run line up.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let width = f.width().unwrap_or(0);
        write!(f, "{:>width$.3} s", self.wall_time_s)?;
        for (n, one, many) in [
            (self.samples, "sample", "samples"),
            (self.ik_calls, "IK call", "IK calls"),
            (self.collision_checks, "collision check", "collision checks"),
            (self.roadmap_vertices, "roadmap vertex", "roadmap vertices"),
            (self.failures, "failure", "failures"),
        ] {
            write!(f, ", {n} {}", if n == 1 { one } else { many })?;
        }
        if self.reused > 0 {
            write!(f, ", {} reused", self.reused)?;
        }
        Ok(())
    }
}

impl std::fmt::Display for ImprovementRound {
    /// `round 2 (seed 1234): makespan 61.30 s, shorter; best 61.30 s at 7.2 s` (the first
    /// plan's run is `first plan (seed 1)`).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.round == 0 {
            write!(f, "first plan (seed {})", self.seed)?;
        } else {
            write!(f, "round {} (seed {})", self.round, self.seed)?;
        }
        if let Some(m) = self.makespan_s {
            write!(f, ": makespan {m:.2} s")?;
        }
        match &self.outcome {
            RoundOutcome::Shorter if self.round == 0 => {}
            RoundOutcome::Shorter => f.write_str(", shorter")?,
            RoundOutcome::NotShorter => f.write_str(", not shorter")?,
            RoundOutcome::NoPlan(why) => write!(f, ": no plan ({why})")?,
            RoundOutcome::OutOfTime => f.write_str(": out of time, dropped")?,
            RoundOutcome::Stopped => f.write_str(": stopped, dropped")?,
        }
        if let Some(b) = self.best_makespan_s {
            write!(f, "; best {b:.2} s")?;
        }
        write!(f, " at {:.1} s", self.ended_at_s)
    }
}

/// A backtrack: which step failed, why, and which step took the cause.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Backtrack {
    /// The step that failed (`from_step`, its number, in files).
    #[serde(rename = "from_step")]
    pub from: Step,
    /// The step that changed something in answer (`to_step` in files).
    #[serde(rename = "to_step")]
    pub to: Step,
    /// The failure's cause.
    pub cause: Cause,
}

/// Statistics of a refinement run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stats {
    /// Steps 1–4, in order (index by [`Step::index`], or read with [`Stats::step`]).
    pub steps: [StepStats; 4],
    /// Total wall-clock planning time (s).
    pub planning_time_s: f64,
    /// Every backtrack, in order.
    pub backtracks: Vec<Backtrack>,
    /// A lower bound (s) on the makespan of any plan of the final Steps 1–3 values (the
    /// longest path through the robots' sequences and ≺ of straight-line solo durations);
    /// `None` until Step 4 has run. Absent in plan files from before it existed.
    #[serde(default)]
    pub makespan_lower_bound_s: Option<f64>,
    /// Anytime improvement (`refine solve --improve`): every round in order, the first plan's
    /// run first; empty when the run did not improve. The plan's other statistics are those
    /// of the round it comes from, except [`planning_time_s`](Self::planning_time_s), which
    /// counts every round.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub improvement: Vec<ImprovementRound>,
    /// The other schedule's Step 4 on this plan's own Steps 1–3 values (`refine solve
    /// --paired`): a truly paired comparison. `None` when not asked for.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paired: Option<PairedPlan>,
}

/// The other schedule's Step 4 (synchronous for an asynchronous plan, and the other way
/// round) on the very placements, transition configurations and roadmaps a plan refined,
/// and its validation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairedPlan {
    /// The schedule it ran: `"sync"` or `"async"`.
    pub schedule: String,
    /// Its makespan (s); `None` when it found no valid plan.
    pub makespan_s: Option<f64>,
    /// The same in 240 Hz steps.
    pub makespan_steps: Option<u64>,
    /// Why not, when it found none (Step 4's failure, the validator's verdict, the time limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Wall-clock time (s) of that Step 4 and its validation; not part of `planning_time_s`.
    pub time_s: f64,
}

/// One round of anytime improvement: a whole refinement with a seed of its own, kept if its
/// plan is shorter than the best so far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImprovementRound {
    /// 0 for the first plan's run, then 1, 2, …
    pub round: u32,
    /// The seed the round ran with: `refine solve --seed` with it gives the round's plan.
    pub seed: u64,
    /// When the round ended (s since the run began).
    pub ended_at_s: f64,
    /// The round's own plan's makespan (s); `None` if it found no plan.
    pub makespan_s: Option<f64>,
    /// The shortest makespan (s) found up to and including this round: the improvement curve.
    pub best_makespan_s: Option<f64>,
    /// What became of the round.
    pub outcome: RoundOutcome,
}

/// What became of an improvement round.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum RoundOutcome {
    /// Its plan is shorter than every earlier one (the first plan's round too): kept.
    Shorter,
    /// It found a plan, no shorter than the best so far.
    NotShorter,
    /// It found no plan within its limits (why, in the refinement's words).
    NoPlan(String),
    /// The improvement budget or the run's time limit ended it before it had a plan.
    OutOfTime,
    /// The run's stop flag ended it (Ctrl-C): the best plan so far is the answer.
    Stopped,
}

impl Stats {
    /// What `step` did, over all its attempts.
    pub fn step(&self, step: Step) -> &StepStats {
        &self.steps[step.index()]
    }

    /// What `step` did, to add an attempt's figures to.
    pub fn step_mut(&mut self, step: Step) -> &mut StepStats {
        &mut self.steps[step.index()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::BasePose;

    #[test]
    fn an_improvement_round_prints_its_seed_outcome_and_the_best_so_far() {
        let mut r = ImprovementRound {
            round: 0,
            seed: 1,
            ended_at_s: 2.04,
            makespan_s: Some(72.6),
            best_makespan_s: Some(72.6),
            outcome: RoundOutcome::Shorter,
        };
        assert_eq!(
            r.to_string(),
            "first plan (seed 1): makespan 72.60 s; best 72.60 s at 2.0 s"
        );
        r.round = 3;
        r.seed = 99;
        r.makespan_s = None;
        r.outcome = RoundOutcome::NoPlan("Step 2 ran out".into());
        assert_eq!(
            r.to_string(),
            "round 3 (seed 99): no plan (Step 2 ran out); best 72.60 s at 2.0 s"
        );
    }

    #[test]
    fn step_stats_print_every_count_with_its_unit() {
        let s = StepStats {
            wall_time_s: 0.1444,
            samples: 3496,
            ik_calls: 1,
            collision_checks: 26239,
            roadmap_vertices: 0,
            roadmap_edges: 7,
            failures: 5,
            reused: 0,
        };
        let line = "0.144 s, 3496 samples, 1 IK call, 26239 collision checks, 0 roadmap vertices, 5 failures";
        assert_eq!(s.to_string(), line);
        assert_eq!(format!("{s:8}"), format!("   {line}"));
        let memo = StepStats { reused: 12, ..s };
        assert_eq!(memo.to_string(), format!("{line}, 12 reused"));
    }

    #[test]
    fn steps_round_up_but_ignore_float_noise() {
        assert_eq!(seconds_to_steps(1.0), 240);
        assert_eq!(seconds_to_steps(1.0 + 1e-12), 240);
        assert_eq!(seconds_to_steps(1.001), 241);
        assert_eq!(seconds_to_steps(0.0), 0);
    }

    #[test]
    fn trajectory_interpolates_between_waypoints() {
        let q = |x: f64| RobotConfig {
            base: BasePose::new(x, 0.0, 0.0),
            ..Default::default()
        };
        let t = Trajectory {
            robot: RobotId::new(0),
            waypoints: vec![
                Waypoint { t: 0.0, q: q(0.0) },
                Waypoint { t: 2.0, q: q(1.0) },
                Waypoint { t: 3.0, q: q(1.0) },
            ],
        };
        assert_eq!(t.end_time(), 3.0);
        assert_eq!(t.at(1.0).map(|c| c.base.x), Some(0.5));
        assert_eq!(t.at(-1.0).map(|c| c.base.x), Some(0.0));
        assert_eq!(t.at(9.0).map(|c| c.base.x), Some(1.0));
        assert_eq!(Trajectory::default().at(0.0), None);
    }
}
