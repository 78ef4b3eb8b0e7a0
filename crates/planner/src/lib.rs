//! Traditional APF and the improved APF method with the optimal additional control force,
//! after Chen, Luo, Mei, Yu & Su (2016), "UAV path planning using artificial potential field
//! method updated by optimal control theory", with the errata of `docs/method.md`.
//!
//! The UAV is a particle of mass `m` with state `x = [p; v]` stepped every `dt` by
//! `p(k+1) = p(k) + dt v(k) + dt^2/2 a(k)`, `v(k+1) = v(k) + dt a(k)` (eq. 5-7), where
//! `a(k) = r(p(k), v(k)) + u(k)` is the field's acceleration plus the additional control.
//!
//! * The **traditional APF** flies `u = 0`.
//! * The **improved method** chooses `u(0..n-1)` to minimise
//!   `J = alpha/2 sum |p(k+1) - p(k)|^2 + beta/2 sum |a(k)|^2` subject to `|u(k)| <= u_m` and
//!   `p(n) = p_t`, by sequential LQ problems on the field linearised along the latest
//!   trajectory, solved by [`ocp_lq`], and always rolled out on the true nonlinear field.
//!
//! The appendix theorem (bounded speed and acceleration) is [`theorem::appendix_theorem`].
//!
//! For the dead points no plan within `|u| <= u_m` can leave (docs/method.md section 10.3),
//! [`guide`] searches a global guide path through free space inflated by a clearance margin
//! and [`guided`] plans along it: the attraction follows subgoals on the guide, the terminal
//! condition is at the real target ([`guided::plan`]); [`guided::auto`] runs the improved
//! method and falls back to guided planning when it does not arrive.
//!
//! In a world that moves (obstacles with an `apf_field::Motion`), step `k` of every planner is
//! at the world time `Settings::start_time + k dt`, and [`online::Replanner`] replans over a
//! fixed window from a measured state for the closed loop (docs/method.md section 13).
//!
//! No plan that leaves the operating space ([`Settings::space`]) is returned as arrived: every
//! finished plan is checked against it ([`space`]).
//!
//! # Paths
//! Every public item has one path. The plan, its settings and its figures are at the root
//! ([`Plan`], [`Settings`], [`Status`], ...); the planners are functions of their modules
//! ([`traditional::plan`], [`improved::plan`], [`guided::plan`], [`receding::plan`]), and the
//! types only one of them uses live beside it ([`guide::GuideSettings`], [`receding::Window`],
//! [`theorem::TheoremReport`]).

pub mod guide;
pub mod guided;
pub mod improved;
mod linearise;
mod lq_outcome;
pub mod memory;
mod metrics;
mod model;
pub mod online;
pub mod receding;
mod result;
mod runaway;
mod settings;
pub mod space;
pub mod swarm;
pub mod theorem;
pub mod traditional;

pub use result::{Cost, IterationStats, LqOutcomes, Method, Metrics, Plan, Sample, Status};
pub use settings::{
    ControlBound, DEFAULT_MEMORY_BUDGET, Horizon, Linearisation, MAX_STEPS_LIMIT, Settings,
    TerminalVelocity,
};

/// Bad input to a planner (the plan cannot even start), or an internal failure.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PlanError {
    /// A setting is out of its range.
    #[error("invalid planner setting `{name}`: {reason}")]
    InvalidSetting {
        /// The setting's name.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// The start is not a valid place to plan from.
    #[error("invalid start: {0}")]
    InvalidStart(String),
    /// The LQ solver refused the settings or a problem the planner built from valid input: a
    /// defect of the planner, not bad input.
    #[error("the LQ solver refused what the planner gave it")]
    Lq(#[source] ocp_lq::LqError),
    /// The plan would need more memory than [`Settings::memory_budget`] allows
    /// ([`memory::estimate`]); raise the budget or lower `max_steps`, the horizon or `dt`'s
    /// step count.
    #[error(
        "the {method} plan would need about {} MiB ({estimate} bytes), more than the memory \
         budget of {} MiB ({budget} bytes); lower max_steps or the horizon, or raise the budget",
        estimate / (1 << 20),
        budget / (1 << 20)
    )]
    MemoryBudget {
        /// The method asked for.
        method: Method,
        /// [`memory::estimate`] for the settings and the method, bytes.
        estimate: u64,
        /// [`Settings::memory_budget`], bytes.
        budget: u64,
    },
}

/// `ceil(x)` as a step count in `1..=max`: non-finite or non-positive `x` gives 1.
pub(crate) fn ceil_steps(x: f64, max: usize) -> usize {
    if !(x.is_finite() && x > 0.0) {
        return 1;
    }
    let capped = x.ceil().min(max as f64);
    // In [1, max] after the checks above, so the conversion is exact.
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    let n = capped as usize;
    n.clamp(1, max.max(1))
}
