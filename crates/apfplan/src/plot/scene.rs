//! The scene seen from above: terrain shading and contours, the planning space, obstacle
//! footprints and names, start and target.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{BUILDING, BUILDING_FILL, Chart2, FONT, Res, THREAT};
use super::geometry::{self, footprint};
use super::legend::{Entry, Swatch};
use crate::scenario::{GroundShape, Scenario, Shape};

/// Height colour of the terrain shading: light green (low) to brown (high).
pub(super) fn terrain_color(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let lerp = |a: u8, b: u8| {
        #[allow(
            clippy::cast_possible_truncation,
            clippy::cast_sign_loss,
            reason = "in 0..=255"
        )]
        let v = (f64::from(a) + (f64::from(b) - f64::from(a)) * t).round() as u8;
        v
    };
    RGBColor(lerp(222, 150), lerp(240, 110), lerp(206, 70))
}

/// Draws the terrain shading (inside the planning space) and the footprints of the obstacles
/// that stand still on a top-view chart; each obstacle's name goes above its footprint, or below where fewer points
/// of the `avoid` paths would run through it.
#[allow(
    clippy::too_many_lines,
    reason = "one layer after another: terrain, space, obstacles, names"
)]
pub(super) fn draw_scene_top(
    chart: &mut Chart2<'_, '_>,
    sc: &Scenario,
    avoid: &[&[(f64, f64)]],
    entries: &mut Vec<Entry>,
) -> Res<()> {
    let (a, b) = (sc.space.min, sc.space.max);
    if let Some(g) = &sc.ground
        && let GroundShape::Terrain { grid, .. } = &g.shape
        && let Some((lo, hi)) = geometry::terrain_range(&g.shape)
    {
        let span = (hi - lo).max(1e-9);
        let step_r = grid.rows.div_ceil(120).max(1);
        let step_c = grid.cols.div_ceil(120).max(1);
        let mut cells = Vec::new();
        for r in (0..grid.rows).step_by(step_r) {
            for c in (0..grid.cols).step_by(step_c) {
                let x = grid.x0 + (c as f64 - 0.5) * grid.cell;
                let y = grid.y0 + (r as f64 - 0.5) * grid.cell;
                let w = step_c as f64 * grid.cell;
                let h = step_r as f64 * grid.cell;
                // The cell cut to the planning space.
                let (xa, xb) = (x.max(a.x), (x + w).min(b.x));
                let (ya, yb) = (y.max(a.y), (y + h).min(b.y));
                if xa < xb && ya < yb {
                    let col = terrain_color((grid.at(r, c) - lo) / span);
                    cells.push(Rectangle::new([(xa, ya), (xb, yb)], col.filled()));
                }
            }
        }
        chart
            .draw_series(cells)?
            .label(format!("terrain {lo:.0} to {hi:.0} m (darker = higher)"))
            .legend(|(x, y)| {
                Rectangle::new([(x, y - 6), (x + 20, y + 6)], terrain_color(0.6).filled())
            });
        entries.push((
            format!("terrain {lo:.0} to {hi:.0} m (darker = higher)"),
            Swatch::Fill(terrain_color(0.6).to_rgba()),
        ));
        // Contours at round heights, about eight of them.
        let raw = span / 8.0;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 2.5, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        let levels: Vec<f64> = if step.is_finite() && step > 0.0 && hi - lo > 1e-6 {
            (1..=40)
                .map(|i| (lo / step).floor() * step + f64::from(i) * step)
                .take_while(|l| *l < hi)
                .collect()
        } else {
            Vec::new()
        };
        if !levels.is_empty() {
            let inside = |p: &(f64, f64)| (a.x..=b.x).contains(&p.0) && (a.y..=b.y).contains(&p.1);
            let mut segs = geometry::contours(grid, &levels, 200);
            segs.retain(|s| s.iter().all(inside));
            let style = RGBColor(120, 85, 50).mix(0.6).stroke_width(1);
            chart
                .draw_series(segs.iter().map(|s| PathElement::new(s.to_vec(), style)))?
                .label(format!("terrain contours every {step} m"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            entries.push((
                format!("terrain contours every {step} m"),
                Swatch::Line(RGBColor(120, 85, 50).mix(0.6), 1, false),
            ));
        }
    }
    chart
        .draw_series(DashedLineSeries::new(
            [(a.x, a.y), (b.x, a.y), (b.x, b.y), (a.x, b.y), (a.x, a.y)],
            6,
            4,
            RGBColor(90, 90, 90).stroke_width(1),
        ))?
        .label("planning space")
        .legend(|(x, y)| {
            PathElement::new(
                vec![(x, y), (x + 8, y)],
                RGBColor(90, 90, 90).stroke_width(1),
            )
        });
    entries.push((
        "planning space".into(),
        Swatch::Line(RGBColor(90, 90, 90).to_rgba(), 1, true),
    ));
    let mut buildings: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut threats: Vec<Vec<(f64, f64)>> = Vec::new();
    // (name, centre x, top y, bottom y) of each named obstacle.
    let mut names: Vec<(String, f64, f64, f64)> = Vec::new();
    for (i, o) in sc.obstacles.iter().enumerate() {
        // The obstacles that move, appear or vanish are drawn where they are at marked times
        // (`super::movers`), not where their shapes are written.
        if !o.motion.is_static() {
            continue;
        }
        let polys = footprint(&o.shape);
        if o.name != format!("obstacle[{i}]") {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            let (mut bottom, mut top) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in polys.iter().flatten() {
                lo = lo.min(p.0);
                hi = hi.max(p.0);
                bottom = bottom.min(p.1);
                top = top.max(p.1);
            }
            if top.is_finite() {
                names.push((o.name.clone(), 0.5 * (lo + hi), top, bottom));
            }
        }
        match o.shape {
            Shape::Ball { .. } => threats.extend(polys),
            _ => buildings.extend(polys),
        }
    }
    if !buildings.is_empty() {
        let fill = BUILDING_FILL.filled();
        chart
            .draw_series(buildings.iter().map(|p| Polygon::new(p.clone(), fill)))?
            .label("obstacle (footprint)")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill));
        entries.push((
            "obstacle (footprint)".into(),
            Swatch::Fill(BUILDING_FILL.to_rgba()),
        ));
        chart.draw_series(buildings.iter().filter(|p| p.len() > 3).map(|p| {
            let mut q = p.clone();
            q.push(p[0]);
            PathElement::new(q, BUILDING.stroke_width(1))
        }))?;
    }
    if !threats.is_empty() {
        let fill = THREAT.mix(0.35).filled();
        chart
            .draw_series(threats.iter().map(|p| Polygon::new(p.clone(), fill)))?
            .label("floating ball (threat zone)")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill));
        entries.push((
            "floating ball (threat zone)".into(),
            Swatch::Fill(THREAT.mix(0.35)),
        ));
        chart.draw_series(threats.iter().map(|p| {
            let mut q = p.clone();
            q.push(p[0]);
            PathElement::new(q, THREAT.stroke_width(1))
        }))?;
    }
    // Path points inside a label's box (pixels: about 7 px a character, 15 px high) standing
    // above (`up`) or below the anchor.
    let hits = |n: &str, anchor: (f64, f64), up: bool| {
        let half = 3.6 * n.chars().count() as f64 + 3.0;
        let (px, py) = chart.backend_coord(&anchor);
        let (y_lo, y_hi) = if up { (py - 16, py) } else { (py, py + 16) };
        avoid
            .iter()
            .flat_map(|p| p.iter())
            .filter(|q| {
                let (qx, qy) = chart.backend_coord(q);
                f64::from((qx - px).abs()) <= half && (y_lo..=y_hi).contains(&qy)
            })
            .count()
    };
    let labels: Vec<Text<'_, (f64, f64), String>> = names
        .into_iter()
        .map(|(n, x, top, bottom)| {
            let up = hits(&n, (x, top), true) <= hits(&n, (x, bottom), false);
            let (at, v) = if up {
                ((x, top), VPos::Bottom)
            } else {
                ((x, bottom), VPos::Top)
            };
            let style = (FONT, 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, v));
            Text::new(n, at, style)
        })
        .collect();
    chart.draw_series(labels)?;
    Ok(())
}

/// Marks the start (a green dot) and the target (a black cross).
pub(super) fn draw_start_target(
    chart: &mut Chart2<'_, '_>,
    sc: &Scenario,
    entries: &mut Vec<Entry>,
) -> Res<()> {
    let s = (sc.mission.start.x, sc.mission.start.y);
    let t = (sc.mission.target.x, sc.mission.target.y);
    let start_label = format!(
        "start ({:.0}, {:.0}, {:.0})",
        sc.mission.start.x, sc.mission.start.y, sc.mission.start.z
    );
    let target_label = format!(
        "target ({:.0}, {:.0}, {:.0})",
        sc.mission.target.x, sc.mission.target.y, sc.mission.target.z
    );
    entries.push((start_label.clone(), Swatch::Dot(GREEN)));
    entries.push((target_label.clone(), Swatch::Cross(BLACK)));
    chart
        .draw_series([Circle::new(s, 6, GREEN.filled())])?
        .label(start_label)
        .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
    chart
        .draw_series([Cross::new(t, 8, BLACK.stroke_width(3))])?
        .label(target_label)
        .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(3)));
    Ok(())
}
