//! Where a robot goes after its last action when it would stand in another robot's way: a
//! *park* segment's goal.

use super::error::MotionError;
use super::planner::Planner;
use super::segments::SegmentKind;
use crate::standing::Standing;
use hcsp_core::{ActionId, ActionKind, BasePose, RobotConfig, RobotId};
use prm::Validity;
use rand::RngExt;

/// Smallest distance (m) from a parking spot's base centre — and from where a robot ends
/// without parking — to the base of another robot's start or of its transition
/// configurations that may still come: two base widths (0.6 m each) and an arm's reach in
/// between.
const PARK_CLEARANCE: f64 = 1.5;

impl Planner<'_, '_> {
    /// Where the robot should drive after its last action `last`, if where it
    /// stands (arm at home) collides with another robot at the transition
    /// configuration of an action not known to come before `last`, or lies within
    /// [`PARK_CLEARANCE`] of one or of another robot's start: the nearest
    /// (straight-line base time) free one of its start and
    /// [`MotionOptions::park_candidates`] poses drawn within its base limits.
    /// `None` if it is not in the way (or no spot was found: Step 4 then
    /// reports the conflict), and always for a fixed base.
    pub(super) fn parking(&mut self, last: ActionId) -> Result<Option<BasePose>, MotionError> {
        let scenario = self.scenario;
        let problem = scenario.problem();
        if problem.robot(self.robot).is_fixed() {
            return Ok(None); // a fixed base stays where it is; Step 4 plans around it
        }
        let Ok(precedence) = problem
            .plan
            .precedence_with(&self.request.placements.added_orderings)
        else {
            return Ok(None);
        };
        let mut others: Vec<(RobotId, RobotConfig)> = Vec::new();
        for (&b, q) in &self.request.transitions.configs {
            let robot = problem.plan.action(b).robot;
            if robot != self.robot && !precedence.precedes(b, last) {
                others.push((robot, *q));
            }
        }
        let mut checker = geom::Checker::new();
        let home = self.home();
        let in_their_way: Vec<Standing> = others
            .iter()
            .map(|(robot, q)| Standing::at(scenario, *robot, q, None))
            .collect();
        let here = RobotConfig {
            base: self.at,
            arm: home,
        };
        let mut me = Standing::at(scenario, self.robot, &here, None);
        let mut in_way = |base: BasePose| -> Result<bool, MotionError> {
            me.move_to(scenario, &RobotConfig { base, arm: home });
            for them in &in_their_way {
                if me.touches(them, scenario, &mut checker)?.is_some() {
                    return Ok(true);
                }
            }
            Ok(false)
        };
        // Clear of the others' transition configurations by more than not touching them: a
        // robot standing beside one is in the way of the arm and base motions there (of the
        // arm reaching into a shelf beside it, of the base driving up to the shelf).
        // The other robots' starts count too: a robot that has not set off yet stands there
        // (and prioritized planning has the robots it has not planned yet stand there).
        let starts: Vec<BasePose> = problem
            .robots
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != self.robot.index())
            .map(|(_, spec)| spec.start.base)
            .collect();
        let clear = |c: &BasePose| {
            others
                .iter()
                .map(|(_, q)| q.base)
                .chain(starts.iter().copied())
                .all(|b| (b.x - c.x).hypot(b.y - c.y) >= PARK_CLEARANCE)
        };
        if clear(&self.at) && !in_way(self.at)? {
            return Ok(None);
        }
        let action = problem.plan.action(last);
        let placed = self
            .request
            .placements
            .pose(last)
            .filter(|_| action.kind == ActionKind::Transfer)
            .map(|p| (action.object, p));
        let layers = self.layers(last, placed);
        let rest = RobotConfig {
            base: self.at,
            arm: home,
        };
        let mut validity = self.validity(&layers, None, rest)?;
        let spec = problem.robot(self.robot);
        let limits = spec.base_limits;
        let mut rng = self.rng(last, SegmentKind::Park);
        let candidates = std::iter::once(spec.start.base).chain(
            std::iter::repeat_with(|| BasePose {
                x: rng.random_range(limits.x[0]..=limits.x[1]),
                y: rng.random_range(limits.y[0]..=limits.y[1]),
                yaw: rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            })
            .take(self.request.options.park_candidates),
        );
        // The nearest free spot (by the base's straight-line time; the first of equals): the
        // drive out of the way is on the makespan whenever this robot finishes last.
        let velocity = scenario.model(self.robot).velocity_limits();
        let mut best: Option<(f64, BasePose)> = None;
        for c in candidates {
            if clear(&c) && !in_way(c)? && validity.is_free(&c) {
                let t = crate::transitions::cost::base_time(velocity, &self.at, &c);
                if best.is_none_or(|(b, _)| t < b) {
                    best = Some((t, c));
                }
            }
        }
        self.stats.collision_checks += validity.checks();
        Ok(best.map(|(_, c)| c))
    }
}
