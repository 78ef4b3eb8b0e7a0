//! Human tables and JSON reports of `plan`, `check` and `probe`.

use std::fmt::Write as _;

use nalgebra::Vector3;
use serde::Serialize;

use apfplan::output::pretty_json as pretty;
use apfplan::scenario::{GroundShape, Scenario};

use crate::summary::Summary;

/// `n` and its noun in agreement: `1 obstacle`, `0 obstacles`, `6 obstacles`.
pub fn count(n: usize, singular: &str, plural: &str) -> String {
    format!("{n} {}", if n == 1 { singular } else { plural })
}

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
    s.push_str(&crate::moving::runs_lines(summary));
    s.trim_end().to_owned()
}

/// What plans without an error but deserves a word: the discrete dynamics are unstable when
/// `mu dt > m` (the appendix theorem's condition `mu dt <= m`, reported by `apfplan check`,
/// fails: each explicit step overshoots the damping, and nothing bounds the speed).
pub fn warnings(sc: &Scenario) -> Vec<String> {
    let p = sc.field().params();
    let dt = sc.settings().dt;
    let mut w = Vec::new();
    if p.damping * dt > p.mass {
        w.push(format!(
            "the discrete dynamics are unstable: mu dt = {} > m = {} ([field] damping = {} N s/m, \
             [planner] dt = {} s, [vehicle] mass = {} kg); the appendix theorem's condition mu dt \
             <= m fails (see apfplan check), so nothing bounds the plan's speed and acceleration",
            p.damping * dt,
            p.mass,
            p.damping,
            dt,
            p.mass
        ));
    }
    w
}

/// A Markdown table of the runs of several scenarios (`apfplan table`).
pub fn markdown_table(summaries: &[Summary]) -> String {
    let mut s = String::new();
    s.push_str(
        "| scenario | method | status | steps | path length (m) | final distance (m) | min clearance (m) | max speed (m/s) | max \\|a\\| (m/s²) | max \\|u\\| (m/s²) | J |\n",
    );
    s.push_str("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for sm in summaries {
        for r in &sm.runs {
            let clear = r
                .min_clearance_m
                .map_or_else(|| "—".to_owned(), |c| format!("{c:.2}"));
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.2} | {:.2} | {} | {:.2} | {:.3} | {:.3} | {:.1} |",
                sm.scenario,
                r.method,
                r.status,
                r.steps,
                r.path_length_m,
                r.final_distance_m,
                clear,
                r.max_speed_mps,
                r.max_accel_mps2,
                r.max_control_mps2,
                r.cost.total
            );
        }
    }
    s
}

/// The appendix theorem's figures (docs/method.md section 7) for one scenario.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[allow(
    clippy::struct_excessive_bools,
    reason = "each flag is one hypothesis of the theorem"
)]
pub struct TheoremFigures {
    /// `C1`, the bound of `|sum_i F_c,i|` ([`planner::theorem::repulsion_bound`]: at most
    /// `sum_i eps_i l_i`, over the obstacles whose zones can overlap), N.
    pub c1_n: f64,
    /// `C2 = k_a`, N.
    pub c2_n: f64,
    /// `m`, kg.
    pub mass_kg: f64,
    /// `mu`, N s/m.
    pub damping_ns_per_m: f64,
    /// `dt`, s.
    pub dt_s: f64,
    /// The bound on `|u|` the theorem is evaluated with (for a box of half-width `u_max`,
    /// `sqrt(3) u_max`), m/s^2.
    pub u_bound_mps2: f64,
    /// `v_m`, m/s.
    pub v_max_mps: f64,
    /// `a_m`, m/s^2.
    pub a_max_mps2: f64,
    /// `mu dt <= m`.
    pub discrete_condition: bool,
    /// `V = (C1 + C2 + m u_m)/mu`, m/s.
    pub speed_bound_mps: f64,
    /// `(C1 + C2 + mu V)/m + u_m`, m/s^2.
    pub accel_bound_mps2: f64,
    /// `|v(0)| <= V`.
    pub initial_speed_ok: bool,
    /// `m u_m <= mu v_m - C1 - C2`.
    pub speed_condition: bool,
    /// `m u_m <= m a_m - C1 - C2 - mu v_m`.
    pub accel_condition: bool,
    /// Every hypothesis holds: `|v(k)| <= v_m` and `|a(k)| <= a_m` for every `k`.
    pub bounds_guaranteed: bool,
    /// The largest `u_max` for which every hypothesis holds, in the units of `[planner]
    /// u_max` (per component for the box readings), m/s^2; `null` when there is none
    /// ([`largest_u_max`]).
    pub largest_u_max_mps2: Option<f64>,
    /// Why no `u_max` is admissible; `null` when one is.
    pub largest_u_max_reason: Option<String>,
}

