//! Planner settings: every field with its unit and default, validated before use.

use nalgebra::Vector3;

use crate::PlanError;

/// How the bound `|u| <= u_m` on the additional control is read (docs/method.md section 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ControlBound {
    /// The Euclidean ball `|u(k)| <= u_m`, solved to optimality and enforced on every applied
    /// `u(k)`. The appendix theorem needs this reading. Default.
    #[default]
    Ball,
    /// The box `|u_i(k)| <= u_m` for each component, solved to optimality.
    Box,
    /// The paper's eq. 49: the unconstrained LQ optimum clipped per component to `[-u_m, u_m]`.
    /// Suboptimal, and it bounds only `|u| <= sqrt(3) u_m`; kept for comparison.
    PaperClip,
}

/// The terminal condition on the velocity (docs/method.md section 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TerminalVelocity {
    /// `p(n) = p_t`, `v(n)` free: the paper. Default.
    #[default]
    Free,
    /// `p(n) = p_t` and `v(n) = 0`: arrive and hover.
    Zero,
}

/// How the field is linearised along the latest trajectory (docs/method.md sections 4 and 10.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Linearisation {
    /// The field's Jacobian plus an affine term, `r(x) ~ r(x̄) + H (x - x̄)` (iLQR-like).
    /// Converges where the paper's form oscillates. Default.
    #[default]
    Jacobian,
    /// The paper's state-dependent-coefficient form `r = H x`, `G_p = f e'/(e'e)` (eq. 19).
    Sdc,
}

/// The horizon `n` of the improved method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Horizon {
    /// Chosen by a search over `n` (see `improved` for the rule). Default.
    #[default]
    Auto,
    /// A fixed number of steps.
    Fixed(usize),
}

/// Settings shared by both methods. Units are SI.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Time step `dt`, s. Default 1.0 (the paper).
    pub dt: f64,
    /// Weight `alpha` of `sum |p(k+1) - p(k)|^2`. Default 1.0 (the paper).
    pub alpha: f64,
    /// Weight `beta` of `sum |a(k)|^2`. Default 1.0 (the paper).
    pub beta: f64,
    /// Step budget of a plan. Default 5000.
    pub max_steps: usize,
    /// Horizon `n` of the improved method. Default [`Horizon::Auto`].
    pub horizon: Horizon,
    /// The additional-control bound `u_m`, m/s^2. Default 0.1 (the paper).
    pub u_max: f64,
    /// How the bound is read. Default [`ControlBound::Ball`].
    pub control_bound: ControlBound,
    /// Speed bound `v_m` the appendix theorem is checked against, m/s. Default 30.0.
    pub v_max: f64,
    /// Acceleration bound `a_m` the appendix theorem is checked against, m/s^2. Default 10.0.
    pub a_max: f64,
    /// Initial velocity `v(0)`, m/s. Default zero.
    pub start_velocity: Vector3<f64>,
    /// The world time of the start, s: step `k` of a plan is at `start_time + k dt`, and a
    /// field with motions is evaluated with its obstacles at their poses then (the samples'
    /// `t` stay relative to the start). Must be finite. Default 0.
    pub start_time: f64,
    /// Arrival radius around the target, m. Default 1.0.
    pub arrive_tolerance: f64,
    /// The terminal condition on the velocity. Default [`TerminalVelocity::Free`].
    pub terminal_velocity: TerminalVelocity,
    /// With [`TerminalVelocity::Zero`], a plan arrives only where it is within the arrival
    /// tolerance of the target at a speed of at most this, m/s (see
    /// [`Settings::stops_at`]). Default 0.1.
    pub stop_tolerance: f64,
    /// Linearisation of the improved method. Default [`Linearisation::Jacobian`].
    pub linearisation: Linearisation,
    /// Dead-point detection window, s. Default 30.0.
    pub stuck_window_s: f64,
    /// Most re-linearisations per horizon and initial trajectory. Default 12.
    pub max_iterations: usize,
    /// The iteration stops when no planned position moves by more than this, m. Default 0.01.
    pub convergence_tolerance: f64,
    /// Whether the improved method may use a second thread for independent parts of its
    /// search (horizons of the search over `n`, initial trajectories). The plan is the same
    /// either way, bit for bit. Default `true`.
    pub parallel: bool,
    /// The most memory a plan may need, bytes ([`crate::memory::estimate`] from the settings
    /// and the method, checked before anything is allocated; a plan over it is refused with
    /// [`PlanError::MemoryBudget`]). At least 1 MiB. Default [`DEFAULT_MEMORY_BUDGET`], 2 GiB.
    pub memory_budget: u64,
}

/// The default [`Settings::memory_budget`]: 2 GiB.
pub const DEFAULT_MEMORY_BUDGET: u64 = 2 << 30;

