//! The conflict no schedule can solve: a robot that has finished stands, for good, where
//! another robot must later be.

use super::error::CompositeError;
use crate::motion::Roadmaps;
use crate::standing::Standing;
use geom::{Checker, GeomError};
use hcsp_core::Ordering;
use kin::Scenario;

/// The first robot that, parked where its last segment ends (it stays there),
/// collides with another robot at the end of an action that must come after
/// that robot's last action; an error if geom refuses a robot's state.
pub(super) fn parking_conflict(
    scenario: &Scenario,
    roadmaps: &Roadmaps,
    orderings: &[Ordering],
) -> Result<Option<CompositeError>, GeomError> {
    let plan = &scenario.problem().plan;
    // Orderings with a cycle order nothing here: the composite problem built
    // next refuses them with their own error.
    let Ok(precedence) = plan.precedence_with(orderings) else {
        return Ok(None);
    };
    let mut checker = Checker::new();
    for a in &roadmaps.robots {
        let Some(end) = a.segments.last() else {
            continue;
        };
        let parked = Standing::at(
            scenario,
            a.robot,
            &end.segment().config(end.segment().goal),
            None,
        );
        for b in roadmaps.robots.iter().filter(|b| b.robot != a.robot) {
            for s in b.segments.iter().filter(|s| s.completes) {
                if !precedence.precedes(end.action, s.action) {
                    continue;
                }
                let seg = s.segment();
                let there = Standing::at(scenario, b.robot, &seg.config(seg.goal), s.hold);
                if let Some(contact) = parked.touches(&there, scenario, &mut checker)? {
                    return Ok(Some(CompositeError::Parking {
                        parked: a.robot,
                        last: end.action,
                        other: b.robot,
                        blocked: s.action,
                        contact,
                    }));
                }
            }
        }
    }
    Ok(None)
}