/// The largest admissible `u_max` of a theorem report: `r.largest_u_max`, the largest value
/// meeting both inequalities (`m u_m <= mu v_m - C1 - C2` and `m u_m <= m a_m - C1 - C2 - mu
/// v_m`), when every hypothesis can hold at it.
///
/// # Errors
/// Why none is admissible, for a person (each reason that holds, joined by `; `): the
/// discrete condition `mu dt <= m` fails (no `u_max` repairs it), one of the inequalities
/// fails already at `u_max = 0`, or `|v(0)|` exceeds `V = (C1 + C2 + m u_m)/mu` even at the
/// largest `u_m` the inequalities allow (`V` grows with `u_m`).
pub fn largest_u_max(r: &planner::theorem::TheoremReport) -> Result<f64, String> {
    let i = &r.input;
    let c = i.c1 + i.c2;
    let speed_margin = i.damping * i.v_max - c;
    let accel_margin = i.mass * i.a_max - c - i.damping * i.v_max;
    if !r.largest_u_max.is_finite() {
        return Err("the theorem's figures are not finite".to_owned());
    }
    let mut why = Vec::new();
    if !r.discrete_condition {
        why.push(format!(
            "mu dt = {:.4} > m = {:.4}: the discrete condition fails whatever u_max is",
            i.damping * i.dt,
            i.mass
        ));
    }
    if speed_margin < 0.0 {
        why.push(format!(
            "C1 + C2 = {c:.4} N exceeds mu v_m = {:.4} N, so the speed condition fails even \
             with u_max = 0",
            i.damping * i.v_max
        ));
    }
    if accel_margin < 0.0 {
        why.push(format!(
            "C1 + C2 + mu v_m = {:.4} N exceeds m a_m = {:.4} N, so the acceleration condition \
             fails even with u_max = 0",
            c + i.damping * i.v_max,
            i.mass * i.a_max
        ));
    }
    let v_bound = (c + speed_margin.min(accel_margin)) / i.damping;
    if why.is_empty() && i.initial_speed > v_bound {
        why.push(format!(
            "|v(0)| = {} m/s exceeds V = {v_bound:.4} m/s even at the largest u_max both \
             conditions allow",
            i.initial_speed
        ));
    }
    if !why.is_empty() {
        return Err(why.join("; "));
    }
    Ok(r.largest_u_max)
}

/// The result of `apfplan check` (its JSON on stdout with `--json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// The scenario's name.
    pub scenario: String,
    /// Always true (an invalid file never gets a report: it exits 2).
    pub valid: bool,
    /// Number of obstacles.
    pub obstacles: usize,
    /// `none`, `plane` or `terrain`.
    pub ground: String,
    /// The theorem's figures.
    pub theorem: TheoremFigures,
    /// What the figures cover when obstacles move, appear or vanish; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub moving: Option<crate::moving::MovingCheck>,
}

