//! SVG plots of plans and flights, drawn with plotters' SVG backend.
//!
//! Text is written as SVG `<text>` elements and laid out by plotters' built-in size estimate,
//! so no font file or system library is needed; the viewer renders the text.
//!
//! Files (interfaces.md section 4):
//! * `plan-top.svg`: the plans over the obstacles seen from above (footprints of cuboids with
//!   their rotation, balls, cylinders, compound parts, hulls, meshes; terrain shaded by height),
//!   start and target marked, a stuck plan's dead point marked;
//! * `plan-3d.svg`: the same in 3-D (wireframes);
//! * `profiles.svg`: speed `|v|`, acceleration `|a|` and control `|u|` against time, with the
//!   bound `u_max`;
//! * after `track`, `track.svg`: the flown path against the plan from above, the altitude
//!   against time, and the tracking error against time.

mod geometry;

pub use geometry::{footprint, hull2, wireframe};

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::output::{OutputFile, TrackRow};
use crate::scenario::{GroundShape, Scenario, Shape};

/// A plot could not be drawn (an internal failure: the backend writes to memory).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot draw the plot `{file}`: {message}")]
pub struct PlotError {
    /// The plot's file name.
    pub file: String,
    /// The backend's message.
    pub message: String,
}

/// Colour of the traditional APF's plan.
pub const TRADITIONAL: RGBColor = RGBColor(214, 39, 40);
/// Colour of the improved method's plan.
pub const IMPROVED: RGBColor = RGBColor(31, 119, 180);
/// Colour of the flown path.
pub const FLOWN: RGBColor = RGBColor(44, 160, 44);
const BUILDING: RGBColor = RGBColor(105, 105, 105);
const BUILDING_FILL: RGBColor = RGBColor(178, 178, 178);
const THREAT: RGBColor = RGBColor(255, 127, 14);
const GUIDED: RGBColor = RGBColor(44, 160, 44);
const FONT: &str = "sans-serif";

fn method_color(m: planner::Method) -> RGBColor {
    match m {
        planner::Method::Traditional => TRADITIONAL,
        planner::Method::Improved => IMPROVED,
        planner::Method::Guided => GUIDED,
    }
}

fn method_label(p: &planner::Plan) -> String {
    let name = match p.method {
        planner::Method::Traditional => "traditional APF",
        planner::Method::Improved => "improved method",
        planner::Method::Guided => "guided improved method",
    };
    format!(
        "{name}: {}, {:.1} m, {} steps",
        p.status, p.metrics.path_length_m, p.metrics.steps
    )
}

type Res<T> = Result<T, String>;

/// A 2-D chart on the SVG backend.
type Chart2<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

fn e2s<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// The x-y extent drawn: the space, grown to hold every planned point.
fn xy_extent(sc: &Scenario, plans: &[&[(f64, f64)]]) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (
        sc.space.min.x,
        sc.space.max.x,
        sc.space.min.y,
        sc.space.max.y,
    );
    for path in plans {
        for &(x, y) in *path {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    let pad = 0.02 * (x1 - x0).max(y1 - y0);
    (x0 - pad, x1 + pad, y0 - pad, y1 + pad)
}

/// Plot-area size with (nearly) equal scales on x and y.
fn equal_aspect(x0: f64, x1: f64, y0: f64, y1: f64, width: u32) -> (u32, u32) {
    let ratio = ((y1 - y0) / (x1 - x0)).clamp(0.3, 1.6);
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "clamped ratio"
    )]
    let h = (f64::from(width) * ratio) as u32;
    (width, h)
}

