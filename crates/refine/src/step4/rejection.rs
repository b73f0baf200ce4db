//! What a plan the validator rejected says to the backtracking: the cause to
//! record, and whether it names an action (a robot against the world, which
//! Step 3 re-plans) or not (robots against each other, which another Step-4
//! search may avoid).

use crate::validate;
use hcsp_core::{ActionKind, Cause, ConstraintKind, Plan};
use kin::Scenario;

/// The cause of a plan the validator rejected, for the backtrack's record:
/// the first collision's bodies (what drrt's sparser checks missed), or the
/// first violation's constraint. A robot colliding with the world (not with
/// another robot) names the action it was carrying out then, so that Step 3
/// re-plans that action.
pub(super) fn cause(scenario: &Scenario, plan: &Plan, report: &validate::Report) -> Cause {
    use crate::transitions::subject;
    use geom::Body;
    let robot_of = |body: Body| match body {
        Body::Link { robot, .. } | Body::Held { robot, .. } => Some(robot),
        Body::Fixed(_) | Body::Movable(_) => None,
    };
    match report.violations.first() {
        Some(validate::Violation::Collision { a, b, first, .. }) => {
            let cause = Cause::new(ConstraintKind::CFree)
                .with(subject(*a))
                .with(subject(*b));
            let alone = match (robot_of(*a), robot_of(*b)) {
                (Some(r), None) | (None, Some(r)) => Some(r),
                (Some(r), Some(s)) if r == s => Some(r),
                _ => None,
            };
            // The robot's action under way at that time: the first whose span ends after it
            // — unless the robot touches the object its last transfer put down: then it is
            // that transfer's retreat (which follows the span's end, the release).
            let plan_of = &scenario.problem().plan;
            let object = [*a, *b].into_iter().find_map(|x| match x {
                Body::Movable(m) => Some(m),
                _ => None,
            });
            let retreat = alone.and_then(|r| {
                plan.schedule
                    .iter()
                    .filter(|s| plan_of.action(s.action).robot == r && s.end < *first)
                    .max_by(|x, y| x.end.total_cmp(&y.end))
                    .map(|s| s.action)
                    .filter(|&x| {
                        let x = plan_of.action(x);
                        x.kind == ActionKind::Transfer && Some(x.object) == object
                    })
            });
            let action = retreat.or_else(|| {
                alone.and_then(|r| {
                    plan.schedule
                        .iter()
                        .filter(|s| plan_of.action(s.action).robot == r && s.end >= *first)
                        .min_by(|x, y| x.end.total_cmp(&y.end))
                        .map(|s| s.action)
                })
            });
            match action {
                Some(a) => cause.at_action(a),
                None => cause,
            }
        }
        Some(validate::Violation::Hold { .. }) => Cause::new(ConstraintKind::Hold),
        Some(validate::Violation::Contain { .. }) => Cause::new(ConstraintKind::Contain),
        _ => Cause::new(ConstraintKind::Motion),
    }
}
