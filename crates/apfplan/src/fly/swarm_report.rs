//! The files of a swarm flown decentralized (docs/formats.md section 8): each UAV's
//! `fly.csv` (the single flight's format), `summary.json` (a flight's report) and
//! `first-window.csv` in `OUT/<uav>/`; the swarm's `summary.json` ([`DecentralizedReport`]:
//! the [`crate::swarm::SwarmReport`] figures with `coordination = "decentralized"` and the
//! communication's own), `plan-top.svg` and `profiles.svg` over the flown tracks, and
//! `obstacles.csv` when obstacles move, in `OUT/swarm/`. All of them are written as one unit,
//! as `plan` writes a swarm ([`crate::folder::write_swarm`]).

use std::path::Path;

use anyhow::Result;
use serde::Serialize;

use apfplan::output::{self, OutputFile};
use apfplan::scenario::Scenario;
use planner::swarm::{PairApproach, Track, min_separation, pair_approaches};

use super::swarm::{SwarmFlight, UavFlight};
use super::world::World;
use crate::summary::{
    CollisionSummary, FirstWindow, FlyReport, FlySummary, Percentiles, RunSummary,
};
use crate::swarm::{SWARM_FOLDER, SwarmFigures, UavFigures};

/// The swarm's `summary.json` of a decentralized flight.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DecentralizedReport {
    /// The scenario's name.
    pub scenario: String,
    /// The swarm's figures: `min_separation_m` over the flown centres at every physics step.
    pub swarm: SwarmFigures,
    /// One entry per UAV, in file order.
    pub uavs: Vec<UavFigures>,
    /// The communication and the check before commit.
    pub decentralized: DecentralizedFigures,
}

/// `decentralized {..}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DecentralizedFigures {
    /// The communication period, s.
    pub period_s: f64,
    /// The latency, s.
    pub latency_s: f64,
    /// The probability that a broadcast misses a receiver.
    pub drop_rate: f64,
    /// The seed of the drops.
    pub seed: u64,
    /// The tracking margin the check assumes per UAV, m.
    pub tracking_margin_m: f64,
    /// The least margin a pair counts on, m: below `tracking_margin_m` when two UAVs start
    /// or end nearer than `separation + 4 tracking_margin` (docs/method.md 14.4).
    pub least_pair_margin_m: f64,
    /// The largest distance of any UAV from its reference, m.
    pub max_tracking_error_m: f64,
    /// Whether every UAV stayed within the least margin of its pairs (the guarantee holds
    /// when it did).
    pub within_tracking_margin: bool,
    /// The least distance two references keep by the check, slack aside, m.
    pub threshold_m: f64,
    /// Proposals adopted.
    pub commits: usize,
    /// Proposals refused by the check (a conflict).
    pub conflicts: usize,
    /// Proposals not adopted because a broadcast of the period was missed.
    pub unheard: usize,
    /// Replans that gave no proposal (refused, or blocked in the known world).
    pub replan_failures: usize,
    /// The deadlocks found and whether the blocked UAV arrived afterwards.
    pub deadlocks: Vec<DeadlockLine>,
    /// The physics rate, Hz.
    pub physics_rate_hz: f64,
    /// Simulated time, s.
    pub flight_time_s: f64,
    /// Simulated time over wall-clock time.
    pub real_time_factor: f64,
}

/// One deadlock.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DeadlockLine {
    /// The blocked UAV.
    pub uav: String,
    /// The UAV nearest to it.
    pub blocker: String,
    /// When it was found, s.
    pub t_s: f64,
    /// Whether the blocked UAV arrived afterwards (after a right-hand detour).
    pub broken: bool,
}

impl DecentralizedReport {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        apfplan::output::pretty_json(self)
    }
}

/// The names of the UAVs of `sc`.
fn names(sc: &Scenario) -> Vec<String> {
    sc.swarm
        .as_ref()
        .map(|s| s.uavs.iter().map(|u| u.name.clone()).collect())
        .unwrap_or_default()
}

