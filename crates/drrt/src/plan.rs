//! The result of a composite search: a timed trajectory per robot, the schedule of the abstract
//! actions, the makespan (also in 240 Hz steps) and statistics.

use crate::problem::CompositeProblem;
use crate::timeline::{Piece, segment_ends};
use hcsp_core::{ActionSpan, RobotConfig, Trajectory, Waypoint, seconds_to_steps};

/// What a search did (for statistics and benches): its counts, its time, and which planner
/// the plan came from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SearchStats {
    /// The counts of work.
    pub counters: SearchCounters,
    /// Wall time of the search (s).
    pub wall_time_s: f64,
    /// Which planner the plan came from.
    pub source: PlanSource,
}

/// The planner a composite plan came from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PlanSource {
    /// The composite search ([`plan`](crate::plan)).
    #[default]
    Composite,
    /// The prioritized search ([`prioritized`](crate::prioritized)).
    Prioritized,
    /// The synchronous baseline ([`synchronous`](crate::synchronous)).
    Synchronous,
}

/// The counts of a Step-4 search's work (see [`hcsp_core::counters`] for the units).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SearchCounters {
    /// Iterations run (composite search) or states expanded (SIPP).
    pub iterations: u64,
    /// Vertices of the search tree (composite search) or SIPP states created.
    pub tree_vertices: u64,
    /// Vertices added by the greedy (shortest-path) expansion.
    pub greedy_vertices: u64,
    /// Vertices added by the random (oracle) expansion.
    pub random_vertices: u64,
    /// Composite edges checked.
    pub edge_checks: u64,
    /// Roadmap edges prm had not validated, checked for their robot alone (at most once each).
    pub solo_checks: u64,
    /// Proposals of a composite edge already found in collision (skipped without a check).
    pub repeated_proposals: u64,
    /// Composite edges found in collision.
    pub edges_in_collision: u64,
    /// Robot configurations placed for checking (FK + collision queries).
    pub config_checks: u64,
    /// geom collision queries.
    pub geom_queries: u64,
    /// Waits removed or halved by re-timing.
    pub waits_shortened: u64,
    /// Stretches of a robot's path replaced by a straight motion (makespan pass).
    pub shortcuts: u64,
    /// Roadmap edges the prioritized search banned after its dense re-check found them
    /// touching the world between prm's samples (each one re-planned a robot).
    pub repairs: u64,
    /// Nodes of the prioritized search's priority tree expanded (each a dense check of one
    /// whole plan).
    pub priority_nodes: u64,
}

impl hcsp_core::Counters for SearchCounters {
    fn add(&mut self, o: &Self) {
        self.iterations += o.iterations;
        self.tree_vertices += o.tree_vertices;
        self.greedy_vertices += o.greedy_vertices;
        self.random_vertices += o.random_vertices;
        self.edge_checks += o.edge_checks;
        self.solo_checks += o.solo_checks;
        self.repeated_proposals += o.repeated_proposals;
        self.edges_in_collision += o.edges_in_collision;
        self.config_checks += o.config_checks;
        self.geom_queries += o.geom_queries;
        self.waits_shortened += o.waits_shortened;
        self.shortcuts += o.shortcuts;
        self.repairs += o.repairs;
        self.priority_nodes += o.priority_nodes;
    }
}

impl std::fmt::Display for SearchCounters {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} iterations, {} tree vertices, {} edge checks ({} in collision), \
             {} configurations checked, {} geom queries, {} shortcuts, {} waits shortened, \
             {} priority nodes, {} repairs",
            self.iterations,
            self.tree_vertices,
            self.edge_checks,
            self.edges_in_collision,
            self.config_checks,
            self.geom_queries,
            self.shortcuts,
            self.waits_shortened,
            self.priority_nodes,
            self.repairs
        )
    }
}

/// A composite plan: timed trajectories and the action schedule.
#[derive(Clone, Debug, PartialEq)]
pub struct CompositePlan {
    /// One trajectory per robot, in the problem's robot order. Piecewise linear; a robot that
    /// waits has two waypoints with the same configuration; each ends when its robot is done.
    pub trajectories: Vec<Trajectory>,
    /// Start and end of every abstract action that has segments, ordered by action id. An
    /// action starts when its robot starts moving in its first segment (a wait before that is
    /// not part of the action) and ends when its completing segment reaches its goal (or,
    /// without one, when its last segment does).
    pub schedule: Vec<ActionSpan>,
    /// End time (s) of the last robot.
    pub makespan: f64,
    /// The makespan in simulation steps at 240 Hz (rounded up).
    pub makespan_steps: u64,
    /// Per robot, per segment: the time (s) its goal is reached.
    pub segment_ends: Vec<Vec<f64>>,
    /// What the search did.
    pub stats: SearchStats,
}

