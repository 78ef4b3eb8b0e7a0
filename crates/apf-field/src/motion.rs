//! The rigid motion of an obstacle over time: where it is, how fast it moves and whether it
//! is there at time `t` (docs/method.md, "A world that moves").
//!
//! A [`Motion`] is a translation of the obstacle as it is written (its shape at rest) by a
//! displacement `d(t)`; the obstacle at time `t` is its shape moved by `d(t)`, so its nearest
//! point to `p` is the nearest point of the shape at rest to `p - d(t)`, moved back by `d(t)`.
//! Obstacles do not turn. This is the one function every user of obstacle poses calls: the
//! planner's prediction, a simulation's true poses and every clearance check.
//!
//! * [`Motion::still`]: `d(t) = 0` (a static obstacle);
//! * [`Motion::constant_velocity`]: `d(t) = w t`;
//! * [`Motion::linear`]: `d(t) = d0 + w (t - t0)` (a constant-velocity prediction from a
//!   sensed state);
//! * [`Motion::keyframes`]: `d(t)` piecewise linear through `(t_i, d_i)` with strictly
//!   increasing times; before `t_0` the obstacle holds `d_0`; after the last time it holds the
//!   last displacement ([`Repeat::Stop`]), starts again from `d_0` ([`Repeat::Loop`]: close the
//!   loop by repeating the first displacement last, or it jumps), or runs the keyframes
//!   backwards and forwards ([`Repeat::Bounce`]).
//!
//! [`Motion::with_window`] makes the obstacle exist only for `appear <= t < vanish`.

use nalgebra::Vector3;

use crate::error::{FieldError, finite, finite_vec};

/// What a keyframed motion does after its last keyframe.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Repeat {
    /// Stay at the last keyframe.
    #[default]
    Stop,
    /// Start again at the first keyframe (period `t_last - t_first`).
    Loop,
    /// Run the keyframes backwards to the first, then forwards again (period
    /// `2 (t_last - t_first)`).
    Bounce,
}

#[derive(Debug, Clone, PartialEq)]
enum Path {
    Still,
    Velocity(Vector3<f64>),
    /// `d(t) = d0 + w (t - t0)`.
    Linear {
        t0: f64,
        d0: Vector3<f64>,
        w: Vector3<f64>,
    },
    Keyframes {
        times: Vec<f64>,
        displacements: Vec<Vector3<f64>>,
        repeat: Repeat,
    },
}

/// The rigid translation of an obstacle over time and the window in which it exists.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    path: Path,
    appear: f64,
    vanish: f64,
}

impl Default for Motion {
    fn default() -> Self {
        Self::still()
    }
}

fn time(what: &'static str, t: f64) -> Result<f64, FieldError> {
    finite(what, t)?;
    if t.abs() > Motion::TIME_LIMIT {
        return Err(FieldError::OutOfRange {
            what,
            value: t,
            limit: Motion::TIME_LIMIT,
        });
    }
    Ok(t)
}

impl Motion {
    /// The largest time magnitude (s) a motion accepts: about 31.7 years.
    pub const TIME_LIMIT: f64 = 1e9;

    /// [`Motion::still`] as a constant.
    pub(crate) const STILL: Motion = Motion {
        path: Path::Still,
        appear: f64::NEG_INFINITY,
        vanish: f64::INFINITY,
    };

    /// An obstacle that never moves and always exists.
    pub fn still() -> Self {
        Self::STILL
    }

    /// Moves at the constant velocity `w` (m/s): `d(t) = w t`.
    ///
    /// # Errors
    /// A component of `w` that is not finite.
    pub fn constant_velocity(w: Vector3<f64>) -> Result<Self, FieldError> {
        finite_vec("motion velocity", &w)?;
        Ok(Self {
            path: Path::Velocity(w),
            ..Self::still()
        })
    }