/// The flown tracks (the recorded rows).
fn tracks(f: &SwarmFlight) -> Vec<Track> {
    f.uavs
        .iter()
        .map(|u| {
            let p0 = u.rows.first().map(|r| r.p).unwrap_or_default();
            Track::new(
                u.rows.iter().map(|r| r.t).collect(),
                u.rows.iter().map(|r| r.p).collect(),
            )
            .unwrap_or_else(|_| Track::still(p0))
        })
        .collect()
}

/// The least tracking margin any pair of flight `f` counts on, m.
fn least_budget(f: &SwarmFlight) -> f64 {
    f.uavs
        .iter()
        .map(|u| u.tracking_budget)
        .fold(f.settings.tracking_margin, f64::min)
}

/// The swarm's report of flight `f` over `sc`.
pub fn report(sc: &Scenario, f: &SwarmFlight) -> DecentralizedReport {
    let names = names(sc);
    let uavs = sc.swarm.as_ref().map_or(&[][..], |s| &s.uavs[..]);
    let lines: Vec<UavFigures> = f
        .uavs
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let start_time = uavs.get(i).map_or(0.0, |x| x.start_time);
            UavFigures {
                name: names[i].clone(),
                status: u.status.as_str().into(),
                arrived: u.arrived_at.is_some(),
                method: f.method.as_str().into(),
                start_time_s: start_time,
                delay_s: u.first_commit.map_or(0.0, |t| (t - start_time).max(0.0)),
                end_time_s: u.arrived_at.unwrap_or(f.duration),
                path_length_m: u.path_m,
                plan_ms: u.replan_ms.iter().sum(),
            }
        })
        .collect();
    let first = lines
        .iter()
        .map(|l| l.start_time_s)
        .fold(f64::INFINITY, f64::min);
    let last = lines.iter().map(|l| l.end_time_s).fold(0.0, f64::max);
    let all_ms: Vec<f64> = f
        .uavs
        .iter()
        .flat_map(|u| u.replan_ms.iter().copied())
        .collect();
    let max_err = f
        .uavs
        .iter()
        .map(|u| u.max_tracking_error)
        .fold(0.0, f64::max);
    let sum = |g: fn(&UavFlight) -> usize| f.uavs.iter().map(g).sum::<usize>();
    let name = |i: usize| names.get(i).cloned().unwrap_or_else(|| format!("uav{i}"));
    DecentralizedReport {
        scenario: sc.name.clone(),
        swarm: SwarmFigures {
            coordination: "decentralized".into(),
            arrived: lines.iter().filter(|l| l.arrived).count(),
            of: lines.len(),
            separation_m: f.settings.separation,
            min_separation_m: f.min_separation.map(|m| m.0),
            pair_at_min: f.min_separation.map(|(_, (i, j), _)| [name(i), name(j)]),
            t_at_min_s: f.min_separation.map(|m| m.2),
            makespan_s: if first.is_finite() { last - first } else { 0.0 },
            total_path_m: lines.iter().map(|l| l.path_length_m).sum(),
            plan_ms: all_ms.iter().sum(),
            replan_ms_per_uav: Percentiles::of(&all_ms),
            reorders: f
                .deadlocks
                .iter()
                .filter(|d| d.broken)
                .map(|d| [name(d.deadlock.uav), name(d.deadlock.blocker)])
                .collect(),
            order: names.clone(),
        },
        uavs: lines,
        decentralized: DecentralizedFigures {
            period_s: f.period,
            latency_s: f.latency,
            drop_rate: f.settings.drop_rate,
            seed: f.settings.seed,
            tracking_margin_m: f.settings.tracking_margin,
            least_pair_margin_m: least_budget(f),
            max_tracking_error_m: max_err,
            within_tracking_margin: f
                .uavs
                .iter()
                .all(|u| u.max_tracking_error <= u.tracking_budget),
            threshold_m: f.settings.threshold(0.0, 0.0),
            commits: sum(|u| u.commits),
            conflicts: sum(|u| u.conflicts),
            unheard: sum(|u| u.unheard),
            replan_failures: sum(|u| u.failures),
            deadlocks: f
                .deadlocks
                .iter()
                .map(|d| DeadlockLine {
                    uav: name(d.deadlock.uav),
                    blocker: name(d.deadlock.blocker),
                    t_s: d.deadlock.t,
                    broken: d.broken,
                })
                .collect(),
            physics_rate_hz: f.physics_rate,
            flight_time_s: f.duration,
            real_time_factor: if f.wall_s > 0.0 {
                f.duration / f.wall_s
            } else {
                f64::INFINITY
            },
        },
    }
}