impl CheckReport {
    /// For stderr.
    pub fn to_text(&self) -> String {
        let t = &self.theorem;
        let yes = |b: bool| if b { "yes" } else { "NO" }.to_owned();
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: valid ({}, ground: {})",
            self.scenario,
            count(self.obstacles, "obstacle", "obstacles"),
            self.ground
        );
        let _ = writeln!(s, "appendix theorem (docs/method.md section 7):");
        let rows = [
            (
                "C1, bound of |sum F_c|",
                format!("{:.4} N", t.c1_n),
                String::new(),
            ),
            ("C2 = k_a", format!("{:.4} N", t.c2_n), String::new()),
            (
                "m, mu, dt",
                format!(
                    "{} kg, {} N s/m, {} s",
                    t.mass_kg, t.damping_ns_per_m, t.dt_s
                ),
                String::new(),
            ),
            (
                "bound on |u|",
                format!("{} m/s^2", t.u_bound_mps2),
                String::new(),
            ),
            (
                "mu dt <= m",
                yes(t.discrete_condition),
                format!("{} <= {}", t.damping_ns_per_m * t.dt_s, t.mass_kg),
            ),
            (
                "V = (C1 + C2 + m u_m)/mu",
                format!("{:.4} m/s", t.speed_bound_mps),
                String::new(),
            ),
            ("|v(0)| <= V", yes(t.initial_speed_ok), String::new()),
            (
                "speed condition",
                yes(t.speed_condition),
                format!("m u_m <= mu v_m - C1 - C2 with v_m = {} m/s", t.v_max_mps),
            ),
            (
                "acceleration condition",
                yes(t.accel_condition),
                format!(
                    "m u_m <= m a_m - C1 - C2 - mu v_m with a_m = {} m/s^2",
                    t.a_max_mps2
                ),
            ),
            (
                "|v| <= v_m, |a| <= a_m guaranteed",
                yes(t.bounds_guaranteed),
                String::new(),
            ),
            (
                "largest admissible u_max",
                match (t.largest_u_max_mps2, &t.largest_u_max_reason) {
                    (Some(u), _) => format!("{u:.4} m/s^2"),
                    (None, reason) => format!("none: {}", reason.as_deref().unwrap_or("")),
                },
                String::new(),
            ),
        ];
        for (label, value, note) in rows {
            let line = format!("  {label:<36} {value:<24} {note}");
            let _ = writeln!(s, "{}", line.trim_end());
        }
        if let Some(m) = &self.moving {
            let _ = writeln!(s, "{}", crate::moving::check_lines(m));
        }
        s.trim_end().to_owned()
    }

    /// For stdout with `--json`.
    pub fn to_json(&self) -> String {
        pretty(self)
    }
}

/// The appendix theorem on the scenario's field and settings
/// ([`planner::theorem::theorem_for`]: `C1` from the obstacles whose zones can overlap, `C2 =
/// k_a`, the bound on `|u|` as applied: `u_max` for the ball, `sqrt(3) u_max` for the box and
/// the paper's clip).
pub fn theorem(sc: &Scenario) -> planner::theorem::TheoremReport {
    planner::theorem::theorem_for(sc.field(), &sc.settings())
}

/// `apfplan check`: the scenario's figures and the appendix theorem on its field (with
/// moving obstacles, on their zones swept over the plans' times: [`crate::moving::theorem`]).
///
/// # Errors
/// The swept zones of the moving obstacles cannot be built.
pub fn check_report(sc: &Scenario) -> anyhow::Result<CheckReport> {
    let (r, moving) = match crate::moving::theorem(sc)? {
        Some((r, m)) => (r, Some(m)),
        None => (theorem(sc), None),
    };
    let i = r.input;
    let largest = if sc.field().velocity_repulsion().is_some() {
        Err(
            "[field] velocity_gain: the velocity-aware repulsion grows with the approach \
             speed and C1 does not bound it, so no u_max guarantees the bounds"
                .to_owned(),
        )
    } else {
        largest_u_max(&r)
    };
    Ok(CheckReport {
        scenario: sc.name.clone(),
        valid: true,
        obstacles: sc.obstacles.len(),
        ground: match &sc.ground {
            None => "none".into(),
            Some(g) => match g.shape {
                GroundShape::Plane { .. } => "plane".into(),
                GroundShape::Terrain { .. } => "terrain".into(),
            },
        },
        theorem: TheoremFigures {
            c1_n: i.c1,
            c2_n: i.c2,
            mass_kg: i.mass,
            damping_ns_per_m: i.damping,
            dt_s: i.dt,
            u_bound_mps2: i.u_max,
            v_max_mps: i.v_max,
            a_max_mps2: i.a_max,
            discrete_condition: r.discrete_condition,
            speed_bound_mps: r.speed_bound,
            accel_bound_mps2: r.accel_bound,
            initial_speed_ok: r.initial_speed_ok,
            speed_condition: r.speed_condition,
            accel_condition: r.accel_condition,
            bounds_guaranteed: r.guaranteed,
            largest_u_max_mps2: largest.as_ref().ok().copied(),
            largest_u_max_reason: largest.err(),
        },
        moving,
    })
}

/// One obstacle's (or the ground's) term at the probed point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbeTerm {
    /// `obstacle[i]` or `ground`.
    pub source: String,
    /// The obstacle's name (`ground` for the ground).
    pub name: String,
    /// `cuboid`, `ball`, `cylinder`, `convex`, `compound`, `mesh`, `plane`, `terrain`.
    pub kind: String,
    /// Its nearest point, m.
    pub nearest_point: [f64; 3],
    /// Signed distance to it, m (negative inside).
    pub distance_m: f64,
    /// Strictly inside the solid.
    pub inside: bool,
    /// Within `d0` (or inside): the repulsion acts.
    pub active: bool,
    /// The repulsion `F_c`, N.
    pub repulsion_n: [f64; 3],
}

