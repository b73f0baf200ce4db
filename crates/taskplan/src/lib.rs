//! # taskplan — from a goal to a task plan ⟨{a_r}, ≺⟩
//!
//! The paper refines a task plan that someone wrote; users state goals ("every box in the
//! cabinet"). This crate turns a problem that gives a `goal:` into task plans the refinement
//! (`refine`) can refine, best first:
//!
//! 1. [`reach`]: which robot can work at which region (kin's base sampler and IK on a few
//!    sample points, once per problem);
//! 2. `route`: each object's cheapest chain of regions from where it is to a goal region, each
//!    hop by a robot that reaches both ends — intermediate regions are hand-over points, like
//!    Fig. 1's shelf;
//! 3. `schedule`: which robot makes which hop in what order, by list scheduling (a min-min
//!    greedy and a beam) on straight-line time estimates (`estimate`), ranked by estimated
//!    makespan;
//! 4. `emit`: the robots' action sequences and the minimal ≺ (only where an object passes
//!    from one robot to another, transitive orderings dropped), as the problem format's
//!    [`PlanSpec`], which [`Problem::plan_from_spec`](hcsp_core::Problem::plan_from_spec) checks like a file's plan.
//!
//! [`Bans`] carry what a failed refinement taught (a robot that could not serve a region, a
//! region too crowded to hand over in) into the next call: `refine::goal` runs that loop.
//!
//! Task planning is deterministic and does not depend on the run's seed: the reachability
//! test draws from fixed streams, and every tie is broken by index.
//!
//! # Example
//! ```
//! use taskplan::{Bans, TaskOptions, TaskPlanner};
//!
//! let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
//! let mut scenario = kin::Scenario::load(format!("{dir}/fig1_goal.ron"))?;
//! let planner = TaskPlanner::new(&scenario, &TaskOptions::default());
//! let best = &planner.candidates(&Bans::default())?[0];
//! // r1 alone reaches the tables, r2 and r3 alone the cabinet: every box is handed over.
//! assert_eq!(best.plan.orderings.len(), 4);
//! let file = std::path::Path::new("fig1_goal.ron");
//! scenario.set_plan_from_spec(&best.plan, file)?;
//! assert_eq!(scenario.problem().plan.actions().len(), 16);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bans;
mod emit;
mod error;
mod estimate;
pub mod reach;
mod route;
mod schedule;

pub use bans::Bans;
pub use error::TaskError;
pub use reach::{ReachOptions, Reachability};

use hcsp_core::format::spec::PlanSpec;
use hcsp_core::{MovableId, RegionId};
use kin::Scenario;
use serde::Serialize;

/// How the task planner estimates and searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskOptions {
    /// The reachability test.
    pub reach: ReachOptions,
    /// Time (s) per pick or place beyond the arm's straight-line motion to the grasp and
    /// back: the approach and retreat lines, the grasp or release.
    pub handling_s: f64,
    /// Partial schedules the beam keeps.
    pub beam_width: usize,
    /// Weight of the spread of the robots' work (the busiest robot's, then the next
    /// busiest's, and so on; s per s) beside the estimated makespan when task
    /// plans are ranked: the loads are balanced where the makespan barely differs. (In Fig. 1
    /// the makespan is r1's chain to the shelf whoever carries on from there; this is what
    /// shares the shelf-to-cabinet hops between r2 and r3.)
    pub balance: f64,
    /// Task plans returned at most per call, best first.
    pub max_candidates: usize,
}

impl Default for TaskOptions {
    fn default() -> Self {
        Self {
            reach: ReachOptions::default(),
            handling_s: 2.0,
            beam_width: 64,
            balance: 1.0,
            max_candidates: 8,
        }
    }
}

/// One task plan the planner proposes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Candidate {
    /// The task plan in the problem format's terms.
    pub plan: PlanSpec,
    /// Its estimated makespan (s): straight-line travel at the velocity limits, handling, and
    /// waits for hand-overs, other robots otherwise ignored.
    pub estimate_s: f64,
    /// Per robot, its estimated work (s): driving, picking, carrying, placing; waits left out.
    pub loads_s: Vec<f64>,
    /// Per object, the regions it passes through (start first), for the objects that move.
    pub routes: Vec<(MovableId, Vec<RegionId>)>,
}