/// Height colour of the terrain shading: light green (low) to brown (high).
fn terrain_color(t: f64) -> RGBColor {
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

/// Draws the terrain shading and the obstacle footprints on a top-view chart.
#[allow(
    clippy::too_many_lines,
    reason = "one layer after another: terrain, space, obstacles, names"
)]
fn draw_scene_top(chart: &mut Chart2<'_, '_>, sc: &Scenario, entries: &mut Vec<Entry>) -> Res<()> {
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
                let col = terrain_color((grid.at(r, c) - lo) / span);
                cells.push(Rectangle::new([(x, y), (x + w, y + h)], col.filled()));
            }
        }
        chart
            .draw_series(cells)
            .map_err(e2s)?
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
            let segs = geometry::contours(grid, &levels, 200);
            let style = RGBColor(120, 85, 50).mix(0.6).stroke_width(1);
            chart
                .draw_series(segs.iter().map(|s| PathElement::new(s.to_vec(), style)))
                .map_err(e2s)?
                .label(format!("terrain contours every {step} m"))
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
            entries.push((
                format!("terrain contours every {step} m"),
                Swatch::Line(RGBColor(120, 85, 50).mix(0.6), 1, false),
            ));
        }
    }
    let (a, b) = (sc.space.min, sc.space.max);
    chart
        .draw_series(DashedLineSeries::new(
            [(a.x, a.y), (b.x, a.y), (b.x, b.y), (a.x, b.y), (a.x, a.y)],
            6,
            4,
            RGBColor(90, 90, 90).stroke_width(1),
        ))
        .map_err(e2s)?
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
    let mut names: Vec<(String, (f64, f64))> = Vec::new();
    for (i, o) in sc.obstacles.iter().enumerate() {
        let polys = footprint(&o.shape);
        if o.name != format!("obstacle[{i}]") {
            // The name sits centred just above the footprint's top.
            let (mut lo, mut hi, mut top) = (f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
            for p in polys.iter().flatten() {
                lo = lo.min(p.0);
                hi = hi.max(p.0);
                top = top.max(p.1);
            }
            if top.is_finite() {
                names.push((o.name.clone(), (0.5 * (lo + hi), top)));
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
            .draw_series(buildings.iter().map(|p| Polygon::new(p.clone(), fill)))
            .map_err(e2s)?
            .label("obstacle (footprint)")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill));
        entries.push((
            "obstacle (footprint)".into(),
            Swatch::Fill(BUILDING_FILL.to_rgba()),
        ));
        chart
            .draw_series(buildings.iter().filter(|p| p.len() > 3).map(|p| {
                let mut q = p.clone();
                q.push(p[0]);
                PathElement::new(q, BUILDING.stroke_width(1))
            }))
            .map_err(e2s)?;
    }
    if !threats.is_empty() {
        let fill = THREAT.mix(0.35).filled();
        chart
            .draw_series(threats.iter().map(|p| Polygon::new(p.clone(), fill)))
            .map_err(e2s)?
            .label("floating ball (threat zone)")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 20, y + 6)], fill));
        entries.push((
            "floating ball (threat zone)".into(),
            Swatch::Fill(THREAT.mix(0.35)),
        ));
        chart
            .draw_series(threats.iter().map(|p| {
                let mut q = p.clone();
                q.push(p[0]);
                PathElement::new(q, THREAT.stroke_width(1))
            }))
            .map_err(e2s)?;
    }
    chart
        .draw_series(names.into_iter().map(|(n, at)| {
            let style = (FONT, 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Bottom));
            Text::new(n, at, style)
        }))
        .map_err(e2s)?;
    Ok(())
}

fn draw_start_target(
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
        .draw_series([Circle::new(s, 6, GREEN.filled())])
        .map_err(e2s)?
        .label(start_label)
        .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
    chart
        .draw_series([Cross::new(t, 8, BLACK.stroke_width(3))])
        .map_err(e2s)?
        .label(target_label)
        .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(3)));
    Ok(())
}

fn legend<'a, 'b: 'a>(chart: &mut Chart2<'a, 'b>, position: SeriesLabelPosition) -> Res<()> {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font((FONT, 14))
        .draw()
        .map_err(e2s)
}

