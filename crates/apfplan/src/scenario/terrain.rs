//! Sampled terrains: the Gaussian peaks of a `kind = "peaks"` ground and the SRTM tiles of a
//! `kind = "srtm"` ground, both on a regular grid over the space's x/y extent.

use super::context::Ctx;
use super::spans::KeyPath;
use super::{ErrorKind, Geo, HeightGrid, ScenarioError, Space, asc};

/// One Gaussian peak, checked: centre `(x, y)`, height `h`, widths `(sx, sy)`, m.
pub(crate) struct Peak {
    pub x: f64,
    pub y: f64,
    pub height: f64,
    pub sigma_x: f64,
    pub sigma_y: f64,
}

/// The regular grid a terrain is sampled on: spacing and column and row counts.
#[derive(Clone, Copy)]
pub(crate) struct Sampling {
    pub res: f64,
    pub cols: usize,
    pub rows: usize,
}

/// The sample spacing of a sampled terrain (`resolution`, default 1/100 of the space's larger
/// horizontal side) and its column and row counts, checked against
/// [`asc::MAX_TERRAIN_SAMPLES`] before anything is sampled.
pub(crate) fn sampling(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    resolution: Option<f64>,
    space: &Space,
) -> Result<Sampling, ScenarioError> {
    let width = space.max.x - space.min.x;
    let depth = space.max.y - space.min.y;
    let default_res = (width.max(depth) / 100.0).max(f64::MIN_POSITIVE);
    let rp = path.key("resolution");
    let res = ctx.positive(&rp, resolution.unwrap_or(default_res))?;
    let cols_f = (width / res).ceil() + 1.0;
    let rows_f = (depth / res).ceil() + 1.0;
    if cols_f * rows_f > asc::MAX_TERRAIN_SAMPLES as f64 {
        return Err(ctx.error(
            ErrorKind::Limit,
            &rp,
            format!(
                "{cols_f} x {rows_f} samples is more than the limit of {}",
                asc::MAX_TERRAIN_SAMPLES
            ),
        ));
    }
    #[allow(
        clippy::cast_possible_truncation,
        clippy::cast_sign_loss,
        reason = "bounded above"
    )]
    Ok(Sampling {
        res,
        cols: cols_f as usize,
        rows: rows_f as usize,
    })
}

/// Samples `z(x, y) = base + sum_i h_i exp(-((x - x_i)/sx_i)^2 - ((y - y_i)/sy_i)^2)` at
/// `(min.x + c res, min.y + r res)` for `c, r = 0, 1, ...` until the grid covers the space's
/// x/y extent.
pub(crate) fn sample_peaks(base: f64, peaks: &[Peak], space: &Space, s: Sampling) -> HeightGrid {
    let mut heights = Vec::with_capacity(s.cols * s.rows);
    for r in 0..s.rows {
        let y = space.min.y + r as f64 * s.res;
        for c in 0..s.cols {
            let x = space.min.x + c as f64 * s.res;
            let z = base
                + peaks
                    .iter()
                    .map(|p| {
                        p.height
                            * (-((x - p.x) / p.sigma_x).powi(2) - ((y - p.y) / p.sigma_y).powi(2))
                                .exp()
                    })
                    .sum::<f64>();
            heights.push(z);
        }
    }
    HeightGrid {
        x0: space.min.x,
        y0: space.min.y,
        cell: s.res,
        rows: s.rows,
        cols: s.cols,
        heights,
    }
}

/// Samples SRTM tiles on the local grid of spacing `res` through the `[geo]` origin
/// ([`mission::srtm::height_grid`]: each node is the terrain point whose local `(x, y)` is the
/// node, so the grid carries the Earth's curvature), with the `voids` rule. `path` is the
/// ground's key.
pub(crate) fn sample_srtm(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    tiles: &[mission::srtm::SrtmTile],
    geo: &Geo,
    space: &Space,
    res: f64,
    policy: mission::srtm::VoidPolicy,
) -> Result<HeightGrid, ScenarioError> {
    use mission::MissionError;
    let tp = path.key("tiles");
    let grid = mission::srtm::height_grid(
        tiles,
        &geo.frame,
        nalgebra::Vector2::new(space.min.x, space.min.y),
        nalgebra::Vector2::new(space.max.x, space.max.y),
        res,
        policy,
    )
    .map_err(|e| match &e {
        MissionError::NoTile { .. } => ctx.invalid(
            &tp,
            format!("the tiles do not cover the space's x/y extent: {e}"),
        ),
        MissionError::Void { .. } => ctx.invalid(
            &tp,
            format!(
                "{e}; apfplan does not guess terrain: set `voids = {{ fill = HEIGHT }}` to \
                 use one stated height for every void"
            ),
        ),
        _ => ctx.invalid(&path.key("resolution"), e.to_string()),
    })?;
    Ok(HeightGrid {
        x0: grid.origin.x,
        y0: grid.origin.y,
        cell: grid.cell_size,
        rows: grid.rows,
        cols: grid.cols,
        heights: grid.heights,
    })
}