/// The task planner of one problem: its reachability table, computed once.
#[derive(Debug)]
pub struct TaskPlanner<'a> {
    scenario: &'a Scenario,
    options: TaskOptions,
    reach: Reachability,
}

impl<'a> TaskPlanner<'a> {
    /// A planner for the scenario's problem (its goal); computes the reachability table.
    pub fn new(scenario: &'a Scenario, options: &TaskOptions) -> Self {
        Self {
            scenario,
            options: *options,
            reach: Reachability::compute(scenario, &options.reach),
        }
    }

    /// A planner with a reachability table computed before (for the same problem): what a
    /// feedback loop uses to plan again without testing again.
    pub fn with_reachability(
        scenario: &'a Scenario,
        options: &TaskOptions,
        reach: Reachability,
    ) -> Self {
        Self {
            scenario,
            options: *options,
            reach,
        }
    }

    /// The reachability table.
    pub fn reachability(&self) -> &Reachability {
        &self.reach
    }

    /// Task plans meeting the goal under `bans`, best (lowest estimated makespan) first, at
    /// most [`TaskOptions::max_candidates`], all different. An error when an object has no
    /// route, or a robot with an end pose has nothing to do.
    pub fn candidates(&self, bans: &Bans) -> Result<Vec<Candidate>, TaskError> {
        let problem = self.scenario.problem();
        let estimates =
            estimate::Estimates::new(self.scenario, &self.reach, self.options.handling_s);
        let mut hops = Vec::new();
        let mut before = Vec::new();
        let mut routes = Vec::new();
        let goal = problem.goal.as_ref();
        for m in problem.movable_ids() {
            let Some(targets) = goal.and_then(|g| g.regions_of(m)) else {
                continue;
            };
            let reaches = |r, w| self.reach.reaches(r, w) && !bans.robot_region.contains(&(r, w));
            let route = route::route(problem, &self.reach, &estimates, bans, m, targets)
                .ok_or_else(|| TaskError::unreachable(problem, m, targets, reaches))?;
            if route.is_empty() {
                continue;
            }
            let mut regions = vec![route[0].from];
            for (k, hop) in route.into_iter().enumerate() {
                regions.push(hop.to);
                before.push((k > 0).then(|| hops.len() - 1));
                hops.push(hop);
            }
            routes.push((m, regions));
        }
        let ends: Vec<_> = problem.robots.iter().map(|r| r.final_base()).collect();
        let jobs = schedule::Jobs {
            hops: &hops,
            before: &before,
            estimates: &estimates,
            ends: &ends,
        };
        let mut schedules = vec![jobs.greedy()];
        let balance = self.options.balance;
        schedules.extend(jobs.beam(self.options.beam_width, balance));
        schedules.sort_by(|a, b| jobs.score(a, balance).total_cmp(&jobs.score(b, balance)));
        // Local improvement of the best few only: each pass replays every single move.
        let passes = 2 * hops.len();
        let best = schedules.len().min(self.options.max_candidates.max(1));
        for s in &mut schedules[..best] {
            *s = jobs.reassign(s.clone(), balance, passes);
        }
        schedules.sort_by(|a, b| jobs.score(a, balance).total_cmp(&jobs.score(b, balance)));
        let mut out: Vec<Candidate> = Vec::new();
        // A robot with an end pose and no job would never move: such schedules are skipped.
        let idle_with_end = |jobs: &[Vec<usize>]| {
            (0..jobs.len()).find(|&r| jobs[r].is_empty() && ends[r].is_some())
        };
        let mut idle = None;
        for s in schedules {
            if let Some(r) = idle_with_end(&s.jobs) {
                idle.get_or_insert(r);
                continue;
            }
            let plan = emit::plan_spec(problem, &hops, &before, &s.jobs);
            if out.iter().any(|c| c.plan == plan) {
                continue;
            }
            out.push(Candidate {
                plan,
                estimate_s: jobs.makespan(&s),
                loads_s: jobs.loads(&s),
                routes: routes.clone(),
            });
            if out.len() >= self.options.max_candidates {
                break;
            }
        }
        if let (true, Some(r)) = (out.is_empty(), idle) {
            let robot = hcsp_core::RobotId::new(r);
            return Err(TaskError::IdleEndPose {
                robot,
                detail: format!(
                    "robot {:?} has an end pose in the goal but no action in any task plan: the refinement moves a robot only within its actions",
                    problem.robot(robot).name
                ),
            });
        }
        Ok(out)
    }
}
