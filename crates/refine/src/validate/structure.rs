//! The checks that need no geometry: trajectories well formed, the initial
//! state, joint and velocity limits, the schedule against the task plan and
//! the assigned configurations, and the orderings.

use super::motion::Motions;
use super::{
    CONFIG_TOLERANCE, MAX_MAKESPAN, OrderingSource, TIME_TOLERANCE, VELOCITY_SLACK, Violation,
};
use hcsp_core::{
    ActionKind, ActionSpan, Ordering, Plan, Problem, ROBOT_DOF, RobotConfig, wrap_angle,
};
use kin::Scenario;

/// What the later checks build on: usable motions and each action's span.
#[derive(Debug)]
pub(crate) struct Structure {
    /// One usable trajectory per robot.
    pub(crate) motions: Motions,
    /// The (first) span of each action, indexed by [`ActionId`].
    pub(crate) spans: Vec<Option<ActionSpan>>,
}

/// Runs the structural checks, appending what fails to `out`.
pub(crate) fn check(scenario: &Scenario, plan: &Plan, out: &mut Vec<Violation>) -> Structure {
    let p = scenario.problem();
    if plan.problem != p.name {
        out.push(Violation::Schedule {
            detail: format!(
                "the plan is for problem {:?}, not {:?}",
                plan.problem, p.name
            ),
        });
    }
    check_trajectories(p, plan, out);
    let motions = Motions::new(p, &plan.trajectories);
    if !at_most(motions.makespan(), MAX_MAKESPAN) {
        out.push(Violation::Schedule {
            detail: format!(
                "the plan lasts {} s, more than the supported maximum of {MAX_MAKESPAN} s: its collisions were not checked",
                motions.makespan()
            ),
        });
    }
    check_initial_state(p, plan, out);
    check_limits(scenario, plan, out);
    check_fixed_bases(p, plan, out);
    let spans = check_schedule(p, plan, &motions, out);
    check_assignment(p, plan, &motions, &spans, out);
    check_orderings(p, plan, &spans, out);
    Structure { motions, spans }
}

/// `value ≤ bound`, false for NaN (so that NaN always counts as a violation).
pub(crate) fn at_most(value: f64, bound: f64) -> bool {
    value <= bound
}

/// The largest per-joint difference between two configurations, yaw modulo 2π.
pub(crate) fn config_distance(a: &RobotConfig, b: &RobotConfig) -> f64 {
    let (qa, qb) = (a.to_array(), b.to_array());
    (0..ROBOT_DOF)
        .map(|k| {
            let d = qa[k] - qb[k];
            if k == 2 { wrap_angle(d).abs() } else { d.abs() }
        })
        .fold(0.0, f64::max)
}

fn check_trajectories(p: &Problem, plan: &Plan, out: &mut Vec<Violation>) {
    if plan.trajectories.len() != p.robots.len() {
        out.push(Violation::Schedule {
            detail: format!(
                "the plan has {} trajectories for {} robots",
                plan.trajectories.len(),
                p.robots.len()
            ),
        });
    }
    for (i, tr) in plan.trajectories.iter().enumerate() {
        let Some(robot) = p.robots.get(tr.robot.index()) else {
            out.push(Violation::Schedule {
                detail: format!("trajectory {i} is for {:?}, which does not exist", tr.robot),
            });
            continue;
        };
        let name = &robot.name;
        if tr.robot.index() != i {
            out.push(Violation::Schedule {
                detail: format!(
                    "trajectory {i} is robot {name:?}'s, which should be trajectory {}",
                    tr.robot.index()
                ),
            });
        }
        if tr.waypoints.is_empty() {
            out.push(Violation::Schedule {
                detail: format!("robot {name:?} has no waypoints"),
            });
        }
        for (k, w) in tr.waypoints.iter().enumerate() {
            if !w.t.is_finite() || w.q.to_array().iter().any(|v| !v.is_finite()) {
                out.push(Violation::Schedule {
                    detail: format!("robot {name:?} waypoint {k} is not finite (t = {})", w.t),
                });
            } else if k > 0 && w.t <= tr.waypoints[k - 1].t {
                out.push(Violation::Schedule {
                    detail: format!(
                        "robot {name:?} waypoint {k} at t = {} s does not come after waypoint {} at t = {} s",
                        w.t,
                        k - 1,
                        tr.waypoints[k - 1].t
                    ),
                });
            }
        }
    }
}

