//! Decentralized coordination of a swarm (docs/method.md section 14.4): every UAV replans
//! online each communication period against the other UAVs' last received broadcasts, and
//! adopts a new plan only when an exact check against what the others may be flying passes.
//!
//! The pieces, none of which knows the quadrotor, threads or files:
//!
//! * an [`Intent`] is a plan as the others see it: the window plan's samples in world time,
//!   a braking tail to rest at [`DecentralizedSettings::brake`] when the window ends moving,
//!   held at its last point after; its [`Track`] and the bound `slack` on how far the
//!   flown reference (cubic Hermite through the samples, exact for the constant-acceleration
//!   steps) strays from the track's chords: `max |a| h^2 / 8` over its steps `h`;
//! * a [`Broadcast`] is what a UAV sends each period: its committed intent (the one it
//!   flies) and its new proposal, if it made one;
//! * [`delivered`]: whether a broadcast reaches a receiver, drawn from a hash of
//!   `(seed, period, sender, receiver)`, so drops do not depend on the order of the work;
//! * [`commit`]: the check before commit, with the deterministic tie-break by index;
//! * [`replan_field`]: the field one UAV replans in (the known world plus a ball along every
//!   received intent that comes near, as wide as the pair's threshold where the UAV is far
//!   from it).
//!
//! # The guarantee
//! Every UAV broadcasts each period. UAV `i` adopts its proposal `P_i` at the commit time
//! only if it heard this period's broadcast of every other UAV `j`, and `P_i` keeps the
//! pair's threshold from `j`'s committed intent `C_j` and, for `j < i`, from `j`'s proposal
//! `P_j` too; otherwise it keeps `C_i`. Then for every pair `i < j` after a commit: both
//! adopted, `P_j` was checked against `P_i` by `j`; only `i`, `P_i` against `C_j` by `i`; only
//! `j`, `P_j` against `C_i` by `j`; neither, `C_i` and `C_j` kept the threshold before. So the
//! committed intents keep their pair's threshold over all future time, by induction from
//! the UAVs holding at their starts (which keep every pair's threshold: it is below their
//! distance). The threshold is `separation + 2 m` plus both intents' slack, `m` the pair's
//! margin ([`DecentralizedSettings::pair_margin`]: `tracking_margin`, less for a pair whose
//! starts or targets are nearer than `separation + 4 tracking_margin`), so the flown centres
//! keep `separation` while each vehicle stays within its pairs' margin of its reference
//! (measured and reported by the flight).

use apf_field::{Field, FieldError, Repulsion};
use nalgebra::Vector3;

use super::priority::{Agent, agent_field};
use super::track::{SwarmError, Track, closest_approach};
use crate::Sample;
use crate::online::WindowPlan;

/// How a swarm coordinates in flight.
#[derive(Clone, Debug, PartialEq)]
pub struct DecentralizedSettings {
    /// The least distance between two UAVs' centres, m (finite, `> 0`).
    pub separation: f64,
    /// How far a vehicle may stray from its reference, m (default 1): the check keeps two
    /// references `separation + 2 tracking_margin` apart.
    pub tracking_margin: f64,
    /// The deceleration of the tails to rest, m/s^2 (default 2; finite, `> 0`).
    pub brake: f64,
    /// How much of each window plan an intent commits to before its tail to rest, s (default
    /// 5; finite, `> 0`): a short intent conflicts with fewer others, and the rest of the
    /// window is replanned before it is flown.
    pub horizon: f64,
    /// The repulsion of another UAV's ball.
    pub repulsion: Repulsion,
    /// A received intent is a ball of the replan's field only when it comes within this
    /// distance of the UAV's committed intent beyond the threshold and the repulsion's range,
    /// m (default 40): it saves work and never safety (the check before commit is against
    /// every UAV).
    pub neighbourhood: f64,
    /// The largest acceleration of an intent a UAV proposes, m/s^2 (default 4; finite, `>
    /// 0`): a window pushed harder than this (by the repulsion of a ball it starts near)
    /// asks more than the vehicle follows within its tracking margin, so it is not proposed
    /// ([`DecentralizedSettings::trackable`]).
    pub max_accel: f64,
    /// The probability that one broadcast misses one receiver, `[0, 1)` (default 0).
    pub drop_rate: f64,
    /// The seed of the drops.
    pub seed: u64,
}

