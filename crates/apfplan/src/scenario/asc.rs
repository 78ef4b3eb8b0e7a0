//! ESRI ASCII grids (`.asc`), the terrain of a `kind = "grid"` ground.
//!
//! Header keys, case-insensitive, one per line in any order: `NCOLS`, `NROWS`,
//! `XLLCORNER` or `XLLCENTER`, `YLLCORNER` or `YLLCENTER`, `CELLSIZE`, and optionally
//! `NODATA_VALUE`. Then `NROWS` rows of `NCOLS` numbers (white space separated, line breaks
//! anywhere); the first row is the **north** edge (largest y).
//!
//! Each value is the terrain height at its cell centre: with `XLLCORNER` the centre of column `j`
//! is `x = XLLCORNER + (j + 1/2) CELLSIZE`, with `XLLCENTER` it is `x = XLLCENTER + j CELLSIZE`
//! (likewise for y, counted from the south row).
//!
//! **Bounds:** the corners and every cell edge lie within |x|, |y| <= 1e7 m of the local
//! origin, and every height within +-1e5 m, so that no derived coordinate overflows.
//!
//! **NODATA rule:** a cell equal to `NODATA_VALUE` is an error naming its line and column.
//! apfplan does not guess terrain it was not given (a hole filled wrongly is a hidden obstacle
//! or a hidden gap); fill the holes in the grid before planning over it.

use super::{HeightGrid, MAX_COORDINATE, MAX_HEIGHT};

/// The most samples a terrain grid may have (2048 x 2048), so that a typo in a header cannot
/// make the loader allocate gigabytes.
pub const MAX_TERRAIN_SAMPLES: usize = 2048 * 2048;

/// A problem in an `.asc` file: the 1-based line and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AscError {
    /// 1-based line of the grid file (0 when the problem is the whole file, e.g. too short).
    pub line: usize,
    /// What is wrong.
    pub message: String,
}

fn err(line: usize, message: impl Into<String>) -> AscError {
    AscError {
        line,
        message: message.into(),
    }
}

/// `v` if it lies within the local frame's bound.
fn coordinate(line: usize, key: &str, v: f64) -> Result<f64, AscError> {
    if v.abs() <= MAX_COORDINATE {
        Ok(v)
    } else {
        Err(err(
            line,
            format!("`{key}`: {v:e} m is beyond the local frame's bound of {MAX_COORDINATE:e} m"),
        ))
    }
}