fn check_initial_state(p: &Problem, plan: &Plan, out: &mut Vec<Violation>) {
    for r in p.robot_ids() {
        let robot = p.robot(r);
        let Some(first) = plan
            .trajectories
            .iter()
            .find(|t| t.robot == r)
            .and_then(|t| t.waypoints.first())
        else {
            out.push(Violation::InitialState {
                robot: robot.name.clone(),
                detail: "has no trajectory".into(),
            });
            continue;
        };
        if !at_most(first.t.abs(), TIME_TOLERANCE) {
            out.push(Violation::InitialState {
                robot: robot.name.clone(),
                detail: format!("starts at t = {} s, not at 0", first.t),
            });
        }
        let d = config_distance(&first.q, &robot.start);
        if !at_most(d, CONFIG_TOLERANCE) {
            out.push(Violation::InitialState {
                robot: robot.name.clone(),
                detail: format!(
                    "starts at {:?}, {d:.4} (m or rad) away from its start configuration {:?}",
                    first.q.to_array(),
                    robot.start.to_array()
                ),
            });
        }
    }
}

/// A fixed base never moves: every waypoint's base is the start's (within
/// [`CONFIG_TOLERANCE`]; yaw not taken modulo 2π, since a trajectory's yaw is unwrapped and
/// a step of 2π between waypoints is a turn). Motion is linear between waypoints, so the
/// waypoints suffice.
fn check_fixed_bases(p: &Problem, plan: &Plan, out: &mut Vec<Violation>) {
    for tr in &plan.trajectories {
        let Some(robot) = p.robots.get(tr.robot.index()).filter(|r| r.is_fixed()) else {
            continue;
        };
        let b0 = robot.start.base;
        // (first time, farthest, count)
        let mut moved: Option<(f64, f64, usize)> = None;
        for wp in &tr.waypoints {
            let b = wp.q.base;
            let d = (b.x - b0.x)
                .abs()
                .max((b.y - b0.y).abs())
                .max((b.yaw - b0.yaw).abs());
            // NaN counts as a move (the trajectory check reports it too).
            if !at_most(d, CONFIG_TOLERANCE) {
                let e = moved.get_or_insert((wp.t, d, 0));
                e.2 += 1;
                if d.is_nan() || d > e.1 {
                    e.1 = d;
                }
            }
        }
        if let Some((t, distance, waypoints)) = moved {
            out.push(Violation::FixedBaseMoved {
                robot: robot.name.clone(),
                t,
                distance,
                waypoints,
            });
        }
    }
}

fn check_limits(scenario: &Scenario, plan: &Plan, out: &mut Vec<Violation>) {
    let p = scenario.problem();
    for tr in &plan.trajectories {
        let Some(robot) = p.robots.get(tr.robot.index()) else {
            continue;
        };
        let model = scenario.model(tr.robot);
        let names = model.joint_names();
        let mut lower = *model.lower();
        let mut upper = *model.upper();
        // The base goes where the problem lets it, not where the URDF's
        // (deliberately wide) prismatic limits would.
        [lower[0], upper[0]] = robot.base_limits.x;
        [lower[1], upper[1]] = robot.base_limits.y;
        let w = &tr.waypoints;
        // A fixed base's limits are its start point: `check_fixed_bases` reports its moves.
        let first = if robot.is_fixed() { 2 } else { 0 };
        for k in first..ROBOT_DOF {
            // (first time, worst value, worst excess, count)
            let mut bad: Option<(f64, f64, f64, usize)> = None;
            for wp in w {
                let v = wp.q.to_array()[k];
                if !v.is_finite() {
                    continue; // reported by the trajectory check
                }
                let excess = (lower[k] - v).max(v - upper[k]);
                if excess > 0.0 {
                    let e = bad.get_or_insert((wp.t, v, excess, 0));
                    e.3 += 1;
                    if excess > e.2 {
                        (e.1, e.2) = (v, excess);
                    }
                }
            }
            if let Some((t, value, _, waypoints)) = bad {
                out.push(Violation::JointLimit {
                    robot: robot.name.clone(),
                    joint: names[k].clone(),
                    t,
                    value,
                    lower: lower[k],
                    upper: upper[k],
                    waypoints,
                });
            }
        }
        let vmax = model.velocity_limits();
        for k in 0..ROBOT_DOF {
            // (t0, t1, speed, count) of the fastest offending segment
            let mut bad: Option<(f64, f64, f64, usize)> = None;
            for s in w.windows(2) {
                let dt = s[1].t - s[0].t;
                if dt.is_nan() || dt <= 0.0 {
                    continue; // reported by the trajectory check
                }
                let speed = (s[1].q.to_array()[k] - s[0].q.to_array()[k]).abs() / dt;
                if speed > vmax[k] * (1.0 + VELOCITY_SLACK) {
                    let e = bad.get_or_insert((s[0].t, s[1].t, speed, 0));
                    e.3 += 1;
                    if speed > e.2 {
                        (e.0, e.1, e.2) = (s[0].t, s[1].t, speed);
                    }
                }
            }
            if let Some((t0, t1, speed, segments)) = bad {
                out.push(Violation::VelocityLimit {
                    robot: robot.name.clone(),
                    joint: names[k].clone(),
                    t0,
                    t1,
                    speed,
                    limit: vmax[k],
                    segments,
                });
            }
        }
    }
}