impl DecentralizedSettings {
    /// The defaults at `separation`.
    pub fn new(separation: f64) -> Self {
        Self {
            separation,
            tracking_margin: 2.0,
            brake: 2.0,
            horizon: 5.0,
            repulsion: Repulsion::default(),
            neighbourhood: 40.0,
            max_accel: 4.0,
            drop_rate: 0.0,
            seed: 0,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`SwarmError::Invalid`] naming the first field out of range.
    pub fn validate(&self) -> Result<(), SwarmError> {
        let bad = |name: &str, v: f64, want: &str| {
            Err(SwarmError::Invalid(format!(
                "{name} must be {want}, got {v}"
            )))
        };
        if !(self.separation.is_finite() && self.separation > 0.0) {
            return bad("the separation", self.separation, "finite and > 0");
        }
        if !(self.tracking_margin.is_finite() && self.tracking_margin >= 0.0) {
            return bad(
                "the tracking margin",
                self.tracking_margin,
                "finite and >= 0",
            );
        }
        if !(self.brake.is_finite() && self.brake > 0.0) {
            return bad("the braking deceleration", self.brake, "finite and > 0");
        }
        if !(self.horizon.is_finite() && self.horizon > 0.0) {
            return bad("the intent's horizon", self.horizon, "finite and > 0");
        }
        if !(self.neighbourhood.is_finite() && self.neighbourhood >= 0.0) {
            return bad("the neighbourhood", self.neighbourhood, "finite and >= 0");
        }
        if !(self.max_accel.is_finite() && self.max_accel > 0.0) {
            return bad("the largest acceleration", self.max_accel, "finite and > 0");
        }
        if !(0.0..1.0).contains(&self.drop_rate) {
            return bad("the drop rate", self.drop_rate, "in [0, 1)");
        }
        Ok(())
    }

    /// The least distance two intents with slacks `a` and `b` must keep, m: `s + 2 m_t + a +
    /// b`, for a pair whose starts and targets are far apart.
    pub fn threshold(&self, a: f64, b: f64) -> f64 {
        self.separation + 2.0 * self.tracking_margin + a + b
    }

    /// Whether `intent` accelerates at most [`DecentralizedSettings::max_accel`] at every
    /// sample.
    pub fn trackable(&self, intent: &Intent) -> bool {
        intent.samples.iter().all(|s| s.a.norm() <= self.max_accel)
    }

    /// The tracking margin a pair counts on when the nearer of its starts' and its targets'
    /// distances is `floor`, m: `min(m_t, (floor - s) / 4)` (never below 0). A pair that
    /// starts or ends nearer than `s + 4 m_t` cannot keep `s + 2 m_t` there; it keeps half of
    /// its room above the separation for the vehicles' tracking and leaves the other half to
    /// move in (with the whole room the pair's starting distance would be the least it may
    /// ever keep, and no UAV of a tight ring could leave it).
    pub fn pair_margin(&self, floor: f64) -> f64 {
        let room = if floor.is_nan() {
            0.0
        } else {
            (floor - self.separation) / 4.0
        };
        self.tracking_margin.min(room.max(0.0))
    }

    /// The least distance two intents with slacks `a` and `b` of a pair with `floor` (the
    /// nearer of its starts' and targets' distances) must keep, m:
    /// `s + 2 pair_margin(floor) + a + b`. For a pair far apart at both ends it is
    /// [`DecentralizedSettings::threshold`]; it is below `floor` for a pair nearer at either
    /// end (as long as the slacks stay below `(floor - s) / 2`), so the UAVs holding at their
    /// starts keep it, and so can two UAVs at their targets.
    pub fn pair_threshold(&self, floor: f64, a: f64, b: f64) -> f64 {
        self.separation + 2.0 * self.pair_margin(floor) + a + b
    }
}

/// A plan as the swarm sees it: its samples in world time, its track and its slack.
#[derive(Clone, Debug, PartialEq)]
pub struct Intent {
    /// The world time of the first sample, s.
    pub t0: f64,
    /// The samples (times from `t0`), the braking tail included; the last at rest unless the
    /// intent is a hold.
    pub samples: Vec<Sample>,
    /// The samples' positions over world time.
    pub track: Track,
    /// How far the reference through the samples strays from the track's chords, m.
    pub slack: f64,
}

impl Intent {
    /// A UAV holding at `p` for ever.
    pub fn hold(p: Vector3<f64>, t0: f64) -> Self {
        let sample = Sample {
            k: 0,
            t: 0.0,
            p,
            v: Vector3::zeros(),
            a: Vector3::zeros(),
            u: Vector3::zeros(),
        };
        Self {
            t0,
            samples: vec![sample],
            track: Track::still(p),
            slack: 0.0,
        }
    }

