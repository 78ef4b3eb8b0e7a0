//! Tracks of UAVs over world time, their exact closest approach and deadlock detection
//! (docs/method.md, "Many UAVs").

use apf_field::{FieldError, Motion, Repeat};
use nalgebra::Vector3;

use crate::{Plan, PlanError};

/// A UAV's centre over world time, piecewise linear through its points, holding before the
/// first and after the last.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    times: Vec<f64>,
    points: Vec<Vector3<f64>>,
}

/// Bad input to the swarm functions.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SwarmError {
    /// A track without points, with non-finite values or times that do not increase, or a
    /// swarm setting out of range.
    #[error("invalid swarm input: {0}")]
    Invalid(String),
    /// A field for one UAV could not be built.
    #[error("the field of uav {uav} could not be built")]
    Field {
        /// The UAV's index.
        uav: usize,
        /// Why.
        #[source]
        source: FieldError,
    },
    /// A planner refused its input (not a failure to arrive: that is a plan's status).
    #[error("the plan of uav {uav} could not start")]
    Plan {
        /// The UAV's index.
        uav: usize,
        /// Why.
        #[source]
        source: PlanError,
    },
}

impl Track {
    /// A track through `(times[k], points[k])`.
    ///
    /// # Errors
    /// [`SwarmError::Invalid`] for no point, lengths that differ, a non-finite value or times
    /// that do not strictly increase.
    pub fn new(times: Vec<f64>, points: Vec<Vector3<f64>>) -> Result<Self, SwarmError> {
        if times.is_empty() || times.len() != points.len() {
            return Err(SwarmError::Invalid(format!(
                "a track needs as many times as points, at least one ({} and {})",
                times.len(),
                points.len()
            )));
        }
        if times.iter().any(|t| !t.is_finite())
            || points.iter().any(|p| !p.iter().all(|x| x.is_finite()))
        {
            return Err(SwarmError::Invalid(
                "a track's values must be finite".into(),
            ));
        }
        if times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(SwarmError::Invalid(
                "a track's times must strictly increase".into(),
            ));
        }
        Ok(Self { times, points })
    }

    /// A plan's samples at world times `start_time + t` (a sample not after the previous one
    /// is dropped), or the single point `at` when the plan has no sample.
    pub fn from_plan(plan: &Plan, start_time: f64, at: Vector3<f64>) -> Self {
        let mut times = Vec::with_capacity(plan.samples.len());
        let mut points = Vec::with_capacity(plan.samples.len());
        for s in &plan.samples {
            let t = start_time + s.t;
            if times.last().is_none_or(|&last| t > last) && t.is_finite() {
                times.push(t);
                points.push(s.p);
            }
        }
        if times.is_empty() {
            times.push(start_time);
            points.push(at);
        }
        Self { times, points }
    }

    /// A UAV that stays at `p` for ever.
    pub fn still(p: Vector3<f64>) -> Self {
        Self {
            times: vec![0.0],
            points: vec![p],
        }
    }

    /// The breakpoints' times, s.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The breakpoints' positions, m.
    pub fn points(&self) -> &[Vector3<f64>] {
        &self.points
    }

    /// The first time, s (the UAV holds at its first point before it).
    pub fn start_time(&self) -> f64 {
        self.times[0]
    }

    /// The last time, s (the UAV holds at its last point after it).
    pub fn end_time(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The position at time `t`: linear between breakpoints, held outside them.
    pub fn at(&self, t: f64) -> Vector3<f64> {
        let n = self.times.len();
        if t <= self.times[0] {
            return self.points[0];
        }
        if t >= self.times[n - 1] {
            return self.points[n - 1];
        }
        // times[k - 1] < t < times[k] for k in 1..n.
        let k = self.times.partition_point(|&x| x <= t);
        let (t0, t1) = (self.times[k - 1], self.times[k]);
        let s = (t - t0) / (t1 - t0);
        self.points[k - 1] + (self.points[k] - self.points[k - 1]) * s
    }

    /// The length of the path, m.
    pub fn length(&self) -> f64 {
        self.points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
    }

    /// The track as the motion of an obstacle placed at its first point: keyframed
    /// displacements `points[k] - points[0]` at `times[k]`, held before and after.
    ///
    /// # Errors
    /// A time beyond [`Motion::TIME_LIMIT`].
    pub fn motion(&self) -> Result<Motion, FieldError> {
        let frames: Vec<(f64, Vector3<f64>)> = self
            .times
            .iter()
            .zip(&self.points)
            .map(|(&t, p)| (t, p - self.points[0]))
            .collect();
        Motion::keyframes(&frames, Repeat::Stop)
    }
}

/// The least distance between two tracks and when.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approach {
    /// The least distance between the centres over all time, m.
    pub distance: f64,
    /// The first time it is reached, s.
    pub t: f64,
}

