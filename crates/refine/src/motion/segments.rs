//! Step 3's answer: per robot its segments in order, each a roadmap with what Step 4 needs
//! to know about it.

use geom::Attachment;
use hcsp_core::{ActionId, RobotConfig, RobotId, StepStats};
use kin::Scenario;
use prm::RobotRoadmap;
use std::sync::Arc;

/// Which of an action's motion problems a segment is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum SegmentKind {
    /// The base drives to the action's base pose, the arm at home.
    Base,
    /// The arm moves from home to the start of the straight approach.
    Approach,
    /// The straight approach into the transition configuration (completes the action).
    Enter,
    /// The straight retreat out of the transition configuration.
    Leave,
    /// The arm moves back home from the end of the straight retreat.
    Retract,
    /// The base drives back to the robot's start (after its last action).
    Return,
    /// The arm folds from its start configuration to home (before the first action).
    Stow,
    /// After its last action, the base drives out of the way: to a pose where
    /// it does not stand in the transition configuration of another robot's
    /// action that may still come (a finished robot stays where it stops).
    Park,
}

impl SegmentKind {
    /// The index naming the segment in the random streams.
    pub(super) fn stream_index(self) -> usize {
        match self {
            SegmentKind::Base => 0,
            SegmentKind::Approach => 1,
            SegmentKind::Retract => 2,
            SegmentKind::Return => 3,
            SegmentKind::Stow => 4,
            SegmentKind::Park => 5,
            SegmentKind::Enter => 6,
            SegmentKind::Leave => 7,
        }
    }
}

impl std::fmt::Display for SegmentKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SegmentKind::Base => "base motion",
            SegmentKind::Approach => "arm approach",
            SegmentKind::Enter => "straight approach",
            SegmentKind::Leave => "straight retreat",
            SegmentKind::Retract => "arm retract",
            SegmentKind::Return => "return to start",
            SegmentKind::Stow => "arm stow",
            SegmentKind::Park => "drive out of the way",
        })
    }
}

/// One solved motion problem of a robot: what drrt's [`drrt::Segment`] needs.
#[derive(Debug)]
pub struct MotionSegment {
    /// The action it belongs to.
    pub action: ActionId,
    /// Which of the action's motions it is.
    pub kind: SegmentKind,
    /// The roadmap, from its start vertex to its goal vertex (shared with the
    /// [`MotionCache`](super::MotionCache) that may hand it out again after a backtrack).
    pub roadmap: Arc<RobotRoadmap>,
    /// The fixed half of the configuration: the arm for a base motion, the
    /// base for an arm motion (the other half is the roadmap's start).
    pub rest: RobotConfig,
    /// The object held during the segment.
    pub hold: Option<Attachment>,
    /// Whether its goal completes the action (grasp or placement).
    pub completes: bool,
    /// Length of the shortest validated path, in the roadmap's metric.
    pub path_cost: f64,
}

impl MotionSegment {
    /// The segment as drrt's input.
    pub fn segment(&self) -> drrt::Segment<'_> {
        let seg = drrt::Segment::on(self.roadmap.view(), self.rest, self.action);
        let seg = match self.hold {
            Some(att) => seg.holding(att),
            None => seg,
        };
        let seg = if self.completes {
            seg.completing()
        } else {
            seg
        };
        // Parking only keeps the robot out of the way: Step 4 may leave it out where nobody
        // would pass the robot standing after its last action.
        match self.kind {
            SegmentKind::Park => seg.optional(),
            // A straight line solved by IK: a shortcut in joint space would bend it.
            SegmentKind::Enter | SegmentKind::Leave => seg.keeping_path(),
            _ => seg,
        }
    }
}

/// One robot's segments, in execution order.
#[derive(Debug)]
pub struct RobotMotions {
    /// The robot.
    pub robot: RobotId,
    /// Its segments (none for a robot without actions).
    pub segments: Vec<MotionSegment>,
}

/// Step 3's answer: every robot's roadmaps.
#[derive(Debug)]
pub struct Roadmaps {
    /// Per robot, in [`RobotId`] order.
    pub robots: Vec<RobotMotions>,
    /// Samples, configuration checks, roadmap sizes, time.
    pub stats: StepStats,
}

impl Roadmaps {
    /// The robots' tracks for drrt, in robot order.
    pub fn tracks<'a>(&'a self, scenario: &'a Scenario) -> Vec<drrt::RobotTrack<'a>> {
        self.robots
            .iter()
            .map(|r| {
                drrt::RobotTrack::of_scenario(
                    scenario,
                    r.robot,
                    r.segments.iter().map(MotionSegment::segment).collect(),
                )
            })
            .collect()
    }

    /// Segments over all robots.
    pub fn segment_count(&self) -> usize {
        self.robots.iter().map(|r| r.segments.len()).sum()
    }
}