    /// The intent of a window plan: its samples of the first `horizon` seconds, then a tail
    /// to rest, held after. When they come within `home.1` m of the target `home.0`, it is cut at its first sample
    /// there and the tail is the cubic from its
    /// last state to the target at rest (the shortest whole number of steps `dt` within which
    /// its acceleration stays at most `brake`, at most a minute), so the intent ends at the
    /// target; otherwise a braking tail at `brake` m/s^2 along its last velocity (sampled
    /// every `dt` and at the stop).
    ///
    /// # Errors
    /// [`SwarmError::Invalid`] for a plan without samples or with non-finite values.
    pub fn of_window(
        plan: &WindowPlan,
        horizon: f64,
        brake: f64,
        home: Option<(Vector3<f64>, f64)>,
    ) -> Result<Self, SwarmError> {
        // The first `horizon` seconds only: the rest is replanned before it is flown.
        let mut samples: Vec<Sample> = plan
            .samples
            .iter()
            .take_while(|s| s.t <= horizon + 1e-9 * horizon.max(1.0))
            .copied()
            .collect();
        if samples.is_empty() {
            samples.extend(plan.samples.first().copied());
        }
        // Cut at the first sample near the target: the approach starts there.
        if let Some((target, radius)) = home
            && let Some(k) = samples.iter().position(|s| (target - s.p).norm() <= radius)
        {
            samples.truncate(k + 1);
        }
        let Some(last) = samples.last().copied() else {
            return Err(SwarmError::Invalid("a window plan without samples".into()));
        };
        let kept = samples.len();
        let dt = plan.dt;
        let approach = home
            .filter(|(target, radius)| (target - last.p).norm() <= *radius)
            .and_then(|(target, _)| approach_tail(&last, target, brake, dt));
        if let Some(tail) = approach {
            if let Some(l) = samples.last_mut() {
                l.a = tail.first().map_or(l.a, |s| s.a);
            }
            samples.extend(tail.into_iter().skip(1));
        } else {
            samples.extend(braking_tail(&last, brake, dt));
            let a = samples
                .get(kept)
                .map(|_| -last.v.try_normalize(0.0).unwrap_or_else(Vector3::zeros) * brake);
            if let (Some(a), Some(l)) = (a, samples.get_mut(kept - 1)) {
                l.a = a;
            }
        }
        let slack = samples
            .windows(2)
            .map(|w| w[0].a.norm().max(w[1].a.norm()) * (w[1].t - w[0].t).powi(2) / 8.0)
            .fold(0.0, f64::max);
        let track = Track::new(
            samples.iter().map(|s| plan.t0 + s.t).collect(),
            samples.iter().map(|s| s.p).collect(),
        )?;
        Ok(Self {
            t0: plan.t0,
            samples,
            track,
            slack,
        })
    }

