//! One robot's Step 3, action by action: the base, arm and straight-line segments of each
//! action, their roadmaps drawn from per-purpose streams and remembered across backtracks.

use super::cache::{CachedSegment, MotionCache};
use super::error::{MotionError, SegmentError};
use super::options::{MotionOptions, MotionRequest};
use super::segments::{MotionSegment, SegmentKind};
use crate::placements::{ActionObstacles, obstacle_layers};
use crate::streams::{Purpose, stream};
use crate::transitions::ApproachRetreat;
use geom::{Attachment, ObjectFilter, ObjectLayout};
use hcsp_core::{
    ActionId, ActionKind, ArmConfig, BasePose, MovableId, Pose, RobotConfig, RobotId, StepStats,
};
use kin::Scenario;
use prm::{
    ArmRoadmap, ArmSpace, BaseRoadmap, BaseSpace, Limits, Params, PrmError, Roadmap, RobotRoadmap,
    RobotValidity, RobotWorld, Space, Validity,
};
use std::sync::Arc;

/// Plans one robot's segments in order, tracking where its base stands.
pub(super) struct Planner<'a, 's> {
    pub(super) scenario: &'a Scenario,
    pub(super) request: &'a MotionRequest<'a>,
    pub(super) robot: RobotId,
    pub(super) segments: Vec<MotionSegment>,
    /// Where the base stands after the segments so far (the arm is at home between actions).
    pub(super) at: BasePose,
    pub(super) stats: &'s mut StepStats,
    pub(super) cache: &'s mut MotionCache,
}

