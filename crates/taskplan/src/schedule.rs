//! Which robot makes which hop, and in what order: list scheduling with a beam.
//!
//! Each hop is a job: pick the object where the previous hop left it (after that hop's place,
//! if another robot made it), carry it, place it. A partial schedule knows per robot when it
//! is free and where it stands. Extending it by (job, robot) puts the job at the end of the
//! robot's sequence: the robot drives to the pick (straight line), waits for the object if it
//! is not there yet, picks, carries and places it.
//!
//! Two searches run over the same moves, and their complete schedules are pooled and ranked by
//! estimated makespan (the latest robot's end, including a drive to its goal pose) plus
//! [`TaskOptions::balance`](crate::TaskOptions::balance) times that spread:
//!
//! - **greedy** (width 1): always the (job, robot) that finishes earliest: the *min-min* rule of
//!   list scheduling, which Hartmann & Toussaint's multi-robot TAMP planner (2023) also uses to
//!   assign tasks to robots greedily;
//! - **beam** of [`TaskOptions::beam_width`](crate::TaskOptions::beam_width): every extension of
//!   every kept schedule, the best `width` kept by a lower bound on their makespan — the latest
//!   robot so far, or the robots' work so far plus the work left (each job at its cheapest
//!   robot's pick, carry and place) spread over the team, whichever is larger — then by the
//!   spread of the work (the busiest robot's work, then the next busiest's: leximax). This is
//!   what balances the robots' loads.
//!
//! Each schedule is then improved by moving single jobs to other robots, the scheduling order
//! kept, while that lowers its rank (`reassign`).
//!
//! Schedules that give every robot the same sequence are one, however they were reached.

use crate::estimate::Estimates;
use crate::route::Hop;
use hcsp_core::{BasePose, RobotId};
use std::collections::HashSet;

/// A complete or partial schedule.
#[derive(Clone, Debug)]
pub(crate) struct Schedule {
    /// Per robot: when it is free (s) and where it stands (x, y, yaw).
    free_at: Vec<f64>,
    at: Vec<[f64; 3]>,
    /// Per robot: its jobs, in order.
    pub(crate) jobs: Vec<Vec<usize>>,
    /// Every (job, robot) in the order they were scheduled.
    order: Vec<(usize, RobotId)>,
    /// Per robot: its work so far (s): driving, picking, carrying and placing, waits left out.
    work: Vec<f64>,
    /// Per job: when its place ends (s) and who made it.
    done: Vec<Option<(f64, RobotId)>>,
    /// The cheapest work (s) of the jobs not yet scheduled.
    left: f64,
}

/// The inputs of a search: the jobs (each with the job before it on its object's route).
pub(crate) struct Jobs<'a> {
    pub(crate) hops: &'a [Hop],
    pub(crate) before: &'a [Option<usize>],
    pub(crate) estimates: &'a Estimates,
    /// Per robot: the base pose the goal wants it to end at.
    pub(crate) ends: &'a [Option<BasePose>],
}

