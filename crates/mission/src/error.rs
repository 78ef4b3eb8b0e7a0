//! Typed errors of every reader, writer and conversion of this crate.

use apf_field::FieldError;
use thiserror::Error;

/// Why an input was rejected.
///
/// Every function of this crate validates its input and answers one of these instead of
/// panicking or silently patching a value.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MissionError {
    /// A number that must be finite is NaN or infinite.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A number is outside its admissible range.
    #[error("{what} = {value} is out of range ({range})")]
    OutOfRange {
        /// Which quantity.
        what: &'static str,
        /// The offending value.
        value: f64,
        /// The admissible range, in words.
        range: &'static str,
    },
    /// Too few points for the operation.
    #[error("{what} needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// Which operation.
        what: &'static str,
        /// How many it needs.
        needed: usize,
        /// How many it got.
        got: usize,
    },
    /// A field query (segment clearance) rejected its input.
    #[error("clearance check: {0}")]
    Field(#[from] FieldError),
    /// A QGroundControl `.plan` file that does not parse or lacks a required field.
    #[error("plan file, {path}: {reason}")]
    Plan {
        /// Where in the JSON document (for example `mission.items[2].params`).
        path: String,
        /// What is wrong there.
        reason: String,
    },
    /// A `QGC WPL 110` waypoint file that does not parse.
    #[error("waypoint file, line {line}: {reason}")]
    Wpl {
        /// 1-based line number.
        line: usize,
        /// What is wrong on it.
        reason: String,
    },
    /// A mission item this crate does not read (its command or frame).
    #[error("mission item {index}: unsupported {what} {value}")]
    UnsupportedItem {
        /// 0-based index of the item in the file's mission (home excluded).
        index: usize,
        /// `"command"` or `"frame"`.
        what: &'static str,
        /// The value found.
        value: i64,
    },
    /// An SRTM tile name that is not of the form `N45E006.hgt`.
    #[error("SRTM tile name {name:?}: {reason}")]
    TileName {
        /// The name given.
        name: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// An SRTM tile whose byte length is neither 1201 x 1201 x 2 nor 3601 x 3601 x 2.
    #[error(
        "SRTM tile {name:?} has {len} bytes; expected 2884802 (1201 x 1201) or 25934402 (3601 x 3601)"
    )]
    TileSize {
        /// The tile's name.
        name: String,
        /// Its byte length.
        len: usize,
    },
    /// A requested point lies on no loaded SRTM tile.
    #[error("no SRTM tile covers lat {lat_deg} deg, lon {lon_deg} deg")]
    NoTile {
        /// Latitude (deg).
        lat_deg: f64,
        /// Longitude (deg).
        lon_deg: f64,
    },
    /// A terrain height was needed where the tile has a void (-32768) and the void policy is
    /// [`crate::srtm::VoidPolicy::Error`].
    #[error("SRTM tile {tile}: void sample at row {row}, column {col}")]
    Void {
        /// The tile's name.
        tile: String,
        /// Row in the file (0 = north edge).
        row: usize,
        /// Column in the file (0 = west edge).
        col: usize,
    },
    /// A local terrain grid that cannot be built as requested.
    #[error("terrain grid: {reason}")]
    Grid {
        /// What is wrong.
        reason: String,
    },
}

/// `Ok(value)` when `value` is finite.
pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64, MissionError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(MissionError::NonFinite { what, value })
    }
}

/// `Ok(())` when every component of `v` is finite.
pub(crate) fn finite_vec(
    what: &'static str,
    v: &nalgebra::Vector3<f64>,
) -> Result<(), MissionError> {
    for &c in v.iter() {
        finite(what, c)?;
    }
    Ok(())
}

/// `Ok(value)` when `value` is finite and `> 0`.
pub(crate) fn positive(what: &'static str, value: f64) -> Result<f64, MissionError> {
    finite(what, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(MissionError::OutOfRange {
            what,
            value,
            range: "> 0",
        })
    }
}

/// `Ok(value)` when `value` is finite and `>= 0`.
pub(crate) fn non_negative(what: &'static str, value: f64) -> Result<f64, MissionError> {
    finite(what, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(MissionError::OutOfRange {
            what,
            value,
            range: ">= 0",
        })
    }
}
