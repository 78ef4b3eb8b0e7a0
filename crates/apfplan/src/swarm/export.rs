//! `apfplan export` on a swarm: one mission file per UAV, `<uav>.<extension>`, each made and
//! checked as a single export ([`apfplan::export::export_with`]), plus what the files cannot
//! carry in the report ([`SwarmExportReport`]): each UAV's take-off time, the separation the
//! swarm was planned for and the least separation certified over continuous time.
//!
//! A UAV is exported only when it arrived and keeps the separation from every other UAV
//! ([`planner::swarm::AgentOutcome::arrived`]); the first UAV (in file order) that cannot be
//! exported fails the whole export ([`UavUnflyable`], exit 3) and nothing is written. The
//! files of one format are written together ([`crate::folder::write_missions`]).

use std::fmt::Write as _;

use serde::Serialize;

use apfplan::export::{
    ExportError, ExportReport, ExportSettings, MissionOptions, Unflyable, export_with,
};
use apfplan::output::OutputFile;
use apfplan::scenario::Scenario;
use planner::swarm::SwarmPlan;

use super::SwarmReport;

/// The first UAV of a swarm that cannot be exported (exit 3, nothing written).
#[derive(Debug, thiserror::Error)]
#[error("uav `{uav}` cannot be exported, so no mission file of the swarm was written")]
pub struct UavUnflyable {
    /// The UAV's name.
    pub uav: String,
    /// Why.
    #[source]
    pub source: Unflyable,
}

/// The report of a swarm's export (`apfplan export --json` on a swarm).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwarmExportReport {
    /// The scenario's name.
    pub scenario: String,
    /// `qgc-plan`, `waypoints` or `geojson`.
    pub format: String,
    /// The swarm's separation and its certificate.
    pub swarm: SwarmSeparation,
    /// One entry per UAV, in file order.
    pub uavs: Vec<UavExport>,
    /// What the export found doubtful about the scene (the binary's scene warnings); absent
    /// when there is nothing.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// The facts of the swarm a ground station needs and no mission file holds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwarmSeparation {
    /// How many UAVs (every one exported).
    pub uavs: usize,
    /// The least distance between any two UAVs' centres the swarm was planned for, m.
    pub separation_m: f64,
    /// The exact least distance between the planned paths over continuous time, m, `>=
    /// separation_m` (`null` for one UAV). It holds for the plans flown at their times: each
    /// UAV taking off at its `takeoff_time_s` and keeping its plan's pace.
    pub min_separation_m: Option<f64>,
    /// The pair at the least distance.
    pub pair_at_min: Option<[String; 2]>,
    /// When, s of swarm time.
    pub t_at_min_s: Option<f64>,
}

/// One UAV's mission.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UavExport {
    /// Its name.
    pub name: String,
    /// Its file's name (`<uav>.<extension>`).
    pub file: String,
    /// Its start time as the scenario gives it, s of swarm time.
    pub start_time_s: f64,
    /// How long the priority planning held it at its start beyond that, s.
    pub delay_s: f64,
    /// When it must take off, s of swarm time: `start_time_s + delay_s`.
    pub takeoff_time_s: f64,
    /// When its plan reaches its target, s of swarm time.
    pub end_time_s: f64,
    /// The single export's report of its mission.
    pub export: ExportReport,
}

/// A swarm's export: the files and the report.
#[derive(Clone, Debug)]
pub struct SwarmExport {
    /// `<uav>.<extension>` per UAV, in file order.
    pub files: Vec<OutputFile>,
    /// The figures.
    pub report: SwarmExportReport,
}