/// The result of `apfplan probe` (its JSON on stdout with `--json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbeReport {
    /// The scenario's name.
    pub scenario: String,
    /// The probed position, m.
    pub position: [f64; 3],
    /// The velocity used for the damping, m/s.
    pub velocity: [f64; 3],
    /// The attraction `F_y`, N.
    pub attraction_n: [f64; 3],
    /// One term per obstacle in file order, then the ground's.
    pub terms: Vec<ProbeTerm>,
    /// Sum of the repulsions, N.
    pub repulsion_total_n: [f64; 3],
    /// The damping `-mu v`, N.
    pub damping_n: [f64; 3],
    /// `F_y + sum F_c + F_z`, N.
    pub total_force_n: [f64; 3],
    /// `r(p, v) = total / m`, m/s^2.
    pub acceleration_mps2: [f64; 3],
    /// The clearance (signed distance to the nearest obstacle or the ground), m; `null` when
    /// the scene has neither.
    pub clearance_m: Option<f64>,
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn fmt3(v: &[f64; 3]) -> String {
    // Values that print as zero print without a sign.
    let z = |x: f64| if x.abs() < 5e-5 { 0.0 } else { x };
    format!("({:.4}, {:.4}, {:.4})", z(v[0]), z(v[1]), z(v[2]))
}

impl ProbeReport {
    /// For stderr.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "{}: field at {} with velocity {}",
            self.scenario,
            fmt3(&self.position),
            fmt3(&self.velocity)
        );
        let _ = writeln!(
            s,
            "{:<14} {:<20} {:<9} {:>34} {:>11} {:>6} {:>6} {:>34}",
            "source",
            "name",
            "kind",
            "nearest point (m)",
            "distance m",
            "inside",
            "active",
            "repulsion (N)"
        );
        for t in &self.terms {
            let name: String = t.name.chars().take(20).collect();
            let _ = writeln!(
                s,
                "{:<14} {:<20} {:<9} {:>34} {:>11.4} {:>6} {:>6} {:>34}",
                t.source,
                name,
                t.kind,
                fmt3(&t.nearest_point),
                t.distance_m,
                t.inside,
                t.active,
                fmt3(&t.repulsion_n)
            );
        }
        let _ = writeln!(s, "attraction F_y     {} N", fmt3(&self.attraction_n));
        let _ = writeln!(s, "repulsion sum F_c  {} N", fmt3(&self.repulsion_total_n));
        let _ = writeln!(s, "damping F_z        {} N", fmt3(&self.damping_n));
        let _ = writeln!(s, "total force        {} N", fmt3(&self.total_force_n));
        let _ = write!(
            s,
            "acceleration r     {} m/s^2",
            fmt3(&self.acceleration_mps2)
        );
        if let Some(c) = self.clearance_m {
            let _ = write!(s, "\nclearance          {c:.4} m");
        }
        s
    }

    /// For stdout with `--json`.
    pub fn to_json(&self) -> String {
        pretty(self)
    }
}