fn check_schedule(
    p: &Problem,
    plan: &Plan,
    motions: &Motions,
    out: &mut Vec<Violation>,
) -> Vec<Option<ActionSpan>> {
    let n = p.plan.actions().len();
    let mut spans: Vec<Option<ActionSpan>> = vec![None; n];
    let mut seen = vec![0usize; n];
    for s in &plan.schedule {
        let Some(count) = seen.get_mut(s.action.index()) else {
            out.push(Violation::Schedule {
                detail: format!(
                    "a span names {:?}, but the task plan has {n} actions",
                    s.action
                ),
            });
            continue;
        };
        *count += 1;
        let name = p.describe_action(s.action);
        let robot = p.plan.action(s.action).robot;
        let end_of_robot = motions.end(robot);
        if !(s.start.is_finite() && s.end.is_finite()) {
            out.push(Violation::Schedule {
                detail: format!("{name} has a span with non-finite times"),
            });
            continue;
        }
        if s.start < -TIME_TOLERANCE
            || s.end < s.start - TIME_TOLERANCE
            || s.end > end_of_robot + TIME_TOLERANCE
        {
            out.push(Violation::Schedule {
                detail: format!(
                    "{name} runs from t = {} s to t = {} s, outside 0 ≤ start ≤ end ≤ {end_of_robot} s (the end of its robot's trajectory)",
                    s.start, s.end
                ),
            });
        }
        if *count == 1 {
            spans[s.action.index()] = Some(*s);
        }
    }
    for a in p.plan.action_ids() {
        match seen[a.index()] {
            1 => {}
            0 => out.push(Violation::Schedule {
                detail: format!("{} has no span in the schedule", p.describe_action(a)),
            }),
            k => out.push(Violation::Schedule {
                detail: format!("{} has {k} spans in the schedule", p.describe_action(a)),
            }),
        }
    }
    for r in p.robot_ids() {
        for pair in p.plan.sequence(r).windows(2) {
            if let (Some(a), Some(b)) = (spans[pair[0].index()], spans[pair[1].index()])
                && b.start < a.end - TIME_TOLERANCE
            {
                out.push(Violation::Schedule {
                    detail: format!(
                        "{} starts at t = {} s, before {} (its predecessor) ends at t = {} s",
                        p.describe_action(pair[1]),
                        b.start,
                        p.describe_action(pair[0]),
                        a.end
                    ),
                });
            }
        }
    }
    spans
}

/// The opening of a robot's gripper when its problem file gives none: the bundled Panda
/// hand's (docs/problem-format.md, "Another arm, another gripper").
const DEFAULT_GRIPPER_OPENING: f64 = 0.08;

/// How much wider than the opening (m) a grasped object may be: rounding only.
const GRASP_WIDTH_TOLERANCE: f64 = 1e-6;