/// The exact closest approach of `a` and `b` over all time (module doc): `O(n_a + n_b)`.
pub fn closest_approach(a: &Track, b: &Track) -> Approach {
    // The merged breakpoints, walked with one cursor per track.
    let mut best = Approach {
        distance: f64::INFINITY,
        t: f64::NAN,
    };
    let (mut i, mut j) = (0usize, 0usize);
    let mut prev: Option<(f64, Vector3<f64>)> = None;
    loop {
        let next = match (a.times.get(i), b.times.get(j)) {
            (None, None) => break,
            (Some(&ta), None) => ta,
            (None, Some(&tb)) => tb,
            (Some(&ta), Some(&tb)) => ta.min(tb),
        };
        let r1 = a.at(next) - b.at(next);
        match prev {
            None => consider(&mut best, next, r1.norm()),
            Some((t0, r0)) => {
                let d = r1 - r0;
                let dd = d.norm_squared();
                let s = if dd > 0.0 {
                    (-r0.dot(&d) / dd).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                consider(&mut best, t0 + s * (next - t0), (r0 + d * s).norm());
            }
        }
        prev = Some((next, r1));
        while a.times.get(i).is_some_and(|&t| t <= next) {
            i += 1;
        }
        while b.times.get(j).is_some_and(|&t| t <= next) {
            j += 1;
        }
    }
    best
}

fn consider(best: &mut Approach, t: f64, distance: f64) {
    if distance < best.distance {
        *best = Approach { distance, t };
    }
}

/// The closest approach of one pair of a swarm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairApproach {
    /// The two UAVs' indices, `i < j`.
    pub pair: (usize, usize),
    /// Their closest approach.
    pub approach: Approach,
}

/// The closest approach of every pair `i < j`, in the order `(0, 1), (0, 2), .., (1, 2), ..`,
/// computed on up to `threads` threads (the result does not depend on it).
pub fn pair_approaches(tracks: &[Track], threads: usize) -> Vec<PairApproach> {
    let pairs: Vec<(usize, usize)> = (0..tracks.len())
        .flat_map(|i| (i + 1..tracks.len()).map(move |j| (i, j)))
        .collect();
    let one = |&(i, j): &(usize, usize)| PairApproach {
        pair: (i, j),
        approach: closest_approach(&tracks[i], &tracks[j]),
    };
    let threads = threads.clamp(1, 64);
    if threads == 1 || pairs.len() < 64 {
        return pairs.iter().map(one).collect();
    }
    let chunk = pairs.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let handles: Vec<_> = pairs
            .chunks(chunk)
            .map(|c| scope.spawn(move || c.iter().map(one).collect::<Vec<_>>()))
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_default())
            .collect()
    })
}

/// The pair that comes closest (the first such pair in [`pair_approaches`]' order), `None`
/// for fewer than two tracks.
pub fn min_separation(approaches: &[PairApproach]) -> Option<PairApproach> {
    approaches.iter().copied().fold(None, |best, p| match best {
        Some(b) if b.approach.distance <= p.approach.distance => Some(b),
        _ => Some(p),
    })
}

/// A UAV that makes no progress towards its target while another blocks it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Deadlock {
    /// The UAV that is blocked.
    pub uav: usize,
    /// The UAV nearest to it at the end of its track, within `near` of it.
    pub blocker: usize,
    /// The end of the blocked UAV's track, s.
    pub t: f64,
}

/// Whether UAV `uav` is in a deadlock: over the last `window` seconds of its track its
/// distance to `target` fell by less than `progress` m, it ends farther than `progress` from
/// the target, and another track comes within `near` m of its end point during that window
/// (the nearest such one is the blocker). A UAV held by the scene alone (a dead point of the
/// field, no UAV near) is no deadlock.
pub fn deadlock(
    tracks: &[Track],
    uav: usize,
    target: &Vector3<f64>,
    window: f64,
    progress: f64,
    near: f64,
) -> Option<Deadlock> {
    let own = tracks.get(uav)?;
    let t1 = own.end_time();
    let t0 = t1 - window;
    let end = own.at(t1);
    let gained = (own.at(t0) - target).norm() - (end - target).norm();
    if gained >= progress || (end - target).norm() <= progress {
        return None;
    }
    let here = Track::new(vec![t0, t1], vec![end, end]).ok()?;
    let window_track = |o: &Track| {
        // The other UAV over [t0, t1] only.
        let mut times = vec![t0];
        let mut points = vec![o.at(t0)];
        for (&t, p) in o.times.iter().zip(&o.points) {
            if t > t0 && t < t1 {
                times.push(t);
                points.push(*p);
            }
        }
        times.push(t1);
        points.push(o.at(t1));
        Track { times, points }
    };
    tracks
        .iter()
        .enumerate()
        .filter(|&(j, _)| j != uav)
        .map(|(j, o)| (j, closest_approach(&here, &window_track(o)).distance))
        .filter(|&(_, d)| d <= near)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(blocker, _)| Deadlock {
            uav,
            blocker,
            t: t1,
        })
}
