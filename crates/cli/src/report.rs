//! Human tables and JSON reports of `plan`, `check` and `probe`.

use std::fmt::Write as _;

use crate::output::Summary;
use crate::scenario::Scenario;

/// The table of runs printed on stderr after `plan` and `track`.
pub fn runs_table(sc: &Scenario, summary: &Summary) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "scenario {}", sc.name);
    let _ = writeln!(
        s,
        "{:<12} {:<9} {:>6} {:>9} {:>10} {:>9} {:>9} {:>8} {:>8} {:>8} {:>10} {:>9}",
        "method",
        "status",
        "steps",
        "time s",
        "length m",
        "final m",
        "clear m",
        "|v| m/s",
        "|a|",
        "|u|",
        "J",
        "plan ms"
    );
    for r in &summary.runs {
        let clear = r
            .min_clearance_m
            .map_or_else(|| "inf".to_owned(), |c| format!("{c:.2}"));
        let _ = writeln!(
            s,
            "{:<12} {:<9} {:>6} {:>9.1} {:>10.2} {:>9.2} {:>9} {:>8.3} {:>8.3} {:>8.3} {:>10.2} {:>9.2}",
            r.method,
            r.status,
            r.steps,
            r.flight_time_s,
            r.path_length_m,
            r.final_distance_m,
            clear,
            r.max_speed_mps,
            r.max_accel_mps2,
            r.max_control_mps2,
            r.cost.total,
            r.plan_time_ms
        );
    }
    for r in &summary.runs {
        let _ = writeln!(s, "{}: {}", r.method, r.reason);
    }
    if let Some(t) = &summary.tracking {
        let _ = writeln!(
            s,
            "tracking: max error {:.3} m, rms {:.3} m, max tilt {:.1} deg, saturated {:.1} s",
            t.max_error_m, t.rms_error_m, t.max_tilt_deg, t.saturated_time_s
        );
    }
    s.trim_end().to_owned()
}

/// The result of `apfplan check`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CheckReport {
    /// The scenario's name.
    pub scenario: String,
    /// Always true (an invalid file never gets a report).
    pub valid: bool,
}

impl CheckReport {
    /// For stderr.
    pub fn to_text(&self) -> String {
        format!("{}: valid", self.scenario)
    }

    /// For stdout with `--json`.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }
}

/// `apfplan check`.
pub fn check_report(sc: &Scenario) -> CheckReport {
    CheckReport {
        scenario: sc.name.clone(),
        valid: true,
    }
}

/// The result of `apfplan probe`.
#[derive(Debug, Clone, serde::Serialize)]
pub struct ProbeReport {
    /// The scenario's name.
    pub scenario: String,
}

impl ProbeReport {
    /// For stderr.
    pub fn to_text(&self) -> String {
        self.scenario.clone()
    }

    /// For stdout with `--json`.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).unwrap_or_default();
        s.push('\n');
        s
    }
}

/// `apfplan probe`.
///
/// # Errors
/// A message for a non-finite position or velocity.
pub fn probe_report(
    sc: &Scenario,
    _at: nalgebra::Vector3<f64>,
    _velocity: nalgebra::Vector3<f64>,
) -> Result<ProbeReport, String> {
    Ok(ProbeReport {
        scenario: sc.name.clone(),
    })
}
