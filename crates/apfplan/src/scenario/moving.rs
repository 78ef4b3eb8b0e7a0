//! A world that moves: the checks of an obstacle's `motion`, `appear` and `vanish`, of
//! `[sensor]` and of `[fly]` (docs/formats.md section 2), and the validated values
//! [`SensorKeys`] and [`FlyKeys`].
//!
//! An obstacle's waypoints give the path of its centre: the `center` key of a ball, cuboid or
//! cylinder, the centre of the bounding box of a convex hull, a compound or a mesh. The
//! loader turns them into displacements of the shape as written (`waypoint - centre`), which
//! is what [`apf_field::Motion`] moves; so the obstacle is where its waypoints say at every
//! time, and its written position only fixes its shape.

use apf_field::{Motion, Repeat};
use nalgebra::Vector3;

use super::context::{Ctx, v3};
use super::obstacle::bounds;
use super::raw::{RawFly, RawGround, RawMotion, RawObstacle, RawSensor, RepeatName};
use super::spans::KeyPath;
use super::{ErrorKind, MAX_COORDINATE, ScenarioError, Shape};

/// The physics rate of the quadrotor's attitude loop, Hz: a physics rate must be a whole
/// multiple of it (the loop period, 2 ms, is a whole number of physics steps).
pub const ATTITUDE_RATE_HZ: f64 = 500.0;

/// The largest physics rate, Hz.
const MAX_PHYSICS_RATE: f64 = 100_000.0;

/// The longest simulated flight, s (a day).
pub(crate) const MAX_FLY_TIME: f64 = 86_400.0;

/// The most waypoints of one motion.
const MAX_WAYPOINTS: usize = 100_000;

/// `[sensor]`: what the planner of `apfplan fly` knows of the moving obstacles at a replan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorKeys {
    /// `range`, m: a moving obstacle is seen while its surface lies within this distance of
    /// the vehicle's centre; `None` (no `[sensor]` or no `range`): every obstacle is seen.
    pub range: Option<f64>,
    /// `rate`, Hz: how often the sensor looks; `None`: at every replan. The planner uses the
    /// latest look, each seen obstacle predicted from it at its seen velocity.
    pub rate: Option<f64>,
    /// `map` (default `true`): the planner knows every obstacle that never moves and always
    /// exists wherever it is (a map); `false`: it knows only what the sensor sees, static or
    /// not.
    pub map: bool,
}

/// `[fly]`: the closed-loop simulation of `apfplan fly`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlyKeys {
    /// `replan_period`, s (default `[planner] dt`): a whole multiple of the physics step.
    pub replan_period: f64,
    /// `physics_rate`, Hz (default 500): a whole multiple of 500 Hz.
    pub physics_rate: f64,
    /// `max_time`, s: the flight ends as a timeout here (default `3 T + 30 s`, with `T` the
    /// straight line from start to target at the field's cruise speed `k_a / mu`, capped at a
    /// day).
    pub max_time: f64,
    /// `window_steps` (default 100): the planning window of each online replan, in planner
    /// steps `dt`.
    pub window_steps: usize,
}

impl FlyKeys {
    /// The physics step, s.
    pub fn physics_step(&self) -> f64 {
        1.0 / self.physics_rate
    }
}

/// `period` as a whole number of physics steps at `rate` Hz, if it is one (to `1e-9`
/// relative).
pub fn steps_of(period: f64, rate: f64) -> Option<usize> {
    let n = period * rate;
    let whole = n.round();
    if !(n.is_finite() && (1.0..=1e12).contains(&whole) && (n - whole).abs() <= 1e-9 * whole) {
        return None;
    }
    // A whole number in [1, 1e12].
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    Some(whole as usize)
}

/// The centre whose path an obstacle's waypoints give: the `center` of a ball, cuboid or
/// cylinder, the centre of the bounding box of the other kinds.
pub fn shape_centre(shape: &Shape) -> Vector3<f64> {
    match shape {
        Shape::Cuboid { center, .. }
        | Shape::Ball { center, .. }
        | Shape::Cylinder { center, .. } => *center,
        _ => {
            let (lo, hi) = bounds(shape);
            (lo + hi) / 2.0
        }
    }
}

