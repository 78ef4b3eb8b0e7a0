//! `plan-3d.svg`: the plans among the obstacles' wireframes in 3-D.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{BUILDING, FONT, Res, THREAT, method_color, method_label};
use super::geometry::{self, wireframe};
use crate::scenario::{GroundShape, Scenario, Shape};

/// A face to fill: its depth from the screen (px), its corners in chart coordinates, its colour.
type Face = (i32, Vec<(f64, f64, f64)>, RGBAColor);

/// `plan-3d.svg`.
#[allow(clippy::too_many_lines, reason = "one chart, drawn layer by layer")]
pub(super) fn plan_3d(sc: &Scenario, plans: &[planner::Plan]) -> Res<String> {
    let (mut lo, mut hi) = (sc.space.min, sc.space.max);
    for p in plans.iter().flat_map(|p| p.samples.iter()) {
        lo = lo.inf(&p.p);
        hi = hi.sup(&p.p);
    }
    let horizontal = (hi.x - lo.x).max(hi.y - lo.y);
    // Horizontal axes to scale; the height drawn up to 3 times taller than true scale.
    let exaggeration = (horizontal / (hi.z - lo.z)).min(3.0);
    let side = 520.0;
    #[allow(
        clippy::cast_possible_truncation,
        reason = "pixel sizes of a few hundred"
    )]
    let pixels = (
        (side * (hi.x - lo.x) / horizontal).max(60.0) as i32,
        (side * exaggeration * (hi.z - lo.z) / horizontal).max(60.0) as i32,
        (side * (hi.y - lo.y) / horizontal).max(60.0) as i32,
    );
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (900, 680)).into_drawing_area();
        root.fill(&WHITE)?;
        let caption = if exaggeration > 1.05 {
            format!(
                "{}: plans in 3-D (height drawn x{exaggeration:.1})",
                sc.name
            )
        } else {
            format!("{}: plans in 3-D", sc.name)
        };
        let mut chart = ChartBuilder::on(&root)
            .caption(caption, (FONT, 22))
            .margin(20)
            .build_cartesian_3d(lo.x..hi.x, lo.z..hi.z, -hi.y..-lo.y)?;
        chart.set_3d_pixel_range(pixels);
        chart.with_projection(|mut pb| {
            pb.yaw = 0.65;
            pb.pitch = 0.3;
            pb.scale = 0.85;
            pb.into_matrix()
        });
        let fx = |v: &f64| format!("x {v:.0} m");
        let fz = |v: &f64| format!("z {v:.0} m");
        // The first y label would sit on the last x label at the near corner: leave it out.
        let y_first = lo.y;
        let fy = move |v: &f64| {
            if (-v - y_first).abs() <= 1e-9 * (1.0 + y_first.abs()) {
                String::new()
            } else {
                format!("y {:.0} m", -v)
            }
        };
        chart
            .configure_axes()
            .light_grid_style(RGBColor(235, 235, 235))
            .label_style((FONT, 12))
            .x_formatter(&fx)
            .y_formatter(&fz)
            .z_formatter(&fy)
            .x_labels(5)
            .y_labels(4)
            .z_labels(5)
            .draw()?;
        // plotters' third axis points towards the viewer when its second is up: world y is its
        // negative, so that x, y, z stay a right-handed frame on the page.
        let to3 = |p: &nalgebra::Vector3<f64>| (p.x, p.z, -p.y);
        let mut groups: Vec<(&str, RGBAColor, Vec<geometry::Polyline3>)> = Vec::new();
        if let Some(g) = &sc.ground
            && let GroundShape::Terrain { grid, .. } = &g.shape
        {
            let lines = geometry::terrain_wireframe(grid, 24);
            groups.push(("terrain", RGBColor(150, 120, 80).mix(0.5), lines));
        }
        let mut buildings = Vec::new();
        let mut threats = Vec::new();
        let mut names = Vec::new();
        for (i, o) in sc.obstacles.iter().enumerate() {
            let w = wireframe(&o.shape);
            // A named obstacle's name stands over the centre of its top.
            let pts = w.iter().flatten();
            let top = pts.clone().map(|p| p.z).fold(f64::NEG_INFINITY, f64::max);
            let n = pts.clone().count();
            if o.name != format!("obstacle[{i}]") && n > 0 && top.is_finite() {
                let c = pts.fold(nalgebra::Vector3::zeros(), |a, p| a + p) / n as f64;
                names.push((o.name.clone(), nalgebra::Vector3::new(c.x, c.y, top)));
            }
            match o.shape {
                Shape::Ball { .. } => threats.extend(w),
                _ => buildings.extend(w),
            }
        }
        groups.push(("obstacles", BUILDING.mix(0.8), buildings));
        groups.push(("floating balls", THREAT.mix(0.8), threats));
        for (label, color, lines) in groups.into_iter().filter(|g| !g.2.is_empty()) {
            let style = color.stroke_width(1);
            chart
                .draw_series(
                    lines
                        .iter()
                        .map(|l| PathElement::new(l.iter().map(to3).collect::<Vec<_>>(), style)),
                )?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        // Solid faces of the cuboids, shaded by the way they face (tops lightest) and drawn
        // farthest first (painter's order), under the wireframes' edges and the paths.
        let mut faces: Vec<Face> = Vec::new();
        for o in &sc.obstacles {
            if let Shape::Cuboid {
                center,
                half_extents,
                rotation_deg,
            } = &o.shape
            {
                let c = geometry::cuboid_corners(center, half_extents, rotation_deg);
                let quads: [([usize; 4], u8); 6] = [
                    ([0, 2, 6, 4], 150),
                    ([1, 3, 7, 5], 150),
                    ([0, 1, 5, 4], 175),
                    ([2, 3, 7, 6], 175),
                    ([0, 1, 3, 2], 120),
                    ([4, 5, 7, 6], 215),
                ];
                for (q, grey) in quads {
                    let mid = q.iter().map(|&i| c[i]).sum::<nalgebra::Vector3<f64>>() / 4.0;
                    let (x, y, z) = to3(&mid);
                    let depth = chart.as_coord_spec().projected_depth(&x, &y, &z);
                    let pts = q.iter().map(|&i| to3(&c[i])).collect();
                    faces.push((depth, pts, RGBColor(grey, grey, grey).mix(0.55)));
                }
            }
        }
        faces.sort_by_key(|f| std::cmp::Reverse(f.0));
        chart.draw_series(
            faces
                .into_iter()
                .map(|(_, pts, col)| Polygon::new(pts, col.filled())),
        )?;
        // Depth cues: each path's shadow on the ground and drop lines to it, about 16 a path.
        let field = sc.field();
        let below = |p: &nalgebra::Vector3<f64>| {
            let g = field.ground_height(p.x, p.y).unwrap_or(lo.z).max(lo.z);
            nalgebra::Vector3::new(p.x, p.y, g)
        };
        let shade = RGBColor(120, 120, 120);
        for plan in plans {
            let c = method_color(plan.method).mix(0.35);
            chart.draw_series(LineSeries::new(
                plan.samples.iter().map(|s| to3(&below(&s.p))),
                shade.mix(0.5).stroke_width(2),
            ))?;
            let every = plan.samples.len().div_ceil(16).max(1);
            chart.draw_series(plan.samples.iter().step_by(every).map(|s| {
                PathElement::new(vec![to3(&s.p), to3(&below(&s.p))], c.stroke_width(1))
            }))?;
        }
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64, f64), i32>>())?
            .label("ground shadow of a plan, drop lines to it")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], shade.mix(0.5).stroke_width(2))
            });
        chart.draw_series(names.into_iter().map(|(n, at)| {
            let style = (FONT, 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            Text::new(n, to3(&at), style)
        }))?;
        for plan in plans {
            let c = method_color(plan.method);
            chart
                .draw_series(LineSeries::new(
                    plan.samples.iter().map(|s| to3(&s.p)),
                    c.stroke_width(2),
                ))?
                .label(method_label(plan))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        chart
            .draw_series([Circle::new(to3(&sc.mission.start), 6, GREEN.filled())])?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
        chart
            .draw_series([Cross::new(
                to3(&sc.mission.target),
                8,
                BLACK.stroke_width(3),
            )])?
            .label("target")
            .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(3)));
        for plan in plans
            .iter()
            .filter(|p| p.status != planner::Status::Arrived)
        {
            if let Some(end) = plan.samples.last() {
                let c = method_color(plan.method);
                chart
                    .draw_series([
                        TriangleMarker::new(to3(&end.p), 11, WHITE.filled()),
                        TriangleMarker::new(to3(&end.p), 8, c.filled()),
                    ])?
                    .label(format!("{} stops here ({})", plan.method, plan.status))
                    .legend(move |(x, y)| TriangleMarker::new((x + 10, y), 6, c.filled()));
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()?;
        root.present()?;
    }
    Ok(buf)
}
