//! The plots of `apfplan fly`: `fly-top.svg` (the flight from above with the moving
//! obstacles' tracks and their positions at marked times) and `fly-profiles.svg` (the
//! clearance to the nearest obstacle with the safety distance, the speed and the commanded
//! acceleration against time).

use nalgebra::Vector3;
use plotters::prelude::*;

use super::common::{
    BUILDING, BUILDING_FILL, FLOWN, FONT, IMPROVED, Res, THREAT, equal_aspect, time_panel,
    top_chart, xy_extent,
};
use super::geometry::footprint;
use super::legend::{Entry, LEGEND_WIDTH, Swatch, draw_legend_right};
use super::movers::{MARK_COLOURS, MARKS, Movers, draw_movers};
use super::scene::draw_start_target;
use crate::scenario::Scenario;

/// One recorded instant of a flight, as the plots need it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlyPoint {
    /// Time, s.
    pub t: f64,
    /// Position, m.
    pub p: Vector3<f64>,
    /// Velocity, m/s.
    pub v: Vector3<f64>,
    /// Reference velocity, m/s.
    pub v_ref: Vector3<f64>,
    /// Commanded acceleration, m/s^2.
    pub a_cmd: Vector3<f64>,
    /// Clearance to the nearest obstacle, m (`None` with none present).
    pub clearance: Option<f64>,
}

/// What `fly`'s plots draw.
pub struct FlyTrace<'a> {
    /// The flight's points in time order.
    pub points: &'a [FlyPoint],
    /// The first plan's samples (times from 0).
    pub plan: &'a [planner::Sample],
    /// Which obstacles move, appear or vanish (scenario order).
    pub moving: &'a [bool],
    /// The true displacement of obstacle `i` at `t`, `None` while it does not exist.
    pub displacement: &'a dyn Fn(usize, f64) -> Option<Vector3<f64>>,
    /// The title's description of the flight (`online improved`, ...).
    pub label: String,
}

/// The marked times: `MARKS` instants spread over the flight, each a recorded point.
fn marks(points: &[FlyPoint]) -> Vec<usize> {
    if points.is_empty() {
        return Vec::new();
    }
    let last = points.len() - 1;
    (0..MARKS).map(|k| k * last / (MARKS - 1)).collect()
}

/// `fly-top.svg`.
pub(super) fn fly_top(sc: &Scenario, tr: &FlyTrace<'_>) -> Res<String> {
    let flown: Vec<(f64, f64)> = tr.points.iter().map(|p| (p.p.x, p.p.y)).collect();
    let plan: Vec<(f64, f64)> = tr.plan.iter().map(|s| (s.p.x, s.p.y)).collect();
    let extent = xy_extent(sc, &[&flown, &plan]);
    let (x0, x1, y0, y1) = extent;
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 760);
    let mut buf = String::new();
    {
        let figure =
            SVGBackend::with_string(&mut buf, (pw + 105 + LEGEND_WIDTH, (ph + 140).max(560)))
                .into_drawing_area();
        figure.fill(&WHITE)?;
        let root = figure.titled(
            &format!("{}: {} flight, seen from above", sc.name, tr.label),
            (FONT, 20),
        )?;
        let mut chart = top_chart(&root, extent, LEGEND_WIDTH, 13)?;
        let mut entries: Vec<Entry> = Vec::new();
        // The obstacles that stand still, where they are.
        for (i, o) in sc.obstacles.iter().enumerate() {
            if tr.moving[i] {
                continue;
            }
            for poly in footprint(&o.shape) {
                chart.draw_series([Polygon::new(poly.clone(), BUILDING_FILL.filled())])?;
                let mut ring = poly.clone();
                ring.extend(poly.first().copied());
                chart.draw_series([PathElement::new(ring, BUILDING.stroke_width(1))])?;
            }
        }
        if tr.moving.iter().any(|m| !m) {
            entries.push((
                "obstacle standing still".into(),
                Swatch::Fill(BUILDING_FILL.to_rgba()),
            ));
        }
        let idx = marks(tr.points);
        let times: Vec<f64> = tr.points.iter().map(|p| p.t).collect();
        let marked: Vec<f64> = idx.iter().map(|&i| tr.points[i].t).collect();
        let movers = Movers {
            moving: tr.moving,
            displacement: tr.displacement,
        };
        draw_movers(&mut chart, sc, &movers, &times, &marked, &mut entries)?;
        let band = IMPROVED.mix(0.6);
        chart.draw_series(DashedLineSeries::new(
            plan.iter().copied(),
            6,
            4,
            band.stroke_width(2),
        ))?;
        entries.push((
            "first plan (from the start)".into(),
            Swatch::Line(band, 2, true),
        ));
        chart.draw_series(LineSeries::new(
            flown.iter().copied(),
            FLOWN.stroke_width(3),
        ))?;
        entries.push(("flown".into(), Swatch::Line(FLOWN.to_rgba(), 3, false)));
        for (k, &i) in idx.iter().enumerate() {
            let p = &tr.points[i];
            let c = MARK_COLOURS[k];
            chart.draw_series([Circle::new((p.p.x, p.p.y), 6, c.filled())])?;
            entries.push((format!("t = {:.1} s", p.t), Swatch::Dot(c)));
        }
        draw_start_target(&mut chart, sc, &mut entries)?;
        draw_legend_right(&figure, &chart, &entries)?;
        figure.present()?;
    }
    Ok(buf)
}