    /// The track from world time `t` on (held at its value at `t` before).
    pub fn from_time(&self, t: f64) -> Track {
        clip_from(&self.track, t)
    }
}

/// After `last` (moving), constant deceleration `brake` along its velocity to rest, sampled
/// every `dt` and at the stop; empty when `last` is at rest.
fn braking_tail(last: &Sample, brake: f64, dt: f64) -> Vec<Sample> {
    let speed = last.v.norm();
    let mut tail = Vec::new();
    if !(speed > 0.0 && brake > 0.0 && dt > 0.0) {
        return tail;
    }
    let stop = speed / brake;
    let a = -last.v / speed * brake;
    let (mut tau, mut k) = (0.0, last.k);
    while tau < stop {
        tau += dt.min(stop - tau);
        k += 1;
        let done = tau >= stop;
        tail.push(Sample {
            k,
            t: last.t + tau,
            p: last.p + last.v * tau + a * (0.5 * tau * tau),
            v: if done {
                Vector3::zeros()
            } else {
                last.v + a * tau
            },
            a: if done { Vector3::zeros() } else { a },
            u: Vector3::zeros(),
        });
    }
    tail
}

/// The cubic from `last` to `target` at rest over the fewest whole steps `dt` (at most a
/// minute) within which its acceleration, largest at the ends, stays at most `brake`; its
/// samples from `last` (included, with its acceleration) to the target. `None` when no
/// duration within a minute keeps the bound.
fn approach_tail(last: &Sample, target: Vector3<f64>, brake: f64, dt: f64) -> Option<Vec<Sample>> {
    if dt.is_nan() || dt <= 0.0 {
        return None;
    }
    let d = target - last.p;
    let v0 = last.v;
    let steps = (1..=60_000u32)
        .take_while(|&n| f64::from(n) * dt <= 60.0)
        .find(|&n| {
            let t = f64::from(n) * dt;
            let a0 = (d * 6.0 - v0 * (4.0 * t)) / (t * t);
            let a1 = (-d * 6.0 + v0 * (2.0 * t)) / (t * t);
            a0.norm() <= brake && a1.norm() <= brake
        })?;
    let t_end = f64::from(steps) * dt;
    // p(s) = p0 + v0 s + c2 s^2 + c3 s^3 with p(T) = target, p'(T) = 0.
    let c2 = (d * 3.0 - v0 * (2.0 * t_end)) / (t_end * t_end);
    let c3 = (-d * 2.0 + v0 * t_end) / (t_end * t_end * t_end);
    Some(
        (0..=steps)
            .map(|j| {
                let s = f64::from(j) * dt;
                let done = j == steps;
                Sample {
                    k: last.k + usize::try_from(j).unwrap_or(usize::MAX - last.k),
                    t: last.t + s,
                    p: if done {
                        target
                    } else {
                        last.p + v0 * s + c2 * (s * s) + c3 * (s * s * s)
                    },
                    v: if done {
                        Vector3::zeros()
                    } else {
                        v0 + c2 * (2.0 * s) + c3 * (3.0 * s * s)
                    },
                    a: if done {
                        Vector3::zeros()
                    } else {
                        c2 * 2.0 + c3 * (6.0 * s)
                    },
                    u: Vector3::zeros(),
                }
            })
            .collect(),
    )
}

/// `track` from world time `t` on: its position at `t`, then its later breakpoints.
pub fn clip_from(track: &Track, t: f64) -> Track {
    let mut times = vec![t];
    let mut points = vec![track.at(t)];
    for (&tk, p) in track.times().iter().zip(track.points()) {
        if tk > t {
            times.push(tk);
            points.push(*p);
        }
    }
    Track::new(times, points).unwrap_or_else(|_| Track::still(track.at(t)))
}

/// What one UAV broadcasts in one period.
#[derive(Clone, Debug, PartialEq)]
pub struct Broadcast {
    /// The sender's index.
    pub sender: usize,
    /// The period it was sent in.
    pub period: u64,
    /// The intent the sender flies (committed before this period's commit).
    pub committed: Intent,
    /// The sender's new proposal, if it made one.
    pub proposal: Option<Intent>,
}

/// Whether the broadcast of `sender` in `period` reaches `receiver`: a uniform number from
/// the splitmix64 hash of `(seed, period, sender, receiver)` at least `drop_rate`.
pub fn delivered(seed: u64, drop_rate: f64, period: u64, sender: usize, receiver: usize) -> bool {
    if drop_rate <= 0.0 || sender == receiver {
        return true;
    }
    let mut h = seed;
    for x in [period, sender as u64, receiver as u64] {
        h = splitmix(h ^ x.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    }
    #[allow(clippy::cast_precision_loss, reason = "53 bits of a uniform integer")]
    let u = (h >> 11) as f64 / (1u64 << 53) as f64;
    u >= drop_rate
}

fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_10EB);
    z ^ (z >> 31)
}

/// The outcome of the check before commit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// The proposal keeps every threshold: it is adopted.
    Adopt,
    /// The proposal comes within `distance` m of UAV `other`'s intent (its threshold
    /// `threshold`): the committed intent is kept.
    Conflict {
        /// The other UAV.
        other: usize,
        /// The least distance from the commit time on, m.
        distance: f64,
        /// What it had to keep, m.
        threshold: f64,
    },
    /// This period's broadcast of UAV `other` did not arrive: the committed intent is kept.
    Unheard {
        /// The UAV not heard.
        other: usize,
    },
}