/// Width of a legend drawn beside a chart, px.
const LEGEND_WIDTH: u32 = 360;

/// How a legend entry is drawn.
#[derive(Clone, Copy)]
enum Swatch {
    /// A line of this colour and width, dashed or not.
    Line(RGBAColor, u32, bool),
    /// A filled box.
    Fill(RGBAColor),
    /// A filled dot.
    Dot(RGBColor),
    /// A cross.
    Cross(RGBColor),
    /// A filled triangle.
    Triangle(RGBColor),
}

/// One line of a legend drawn beside a chart.
type Entry = (String, Swatch);

/// Draws a legend box with its top-left corner at `(x, y)` (pixels of `area`).
fn draw_legend(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    (x, y): (i32, i32),
    entries: &[Entry],
) -> Res<()> {
    let row = 22;
    let n = i32::try_from(entries.len()).unwrap_or(0);
    let w = i32::try_from(LEGEND_WIDTH).unwrap_or(360) - 20;
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + n * row + 10)],
        WHITE.filled(),
    ))
    .map_err(e2s)?;
    area.draw(&Rectangle::new(
        [(x, y), (x + w, y + n * row + 10)],
        BLACK.stroke_width(1),
    ))
    .map_err(e2s)?;
    let mut cy = y + 5 + row / 2;
    for (label, swatch) in entries {
        let (sx, ex) = (x + 10, x + 34);
        match *swatch {
            Swatch::Line(c, width, false) => area.draw(&PathElement::new(
                vec![(sx, cy), (ex, cy)],
                c.stroke_width(width),
            )),
            Swatch::Line(c, width, true) => {
                area.draw(&PathElement::new(
                    vec![(sx, cy), (sx + 8, cy)],
                    c.stroke_width(width),
                ))
                .map_err(e2s)?;
                area.draw(&PathElement::new(
                    vec![(sx + 14, cy), (ex, cy)],
                    c.stroke_width(width),
                ))
            }
            Swatch::Fill(c) => area.draw(&Rectangle::new([(sx, cy - 6), (ex, cy + 6)], c.filled())),
            Swatch::Dot(c) => area.draw(&Circle::new((sx + 12, cy), 5, c.filled())),
            Swatch::Cross(c) => area.draw(&Cross::new((sx + 12, cy), 6, c.stroke_width(3))),
            Swatch::Triangle(c) => area.draw(&TriangleMarker::new((sx + 12, cy), 6, c.filled())),
        }
        .map_err(e2s)?;
        let style = (FONT, 14)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(label.clone(), (ex + 8, cy), style))
            .map_err(e2s)?;
        cy += row;
    }
    Ok(())
}