impl<'a> Planner<'a, '_> {
    pub(super) fn home(&self) -> ArmConfig {
        self.scenario.problem().robot(self.robot).home
    }

    /// The three segments of action `a`.
    pub(super) fn action(&mut self, a: ActionId) -> Result<(), SegmentError> {
        let problem = self.scenario.problem();
        let action = problem.plan.action(a);
        let missing = |what| (a, SegmentKind::Base, MotionError::Missing(what));
        let q = *self
            .request
            .transitions
            .configs
            .get(&a)
            .ok_or(missing("no transition configuration (Step 2)"))?;
        let transit = match action.kind {
            ActionKind::Transit => a,
            ActionKind::Transfer => problem
                .plan
                .partner(a)
                .ok_or(missing("a transfer without its transit"))?,
        };
        let grasp = self
            .request
            .transitions
            .grasps
            .get(&transit)
            .ok_or(missing("no grasp (Step 2)"))?;
        let attachment = Attachment {
            object: action.object,
            shape: problem.object(action.object).shape,
            link: self.scenario.model(self.robot).tcp_link(),
            link_from_object: grasp.tcp_from_object,
        };
        let home = self.home();
        let lines = self
            .request
            .transitions
            .lines
            .get(&a)
            .ok_or(missing("no approach and retreat (Step 2)"))?;
        let ends = |l: &[ArmConfig]| l.first().copied().zip(l.last().copied());
        let (Some((pre, into)), Some((out, post))) = (ends(&lines.approach), ends(&lines.retreat))
        else {
            return Err(missing("an empty approach or retreat (Step 2)"));
        };
        if into != q.arm || out != q.arm {
            return Err(missing(
                "an approach or retreat not through the transition configuration (Step 2)",
            ));
        }
        match action.kind {
            ActionKind::Transit => {
                // The object to grasp stands where its stay ends: an obstacle to the base.
                let stay = self
                    .request
                    .placements
                    .occupancies
                    .iter()
                    .find(|o| o.removed_by == Some(a))
                    .map(|o| (o.object, o.pose));
                self.base(a, SegmentKind::Base, q.base, stay)?;
                self.arm(a, SegmentKind::Approach, home, pre, None, stay)?;
                self.line(a, SegmentKind::Enter, lines, None, stay)?;
                self.line(a, SegmentKind::Leave, lines, Some(attachment), None)?;
                self.arm(a, SegmentKind::Retract, post, home, Some(attachment), None)?;
            }
            ActionKind::Transfer => {
                let placed = self.request.placements.pose(a).map(|p| (action.object, p));
                self.base_holding(a, q.base, attachment)?;
                self.arm(a, SegmentKind::Approach, home, pre, Some(attachment), None)?;
                self.line(a, SegmentKind::Enter, lines, Some(attachment), None)?;
                self.line(a, SegmentKind::Leave, lines, None, placed)?;
                self.arm(a, SegmentKind::Retract, post, home, None, placed)?;
            }
        }
        Ok(())
    }

    fn obstacles(&self, a: ActionId) -> Option<&ActionObstacles> {
        self.request.placements.obstacles.get(&a)
    }

    /// The cached objects of action `a` (plus `extra`), one layer per alternative pose.
    pub(super) fn layers(
        &self,
        a: ActionId,
        extra: Option<(MovableId, Pose)>,
    ) -> Vec<ObjectLayout> {
        let cached = self.obstacles(a).map_or(&[][..], |o| o.movable.as_slice());
        obstacle_layers(self.scenario, cached.iter().copied().chain(extra))
    }

    /// The stream of one segment's roadmap.
    pub(super) fn rng(&self, a: ActionId, kind: SegmentKind) -> rand_chacha::ChaCha8Rng {
        let attempt = self.request.attempts.get(&a).copied().unwrap_or(0);
        stream(
            self.request.seed,
            Purpose::Motion {
                action: a.index(),
                segment: kind.stream_index(),
            },
            attempt,
        )
    }

    fn base_holding(
        &mut self,
        a: ActionId,
        goal: BasePose,
        held: Attachment,
    ) -> Result<(), SegmentError> {
        self.base_with(a, SegmentKind::Base, goal, None, Some(held))
    }

    pub(super) fn base(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        goal: BasePose,
        extra: Option<(MovableId, Pose)>,
    ) -> Result<(), SegmentError> {
        // After its last transfer the robot returns without the object, which then rests at
        // its placement (not in that transfer's cache, which leaves out what it carries).
        let extra = match (kind, extra) {
            (SegmentKind::Return | SegmentKind::Park, None) => {
                let action = self.scenario.problem().plan.action(a);
                self.request
                    .placements
                    .pose(a)
                    .filter(|_| action.kind == ActionKind::Transfer)
                    .map(|p| (action.object, p))
            }
            (_, e) => e,
        };
        self.base_with(a, kind, goal, extra, None)
    }

    fn base_with(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        goal: BasePose,
        extra: Option<(MovableId, Pose)>,
        held: Option<Attachment>,
    ) -> Result<(), SegmentError> {
        let layers = self.layers(a, extra);
        let rest = RobotConfig {
            base: self.at,
            arm: self.home(),
        };
        let key = self.key(
            a,
            kind,
            (&base_q(self.at), &base_q(goal)),
            rest,
            extra,
            held,
            0.0,
        );
        if self.push_cached((a, kind), &key, rest, held)? {
            self.at = goal;
            return Ok(());
        }
        let spec = self.scenario.problem().robot(self.robot);
        let space = BaseSpace::new(spec.base_limits);
        let mut validity = self
            .validity(&layers, held, rest)
            .map_err(|e| (a, kind, e))?;
        let built = if spec.is_fixed() {
            // A fixed base does not move: its base segment is the zero-length chain from where
            // it stands to itself (Step 2 only ever puts it at its start), so that the
            // segments and Step 4 look as for any robot.
            if goal != self.at {
                return Err((
                    a,
                    kind,
                    MotionError::Missing("a base pose of a fixed base away from its start"),
                ));
            }
            BaseRoadmap::chain(
                space,
                &[self.at, goal],
                self.request.options.params,
                &mut validity,
            )
            .map(|m| (m, 0.0))
        } else {
            let o = self.request.options.clone();
            let mut rng = self.rng(a, kind);
            roadmap(
                space,
                self.at,
                goal,
                &o,
                (o.base_samples, o.base_growth),
                &mut validity,
                &mut rng,
            )
        };
        self.stats.collision_checks += validity.checks();
        let (map, cost) = self
            .remember(key, built.map(|(m, c)| (RobotRoadmap::Base(m), c)))
            .map_err(|e| (a, kind, e))?;
        self.push(a, kind, map, rest, held, cost);
        self.at = goal;
        Ok(())
    }

    pub(super) fn arm(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        from: ArmConfig,
        to: ArmConfig,
        held: Option<Attachment>,
        touched: Option<(MovableId, Pose)>,
    ) -> Result<(), SegmentError> {
        let margin = self.request.options.grasp_margin;
        match self.arm_with(a, kind, from, to, held, touched, margin) {
            Err((
                _,
                _,
                MotionError::Roadmap(PrmError::InvalidStart { .. } | PrmError::InvalidGoal { .. }),
            )) if touched.is_some() && margin > 0.0 => {
                self.arm_with(a, kind, from, to, held, touched, 0.0)
            }
            other => other,
        }
    }

    #[allow(clippy::too_many_arguments)] // `arm` with the margin, for its fallback
    fn arm_with(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        from: ArmConfig,
        to: ArmConfig,
        held: Option<Attachment>,
        touched: Option<(MovableId, Pose)>,
        margin: f64,
    ) -> Result<(), SegmentError> {
        let mut layers = self.layers(a, None);
        if let Some((m, pose)) = touched {
            // Its own layer, inflated by the margin.
            let shape = self.scenario.problem().object(m).shape.inflated(margin);
            let mut layer = ObjectLayout::new(&[(m, shape)])
                .map_err(|e| (a, kind, MotionError::Geometry(e)))?;
            layer.set_pose(m, &pose);
            layers.push(layer);
        }
        let rest = RobotConfig {
            base: self.at,
            arm: from,
        };
        let key = self.key(a, kind, (&from.0, &to.0), rest, touched, held, margin);
        if self.push_cached((a, kind), &key, rest, held)? {
            return Ok(());
        }
        let space = self.arm_space();
        let mut validity = self
            .validity(&layers, held, rest)
            .map_err(|e| (a, kind, e))?;
        let o = self.request.options.clone();
        let mut rng = self.rng(a, kind);
        let arm_options = MotionOptions {
            params: Params {
                near_ends: o.arm_near_ends,
                near_radius: o.arm_near_radius,
                ..o.params
            },
            ..o
        };
        let built = roadmap(
            space,
            from.0,
            to.0,
            &arm_options,
            (o.arm_samples, o.arm_growth),
            &mut validity,
            &mut rng,
        );
        let (mut map, cost) = match built {
            Ok(b) => b,
            Err(e) => {
                self.stats.collision_checks += validity.checks();
                return self
                    .remember(key, Err(e))
                    .map(|_| ())
                    .map_err(|e| (a, kind, e));
            }
        };
        if o.validate_arm_edges {
            for e in 0..map.edge_count() {
                map.check_edge(prm::EdgeId::new(e), &mut validity);
            }
        } else {
            // The edges at the ends are where the hand is closest to what it grasps or
            // leaves: validate those at least (a few dozen), so that drrt's coarser check
            // only finds ones known free there.
            for v in [map.start(), map.goal()] {
                let incident: Vec<prm::EdgeId> = map.neighbors(v).map(|(_, e)| e).collect();
                for e in incident {
                    map.check_edge(e, &mut validity);
                }
            }
        }
        self.stats.collision_checks += validity.checks();
        let (map, cost) = self
            .remember(key, Ok((RobotRoadmap::Arm(map), cost)))
            .map_err(|e| (a, kind, e))?;
        self.push(a, kind, map, rest, held, cost);
        Ok(())
    }

    /// One of Step 2's straight lines around action `a`'s transition configuration as a
    /// chain roadmap (`Enter`: the approach, `Leave`: the retreat), the base where it stands:
    /// every point and the motion between them validated against the action's objects, and
    /// `touched` (the object at rest the empty hand goes in to or backs out from) without
    /// margin — the fingers pass it as closely as Step 2's IK put them.
    fn line(
        &mut self,
        a: ActionId,
        kind: SegmentKind,
        lines: &ApproachRetreat,
        held: Option<Attachment>,
        touched: Option<(MovableId, Pose)>,
    ) -> Result<(), SegmentError> {
        let path: Vec<[f64; hcsp_core::ARM_DOF]> = match kind {
            SegmentKind::Enter => &lines.approach,
            _ => &lines.retreat,
        }
        .iter()
        .map(|q| q.0)
        .collect();
        let (Some(&first), Some(&last)) = (path.first(), path.last()) else {
            return Err((
                a,
                kind,
                MotionError::Missing("an empty straight line (Step 2)"),
            ));
        };
        let layers = self.layers(a, touched);
        let rest = RobotConfig {
            base: self.at,
            arm: ArmConfig(first),
        };
        // The key holds every point of the line, not only its ends.
        let flat: Vec<f64> = path.iter().flatten().copied().collect();
        let key = self.key(a, kind, (&flat, &last), rest, touched, held, 0.0);
        if self.push_cached((a, kind), &key, rest, held)? {
            return Ok(());
        }
        let space = self.arm_space();
        let mut validity = self
            .validity(&layers, held, rest)
            .map_err(|e| (a, kind, e))?;
        let built = ArmRoadmap::chain(space, &path, self.request.options.params, &mut validity)
            .map(|mut m| {
                // The chain is its own shortest path.
                let (s, g) = (m.start(), m.goal());
                let cost = m.shortest_path(s, g).map_or(0.0, |p| p.cost);
                (m, cost)
            });
        self.stats.collision_checks += validity.checks();
        let (map, cost) = self
            .remember(key, built.map(|(m, c)| (RobotRoadmap::Arm(m), c)))
            .map_err(|e| (a, kind, e))?;
        self.push(a, kind, map, rest, held, cost);
        Ok(())
    }

    /// The cache key of a segment (see [`MotionCache`]): every input that
    /// determines its roadmap, as bits.
    #[allow(clippy::too_many_arguments)] // exactly the inputs of `base_with` and `arm_with`
    fn key(
        &self,
        a: ActionId,
        kind: SegmentKind,
        (from, to): (&[f64], &[f64]),
        rest: RobotConfig,
        extra: Option<(MovableId, Pose)>,
        held: Option<Attachment>,
        margin: f64,
    ) -> Vec<u64> {
        let attempt = self.request.attempts.get(&a).copied().unwrap_or(0);
        let mut key = vec![
            self.robot.index() as u64,
            a.index() as u64,
            kind.stream_index() as u64,
            attempt,
            margin.to_bits(),
        ];
        let mut floats = |xs: &[f64]| key.extend(xs.iter().map(|x| x.to_bits()));
        floats(from);
        floats(to);
        floats(&base_q(rest.base));
        floats(&rest.arm.0);
        let cached = self.obstacles(a).map_or(&[][..], |o| o.movable.as_slice());
        let pose = |key: &mut Vec<u64>, m: MovableId, p: &Pose| {
            key.push(m.index() as u64);
            let (t, r) = (p.translation.vector, p.rotation.coords);
            key.extend([t.x, t.y, t.z, r.x, r.y, r.z, r.w].map(f64::to_bits));
        };
        key.push(cached.len() as u64);
        for (m, p) in cached {
            pose(&mut key, *m, p);
        }
        if let Some((m, p)) = extra {
            pose(&mut key, m, &p);
        }
        key.push(u64::MAX);
        if let Some(h) = held {
            key.push(h.link as u64);
            pose(&mut key, h.object, &h.link_from_object);
        }
        key
    }

    /// The roadmap (or failure) remembered under `key`, counted as a hit.
    fn cached(&mut self, key: &[u64]) -> Option<CachedSegment> {
        self.cache.lookup(key)
    }

    /// Pushes the segment remembered under `key`, if there is one (`Ok(true)`), or
    /// fails with the failure remembered there.
    fn push_cached(
        &mut self,
        (a, kind): (ActionId, SegmentKind),
        key: &[u64],
        rest: RobotConfig,
        held: Option<Attachment>,
    ) -> Result<bool, SegmentError> {
        let Some(hit) = self.cached(key) else {
            return Ok(false);
        };
        let (map, cost) = hit.map_err(|e| (a, kind, e))?;
        self.push(a, kind, map, rest, held, cost);
        Ok(true)
    }

    /// The robot's arm space at Step 3's arm resolution.
    fn arm_space(&self) -> ArmSpace {
        ArmSpace {
            resolution: self.request.options.arm_resolution,
            ..ArmSpace::of_model(self.scenario.model(self.robot))
        }
    }

    /// Stores a freshly built roadmap (or its failure) under `key`. A failure
    /// because the deadline passed is not stored: with time it might succeed.
    fn remember(
        &mut self,
        key: Vec<u64>,
        built: Result<(RobotRoadmap, f64), PrmError>,
    ) -> CachedSegment {
        let entry = built
            .map(|(m, c)| (Arc::new(m), c))
            .map_err(MotionError::from);
        let timed_out = self.request.options.deadline.passed();
        if entry.is_ok() || !timed_out {
            self.cache.store(key, entry.clone());
        }
        entry
    }

    #[allow(clippy::too_many_arguments)] // one call site per segment shape; a struct would only rename them
    fn push(
        &mut self,
        action: ActionId,
        kind: SegmentKind,
        roadmap: Arc<RobotRoadmap>,
        rest: RobotConfig,
        hold: Option<Attachment>,
        path_cost: f64,
    ) {
        let c = roadmap.view().counters();
        self.stats.samples += c.samples;
        self.stats.roadmap_vertices += roadmap.view().vertex_count() as u64;
        self.stats.roadmap_edges += roadmap.view().edge_count() as u64;
        self.segments.push(MotionSegment {
            action,
            kind,
            roadmap,
            rest,
            hold,
            completes: kind == SegmentKind::Enter,
            path_cost,
        });
    }

    pub(super) fn validity<'w>(
        &self,
        layers: &'w [ObjectLayout],
        held: Option<Attachment>,
        rest: RobotConfig,
    ) -> Result<Layered<'w>, MotionError>
    where
        'a: 'w,
    {
        let scenario: &'a Scenario = self.scenario;
        let (model, geometry) = (scenario.model(self.robot), scenario.geometry(self.robot));
        let oracles = layers
            .iter()
            .map(|objects| {
                RobotValidity::new(
                    RobotWorld {
                        model,
                        geometry,
                        scene: scenario.scene(),
                        objects,
                        filter: ObjectFilter::All,
                        held,
                    },
                    rest,
                )
                .map_err(MotionError::Geometry)
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Layered(oracles))
    }
}

