//! The moving obstacles on a top view (`plan-top.svg`, `track.svg`, a swarm's `plan-top.svg`,
//! `fly-top.svg`): each one's centre track over the drawn times, and its footprint at a few
//! marked times, outlined in the time's colour with the time written at its centre. The
//! callers mark their vehicles at the same times in the same colours, so that a reader sees
//! where each was when the obstacle was there.

use nalgebra::Vector3;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{Chart2, FONT, Res, THREAT};
use super::geometry::footprint;
use super::legend::{Entry, Swatch};
use crate::scenario::Scenario;

/// The number of marked times.
pub(super) const MARKS: usize = 5;

/// Marker colours of the marked times, early to late.
pub(super) const MARK_COLOURS: [RGBColor; MARKS] = [
    RGBColor(68, 1, 84),
    RGBColor(59, 82, 139),
    RGBColor(33, 145, 140),
    RGBColor(94, 201, 98),
    RGBColor(200, 170, 20),
];

/// How many intervals the tracks of a plan's movers are sampled over.
const TRACK_SAMPLES: usize = 200;

/// Where the obstacles are: which of them move, appear or vanish (scenario order), and the
/// displacement of obstacle `i` from its written shape at `t`, `None` while it does not exist.
pub(super) struct Movers<'a> {
    /// Whether obstacle `i` moves, appears or vanishes.
    pub moving: &'a [bool],
    /// Its displacement at a time, `None` while absent.
    pub displacement: &'a dyn Fn(usize, f64) -> Option<Vector3<f64>>,
}

/// Which of the scenario's obstacles move, appear or vanish.
fn moving(sc: &Scenario) -> Vec<bool> {
    sc.obstacles.iter().map(|o| !o.motion.is_static()).collect()
}

/// The displacement of the scenario's obstacle `i` at `t` under its own motion, `None` while it
/// does not exist.
fn displacement(sc: &Scenario, i: usize, t: f64) -> Option<Vector3<f64>> {
    let m = &sc.obstacles[i].motion;
    m.present(t).then(|| m.displacement(t))
}

/// `n + 1` times spread evenly over `[0, t_end]` (only `0` for an end that is not finite).
fn spread(t_end: f64, n: usize) -> Vec<f64> {
    let t_end = if t_end.is_finite() {
        t_end.max(0.0)
    } else {
        0.0
    };
    #[allow(clippy::cast_precision_loss, reason = "a few hundred times")]
    (0..=n).map(|k| t_end * k as f64 / n as f64).collect()
}

/// Draws every moving obstacle: its centre's track at `times` (thin), its footprint at every
/// one of `marks` at which it exists (at the first of `times` it exists when at none), and its
/// name. Adds one legend entry when any obstacle moves.
pub(super) fn draw_movers(
    chart: &mut Chart2<'_, '_>,
    sc: &Scenario,
    movers: &Movers<'_>,
    times: &[f64],
    marks: &[f64],
    entries: &mut Vec<Entry>,
) -> Res<()> {
    let mut any = false;
    for (i, o) in sc.obstacles.iter().enumerate() {
        if !movers.moving.get(i).copied().unwrap_or(false) {
            continue;
        }
        any = true;
        let centre = crate::scenario::shape_centre(&o.shape);
        let polys = footprint(&o.shape);
        let track: Vec<(f64, f64)> = times
            .iter()
            .filter_map(|&t| (movers.displacement)(i, t).map(|d| (centre.x + d.x, centre.y + d.y)))
            .collect();
        chart.draw_series(LineSeries::new(track, THREAT.mix(0.7).stroke_width(1)))?;
        // Its footprints at the marked times it exists; one that exists at none of them (a
        // pop-up between two marks) at the first drawn time it exists, in the track's colour.
        let mut shown: Vec<(f64, Vector3<f64>, RGBColor)> = marks
            .iter()
            .zip(MARK_COLOURS.iter())
            .filter_map(|(&t, &c)| (movers.displacement)(i, t).map(|d| (t, d, c)))
            .collect();
        if shown.is_empty()
            && let Some((t, d)) = times
                .iter()
                .find_map(|&t| (movers.displacement)(i, t).map(|d| (t, d)))
        {
            shown.push((t, d, THREAT));
        }
        for &(t, d, c) in &shown {
            for poly in &polys {
                let moved: Vec<(f64, f64)> =
                    poly.iter().map(|&(x, y)| (x + d.x, y + d.y)).collect();
                chart.draw_series([Polygon::new(moved.clone(), THREAT.mix(0.18).filled())])?;
                let mut ring = moved.clone();
                ring.extend(moved.first().copied());
                chart.draw_series([PathElement::new(ring, c.stroke_width(2))])?;
            }
            let style = (FONT, 11)
                .into_font()
                .color(&c)
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart.draw_series([Text::new(
                format!("{t:.1}"),
                (centre.x + d.x, centre.y + d.y),
                style,
            )])?;
        }
        // Its name beside its first footprint drawn (unless it has none of its own).
        if let Some(&(_, d, _)) = shown.first()
            && o.name != format!("obstacle[{i}]")
        {
            let style = (FONT, 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Left, VPos::Bottom));
            let (lo, hi) = polys
                .iter()
                .flatten()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p.0), hi.max(p.1))
                });
            if lo.is_finite() && hi.is_finite() {
                chart.draw_series([Text::new(o.name.clone(), (lo + d.x, hi + d.y), style)])?;
            }
        }
    }
    if any {
        entries.push((
            "moving obstacle: track, footprint at a marked time".into(),
            Swatch::Line(THREAT.mix(0.7), 1, false),
        ));
    }
    Ok(())
}

/// The scenario's moving obstacles over `[0, t_end]` ([`draw_movers`] with the scenario's own
/// motions, tracks at [`TRACK_SAMPLES`] + 1 times, footprints at [`MARKS`] times, both spread
/// over it; one mark at `0` when `t_end` is not positive); the marked times, empty when nothing
/// moves (and nothing is drawn).
pub(super) fn draw_scene_movers(
    chart: &mut Chart2<'_, '_>,
    sc: &Scenario,
    t_end: f64,
    entries: &mut Vec<Entry>,
) -> Res<Vec<f64>> {
    let moving = moving(sc);
    if !moving.contains(&true) {
        return Ok(Vec::new());
    }
    let shift = |i: usize, t: f64| displacement(sc, i, t);
    let layer = Movers {
        moving: &moving,
        displacement: &shift,
    };
    // One mark for a plan without duration, five otherwise.
    let marks = if t_end > 0.0 {
        spread(t_end, MARKS - 1)
    } else {
        vec![0.0]
    };
    draw_movers(
        chart,
        sc,
        &layer,
        &spread(t_end, TRACK_SAMPLES),
        &marks,
        entries,
    )?;
    Ok(marks)
}

/// Marks vehicles at the marked times: `at(t)` gives each vehicle's position at `t` (the ones
/// that exist then), a dot in the time's colour; one legend entry per time.
pub(super) fn draw_marks(
    chart: &mut Chart2<'_, '_>,
    marks: &[f64],
    at: &dyn Fn(f64) -> Vec<(f64, f64)>,
    entries: &mut Vec<Entry>,
) -> Res<()> {
    for (&t, &c) in marks.iter().zip(MARK_COLOURS.iter()) {
        for p in at(t) {
            chart.draw_series([
                Circle::new(p, 7, WHITE.filled()),
                Circle::new(p, 5, c.filled()),
            ])?;
        }
        entries.push((format!("t = {t:.1} s"), Swatch::Dot(c)));
    }
    Ok(())
}