/// An obstacle's `motion`, `appear` and `vanish` as one [`Motion`] (still and permanent
/// without them).
pub(crate) fn check_motion(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    o: &RawObstacle,
    shape: &Shape,
) -> Result<Motion, ScenarioError> {
    let mp = path.key("motion");
    let motion = match &o.motion {
        None => Motion::still(),
        Some(m) => path_of(ctx, &mp, m, shape)?,
    };
    let appear = o
        .appear
        .map(|t| fly_time(ctx, &path.key("appear"), t))
        .transpose()?;
    let vanish = o
        .vanish
        .map(|t| fly_time(ctx, &path.key("vanish"), t))
        .transpose()?;
    if let (Some(a), Some(v)) = (appear, vanish)
        && v <= a
    {
        return Err(ctx.invalid(
            &path.key("vanish"),
            format!("must be after appear = {a} s, got {v} s"),
        ));
    }
    motion
        .with_window(appear, vanish)
        .map_err(|e| ctx.invalid(path, e.to_string()))
}

/// A time of a motion: finite and within +-1e9 s.
fn fly_time(ctx: &Ctx<'_>, path: &KeyPath, t: f64) -> Result<f64, ScenarioError> {
    ctx.finite(path, t)?;
    if t.abs() > Motion::TIME_LIMIT {
        return Err(ctx.invalid(
            path,
            format!(
                "{t:e} s is beyond the bound of +-{:e} s",
                Motion::TIME_LIMIT
            ),
        ));
    }
    Ok(t)
}

/// `velocity` or `waypoints` (exactly one), with `repeat` only beside `waypoints`.
fn path_of(
    ctx: &Ctx<'_>,
    mp: &KeyPath,
    m: &RawMotion,
    shape: &Shape,
) -> Result<Motion, ScenarioError> {
    let schema = |key: &str, msg: &str| ctx.error(ErrorKind::Schema, &mp.key(key), msg);
    match (&m.velocity, &m.waypoints) {
        (Some(_), Some(_)) => Err(schema(
            "waypoints",
            "a motion is either `velocity` or `waypoints`, not both",
        )),
        (None, None) => Err(ctx.error(
            ErrorKind::Schema,
            mp,
            "a motion needs `velocity = [vx, vy, vz]` or `waypoints = [[t, x, y, z], ...]`",
        )),
        (Some(w), None) => {
            if m.repeat.is_some() {
                return Err(schema("repeat", "applies to `waypoints` only"));
            }
            let w = ctx.vec3(&mp.key("velocity"), *w)?;
            for i in 0..3 {
                ctx.within(&mp.key("velocity").index(i), w[i], 1e3, "a speed's")?;
            }
            Motion::constant_velocity(w)
                .map_err(|e| ctx.invalid(&mp.key("velocity"), e.to_string()))
        }
        (None, Some(points)) => {
            let wp = mp.key("waypoints");
            if points.is_empty() {
                return Err(ctx.invalid(&wp, "needs at least one waypoint"));
            }
            if points.len() > MAX_WAYPOINTS {
                return Err(ctx.error(
                    ErrorKind::Limit,
                    &wp,
                    format!("more than {MAX_WAYPOINTS} waypoints (the limit)"),
                ));
            }
            let centre = shape_centre(shape);
            let mut frames = Vec::with_capacity(points.len());
            for (i, p) in points.iter().enumerate() {
                let here = wp.index(i);
                let t = fly_time(ctx, &here.index(0), p[0])?;
                if let Some(&(last, _)) = frames.last()
                    && t <= last
                {
                    return Err(ctx.invalid(
                        &here.index(0),
                        format!(
                            "waypoint times must strictly increase: {t} s is not after the \
                             previous waypoint's {last} s"
                        ),
                    ));
                }
                let mut at = [0.0; 3];
                for j in 0..3 {
                    at[j] = ctx.within(
                        &here.index(j + 1),
                        ctx.finite(&here.index(j + 1), p[j + 1])?,
                        MAX_COORDINATE,
                        "the local frame's",
                    )?;
                }
                frames.push((t, v3(at) - centre));
            }
            let repeat = match m.repeat.unwrap_or(RepeatName::Stop) {
                RepeatName::Stop => Repeat::Stop,
                RepeatName::Loop => Repeat::Loop,
                RepeatName::Bounce => Repeat::Bounce,
            };
            Motion::keyframes(&frames, repeat).map_err(|e| ctx.invalid(&wp, e.to_string()))
        }
    }
}

