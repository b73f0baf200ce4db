//! From a goal to a validated plan: the task planner ([`taskplan`]) in front of the
//! refinement, with feedback.
//!
//! [`solve_goal`] asks the task planner for its task plans, best first, and refines the first
//! ([`crate::solve`]). When the refinement fails for a reason the task level can change, the
//! failure becomes a [`Bans`] entry and the task planner plans again around it:
//!
//! - Step 2 or Step 3 could not serve an action (Kin, CFree or Motion at that action, the
//!   cause behind most backtracks): its robot is banned from that region — the reachability
//!   test said yes on its few samples, the refinement could not make it work;
//! - Step 1 could not place objects in a region an object was to be handed over in: the region
//!   is banned as a hand-over point (too crowded).
//!
//! Any other failure moves on to the next task plan of the current list. A time limit or a
//! stop ends the loop: the run's whole `time_limit` is shared by task planning and every
//! attempt. Every attempt is recorded ([`TaskPlanRecord`]) for the run record.

use crate::refinement::{Progress, SolveError, SolveOptions};
use hcsp_core::format::spec::PlanSpec;
use hcsp_core::{ConstraintKind, LoadError, Plan, Problem, Step};
use kin::Scenario;
use serde::{Deserialize, Serialize};
use std::time::Instant;
use taskplan::{Bans, Candidate, TaskError, TaskOptions, TaskPlanner};

/// How [`solve_goal`] plans the task and how many task plans it tries.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GoalOptions {
    /// The task planner's options.
    pub task: TaskOptions,
    /// Task plans refined at most before giving up (each a whole refinement).
    pub max_task_plans: usize,
}

impl Default for GoalOptions {
    fn default() -> Self {
        Self {
            task: TaskOptions::default(),
            max_task_plans: 4,
        }
    }
}

/// One task plan [`solve_goal`] refined, and how that went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskPlanRecord {
    /// The task planner's estimate of its makespan (s).
    pub estimate_s: f64,
    /// The task plan, in the problem format's terms.
    pub plan: PlanSpec,
    /// Whether the refinement found (and validated) a plan for it.
    pub solved: bool,
    /// Why not, when it did not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// What the failure taught the task planner ("r2 banned from w3"), if anything.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ban: Option<String>,
    /// Wall-clock time of its refinement (s).
    pub time_s: f64,
}

/// What [`solve_goal`] did, plan or not.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GoalRun {
    /// The reachability table in words, one line per robot.
    pub reachability: String,
    /// Wall-clock time of task planning (s): the reachability table and every call for task
    /// plans.
    pub task_planning_s: f64,
    /// The task plans refined, in order.
    pub attempts: Vec<TaskPlanRecord>,
}

