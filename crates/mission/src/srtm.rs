//! SRTM `.hgt` terrain tiles, and their heights sampled onto the local ENU grid of a
//! scenario as an [`apf_field::HeightGrid`] (ground `kind = "srtm"`).
//!
//! # The tile format
//! A tile covers one degree by one degree. Its name gives the south-west corner:
//! `N45E006.hgt` spans latitudes 45..46 N and longitudes 6..7 E (`S`/`W` are negative). The
//! file is a square of `n x n` big-endian `i16` heights (m above mean sea level), `n = 1201`
//! (3 arc-seconds) or `n = 3601` (1 arc-second), rows from north to south, columns from west
//! to east; the outer rows and columns repeat the neighbouring tiles' edges. Sample
//! `(row, col)` lies at latitude `south + 1 - row / (n - 1)` and longitude
//! `west + col / (n - 1)`. The value -32768 marks a void (no data).
//!
//! # Heights between samples
//! [`SrtmTile::height`] interpolates bilinearly in `(latitude, longitude)` over the cell
//! holding the point; bilinear interpolation reproduces any function `a + b lat + c lon`
//! exactly. A query within [`SNAP`] samples of a sample row or column is taken to lie on it
//! (so the height at a sample's position is that sample, free of rounding). A void is handled by the [`VoidPolicy`] the caller chooses: by default a void
//! that takes part in an interpolation (non-zero weight) is an error naming the tile, row and
//! column; [`VoidPolicy::Fill`] replaces every void by one stated height. Voids are never
//! filled silently.

use apf_field::HeightGrid;
use nalgebra::{Vector2, Vector3};

use crate::error::{MissionError, finite, positive};
use crate::geo::{Geodetic, LocalFrame};

/// The value marking a void sample.
pub const VOID: i16 = -32768;

/// Samples per side of a 3 arc-second tile.
pub const SAMPLES_3_ARC_SECOND: usize = 1201;
/// Samples per side of a 1 arc-second tile.
pub const SAMPLES_1_ARC_SECOND: usize = 3601;

/// What to do with a void sample that an interpolation needs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum VoidPolicy {
    /// Answer [`MissionError::Void`] (the default).
    #[default]
    Error,
    /// Use this height (m above mean sea level) for every void.
    Fill(f64),
}

/// One SRTM tile.
#[derive(Debug, Clone, PartialEq)]
pub struct SrtmTile {
    name: String,
    south: i32,
    west: i32,
    n: usize,
    data: Vec<i16>,
}

/// The south-west corner `(latitude, longitude)` in whole degrees of a tile name such as
/// `N45E006.hgt` (case-insensitive; the `.hgt` suffix is optional).
///
/// # Errors
/// [`MissionError::TileName`] for anything else, or a corner off the globe.
pub fn parse_tile_name(name: &str) -> Result<(i32, i32), MissionError> {
    let bad = |reason| MissionError::TileName {
        name: name.to_owned(),
        reason,
    };
    let upper = name.to_ascii_uppercase();
    let stem = upper.strip_suffix(".HGT").unwrap_or(&upper);
    let b = stem.as_bytes();
    if b.len() != 7 || !stem.is_ascii() {
        return Err(bad("expected the form N45E006.hgt"));
    }
    let lat_sign = match b[0] {
        b'N' => 1,
        b'S' => -1,
        _ => return Err(bad("must start with N or S")),
    };
    let lon_sign = match b[3] {
        b'E' => 1,
        b'W' => -1,
        _ => return Err(bad("the fourth character must be E or W")),
    };
    let digits = |s: &str| -> Result<i32, MissionError> {
        if s.bytes().all(|c| c.is_ascii_digit()) {
            s.parse::<i32>().map_err(|_| bad("expected digits"))
        } else {
            Err(bad("expected digits"))
        }
    };
    let lat = lat_sign * digits(&stem[1..3])?;
    let lon = lon_sign * digits(&stem[4..7])?;
    if !(-90..=89).contains(&lat) {
        return Err(bad("latitude of the south edge must be in -90..=89"));
    }
    if !(-180..=179).contains(&lon) {
        return Err(bad("longitude of the west edge must be in -180..=179"));
    }
    Ok((lat, lon))
}