/// True if `p` is inside the polygon (even-odd rule).
fn in_polygon(poly: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut inside = false;
    let mut j = poly.len().wrapping_sub(1);
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[j]);
        if (a.1 > p.1) != (b.1 > p.1) && p.0 < (b.0 - a.0) * (p.1 - a.1) / (b.1 - a.1) + a.0 {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// The corner of the plot area (45% wide, 35% high) that the paths and obstacle footprints
/// cover least (cells holding a path point or a polygon vertex, or whose centre lies in a
/// footprint), measured on a 12 x 12 grid of cells per corner; the upper left on ties.
fn emptiest_corner(
    paths: &[&[(f64, f64)]],
    polygons: &[Vec<(f64, f64)>],
    (x0, x1, y0, y1): (f64, f64, f64, f64),
) -> SeriesLabelPosition {
    const N: usize = 12;
    let (w, h) = (0.45 * (x1 - x0), 0.35 * (y1 - y0));
    let corners = [
        (SeriesLabelPosition::UpperLeft, x0, y1 - h),
        (SeriesLabelPosition::UpperRight, x1 - w, y1 - h),
        (SeriesLabelPosition::LowerLeft, x0, y0),
        (SeriesLabelPosition::LowerRight, x1 - w, y0),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperLeft);
    for (pos, cx, cy) in corners {
        let mut busy = [[false; N]; N];
        let vertices = polygons.iter().flat_map(|p| p.iter());
        for &(x, y) in paths.iter().flat_map(|p| p.iter()).chain(vertices) {
            let (u, v) = ((x - cx) / w, (y - cy) / h);
            if (0.0..1.0).contains(&u) && (0.0..1.0).contains(&v) {
                #[allow(
                    clippy::cast_possible_truncation,
                    clippy::cast_sign_loss,
                    reason = "in 0..N"
                )]
                let (i, j) = ((u * N as f64) as usize, (v * N as f64) as usize);
                busy[i][j] = true;
            }
        }
        let mut n = 0;
        for (i, col) in busy.iter().enumerate() {
            for (j, &b) in col.iter().enumerate() {
                let c = (
                    cx + (i as f64 + 0.5) * w / N as f64,
                    cy + (j as f64 + 0.5) * h / N as f64,
                );
                if b || polygons.iter().any(|p| in_polygon(p, c)) {
                    n += 1;
                }
            }
        }
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

/// The obstacle footprints of the scene.
fn scene_polygons(sc: &Scenario) -> Vec<Vec<(f64, f64)>> {
    sc.obstacles
        .iter()
        .flat_map(|o| footprint(&o.shape))
        .collect()
}

fn xy(plan: &planner::Plan) -> Vec<(f64, f64)> {
    plan.samples.iter().map(|s| (s.p.x, s.p.y)).collect()
}

/// `plan-top.svg`.
fn plan_top(sc: &Scenario, plans: &[planner::Plan]) -> Res<String> {
    let paths: Vec<Vec<(f64, f64)>> = plans.iter().map(xy).collect();
    let refs: Vec<&[(f64, f64)]> = paths.iter().map(Vec::as_slice).collect();
    let (x0, x1, y0, y1) = xy_extent(sc, &refs);
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 760);
    let mut buf = String::new();
    {
        // The legend stands right of the map, so that it hides nothing.
        let root = SVGBackend::with_string(&mut buf, (pw + 105 + LEGEND_WIDTH, ph + 115))
            .into_drawing_area();
        root.fill(&WHITE).map_err(e2s)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{}: plans seen from above", sc.name), (FONT, 22))
            .margin(15)
            .margin_right(15 + LEGEND_WIDTH)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(e2s)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .light_line_style(RGBColor(238, 238, 238))
            .label_style((FONT, 14))
            .draw()
            .map_err(e2s)?;
        let mut entries = Vec::new();
        draw_scene_top(&mut chart, sc, &mut entries)?;
        for (plan, path) in plans.iter().zip(&paths) {
            let c = method_color(plan.method);
            chart
                .draw_series(LineSeries::new(path.iter().copied(), c.stroke_width(2)))
                .map_err(e2s)?;
            entries.push((method_label(plan), Swatch::Line(c.to_rgba(), 2, false)));
            if plan.status != planner::Status::Arrived
                && let Some(&end) = path.last()
            {
                chart
                    .draw_series([TriangleMarker::new(end, 8, c.filled())])
                    .map_err(e2s)?;
                entries.push((
                    format!("{} stops here ({})", plan.method, plan.status),
                    Swatch::Triangle(c),
                ));
            }
        }
        draw_start_target(&mut chart, sc, &mut entries)?;
        // The legend stands in the margin right of the plotting area.
        let (w, _) = chart.plotting_area().dim_in_pixel();
        let (x_off, _) = chart.plotting_area().get_base_pixel();
        let x = x_off + i32::try_from(w).unwrap_or(0) + 15;
        draw_legend(&root, (x, 60), &entries)?;
        root.present().map_err(e2s)?;
    }
    Ok(buf)
}

