//! The time-stamped reference: the planner's samples interpolated smoothly.

use nalgebra::Vector3;

use crate::error::QuadError;

/// One sample of a plan: time, position, velocity and acceleration (world frame, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceSample {
    /// Time, s.
    pub t: f64,
    /// Position, m.
    pub position: Vector3<f64>,
    /// Velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Acceleration, m/s^2 (used by [`Interpolation::QuinticHermite`]; the cubic interpolant
    /// derives its acceleration from position and velocity).
    pub acceleration: Vector3<f64>,
}

/// The reference at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferencePoint {
    /// Position, m.
    pub position: Vector3<f64>,
    /// Velocity, m/s.
    pub velocity: Vector3<f64>,
    /// Acceleration, m/s^2.
    pub acceleration: Vector3<f64>,
}

/// How the samples are joined.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Cubic Hermite on position and velocity (C1); the acceleration is the second derivative
    /// of the cubic, so position, velocity and acceleration are consistent. On a segment of
    /// length `h`, with `s = (t - t_k) / h`:
    /// `p(s) = c0 + c1 s + c2 s^2 + c3 s^3`, `c0 = p_k`, `c1 = h v_k`,
    /// `c2 = 3 (p_{k+1} - p_k) - h (2 v_k + v_{k+1})`, `c3 = 2 (p_k - p_{k+1}) + h (v_k + v_{k+1})`.
    /// For the planner's samples (`p(k+1) = p + dt v + dt^2/2 a`, `v(k+1) = v + dt a`, eq. 5–7)
    /// the cubic is exactly the constant-acceleration motion between samples, with
    /// acceleration `a(k)`.
    #[default]
    CubicHermite,
    /// Quintic Hermite on position, velocity and acceleration (C2): the acceleration is
    /// continuous and matches every sample's.
    QuinticHermite,
}

/// A reference trajectory built from samples with strictly increasing times.
///
/// Outside `[start_time, end_time]` it holds the end position with zero velocity and
/// acceleration.
#[derive(Debug, Clone)]
pub struct Reference {
    samples: Vec<ReferenceSample>,
    /// Per segment, the polynomial coefficients `c0..c5` in `s = (t - t_k) / h_k`.
    coeffs: Vec<[Vector3<f64>; 6]>,
    interpolation: Interpolation,
}

impl Reference {
    /// Builds the interpolant.
    ///
    /// # Errors
    /// [`QuadError::TooFewSamples`] for fewer than two samples,
    /// [`QuadError::NonFiniteSample`] for a NaN or infinite value and
    /// [`QuadError::TimesNotIncreasing`] when a time does not exceed the previous one.
    pub fn new(
        samples: Vec<ReferenceSample>,
        interpolation: Interpolation,
    ) -> Result<Self, QuadError> {
        if samples.len() < 2 {
            return Err(QuadError::TooFewSamples(samples.len()));
        }
        for (index, s) in samples.iter().enumerate() {
            let fields = [
                ("t", s.t.is_finite()),
                ("position", s.position.iter().all(|v| v.is_finite())),
                ("velocity", s.velocity.iter().all(|v| v.is_finite())),
                ("acceleration", s.acceleration.iter().all(|v| v.is_finite())),
            ];
            if let Some((name, _)) = fields.iter().find(|(_, ok)| !ok) {
                return Err(QuadError::NonFiniteSample { index, name });
            }
            if index > 0 && s.t <= samples[index - 1].t {
                return Err(QuadError::TimesNotIncreasing { index, t: s.t });
            }
        }
        let coeffs = samples
            .windows(2)
            .map(|w| segment_coefficients(&w[0], &w[1], interpolation))
            .collect();
        Ok(Self {
            samples,
            coeffs,
            interpolation,
        })
    }

    /// Cubic Hermite interpolant of `samples` (see [`Interpolation::CubicHermite`]).
    ///
    /// # Errors
    /// As [`Reference::new`].
    pub fn cubic(samples: Vec<ReferenceSample>) -> Result<Self, QuadError> {
        Self::new(samples, Interpolation::CubicHermite)
    }