    /// Moves at the constant velocity `w` (m/s) through the displacement `d0` (m) at `t0`
    /// (s): `d(t) = d0 + w (t - t0)`, the constant-velocity prediction of an obstacle sensed
    /// at `t0` with displacement `d0` and velocity `w`.
    ///
    /// # Errors
    /// A non-finite or out-of-range `t0`, or a non-finite component of `d0` or `w`.
    pub fn linear(t0: f64, d0: Vector3<f64>, w: Vector3<f64>) -> Result<Self, FieldError> {
        let t0 = time("motion reference time", t0)?;
        finite_vec("motion displacement", &d0)?;
        finite_vec("motion velocity", &w)?;
        Ok(Self {
            path: Path::Linear { t0, d0, w },
            ..Self::still()
        })
    }

    /// An obstacle that exists at no time (what a sensor that does not see it knows of it).
    pub fn absent() -> Self {
        Self {
            path: Path::Still,
            appear: f64::INFINITY,
            vanish: f64::INFINITY,
        }
    }

    /// Moves piecewise linearly through the displacements `(t_i, d_i)`, then as `repeat`
    /// says.
    ///
    /// # Errors
    /// No keyframe, a non-finite time or displacement, a time beyond [`Motion::TIME_LIMIT`], or times
    /// that do not strictly increase ([`FieldError::InvalidMotion`] naming the first offending
    /// keyframe).
    pub fn keyframes(frames: &[(f64, Vector3<f64>)], repeat: Repeat) -> Result<Self, FieldError> {
        if frames.is_empty() {
            return Err(FieldError::InvalidMotion {
                what: "motion keyframes",
                reason: "at least one keyframe is needed".into(),
            });
        }
        let mut times = Vec::with_capacity(frames.len());
        let mut displacements = Vec::with_capacity(frames.len());
        for (i, &(t, d)) in frames.iter().enumerate() {
            let t = time("keyframe time", t)?;
            if let Some(&last) = times.last()
                && t <= last
            {
                return Err(FieldError::InvalidMotion {
                    what: "motion keyframes",
                    reason: format!(
                        "the times must strictly increase: keyframe {i} is at {t} s, not after \
                         {last} s"
                    ),
                });
            }
            times.push(t);
            finite_vec("keyframe displacement", &d)?;
            displacements.push(d);
        }
        Ok(Self {
            path: Path::Keyframes {
                times,
                displacements,
                repeat,
            },
            ..Self::still()
        })
    }

    /// The same motion, the obstacle existing only for `appear <= t < vanish` (either may be
    /// absent: from always, until forever).
    ///
    /// # Errors
    /// A non-finite or out-of-range time, or `vanish <= appear`.
    pub fn with_window(
        mut self,
        appear: Option<f64>,
        vanish: Option<f64>,
    ) -> Result<Self, FieldError> {
        let a = appear.map(|t| time("appear time", t)).transpose()?;
        let v = vanish.map(|t| time("vanish time", t)).transpose()?;
        if let (Some(a), Some(v)) = (a, v)
            && v <= a
        {
            return Err(FieldError::InvalidMotion {
                what: "appear/vanish",
                reason: format!("vanish ({v} s) must be after appear ({a} s)"),
            });
        }
        self.appear = a.unwrap_or(f64::NEG_INFINITY);
        self.vanish = v.unwrap_or(f64::INFINITY);
        Ok(self)
    }

    /// Whether the obstacle never moves (it may still appear or vanish).
    pub fn is_still(&self) -> bool {
        match &self.path {
            Path::Still => true,
            Path::Velocity(w) | Path::Linear { w, .. } => *w == Vector3::zeros(),
            Path::Keyframes { displacements, .. } => {
                displacements.iter().all(|d| *d == displacements[0])
            }
        }
    }

    /// Whether the displacement is continuous in time: false only for a [`Repeat::Loop`]
    /// whose last keyframe is not its first displacement (it jumps back each period).
    pub fn is_continuous(&self) -> bool {
        match &self.path {
            Path::Keyframes {
                displacements,
                repeat: Repeat::Loop,
                ..
            } => displacements[0] == displacements[displacements.len() - 1],
            _ => true,
        }
    }