/// `plan-3d.svg`.
#[allow(clippy::too_many_lines, reason = "one chart, drawn layer by layer")]
fn plan_3d(sc: &Scenario, plans: &[planner::Plan]) -> Res<String> {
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
        root.fill(&WHITE).map_err(e2s)?;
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
            .build_cartesian_3d(lo.x..hi.x, lo.z..hi.z, -hi.y..-lo.y)
            .map_err(e2s)?;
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
            .draw()
            .map_err(e2s)?;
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
        for o in &sc.obstacles {
            let w = wireframe(&o.shape);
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
                )
                .map_err(e2s)?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
        }
        for plan in plans {
            let c = method_color(plan.method);
            chart
                .draw_series(LineSeries::new(
                    plan.samples.iter().map(|s| to3(&s.p)),
                    c.stroke_width(2),
                ))
                .map_err(e2s)?
                .label(method_label(plan))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        chart
            .draw_series([Circle::new(to3(&sc.mission.start), 6, GREEN.filled())])
            .map_err(e2s)?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, GREEN.filled()));
        chart
            .draw_series([Cross::new(
                to3(&sc.mission.target),
                8,
                BLACK.stroke_width(3),
            )])
            .map_err(e2s)?
            .label("target")
            .legend(|(x, y)| Cross::new((x + 10, y), 6, BLACK.stroke_width(3)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, 14))
            .draw()
            .map_err(e2s)?;
        root.present().map_err(e2s)?;
    }
    Ok(buf)
}

/// One series of a time panel: `(label, colour, dashed, points)`.
type Series = (String, RGBColor, bool, Vec<(f64, f64)>);

/// A panel of time series against `t` in `[0, t_end]`; the y range runs from 0 to the data's
/// maximum times `headroom`, which leaves room for the legend in the upper right.
fn time_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    title: &str,
    y_desc: &str,
    series: &[Series],
    t_end: f64,
    headroom: f64,
) -> Res<()> {
    let y_max = series
        .iter()
        .flat_map(|s| s.3.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    // Head room above the data for the legend in the upper right.
    let y_top = if y_max > 0.0 { y_max * headroom } else { 1.0 };
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..t_end.max(1e-9), 0.0..y_top)
        .map_err(e2s)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_desc)
        .light_line_style(RGBColor(238, 238, 238))
        .label_style((FONT, 13))
        .draw()
        .map_err(e2s)?;
    for (label, c, dashed, pts) in series {
        let c = *c;
        if *dashed {
            chart
                .draw_series(DashedLineSeries::new(
                    pts.iter().copied(),
                    8,
                    5,
                    c.stroke_width(2),
                ))
                .map_err(e2s)?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 8, y)], c.stroke_width(2))
                });
        } else {
            chart
                .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))
                .map_err(e2s)?
                .label(label.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
    }
    legend(&mut chart, SeriesLabelPosition::UpperRight)
}

