//! # drrt — composite search over the robots' roadmaps
//!
//! Step 4 of the refinement (Section III-E of the paper): the robots' individual prm roadmaps
//! are merged into paths for all robots at once, with every constraint intact — robots against
//! each other, against the objects other robots hold, held objects against held objects, and
//! against the movable objects where they are *at that moment* (an object is where its last
//! completed transfer put it, or moves with its holder) — and the ordering constraints ≺.
//!
//! - Input, [`CompositeProblem`]: per robot a [`RobotTrack`], an ordered list of [`Segment`]s
//!   ("modes"; three per abstract action: base motion with the arm at home, arm to the transition
//!   configuration, arm back home). A segment is a prm roadmap ([`prm::RoadmapRef`]: base or arm
//!   space) with start and goal vertices, the fixed part of the configuration, what is held, the
//!   action it belongs to and whether reaching its goal completes it (the grasp or placement
//!   happens there; a holding segment that completes releases its object at the goal).
//! - Search, [`plan`]: a multi-modal dRRT over the implicit tensor-product roadmap (never built).
//!   A composite vertex is, per robot, (segment, roadmap vertex); a robot at its segment goal
//!   moves on to the next segment, which switches what it holds and where objects are. The tree
//!   grows by dRRT*'s greedy expansion (each robot one step down its cost-to-go on its roadmap;
//!   if that collides, each robot alone while the others stay; from the newest vertex, else from
//!   its ancestors) and by the dRRT oracle (a random composite sample in the modes of a random
//!   tree vertex, the nearest tree vertex in those modes, per robot the neighbour best aligned
//!   with the sample, or stay). Robots that do not interfere are solved without random search.
//!   Moves into the goal of a completing segment wait for the `before` side of its orderings,
//!   and so do moves into the goal of a gate ([`Segment::gating`]): a zero-length segment at
//!   the start of an action that holds the robot where it stands until then.
//! - Time is derived: a robot's motion on an edge lasts `max_j |Δq_j| / vmax_j` (URDF velocity
//!   limits, base x, y, yaw included). A composite edge lasts as long as its slowest robot;
//!   **the others move at their own full speed and wait at the edge's end** (waiting is explicit
//!   in the trajectories), and the collision check follows exactly that timing: against the
//!   scene at prm's edge resolutions, robot against robot with a clearance of 5 mm and so
//!   densely that no contact can hide between the checked instants (the sample count follows
//!   from a bound on how far any point of a robot moves, see `clearance.rs`). The found path is then re-timed ([`Options::retime`]): each wait is shortened
//!   as far as a full re-check (collisions, orderings) allows.
//! - Output, [`CompositePlan`]: a timed [`Trajectory`](hcsp_core::Trajectory) per robot, the
//!   [`ActionSpan`](hcsp_core::ActionSpan) of every action, the makespan in seconds and in
//!   240 Hz steps.
//! - [`prioritized`]: the asynchronous plan robot by robot, which refine tries first. Each
//!   robot takes its fastest path through space and time (safe-interval path planning over its
//!   own roadmaps) around the timed paths of the robots ranked above it; who is ranked above
//!   whom is found from conflicts by a priority tree (after Priority-Based Search: robots start
//!   unranked but for ≺, and the earliest contact between two unranked robots branches on which
//!   of them gives way), bounded by work ([`PriorityOptions::max_nodes`]). The shortest plan
//!   found is shortcut like the search's. Robot–robot clearance in the robot searches is a
//!   wider 5 cm, so that their many checks stay cheap. It fails (typed) when no branch works,
//!   e.g. when a robot would have to get out of the way of one ranked above it; then [`plan`]
//!   searches.
//! - [`CompositeProblem::makespan_lower_bound`]: no plan of the problem is shorter (straight-line
//!   solo durations through the robots' sequences and ≺).
//! - [`synchronous`]: the baseline in which all robots start and end each phase together; an
//!   action's phase is the longest path to it over the robots' sequences and ≺ (idle robots
//!   hold still, a phase lasts as long as its slowest robot), from any task plan; collisions
//!   are detected (typed error), not planned around — a colliding phase is retried with its
//!   robots setting off one after another.
//!
//! Deterministic for a given RNG state; [`Options`] bounds iterations and wall time, ending with
//! [`DrrtError::IterationLimit`] or [`DrrtError::TimeLimit`].
//!
//! # For callers
//! - Roadmaps need alternatives: prm stops at two vertices when the straight motion is free, and
//!   then the composite search can only wait, never detour. Grow them past the first solution
//!   (`Roadmap::grow`); the tests use 300 extra samples per base roadmap.
//! - A segment whose robot may touch an object it does not hold can say so
//!   ([`Segment::exempting`]): the robot then keeps to its shortest path there and does not
//!   wait. refine does not use it: its straight approach and retreat lines (`keep_path`) bring
//!   the hand to the object only at the grasp and release instants.
//! - An ordering names actions; each side must be completed by exactly one segment.
//!
//! # Example
//! Two robots of the crossing scene, each driving a straight 2 m line in its own room: nothing
//! interferes, so the greedy expansion alone solves it and nobody waits.
//! ```
//! use drrt::{CompositeProblem, Options, RobotTrack, Segment};
//! use hcsp_core::{BasePose, RobotId};
//! use prm::{BaseRoadmap, BaseSpace, Params};
//! use rand::SeedableRng;
//!
//! let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fixtures/crossing.ron");
//! let sc = kin::Scenario::load(file)?;
//! let lines = [
//!     (BasePose::new(-5.5, -2.5, 0.0), BasePose::new(-3.5, -2.5, 0.0)), // left room
//!     (BasePose::new(-1.0, 1.5, 0.0), BasePose::new(1.0, 1.5, 0.0)),    // right room
//! ];
//! // Hand-built roadmaps: start, goal and the edge between them.
//! let maps: Vec<BaseRoadmap> = lines
//!     .iter()
//!     .enumerate()
//!     .map(|(r, &(s, g))| {
//!         let space = BaseSpace::new(sc.problem().robots[r].base_limits);
//!         BaseRoadmap::new(space, s, g, Params::default(), &mut |_: &BasePose| true)
//!     })
//!     .collect::<Result<_, _>>()?;
//! let tracks = maps
//!     .iter()
//!     .enumerate()
//!     .map(|(r, map)| {
//!         let robot = RobotId::new(r);
//!         let action = sc.problem().plan.sequence(robot)[0];
//!         let seg = Segment::base(map, sc.problem().robot(robot).home, action).completing();
//!         RobotTrack {
//!             robot,
//!             model: sc.model(robot),
//!             geometry: sc.geometry(robot),
//!             start: seg.config(seg.start),
//!             segments: vec![seg],
//!         }
//!     })
//!     .collect();
//! let problem = CompositeProblem::new(tracks, sc.scene(), sc.initial_layout(), &[])?;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let plan = drrt::plan(&problem, &Options::default(), &mut rng)?;
//!
//! // 2 m at the base's 0.5 m/s: 4 s, i.e. 960 steps at 240 Hz; one greedy step, no search.
//! assert!((plan.makespan - 4.0).abs() < 1e-9);
//! assert_eq!(plan.makespan_steps, 960);
//! assert_eq!(plan.stats.counters.random_vertices, 0);
//! assert_eq!(plan.schedule.len(), 2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod bound;
mod check;
mod clearance;
mod error;
mod leg;
mod plan;
mod priority;
mod problem;
mod search;
mod shortcut;
mod sync;
mod timeline;

pub use error::DrrtError;
pub use plan::{CompositePlan, PlanSource, SearchCounters, SearchStats};
pub use priority::{PriorityOptions, prioritized};
pub use problem::{CompositeProblem, RobotTrack, Segment, duration};
pub use search::{Options, plan};
pub use sync::{synchronous, synchronous_lower_bound, synchronous_until};