fn check_assignment(
    p: &Problem,
    plan: &Plan,
    motions: &Motions,
    spans: &[Option<ActionSpan>],
    out: &mut Vec<Violation>,
) {
    let n = p.plan.actions().len();
    let a = &plan.assignment;
    let unknown = a
        .placements
        .keys()
        .chain(a.grasps.keys())
        .chain(a.configs.keys())
        .filter(|id| id.index() >= n);
    for id in unknown {
        out.push(Violation::Assignment {
            detail: format!("a value is assigned to {id:?}, but the task plan has {n} actions"),
        });
    }
    for id in p.plan.action_ids() {
        let action = p.plan.action(id);
        let name = || p.describe_action(id);
        match action.kind {
            ActionKind::Transit => {
                match a.grasps.get(&id) {
                    None => out.push(Violation::Assignment {
                        detail: format!("{} has no grasp", name()),
                    }),
                    Some(g) if g.object != action.object => out.push(Violation::Assignment {
                        detail: format!(
                            "{}'s grasp is of {:?}, not of {:?}",
                            name(),
                            p.movable.get(g.object.index()).map_or("?", |m| &m.name),
                            p.object(action.object).name
                        ),
                    }),
                    Some(g) => {
                        // The fingers close along the tcp's y: the object must fit between
                        // them, as wide as the robot's gripper opens (its file's `gripper:`,
                        // else the Panda hand's).
                        let opening = p
                            .robot(action.robot)
                            .gripper
                            .map_or(DEFAULT_GRIPPER_OPENING, |g| g.max_opening);
                        let across = 2.0
                            * p.object(action.object)
                                .shape
                                .aabb_half_extents(&g.tcp_from_object)
                                .y;
                        if !at_most(across - opening, GRASP_WIDTH_TOLERANCE) {
                            out.push(Violation::Assignment {
                                detail: format!(
                                    "{}'s grasp holds {} {across:.4} m across the fingers, but {}'s gripper opens to {opening:.4} m",
                                    name(),
                                    p.object(action.object).name,
                                    p.robot(action.robot).name
                                ),
                            });
                        }
                    }
                }
                if a.placements.contains_key(&id) {
                    out.push(Violation::Assignment {
                        detail: format!("{} is a transit but has a placement", name()),
                    });
                }
            }
            ActionKind::Transfer => {
                if !a.placements.contains_key(&id) {
                    out.push(Violation::Assignment {
                        detail: format!("{} has no placement", name()),
                    });
                }
                if a.grasps.contains_key(&id) {
                    out.push(Violation::Assignment {
                        detail: format!(
                            "{} is a transfer but has a grasp (grasps belong to transits)",
                            name()
                        ),
                    });
                }
            }
        }
        let Some(config) = a.configs.get(&id) else {
            out.push(Violation::Assignment {
                detail: format!("{} has no transition configuration", name()),
            });
            continue;
        };
        if let Some(span) = spans[id.index()] {
            let q = motions.at(action.robot, span.end);
            let d = config_distance(&q, config);
            if !at_most(d, CONFIG_TOLERANCE) {
                out.push(Violation::Schedule {
                    detail: format!(
                        "at the end of {} (t = {} s) the robot is at {:?}, {d:.4} (m or rad) away from its transition configuration {:?}",
                        name(),
                        span.end,
                        q.to_array(),
                        config.to_array()
                    ),
                });
            }
        }
    }
}

fn check_orderings(
    p: &Problem,
    plan: &Plan,
    spans: &[Option<ActionSpan>],
    out: &mut Vec<Violation>,
) {
    let n = p.plan.actions().len();
    let given = p
        .plan
        .orderings()
        .iter()
        .map(|o| (o, OrderingSource::TaskPlan));
    let added = plan
        .added_orderings
        .iter()
        .map(|o| (o, OrderingSource::Added));
    for (&Ordering { before, after }, source) in given.chain(added) {
        if before.index() >= n || after.index() >= n {
            out.push(Violation::Schedule {
                detail: format!(
                    "an added ordering {before:?} ≺ {after:?} names an action beyond the task plan's {n}"
                ),
            });
            continue;
        }
        let (Some(b), Some(a)) = (spans[before.index()], spans[after.index()]) else {
            continue; // missing spans are reported by the schedule check
        };
        if a.end < b.end - TIME_TOLERANCE {
            out.push(Violation::Ordering {
                before,
                after,
                before_name: p.describe_action(before),
                after_name: p.describe_action(after),
                before_end: b.end,
                after_end: a.end,
                source,
            });
        }
    }
}