/// The check before commit of UAV `i`'s `proposal` at world time `t_c` (module doc):
/// `heard[j]` is UAV `j`'s broadcast of this period as received (`None`: dropped; entry `i`
/// is not read); `floors[j]` the nearer of the pair's starts' and targets' distances (a
/// missing entry: far apart), which sets the pair's threshold
/// ([`DecentralizedSettings::pair_threshold`]).
pub fn commit(
    i: usize,
    proposal: &Intent,
    t_c: f64,
    heard: &[Option<&Broadcast>],
    floors: &[f64],
    settings: &DecentralizedSettings,
) -> Verdict {
    let mine = proposal.from_time(t_c);
    for (j, b) in heard.iter().enumerate() {
        if j == i {
            continue;
        }
        let Some(b) = b else {
            return Verdict::Unheard { other: j };
        };
        let floor = floors.get(j).copied().unwrap_or(f64::INFINITY);
        let theirs = std::iter::once(&b.committed).chain(b.proposal.iter().filter(|_| j < i));
        for other in theirs {
            let threshold = settings.pair_threshold(floor, proposal.slack, other.slack);
            let distance = closest_approach(&mine, &other.from_time(t_c)).distance;
            if distance < threshold {
                return Verdict::Conflict {
                    other: j,
                    distance,
                    threshold,
                };
            }
        }
    }
    Verdict::Adopt
}

/// How far, m, the ball of a near UAV in the replan's field stays inside the distance of
/// the replan's start from that UAV (less the replanner's margin), so that the start is
/// clear of it and each replan may come this much nearer, never nearer than the check allows.
pub const BALL_GIVE: f64 = 0.5;

/// The field UAV `i` (as `agent`) replans in at `t0` from `p0`: `known` (the world it knows)
/// plus a ball along each received intent that comes within the neighbourhood of its
/// committed intent (`received[j]`: the last broadcast received from `j`; its proposal too
/// when `j < i`).
///
/// The replanner keeps its centre `margin` (its clearance margin) outside every ball, so a
/// ball of radius `r` keeps `r + margin` from the other UAV's centre. The radius is the pair's
/// threshold without slack, `R = pair_threshold(floors[j], 0, 0)` (as far out as the check
/// asks, the margin on top), shrunk where the start is nearer: to `|p0 - q_j(t0)| - margin -`
/// [`BALL_GIVE`], but never below `R - margin`, the check's own distance (a ball of no
/// positive radius is left out; the check still guards the pair).
///
/// # Errors
/// [`FieldError`] from building the field.
#[allow(
    clippy::too_many_arguments,
    reason = "the replan's inputs, each its own"
)]
pub fn replan_field(
    known: &Field,
    agent: &Agent,
    i: usize,
    committed: &Intent,
    (t0, p0): (f64, Vector3<f64>),
    received: &[Option<&Broadcast>],
    floors: &[f64],
    margin: f64,
    settings: &DecentralizedSettings,
) -> Result<Field, FieldError> {
    let mine = committed.from_time(t0);
    let reach =
        settings.threshold(0.0, 0.0) + settings.repulsion.safety_distance + settings.neighbourhood;
    let mut balls: Vec<(f64, Track)> = Vec::new();
    for (j, b) in received.iter().enumerate() {
        let Some(b) = b.filter(|_| j != i) else {
            continue;
        };
        let full =
            settings.pair_threshold(floors.get(j).copied().unwrap_or(f64::INFINITY), 0.0, 0.0);
        let theirs = std::iter::once(&b.committed).chain(b.proposal.iter().filter(|_| j < i));
        for other in theirs {
            let track = other.from_time(t0);
            if closest_approach(&mine, &track).distance > reach {
                continue;
            }
            let near = (p0 - track.at(t0)).norm() - margin - BALL_GIVE;
            let radius = near.min(full).max(full - margin);
            if radius > 0.0 {
                balls.push((radius, track));
            }
        }
    }
    // The balls of one radius go into one field (the widest first); each other radius
    // adds its own on top.
    balls.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut field: Option<Field> = None;
    for group in balls.chunk_by(|a, b| a.0.total_cmp(&b.0).is_eq()) {
        let refs: Vec<&Track> = group.iter().map(|b| &b.1).collect();
        let scene = field.as_ref().unwrap_or(known);
        field = Some(agent_field(
            scene,
            agent,
            &refs,
            group[0].0,
            settings.repulsion,
        )?);
    }
    match field {
        Some(f) => Ok(f),
        None => agent_field(known, agent, &[], 1.0, settings.repulsion),
    }
}
