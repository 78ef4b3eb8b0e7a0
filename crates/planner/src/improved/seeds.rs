//! The initial trajectories of the iteration (docs/method.md section 10.2): polylines, and
//! trajectories of controls rolled out on the true field (the traditional one, the steering
//! ones), and the first iteration from each.

use nalgebra::{Vector3, Vector6};

use super::engine::Engine;
use super::horizon::{resample, resample3};
use super::iterate::{Budget, Trial};
use super::lq::{LqPolicy, LqStart};
use super::{DETOUR_CLEARANCE, DETOUR_OFFSETS, EVERY_SEED_ITERATIONS, STEER_BUDGET};
use crate::linearise::state;
use crate::model::{Model, StepCheck, step};
use crate::result::{Plan, Status};
use crate::{Horizon, Settings, ceil_steps};

/// An initial trajectory: a polyline flown at constant speed, or a trajectory of states.
pub(super) struct Seed {
    /// Its name, as reported in [`crate::IterationStats::candidate`].
    pub(super) name: String,
    /// What it is.
    pub(super) kind: SeedKind,
    /// Its natural horizon `n0`.
    pub(super) horizon: usize,
}

/// The two kinds of initial trajectory.
pub(super) enum SeedKind {
    /// A geometric path flown at constant speed: only a place to linearise at.
    Polyline(Vec<Vector3<f64>>),
    /// Controls applied open-loop from the start, with their rollout on the true field: a
    /// trajectory consistent with the field, so the iteration starts from a feasible point.
    Controls(Trial),
}

/// What a [`Rollout`] gave.
enum Rolled {
    /// The rollout of the controls on the true field (open loop).
    Trial(Box<Trial>),
    /// The steering rollout hit an obstacle.
    Collided,
    /// The steering rollout had not arrived when its budget of steps ran out.
    OutOfSteps,
}

/// How a steering rollout ended without arriving.
enum Ended {
    Collided,
    OutOfSteps,
}

/// A rollout that makes an initial trajectory of controls.
#[derive(Clone, Copy)]
enum Rollout {
    /// `u = 0` for this many steps (the traditional plan).
    Zeros(usize),
    /// The steering rollout towards this waypoint, within this many steps.
    Steer(Vector3<f64>, usize),
}

impl Seed {
    /// The seed's positions and velocities at `n + 1` uniform times, `x̄(0)` at the start.
    pub(super) fn states(
        &self,
        n: usize,
        model: &Model<'_>,
        settings: &Settings,
    ) -> Vec<Vector6<f64>> {
        let target = model.target();
        match &self.kind {
            SeedKind::Polyline(points) => {
                let lengths: Vec<f64> = points.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
                let total: f64 = lengths.iter().sum();
                let speed = total / (n as f64 * settings.dt);
                let mut out = Vec::with_capacity(n + 1);
                for k in 0..=n {
                    let mut s = total * k as f64 / n as f64;
                    let mut seg = 0;
                    while seg + 1 < lengths.len() && s > lengths[seg] {
                        s -= lengths[seg];
                        seg += 1;
                    }
                    let dir = (points[seg + 1] - points[seg]) / lengths[seg].max(1e-12);
                    let p = points[seg] + dir * s.min(lengths[seg]);
                    let v = if k == 0 {
                        settings.start_velocity
                    } else {
                        dir * speed
                    };
                    out.push(state(p, v, target));
                }
                out
            }
            SeedKind::Controls(_) => Vec::new(),
        }
    }
}

/// The fixed horizon of the settings, else `natural`.
fn fixed_or(horizon: Horizon, natural: usize) -> usize {
    match horizon {
        Horizon::Fixed(n) => n,
        Horizon::Auto => natural,
    }
}

impl Engine<'_, '_> {
    /// One initial trajectory iterated `EVERY_SEED_ITERATIONS` times at its natural (or the
    /// fixed) horizon.
    pub(super) fn iterate_seed(&mut self, seed: &Seed, model: &Model<'_>) -> Option<Trial> {
        let settings = self.settings;
        match &seed.kind {
            SeedKind::Polyline(_) => {
                let n = fixed_or(settings.horizon, seed.horizon);
                let x = seed.states(n, model, settings);
                self.iterate(
                    &x,
                    None,
                    n,
                    None,
                    None,
                    Budget::Converge(EVERY_SEED_ITERATIONS),
                )
            }
            SeedKind::Controls(first) => {
                self.iterate_rollout(first.clone(), false, EVERY_SEED_ITERATIONS)
            }
        }
    }

