//! Which robot can work at which region: computed once per problem, before any task plan.
//!
//! A robot *reaches* a region when some base pose inside its base limits, collision-free
//! against the fixed scene with the arm at home, lets IK put the hand on a grasp of an object
//! resting in the region, the arm collision-free against the fixed scene too. That is Step 2's
//! own test (kin's [`BaseSampler`] and [`IkSolver`], the grasps of [`grasp_candidates`](kin::grasp_candidates)) on a
//! few sample points of the region (its centre and four points halfway to its corners), each
//! object shape of the problem, two yaws, without the movable objects and the approach lines.
//! It answers "no" only when every sample fails, so it errs towards "yes": the refinement's
//! own failures correct it (the feedback loop bans a robot from a region it could not serve).
//!
//! Where it reaches, the test keeps a *stand* (base pose and arm configuration) for the task
//! planner's time estimates: of the first few it finds, the one nearest the robot's start.
//!
//! Before any sampling, a region whose points all lie farther than the sampler's `max_radius`
//! from the base limits is "no" at once, as `refine::reachability` does for a given plan.
//!
//! The samples are drawn from a stream per (robot, region) with a fixed seed: the table is a
//! function of the problem alone, the same for every run seed.

use geom::{Checker, ObjectFilter, RobotState};
use hcsp_core::{ArmConfig, BasePose, Pose, Problem, RegionId, RobotConfig, RobotId, Shape};
use kin::{BaseSampler, BaseSamplerOptions, GripperSpec, IkOptions, IkSolver, Scenario};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// How hard the reachability test tries before it says "no".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReachOptions {
    /// Where base poses are sampled around the target (Step 2's default).
    pub base: BaseSamplerOptions,
    /// Base poses tried per sample point, object shape and yaw.
    pub bases_per_point: usize,
    /// The gripper, for the grasps tried.
    pub gripper: GripperSpec,
    /// IK per grasp (few restarts: a reachable region has many solutions).
    pub ik: IkOptions,
    /// Stands collected before the one nearest the robot's start is kept (for the time
    /// estimates; one is enough to say "yes").
    pub stands: usize,
}

impl Default for ReachOptions {
    fn default() -> Self {
        Self {
            base: BaseSamplerOptions::default(),
            bases_per_point: 4,
            gripper: GripperSpec::default(),
            ik: IkOptions {
                max_restarts: 4,
                ..IkOptions::default()
            },
            stands: 4,
        }
    }
}

/// Where a robot works at a region it reaches: the first base pose and arm configuration the
/// test found, used for the task planner's time estimates.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stand {
    /// The base pose.
    pub base: BasePose,
    /// The arm configuration at the grasp.
    pub arm: ArmConfig,
}

/// The table: per robot and region, where the robot can stand to work there, if anywhere.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reachability {
    /// Indexed by robot, then region.
    stands: Vec<Vec<Option<Stand>>>,
    /// IK solves spent building the table.
    pub ik_solves: u64,
}

impl Reachability {
    /// Tests every robot against every region of the scenario's problem.
    pub fn compute(scenario: &Scenario, options: &ReachOptions) -> Self {
        let problem = scenario.problem();
        let shapes = distinct_shapes(problem);
        let mut ik = IkSolver::new();
        let mut checker = Checker::planning();
        let stands = problem
            .robot_ids()
            .map(|r| {
                problem
                    .region_ids()
                    .map(|w| {
                        let mut test = Test {
                            scenario,
                            options,
                            robot: r,
                            ik: &mut ik,
                            checker: &mut checker,
                            links: vec![Pose::identity(); scenario.model(r).link_count()],
                        };
                        test.region(w, &shapes)
                    })
                    .collect()
            })
            .collect();
        Self {
            stands,
            ik_solves: ik.counters().solves,
        }
    }

    /// Where `robot` can stand to work at `region`, if it reaches it.
    pub fn stand(&self, robot: RobotId, region: RegionId) -> Option<&Stand> {
        self.stands[robot.index()][region.index()].as_ref()
    }

    /// Whether `robot` reaches `region`.
    pub fn reaches(&self, robot: RobotId, region: RegionId) -> bool {
        self.stand(robot, region).is_some()
    }

    /// The robots that reach `region`, in order.
    pub fn robots_at(&self, region: RegionId) -> Vec<RobotId> {
        (0..self.stands.len())
            .map(RobotId::new)
            .filter(|&r| self.reaches(r, region))
            .collect()
    }

