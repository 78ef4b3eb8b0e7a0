//! `apfplan plan` on a swarm scenario (`[[uav]]` tables): priority planning
//! ([`planner::swarm::plan_priority`]) and its outputs.
//!
//! Each UAV's files are those of a single plan, in `OUT/<uav>/` (`<method>.csv` and a
//! `summary.json` of its one run); the swarm's summary is `OUT/swarm/summary.json`
//! ([`SwarmReport`]), beside its plots `plan-top.svg` and `profiles.svg`. The whole tree is
//! written as one unit ([`crate::folder::write_swarm`]): after a failure or a kill `OUT` holds
//! the previous swarm's folders or the new one's, never a mix, and the folder of a UAV no
//! longer in the scenario goes with the new run.

pub mod export;

use std::path::Path;

use anyhow::{Context as _, Result};
use serde::Serialize;

use apfplan::output::{self, OutputFile};
use apfplan::scenario::Scenario;
use planner::swarm::{Agent, SwarmPlan, SwarmSettings, plan_priority};

use crate::summary::{Percentiles, RunSummary, Summary};

/// The folder of the swarm's own files inside the output folder.
pub const SWARM_FOLDER: &str = "swarm";

/// `summary.json` of a swarm: `{ "scenario": .., "swarm": {..}, "uavs": [..] }`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwarmReport {
    /// The scenario's name.
    pub scenario: String,
    /// The swarm's figures.
    pub swarm: SwarmFigures,
    /// One entry per UAV, in file order.
    pub uavs: Vec<UavFigures>,
}

/// `swarm {..}`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwarmFigures {
    /// `"priority"`: how the plans were made.
    pub coordination: String,
    /// How many UAVs arrived (and keep the separation from every other).
    pub arrived: usize,
    /// How many UAVs there are.
    pub of: usize,
    /// The required separation, m.
    pub separation_m: f64,
    /// The exact least distance between any two UAVs' centres over continuous time, m (`null`
    /// for one UAV).
    pub min_separation_m: Option<f64>,
    /// The names of the pair that comes closest.
    pub pair_at_min: Option<[String; 2]>,
    /// When, s.
    pub t_at_min_s: Option<f64>,
    /// From the earliest start to the last UAV's end, s.
    pub makespan_s: f64,
    /// The sum of the paths' lengths, m.
    pub total_path_m: f64,
    /// Wall-clock time of the whole planning, ms.
    pub plan_ms: f64,
    /// Wall-clock planning time per UAV (all its plans), ms.
    pub replan_ms_per_uav: Percentiles,
    /// Deadlocks broken by moving a UAV before its blocker: `[blocked, blocker]` names.
    pub reorders: Vec<[String; 2]>,
    /// The order of the final plans, names.
    pub order: Vec<String>,
}

/// One UAV's line.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UavFigures {
    /// Its name.
    pub name: String,
    /// Its plan's status (`arrived`, `stuck`, ...); `separation` when the plan arrived but
    /// comes closer than the separation to an earlier UAV.
    pub status: String,
    /// True only when it arrived and keeps the separation.
    pub arrived: bool,
    /// The method of its plan.
    pub method: String,
    /// Its start time, as given, s.
    pub start_time_s: f64,
    /// How long it waited at its start beyond that, s.
    pub delay_s: f64,
    /// The world time its track ends, s.
    pub end_time_s: f64,
    /// Its path's length, m.
    pub path_length_m: f64,
    /// Its planning time, ms.
    pub plan_ms: f64,
}

impl SwarmReport {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        apfplan::output::pretty_json(self)
    }
}

/// The agents of a swarm scenario, in file order.
pub fn agents(sc: &Scenario, memory_budget: u64) -> Vec<Agent> {
    let Some(s) = &sc.swarm else {
        return Vec::new();
    };
    s.uavs
        .iter()
        .enumerate()
        .filter_map(|(i, u)| {
            let mut settings = sc.uav_settings(i)?;
            settings.memory_budget = memory_budget;
            Some(Agent {
                start: u.mission.start,
                target: u.mission.target,
                settings,
                mass: u.vehicle.mass,
            })
        })
        .collect()
}