/// The largest step budget a plan may have: `10^6` steps (a fortnight of flight at 1 s); the
/// plan's buffers grow with it.
pub const MAX_STEPS_LIMIT: usize = 1_000_000;

impl Default for Settings {
    fn default() -> Self {
        Settings {
            dt: 1.0,
            alpha: 1.0,
            beta: 1.0,
            max_steps: 5000,
            horizon: Horizon::Auto,
            u_max: 0.1,
            control_bound: ControlBound::Ball,
            v_max: 30.0,
            a_max: 10.0,
            start_velocity: Vector3::zeros(),
            start_time: 0.0,
            arrive_tolerance: 1.0,
            terminal_velocity: TerminalVelocity::Free,
            stop_tolerance: 0.1,
            linearisation: Linearisation::Jacobian,
            stuck_window_s: 30.0,
            max_iterations: 12,
            convergence_tolerance: 0.01,
            parallel: true,
            memory_budget: DEFAULT_MEMORY_BUDGET,
        }
    }
}

impl Settings {
    /// Checks every field: finite, positive where a size or a step, `max_steps >= 1`.
    ///
    /// # Errors
    /// [`PlanError::InvalidSetting`] naming the first offending field.
    pub fn validate(&self) -> Result<(), PlanError> {
        let positive = [
            ("dt", self.dt),
            ("arrive_tolerance", self.arrive_tolerance),
            ("stop_tolerance", self.stop_tolerance),
            ("stuck_window_s", self.stuck_window_s),
            ("convergence_tolerance", self.convergence_tolerance),
            ("v_max", self.v_max),
            ("a_max", self.a_max),
        ];
        for (name, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlanError::InvalidSetting {
                    name,
                    reason: format!("must be finite and > 0, got {value}"),
                });
            }
        }
        let non_negative = [
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("u_max", self.u_max),
        ];
        for (name, value) in non_negative {
            if !(value.is_finite() && value >= 0.0) {
                return Err(PlanError::InvalidSetting {
                    name,
                    reason: format!("must be finite and >= 0, got {value}"),
                });
            }
        }
        if self.alpha + self.beta <= 0.0 {
            return Err(PlanError::InvalidSetting {
                name: "beta",
                reason: "alpha and beta must not both be 0".into(),
            });
        }
        if !self.start_time.is_finite() {
            return Err(PlanError::InvalidSetting {
                name: "start_time",
                reason: format!("must be finite, got {}", self.start_time),
            });
        }
        if self.start_velocity.iter().any(|c| !c.is_finite()) {
            return Err(PlanError::InvalidSetting {
                name: "start_velocity",
                reason: "must be finite".into(),
            });
        }
        if self.max_steps == 0 || self.max_steps > MAX_STEPS_LIMIT {
            return Err(PlanError::InvalidSetting {
                name: "max_steps",
                reason: format!("must be in 1..={MAX_STEPS_LIMIT}, got {}", self.max_steps),
            });
        }
        if self.memory_budget < 1 << 20 {
            return Err(PlanError::InvalidSetting {
                name: "memory_budget",
                reason: format!(
                    "must be at least 1 MiB (1048576 bytes), got {}",
                    self.memory_budget
                ),
            });
        }
        if self.max_iterations == 0 {
            return Err(PlanError::InvalidSetting {
                name: "max_iterations",
                reason: "must be at least 1".into(),
            });
        }
        if let Horizon::Fixed(n) = self.horizon
            && (n == 0 || n > self.max_steps)
        {
            return Err(PlanError::InvalidSetting {
                name: "horizon",
                reason: format!("must be in 1..={}, got {n}", self.max_steps),
            });
        }
        Ok(())
    }

    /// `u` projected on the control bound: scaled onto the ball `|u| <= u_max`, or clamped
    /// per component for the box and the paper's clip.
    pub fn project(&self, u: Vector3<f64>) -> Vector3<f64> {
        let um = self.u_max;
        match self.control_bound {
            ControlBound::Ball => {
                let n = u.norm();
                if n > um { u * (um / n) } else { u }
            }
            ControlBound::Box | ControlBound::PaperClip => u.map(|c| c.clamp(-um, um)),
        }
    }

    /// Whether a plan at the arrival with velocity `v` meets the terminal condition on the
    /// velocity: always for [`TerminalVelocity::Free`], `|v| <= stop_tolerance` for
    /// [`TerminalVelocity::Zero`].
    pub fn stops_at(&self, v: &Vector3<f64>) -> bool {
        self.terminal_velocity == TerminalVelocity::Free || v.norm() <= self.stop_tolerance
    }

    /// The dead-point window in steps, `max(2, ceil(stuck_window_s / dt))`.
    pub fn stuck_window_steps(&self) -> usize {
        // Validated: positive and finite, so the cast is in range for any sane input.
        #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
        let w = (self.stuck_window_s / self.dt).ceil().min(1e9) as usize;
        w.max(2)
    }
}