/// `profiles.svg`: speed, acceleration and control norm against time.
fn profiles(sc: &Scenario, plans: &[planner::Plan]) -> Res<String> {
    let t_end = plans
        .iter()
        .filter_map(|p| p.samples.last().map(|s| s.t))
        .fold(0.0, f64::max);
    // The last sample carries no applied a and u: draw a and u over the steps only.
    let steps = |p: &planner::Plan| p.samples.len().saturating_sub(1).max(1);
    let mk = |f: &dyn Fn(&planner::Sample) -> f64, all: bool| -> Vec<Series> {
        plans
            .iter()
            .map(|p| {
                let n = if all { p.samples.len() } else { steps(p) };
                (
                    match p.method {
                        planner::Method::Traditional => "traditional APF".to_owned(),
                        planner::Method::Improved => "improved method".to_owned(),
                        planner::Method::Guided => "guided improved method".to_owned(),
                    },
                    method_color(p.method),
                    false,
                    p.samples.iter().take(n).map(|s| (s.t, f(s))).collect(),
                )
            })
            .collect()
    };
    let speed = mk(&|s| s.v.norm(), true);
    let accel = mk(&|s| s.a.norm(), false);
    let mut control = mk(&|s| s.u.norm(), false);
    let bound = match sc.vehicle.control_bound {
        planner::ControlBound::Ball => sc.vehicle.u_max,
        // A box of half-width u_max bounds |u| by sqrt(3) u_max.
        planner::ControlBound::Box | planner::ControlBound::PaperClip => {
            sc.vehicle.u_max * 3f64.sqrt()
        }
    };
    // The bound first, so that a plan riding on it is drawn on top.
    control.insert(
        0,
        (
            format!("bound on |u|: {bound:.3} m/s²"),
            RGBColor(110, 110, 110),
            true,
            vec![(0.0, bound), (t_end, bound)],
        ),
    );
    let mut buf = String::new();
    {
        let root = SVGBackend::with_string(&mut buf, (900, 900)).into_drawing_area();
        root.fill(&WHITE).map_err(e2s)?;
        let root = root
            .titled(
                &format!("{}: speed, acceleration and control against time", sc.name),
                (FONT, 22),
            )
            .map_err(e2s)?;
        let panels = root.split_evenly((3, 1));
        time_panel(&panels[0], "speed |v|", "|v| (m/s)", &speed, t_end, 1.45)?;
        time_panel(
            &panels[1],
            "total acceleration |a| = |r + u|",
            "|a| (m/s²)",
            &accel,
            t_end,
            1.45,
        )?;
        time_panel(
            &panels[2],
            "additional control |u|",
            "|u| (m/s²)",
            &control,
            t_end,
            1.9,
        )?;
        root.present().map_err(e2s)?;
    }
    Ok(buf)
}

/// `track.svg`: flown path against the plan (from above), altitude and error against time.
#[allow(clippy::too_many_lines, reason = "three panels of one figure")]
fn track_plot(sc: &Scenario, plan: &planner::Plan, rows: &[TrackRow]) -> Res<String> {
    let plan_xy = xy(plan);
    let flown_xy: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| (r.position[0], r.position[1]))
        .collect();
    let (x0, x1, y0, y1) = xy_extent(sc, &[&plan_xy, &flown_xy]);
    let (pw, ph) = equal_aspect(x0, x1, y0, y1, 560);
    let t_end = rows
        .last()
        .map_or(0.0, |r| r.t)
        .max(plan.samples.last().map_or(0.0, |s| s.t));
    let max_err = rows.iter().map(|r| r.error).fold(0.0, f64::max);
    let mut buf = String::new();
    {
        let width = pw + 105 + 560;
        let height = (ph + 115).max(700);
        let root = SVGBackend::with_string(&mut buf, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(e2s)?;
        let root = root
            .titled(
                &format!("{}: quadrotor flight along the improved plan", sc.name),
                (FONT, 22),
            )
            .map_err(e2s)?;
        let (left, right) = root.split_horizontally(pw + 105);
        {
            let mut chart = ChartBuilder::on(&left)
                .caption("seen from above", (FONT, 18))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(75)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(e2s)?;
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .light_line_style(RGBColor(238, 238, 238))
                .label_style((FONT, 13))
                .draw()
                .map_err(e2s)?;
            let mut entries = Vec::new();
            draw_scene_top(&mut chart, sc, &mut entries)?;
            chart
                .draw_series(LineSeries::new(
                    plan_xy.iter().copied(),
                    IMPROVED.stroke_width(3),
                ))
                .map_err(e2s)?
                .label("plan (improved method)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], IMPROVED.stroke_width(3))
                });
            chart
                .draw_series(DashedLineSeries::new(
                    flown_xy.iter().copied(),
                    6,
                    4,
                    FLOWN.stroke_width(2),
                ))
                .map_err(e2s)?
                .label("flown by the quadrotor")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 8, y)], FLOWN.stroke_width(2)));
            draw_start_target(&mut chart, sc, &mut entries)?;
            let markers = [
                (sc.mission.start.x, sc.mission.start.y),
                (sc.mission.target.x, sc.mission.target.y),
            ];
            let crowd: [&[(f64, f64)]; 3] = [&plan_xy, &flown_xy, &markers];
            let corner = emptiest_corner(&crowd, &scene_polygons(sc), (x0, x1, y0, y1));
            legend(&mut chart, corner)?;
        }
        let panels = right.split_evenly((2, 1));
        let mut alt = vec![
            (
                "plan z".to_owned(),
                IMPROVED,
                false,
                plan.samples.iter().map(|s| (s.t, s.p.z)).collect(),
            ),
            (
                "flown z".to_owned(),
                FLOWN,
                true,
                rows.iter().map(|r| (r.t, r.position[2])).collect(),
            ),
        ];
        let ground: Vec<(f64, f64)> = plan
            .samples
            .iter()
            .filter_map(|s| sc.field().ground_height(s.p.x, s.p.y).map(|h| (s.t, h)))
            .collect();
        if !ground.is_empty() {
            alt.push((
                "ground below the plan".to_owned(),
                RGBColor(150, 110, 70),
                false,
                ground,
            ));
        }
        time_panel(&panels[0], "altitude", "z (m)", &alt, t_end, 1.45)?;
        let err = vec![(
            format!("|flown - plan|, max {max_err:.2} m"),
            FLOWN,
            false,
            rows.iter().map(|r| (r.t, r.error)).collect(),
        )];
        time_panel(&panels[1], "tracking error", "error (m)", &err, t_end, 1.45)?;
        root.present().map_err(e2s)?;
    }
    Ok(buf)
}

