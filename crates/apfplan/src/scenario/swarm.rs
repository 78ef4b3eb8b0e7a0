//! Many UAVs in one airspace: the `[[uav]]` tables and `[swarm]` (docs/formats.md section 2),
//! their checks, and the validated [`SwarmKeys`].
//!
//! A scenario is one UAV (`[mission]`) or a swarm (`[[uav]]` tables, at least one), never
//! both. For a swarm, [`super::Scenario::mission`] is the first UAV's mission (so every
//! single-UAV command still has one), and [`super::Scenario::swarm`] holds every UAV.
//!
//! Checked here, each error naming the file, the key, the line and column and both UAVs
//! where two are involved: a name usable as a folder and given once; each UAV's mission as
//! `[mission]` is checked; a start time in `[0, 1e9]` s; the vehicle overrides; no two starts
//! and no two targets closer than the separation (every UAV holds at its start before its
//! start time and at its target after arrival, so such a pair would always violate it);
//! `separation` at least the sum of the two largest radii; `order` naming each UAV at most
//! once. A UAV starting or ending inside an obstacle is refused when the field is built
//! ([`check_points`]).

use apf_field::{Field, Motion};
use serde::Deserialize;

use super::context::Ctx;
use super::raw::{RawMission, RawScenario, TerminalVelocityName, one};
use super::spans::KeyPath;
use super::validate::{Checked, check_mission, is_usable_name};
use super::{ErrorKind, FieldDefaults, Mission, Repulsion, ScenarioError, Space, Vehicle};

/// The most UAVs a scenario may hold.
pub const MAX_UAVS: usize = 4096;

/// `[[uav]]`: one UAV of a swarm.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUav {
    pub name: String,
    pub start: [f64; 3],
    pub target: [f64; 3],
    #[serde(default)]
    pub start_time: f64,
    #[serde(default)]
    pub start_velocity: [f64; 3],
    #[serde(default = "one")]
    pub arrive_tolerance: f64,
    #[serde(default)]
    pub terminal_velocity: TerminalVelocityName,
    #[serde(default)]
    pub vehicle: Option<RawUavVehicle>,
}

impl RawUav {
    /// Its mission keys, as a `[mission]` table would give them.
    fn mission(&self) -> RawMission {
        RawMission {
            start: self.start,
            target: self.target,
            start_velocity: self.start_velocity,
            arrive_tolerance: self.arrive_tolerance,
            terminal_velocity: self.terminal_velocity,
        }
    }
}

/// `[uav.vehicle]`: what one UAV changes of `[vehicle]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawUavVehicle {
    pub mass: Option<f64>,
    pub u_max: Option<f64>,
    pub radius: Option<f64>,
}

/// `[swarm]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSwarm {
    pub separation: Option<f64>,
    #[serde(default)]
    pub coordination: CoordinationName,
    pub order: Option<Vec<String>>,
    pub epsilon: Option<f64>,
    pub decay: Option<f64>,
    pub safety_distance: Option<f64>,
    pub period: Option<f64>,
    pub latency: Option<f64>,
    pub drop_rate: Option<f64>,
    pub seed: Option<u64>,
}

/// `coordination = "priority" | "decentralized"`.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum CoordinationName {
    #[default]
    Priority,
    Decentralized,
}

/// How the UAVs of a swarm deconflict.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Coordination {
    /// One after the other, each against the earlier ones' plans as known moving obstacles
    /// (offline, `apfplan plan`).
    Priority,
    /// Every UAV replans online against the others' last broadcast plans (`apfplan fly`).
    Decentralized,
}

impl Coordination {
    /// The name as written in the file.
    pub fn as_str(self) -> &'static str {
        match self {
            Coordination::Priority => "priority",
            Coordination::Decentralized => "decentralized",
        }
    }
}

/// One validated `[[uav]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Uav {
    /// `name`: unique in the swarm, usable as a folder name (`out/<scenario>/<uav>/`).
    pub name: String,
    /// `start`, `target`, `start_velocity`, `arrive_tolerance`, `terminal_velocity`.
    pub mission: Mission,
    /// `start_time`, s (default 0): the UAV holds at its start until then.
    pub start_time: f64,
    /// `[vehicle]` with this UAV's `[uav.vehicle]` overrides (mass, `u_max`, radius).
    pub vehicle: Vehicle,
}