    /// The table in words, one line per robot: `r1 reaches w1, w2, w3`.
    pub fn describe(&self, problem: &Problem) -> String {
        problem
            .robot_ids()
            .map(|r| {
                let regions: Vec<&str> = problem
                    .region_ids()
                    .filter(|&w| self.reaches(r, w))
                    .map(|w| problem.region(w).name.as_str())
                    .collect();
                let what = if regions.is_empty() {
                    "no region".to_string()
                } else {
                    regions.join(", ")
                };
                format!("{} reaches {what}", problem.robot(r).name)
            })
            .collect::<Vec<_>>()
            .join("\n")
    }
}

/// The movable objects' shapes, each once, in the order of the objects.
fn distinct_shapes(problem: &Problem) -> Vec<Shape> {
    let mut shapes: Vec<Shape> = Vec::new();
    for m in &problem.movable {
        if !shapes.contains(&m.shape) {
            shapes.push(m.shape);
        }
    }
    shapes
}

/// Of the stands found, the one whose base is nearest `start` (first on ties): where the
/// robot would most likely work from, as Step 2 prefers short drives (`refine`'s
/// `transitions/cost.rs`).
fn nearest(found: Vec<Stand>, start: &BasePose) -> Option<Stand> {
    let d = |s: &Stand| (s.base.x - start.x).hypot(s.base.y - start.y);
    found
        .into_iter()
        .reduce(|a, b| if d(&b) < d(&a) { b } else { a })
}

/// One robot's test, with its buffers.
struct Test<'a> {
    scenario: &'a Scenario,
    options: &'a ReachOptions,
    robot: RobotId,
    ik: &'a mut IkSolver,
    checker: &'a mut Checker,
    links: Vec<Pose>,
}

impl Test<'_> {
    fn region(&mut self, w: RegionId, shapes: &[Shape]) -> Option<Stand> {
        let problem = self.scenario.problem();
        let region = problem.region(w);
        let spec = problem.robot(self.robot);
        let [hx, hy] = region.half_extents;
        let points = [
            (0.0, 0.0),
            (-hx / 2.0, -hy / 2.0),
            (hx / 2.0, -hy / 2.0),
            (hx / 2.0, hy / 2.0),
            (-hx / 2.0, hy / 2.0),
        ];
        // A fixed seed per (robot, region): the table depends on the problem alone.
        let mut rng = ChaCha8Rng::seed_from_u64(
            0x5245_4143_4800_0000 ^ ((self.robot.index() as u64) << 20) ^ w.index() as u64,
        );
        let sampler = BaseSampler::new(self.options.base);
        let home = spec.home;
        let model = self.scenario.model(self.robot);
        let mut found: Vec<Stand> = Vec::new();
        let gripper = self.options.gripper.for_robot(spec);
        for shape in shapes {
            let grasps = kin::grasp_candidates(shape, &gripper);
            for &(u, v) in &points {
                for yaw in [0.0, std::f64::consts::FRAC_PI_2] {
                    let object = region.resting_pose(shape, u, v, yaw);
                    let target = object.translation.vector.into();
                    for _ in 0..self.options.bases_per_point {
                        let Some(base) = sampler.sample_for(spec, &target, &mut rng, |b| {
                            self.free(&RobotConfig {
                                base: *b,
                                arm: home,
                            })
                        }) else {
                            break;
                        };
                        for gamma in &grasps {
                            let tcp = object * gamma.inverse();
                            let Ok(arm) = self.ik.solve(
                                model,
                                &base,
                                &tcp,
                                Some(&home),
                                &mut rng,
                                &self.options.ik,
                            ) else {
                                continue;
                            };
                            if self.free(&RobotConfig { base, arm }) {
                                found.push(Stand { base, arm });
                                if found.len() >= self.options.stands {
                                    return nearest(found, &spec.start.base);
                                }
                                break;
                            }
                        }
                        if spec.is_fixed() {
                            // A fixed base has one candidate: more draws give the same one.
                            break;
                        }
                    }
                }
            }
        }
        nearest(found, &spec.start.base)
    }

    /// Whether the robot at `q` is free of itself and the fixed scene.
    fn free(&mut self, q: &RobotConfig) -> bool {
        self.scenario.model(self.robot).fk(q, &mut self.links);
        let state = RobotState {
            geometry: self.scenario.geometry(self.robot),
            link_poses: &self.links,
            held: None,
        };
        self.checker.self_collision(&state).is_none()
            && self
                .checker
                .robot_vs_world(
                    &state,
                    self.scenario.scene(),
                    self.scenario.initial_layout(),
                    ObjectFilter::None,
                )
                .is_none()
    }
}