/// Parses an ESRI ASCII grid into a [`HeightGrid`] (row 0 = south).
///
/// # Errors
/// An [`AscError`] naming the line for a missing, repeated, unknown or malformed header key, a
/// non-positive size, a corner or cell edge beyond 1e7 m, a height beyond +-1e5 m, too few or too many values, a non-numeric or non-finite value, or a
/// NODATA cell.
#[allow(
    clippy::too_many_lines,
    reason = "header keys, then values: one pass over the file"
)]
pub fn parse(text: &str) -> Result<HeightGrid, AscError> {
    let mut ncols: Option<usize> = None;
    let mut nrows: Option<usize> = None;
    let mut x: Option<(f64, bool)> = None; // (value, is_corner)
    let mut y: Option<(f64, bool)> = None;
    let mut cell: Option<f64> = None;
    let mut cell_line = 0;
    let mut nodata: Option<f64> = None;
    let mut lines = text.lines().enumerate().peekable();
    // Header: lines whose first token starts with a letter.
    while let Some((i, line)) = lines.peek().copied() {
        let mut tokens = line.split_whitespace();
        let Some(key) = tokens.next() else {
            lines.next();
            continue;
        };
        if !key.starts_with(|c: char| c.is_ascii_alphabetic()) {
            break;
        }
        lines.next();
        let n = i + 1;
        let value = tokens
            .next()
            .ok_or_else(|| err(n, format!("header key `{key}` has no value")))?;
        if tokens.next().is_some() {
            return Err(err(
                n,
                format!("header key `{key}` has more than one value"),
            ));
        }
        let number = || -> Result<f64, AscError> {
            value
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    err(
                        n,
                        format!("`{key}`: expected a finite number, got `{value}`"),
                    )
                })
        };
        let count = || -> Result<usize, AscError> {
            value
                .parse::<usize>()
                .ok()
                .filter(|&v| v > 0)
                .ok_or_else(|| {
                    err(
                        n,
                        format!("`{key}`: expected a positive integer, got `{value}`"),
                    )
                })
        };
        let upper = key.to_ascii_uppercase();
        let dup = |set: bool| -> Result<(), AscError> {
            if set {
                Err(err(n, format!("header key `{key}` given twice")))
            } else {
                Ok(())
            }
        };
        match upper.as_str() {
            "NCOLS" => {
                dup(ncols.is_some())?;
                ncols = Some(count()?);
            }
            "NROWS" => {
                dup(nrows.is_some())?;
                nrows = Some(count()?);
            }
            "XLLCORNER" | "XLLCENTER" => {
                dup(x.is_some())?;
                x = Some((coordinate(n, key, number()?)?, upper == "XLLCORNER"));
            }
            "YLLCORNER" | "YLLCENTER" => {
                dup(y.is_some())?;
                y = Some((coordinate(n, key, number()?)?, upper == "YLLCORNER"));
            }
            "CELLSIZE" => {
                dup(cell.is_some())?;
                let c = number()?;
                if c <= 0.0 {
                    return Err(err(n, format!("`{key}`: must be > 0, got {value}")));
                }
                cell = Some(c);
                cell_line = n;
            }
            "NODATA_VALUE" => {
                dup(nodata.is_some())?;
                nodata = Some(number()?);
            }
            _ => {
                return Err(err(
                    n,
                    format!(
                        "unknown header key `{key}` (expected NCOLS, NROWS, XLLCORNER|XLLCENTER, \
                         YLLCORNER|YLLCENTER, CELLSIZE, NODATA_VALUE)"
                    ),
                ));
            }
        }
    }
    let header_end = lines.peek().map_or(text.lines().count(), |(i, _)| *i) + 1;
    let missing = |name: &str| err(header_end, format!("header key `{name}` is missing"));
    let ncols = ncols.ok_or_else(|| missing("NCOLS"))?;
    let nrows = nrows.ok_or_else(|| missing("NROWS"))?;
    let (x0, x_corner) = x.ok_or_else(|| missing("XLLCORNER or XLLCENTER"))?;
    let (y0, y_corner) = y.ok_or_else(|| missing("YLLCORNER or YLLCENTER"))?;
    let cell = cell.ok_or_else(|| missing("CELLSIZE"))?;
    let total = ncols
        .checked_mul(nrows)
        .filter(|&t| t <= MAX_TERRAIN_SAMPLES)
        .ok_or_else(|| {
            err(
                header_end.saturating_sub(1),
                format!(
                    "{ncols} x {nrows} cells is more than the limit of {MAX_TERRAIN_SAMPLES} samples"
                ),
            )
        })?;
    if ncols < 2 || nrows < 2 {
        return Err(err(
            header_end.saturating_sub(1),
            format!("a terrain needs at least 2 x 2 cells, got {ncols} x {nrows}"),
        ));
    }
    // The far cell edges: `x0 + ncols cell` from a corner, half a cell less from a centre.
    for (axis, origin, corner, count) in [("x", x0, x_corner, ncols), ("y", y0, y_corner, nrows)] {
        let far = origin + (count as f64 - if corner { 0.0 } else { 0.5 }) * cell;
        if far.is_nan() || far.abs() > MAX_COORDINATE {
            return Err(err(
                cell_line,
                format!(
                    "the grid reaches {axis} = {far:e} m, beyond the local frame's bound of \
                     |{axis}| <= {MAX_COORDINATE:e} m"
                ),
            ));
        }
    }
    let mut file_rows: Vec<f64> = Vec::with_capacity(total);
    let mut last_line = header_end;
    for (i, line) in lines {
        let n = i + 1;
        for token in line.split_whitespace() {
            if file_rows.len() == total {
                return Err(err(
                    n,
                    format!("more values than NCOLS x NROWS = {ncols} x {nrows}"),
                ));
            }
            let v: f64 = token
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| err(n, format!("expected a finite number, got `{token}`")))?;
            if nodata != Some(v) && v.abs() > MAX_HEIGHT {
                return Err(err(
                    n,
                    format!("height {v:e} m is beyond the bound of +-{MAX_HEIGHT:e} m"),
                ));
            }
            if nodata == Some(v) {
                let k = file_rows.len();
                return Err(err(
                    n,
                    format!(
                        "NODATA cell (row {}, column {} counted from the north-west, 1-based): \
                         fill the holes of the grid before planning over it",
                        k / ncols + 1,
                        k % ncols + 1
                    ),
                ));
            }
            file_rows.push(v);
        }
        last_line = n;
    }
    if file_rows.len() != total {
        return Err(err(
            last_line,
            format!(
                "{} {}, expected NCOLS x NROWS = {ncols} x {nrows} = {total}",
                file_rows.len(),
                if file_rows.len() == 1 {
                    "value"
                } else {
                    "values"
                }
            ),
        ));
    }
    // Reorder north-first file rows into south-first rows.
    let mut heights = Vec::with_capacity(total);
    for r in (0..nrows).rev() {
        heights.extend_from_slice(&file_rows[r * ncols..(r + 1) * ncols]);
    }
    let half = 0.5 * cell;
    Ok(HeightGrid {
        x0: if x_corner { x0 + half } else { x0 },
        y0: if y_corner { y0 + half } else { y0 },
        cell,
        rows: nrows,
        cols: ncols,
        heights,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_header_and_north_first_rows() {
        let g = parse("ncols 3\nNROWS 2\nxllcorner 10\nYLLCORNER 20\ncellsize 2\n1 2 3\n4 5 6\n")
            .unwrap();
        assert_eq!((g.cols, g.rows), (3, 2));
        assert!((g.x0 - 11.0).abs() < 1e-12 && (g.y0 - 21.0).abs() < 1e-12);
        // The last file row is the south row, row 0.
        assert_eq!(g.heights, vec![4.0, 5.0, 6.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn center_header_values_across_lines() {
        let g =
            parse("NCOLS 2\nNROWS 2\nXLLCENTER 0\nYLLCENTER 0\nCELLSIZE 5\n1 2 3\n4\n").unwrap();
        assert!((g.x0).abs() < 1e-12);
        assert_eq!(g.heights, vec![3.0, 4.0, 1.0, 2.0]);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse("NCOLS 2\nNROWS 2\nXLLCENTER 0\nYLLCENTER 0\nCELLSIZE 5\nNODATA_VALUE -9999\n1 2\n3 -9999\n")
            .unwrap_err();
        assert_eq!(e.line, 8);
        assert!(e.message.contains("NODATA cell (row 2, column 2"));
        let e = parse("NCOLS x\n").unwrap_err();
        assert_eq!(e.line, 1);
        let e =
            parse("NCOLS 2\nNROWS 2\nXLLCENTER 0\nYLLCENTER 0\nCELLSIZE 5\n1 2\n3\n").unwrap_err();
        assert_eq!(e.line, 7);
        assert!(e.message.contains("3 values"));
        let e = parse("NCOLS 2\nNROWS 2\nXLLCENTER 0\nCELLSIZE 5\n1 2\n3 4\n").unwrap_err();
        assert!(e.message.contains("YLLCORNER or YLLCENTER"));
    }

    #[test]
    fn coordinates_and_heights_are_bounded() {
        let grid = |x: &str, cell: &str, h: &str| {
            parse(&format!(
                "NCOLS 2\nNROWS 2\nXLLCORNER {x}\nYLLCORNER 0\nCELLSIZE {cell}\n1 2\n3 {h}\n"
            ))
        };
        assert!(grid("-4999990", "5", "1e5").is_ok());
        let e = grid("1e308", "1", "0").unwrap_err();
        assert_eq!(e.line, 3);
        assert!(
            e.message.contains("beyond the local frame's bound"),
            "{}",
            e.message
        );
        // Each value is finite, their sum is not.
        let e = grid("0", "1e308", "0").unwrap_err();
        assert_eq!(e.line, 5);
        assert!(e.message.contains("reaches x = inf m"), "{}", e.message);
        let e = grid("9999995", "5", "0").unwrap_err();
        assert!(
            e.message.contains("reaches x = 1.0000005e7 m"),
            "{}",
            e.message
        );
        let e = grid("0", "5", "-1e308").unwrap_err();
        assert_eq!(e.line, 7);
        assert!(
            e.message.contains("height -1e308 m is beyond"),
            "{}",
            e.message
        );
    }
}