    /// A reference that stays at `position` from `0` to `duration` s (for step responses).
    ///
    /// # Errors
    /// [`QuadError::NonFiniteSample`] or [`QuadError::TimesNotIncreasing`] for a non-finite
    /// position or a duration that is not positive.
    pub fn constant(position: Vector3<f64>, duration: f64) -> Result<Self, QuadError> {
        let at = |t| ReferenceSample {
            t,
            position,
            velocity: Vector3::zeros(),
            acceleration: Vector3::zeros(),
        };
        Self::cubic(vec![at(0.0), at(duration)])
    }

    /// The samples it was built from.
    pub fn samples(&self) -> &[ReferenceSample] {
        &self.samples
    }

    /// The interpolation in use.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Time of the first sample, s.
    pub fn start_time(&self) -> f64 {
        self.samples[0].t
    }

    /// Time of the last sample, s.
    pub fn end_time(&self) -> f64 {
        self.samples[self.samples.len() - 1].t
    }

    /// The reference at time `t` (binary search for the segment).
    pub fn eval(&self, t: f64) -> ReferencePoint {
        let idx = self.samples.partition_point(|s| s.t <= t).saturating_sub(1);
        self.eval_segment(idx, t)
    }

    /// The reference at `t`, searching forward from `cursor` (the segment found last time,
    /// updated here): constant time per call for non-decreasing `t`.
    pub(crate) fn eval_from(&self, cursor: &mut usize, t: f64) -> ReferencePoint {
        let last = self.coeffs.len() - 1;
        if *cursor > last || self.samples[*cursor].t > t {
            *cursor = self.samples.partition_point(|s| s.t <= t).saturating_sub(1);
        }
        while *cursor < last && self.samples[*cursor + 1].t <= t {
            *cursor += 1;
        }
        self.eval_segment(*cursor, t)
    }

    fn eval_segment(&self, idx: usize, t: f64) -> ReferencePoint {
        let n = self.samples.len();
        if t < self.samples[0].t || t > self.samples[n - 1].t {
            let p = if t < self.samples[0].t {
                self.samples[0].position
            } else {
                self.samples[n - 1].position
            };
            return ReferencePoint {
                position: p,
                velocity: Vector3::zeros(),
                acceleration: Vector3::zeros(),
            };
        }
        let idx = idx.min(self.coeffs.len() - 1);
        let t0 = self.samples[idx].t;
        let h = self.samples[idx + 1].t - t0;
        let s = (t - t0) / h;
        let c = &self.coeffs[idx];
        let p = c[0] + (c[1] + (c[2] + (c[3] + (c[4] + c[5] * s) * s) * s) * s) * s;
        let dp = c[1] + (c[2] * 2.0 + (c[3] * 3.0 + (c[4] * 4.0 + c[5] * (5.0 * s)) * s) * s) * s;
        let ddp = c[2] * 2.0 + (c[3] * 6.0 + (c[4] * 12.0 + c[5] * (20.0 * s)) * s) * s;
        ReferencePoint {
            position: p,
            velocity: dp / h,
            acceleration: ddp / (h * h),
        }
    }
}

/// Coefficients `c0..c5` of the segment polynomial in `s in [0, 1]`.
fn segment_coefficients(
    a: &ReferenceSample,
    b: &ReferenceSample,
    interpolation: Interpolation,
) -> [Vector3<f64>; 6] {
    let h = b.t - a.t;
    let dp = b.position - a.position;
    let v0 = a.velocity * h;
    let v1 = b.velocity * h;
    match interpolation {
        Interpolation::CubicHermite => [
            a.position,
            v0,
            dp * 3.0 - v0 * 2.0 - v1,
            dp * -2.0 + v0 + v1,
            Vector3::zeros(),
            Vector3::zeros(),
        ],
        Interpolation::QuinticHermite => {
            let a0 = a.acceleration * (h * h);
            let a1 = b.acceleration * (h * h);
            [
                a.position,
                v0,
                a0 * 0.5,
                dp * 10.0 - v0 * 6.0 - v1 * 4.0 - a0 * 1.5 + a1 * 0.5,
                dp * -15.0 + v0 * 8.0 + v1 * 7.0 + a0 * 1.5 - a1,
                dp * 6.0 - v0 * 3.0 - v1 * 3.0 - a0 * 0.5 + a1 * 0.5,
            ]
        }
    }
}
