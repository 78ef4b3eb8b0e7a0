//! `summary.json` (docs/formats.md section 3.1): the figures of each run of `plan` and `track`,
//! and the flight's after `track`; also what `table --json` prints.

use apfplan::output::pretty_json;
use serde::Serialize;

/// `summary.json` (docs/formats.md section 3.1): the runs, the tracking figures after `track`
/// and the scene's warnings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Summary {
    /// The scenario's name.
    pub scenario: String,
    /// One entry per method run, in the order run.
    pub runs: Vec<RunSummary>,
    /// Present after `track`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<TrackingSummary>,
    /// What the run found doubtful about the scene ([`crate::report::warnings`]);
    /// absent when there is nothing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// One method's figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// `traditional`, `improved` or `guided`.
    pub method: String,
    /// `arrived`, `stuck`, `max_steps`, `collided`, `diverged` or `left_space`.
    pub status: String,
    /// Steps taken.
    pub steps: usize,
    /// s.
    pub flight_time_s: f64,
    /// m.
    pub path_length_m: f64,
    /// m.
    pub final_distance_m: f64,
    /// m; `null` when the scene has neither obstacles nor ground (the clearance is infinite).
    pub min_clearance_m: Option<f64>,
    /// m/s.
    pub max_speed_mps: f64,
    /// m/s^2.
    pub max_accel_mps2: f64,
    /// m/s^2.
    pub max_control_mps2: f64,
    /// J with its two parts.
    pub cost: CostSummary,
    /// The largest distance of any sample from the scenario's `[space]`, m: 0 for a plan that
    /// stays in it (for every method: how the traditional APF reports that it left).
    pub space_excursion_m: f64,
    /// Wall-clock planning time, ms.
    pub plan_time_ms: f64,
    /// Why the run ended so, for a person.
    pub reason: String,
    /// The improved method's iteration statistics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub iterations: Option<IterationSummary>,
    /// The plan against the moving obstacles at their poses at its times; absent when no
    /// obstacle moves, appears or vanishes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving: Option<MovingRunSummary>,
}

/// `moving` of a run: its closest approach to the obstacles that move, appear or vanish, each
/// at its pose at the plan's time (step `k` at `k dt`), on the segments between the samples.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MovingRunSummary {
    /// How many obstacles move, appear or vanish.
    pub obstacles: usize,
    /// The smallest clearance (m, negative inside) to a moving obstacle along the plan,
    /// attained at `t_s`; `null` when none exists during the flight.
    pub min_clearance_m: Option<f64>,
    /// A proven lower bound of that clearance over every segment, m.
    pub min_clearance_bound_m: Option<f64>,
    /// The obstacle of `min_clearance_m`.
    pub obstacle: Option<String>,
    /// The plan's time of `min_clearance_m`, s.
    pub t_s: Option<f64>,
}

/// `cost`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CostSummary {
    /// `distance + accel`.
    pub total: f64,
    /// `alpha/2 sum |p(k+1) - p(k)|^2`.
    pub distance: f64,
    /// `beta/2 sum |a(k)|^2`.
    pub accel: f64,
}

/// What the improved method's iteration did.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IterationSummary {
    /// The horizon `n` of the plan.
    pub horizon: usize,
    /// Horizons tried.
    pub horizons_tried: usize,
    /// Initial trajectories tried.
    pub candidates_tried: usize,
    /// The initial trajectory the plan grew from.
    pub candidate: String,
    /// LQ problems solved.
    pub lq_solves: usize,
    /// Re-linearisations of the returned plan.
    pub relinearisations: usize,
    /// Field evaluations.
    pub field_evaluations: usize,
    /// ms in field evaluations.
    pub field_time_ms: f64,
    /// ms in LQ solves.
    pub lq_time_ms: f64,
    /// ms in rollouts.
    pub rollout_time_ms: f64,
    /// How the LQ solves ended.
    pub lq_outcomes: LqOutcomesSummary,
}