/// Turns timed pieces into a plan.
pub(crate) fn assemble(
    p: &CompositeProblem,
    pieces: &[Vec<Piece>],
    stats: SearchStats,
) -> CompositePlan {
    let waypoints = pieces
        .iter()
        .zip(&p.robots)
        .map(|(ps, track)| {
            let mut w = Vec::with_capacity(2 * ps.len() + 1);
            w.push((0.0, ps.first().map_or(track.start, |x| x.from)));
            for x in ps {
                w.push((x.t0, x.from));
                w.push((x.t1, x.to));
            }
            w
        })
        .collect();
    // A segment starts when its robot first moves in it (waiting before is not part of it).
    let starts = pieces
        .iter()
        .zip(&p.robots)
        .map(|(ps, track)| {
            (0..track.segments.len())
                .map(|k| {
                    ps.iter()
                        .find(|x| x.segment == k && x.from != x.to)
                        .map_or(f64::NAN, |x| x.t0)
                })
                .collect()
        })
        .collect();
    finish(p, waypoints, starts, segment_ends(p, pieces), stats)
}

/// Builds the plan from raw per-robot waypoints (times non-decreasing) and segment end times:
/// yaw unwrapped, repeated waypoints of a long wait merged, trailing waits dropped.
pub(crate) fn finish(
    p: &CompositeProblem,
    waypoints: Vec<Vec<(f64, RobotConfig)>>,
    segment_starts: Vec<Vec<f64>>,
    segment_ends: Vec<Vec<f64>>,
    stats: SearchStats,
) -> CompositePlan {
    let trajectories: Vec<Trajectory> = waypoints
        .into_iter()
        .zip(&p.robots)
        .map(|(raw, track)| {
            let mut out: Vec<Waypoint> = Vec::with_capacity(raw.len());
            for (t, mut q) in raw {
                if let Some(last) = out.last() {
                    q.base.yaw = last.q.base.yaw + prm::yaw_difference(last.q.base.yaw, q.base.yaw);
                }
                let n = out.len();
                if n > 0 && t <= out[n - 1].t {
                    // Same instant (a zero-length edge): keep the later configuration.
                    out[n - 1].q = q;
                    continue;
                }
                if n >= 2 && out[n - 1].q == q && out[n - 2].q == q {
                    // Still waiting: extend the wait.
                    out[n - 1].t = t;
                    continue;
                }
                out.push(Waypoint { t, q });
            }
            // A robot that is done stays where it is: its trajectory ends when it arrives.
            while out.len() >= 2 && out[out.len() - 1].q == out[out.len() - 2].q {
                out.pop();
            }
            Trajectory {
                robot: track.robot,
                waypoints: out,
            }
        })
        .collect();
    let mut schedule = Vec::new();
    for (r, track) in p.robots.iter().enumerate() {
        let ends = &segment_ends[r];
        let mut k = 0;
        while k < track.segments.len() {
            let action = track.segments[k].action;
            let mut start = None;
            let mut end = None;
            let mut j = k;
            while j < track.segments.len() && track.segments[j].action == action {
                // The action starts when the robot sets off past its gates (a wait before it):
                // in its first segment that moves (a fixed base's zero-length base segment
                // never does, so its action starts with the arm).
                if !track.segments[j].gate && start.is_none() && !segment_starts[r][j].is_nan() {
                    start = Some(segment_starts[r][j]);
                }
                if track.segments[j].completes && end.is_none() {
                    end = Some(ends[j]);
                }
                j += 1;
            }
            let start = start.unwrap_or(segment_starts[r][k]);
            schedule.push(ActionSpan {
                action,
                start,
                end: end.unwrap_or(ends[j - 1]),
            });
            k = j;
        }
    }
    schedule.sort_by_key(|s| s.action);
    let makespan = trajectories
        .iter()
        .map(Trajectory::end_time)
        .fold(0.0, f64::max);
    CompositePlan {
        trajectories,
        schedule,
        makespan,
        makespan_steps: seconds_to_steps(makespan),
        segment_ends,
        stats,
    }
}
