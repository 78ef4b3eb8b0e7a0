//! What a planner returns: the sampled plan, its status and the figures of the summary.

use nalgebra::Vector3;
use ocp_lq::{LqError, Status as LqStatus};

/// How a planning run ended (docs/formats.md section 3.1, `status`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Status {
    /// The plan reached the target within `arrive_tolerance` (tested on the segment between
    /// samples, so a fast plan that steps over the arrival sphere still counts).
    Arrived,
    /// A dead point: no progress over the detection window while the field is balanced away
    /// from the target. For the improved method: no plan within the control bound reaches the
    /// target (the `reason` says why).
    Stuck,
    /// The step budget `max_steps` ran out before arrival or a dead point.
    MaxSteps,
    /// A planned point or segment entered an obstacle or went below the ground.
    Collided,
    /// The plan ran away: a sample was not finite, flew faster than the field allows or
    /// farther from the scene than 10 times its size (an unstable time step for the vehicle, a
    /// repulsion too stiff for it, an overflow). The plan is cut at its last sane sample and
    /// the `reason` gives the evidence.
    Diverged,
    /// The plan reached the target but left the operating space on its way
    /// ([`crate::Settings::space`]; a sample more than [`crate::space::SLACK`] outside it): no
    /// plan to fly. The `reason` says where it left and how far it went.
    LeftSpace,
}

impl Status {
    /// The status as written in the summary JSON: `arrived`, `stuck`, `max_steps`, `collided`,
    /// `diverged`, `left_space`.
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Arrived => "arrived",
            Status::Stuck => "stuck",
            Status::MaxSteps => "max_steps",
            Status::Collided => "collided",
            Status::Diverged => "diverged",
            Status::LeftSpace => "left_space",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which method produced a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// The traditional APF: the damped particle in the field, `u = 0`.
    Traditional,
    /// The improved method: the field plus the optimal additional control `u(k)`.
    Improved,
    /// The improved method along a global guide (`guided`): the attraction follows subgoals
    /// on a collision-free guide path, the terminal condition is at the real target.
    Guided,
}

impl Method {
    /// The method's name as used on the command line and in file names.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Traditional => "traditional",
            Method::Improved => "improved",
            Method::Guided => "guided",
        }
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One step of a plan: the state at time `t = k dt` and the accelerations applied from it.
///
/// The last sample of a plan carries the final state; its `a` and `u` are zero (nothing is
/// applied after the end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Step index `k`.
    pub k: usize,
    /// Time `k dt`, s.
    pub t: f64,
    /// Position `p(k)`, m.
    pub p: Vector3<f64>,
    /// Velocity `v(k)`, m/s.
    pub v: Vector3<f64>,
    /// Total acceleration `a(k) = r(p(k), v(k)) + u(k)`, m/s^2 (eq. 7).
    pub a: Vector3<f64>,
    /// Additional control `u(k)`, m/s^2 (zero for the traditional method).
    pub u: Vector3<f64>,
}

/// The cost `J` of docs/method.md section 3 on the flown plan, weights included.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Cost {
    /// `alpha/2 sum_k |p(k+1) - p(k)|^2`.
    pub distance: f64,
    /// `beta/2 sum_k |a(k)|^2`.
    pub accel: f64,
}

impl Cost {
    /// `J = distance + accel`.
    pub fn total(&self) -> f64 {
        self.distance + self.accel
    }
}

/// The figures a summary reports of one plan (docs/formats.md section 3.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Number of steps taken (`samples.len() - 1`).
    pub steps: usize,
    /// The time of the last sample, s: `steps * dt`, or less when the plan arrived inside its
    /// last step (it ends at the closest approach).
    pub flight_time_s: f64,
    /// `sum_k |p(k+1) - p(k)|`, m.
    pub path_length_m: f64,
    /// `|p(end) - p_t|`, m.
    pub final_distance_m: f64,
    /// The smallest clearance (distance to the nearest obstacle or the ground, negative inside)
    /// of any planned point but the start and, for a plan that arrived, its final point at the
    /// target (a start on the ground has clearance 0 at take-off; touching the pad is not a
    /// collision), m. A plan that collided counts its last point, inside the obstacle.
    /// Infinite when no point counts or the scene has no obstacles and no ground.
    pub min_clearance_m: f64,
    /// `max_k |v(k)|`, m/s.
    pub max_speed_mps: f64,
    /// `max_k |a(k)|`, m/s^2.
    pub max_accel_mps2: f64,
    /// `max_k |u(k)|`, m/s^2.
    pub max_control_mps2: f64,
    /// The cost `J` with its two parts.
    pub cost: Cost,
    /// The largest distance of any sample from the operating space ([`crate::Settings::space`]),
    /// m, but, for a plan that arrived, its final point at the target (as for
    /// [`Metrics::min_clearance_m`]): 0 for a plan that stays in it (within
    /// [`crate::space::SLACK`]) or without a space. Reported for every method and status
    /// ([`crate::space`]).
    pub space_excursion_m: f64,
}

