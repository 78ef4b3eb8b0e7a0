//! Every file the loader reads: the scenario itself, OBJ meshes, ESRI grids and SRTM tiles.
//! Paths in a scenario are resolved against its folder.

use std::path::{Path, PathBuf};

use super::context::{Ctx, v3};
use super::spans::{KeyPath, Position};
use super::{ErrorKind, HeightGrid, MAX_FILE_BYTES, ScenarioError, Shape, Source, asc, obj};

/// The largest SRTM tile file read: a 1 arc-second tile, 3601 x 3601 big-endian `i16`.
const MAX_TILE_BYTES: u64 = 2 * 3601 * 3601;

/// Reads a scenario file into its [`Source`] (UTF-8 checked, with the line and column of the
/// first bad byte).
pub(crate) fn read_scenario(path: &Path) -> Result<Source, ScenarioError> {
    let file = path.display().to_string();
    let io = |message: String| ScenarioError {
        file: file.clone(),
        key: None,
        position: None,
        message,
        kind: ErrorKind::Io,
    };
    let meta = std::fs::metadata(path).map_err(|e| io(format!("cannot read the file: {e}")))?;
    if meta.is_dir() {
        return Err(io("is a folder, not a scenario file".into()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(ScenarioError {
            kind: ErrorKind::Limit,
            ..io(format!(
                "the file has {} bytes, more than the limit of {MAX_FILE_BYTES}",
                meta.len()
            ))
        });
    }
    let bytes = std::fs::read(path).map_err(|e| io(format!("cannot read the file: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| not_utf8(&file, &e))?;
    let dir = path
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf);
    let dir = if dir.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        dir
    };
    Ok(Source { file, dir, text })
}

/// The syntax error of a scenario file that is not UTF-8, at its first bad byte.
fn not_utf8(file: &str, e: &std::string::FromUtf8Error) -> ScenarioError {
    let offset = e.utf8_error().valid_up_to();
    let lossy = String::from_utf8_lossy(e.as_bytes()).into_owned();
    let valid = &e.as_bytes()[..offset];
    let line = String::from_utf8_lossy(valid).matches('\n').count() + 1;
    let line_start = valid.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let column = String::from_utf8_lossy(&valid[line_start..])
        .chars()
        .count()
        + 1;
    let text_line = lossy.lines().nth(line - 1).unwrap_or("").to_owned();
    ScenarioError {
        file: file.to_owned(),
        key: None,
        position: Some(Box::new(Position {
            line,
            column,
            text: text_line,
            width: 1,
        })),
        message: "not UTF-8 text (a scenario is a TOML file)".into(),
        kind: ErrorKind::Syntax,
    }
}

/// `file` resolved against the scenario's folder.
fn resolve(ctx: &Ctx<'_>, file: &str) -> PathBuf {
    let p = Path::new(file);
    if p.is_absolute() || ctx.source.dir == Path::new(".") {
        p.to_path_buf()
    } else {
        ctx.source.dir.join(p)
    }
}

/// Reads the text file a scenario names at `path` (`what`: "mesh file", "grid file").
fn read_text(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    what: &str,
    file: &str,
) -> Result<(PathBuf, String), ScenarioError> {
    let resolved = resolve(ctx, file);
    let io = |m: String| ctx.error(ErrorKind::Io, path, m);
    let meta = std::fs::metadata(&resolved).map_err(|e| {
        io(format!(
            "cannot read the {what} `{}`: {e}",
            resolved.display()
        ))
    })?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(ctx.error(
            ErrorKind::Limit,
            path,
            format!(
                "the {what} `{}` is larger than {} bytes",
                resolved.display(),
                MAX_FILE_BYTES
            ),
        ));
    }
    let bytes = std::fs::read(&resolved).map_err(|e| {
        io(format!(
            "cannot read the {what} `{}`: {e}",
            resolved.display()
        ))
    })?;
    let text = String::from_utf8(bytes).map_err(|_| {
        ctx.invalid(
            path,
            format!("the {what} `{}` is not UTF-8 text", resolved.display()),
        )
    })?;
    Ok((resolved, text))
}

/// `file@line` of a problem in a mesh or grid file (the file alone for line 0).
fn at_line(resolved: &Path, line: usize) -> String {
    if line > 0 {
        format!("{}:{line}", resolved.display())
    } else {
        resolved.display().to_string()
    }
}

/// Reads and parses the OBJ mesh of a `kind = "mesh"` obstacle (`path` is its `file` key).
pub(crate) fn read_mesh(ctx: &Ctx<'_>, path: &KeyPath, file: &str) -> Result<Shape, ScenarioError> {
    let (resolved, text) = read_text(ctx, path, "mesh file", file)?;
    let mesh = obj::parse(&text).map_err(|e| {
        ctx.invalid(
            path,
            format!(
                "bad mesh file {}: {}",
                at_line(&resolved, e.line),
                e.message
            ),
        )
    })?;
    Ok(Shape::Mesh {
        file: resolved,
        vertices: mesh.vertices.iter().map(|&a| v3(a)).collect(),
        triangles: mesh.triangles,
    })
}

/// Reads and parses the ESRI grid of a `kind = "grid"` ground (`path` is its `file` key).
pub(crate) fn read_grid(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    file: &str,
) -> Result<(PathBuf, HeightGrid), ScenarioError> {
    let (resolved, text) = read_text(ctx, path, "grid file", file)?;
    let grid = asc::parse(&text).map_err(|e| {
        ctx.invalid(
            path,
            format!(
                "bad grid file {}: {}",
                at_line(&resolved, e.line),
                e.message
            ),
        )
    })?;
    Ok((resolved, grid))
}

/// Reads the SRTM tiles of a `kind = "srtm"` ground (`path` is its `tiles` key), with their
/// resolved paths.
pub(crate) fn read_srtm_tiles(
    ctx: &Ctx<'_>,
    path: &KeyPath,
    names: &[String],
) -> Result<(Vec<mission::srtm::SrtmTile>, Vec<PathBuf>), ScenarioError> {
    let mut tiles = Vec::with_capacity(names.len());
    let mut files = Vec::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        let key = path.index(i);
        let resolved = resolve(ctx, name);
        let io = |e: std::io::Error| {
            ctx.error(
                ErrorKind::Io,
                &key,
                format!("cannot read the SRTM tile `{}`: {e}", resolved.display()),
            )
        };
        let meta = std::fs::metadata(&resolved).map_err(io)?;
        if meta.len() > MAX_TILE_BYTES {
            return Err(ctx.invalid(
                &key,
                format!(
                    "the SRTM tile `{}` has {} bytes; expected 2884802 (1201 x 1201) or \
                     25934402 (3601 x 3601)",
                    resolved.display(),
                    meta.len()
                ),
            ));
        }
        let bytes = std::fs::read(&resolved).map_err(io)?;
        let file_name = resolved
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let tile = mission::srtm::SrtmTile::from_bytes(&file_name, &bytes).map_err(|e| {
            ctx.invalid(&key, format!("bad SRTM tile `{}`: {e}", resolved.display()))
        })?;
        tiles.push(tile);
        files.push(resolved);
    }
    Ok((tiles, files))
}