/// `iterations.lq_outcomes`: LQ solves per outcome (their sum is `lq_solves`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct LqOutcomesSummary {
    /// Solved to optimality.
    pub solved: usize,
    /// The paper's clipped rollout.
    pub clipped: usize,
    /// Proven infeasible.
    pub infeasible: usize,
    /// Out of interior-point iterations.
    pub max_iterations: usize,
    /// The interior point broke down.
    pub numerical_error: usize,
    /// Refused by the solver.
    pub error: usize,
}

/// `tracking`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackingSummary {
    /// Largest `|position - reference|`, m.
    pub max_error_m: f64,
    /// Root mean square of the error, m.
    pub rms_error_m: f64,
    /// Largest tilt from the vertical, degrees.
    pub max_tilt_deg: f64,
    /// Time with at least one rotor at its speed limit, s.
    pub saturated_time_s: f64,
    /// The tracked flight's clearance to every obstacle at its true pose at the tracked
    /// times; absent when no obstacle moves, appears or vanishes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving: Option<TrackClearanceSummary>,
}

/// `tracking.moving`: the flown quadrotor (its centre's distance less `[vehicle] radius`)
/// against every obstacle at its pose at each physics step, the segments between steps
/// bounded as `fly` bounds them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackClearanceSummary {
    /// The certified lower bound of the clearance over the flight, m; `null` with no
    /// obstacle.
    pub min_clearance_m: Option<f64>,
    /// The obstacle of `min_clearance_m`.
    pub min_clearance_obstacle: Option<String>,
    /// The smallest clearance at a physics step, m.
    pub min_clearance_sampled_m: Option<f64>,
    /// The obstacle the vehicle's sphere entered first; `null` when none.
    pub collided_with: Option<String>,
    /// The first contact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collision: Option<CollisionSummary>,
}

fn finite_or_none(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

impl RunSummary {
    /// The summary of one plan.
    pub fn of(plan: &planner::Plan) -> Self {
        let m = &plan.metrics;
        RunSummary {
            method: plan.method.as_str().into(),
            status: plan.status.as_str().into(),
            steps: m.steps,
            flight_time_s: m.flight_time_s,
            path_length_m: m.path_length_m,
            final_distance_m: m.final_distance_m,
            min_clearance_m: finite_or_none(m.min_clearance_m),
            max_speed_mps: m.max_speed_mps,
            max_accel_mps2: m.max_accel_mps2,
            max_control_mps2: m.max_control_mps2,
            cost: CostSummary {
                total: m.cost.total(),
                distance: m.cost.distance,
                accel: m.cost.accel,
            },
            space_excursion_m: m.space_excursion_m,
            plan_time_ms: plan.plan_time_ms,
            reason: plan.reason.clone(),
            iterations: plan.iterations.as_ref().map(|it| IterationSummary {
                horizon: it.horizon,
                horizons_tried: it.horizons_tried,
                candidates_tried: it.candidates_tried,
                candidate: it.candidate.clone(),
                lq_solves: it.lq_solves,
                relinearisations: it.relinearisations,
                field_evaluations: it.field_evaluations,
                lq_outcomes: LqOutcomesSummary {
                    solved: it.lq_outcomes.solved,
                    clipped: it.lq_outcomes.clipped,
                    infeasible: it.lq_outcomes.infeasible,
                    max_iterations: it.lq_outcomes.max_iterations,
                    numerical_error: it.lq_outcomes.numerical_error,
                    error: it.lq_outcomes.error,
                },
                field_time_ms: it.field_time_ms,
                lq_time_ms: it.lq_time_ms,
                rollout_time_ms: it.rollout_time_ms,
            }),
            moving: None,
        }
    }
}

impl Summary {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        pretty_json(self)
    }
}

