//! A robot standing still somewhere, placed once (forward kinematics into its
//! own buffer), and whether two standing robots touch: the question Step 3's
//! parking (is this spot in another robot's way?) and Step 4's parking check
//! (does a robot that has finished block a later action?) both ask.

use geom::{Attachment, Checker, Contact, GeomError, RobotState};
use hcsp_core::{Pose, RobotConfig, RobotId};
use kin::Scenario;

/// A robot at one configuration, holding an object or not.
#[derive(Debug)]
pub(crate) struct Standing {
    robot: RobotId,
    links: Vec<Pose>,
    held: Option<Attachment>,
}

impl Standing {
    /// `robot` at `q`, holding `held`.
    pub(crate) fn at(
        scenario: &Scenario,
        robot: RobotId,
        q: &RobotConfig,
        held: Option<Attachment>,
    ) -> Self {
        let mut s = Standing {
            robot,
            links: vec![Pose::identity(); scenario.model(robot).link_count()],
            held,
        };
        s.move_to(scenario, q);
        s
    }

    /// The same robot at `q` instead (the buffer reused).
    pub(crate) fn move_to(&mut self, scenario: &Scenario, q: &RobotConfig) {
        scenario.model(self.robot).fk(q, &mut self.links);
    }

    /// The first contact between this robot and `other` (links and held objects,
    /// geom's exact robot–robot rule), if they touch; an error if geom refuses
    /// either robot's state (a held object that does not fit its robot).
    pub(crate) fn touches(
        &self,
        other: &Standing,
        scenario: &Scenario,
        checker: &mut Checker,
    ) -> Result<Option<Contact>, GeomError> {
        let a = RobotState::new(
            scenario.geometry(self.robot),
            &self.links,
            self.held.as_ref(),
        )?;
        let b = RobotState::new(
            scenario.geometry(other.robot),
            &other.links,
            other.held.as_ref(),
        )?;
        Ok(checker.robot_vs_robot(&a, &b))
    }
}