/// The validated swarm: every UAV and `[swarm]`.
#[derive(Clone, Debug, PartialEq)]
pub struct SwarmKeys {
    /// The UAVs in file order.
    pub uavs: Vec<Uav>,
    /// `separation`, m: the least distance between any two UAVs' centres at any time
    /// (default `2 r + 1` with `r` the largest radius).
    pub separation: f64,
    /// `coordination` (default `"priority"`).
    pub coordination: Coordination,
    /// `order`: indices into `uavs` of the UAVs planned first, in that order (the rest follow
    /// by the default rule, longest straight line first); empty without the key.
    pub order: Vec<usize>,
    /// The repulsion of one UAV on another: `epsilon`, `decay`, `safety_distance` (defaults:
    /// `[field]`'s, so a UAV turns away from another as early as from an obstacle).
    pub repulsion: Repulsion,
    /// The communication of decentralized coordination (read for either coordination, so
    /// that `fly --coordination decentralized` flies a priority scene).
    pub comms: Comms,
}

/// `period`, `latency`, `drop_rate`, `seed` of `[swarm]`, and the flight's time limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Comms {
    /// `period`, s: every UAV replans and broadcasts once a period (default `[fly]
    /// replan_period`); a whole multiple of the physics step.
    pub period: f64,
    /// `latency`, s (default 0): a broadcast is received, and the proposals it carries
    /// committed or not, this long after it is sent; `>= 0`, below the period, a whole number
    /// of physics steps.
    pub latency: f64,
    /// `drop_rate` (default 0): the probability that one broadcast misses one receiver, in
    /// `[0, 1)`.
    pub drop_rate: f64,
    /// `seed` (default 0): the seed of the drops.
    pub seed: u64,
    /// The flight's time limit, s: `[fly] max_time` when given, else the latest of the UAVs'
    /// start time plus four times its straight-line time at the cruise speed plus 60 s, plus
    /// one period per UAV.
    pub max_time: f64,
}

/// The table the mission comes from: `[mission]`, or the first `[[uav]]` of a swarm, with the
/// key path its errors point at.
pub(crate) fn mission_source(
    ctx: &Ctx<'_>,
    raw: &RawScenario,
) -> Result<(KeyPath, RawMission), ScenarioError> {
    let root = KeyPath::root();
    match (&raw.mission, raw.uav.first()) {
        (Some(_), Some(_)) => Err(ctx.error(
            ErrorKind::Schema,
            &root.key("uav").index(0),
            "a scenario is one UAV (`[mission]`) or a swarm (`[[uav]]` tables), not both",
        )),
        (Some(m), None) => Ok((root.key("mission"), m.clone())),
        (None, Some(u)) => Ok((root.key("uav").index(0), u.mission())),
        (None, None) => Err(ctx.error(
            ErrorKind::Schema,
            &root,
            "missing field `mission` (or `[[uav]]` tables for a swarm)",
        )),
    }
}

/// `[[uav]]` and `[swarm]`: `None` for a one-UAV scenario.
pub(crate) fn check_swarm(
    ctx: &Ctx<'_>,
    raw: &RawScenario,
    space: &Space,
    vehicle: &Vehicle,
    field: &FieldDefaults,
) -> Result<Option<SwarmKeys>, ScenarioError> {
    let root = KeyPath::root();
    let sp = root.key("swarm");
    if raw.uav.is_empty() {
        if raw.swarm.is_some() {
            return Err(ctx.error(
                ErrorKind::Schema,
                &sp,
                "`[swarm]` needs `[[uav]]` tables (a one-UAV scenario has `[mission]`)",
            ));
        }
        return Ok(None);
    }
    if raw.uav.len() > MAX_UAVS {
        return Err(ctx.error(
            ErrorKind::Limit,
            &root.key("uav").index(MAX_UAVS),
            format!("more than {MAX_UAVS} UAVs (the limit)"),
        ));
    }
    let mut uavs: Vec<Uav> = Vec::with_capacity(raw.uav.len());
    for (i, u) in raw.uav.iter().enumerate() {
        let up = root.key("uav").index(i);
        uavs.push(check_uav(ctx, &up, u, &uavs, space, vehicle)?);
    }
    let rs = raw.swarm.as_ref();
    let mut radii: Vec<f64> = uavs.iter().map(|u| u.vehicle.radius).collect();
    radii.sort_by(|a, b| b.total_cmp(a));
    let touching = radii[0] + radii.get(1).copied().unwrap_or(radii[0]);
    let separation = match rs.and_then(|s| s.separation) {
        Some(d) => {
            let d = ctx.positive(&sp.key("separation"), d)?;
            if d < touching {
                return Err(ctx.invalid(
                    &sp.key("separation"),
                    format!(
                        "{d} m is less than the two largest radii together ({touching} m): two \
                         UAVs could touch while separated"
                    ),
                ));
            }
            d
        }
        None => 2.0 * radii[0] + 1.0,
    };
    check_pairs(ctx, &uavs, separation, "start", |m| m.start)?;
    check_pairs(ctx, &uavs, separation, "target", |m| m.target)?;
    let order = match rs.and_then(|s| s.order.as_ref()) {
        None => Vec::new(),
        Some(names) => check_order(ctx, &sp.key("order"), names, &uavs)?,
    };
    let defaults = field.repulsion;
    let repulsion = match rs {
        None => defaults,
        Some(s) => {
            super::validate::repulsion(ctx, &sp, s.epsilon, s.decay, s.safety_distance, &defaults)?
        }
    };
    Ok(Some(SwarmKeys {
        uavs,
        separation,
        coordination: match rs.map(|s| s.coordination).unwrap_or_default() {
            CoordinationName::Priority => Coordination::Priority,
            CoordinationName::Decentralized => Coordination::Decentralized,
        },
        order,
        repulsion,
        comms: Comms {
            period: 0.0,
            latency: 0.0,
            drop_rate: 0.0,
            seed: 0,
            max_time: 0.0,
        },
    }))
}