fn named(file: &str, r: Res<String>) -> Result<OutputFile, PlotError> {
    r.map(|s| OutputFile::text(file, s))
        .map_err(|message| PlotError {
            file: file.to_owned(),
            message,
        })
}

/// The plots of `plan`: `plan-top.svg`, `plan-3d.svg`, `profiles.svg`.
///
/// # Errors
/// [`PlotError`] if the backend fails (it draws into memory, so this is an internal error).
pub fn plan_plots(sc: &Scenario, plans: &[planner::Plan]) -> Result<Vec<OutputFile>, PlotError> {
    Ok(vec![
        named("plan-top.svg", plan_top(sc, plans))?,
        named("plan-3d.svg", plan_3d(sc, plans))?,
        named("profiles.svg", profiles(sc, plans))?,
    ])
}

/// The plot of `track`: `track.svg`.
///
/// # Errors
/// [`PlotError`] if the backend fails.
pub fn track_plots(
    sc: &Scenario,
    plan: &planner::Plan,
    rows: &[TrackRow],
) -> Result<Vec<OutputFile>, PlotError> {
    Ok(vec![named("track.svg", track_plot(sc, plan, rows))?])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    /// A plan along straight legs through `via`, sampled every second (a drawing fixture: the
    /// planner's own output is drawn by the binary's tests).
    fn fixture(
        method: planner::Method,
        status: planner::Status,
        via: &[Vector3<f64>],
    ) -> planner::Plan {
        let mut pts = Vec::new();
        for w in via.windows(2) {
            #[allow(
                clippy::cast_possible_truncation,
                clippy::cast_sign_loss,
                reason = "a few hundred"
            )]
            let n = ((w[1] - w[0]).norm() / 5.0).ceil().max(1.0) as usize;
            for i in 0..n {
                pts.push(w[0] + (w[1] - w[0]) * (i as f64 / n as f64));
            }
        }
        pts.push(*via.last().unwrap());
        let samples: Vec<planner::Sample> = pts
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let v = if k + 1 < pts.len() {
                    pts[k + 1] - p
                } else {
                    Vector3::zeros()
                };
                planner::Sample {
                    k,
                    t: k as f64,
                    p: *p,
                    v,
                    a: Vector3::new(0.1, 0.0, 0.0) * (k as f64 * 0.1).sin(),
                    u: Vector3::new(0.05, 0.0, 0.0) * (k as f64 * 0.05).cos(),
                }
            })
            .collect();
        planner::Plan {
            method,
            status,
            reason: "fixture".into(),
            metrics: planner::Metrics {
                steps: samples.len() - 1,
                flight_time_s: (samples.len() - 1) as f64,
                path_length_m: 0.0,
                final_distance_m: 0.0,
                min_clearance_m: 1.0,
                max_speed_mps: 5.0,
                max_accel_mps2: 0.1,
                max_control_mps2: 0.05,
                cost: planner::Cost::default(),
            },
            samples,
            plan_time_ms: 0.0,
            iterations: None,
        }
    }

    fn scene() -> Scenario {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/data/all-kinds.toml");
        crate::scenario::load(&path).unwrap()
    }

    fn texts(svg: &str) -> Vec<String> {
        let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        doc.descendants()
            .filter(|n| n.has_tag_name("text"))
            .filter_map(|n| n.text().map(str::to_owned))
            .collect()
    }

    #[test]
    fn plots_are_well_formed_with_their_series() {
        let sc = scene();
        let s = sc.mission.start;
        let t = sc.mission.target;
        let plans = vec![
            fixture(
                planner::Method::Traditional,
                planner::Status::Stuck,
                &[s, Vector3::new(250.0, 420.0, 30.0)],
            ),
            fixture(
                planner::Method::Improved,
                planner::Status::Arrived,
                &[s, Vector3::new(250.0, 480.0, 30.0), t],
            ),
        ];
        let files = plan_plots(&sc, &plans).unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["plan-top.svg", "plan-3d.svg", "profiles.svg"]);
        let rows: Vec<TrackRow> = plans[1]
            .samples
            .iter()
            .map(|x| TrackRow {
                t: x.t,
                reference: [x.p.x, x.p.y, x.p.z],
                position: [x.p.x + 0.5, x.p.y, x.p.z],
                attitude_deg: [0.0; 3],
                error: 0.5,
            })
            .collect();
        let track = track_plots(&sc, &plans[1], &rows).unwrap();
        if let Ok(dir) = std::env::var("APFPLAN_PLOT_DIR") {
            for f in files.iter().chain(&track) {
                std::fs::write(std::path::Path::new(&dir).join(&f.name), &f.bytes).unwrap();
            }
        }
        let text = |i: usize| texts(std::str::from_utf8(&files[i].bytes).unwrap()).join("\n");
        let top = text(0);
        for needle in [
            "traditional APF: stuck",
            "improved method: arrived",
            "start (0, 300, 5)",
            "target (600, 600, 40)",
            "x (m)",
            "y (m)",
            "terrain",
            "rotated-building",
            "floating ball (threat zone)",
            "obstacle (footprint)",
        ] {
            assert!(
                top.contains(needle),
                "plan-top.svg lacks `{needle}`:\n{top}"
            );
        }
        let view = text(1);
        for needle in [
            "traditional APF",
            "improved method",
            "obstacles",
            "floating balls",
            "terrain",
            "start",
            "target",
        ] {
            assert!(view.contains(needle), "plan-3d.svg lacks `{needle}`");
        }
        let prof = text(2);
        for needle in [
            "|v| (m/s)",
            "|a| (m/s²)",
            "|u| (m/s²)",
            "t (s)",
            "traditional APF",
            "improved method",
            "bound on |u|: 0.100 m/s²",
        ] {
            assert!(prof.contains(needle), "profiles.svg lacks `{needle}`");
        }
        let tr = texts(std::str::from_utf8(&track[0].bytes).unwrap()).join("\n");
        for needle in [
            "plan (improved method)",
            "flown by the quadrotor",
            "tracking error",
            "error (m)",
            "z (m)",
        ] {
            assert!(tr.contains(needle), "track.svg lacks `{needle}`");
        }
    }
}