/// Plans the swarm of `sc` by priority.
///
/// # Errors
/// A scenario without a swarm, or a planner that refuses its input.
pub fn plan(sc: &Scenario, memory_budget: u64) -> Result<SwarmPlan> {
    let s = sc
        .swarm
        .as_ref()
        .context("the scenario has no [[uav]] tables")?;
    let settings = SwarmSettings {
        repulsion: apf_field::Repulsion {
            epsilon: s.repulsion.epsilon,
            decay: s.repulsion.decay,
            safety_distance: s.repulsion.safety_distance,
        },
        order: s.order.clone(),
        guide: crate::engine::guide_settings(sc),
        threads: std::thread::available_parallelism().map_or(1, std::num::NonZero::get),
        ..SwarmSettings::new(s.separation)
    };
    // Every UAV meets the scenario's obstacles at their poses at its times, as a single plan
    // does (docs/method.md 13.8).
    let field = apfplan::timed::planning_field(sc)
        .context("the field of the moving obstacles could not be built")?;
    Ok(plan_priority(
        &field,
        &agents(sc, memory_budget),
        &settings,
    )?)
}

/// The swarm's report.
pub fn report(sc: &Scenario, plan: &SwarmPlan) -> SwarmReport {
    let uavs = sc.swarm.as_ref().map_or(&[][..], |s| &s.uavs[..]);
    let name = |i: usize| {
        uavs.get(i)
            .map_or_else(|| format!("uav{i}"), |u| u.name.clone())
    };
    let lines: Vec<UavFigures> = plan
        .outcomes
        .iter()
        .enumerate()
        .map(|(i, o)| UavFigures {
            name: name(i),
            status: if o.arrived || o.plan.status != planner::Status::Arrived {
                o.plan.status.as_str().to_owned()
            } else {
                "separation".to_owned()
            },
            arrived: o.arrived,
            method: o.plan.method.as_str().to_owned(),
            start_time_s: uavs.get(i).map_or(0.0, |u| u.start_time),
            delay_s: o.delay_s,
            end_time_s: o.track.end_time(),
            path_length_m: o.track.length(),
            plan_ms: o.plan_ms,
        })
        .collect();
    let first = lines
        .iter()
        .map(|l| l.start_time_s)
        .fold(f64::INFINITY, f64::min);
    let last = lines.iter().map(|l| l.end_time_s).fold(0.0, f64::max);
    let per_uav: Vec<f64> = lines.iter().map(|l| l.plan_ms).collect();
    SwarmReport {
        scenario: sc.name.clone(),
        swarm: SwarmFigures {
            coordination: "priority".into(),
            arrived: plan.arrived(),
            of: plan.outcomes.len(),
            separation_m: sc.swarm.as_ref().map_or(0.0, |s| s.separation),
            min_separation_m: plan.closest.map(|c| c.approach.distance),
            pair_at_min: plan.closest.map(|c| [name(c.pair.0), name(c.pair.1)]),
            t_at_min_s: plan.closest.map(|c| c.approach.t),
            makespan_s: if first.is_finite() { last - first } else { 0.0 },
            total_path_m: lines.iter().map(|l| l.path_length_m).sum(),
            plan_ms: plan.plan_ms,
            replan_ms_per_uav: Percentiles::of(&per_uav),
            reorders: plan
                .reorders
                .iter()
                .map(|d| [name(d.uav), name(d.blocker)])
                .collect(),
            order: plan.order.iter().map(|&i| name(i)).collect(),
        },
        uavs: lines,
    }
}

/// Writes each UAV's folder and the swarm's folder under `dir`, all at once
/// ([`crate::folder::write_swarm`]); returns how many files.
///
/// # Errors
/// An output folder that cannot be written.
pub fn write(dir: &Path, sc: &Scenario, plan: &SwarmPlan, report: &SwarmReport) -> Result<usize> {
    let mut folders: Vec<(String, Vec<OutputFile>)> = Vec::new();
    for (o, line) in plan.outcomes.iter().zip(&report.uavs) {
        let summary = Summary {
            scenario: format!("{}/{}", sc.name, line.name),
            runs: vec![RunSummary::of(&o.plan)],
            tracking: None,
            warnings: Vec::new(),
        };
        let files = vec![
            OutputFile::text(format!("{}.csv", o.plan.method), output::plan_csv(&o.plan)),
            OutputFile::text("summary.json", summary.to_json()),
        ];
        folders.push((line.name.clone(), files));
    }
    let names: Vec<String> = report.uavs.iter().map(|u| u.name.clone()).collect();
    let mut files = vec![OutputFile::text("summary.json", report.to_json())];
    files.extend(apfplan::plot::swarm_plots(
        sc,
        &names,
        plan,
        report.swarm.separation_m,
    )?);
    folders.push((SWARM_FOLDER.to_owned(), files));
    crate::folder::write_swarm(dir, &folders)?;
    Ok(folders.iter().map(|f| f.1.len()).sum())
}