    /// A trajectory of controls (its rollout `first`) iterated `iterations` times at its own
    /// (or the fixed) horizon, from the rollout itself when the horizon is its own; with
    /// `warm` the interior point starts from its controls.
    pub(super) fn iterate_rollout(
        &mut self,
        first: Trial,
        warm: bool,
        iterations: usize,
    ) -> Option<Trial> {
        let n = fixed_or(self.settings.horizon, first.u.len());
        let (x, u) = (resample(&first.x, n), resample3(&first.u, n));
        let warm = warm.then(|| LqStart {
            u: u.clone(),
            ..LqStart::default()
        });
        let initial = (n == first.u.len()).then_some(first);
        self.iterate(&x, Some(&u), n, initial, warm, Budget::Converge(iterations))
    }

    /// The initial trajectories (see the module doc). The rollouts of the trajectories of
    /// controls (the traditional one, the steering ones) run on two threads.
    pub(super) fn seeds(&mut self, start: Vector3<f64>, traditional: &Plan) -> Vec<Seed> {
        let model = self.model;
        let settings = self.settings;
        let target = model.target();
        let cruise = model.cruise_speed() * settings.dt;
        let horizon_for = |len: f64| ceil_steps(len / cruise, settings.max_steps);
        // In seed order: a polyline, or a rollout still to be made (its name and job).
        let mut pending: Vec<Result<Seed, (String, Rollout)>> = Vec::new();
        if traditional.status == Status::Arrived {
            let job = Rollout::Zeros(traditional.metrics.steps);
            pending.push(Err(("traditional".into(), job)));
        }
        let direct = target - start;
        pending.push(Ok(Seed {
            name: "straight".into(),
            horizon: horizon_for(direct.norm()),
            kind: SeedKind::Polyline(vec![start, target]),
        }));
        // The blocking point: where the traditional APF stopped, else where the straight line
        // comes closest to an obstacle.
        let blocking = if traditional.status == Status::Arrived {
            let samples = 200;
            (1..samples)
                .map(|i| start + direct * (f64::from(i) / f64::from(samples)))
                .map(|p| (p, model.clearance(p, model.time(0))))
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(p, _)| p)
        } else {
            traditional.samples.last().map(|s| s.p)
        };
        if let Some(q) = blocking {
            let axis = direct.try_normalize(1e-9).unwrap_or_else(Vector3::x);
            let lateral = Vector3::z()
                .cross(&axis)
                .try_normalize(1e-9)
                .unwrap_or_else(Vector3::y);
            let over = axis
                .cross(&lateral)
                .try_normalize(1e-9)
                .unwrap_or_else(Vector3::z);
            for (name, dir) in [("left", lateral), ("right", -lateral), ("over", over)] {
                let Some(offset) = DETOUR_OFFSETS.iter().copied().find(|&o| {
                    let w = q + dir * o;
                    let t = model.time(0);
                    model.clearance(w, t) >= DETOUR_CLEARANCE
                        && model.collision_on_segment(start, w, t, t).is_none()
                        && model.collision_on_segment(w, target, t, t).is_none()
                }) else {
                    continue;
                };
                let w = q + dir * offset;
                let len = (w - start).norm() + (target - w).norm();
                pending.push(Ok(Seed {
                    name: format!("detour-{name}-{offset:.0}m"),
                    horizon: horizon_for(len),
                    kind: SeedKind::Polyline(vec![start, w, target]),
                }));
                for scale in [1.0, 2.0, 4.0] {
                    let name = format!("steer-{name}-{:.0}m", offset * scale);
                    let w = q + dir * (offset * scale);
                    // A rollout slower than twice its path at cruise speed is no seed.
                    let len = (w - start).norm() + (target - w).norm();
                    let budget = horizon_for(len)
                        .saturating_mul(STEER_BUDGET)
                        .min(settings.max_steps);
                    pending.push(Err((name, Rollout::Steer(w, budget))));
                }
            }
        }
        let jobs: Vec<Rollout> = pending
            .iter()
            .filter_map(|p| p.as_ref().err().map(|(_, job)| *job))
            .collect();
        let mut rolled = self.roll_all(&jobs).into_iter();
        let mut seeds = Vec::new();
        for p in pending {
            match p {
                Ok(seed) => seeds.push(seed),
                Err((name, _)) => {
                    if let Some(Rolled::Trial(trial)) = rolled.next() {
                        seeds.push(Seed {
                            name,
                            horizon: trial.u.len(),
                            kind: SeedKind::Controls(*trial),
                        });
                    }
                }
            }
        }
        seeds
    }

    /// The rollouts of `jobs` (on two threads). When no trajectory of controls arrives within
    /// its budget, the steering rollouts that ran out of steps get the whole step budget: a
    /// slow rollout is a poor plan, but the iteration can make a good one of it.
    fn roll_all(&mut self, jobs: &[Rollout]) -> Vec<Rolled> {
        let mut rolled = self.map_parallel(jobs.to_vec(), Self::roll);
        if !rolled
            .iter()
            .any(|r| matches!(r, Rolled::Trial(t) if t.arrived()))
        {
            let retry: Vec<usize> = (0..jobs.len())
                .filter(|&i| matches!(rolled[i], Rolled::OutOfSteps))
                .collect();
            let longer = retry
                .iter()
                .map(|&i| match jobs[i] {
                    Rollout::Steer(w, _) => Rollout::Steer(w, self.settings.max_steps),
                    job @ Rollout::Zeros(_) => job,
                })
                .collect();
            for (i, r) in retry.into_iter().zip(self.map_parallel(longer, Self::roll)) {
                rolled[i] = r;
            }
        }
        rolled
    }

    /// The rollout of a job on the true field.
    fn roll(&mut self, job: Rollout) -> Rolled {
        match job {
            Rollout::Zeros(n) => {
                Rolled::Trial(Box::new(self.open_loop(&vec![Vector3::zeros(); n])))
            }
            Rollout::Steer(w, budget) => match self.steering_controls(w, budget) {
                Ok(controls) => Rolled::Trial(Box::new(self.open_loop(&controls))),
                Err(Ended::Collided) => Rolled::Collided,
                Err(Ended::OutOfSteps) => Rolled::OutOfSteps,
            },
        }
    }

    /// A closed-loop steering rollout on the true field: the full control `u_m` across the
    /// heading towards the waypoint `w` until the straight segment to the target is clear by
    /// 10 m (or `w` is within 10 m), then `u = 0`. The controls up to the arrival, or how it
    /// ended without one (after `budget` steps: [`Ended::OutOfSteps`]).
    fn steering_controls(
        &mut self,
        w: Vector3<f64>,
        budget: usize,
    ) -> Result<Vec<Vector3<f64>>, Ended> {
        let model = self.model;
        let settings = self.settings;
        let target = model.target();
        let mut p = self.x0.fixed_rows::<3>(0) + target;
        let mut v: Vector3<f64> = self.x0.fixed_rows::<3>(3).into();
        let mut steering = true;
        let mut controls = Vec::new();
        let mut steps = StepCheck::default();
        for k in 0..budget {
            if steering
                && ((w - p).norm() < 10.0
                    || (k % 5 == 0
                        && model.segment_clear(p, target, 10.0, model.time(k), model.time(k))))
            {
                steering = false;
            }
            let u = if steering {
                let heading = v
                    .try_normalize(1e-6)
                    .or_else(|| (target - p).try_normalize(1e-9))
                    .unwrap_or_else(Vector3::x);
                let to_w = w - p;
                let across = to_w - heading * heading.dot(&to_w);
                across.try_normalize(1e-9).map_or_else(Vector3::zeros, |d| {
                    self.settings.project(d * settings.u_max)
                })
            } else {
                Vector3::zeros()
            };
            let a = steps.acceleration(model, p, v, model.time(k)) + u;
            self.stats.field_evaluations += 1;
            controls.push(u);
            let arrived = model.arrival_on_step(p, v, a, settings.dt).is_some();
            let (p1, v1) = step(p, v, a, settings.dt);
            let (t, t1) = (model.time(k), model.time(k + 1));
            if steps.check(model, p, p1, t, t1).is_some() || self.reach.exceeded(&p1).is_some() {
                return Err(Ended::Collided);
            }
            if arrived {
                return Ok(controls);
            }
            p = p1;
            v = v1;
        }
        Err(Ended::OutOfSteps)
    }

    /// The rollout of the open-loop controls `u(0..n)` on the true field.
    fn open_loop(&mut self, controls: &[Vector3<f64>]) -> Trial {
        let n = controls.len();
        let pol = LqPolicy {
            gains: vec![nalgebra::Matrix3x6::zeros(); n],
            offsets: controls.to_vec(),
            start: LqStart::default(),
        };
        let xbar = vec![Vector6::zeros(); n + 1];
        self.rollout(&pol, &xbar, controls, 1.0)
    }
}
