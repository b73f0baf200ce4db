//! What Step 3 is asked: its roadmap options and the request (Steps 1 and 2's answers,
//! the attempt per action).

use crate::placements::Placements;
use crate::transitions::Transitions;
use hcsp_core::ActionId;
use hcsp_core::Deadline;
use prm::Params;
use std::collections::BTreeMap;

/// How Step 3 builds its roadmaps.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionOptions {
    /// Roadmap construction (degree, batch sizes).
    pub params: Params,
    /// Samples a base roadmap may draw before it gives up.
    pub base_samples: usize,
    /// Samples an arm roadmap may draw before it gives up.
    pub arm_samples: usize,
    /// Samples added to a base roadmap after its first solution, so that Step 4
    /// has detours to choose from.
    pub base_growth: usize,
    /// The same for arm roadmaps.
    pub arm_growth: usize,
    /// Fraction of an arm roadmap's samples drawn near its start or goal
    /// ([`Params::near_ends`]): transition configurations sit in pockets (a
    /// hand inside a shelf or a cabinet) that uniform samples rarely reach.
    pub arm_near_ends: f64,
    /// Half-width (rad per joint) of the box those samples are drawn in.
    pub arm_near_radius: f64,
    /// Edge resolution of arm roadmaps (rad per joint). Finer than prm's
    /// [`ARM_RESOLUTION`](prm::ARM_RESOLUTION): near a grasp the fingers pass
    /// the object with millimetres to spare, and the validator looks every
    /// 1/240 s (about 0.01 rad at the arm's joint speeds).
    pub arm_resolution: f64,
    /// Whether every edge of an arm roadmap is validated (not only those of the
    /// shortest path and those at its start and goal): drrt checks the edges
    /// it uses at prm's coarser resolution, so ideally it only finds edges
    /// already known free here. Costly (seconds per problem), so off by default.
    pub validate_arm_edges: bool,
    /// How much (m) the object a hand grasps or leaves is inflated for the arm
    /// segments next to it: the hand passes it with millimetres to spare,
    /// and checks at discrete points (here, in drrt, in the validator) only
    /// agree with some clearance. Dropped for a segment whose end would collide.
    pub grasp_margin: f64,
    /// Whether a robot that does not return to its start drives out of the
    /// way after its last action when it would stand in another robot's
    /// transition configuration ([`SegmentKind::Park`](super::SegmentKind::Park)).
    pub park: bool,
    /// Base poses drawn when looking for a parking spot (after the start).
    pub park_candidates: usize,
    /// Deadline for the whole step (wall clock or stop flag).
    pub deadline: Deadline,
}

impl Default for MotionOptions {
    /// prm's default parameters, 20 000 samples per base roadmap and 4 000 per
    /// arm roadmap (an arm goal that needs more sits in a narrow pocket: a cheap
    /// failure lets Step 2 pick another transition configuration), 300 extra
    /// base samples (what drrt's tests use), no extra arm samples, 30 % of arm
    /// samples within 0.3 rad of the roadmap's ends (a hand deep in a shelf finds
    /// its way out from samples there; docs/PERFORMANCE.md), arm edges at
    /// 0.01 rad validated lazily, parking on (200 candidate poses), no deadline.
    fn default() -> Self {
        Self {
            params: Params::default(),
            base_samples: 20_000,
            arm_samples: 4_000,
            base_growth: 300,
            arm_growth: 0,
            arm_near_ends: 0.3,
            arm_near_radius: 0.3,
            arm_resolution: 0.01,
            validate_arm_edges: false,
            grasp_margin: 0.002,
            park: true,
            park_candidates: 200,
            deadline: Deadline::none(),
        }
    }
}

/// What Step 3 is asked to solve.
#[derive(Clone, Debug)]
pub struct MotionRequest<'a> {
    /// The run's seed.
    pub seed: u64,
    /// Roadmap options.
    pub options: MotionOptions,
    /// Step 1's answer: placements and the per-action obstacle cache.
    pub placements: &'a Placements,
    /// Step 2's answer: transition configurations and grasps.
    pub transitions: &'a Transitions,
    /// Per action, which attempt this is (0 first); a different attempt draws
    /// different roadmaps for that action's segments only.
    pub attempts: &'a BTreeMap<ActionId, u64>,
}