/// `period`, `latency`, `drop_rate` and `seed` of `[swarm]` against the flight's `[fly]`
/// keys (the physics step, the replan period, `max_time`); `cruise` is the cruise speed, m/s.
pub(crate) fn check_comms(
    ctx: &Ctx<'_>,
    raw: &RawScenario,
    swarm: Option<SwarmKeys>,
    fly: &super::FlyKeys,
    cruise: f64,
) -> Result<Option<SwarmKeys>, ScenarioError> {
    let Some(mut swarm) = swarm else {
        return Ok(None);
    };
    let sp = KeyPath::root().key("swarm");
    let rs = raw.swarm.as_ref();
    let rate = fly.physics_rate;
    let period = match rs.and_then(|s| s.period) {
        Some(p) => {
            let p = ctx.positive(&sp.key("period"), p)?;
            if super::steps_of(p, rate).is_none() {
                return Err(ctx.invalid(
                    &sp.key("period"),
                    format!(
                        "the period {p} s is not a whole multiple of the physics step 1/{rate} s"
                    ),
                ));
            }
            p
        }
        None => fly.replan_period,
    };
    let latency = ctx.non_negative(
        &sp.key("latency"),
        rs.and_then(|s| s.latency).unwrap_or(0.0),
    )?;
    if latency >= period || (latency > 0.0 && super::steps_of(latency, rate).is_none()) {
        return Err(ctx.invalid(
            &sp.key("latency"),
            format!(
                "the latency {latency} s must be below the period {period} s and a whole \
                 number of physics steps 1/{rate} s (a broadcast is answered within its period)"
            ),
        ));
    }
    let drop_rate = rs.and_then(|s| s.drop_rate).unwrap_or(0.0);
    if !(0.0..1.0).contains(&drop_rate) {
        return Err(ctx.invalid(
            &sp.key("drop_rate"),
            format!("must be in [0, 1) (the probability of a missed broadcast), got {drop_rate}"),
        ));
    }
    let max_time = if raw.fly.max_time.is_some() {
        fly.max_time
    } else {
        let n = swarm.uavs.len() as f64;
        let latest = swarm
            .uavs
            .iter()
            .map(|u| {
                let straight = if cruise > 0.0 {
                    (u.mission.target - u.mission.start).norm() / cruise
                } else {
                    0.0
                };
                u.start_time + 4.0 * straight + 60.0
            })
            .fold(0.0, f64::max);
        (latest + n * period).min(super::moving::MAX_FLY_TIME)
    };
    swarm.comms = Comms {
        period,
        latency,
        drop_rate,
        seed: rs.and_then(|s| s.seed).unwrap_or(0),
        max_time,
    };
    Ok(Some(swarm))
}