/// A base pose as numbers (for cache keys).
pub(super) fn base_q(b: BasePose) -> [f64; 3] {
    [b.x, b.y, b.yaw]
}

/// prm's robot oracle over several layers of objects: free only if free in every layer.
pub(super) struct Layered<'w>(Vec<RobotValidity<'w>>);

impl Layered<'_> {
    /// geom queries made so far.
    pub(super) fn checks(&self) -> u64 {
        self.0.iter().map(|v| v.check_counters().queries).sum()
    }
}

impl<C> Validity<C> for Layered<'_>
where
    for<'w> RobotValidity<'w>: Validity<C>,
{
    fn is_free(&mut self, q: &C) -> bool {
        self.0.iter_mut().all(|v| v.is_free(q))
    }
}

/// A roadmap from `start` to `goal`: solved within the budget, grown by `growth` more samples,
/// and its (possibly new) shortest path validated again. Returns it with that path's cost.
fn roadmap<S: Space<K>, const K: usize, V: Validity<S::Config>>(
    space: S,
    start: S::Config,
    goal: S::Config,
    options: &MotionOptions,
    (budget, growth): (usize, usize),
    validity: &mut V,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> Result<(Roadmap<S, K>, f64), PrmError> {
    let mut map = Roadmap::new(space, start, goal, options.params, validity)?;
    let limits = Limits {
        max_samples: budget,
        deadline: options.deadline.clone(),
    };
    let mut path = map.solve(validity, rng, limits)?;
    if growth > 0 {
        map.grow(growth, validity, rng);
        // A validated path exists, so this terminates without growing (no deadline needed).
        path = map.solve(validity, rng, Limits::samples(usize::MAX))?;
    }
    Ok((map, path.cost))
}
