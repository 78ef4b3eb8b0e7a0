//! One LQ problem of the iteration: the field linearised along a trajectory, solved by
//! `ocp-lq` (warm-started, with the elastic fallback), and its affine policy.

use std::time::Instant;

use nalgebra::{Vector3, Vector6};
use ocp_lq::{Problem, Solution, Status};

use super::engine::Engine;
use super::horizon::resample3;
use super::{ELASTIC_MAX_ITERATIONS, ELASTIC_WEIGHT};
use crate::TerminalVelocity;
use crate::linearise::{self, Nu, Nx};
use crate::lq_outcome::{self, Verdict};

/// The affine policy of an LQ solution.
pub(super) struct LqPolicy {
    /// Feedback gains `K(k)`.
    pub(super) gains: Vec<nalgebra::Matrix3x6<f64>>,
    /// Feed-forward terms `k(k)`.
    pub(super) offsets: Vec<Vector3<f64>>,
    /// The solution's inputs and multipliers.
    pub(super) start: LqStart,
}

/// The inputs and multipliers of an LQ solution: the warm start of the interior point in the
/// next solve of a nearby problem (the next re-linearisation, a neighbouring horizon).
#[derive(Clone, Default)]
pub(super) struct LqStart {
    /// The inputs `u(0..n)`.
    pub(super) u: Vec<Vector3<f64>>,
    /// Multipliers of the bound, `m` per stage (as `Solution::input_multipliers`).
    pub(super) z: Vec<f64>,
    /// The terminal multiplier.
    pub(super) nu: Vec<f64>,
}

impl LqStart {
    /// Resampled from its horizon to `n` stages (the nearest earlier stage, as [`resample3`]).
    pub(super) fn resampled(&self, n: usize) -> LqStart {
        let n0 = self.u.len();
        if n0 == 0 || n == n0 {
            return self.clone();
        }
        let m = self.z.len() / n0;
        let at = |k: usize| (k * n0 / n).min(n0 - 1);
        LqStart {
            u: resample3(&self.u, n),
            z: (0..n)
                .flat_map(|k| self.z[at(k) * m..(at(k) + 1) * m].iter().copied())
                .collect(),
            nu: self.nu.clone(),
        }
    }
}

/// The policy, inputs and multipliers of a solution.
fn policy(sol: &ocp_lq::Solution<Nx, Nu>) -> LqPolicy {
    LqPolicy {
        gains: sol.gains.clone(),
        offsets: sol.offsets.clone(),
        start: LqStart {
            u: sol.u.clone(),
            z: sol.input_multipliers.clone(),
            nu: sol.terminal_multiplier.as_slice().to_vec(),
        },
    }
}