/// One `[[uav]]` at `up`; `earlier` are the UAVs before it (for the duplicate name).
fn check_uav(
    ctx: &Ctx<'_>,
    up: &KeyPath,
    u: &RawUav,
    earlier: &[Uav],
    space: &Space,
    vehicle: &Vehicle,
) -> Result<Uav, ScenarioError> {
    let np = up.key("name");
    if !is_usable_name(&u.name) {
        return Err(ctx.invalid(
            &np,
            format!(
                "`{}` is not a usable name: 1 to 100 of the characters A-Z a-z 0-9 - _ . (it \
                 names the UAV's output folder)",
                u.name
            ),
        ));
    }
    if u.name == "swarm" {
        return Err(ctx.invalid(
            &np,
            "`swarm` names the folder of the swarm's own files: choose another name",
        ));
    }
    if let Some(j) = earlier.iter().position(|e| e.name == u.name) {
        return Err(ctx.invalid(
            &np,
            format!("the name `{}` is taken already by uav[{j}]", u.name),
        ));
    }
    let mission = check_mission(ctx, up, &u.mission(), space)?;
    let tp = up.key("start_time");
    let start_time = ctx.non_negative(&tp, u.start_time)?;
    if start_time > Motion::TIME_LIMIT {
        return Err(ctx.invalid(
            &tp,
            format!(
                "{start_time:e} s is beyond the bound of {:e} s",
                Motion::TIME_LIMIT
            ),
        ));
    }
    let mut v = *vehicle;
    if let Some(o) = &u.vehicle {
        let vp = up.key("vehicle");
        if let Some(m) = o.mass {
            v.mass = ctx.positive(&vp.key("mass"), m)?;
        }
        if let Some(m) = o.u_max {
            v.u_max = ctx.non_negative(&vp.key("u_max"), m)?;
        }
        if let Some(r) = o.radius {
            v.radius = ctx.positive(&vp.key("radius"), r)?;
        }
    }
    Ok(Uav {
        name: u.name.clone(),
        mission,
        start_time,
        vehicle: v,
    })
}

/// No two UAVs' `what` points (`start` or `target`, from `at`) closer than `separation`: the
/// error is at the later one and names both.
fn check_pairs(
    ctx: &Ctx<'_>,
    uavs: &[Uav],
    separation: f64,
    what: &str,
    at: impl Fn(&Mission) -> nalgebra::Vector3<f64>,
) -> Result<(), ScenarioError> {
    for (j, b) in uavs.iter().enumerate() {
        for (i, a) in uavs[..j].iter().enumerate() {
            let d = (at(&a.mission) - at(&b.mission)).norm();
            if d < separation {
                return Err(ctx.invalid(
                    &KeyPath::root().key("uav").index(j).key(what),
                    format!(
                        "the {what} of uav `{}` is {d:.3} m from the {what} of uav `{}` \
                         (uav[{i}]), closer than the separation {separation} m",
                        b.name, a.name
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// `order`: each name a UAV's, at most once.
fn check_order(
    ctx: &Ctx<'_>,
    op: &KeyPath,
    names: &[String],
    uavs: &[Uav],
) -> Result<Vec<usize>, ScenarioError> {
    let mut order: Vec<usize> = Vec::with_capacity(names.len());
    for (k, n) in names.iter().enumerate() {
        let Some(i) = uavs.iter().position(|u| &u.name == n) else {
            return Err(ctx.invalid(&op.index(k), format!("no UAV is named `{n}`")));
        };
        if let Some(first) = order.iter().position(|&o| o == i) {
            return Err(ctx.invalid(
                &op.index(k),
                format!("`{n}` is in the order twice (order[{first}] is it too)"),
            ));
        }
        order.push(i);
    }
    Ok(order)
}

/// Every UAV's start and target against the built field: not inside an obstacle, not below
/// the ground (the message names the UAV and the obstacle).
pub(crate) fn check_points(
    ctx: &Ctx<'_>,
    swarm: &SwarmKeys,
    field: &Field,
    c: &Checked,
) -> Result<(), ScenarioError> {
    for (i, u) in swarm.uavs.iter().enumerate() {
        let up = KeyPath::root().key("uav").index(i);
        for (key, p) in [("start", u.mission.start), ("target", u.mission.target)] {
            let what = format!("{key} of uav `{}`", u.name);
            super::build::check_point(ctx, &up.key(key), &what, &p, field, c)?;
        }
    }
    Ok(())
}

impl super::Scenario {
    /// The planner's settings of UAV `i` of the swarm: [`super::Scenario::settings`] with its
    /// mission, vehicle overrides and start time. `None` for a one-UAV scenario or an index
    /// beyond the swarm.
    pub fn uav_settings(&self, i: usize) -> Option<planner::Settings> {
        let u = self.swarm.as_ref()?.uavs.get(i)?;
        let mut s = super::settings_of(&u.vehicle, &u.mission, &self.planner);
        s.start_time = u.start_time;
        // `[space]` bounds every UAV as it bounds a single plan.
        s.space = self.settings().space;
        Some(s)
    }
}
