//! Every file the loader reads: the scenario itself, OBJ meshes, ESRI grids and SRTM tiles,
//! each through one bounded reader that refuses what is not a regular file (a folder, a FIFO,
//! a device, a socket) before opening it and never reads past its limit. Paths in a scenario
//! are resolved against its folder.

use std::path::{Path, PathBuf};

use super::context::{Ctx, v3};
use super::spans::{KeyPath, Position};
use super::{ErrorKind, HeightGrid, MAX_FILE_BYTES, ScenarioError, Shape, Source, asc, obj};

/// The largest SRTM tile file read: a 1 arc-second tile, 3601 x 3601 big-endian `i16`.
const MAX_TILE_BYTES: u64 = 2 * 3601 * 3601;

/// Why a file could not be read whole.
enum ReadError {
    /// Opening or reading failed.
    Io(std::io::Error),
    /// Not a regular file: what it is instead ("a folder", "a FIFO (named pipe)", ...).
    NotRegular(&'static str),
    /// More bytes than the limit: the length the file reports, or `None` when its content
    /// ran past the limit (a file whose reported length is not its content).
    TooLarge(Option<u64>),
}

/// What a file that is not a regular file is, for messages.
fn kind_of(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else {
        "not a regular file"
    }
}

/// Reads the regular file at `path` whole, at most `limit` bytes.
///
/// The file's type is checked before it is opened, so a FIFO is never opened (opening one
/// blocks until a writer comes) and a device is never read; the content is then read through
/// `take(limit + 1)`, so a file whose reported length is not its content (`/proc`, a file
/// growing while read) cannot read past the limit either.
fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    use std::io::Read as _;
    let meta = std::fs::metadata(path).map_err(ReadError::Io)?;
    if !meta.is_file() {
        return Err(ReadError::NotRegular(kind_of(meta.file_type())));
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge(Some(meta.len())));
    }
    let file = std::fs::File::open(path).map_err(ReadError::Io)?;
    // The path may have been replaced between the two looks: check what was opened.
    let opened = file.metadata().map_err(ReadError::Io)?;
    if !opened.is_file() {
        return Err(ReadError::NotRegular(kind_of(opened.file_type())));
    }
    let mut bytes = Vec::new();
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(ReadError::Io)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge(None));
    }
    Ok(bytes)
}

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
    let bytes = read_bounded(path, MAX_FILE_BYTES).map_err(|e| match e {
        ReadError::Io(e) => io(format!("cannot read the file: {e}")),
        ReadError::NotRegular("a folder") => io("is a folder, not a scenario file".into()),
        ReadError::NotRegular(what) => io(format!(
            "is {what}, not a regular file; a scenario is a TOML file"
        )),
        ReadError::TooLarge(len) => ScenarioError {
            kind: ErrorKind::Limit,
            ..io(match len {
                Some(n) => {
                    format!("the file has {n} bytes, more than the limit of {MAX_FILE_BYTES}")
                }
                None => format!("the file has more than the limit of {MAX_FILE_BYTES} bytes"),
            })
        },
    })?;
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
    let shown = resolved.display();
    let bytes = read_bounded(&resolved, MAX_FILE_BYTES).map_err(|e| match e {
        ReadError::Io(e) => ctx.error(
            ErrorKind::Io,
            path,
            format!("cannot read the {what} `{shown}`: {e}"),
        ),
        ReadError::NotRegular(kind) => ctx.error(
            ErrorKind::Io,
            path,
            format!("the {what} `{shown}` is {kind}, not a regular file"),
        ),
        ReadError::TooLarge(_) => ctx.error(
            ErrorKind::Limit,
            path,
            format!("the {what} `{shown}` is larger than {MAX_FILE_BYTES} bytes"),
        ),
    })?;
    let text = String::from_utf8(bytes).map_err(|_| {
        ctx.invalid(
            path,
            format!("the {what} `{}` is not UTF-8 text", resolved.display()),
        )
    })?;
    Ok((resolved, text))
}

/// `file:line[:column]` of a problem in a mesh or grid file (the file alone for line 0, no
/// column for column 0).
fn at_line(resolved: &Path, line: usize, column: usize) -> String {
    match (line, column) {
        (0, _) => resolved.display().to_string(),
        (_, 0) => format!("{}:{line}", resolved.display()),
        _ => format!("{}:{line}:{column}", resolved.display()),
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
                at_line(&resolved, e.line, e.column),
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
                at_line(&resolved, e.line, 0),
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
        let shown = resolved.display();
        let bytes = read_bounded(&resolved, MAX_TILE_BYTES).map_err(|e| match e {
            ReadError::Io(e) => ctx.error(
                ErrorKind::Io,
                &key,
                format!("cannot read the SRTM tile `{shown}`: {e}"),
            ),
            ReadError::NotRegular(kind) => ctx.error(
                ErrorKind::Io,
                &key,
                format!("the SRTM tile `{shown}` is {kind}, not a regular file"),
            ),
            ReadError::TooLarge(len) => ctx.invalid(
                &key,
                format!(
                    "the SRTM tile `{shown}` has {} bytes; expected 2884802 (1201 x 1201) or \
                     25934402 (3601 x 3601)",
                    len.map_or_else(|| format!("more than {MAX_TILE_BYTES}"), |n| n.to_string())
                ),
            ),
        })?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_limit_holds_whatever_length_a_file_reports() {
        let dir = tempfile::tempdir().expect("tempdir");
        let f = dir.path().join("f");
        std::fs::write(&f, [b'x'; 17]).expect("write");
        assert!(matches!(
            read_bounded(&f, 16),
            Err(ReadError::TooLarge(Some(17)))
        ));
        assert_eq!(read_bounded(&f, 17).ok().map(|b| b.len()), Some(17));
        // /proc files report a length of 0 whatever their content.
        #[cfg(target_os = "linux")]
        {
            let maps = Path::new("/proc/self/maps");
            assert_eq!(std::fs::metadata(maps).map(|m| m.len()).ok(), Some(0));
            assert!(matches!(
                read_bounded(maps, 16),
                Err(ReadError::TooLarge(None))
            ));
        }
    }
}