impl Engine<'_, '_> {
    /// Linearises along `xbar` and solves the LQ problem, acting on its outcome as
    /// [`lq_outcome::verdict`] says: the policy of a solution worth following, else the
    /// policy of the elastic problem if that one is worth following, else `None` (a
    /// broken-down, infeasible or refused solve has no policy to roll out). Every solve is
    /// counted in [`crate::IterationStats::lq_outcomes`].
    pub(super) fn solve_lq(
        &mut self,
        xbar: &[Vector6<f64>],
        n: usize,
        warm: Option<&LqStart>,
    ) -> Option<LqPolicy> {
        let settings = self.settings;
        let t0 = Instant::now();
        let stages = linearise::stages_along(self.model, &xbar[..n], settings);
        self.stats.field_evaluations += n;
        self.stats.field_time_ms += t0.elapsed().as_secs_f64() * 1e3;
        let zero_v = settings.terminal_velocity == TerminalVelocity::Zero;
        let input_constraint = linearise::input_constraint(settings);
        let mut problem = Problem {
            horizon: n,
            x0: self.x0,
            stages,
            terminal: linearise::terminal_equality(zero_v),
            input_constraint,
        };
        let t1 = Instant::now();
        self.stats.lq_solves += 1;
        let mut result = match warm.filter(|w| w.u.len() == n) {
            Some(w) => {
                let start = ocp_lq::WarmStart {
                    u: &w.u,
                    input_multipliers: &w.z,
                    terminal_multiplier: &w.nu,
                };
                // The warm run's own end: one out of iterations is followed as a cold run's
                // would be; only a breakdown or a refusal is worth a cold start.
                let warm_end = self.solver.solve_warm_once(&problem, &start);
                if matches!(
                    warm_end,
                    Err(_)
                        | Ok(Solution {
                            status: Status::NumericalError,
                            ..
                        })
                ) {
                    self.solver.solve(&problem)
                } else {
                    Ok(self.solver.solution())
                }
            }
            None => self.solver.solve(&problem),
        };
        let outcome = result.as_ref().map(|s| s.status);
        self.stats.lq_outcomes.count(outcome);
        let mut verdict = lq_outcome::verdict(outcome, true);
        let mut exact_settings = None;
        if verdict == Verdict::Relax {
            problem.terminal = linearise::terminal_penalty(zero_v, ELASTIC_WEIGHT);
            self.stats.lq_solves += 1;
            let settings = *self.solver.settings();
            self.set_lq_max_iterations(ELASTIC_MAX_ITERATIONS);
            exact_settings = Some(settings);
            result = self.solver.solve(&problem);
            let outcome = result.as_ref().map(|s| s.status);
            self.stats.lq_outcomes.count(outcome);
            verdict = lq_outcome::verdict(outcome, false);
        }
        let followed = match (verdict, result) {
            (Verdict::Follow, Ok(solution)) => Some(policy(solution)),
            _ => None,
        };
        if let Some(settings) = exact_settings {
            self.set_lq_max_iterations(settings.max_iterations);
        }
        self.stats.lq_time_ms += t1.elapsed().as_secs_f64() * 1e3;
        followed
    }
}

#[cfg(test)]
mod tests {
    use std::mem::size_of;

    use apf_field::{Field, FieldParams};
    use nalgebra::Matrix3x6;

    use super::*;
    use crate::improved::LQ_MAX_ITERATIONS;
    use crate::memory::{TRIALS_ALIVE, lq_bytes_per_stage, trial_bytes_per_stage};
    use crate::model::Model;
    use crate::{Horizon, Settings};

    /// A field without obstacles, the target 100 m ahead.
    fn free_field() -> Field {
        Field::new(
            FieldParams::default(),
            Vector3::new(100.0, 0.0, 0.0),
            Vec::new(),
            None,
        )
        .expect("valid field")
    }

    #[test]
    fn a_refused_problem_is_relaxed_once_then_stops_and_both_solves_are_counted() {
        let field = free_field();
        let settings = Settings::default();
        let model = Model::new(&field, &settings).expect("valid settings");
        let mut engine = Engine::new(&model, &settings, Vector3::zeros()).expect("valid");
        let n = 10;
        // A trajectory through NaN: the linearised stages are not finite, which `ocp-lq`
        // refuses (`LqError::NonFinite`), on the exact problem and on the elastic one.
        let mut xbar = vec![Vector6::zeros(); n + 1];
        xbar[3] = Vector6::repeat(f64::NAN);
        assert!(engine.solve_lq(&xbar, n, None).is_none());
        let counted = engine.stats.lq_outcomes;
        assert_eq!(counted.error, 2, "{counted:?}");
        assert_eq!(counted.total(), 2);
        assert_eq!(engine.stats.lq_solves, 2);
        // A finite trajectory is solved and followed, and counted as such.
        let xbar = vec![Vector6::zeros(); n + 1];
        let followed = engine.solve_lq(&xbar, n, None).expect("a policy to follow");
        assert_eq!(followed.gains.len(), n);
        assert_eq!(engine.stats.lq_outcomes.total(), engine.stats.lq_solves);
        assert_eq!(engine.stats.lq_outcomes.error, 2);
    }
    #[test]
    fn an_elastic_solve_stops_at_its_own_limit_and_the_exact_limit_comes_back_after_it() {
        let field = free_field();
        let settings = Settings::default();
        let model = Model::new(&field, &settings).expect("valid settings");
        let start = Vector3::new(-900.0, 0.0, 0.0);
        let mut engine = Engine::new(&model, &settings, start).expect("valid");
        // A horizon far too short for the distance: the terminal equality cannot hold with
        // the bound (proven infeasible), and the elastic problem is solved instead.
        let n = 40;
        let xbar = vec![engine.x0; n + 1];
        let followed = engine.solve_lq(&xbar, n, None);
        let counted = engine.stats.lq_outcomes;
        assert_eq!(counted.infeasible, 1, "{counted:?}");
        assert_eq!(engine.stats.lq_solves, 2);
        // Cold against a 900 m terminal error the interior point is still far from the
        // optimum at the elastic limit (the exact limit is twice it), and that policy is
        // followed.
        let elastic = engine.solver.solution();
        assert_eq!(elastic.status, ocp_lq::Status::MaxIterations);
        assert_eq!(elastic.iterations, ELASTIC_MAX_ITERATIONS);
        assert_eq!(counted.max_iterations, 1, "{counted:?}");
        assert!(followed.is_some());
        assert_eq!(engine.solver.settings().max_iterations, LQ_MAX_ITERATIONS);
    }