impl SrtmTile {
    /// A tile from its file name (see [`parse_tile_name`]) and its bytes.
    ///
    /// # Errors
    /// [`MissionError::TileName`] for a bad name, [`MissionError::TileSize`] for a length
    /// other than `2 * 1201^2` or `2 * 3601^2` bytes.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Self, MissionError> {
        let (south, west) = parse_tile_name(name)?;
        let n = [SAMPLES_3_ARC_SECOND, SAMPLES_1_ARC_SECOND]
            .into_iter()
            .find(|&n| bytes.len() == 2 * n * n)
            .ok_or(MissionError::TileSize {
                name: name.to_owned(),
                len: bytes.len(),
            })?;
        let data = bytes
            .chunks_exact(2)
            .map(|c| i16::from_be_bytes([c[0], c[1]]))
            .collect();
        Ok(Self {
            name: name.to_owned(),
            south,
            west,
            n,
            data,
        })
    }

    /// The tile's name as given.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The south-west corner `(latitude, longitude)` in whole degrees.
    pub fn south_west(&self) -> (i32, i32) {
        (self.south, self.west)
    }

    /// Samples per side: 1201 or 3601.
    pub fn samples_per_side(&self) -> usize {
        self.n
    }

    /// The raw sample at `(row, col)` (row 0 the north edge), `None` outside the tile. A
    /// void is returned as [`VOID`].
    pub fn sample(&self, row: usize, col: usize) -> Option<i16> {
        (row < self.n && col < self.n).then(|| self.data[row * self.n + col])
    }

    /// Whether the closed square of the tile holds `(lat_deg, lon_deg)`.
    pub fn contains(&self, lat_deg: f64, lon_deg: f64) -> bool {
        let (s, w) = (f64::from(self.south), f64::from(self.west));
        (s..=s + 1.0).contains(&lat_deg) && (w..=w + 1.0).contains(&lon_deg)
    }

    /// The terrain height (m above mean sea level) at `(lat_deg, lon_deg)`: bilinear in
    /// latitude and longitude over the cell holding the point (module documentation).
    ///
    /// # Errors
    /// [`MissionError::NonFinite`] for non-finite input, [`MissionError::NoTile`] outside the
    /// tile, [`MissionError::Void`] for a needed void under [`VoidPolicy::Error`].
    #[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
    pub fn height(
        &self,
        lat_deg: f64,
        lon_deg: f64,
        policy: VoidPolicy,
    ) -> Result<f64, MissionError> {
        finite("latitude", lat_deg)?;
        finite("longitude", lon_deg)?;
        if let VoidPolicy::Fill(h) = policy {
            finite("void fill height", h)?;
        }
        if !self.contains(lat_deg, lon_deg) {
            return Err(MissionError::NoTile { lat_deg, lon_deg });
        }
        let m = (self.n - 1) as f64;
        let r = snap((f64::from(self.south) + 1.0 - lat_deg) * m);
        let c = snap((lon_deg - f64::from(self.west)) * m);
        // r, c in [0, n - 1] (the point is in the tile); the casts are exact after the clamp.
        let r0 = r.floor().clamp(0.0, m - 1.0) as usize;
        let c0 = c.floor().clamp(0.0, m - 1.0) as usize;
        let (fr, fc) = (r - r0 as f64, c - c0 as f64);
        let corners = [
            (r0, c0, (1.0 - fr) * (1.0 - fc)),
            (r0, c0 + 1, (1.0 - fr) * fc),
            (r0 + 1, c0, fr * (1.0 - fc)),
            (r0 + 1, c0 + 1, fr * fc),
        ];
        let mut h = 0.0;
        for (row, col, w) in corners {
            if w == 0.0 {
                continue;
            }
            let s = self.data[row * self.n + col];
            let v = if s == VOID {
                match policy {
                    VoidPolicy::Error => {
                        return Err(MissionError::Void {
                            tile: self.name.clone(),
                            row,
                            col,
                        });
                    }
                    VoidPolicy::Fill(fill) => fill,
                }
            } else {
                f64::from(s)
            };
            h += w * v;
        }
        Ok(h)
    }
}

/// Fractional sample coordinates within [`SNAP`] of a whole number are that number, so that a
/// query at a sample's position (computed in floating point) uses that sample alone.
fn snap(f: f64) -> f64 {
    let r = f.round();
    if (f - r).abs() < SNAP { r } else { f }
}

/// Distance (in samples, so about 0.1 micrometre) within which a query snaps to a sample.
pub const SNAP: f64 = 1e-9;