/// Why [`solve_goal`] found no plan.
#[derive(Debug, thiserror::Error)]
pub enum GoalError {
    /// The task planner has no task plan (left): an object no chain of robots can carry.
    #[error("task planning: {0}")]
    Task(#[from] TaskError),
    /// The task planner's plan broke the problem format's rules (a bug: reported, not hidden).
    #[error("task planning produced an invalid task plan: {0}")]
    InvalidTaskPlan(#[from] LoadError),
    /// The last task plan tried failed to refine; `tried` task plans were refined in all.
    #[error("{error} (the last of {tried} task plans tried)")]
    Refine {
        /// The last refinement's error.
        error: Box<SolveError>,
        /// Task plans refined.
        tried: usize,
    },
}

impl GoalError {
    /// The refinement's error, if a refinement ran and failed.
    pub fn solve_error(&self) -> Option<&SolveError> {
        match self {
            GoalError::Refine { error, .. } => Some(error),
            _ => None,
        }
    }
}

/// Plans the task of `scenario`'s goal and refines it, with feedback (module docs). On
/// success the scenario holds the task plan the returned plan refines; on failure the last
/// one tried (or none). `announce` is called with each task plan before it is refined, and
/// the attempts before it (how each failed, what it taught), so a caller can say why a task
/// plan is being replaced.
pub fn solve_goal(
    scenario: &mut Scenario,
    options: &SolveOptions,
    goal: &GoalOptions,
    progress: &mut dyn Progress,
    announce: &mut dyn FnMut(&Problem, &[TaskPlanRecord], &Candidate),
) -> (Result<Plan, GoalError>, GoalRun) {
    let started = Instant::now();
    let mut run = GoalRun::default();
    let result = (|| {
        let planner_clock = Instant::now();
        let file = scenario.file().to_path_buf();
        // The planner borrows the scenario, which each attempt's plan changes: it is made
        // again (with the table computed once) whenever the bans change.
        let (mut candidates, reach) = {
            let planner = TaskPlanner::new(scenario, &goal.task);
            let c = planner.candidates(&Bans::default())?;
            (c, planner.reachability().clone())
        };
        run.reachability = reach.describe(scenario.problem());
        run.task_planning_s += planner_clock.elapsed().as_secs_f64();
        let mut bans = Bans::default();
        let mut tried: Vec<PlanSpec> = Vec::new();
        let mut last: Option<Box<SolveError>> = None;
        while tried.len() < goal.max_task_plans.max(1) {
            let Some(candidate) = candidates
                .iter()
                .find(|c| !tried.contains(&c.plan))
                .cloned()
            else {
                break;
            };
            scenario.set_plan_from_spec(&candidate.plan, &file)?;
            announce(scenario.problem(), &run.attempts, &candidate);
            tried.push(candidate.plan.clone());
            let remaining = options.time_limit.saturating_sub(started.elapsed());
            let attempt = SolveOptions {
                time_limit: remaining,
                ..options.clone()
            };
            let clock = Instant::now();
            let outcome = crate::solve(scenario, &attempt, progress);
            let mut record = TaskPlanRecord {
                estimate_s: candidate.estimate_s,
                plan: candidate.plan.clone(),
                solved: outcome.is_ok(),
                error: None,
                ban: None,
                time_s: clock.elapsed().as_secs_f64(),
            };
            match outcome {
                Ok(mut plan) => {
                    run.attempts.push(record);
                    // The run's planning time: task planning and every task plan tried.
                    plan.stats.planning_time_s = started.elapsed().as_secs_f64();
                    return Ok(plan);
                }
                Err(e) => {
                    record.error = Some(e.to_string());
                    let stop = matches!(
                        e.as_ref(),
                        SolveError::TimeLimit { .. } | SolveError::Stopped { .. }
                    );
                    let ban = (!stop)
                        .then(|| ban_for(scenario.problem(), &e, &bans))
                        .flatten();
                    record.ban = ban.as_ref().map(|b| b.describe(scenario.problem()));
                    run.attempts.push(record);
                    last = Some(e);
                    if stop {
                        break;
                    }
                    // A new ban: plan again around it. Otherwise the next task plan of the list.
                    if let Some(ban) = ban {
                        ban.apply(&mut bans);
                        let clock = Instant::now();
                        let planner =
                            TaskPlanner::with_reachability(scenario, &goal.task, reach.clone());
                        candidates = planner.candidates(&bans)?;
                        run.task_planning_s += clock.elapsed().as_secs_f64();
                    }
                }
            }
        }
        match last {
            Some(mut error) => {
                // The run's planning time, as for a plan: task planning and every attempt.
                error.stats_mut().planning_time_s = started.elapsed().as_secs_f64();
                Err(GoalError::Refine {
                    error,
                    tried: tried.len(),
                })
            }
            // Every candidate was tried already (or the list was empty): nothing left.
            None => Err(GoalError::Task(TaskError::Exhausted {
                detail: "the task planner has no task plan to try".into(),
            })),
        }
    })();
    (result, run)
}

/// A ban a failure teaches.
enum Ban {
    RobotRegion(hcsp_core::RobotId, hcsp_core::RegionId),
    Handover(hcsp_core::RegionId),
}

impl Ban {
    fn describe(&self, problem: &Problem) -> String {
        match *self {
            Ban::RobotRegion(r, w) => format!(
                "{} banned from {}",
                problem.robot(r).name,
                problem.region(w).name
            ),
            Ban::Handover(w) => format!("{} banned as a hand-over region", problem.region(w).name),
        }
    }

    fn apply(&self, bans: &mut Bans) {
        match *self {
            Ban::RobotRegion(r, w) => {
                bans.robot_region.insert((r, w));
            }
            Ban::Handover(w) => {
                bans.handover.insert(w);
            }
        }
    }
}

/// What the failure `e` of refining `problem`'s current task plan says the task planner
/// should avoid, if it is new (module docs).
fn ban_for(problem: &Problem, e: &SolveError, bans: &Bans) -> Option<Ban> {
    let (from, cause) = match e {
        SolveError::Infeasible { step, cause, .. } => (*step, cause.clone()),
        _ => {
            let d = crate::diagnosis::dominant(&e.stats().backtracks)?;
            (d.from, d.cause())
        }
    };
    let ban = match (from, cause.constraint, cause.action) {
        (
            Step::Transitions | Step::Motion,
            ConstraintKind::Kin | ConstraintKind::CFree | ConstraintKind::Motion,
            Some(a),
        ) => {
            let a = problem.plan.action(a);
            Ban::RobotRegion(a.robot, a.to)
        }
        (Step::Placements, _, _) => {
            let w = cause.region?;
            // Only a region some object passes through (neither where it starts nor ends).
            let finals = problem.final_regions();
            let handover = problem.movable_ids().any(|m| {
                problem.object(m).initial_region != w
                    && finals[m.index()] != w
                    && problem.plan.moves_of(m).iter().any(|mv| mv.to == w)
            });
            if !handover {
                return None;
            }
            Ban::Handover(w)
        }
        _ => return None,
    };
    let new = match ban {
        Ban::RobotRegion(r, w) => !bans.robot_region.contains(&(r, w)),
        Ban::Handover(w) => !bans.handover.contains(&w),
    };
    new.then_some(ban)
}

/// Plans the task of a goal problem and returns the best task plan with the reachability
/// table in words: what `refine plan-task` writes.
pub fn plan_task(
    scenario: &Scenario,
    options: &TaskOptions,
) -> Result<(Candidate, String), TaskError> {
    let planner = TaskPlanner::new(scenario, options);
    let best = planner.candidates(&Bans::default())?.into_iter().next();
    let reach = planner.reachability().describe(scenario.problem());
    best.map(|c| (c, reach)).ok_or(TaskError::Exhausted {
        detail: "the task planner found no task plan".into(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hcsp_core::{ActionId, Cause, Stats};

    fn fig1() -> Problem {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures");
        Problem::load(format!("{dir}/fig1.ron")).expect("fig1 loads")
    }

    fn infeasible(step: Step, cause: Cause) -> SolveError {
        SolveError::Infeasible {
            step,
            cause,
            detail: String::new(),
            stats: Box::default(),
        }
    }

    #[test]
    fn a_robot_that_cannot_serve_an_action_is_banned_from_its_region() {
        let p = fig1();
        // r2's action 0: the transit to m1 on the shelf (w3).
        let a = p.plan.sequence(hcsp_core::RobotId::new(1))[0];
        let e = infeasible(
            Step::Transitions,
            Cause::new(ConstraintKind::Kin).at_action(a),
        );
        let ban = ban_for(&p, &e, &Bans::default()).expect("a ban");
        assert_eq!(ban.describe(&p), "r2 banned from w3");
        // Learnt once: the same failure again teaches nothing new.
        let mut bans = Bans::default();
        ban.apply(&mut bans);
        assert!(ban_for(&p, &e, &bans).is_none());
    }

    #[test]
    fn a_crowded_hand_over_region_is_banned_but_an_end_region_is_not() {
        let p = fig1();
        let w3 = p.region_by_name("w3").expect("w3");
        let w4 = p.region_by_name("w4").expect("w4");
        let crowded = |w| {
            infeasible(
                Step::Placements,
                Cause::new(ConstraintKind::CFree).in_region(w),
            )
        };
        let ban = ban_for(&p, &crowded(w3), &Bans::default()).expect("a ban");
        assert_eq!(ban.describe(&p), "w3 banned as a hand-over region");
        // The cabinet is where the boxes end: the task level cannot route round it.
        assert!(ban_for(&p, &crowded(w4), &Bans::default()).is_none());
    }

    #[test]
    fn a_failure_of_step_4_or_without_a_cause_bans_nothing() {
        let p = fig1();
        let e = infeasible(
            Step::Composite,
            Cause::new(ConstraintKind::CFree).at_action(ActionId::new(0)),
        );
        assert!(ban_for(&p, &e, &Bans::default()).is_none());
        let e = SolveError::BacktrackLimit {
            count: 0,
            detail: String::new(),
            stats: Box::new(Stats::default()),
        };
        assert!(ban_for(&p, &e, &Bans::default()).is_none());
    }
}