    /// Stated factor: the estimate per stage and thread is at most this many times the bytes
    /// of the vectors one horizon's solve and rollout visibly allocate (the solver's internal
    /// buffers and the other trials kept alive are the rest).
    const FACTOR: u64 = 4;

    #[test]
    fn the_estimate_bounds_the_vectors_of_one_horizon_within_a_factor() {
        let field = free_field();
        for n in [50, 400] {
            let settings = Settings {
                horizon: Horizon::Fixed(n),
                max_steps: n,
                parallel: false,
                ..Settings::default()
            };
            let model = Model::new(&field, &settings).expect("valid settings");
            let mut engine = Engine::new(&model, &settings, Vector3::zeros()).expect("valid");
            let xbar = vec![Vector6::zeros(); n + 1];
            let ubar = vec![Vector3::zeros(); n];
            let policy = engine.solve_lq(&xbar, n, None).expect("solved");
            let trial = engine.rollout(&policy, &xbar, &ubar, 1.0);
            let sol = engine.solver.solution();
            let bytes = |len: usize, size: usize| (len * size) as u64;
            let stages = bytes(n, size_of::<ocp_lq::Stage<Nx, Nu>>());
            let solution = bytes(sol.x.len(), size_of::<Vector6<f64>>())
                + bytes(sol.u.len() + sol.offsets.len(), size_of::<Vector3<f64>>())
                + bytes(sol.gains.len(), size_of::<Matrix3x6<f64>>())
                + bytes(sol.input_multipliers.len(), size_of::<f64>());
            let followed = bytes(policy.gains.len(), size_of::<Matrix3x6<f64>>())
                + bytes(
                    policy.offsets.len() + policy.start.u.len(),
                    size_of::<Vector3<f64>>(),
                )
                + bytes(policy.start.z.len(), size_of::<f64>());
            let rolled = bytes(trial.x.len() + xbar.len(), size_of::<Vector6<f64>>())
                + bytes(
                    trial.u.len() + trial.a.len() + ubar.len(),
                    size_of::<Vector3<f64>>(),
                );
            let measured = stages + solution + followed + rolled;
            let estimate = (n as u64 + 1) * (lq_bytes_per_stage() + trial_bytes_per_stage());
            let per_thread =
                (n as u64 + 1) * (lq_bytes_per_stage() + TRIALS_ALIVE * trial_bytes_per_stage());
            assert!(measured <= estimate, "n = {n}: {measured} > {estimate}");
            assert!(
                per_thread <= FACTOR * measured,
                "n = {n}: {per_thread} vs {measured}"
            );
        }
    }
}