/// A finished plan.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// Which method produced it.
    pub method: Method,
    /// How it ended.
    pub status: Status,
    /// A sentence saying why it ended so, for a person.
    pub reason: String,
    /// The samples `k = 0..=steps`.
    pub samples: Vec<Sample>,
    /// The summary figures.
    pub metrics: Metrics,
    /// Wall-clock planning time, ms (the only non-deterministic field).
    pub plan_time_ms: f64,
    /// Iteration statistics of the improved method (`None` for the traditional one).
    pub iterations: Option<IterationStats>,
}

/// What the improved method's sequential LQ iteration did.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct IterationStats {
    /// The horizon `n` of the returned plan.
    pub horizon: usize,
    /// Horizons tried by the search over `n`.
    pub horizons_tried: usize,
    /// Initial trajectories tried.
    pub candidates_tried: usize,
    /// LQ problems solved in all.
    pub lq_solves: usize,
    /// Re-linearisations of the returned plan.
    pub relinearisations: usize,
    /// Field evaluations in all (accelerations and Jacobians).
    pub field_evaluations: usize,
    /// Time in field evaluations, ms (summed over the improved method's threads, so the three
    /// times can exceed the plan's wall time).
    pub field_time_ms: f64,
    /// Time in LQ solves, ms (summed over threads).
    pub lq_time_ms: f64,
    /// Time in rollouts on the true field, ms (summed over threads).
    pub rollout_time_ms: f64,
    /// The name of the initial trajectory the returned plan grew from.
    pub candidate: String,
    /// How the LQ solves ended (their total is `lq_solves`).
    pub lq_outcomes: LqOutcomes,
}

/// How the LQ solves of a plan ended: one count per [`ocp_lq::Status`] and one for solves the
/// solver refused ([`ocp_lq::LqError`]). What the planner does with each is in the planner's
/// module docs: a solution is followed when it is solved, clipped or out of iterations; an
/// infeasible, broken-down or refused exact problem is solved again with the elastic terminal
/// condition; an elastic one that ends so stops that run of the iteration.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct LqOutcomes {
    /// [`ocp_lq::Status::Solved`].
    pub solved: usize,
    /// [`ocp_lq::Status::Clipped`].
    pub clipped: usize,
    /// [`ocp_lq::Status::Infeasible`].
    pub infeasible: usize,
    /// [`ocp_lq::Status::MaxIterations`].
    pub max_iterations: usize,
    /// [`ocp_lq::Status::NumericalError`].
    pub numerical_error: usize,
    /// Solves the solver refused with an [`ocp_lq::LqError`] (a problem that is not valid,
    /// e.g. linearised at a non-finite state).
    pub error: usize,
}

impl LqOutcomes {
    /// All solves counted.
    pub fn total(&self) -> usize {
        self.solved
            + self.clipped
            + self.infeasible
            + self.max_iterations
            + self.numerical_error
            + self.error
    }

    /// Counts one solve that ended with `outcome`.
    pub(crate) fn count(&mut self, outcome: Result<LqStatus, &LqError>) {
        let slot = match outcome {
            Ok(LqStatus::Solved) => &mut self.solved,
            Ok(LqStatus::Clipped) => &mut self.clipped,
            Ok(LqStatus::Infeasible) => &mut self.infeasible,
            Ok(LqStatus::MaxIterations) => &mut self.max_iterations,
            Ok(LqStatus::NumericalError) => &mut self.numerical_error,
            Err(_) => &mut self.error,
        };
        *slot += 1;
    }

    /// Adds the counts of `other`.
    pub(crate) fn add(&mut self, other: &LqOutcomes) {
        self.solved += other.solved;
        self.clipped += other.clipped;
        self.infeasible += other.infeasible;
        self.max_iterations += other.max_iterations;
        self.numerical_error += other.numerical_error;
        self.error += other.error;
    }
}

impl IterationStats {
    /// Adds the counts and times of other work (on another thread: the times are then summed
    /// over threads and can exceed the plan's wall time), all but `relinearisations` (of the
    /// returned plan) and `horizon`.
    pub(crate) fn absorb(&mut self, other: &IterationStats) {
        self.horizons_tried += other.horizons_tried;
        self.candidates_tried += other.candidates_tried;
        self.lq_solves += other.lq_solves;
        self.field_evaluations += other.field_evaluations;
        self.field_time_ms += other.field_time_ms;
        self.lq_time_ms += other.lq_time_ms;
        self.rollout_time_ms += other.rollout_time_ms;
        self.lq_outcomes.add(&other.lq_outcomes);
    }
}
