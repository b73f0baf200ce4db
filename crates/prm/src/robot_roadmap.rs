//! A mobile manipulator's roadmap for one motion, base or arm, owned
//! ([`RobotRoadmap`]) or borrowed ([`RoadmapRef`]): what Step 3 builds and
//! Step 4 walks, with the one `match` on the kind here instead of in every
//! caller.

use crate::graph::{EdgeData, EdgeId, VertexId};
use crate::roadmap::RoadmapCounters;
use crate::{ArmRoadmap, BaseRoadmap};
use hcsp_core::{ArmConfig, RobotConfig};

/// A roadmap of one of a robot's motions: its base (the arm held still) or
/// its arm (the base held still).
#[derive(Debug)]
pub enum RobotRoadmap {
    /// A base motion.
    Base(BaseRoadmap),
    /// An arm motion.
    Arm(ArmRoadmap),
}

impl RobotRoadmap {
    /// The roadmap, borrowed.
    pub fn view(&self) -> RoadmapRef<'_> {
        match self {
            RobotRoadmap::Base(m) => RoadmapRef::Base(m),
            RobotRoadmap::Arm(m) => RoadmapRef::Arm(m),
        }
    }
}

/// A borrowed base or arm roadmap.
#[derive(Clone, Copy, Debug)]
pub enum RoadmapRef<'a> {
    /// A base motion.
    Base(&'a BaseRoadmap),
    /// An arm motion.
    Arm(&'a ArmRoadmap),
}

impl RoadmapRef<'_> {
    /// Whether it moves the arm (the base held still).
    pub fn is_arm(&self) -> bool {
        matches!(self, RoadmapRef::Arm(_))
    }

    /// Vertices of the roadmap.
    pub fn vertex_count(&self) -> usize {
        match self {
            RoadmapRef::Base(m) => m.vertex_count(),
            RoadmapRef::Arm(m) => m.vertex_count(),
        }
    }

    /// Edges of the roadmap.
    pub fn edge_count(&self) -> usize {
        match self {
            RoadmapRef::Base(m) => m.edge_count(),
            RoadmapRef::Arm(m) => m.edge_count(),
        }
    }

    /// What the roadmap has done.
    pub fn counters(&self) -> RoadmapCounters {
        match self {
            RoadmapRef::Base(m) => m.counters(),
            RoadmapRef::Arm(m) => m.counters(),
        }
    }

    /// The robot configuration at vertex `v`: the vertex's base or arm, the
    /// other half from `rest`.
    pub fn config(&self, v: VertexId, rest: &RobotConfig) -> RobotConfig {
        match self {
            RoadmapRef::Base(m) => RobotConfig {
                base: *m.config(v),
                arm: rest.arm,
            },
            RoadmapRef::Arm(m) => RobotConfig {
                base: rest.base,
                arm: ArmConfig(*m.config(v)),
            },
        }
    }

    /// Calls `f` with every edge at `v`: (other end, edge, its weight), in
    /// [`Roadmap::edges_at`](crate::Roadmap::edges_at)'s order.
    pub fn for_each_edge(&self, v: VertexId, f: impl FnMut((VertexId, EdgeId, EdgeData))) {
        match self {
            RoadmapRef::Base(m) => m.edges_at(v).for_each(f),
            RoadmapRef::Arm(m) => m.edges_at(v).for_each(f),
        }
    }
}
