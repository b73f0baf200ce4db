//! Why no task plan exists.

use hcsp_core::{MovableId, Problem, RegionId, RobotId};

/// Why the task planner has no (further) task plan.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TaskError {
    /// No chain of robots carries `object` from where it is to a goal region.
    #[error("{detail}")]
    Unreachable {
        /// The object.
        object: MovableId,
        /// The region no robot can serve (the object's region or a goal region), if one is
        /// to blame; `None` when each end is reachable but no chain of robots joins them.
        region: Option<RegionId>,
        /// The robots that cannot reach `region` (every robot, when it is named).
        robots: Vec<RobotId>,
        /// The finding in words, with the problem's names.
        detail: String,
    },
    /// Every task plan was tried already (or none is left).
    #[error("{detail}")]
    Exhausted {
        /// The finding in words.
        detail: String,
    },
    /// A robot has an end pose in the goal but no action to end with: the refinement moves a
    /// robot only within its actions.
    #[error("{detail}")]
    IdleEndPose {
        /// The robot.
        robot: RobotId,
        /// The finding in words.
        detail: String,
    },
}

impl TaskError {
    /// The object with no route, in words: which end no robot reaches, or that none joins
    /// them.
    pub(crate) fn unreachable(
        problem: &Problem,
        object: MovableId,
        goal: &[RegionId],
        reaches: impl Fn(RobotId, RegionId) -> bool,
    ) -> Self {
        let names = |ws: &[RegionId]| {
            ws.iter()
                .map(|&w| format!("{:?}", problem.region(w).name))
                .collect::<Vec<_>>()
                .join(" or ")
        };
        let robot_names = |rs: &[RobotId]| {
            rs.iter()
                .map(|&r| problem.robot(r).name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let all: Vec<RobotId> = problem.robot_ids().collect();
        let oname = &problem.object(object).name;
        let start = problem.object(object).initial_region;
        let nobody = |w: RegionId| all.iter().all(|&r| !reaches(r, w));
        if nobody(start) {
            return Self::Unreachable {
                object,
                region: Some(start),
                robots: all.clone(),
                detail: format!(
                    "no robot can reach {oname:?} where it starts, in region {:?}: {} cannot reach it",
                    problem.region(start).name,
                    robot_names(&all)
                ),
            };
        }
        // The loader refuses a goal without regions, so `goal[0]` exists.
        if goal.iter().all(|&g| nobody(g))
            && let Some(&w) = goal.first()
        {
            return Self::Unreachable {
                object,
                region: Some(w),
                robots: all.clone(),
                detail: format!(
                    "no robot can put {oname:?} in its goal region {}: {} cannot reach {}",
                    names(goal),
                    robot_names(&all),
                    if goal.len() == 1 { "it" } else { "any of them" }
                ),
            };
        }
        let at = |w: RegionId| {
            let rs: Vec<RobotId> = all.iter().copied().filter(|&r| reaches(r, w)).collect();
            format!(
                "{:?} is reached by {}",
                problem.region(w).name,
                robot_names(&rs)
            )
        };
        let ends: Vec<String> = std::iter::once(start)
            .chain(goal.iter().copied().filter(|&g| !nobody(g)))
            .map(at)
            .collect();
        Self::Unreachable {
            object,
            region: None,
            robots: Vec::new(),
            detail: format!(
                "no chain of robots carries {oname:?} from {:?} to {}: {}, and no region that robots reach in common joins them",
                problem.region(start).name,
                names(goal),
                ends.join("; ")
            ),
        }
    }
}