    /// Whether the obstacle exists at every time (no appear/vanish window).
    pub fn is_permanent(&self) -> bool {
        self.appear == f64::NEG_INFINITY && self.vanish == f64::INFINITY
    }

    /// Whether the obstacle is where its shape is written at every time: still, permanent
    /// and not displaced. [`crate::Field::with_motions`] keeps such an obstacle in the static
    /// broad phase; every other one is a mover ([`crate::Field::moving_obstacles`]).
    pub fn is_static(&self) -> bool {
        self.is_still() && self.is_permanent() && self.displacement(0.0) == Vector3::zeros()
    }

    /// Whether the obstacle exists at time `t`: `appear <= t < vanish`.
    pub fn present(&self, t: f64) -> bool {
        self.appear <= t && t < self.vanish
    }

    /// The time it appears (`-inf` when always there).
    pub fn appear(&self) -> f64 {
        self.appear
    }

    /// The time it vanishes (`+inf` when never).
    pub fn vanish(&self) -> f64 {
        self.vanish
    }

    /// The displacement `d(t)` (m) of the obstacle from its shape at rest.
    pub fn displacement(&self, t: f64) -> Vector3<f64> {
        self.state(t).0
    }

    /// The velocity `d'(t)` (m/s): on a keyframed path the velocity of the segment being
    /// flown at `t` (the one starting at `t` at a keyframe), zero where it holds still.
    pub fn velocity(&self, t: f64) -> Vector3<f64> {
        self.state(t).1
    }

    /// The largest speed (m/s) the obstacle ever has.
    pub fn max_speed(&self) -> f64 {
        match &self.path {
            Path::Still => 0.0,
            Path::Velocity(w) | Path::Linear { w, .. } => w.norm(),
            Path::Keyframes {
                times,
                displacements,
                ..
            } => times
                .windows(2)
                .zip(displacements.windows(2))
                .map(|(t, d)| (d[1] - d[0]).norm() / (t[1] - t[0]))
                .fold(0.0, f64::max),
        }
    }

    /// A box `(min, max)` holding the displacement `d(t)` at every `t` of `[t0, t1]` (the
    /// smallest one: the ends of every linear piece): the obstacle over the interval lies in
    /// its shape at rest moved by any displacement of that box. For `t1 - t0` at least one
    /// period of a looping or bouncing path it is the box of its keyframes, however long the
    /// interval.
    pub fn displacement_range(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>) {
        self.displacement_bounds(t0, t1)
    }

    /// `(d(t), d'(t))`.
    pub fn state(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        match &self.path {
            Path::Still => (Vector3::zeros(), Vector3::zeros()),
            Path::Velocity(w) => (w * t, *w),
            Path::Linear { t0, d0, w } => (d0 + w * (t - t0), *w),
            Path::Keyframes {
                times,
                displacements,
                repeat,
            } => keyframed(times, displacements, *repeat, t),
        }
    }
}