/// `fly-profiles.svg`: clearance with the safety distance, speed, commanded acceleration.
pub(super) fn fly_profiles(sc: &Scenario, tr: &FlyTrace<'_>) -> Res<String> {
    let t_end = tr.points.last().map_or(1.0, |p| p.t).max(1e-9);
    let d0 = sc.field.repulsion.safety_distance;
    let mut buf = String::new();
    {
        let figure = SVGBackend::with_string(&mut buf, (900, 1000)).into_drawing_area();
        figure.fill(&WHITE)?;
        let root = figure.titled(&format!("{}: {} flight", sc.name, tr.label), (FONT, 20))?;
        let panels = root.split_evenly((3, 1));
        let clearance: Vec<(f64, f64)> = tr
            .points
            .iter()
            .filter_map(|p| p.clearance.map(|c| (p.t, c.max(0.0))))
            .collect();
        let min = tr
            .points
            .iter()
            .filter_map(|p| p.clearance)
            .fold(f64::INFINITY, f64::min);
        time_panel(
            &panels[0],
            "distance to the nearest obstacle (clearance of the vehicle)",
            "m",
            &[
                (
                    format!("clearance, least recorded {min:.2} m"),
                    FLOWN,
                    false,
                    clearance,
                ),
                (
                    format!("safety distance d0 = {d0} m"),
                    THREAT,
                    true,
                    vec![(0.0, d0), (t_end, d0)],
                ),
            ],
            t_end,
            1.3,
        )?;
        time_panel(
            &panels[1],
            "speed",
            "m/s",
            &[
                (
                    "|v| flown".into(),
                    FLOWN,
                    false,
                    tr.points.iter().map(|p| (p.t, p.v.norm())).collect(),
                ),
                (
                    "|v| of the reference".into(),
                    IMPROVED,
                    true,
                    tr.points.iter().map(|p| (p.t, p.v_ref.norm())).collect(),
                ),
            ],
            t_end,
            1.4,
        )?;
        time_panel(
            &panels[2],
            "control: the commanded thrust acceleration beyond gravity (drag included)",
            "m/s^2",
            &[(
                "|a_cmd|".into(),
                FLOWN,
                false,
                tr.points.iter().map(|p| (p.t, p.a_cmd.norm())).collect(),
            )],
            t_end,
            1.4,
        )?;
        figure.present()?;
    }
    Ok(buf)
}