/// The height (m above mean sea level) at a point from the first of `tiles` that holds it.
///
/// # Errors
/// [`MissionError::NoTile`] when none holds it, and the errors of [`SrtmTile::height`].
pub fn height_at(
    tiles: &[SrtmTile],
    lat_deg: f64,
    lon_deg: f64,
    policy: VoidPolicy,
) -> Result<f64, MissionError> {
    finite("latitude", lat_deg)?;
    finite("longitude", lon_deg)?;
    tiles
        .iter()
        .find(|t| t.contains(lat_deg, lon_deg))
        .ok_or(MissionError::NoTile { lat_deg, lon_deg })?
        .height(lat_deg, lon_deg, policy)
}

/// Most samples a local grid may have (64 million, 512 MB of heights).
pub const MAX_GRID_SAMPLES: usize = 1 << 26;

/// The terrain of `tiles` on a regular local grid about `frame`: samples every `cell_size`
/// (m) from `min` (the south-west corner, local x east / y north, m) until the grid covers
/// `max`, in the layout of [`apf_field::HeightGrid`].
///
/// Each sample is the terrain point whose local `(x, y)` is exactly the grid node: starting
/// from `z = 0`, repeat `(lat, lon) <- geodetic(x, y, z)`, `h <- terrain(lat, lon)`,
/// `z <- local z of (lat, lon, h)` until `z` changes by less than 1e-6 m (at most 16 rounds;
/// each shrinks the error by the tilt of the local vertical, about `distance / 6400 km`).
/// At the fixed point the geodetic height of `(x, y, z)` is the terrain's height, so the grid
/// carries the Earth's curvature (the surface falls away from the tangent plane by about
/// `d^2 / 2R`, 8 cm at 1 km, 2 m at 5 km).
///
/// # Errors
/// [`MissionError::Grid`] for `max` not beyond `min` on both axes or a grid over
/// [`MAX_GRID_SAMPLES`]; [`MissionError::NonFinite`] / [`MissionError::OutOfRange`] for bad
/// numbers; and the errors of [`height_at`] for a node on no tile or on a void.
#[allow(clippy::cast_possible_truncation, clippy::cast_sign_loss)]
pub fn height_grid(
    tiles: &[SrtmTile],
    frame: &LocalFrame,
    min: Vector2<f64>,
    max: Vector2<f64>,
    cell_size: f64,
    policy: VoidPolicy,
) -> Result<HeightGrid, MissionError> {
    positive("cell_size", cell_size)?;
    for v in [min.x, min.y, max.x, max.y] {
        finite("grid corner", v)?;
    }
    if max.x <= min.x || max.y <= min.y {
        return Err(MissionError::Grid {
            reason: format!("max {max:?} must exceed min {min:?} on both axes"),
        });
    }
    let count = |span: f64| -> Result<usize, MissionError> {
        let k = (span / cell_size).ceil() + 1.0;
        if k > MAX_GRID_SAMPLES as f64 {
            return Err(MissionError::Grid {
                reason: format!("{k} samples per side is too many"),
            });
        }
        // k is finite, positive, integral and below 2^26.
        Ok(k as usize)
    };
    let cols = count(max.x - min.x)?;
    let rows = count(max.y - min.y)?;
    if rows.saturating_mul(cols) > MAX_GRID_SAMPLES {
        return Err(MissionError::Grid {
            reason: format!("{rows} x {cols} samples is more than {MAX_GRID_SAMPLES}"),
        });
    }
    let mut heights = Vec::with_capacity(rows * cols);
    for row in 0..rows {
        let y = min.y + row as f64 * cell_size;
        for col in 0..cols {
            let x = min.x + col as f64 * cell_size;
            heights.push(surface_z(tiles, frame, x, y, policy)?);
        }
    }
    Ok(HeightGrid {
        rows,
        cols,
        origin: min,
        cell_size,
        heights,
    })
}

/// The local z of the terrain point above or below local `(x, y)` (see [`height_grid`]).
fn surface_z(
    tiles: &[SrtmTile],
    frame: &LocalFrame,
    x: f64,
    y: f64,
    policy: VoidPolicy,
) -> Result<f64, MissionError> {
    let mut z = 0.0;
    for _ in 0..16 {
        let g = frame.to_geodetic(&Vector3::new(x, y, z))?;
        let h = height_at(tiles, g.lat_deg, g.lon_deg, policy)?;
        let next = frame.to_local(&Geodetic::new(g.lat_deg, g.lon_deg, h)?)?.z;
        let done = (next - z).abs() < 1e-6;
        z = next;
        if done {
            break;
        }
    }
    Ok(z)
}