impl Motion {
    /// The times in the open interval `(t0, t1)` where the motion is not linear: the
    /// keyframes' times (and their repetitions) where the velocity changes or the loop jumps
    /// back, and the appear and vanish times. Sorted, without repeats. Between two
    /// consecutive kinks (and the ends) the obstacle exists throughout or not at all, and
    /// `d(t) = d(s) + d'(s) (t - s)` from the piece's start `s`.
    pub(crate) fn kinks(&self, t0: f64, t1: f64) -> Vec<f64> {
        let mut out = Vec::new();
        let inside = |t: f64| t > t0 && t < t1;
        for edge in [self.appear, self.vanish] {
            if inside(edge) {
                out.push(edge);
            }
        }
        if let Path::Keyframes { times, repeat, .. } = &self.path
            && times.len() > 1
        {
            let (first, last) = (times[0], times[times.len() - 1]);
            let span = last - first;
            match repeat {
                Repeat::Stop => out.extend(times.iter().copied().filter(|&t| inside(t))),
                Repeat::Loop | Repeat::Bounce => {
                    let period = if *repeat == Repeat::Loop {
                        span
                    } else {
                        2.0 * span
                    };
                    // The keyframe times within one period from `first`; for bouncing also
                    // their mirror images on the way back.
                    let mut phases: Vec<f64> = times.iter().map(|t| t - first).collect();
                    if *repeat == Repeat::Bounce {
                        phases.extend(times.iter().map(|t| 2.0 * span - (t - first)));
                    }
                    // Before the first keyframe the obstacle holds still.
                    if inside(first) {
                        out.push(first);
                    }
                    let start = t0.max(first);
                    let n0 = ((start - first) / period).floor();
                    let mut n = n0;
                    while first + n * period <= t1 {
                        let base = first + n * period;
                        out.extend(phases.iter().map(|ph| base + ph).filter(|&t| inside(t)));
                        n += 1.0;
                    }
                }
            }
        }
        out.sort_by(f64::total_cmp);
        out.dedup();
        out
    }

    /// The smallest box `(min, max)` holding `d(t)` for every `t` in `[t0, t1]`.
    pub(crate) fn displacement_bounds(&self, t0: f64, t1: f64) -> (Vector3<f64>, Vector3<f64>) {
        let d0 = self.displacement(t0);
        let (mut lo, mut hi) = (d0, d0);
        let mut add = |d: Vector3<f64>| {
            lo = lo.inf(&d);
            hi = hi.sup(&d);
        };
        if let Path::Keyframes {
            times,
            displacements,
            repeat,
        } = &self.path
            && *repeat != Repeat::Stop
            && t1 - t0 >= times[times.len() - 1] - times[0]
        {
            // A whole period: every keyframe is visited, and the path lies in their box.
            displacements.iter().copied().for_each(&mut add);
            add(self.displacement(t1));
            return (lo, hi);
        }
        let mut s = t0;
        for k in self.kinks(t0, t1).into_iter().chain([t1]) {
            // The end of the piece [s, k] (its limit from the left at a jump) and its start.
            let (d, w) = self.state(s);
            add(d + w * (k - s));
            add(self.displacement(k));
            s = k;
        }
        (lo, hi)
    }
}