/// One UAV's flight report, as `fly` writes for one UAV.
fn uav_summary(sc: &Scenario, world: &World<'_>, i: usize, f: &SwarmFlight) -> FlyReport {
    let u = &f.uavs[i];
    let name = |k: usize| world.name(k).to_owned();
    let target = sc
        .swarm
        .as_ref()
        .and_then(|s| s.uavs.get(i))
        .map_or(sc.mission.target, |x| x.mission.target);
    let last = u.rows.last().map_or(target, |r| r.p);
    FlyReport {
        scenario: format!(
            "{}/{}",
            sc.name,
            names(sc).get(i).cloned().unwrap_or_default()
        ),
        runs: Vec::<RunSummary>::new(),
        fly: FlySummary {
            status: u.status.as_str().into(),
            reason: u.reason.clone(),
            method: f.method.as_str().into(),
            mode: "decentralized".into(),
            replanner: "window".into(),
            first_window: FirstWindow {
                status: u.first_status.0.clone(),
                reason: u.first_status.1.clone(),
                steps: u.first_window.len().saturating_sub(1),
            },
            replan_period_s: f.period,
            physics_rate_hz: f.physics_rate,
            flight_time_s: u.arrived_at.unwrap_or(f.duration),
            final_distance_m: (target - last).norm(),
            min_clearance_m: u.min_clearance.map(|(c, _)| c),
            min_clearance_obstacle: u.min_clearance.and_then(|(_, k)| k).map(name),
            min_clearance_sampled_m: u.min_sampled,
            clearance_check: "lipschitz".into(),
            clearance_queries: u.queries,
            collided_with: u.contact.as_ref().map(|c| name(c.index)),
            collision: u.contact.as_ref().map(|c| CollisionSummary::of(c, name)),
            replans: u.replans,
            replan_failures: u.failures,
            replans_kept: u.conflicts + u.unheard,
            replan_ms: Percentiles::of(&u.replan_ms),
            real_time_factor: if f.wall_s > 0.0 {
                f.duration / f.wall_s
            } else {
                f64::INFINITY
            },
        },
        warnings: Vec::new(),
    }
}

/// Writes every UAV's folder and the swarm's folder under `dir`, all of them as one unit
/// ([`crate::folder::write_swarm`]: after a failure or a kill `dir` holds the previous output
/// or this one, whole); the number of files.
///
/// # Errors
/// A plot that cannot be drawn, an output folder that cannot be written or holds what apfplan
/// did not write.
pub fn write(
    dir: &Path,
    sc: &Scenario,
    f: &SwarmFlight,
    report: &DecentralizedReport,
) -> Result<usize> {
    let world = World::new(sc);
    let names = names(sc);
    let mut folders: Vec<(String, Vec<OutputFile>)> = Vec::new();
    for (i, u) in f.uavs.iter().enumerate() {
        let files = vec![
            OutputFile::text("fly.csv", super::csv::fly_csv(&world, &u.rows)),
            OutputFile::text("summary.json", uav_summary(sc, &world, i, f).to_json()),
            OutputFile::text("first-window.csv", output::samples_csv(&u.first_window)),
        ];
        folders.push((names[i].clone(), files));
    }
    let tracks = tracks(f);
    let approaches: Vec<PairApproach> = pair_approaches(&tracks, 1);
    let closest = min_separation(&approaches);
    let mut files = vec![OutputFile::text("summary.json", report.to_json())];
    files.extend(apfplan::plot::swarm_track_plots(
        sc,
        &names,
        &tracks,
        &approaches,
        closest.as_ref(),
        f.settings.separation,
    )?);
    if world.moving.iter().any(|m| *m)
        && let Some(u) = f.uavs.first()
    {
        files.push(OutputFile::text(
            "obstacles.csv",
            super::csv::obstacles_csv(&world, &u.rows),
        ));
    }
    folders.push((SWARM_FOLDER.to_owned(), files));
    crate::folder::write_swarm(dir, &folders)?;
    Ok(folders.iter().map(|f| f.1.len()).sum())
}
