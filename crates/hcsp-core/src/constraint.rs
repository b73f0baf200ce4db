//! The six constraint kinds and the failure causes that name them.
//!
//! Backtracking carries a [`Cause`] from the step that failed back to the step
//! that can change what it names ("CFree: m2 vs m3 in w3, placement sample 5"),
//! so that only that part is re-sampled.

use crate::ids::{ActionId, FixedId, MovableId, RegionId, RobotId};
use crate::problem::Problem;
use serde::{Deserialize, Serialize};
use std::fmt;

/// The mode-specific constraints of the H-CSP (Section II-C).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ConstraintKind {
    /// A robot can move between two configurations (a roadmap path exists).
    Motion,
    /// No pairwise collision among robots, movable and fixed objects.
    CFree,
    /// A kinematic solution grasps the object at its pose with the grasp.
    Kin,
    /// The object at its pose can be grasped with the grasp.
    Grasp,
    /// The held object stays attached to the gripper.
    Hold,
    /// The object rests stably inside its region.
    Contain,
}

impl fmt::Display for ConstraintKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ConstraintKind::Motion => "Motion",
            ConstraintKind::CFree => "CFree",
            ConstraintKind::Kin => "Kin",
            ConstraintKind::Grasp => "Grasp",
            ConstraintKind::Hold => "Hold",
            ConstraintKind::Contain => "Contain",
        })
    }
}

/// Something a failure can be about.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Subject {
    /// A robot (as a whole).
    Robot(RobotId),
    /// A link of a robot, by its index in the robot model.
    RobotLink(RobotId, usize),
    /// A fixed object.
    Fixed(FixedId),
    /// A movable object.
    Movable(MovableId),
}

/// Why a step failed: the violated constraint and what it involved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cause {
    /// The constraint that could not be satisfied.
    pub constraint: ConstraintKind,
    /// The action whose variables were being assigned, if any.
    pub action: Option<ActionId>,
    /// The things in conflict (for CFree: the colliding pair).
    pub subjects: Vec<Subject>,
    /// The region concerned, if any.
    pub region: Option<RegionId>,
    /// The index of the sample that failed, if the step draws samples.
    pub sample: Option<usize>,
}

impl Cause {
    /// A cause naming only the constraint.
    pub fn new(constraint: ConstraintKind) -> Self {
        Self {
            constraint,
            action: None,
            subjects: Vec::new(),
            region: None,
            sample: None,
        }
    }
    /// This cause, about an action.
    pub fn at_action(mut self, action: ActionId) -> Self {
        self.action = Some(action);
        self
    }
    /// This cause, with one more subject.
    pub fn with(mut self, subject: Subject) -> Self {
        self.subjects.push(subject);
        self
    }
    /// This cause, in a region.
    pub fn in_region(mut self, region: RegionId) -> Self {
        self.region = Some(region);
        self
    }
    /// This cause, for a sample.
    pub fn sample(mut self, index: usize) -> Self {
        self.sample = Some(index);
        self
    }

    /// The cause in words, with the problem's names:
    /// "CFree: m2 vs m3 in w3, placement sample 5".
    pub fn describe<'a>(&'a self, problem: &'a Problem) -> impl fmt::Display + 'a {
        Described {
            cause: self,
            problem,
        }
    }
}

struct Described<'a> {
    cause: &'a Cause,
    problem: &'a Problem,
}

impl fmt::Display for Described<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (c, p) = (self.cause, self.problem);
        write!(f, "{}:", c.constraint)?;
        for (i, s) in c.subjects.iter().enumerate() {
            f.write_str(if i == 0 { " " } else { " vs " })?;
            match *s {
                Subject::Robot(r) => write!(f, "{}", p.robot(r).name)?,
                Subject::RobotLink(r, link) => write!(f, "{} link {link}", p.robot(r).name)?,
                Subject::Fixed(x) => write!(f, "{}", p.fixed_object(x).name)?,
                Subject::Movable(m) => write!(f, "{}", p.object(m).name)?,
            }
        }
        if let Some(w) = c.region {
            write!(f, " in {}", p.region(w).name)?;
        }
        let mut sep = ",";
        if let Some(a) = c.action {
            write!(f, "{sep} {}", p.describe_action(a))?;
            sep = ";";
        }
        if let Some(s) = c.sample {
            let what = match c.constraint {
                ConstraintKind::CFree | ConstraintKind::Contain => "placement sample",
                ConstraintKind::Kin | ConstraintKind::Grasp => "grasp sample",
                _ => "sample",
            };
            write!(f, "{sep} {what} {s}")?;
        }
        Ok(())
    }
}