/// The displacement and velocity of a keyframed path at `t`.
fn keyframed(
    times: &[f64],
    d: &[Vector3<f64>],
    repeat: Repeat,
    t: f64,
) -> (Vector3<f64>, Vector3<f64>) {
    let (t0, t1) = (times[0], times[times.len() - 1]);
    let span = t1 - t0;
    if t <= t0 || span <= 0.0 || !t.is_finite() {
        let first = if t.is_finite() || t < t0 {
            d[0]
        } else {
            d[d.len() - 1]
        };
        return (first, Vector3::zeros());
    }
    // Fold `t` into [t0, t1] and remember whether the fold runs backwards.
    let (local, backwards) = match repeat {
        Repeat::Stop if t >= t1 => return (d[d.len() - 1], Vector3::zeros()),
        Repeat::Stop => (t, false),
        Repeat::Loop => (t0 + (t - t0).rem_euclid(span), false),
        Repeat::Bounce => {
            let phase = (t - t0).rem_euclid(2.0 * span);
            if phase < span {
                (t0 + phase, false)
            } else {
                (t1 - (phase - span), true)
            }
        }
    };
    // The segment [times[i], times[i + 1]] holding `local` (the later one at a keyframe when
    // flying forwards, the earlier one when flying backwards).
    let i = match times.binary_search_by(|x| x.total_cmp(&local)) {
        Ok(i) if backwards => i.saturating_sub(1),
        Ok(i) => i.min(times.len() - 2),
        Err(i) => i.saturating_sub(1).min(times.len() - 2),
    };
    let dt = times[i + 1] - times[i];
    let w = (d[i + 1] - d[i]) / dt;
    let s = (local - times[i]) / dt;
    let p = d[i] + (d[i + 1] - d[i]) * s;
    (p, if backwards { -w } else { w })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asserts `|a - b| <= eps` (vectors) or `|a - b| <= eps` (numbers), default eps 1e-12.
    macro_rules! assert_relative_eq {
        ($a:expr, $b:expr) => {
            assert_relative_eq!($a, $b, epsilon = 1e-12)
        };
        ($a:expr, $b:expr, epsilon = $eps:expr) => {{
            let (a, b) = ($a, $b);
            let gap = (a - b).norm();
            assert!(gap <= $eps, "{a:?} != {b:?} (gap {gap:e})");
        }};
    }

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn square() -> Vec<(f64, Vector3<f64>)> {
        vec![
            (0.0, v(0.0, 0.0, 0.0)),
            (10.0, v(100.0, 0.0, 0.0)),
            (20.0, v(100.0, 50.0, 0.0)),
        ]
    }

    #[test]
    fn still_and_constant_velocity() {
        let m = Motion::still();
        assert!(m.is_still() && m.is_permanent() && m.present(-1e6));
        assert_eq!(m.displacement(5.0), Vector3::zeros());
        let m = Motion::constant_velocity(v(2.0, -1.0, 0.5)).unwrap();
        assert!(!m.is_still());
        assert_relative_eq!(m.displacement(4.0), v(8.0, -4.0, 2.0));
        assert_relative_eq!(m.velocity(-3.0), v(2.0, -1.0, 0.5));
        assert!((m.max_speed() - 5.25f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn keyframes_interpolate_hold_and_stop() {
        let m = Motion::keyframes(&square(), Repeat::Stop).unwrap();
        assert_relative_eq!(m.displacement(-5.0), v(0.0, 0.0, 0.0));
        assert_relative_eq!(m.velocity(-5.0), Vector3::zeros());
        assert_relative_eq!(m.displacement(2.5), v(25.0, 0.0, 0.0));
        assert_relative_eq!(m.velocity(2.5), v(10.0, 0.0, 0.0));
        // At a keyframe, the segment that starts there.
        assert_relative_eq!(m.displacement(10.0), v(100.0, 0.0, 0.0));
        assert_relative_eq!(m.velocity(10.0), v(0.0, 5.0, 0.0));
        assert_relative_eq!(m.displacement(25.0), v(100.0, 50.0, 0.0));
        assert_relative_eq!(m.velocity(25.0), Vector3::zeros());
        assert!((m.max_speed() - 10.0).abs() < 1e-12);
    }

    #[test]
    fn loop_and_bounce_repeat_with_their_periods() {
        let l = Motion::keyframes(&square(), Repeat::Loop).unwrap();
        let b = Motion::keyframes(&square(), Repeat::Bounce).unwrap();
        for t in [0.0, 3.0, 12.5, 19.0] {
            assert_relative_eq!(l.displacement(t + 20.0), l.displacement(t), epsilon = 1e-9);
            assert_relative_eq!(l.displacement(t + 60.0), l.displacement(t), epsilon = 1e-9);
            assert_relative_eq!(b.displacement(t + 40.0), b.displacement(t), epsilon = 1e-9);
            // Bouncing mirrors the forward run about the last keyframe.
            assert_relative_eq!(b.displacement(40.0 - t), b.displacement(t), epsilon = 1e-9);
        }
        assert_relative_eq!(b.velocity(35.0), -b.velocity(5.0), epsilon = 1e-12);
        assert_relative_eq!(b.velocity(25.0), v(0.0, -5.0, 0.0), epsilon = 1e-12);
    }

    #[test]
    fn velocity_is_the_derivative_of_displacement() {
        for repeat in [Repeat::Stop, Repeat::Loop, Repeat::Bounce] {
            let m = Motion::keyframes(&square(), repeat).unwrap();
            for k in 0..200 {
                let t = -3.7 + 0.31 * f64::from(k);
                let h = 1e-6;
                let fd = (m.displacement(t + h) - m.displacement(t - h)) / (2.0 * h);
                // Away from the kinks (a keyframe within h), the central difference is exact
                // to rounding.
                // Every kink (and the loop's jump) is at a multiple of 10 s.
                let phase = t.rem_euclid(10.0);
                let near_kink = phase.min(10.0 - phase) < 2.0 * h;
                if !near_kink {
                    assert_relative_eq!(fd, m.velocity(t), epsilon = 1e-5);
                }
            }
        }
    }

    #[test]
    fn window() {
        let m = Motion::still().with_window(Some(2.0), Some(5.0)).unwrap();
        assert!(!m.present(1.999) && m.present(2.0) && m.present(4.999) && !m.present(5.0));
        assert!(!m.is_permanent());
        let m = Motion::still().with_window(None, Some(5.0)).unwrap();
        assert!(m.present(-1e9) && !m.present(5.0));
        assert!(Motion::still().with_window(Some(5.0), Some(5.0)).is_err());
        assert!(Motion::still().with_window(Some(f64::NAN), None).is_err());
    }

    #[test]
    fn bad_keyframes_are_errors() {
        assert!(Motion::keyframes(&[], Repeat::Stop).is_err());
        let e = Motion::keyframes(
            &[(0.0, v(0.0, 0.0, 0.0)), (0.0, v(1.0, 0.0, 0.0))],
            Repeat::Loop,
        )
        .unwrap_err();
        assert!(e.to_string().contains("keyframe 1"), "{e}");
        assert!(Motion::keyframes(&[(f64::INFINITY, Vector3::zeros())], Repeat::Stop).is_err());
        assert!(Motion::keyframes(&[(2e9, Vector3::zeros())], Repeat::Stop).is_err());
        assert!(Motion::keyframes(&[(0.0, v(f64::NAN, 0.0, 0.0))], Repeat::Stop).is_err());
        assert!(Motion::constant_velocity(v(0.0, f64::INFINITY, 0.0)).is_err());
    }

    /// The range holds the displacement sampled every 0.01 s and is reached by it (within
    /// a step's travel) on each face, for every repeat and over a billion seconds of a loop.
    #[test]
    fn the_displacement_range_holds_every_sampled_displacement_and_is_tight() {
        let cases = [
            (
                Motion::constant_velocity(v(2.0, -1.0, 0.0)).unwrap(),
                0.0,
                30.0,
            ),
            (
                Motion::keyframes(&square(), Repeat::Stop).unwrap(),
                -5.0,
                14.0,
            ),
            (
                Motion::keyframes(&square(), Repeat::Loop).unwrap(),
                3.0,
                27.0,
            ),
            (
                Motion::keyframes(&square(), Repeat::Bounce).unwrap(),
                1.0,
                1e9,
            ),
        ];
        for (m, t0, t1) in cases {
            let (lo, hi) = m.displacement_range(t0, t1);
            let (mut seen_lo, mut seen_hi) = (m.displacement(t0), m.displacement(t0));
            let end = t1.min(t0 + 100.0);
            for k in 0..=10_000 {
                let t = t0 + (end - t0) * f64::from(k) / 10_000.0;
                let d = m.displacement(t);
                assert!(d >= lo - v(1e-9, 1e-9, 1e-9) && d <= hi + v(1e-9, 1e-9, 1e-9));
                seen_lo = seen_lo.inf(&d);
                seen_hi = seen_hi.sup(&d);
            }
            assert_relative_eq!(seen_lo, lo, epsilon = 0.2);
            assert_relative_eq!(seen_hi, hi, epsilon = 0.2);
        }
    }

    #[test]
    fn one_keyframe_holds_still() {
        let m = Motion::keyframes(&[(3.0, v(1.0, 2.0, 3.0))], Repeat::Loop).unwrap();
        assert!(m.is_still());
        assert_relative_eq!(m.displacement(100.0), v(1.0, 2.0, 3.0));
        assert_relative_eq!(m.velocity(100.0), Vector3::zeros());
    }
}
