//! How much memory a plan needs, estimated from its settings before anything is allocated.
//!
//! The buffers of a plan grow with its step budget `max_steps` and the horizon `n` of the
//! improved method (at most `max_steps`, or the fixed horizon): per step, the samples of a
//! rollout; per stage of an LQ problem, the linearised stage, the solver's buffers and the
//! trajectories, controls and policies the iteration keeps, on each of its threads. The
//! estimate counts each of these at its largest and is an upper bound of what the planner
//! allocates (the tests check it against the lengths of the vectors one horizon allocates).
//! A plan whose estimate exceeds [`Settings::memory_budget`] is refused with
//! [`PlanError::MemoryBudget`] before it starts.

use std::mem::size_of;

use nalgebra::{Matrix3x6, Vector3, Vector6};

use crate::linearise::{Nu, Nx};
use crate::result::{Method, Sample};
use crate::{Horizon, PlanError, Settings};

/// Bytes of `ocp-lq`'s solver per stage for 6 states and 3 inputs: its Riccati, barrier,
/// interior-point and solution buffers hold 198 `f64` per stage with a box bound (6
/// constraint rows); counted as 200.
pub(crate) const SOLVER_BYTES_PER_STAGE: u64 = 200 * 8;

/// Trajectories (states, controls, accelerations, with their LQ warm starts) the improved
/// iteration keeps alive at once, at most: the initial trajectories of controls (the
/// traditional one and nine steering ones), the current trial, the line search's trial, the
/// best plan, the start of the finishing iterations and the plan the search over `n` starts
/// from.
pub(crate) const TRIALS_ALIVE: u64 = 15;

/// Threads of the improved method.
const THREADS: u64 = 2;

/// Bytes per step of a rollout of the traditional APF: its sample and the dead-point
/// window's two terms.
fn traditional_bytes_per_step() -> u64 {
    (size_of::<Sample>() + 2 * size_of::<f64>()) as u64
}

/// Bytes per stage of one trajectory of the iteration: states, controls, accelerations, the
/// controls and bound multipliers (6 a stage) of its warm start.
pub(crate) fn trial_bytes_per_stage() -> u64 {
    (size_of::<Vector6<f64>>() + 3 * size_of::<Vector3<f64>>() + 6 * size_of::<f64>()) as u64
}

/// Bytes per stage of one LQ solve on one thread: the linearised stage, the solver's buffers,
/// the policy followed (gains, offsets) and the trajectory it is linearised along.
pub(crate) fn lq_bytes_per_stage() -> u64 {
    let stage = size_of::<ocp_lq::Stage<Nx, Nu>>() as u64;
    let policy = (size_of::<Matrix3x6<f64>>() + size_of::<Vector3<f64>>()) as u64;
    let along = (size_of::<Vector6<f64>>() + size_of::<Vector3<f64>>()) as u64;
    stage + SOLVER_BYTES_PER_STAGE + 2 * policy + along
}

/// The bytes a plan with `settings` and `method` needs, at most (see the module doc).
pub fn estimate(settings: &Settings, method: Method) -> u64 {
    let steps = settings.max_steps as u64 + 1;
    let traditional = steps.saturating_mul(traditional_bytes_per_step());
    if method == Method::Traditional {
        return traditional;
    }
    let horizon = match settings.horizon {
        Horizon::Fixed(n) => n,
        Horizon::Auto => settings.max_steps,
    } as u64
        + 1;
    let per_thread = lq_bytes_per_stage().saturating_add(TRIALS_ALIVE * trial_bytes_per_stage());
    // The initial trajectories of controls run to the step budget, the iteration to the
    // horizon; a guided plan flies its legs one after the other and keeps their samples.
    let iteration = horizon.max(steps).saturating_mul(THREADS * per_thread);
    let guided = if method == Method::Guided {
        traditional
    } else {
        0
    };
    traditional.saturating_add(iteration).saturating_add(guided)
}

/// [`PlanError::MemoryBudget`] when the estimate for `settings` and `method` exceeds
/// [`Settings::memory_budget`].
pub(crate) fn check(settings: &Settings, method: Method) -> Result<(), PlanError> {
    let estimate = estimate(settings, method);
    if estimate > settings.memory_budget {
        return Err(PlanError::MemoryBudget {
            method,
            estimate,
            budget: settings.memory_budget,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn settings_that_need_gigabytes_are_refused_and_the_defaults_are_not() {
        let defaults = Settings::default();
        for method in [Method::Traditional, Method::Improved, Method::Guided] {
            assert!(check(&defaults, method).is_ok(), "{method}");
        }
        // Both measured at about 5 GB before the budget existed.
        let long_horizon = Settings {
            max_steps: 1_000_000,
            horizon: Horizon::Fixed(1_000_000),
            ..Settings::default()
        };
        let fine_step = Settings {
            dt: 1e-6,
            max_steps: 1_000_000,
            ..Settings::default()
        };
        for settings in [long_horizon, fine_step] {
            let e = check(&settings, Method::Improved).expect_err("over the budget");
            let PlanError::MemoryBudget {
                estimate, budget, ..
            } = e
            else {
                panic!("{e}");
            };
            assert!(estimate > 4 << 30, "{estimate}");
            assert_eq!(budget, crate::DEFAULT_MEMORY_BUDGET);
            let text = e.to_string();
            assert!(text.contains(&estimate.to_string()) && text.contains(&budget.to_string()));
            // A budget above the estimate lets it through.
            let raised = Settings {
                memory_budget: estimate,
                ..settings
            };
            assert!(check(&raised, Method::Improved).is_ok());
        }
    }

    #[test]
    fn a_budget_below_a_mebibyte_is_invalid() {
        let settings = Settings {
            memory_budget: 1000,
            ..Settings::default()
        };
        assert!(matches!(
            settings.validate(),
            Err(PlanError::InvalidSetting {
                name: "memory_budget",
                ..
            })
        ));
    }
}