/// Why a swarm could not be exported.
#[derive(Debug, thiserror::Error)]
pub enum SwarmExportError {
    /// A UAV's mission cannot be flown.
    #[error(transparent)]
    Uav(#[from] UavUnflyable),
    /// The scenario or the settings, as for a single export.
    #[error(transparent)]
    Export(#[from] ExportError),
}

/// The UAV `i` of `plan` does not keep the separation: the pair that comes too close, as
/// [`Unflyable::NotArrived`] with the status `separation`.
fn separation_refusal(plan: &SwarmPlan, names: &[String], i: usize, separation: f64) -> Unflyable {
    let o = &plan.outcomes[i];
    let worst = plan
        .approaches
        .iter()
        .filter(|p| p.pair.0 == i || p.pair.1 == i)
        .min_by(|a, b| a.approach.distance.total_cmp(&b.approach.distance));
    let reason = worst.map_or_else(
        || "it does not keep the swarm's separation".to_owned(),
        |p| {
            let other = if p.pair.0 == i { p.pair.1 } else { p.pair.0 };
            format!(
                "it comes {:.3} m from uav `{}` at t = {:.1} s, closer than the separation of \
                 {separation} m",
                p.approach.distance,
                names.get(other).map_or("?", String::as_str),
                p.approach.t
            )
        },
    );
    Unflyable::NotArrived {
        method: o.plan.method.as_str(),
        status: if o.plan.status == planner::Status::Arrived {
            "separation"
        } else {
            o.plan.status.as_str()
        },
        reason: if o.plan.status == planner::Status::Arrived {
            reason
        } else {
            o.plan.reason.clone()
        },
    }
}

/// Every UAV of `plan` (the priority plan of `sc`, with its `report`) as a mission file.
///
/// # Errors
/// [`SwarmExportError::Uav`] naming the first UAV that did not arrive, does not keep the
/// separation or whose mission is refused by the single export's checks;
/// [`SwarmExportError::Export`] for a scenario without `[geo]` or settings out of range.
pub fn export_swarm(
    sc: &Scenario,
    plan: &SwarmPlan,
    report: &SwarmReport,
    settings: &ExportSettings,
    options: &MissionOptions,
) -> Result<SwarmExport, SwarmExportError> {
    apfplan::export::require_geo(sc).map_err(ExportError::from)?;
    let names: Vec<String> = report.uavs.iter().map(|u| u.name.clone()).collect();
    let separation = report.swarm.separation_m;
    let extension = settings.format.extension();
    let mut files = Vec::with_capacity(plan.outcomes.len());
    let mut uavs = Vec::with_capacity(plan.outcomes.len());
    for (i, (o, line)) in plan.outcomes.iter().zip(&report.uavs).enumerate() {
        let refuse = |source| UavUnflyable {
            uav: line.name.clone(),
            source,
        };
        if !o.arrived {
            return Err(refuse(separation_refusal(plan, &names, i, separation)).into());
        }
        let mut exported = match export_with(sc, &o.plan, settings, options) {
            Ok(e) => e,
            Err(ExportError::Unflyable(u)) => return Err(refuse(u).into()),
            Err(other) => return Err(other.into()),
        };
        exported.report.scenario = format!("{}/{}", sc.name, line.name);
        let file = format!("{}.{extension}", line.name);
        files.push(OutputFile::text(file.clone(), exported.text));
        uavs.push(UavExport {
            name: line.name.clone(),
            file,
            start_time_s: line.start_time_s,
            delay_s: line.delay_s,
            takeoff_time_s: line.start_time_s + line.delay_s,
            end_time_s: line.end_time_s,
            export: exported.report,
        });
    }
    let s = &report.swarm;
    Ok(SwarmExport {
        files,
        report: SwarmExportReport {
            scenario: sc.name.clone(),
            format: settings.format.as_str().into(),
            swarm: SwarmSeparation {
                uavs: uavs.len(),
                separation_m: separation,
                min_separation_m: s.min_separation_m,
                pair_at_min: s.pair_at_min.clone(),
                t_at_min_s: s.t_at_min_s,
            },
            uavs,
            warnings: Vec::new(),
        },
    })
}

impl SwarmExportReport {
    /// Pretty JSON with a final newline.
    pub fn to_json(&self) -> String {
        apfplan::output::pretty_json(self)
    }

    /// The report for a person (stderr): a line per UAV, then the swarm's separation and
    /// what the operator must do that the files cannot say.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "scenario {}: {} missions ({})",
            self.scenario,
            self.uavs.len(),
            self.format
        );
        for u in &self.uavs {
            let clearance = u
                .export
                .min_clearance_m
                .map_or_else(|| "none".to_owned(), |c| format!("{c:.2} m"));
            // Writing into a String cannot fail.
            let _ = write!(
                s,
                "\n  {}: {}, take off at t = {:.1} s (start {:.1} s + held {:.1} s), arrives \
                 at t = {:.1} s; {} waypoints, largest deviation {:.3} m, smallest clearance \
                 {clearance}, take-off climb {:.2} m",
                u.name,
                u.file,
                u.takeoff_time_s,
                u.start_time_s,
                u.delay_s,
                u.end_time_s,
                u.export.waypoints,
                u.export.max_deviation_m,
                u.export.takeoff_altitude_m
            );
        }
        let w = &self.swarm;
        let certified = match (w.min_separation_m, &w.pair_at_min, w.t_at_min_s) {
            (Some(d), Some([a, b]), Some(t)) => {
                format!("{d:.3} m ({a} and {b} at t = {t:.1} s)")
            }
            _ => "- (one UAV)".to_owned(),
        };
        let _ = write!(
            s,
            "\nswarm: separation {} m, certified least separation of the plans {certified}; it \
             holds only if every UAV takes off at its take-off time and keeps its plan's pace: \
             the mission files carry no time",
            w.separation_m
        );
        if let Some(first) = self.uavs.first() {
            let _ = write!(
                s,
                "\nfence: the space's ceiling is {:.2} m above {}'s home ({:.2} m above mean sea \
                 level)",
                first.export.ceiling_above_home_m, first.name, first.export.ceiling_amsl_m
            );
        }
        s
    }
}