impl Jobs<'_> {
    fn robots(&self) -> usize {
        self.ends.len()
    }

    /// The cheapest pick, carry and place of job `j` over its robots (s).
    fn cheapest(&self, j: usize) -> f64 {
        let h = &self.hops[j];
        h.robots
            .iter()
            .map(|&r| self.work(r, j))
            .fold(f64::INFINITY, f64::min)
    }

    /// Pick, carry and place of job `j` by `r` (s), the drive to the pick not included.
    fn work(&self, r: RobotId, j: usize) -> f64 {
        let (h, e) = (&self.hops[j], self.estimates);
        e.handling(r, h.from)
            + e.travel(r, e.stand(r, h.from), e.stand(r, h.to))
            + e.handling(r, h.to)
    }

    fn empty(&self) -> Schedule {
        let n = self.robots();
        Schedule {
            free_at: vec![0.0; n],
            at: (0..n)
                .map(|r| self.estimates.start(RobotId::new(r)))
                .collect(),
            jobs: vec![Vec::new(); n],
            order: Vec::new(),
            work: vec![0.0; n],
            done: vec![None; self.hops.len()],
            left: (0..self.hops.len()).map(|j| self.cheapest(j)).sum(),
        }
    }

    /// `s` with job `j` appended to robot `r`'s sequence, and when that job ends.
    fn extend(&self, s: &Schedule, j: usize, r: RobotId) -> (Schedule, f64) {
        let mut n = s.clone();
        let end = self.append(&mut n, j, r);
        (n, end)
    }

    /// Appends job `j` to robot `r`'s sequence in `s`; when that job ends.
    fn append(&self, s: &mut Schedule, j: usize, r: RobotId) -> f64 {
        let (h, e) = (&self.hops[j], self.estimates);
        let ri = r.index();
        let drive = e.travel(r, s.at[ri], e.stand(r, h.from));
        let arrive = s.free_at[ri] + drive;
        let ready = self.before[j].map_or(0.0, |p| s.done[p].map_or(0.0, |d| d.0));
        let end = arrive.max(ready) + self.work(r, j);
        s.work[ri] += drive + self.work(r, j);
        s.free_at[ri] = end;
        s.at[ri] = e.stand(r, h.to);
        s.jobs[ri].push(j);
        s.order.push((j, r));
        s.done[j] = Some((end, r));
        s.left -= self.cheapest(j);
        end
    }

    /// The (job, robot) pairs that can come next: jobs not scheduled whose previous hop is.
    fn moves<'s>(&'s self, s: &'s Schedule) -> impl Iterator<Item = (usize, RobotId)> + 's {
        (0..self.hops.len())
            .filter(move |&j| {
                s.done[j].is_none() && self.before[j].is_none_or(|p| s.done[p].is_some())
            })
            .flat_map(move |j| self.hops[j].robots.iter().map(move |&r| (j, r)))
    }

    /// The estimated makespan of a complete schedule: each robot's end, with its drive to the
    /// goal's end pose.
    pub(crate) fn makespan(&self, s: &Schedule) -> f64 {
        (0..self.robots())
            .map(|r| {
                let robot = RobotId::new(r);
                s.free_at[r]
                    + self.ends[r].map_or(0.0, |b| self.estimates.travel_to(robot, s.at[r], &b))
            })
            .fold(0.0, f64::max)
    }

    /// Per robot, its estimated work in a complete schedule (s), waits left out.
    pub(crate) fn loads(&self, s: &Schedule) -> Vec<f64> {
        s.work.clone()
    }

    /// What complete schedules are ranked by: the estimated makespan, plus `balance` times
    /// the [`spread`](Self::spread) of the robots' work, so that of two schedules with (nearly)
    /// the same makespan the one that shares the work out more evenly comes first.
    pub(crate) fn score(&self, s: &Schedule, balance: f64) -> f64 {
        self.makespan(s) + balance * self.spread(s)
    }

    /// How unevenly the work is spread over the robots: their work sorted from the busiest
    /// down, weighted 1, 0.1, 0.01, … (s). Comparing two schedules by it is, up to ties within
    /// a tenth, comparing the busiest robot's work, then the next busiest's, and so on: the
    /// *leximax* order of load balancing.
    fn spread(&self, s: &Schedule) -> f64 {
        leximax(&mut s.work.clone())
    }

    /// The schedule of these (job, robot) pairs in this order.
    fn replay(&self, order: &[(usize, RobotId)]) -> Schedule {
        let mut s = self.empty();
        for &(j, r) in order {
            self.append(&mut s, j, r);
        }
        s
    }

    /// `s` improved by moving single jobs to other robots (the scheduling order kept) while
    /// that lowers its [`score`](Self::score): the beam prunes by partial schedules, and a job
    /// given early to the nearest robot may be better given to an idle one once the rest is
    /// known. At most `passes` improving moves.
    pub(crate) fn reassign(&self, s: Schedule, balance: f64, passes: usize) -> Schedule {
        let mut best = s;
        let mut best_score = self.score(&best, balance);
        for _ in 0..passes {
            let mut improved: Option<(f64, Schedule)> = None;
            for i in 0..best.order.len() {
                let (j, r) = best.order[i];
                for &other in self.hops[j].robots.iter().filter(|&&o| o != r) {
                    let mut order = best.order.clone();
                    order[i] = (j, other);
                    let n = self.replay(&order);
                    let score = self.score(&n, balance);
                    if score < improved.as_ref().map_or(best_score, |b| b.0) {
                        improved = Some((score, n));
                    }
                }
            }
            match improved {
                Some((score, n)) => (best_score, best) = (score, n),
                None => break,
            }
        }
        best
    }

    /// The min-min greedy schedule.
    pub(crate) fn greedy(&self) -> Schedule {
        let mut s = self.empty();
        for _ in 0..self.hops.len() {
            let best = self
                .moves(&s)
                .map(|(j, r)| self.extend(&s, j, r))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match best {
                Some((n, _)) => s = n,
                None => break,
            }
        }
        s
    }

    /// The complete schedules a beam of `width` keeps at the end, best first.
    pub(crate) fn beam(&self, width: usize, balance: f64) -> Vec<Schedule> {
        let mut beam = vec![self.empty()];
        let mut scratch = Vec::new();
        for _ in 0..self.hops.len() {
            // Every extension ranked first, from what it would change (no schedule copied);
            // then the best made, skipping those that repeat one already kept.
            let mut next: Vec<(f64, f64, usize, usize, RobotId)> = Vec::new();
            for (k, s) in beam.iter().enumerate() {
                for (j, r) in self.moves(s) {
                    let (bound, spread) = self.preview(s, j, r, &mut scratch);
                    next.push((bound, spread, k, j, r));
                }
            }
            if next.is_empty() {
                break;
            }
            // Stable: ties keep the order of generation (schedule, then job, then robot).
            next.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
            let mut seen: HashSet<Vec<Vec<usize>>> = HashSet::new();
            let mut kept = Vec::with_capacity(width.max(1));
            for &(_, _, k, j, r) in &next {
                let (n, _) = self.extend(&beam[k], j, r);
                if seen.insert(n.jobs.clone()) {
                    kept.push(n);
                    if kept.len() == width.max(1) {
                        break;
                    }
                }
            }
            beam = kept;
        }
        beam.sort_by(|a, b| self.score(a, balance).total_cmp(&self.score(b, balance)));
        beam
    }

    /// What the beam ranks `s` with job `j` appended to robot `r` by, without making that
    /// schedule (`scratch` holds the robots' work): the lower bound on its makespan (the latest
    /// robot, or all the work done and left spread over the team, whichever is larger) and
    /// its [`spread`](Self::spread).
    fn preview(&self, s: &Schedule, j: usize, r: RobotId, scratch: &mut Vec<f64>) -> (f64, f64) {
        let (h, e) = (&self.hops[j], self.estimates);
        let ri = r.index();
        let drive = e.travel(r, s.at[ri], e.stand(r, h.from));
        let ready = self.before[j].map_or(0.0, |p| s.done[p].map_or(0.0, |d| d.0));
        let end = (s.free_at[ri] + drive).max(ready) + self.work(r, j);
        let latest = s
            .free_at
            .iter()
            .enumerate()
            .map(|(k, &t)| if k == ri { end } else { t })
            .fold(0.0, f64::max);
        scratch.clear();
        scratch.extend_from_slice(&s.work);
        scratch[ri] += drive + self.work(r, j);
        let work: f64 = scratch.iter().sum();
        let bound = latest.max((work + s.left - self.cheapest(j)) / self.robots().max(1) as f64);
        (bound, leximax(scratch))
    }
}

/// The robots' work sorted from the busiest down (in place), weighted 1, 0.1, 0.01, …
fn leximax(work: &mut [f64]) -> f64 {
    work.sort_by(|a, b| b.total_cmp(a));
    work.iter().rev().fold(0.0, |acc, x| x + 0.1 * acc)
}