/// `summary.json` of `apfplan fly` (docs/formats.md section 3.1): the first plan as a run
/// (for whole replans), the flight's figures and the scene's warnings.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlyReport {
    /// The scenario's name.
    pub scenario: String,
    /// The first replan (the plan from the start) as `plan` reports it, for whole replans;
    /// empty for windows.
    pub runs: Vec<RunSummary>,
    /// The flight.
    pub fly: FlySummary,
    /// What the run found doubtful about the scene; absent when there is nothing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// `fly`: how the closed-loop flight went.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlySummary {
    /// `arrived`, `collided`, `timeout` or `stuck`.
    pub status: String,
    /// Why, for a person.
    pub reason: String,
    /// The planner: `improved`, `traditional`, `guided` or `auto`.
    pub method: String,
    /// `online` (replanned every period) or `offline` (the first plan flown blind).
    pub mode: String,
    /// How each replan plans: `window` (the online replanner over a window in the
    /// predicted world) or `whole` (the method to the target over the world frozen at the
    /// replan).
    pub replanner: String,
    /// The first replan.
    pub first_window: FirstWindow,
    /// s.
    pub replan_period_s: f64,
    /// Hz.
    pub physics_rate_hz: f64,
    /// Simulated time, s.
    pub flight_time_s: f64,
    /// Distance from the target at the end, m.
    pub final_distance_m: f64,
    /// The certified lower bound of the vehicle's clearance (its centre's distance to the
    /// surface less its radius) to every obstacle at its true pose, at every physics step and
    /// on the segments between them, m; `null` with no obstacle.
    pub min_clearance_m: Option<f64>,
    /// The obstacle of `min_clearance_m`.
    pub min_clearance_obstacle: Option<String>,
    /// The smallest clearance at a physics step, m.
    pub min_clearance_sampled_m: Option<f64>,
    /// How the segments between steps are bounded: `lipschitz`.
    pub clearance_check: String,
    /// Exact distance queries the clearance check made (an obstacle far from the vehicle is
    /// queried again only once its Lipschitz bound nears the minimum).
    pub clearance_queries: u64,
    /// The obstacle hit; `null` when none.
    pub collided_with: Option<String>,
    /// The first contact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collision: Option<CollisionSummary>,
    /// Replans made (the first included).
    pub replans: usize,
    /// Replans the planner refused (the previous plan was kept).
    pub replan_failures: usize,
    /// Whole replans skipped as nothing was new (the known world the one planned on, the
    /// vehicle within 2 m of its reference): the plan was kept.
    pub replans_kept: usize,
    /// The replans' compute times, ms.
    pub replan_ms: Percentiles,
    /// Simulated time over wall-clock time of the whole simulation.
    pub real_time_factor: f64,
}

/// `fly.first_window`: the first replan (for a whole replan, the plan `runs` reports).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FirstWindow {
    /// A plan's status (`arrived`, `stuck`, ...) or a window's (`arrived`, `underway`,
    /// `blocked`).
    pub status: String,
    /// Why.
    pub reason: String,
    /// Its steps.
    pub steps: usize,
}

/// `fly.collision`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CollisionSummary {
    /// The obstacle.
    pub obstacle: String,
    /// The first physics step inside it, s.
    pub t_s: f64,
    /// The deepest overlap of the vehicle's sphere with it, m.
    pub depth_m: f64,
}

impl CollisionSummary {
    /// The summary of `contact`, its obstacle named by `name`.
    pub fn of(contact: &crate::fly::clearance::Contact, name: impl Fn(usize) -> String) -> Self {
        CollisionSummary {
            obstacle: name(contact.index),
            t_s: contact.t,
            depth_m: contact.depth,
        }
    }
}

/// `median`, `p99` and `max` of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Percentiles {
    /// The median.
    pub median: f64,
    /// The 99th percentile (nearest rank).
    pub p99: f64,
    /// The largest.
    pub max: f64,
}

impl Percentiles {
    /// Of `xs` (zeros when empty).
    pub fn of(xs: &[f64]) -> Self {
        let mut v = xs.to_vec();
        v.sort_by(f64::total_cmp);
        let rank = |q: f64| {
            if v.is_empty() {
                return 0.0;
            }
            // The nearest rank, within [1, len].
            #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
            let r = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
            v[r - 1]
        };
        Percentiles {
            median: rank(0.5),
            p99: rank(0.99),
            max: v.last().copied().unwrap_or(0.0),
        }
    }
}

impl FlyReport {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        pretty_json(self)
    }
}