/// `apfplan probe`: the field's breakdown (`apf_field::Field::breakdown`) at one state.
///
/// # Errors
/// The field's message for a non-finite position or velocity.
pub fn probe_report(
    sc: &Scenario,
    at: Vector3<f64>,
    velocity: Vector3<f64>,
) -> Result<ProbeReport, String> {
    let field = sc.field();
    let b = field.breakdown(&at, &velocity).map_err(|e| e.to_string())?;
    let mut repulsion = Vector3::zeros();
    let terms = b
        .terms
        .iter()
        .map(|t| {
            repulsion += t.force;
            let (source, name, kind, d0) = match t.source {
                apf_field::Source::Obstacle(i) => {
                    let o = &sc.obstacles[i];
                    (
                        format!("obstacle[{i}]"),
                        o.name.clone(),
                        o.shape.kind().to_owned(),
                        o.repulsion.safety_distance,
                    )
                }
                apf_field::Source::Ground => {
                    let g = sc.ground.as_ref();
                    let kind = match g.map(|g| &g.shape) {
                        Some(GroundShape::Terrain { .. }) => "terrain",
                        _ => "plane",
                    };
                    (
                        "ground".to_owned(),
                        "ground".to_owned(),
                        kind.to_owned(),
                        g.map_or(0.0, |g| g.repulsion.safety_distance),
                    )
                }
            };
            ProbeTerm {
                source,
                name,
                kind,
                nearest_point: arr(&t.proximity.point),
                distance_m: t.proximity.signed_distance,
                inside: t.proximity.inside,
                active: t.proximity.inside || t.proximity.signed_distance <= d0,
                repulsion_n: arr(&t.force),
            }
        })
        .collect();
    Ok(ProbeReport {
        scenario: sc.name.clone(),
        position: arr(&b.position),
        velocity: arr(&velocity),
        attraction_n: arr(&b.attraction),
        terms,
        repulsion_total_n: arr(&repulsion),
        damping_n: arr(&b.damping),
        total_force_n: arr(&b.total_force),
        acceleration_mps2: arr(&b.acceleration),
        clearance_m: field.clearance(&at).map(|c| c.distance),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use planner::theorem::{TheoremInput, appendix_theorem};

    /// The planner's worked example: V = 20.5 m/s, both margins 2 N, so u_max <= 2 m/s^2.
    fn input() -> TheoremInput {
        TheoremInput {
            mass: 1.0,
            damping: 0.2,
            c1: 3.0,
            c2: 1.0,
            u_max: 0.1,
            v_max: 30.0,
            a_max: 12.0,
            dt: 1.0,
            initial_speed: 0.0,
        }
    }

    #[test]
    fn counts_agree_with_their_nouns() {
        assert_eq!(count(0, "obstacle", "obstacles"), "0 obstacles");
        assert_eq!(count(1, "obstacle", "obstacles"), "1 obstacle");
        assert_eq!(count(2, "file", "files"), "2 files");
    }

    #[test]
    fn the_largest_u_max_is_the_smaller_margin_over_m_when_one_exists() {
        let u = largest_u_max(&appendix_theorem(input())).expect("admissible");
        assert!((u - 2.0).abs() < 1e-12, "{u}");
        // At that u_max every hypothesis holds.
        let r = appendix_theorem(TheoremInput {
            u_max: u,
            ..input()
        });
        assert!(r.guaranteed);
    }

    #[test]
    fn none_is_admissible_when_a_margin_is_negative_and_the_reason_says_which() {
        // Acceleration margin 9 - 4 - 6 = -1 N: the formula gives -1, no u_max >= 0 exists.
        let r = appendix_theorem(TheoremInput {
            a_max: 9.0,
            ..input()
        });
        assert!(r.largest_u_max < 0.0);
        let why = largest_u_max(&r).expect_err("none");
        assert!(
            why.contains("acceleration condition fails even with u_max = 0")
                && why.contains("C1 + C2 + mu v_m = 10.0000 N exceeds m a_m = 9.0000 N")
                && !why.contains("speed condition"),
            "{why}"
        );
        // Both margins negative: both reasons.
        let r = appendix_theorem(TheoremInput {
            v_max: 10.0,
            a_max: 1.0,
            ..input()
        });
        let why = largest_u_max(&r).expect_err("none");
        assert!(
            why.contains("C1 + C2 = 4.0000 N exceeds mu v_m = 2.0000 N")
                && why.contains("; C1 + C2 + mu v_m"),
            "{why}"
        );
    }

    #[test]
    fn none_is_admissible_when_the_discrete_condition_or_the_initial_speed_fails() {
        // mu dt = 1.2 > m = 1, although both margins are 2 N.
        let r = appendix_theorem(TheoremInput { dt: 6.0, ..input() });
        assert!(r.largest_u_max > 0.0);
        let why = largest_u_max(&r).expect_err("none");
        assert!(why.contains("mu dt = 1.2000 > m = 1.0000"), "{why}");
        // V at u_max = 2 is (4 + 2)/0.2 = 30 m/s; a start at 31 m/s is above it, one at
        // 29 m/s is not.
        let r = appendix_theorem(TheoremInput {
            initial_speed: 31.0,
            ..input()
        });
        let why = largest_u_max(&r).expect_err("none");
        assert!(
            why.contains("|v(0)| = 31 m/s exceeds V = 30.0000 m/s"),
            "{why}"
        );
        let r = appendix_theorem(TheoremInput {
            initial_speed: 29.0,
            ..input()
        });
        assert!(largest_u_max(&r).is_ok());
    }
}