/// The ground and the terrain do not move: a `motion` there is an error.
pub(crate) fn refuse_ground_motion(ctx: &Ctx<'_>, g: &RawGround) -> Result<(), ScenarioError> {
    if g.motion.is_some() {
        return Err(ctx.invalid(
            &KeyPath::root().key("ground").key("motion"),
            "the ground does not move: only obstacles take a `motion`",
        ));
    }
    Ok(())
}

/// `[sensor]`: `range` and `rate` finite and `> 0`.
pub(crate) fn check_sensor(
    ctx: &Ctx<'_>,
    s: Option<&RawSensor>,
) -> Result<Option<SensorKeys>, ScenarioError> {
    let Some(s) = s else { return Ok(None) };
    let sp = KeyPath::root().key("sensor");
    let range = s
        .range
        .map(|r| ctx.positive(&sp.key("range"), r))
        .transpose()?;
    let rate = s
        .rate
        .map(|r| ctx.positive(&sp.key("rate"), r))
        .transpose()?;
    Ok(Some(SensorKeys {
        range,
        rate,
        map: s.map.unwrap_or(true),
    }))
}

/// `[fly]`, and the sensor's rate against its physics rate. `dt` is `[planner] dt`,
/// `straight_s` the straight-line time from start to target at the cruise speed.
pub(crate) fn check_fly(
    ctx: &Ctx<'_>,
    f: &RawFly,
    sensor: Option<&SensorKeys>,
    dt: f64,
    straight_s: f64,
) -> Result<FlyKeys, ScenarioError> {
    let fp = KeyPath::root().key("fly");
    let rate_key = fp.key("physics_rate");
    let physics_rate = ctx.positive(&rate_key, f.physics_rate.unwrap_or(ATTITUDE_RATE_HZ))?;
    if physics_rate > MAX_PHYSICS_RATE || steps_of(physics_rate / ATTITUDE_RATE_HZ, 1.0).is_none() {
        return Err(ctx.invalid(
            &rate_key,
            format!(
                "must be a whole multiple of {ATTITUDE_RATE_HZ} Hz (the quadrotor's attitude \
                 loop), at most {MAX_PHYSICS_RATE} Hz, got {physics_rate}"
            ),
        ));
    }
    let period_key = fp.key("replan_period");
    let replan_period = ctx.positive(&period_key, f.replan_period.unwrap_or(dt))?;
    if steps_of(replan_period, physics_rate).is_none() {
        // Without the key, the period is the planner's dt: point there.
        let at = if f.replan_period.is_some() {
            period_key
        } else {
            KeyPath::root().key("planner").key("dt")
        };
        return Err(ctx.invalid(
            &at,
            format!(
                "the replan period {replan_period} s is not a whole multiple of the physics \
                 step 1/{physics_rate} s"
            ),
        ));
    }
    if let Some(rate) = sensor.and_then(|s| s.rate)
        && steps_of(1.0 / rate, physics_rate).is_none()
    {
        return Err(ctx.invalid(
            &KeyPath::root().key("sensor").key("rate"),
            format!(
                "the sensor's period 1/{rate} s is not a whole multiple of the physics step \
                 1/{physics_rate} s"
            ),
        ));
    }
    let max_time = match f.max_time {
        Some(t) => {
            let t = ctx.positive(&fp.key("max_time"), t)?;
            if t > MAX_FLY_TIME {
                return Err(ctx.invalid(
                    &fp.key("max_time"),
                    format!("at most {MAX_FLY_TIME} s (a day), got {t}"),
                ));
            }
            t
        }
        None => (3.0 * straight_s + 30.0).min(MAX_FLY_TIME),
    };
    let window_steps = match f.window_steps {
        Some(n) => ctx.count(&fp.key("window_steps"), n, 1)?,
        None => 100,
    };
    if window_steps > planner::MAX_STEPS_LIMIT {
        return Err(ctx.invalid(
            &fp.key("window_steps"),
            format!("at most {}, got {window_steps}", planner::MAX_STEPS_LIMIT),
        ));
    }
    Ok(FlyKeys {
        replan_period,
        physics_rate,
        max_time,
        window_steps,
    })
}
