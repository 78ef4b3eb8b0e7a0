//! What an output folder may hold (step 3 of the [`super`] documentation): for each
//! [`Layout`], which entries of the existing folder a write replaces, which it carries over
//! into the new one, and which are foreign (refuse the write).

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

use super::{MISSION_EXTENSIONS, MISSION_FILES, MISSIONS_FOLDER, OutputError, RUN_FILES};

/// The kind of folder a write replaces whole.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// One run of `plan`, `track` or `fly`: files only; the [`RUN_FILES`] are replaced, the
    /// [`MISSION_FILES`] of `export` carried over.
    Run,
    /// A swarm (`plan` on `[[uav]]` tables): a folder per UAV and `swarm/`, each a
    /// [`Layout::Run`] folder. A folder of the previous swarm that the new one does not have (a
    /// UAV no longer in the scenario) is removed with it; [`MISSIONS_FOLDER`] (the swarm's
    /// `export`) is carried over whole, and so are the mission files inside the UAV folders
    /// that stay. Files of a single run at the top are replaced, the hidden files of a
    /// per-folder write inside (`.NAME.apfplan-lock`, `-new`, `-old`) swept.
    Swarm,
    /// The mission files of a swarm's `export`, `<uav>.<extension>` for the
    /// [`MISSION_EXTENSIONS`]: the files of the format being written (this extension) are
    /// replaced, those of the other formats carried over.
    Missions(&'static str),
}

/// A temporary file of the per-file writer: `.apfplan-*.tmp`.
pub(super) fn is_temp_name(name: &str) -> bool {
    name.starts_with(".apfplan-") && Path::new(name).extension().is_some_and(|x| x == "tmp")
}

/// A hidden entry of the run writer beside a folder `NAME` (`.NAME.apfplan-lock`,
/// `.NAME.apfplan-new`, `.NAME.apfplan-old`): inside a swarm's folder, what the per-folder
/// writer of a UAV's folder left.
fn is_writer_name(name: &str) -> bool {
    name.starts_with('.')
        && [".apfplan-lock", ".apfplan-new", ".apfplan-old"]
            .iter()
            .any(|s| name.len() > s.len() + 1 && name.ends_with(s))
}

/// The extension of a mission file of a swarm's export, if `name` is one.
fn mission_extension(name: &str) -> Option<&'static str> {
    let ext = Path::new(name).extension()?;
    MISSION_EXTENSIONS.iter().copied().find(|e| ext == *e)
}

/// One entry of a folder: its name and whether it is a plain file or a folder (a link is
/// neither).
struct Entry {
    name: String,
    is_file: bool,
    is_dir: bool,
}

fn entries(dir: &Path) -> Result<Vec<Entry>, OutputError> {
    let read_err = |source| OutputError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    };
    let mut out = Vec::new();
    for entry in fs::read_dir(dir).map_err(read_err)? {
        let entry = entry.map_err(read_err)?;
        let kind = entry.file_type().map_err(read_err)?;
        out.push(Entry {
            name: entry.file_name().to_string_lossy().into_owned(),
            is_file: kind.is_file(),
            is_dir: kind.is_dir(),
        });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(out)
}

fn foreign(dir: &Path, entry: &str) -> OutputError {
    OutputError::Foreign {
        dir: dir.to_path_buf(),
        entry: entry.to_owned(),
    }
}

/// The files (paths relative to `out`) that a write of `layout` carries from the existing
/// folder `out` into the new one, or the first foreign entry. `new_folders` are the folders
/// of the new content (a swarm's UAVs and `swarm`).
///
/// # Errors
/// [`OutputError::Foreign`] for an entry apfplan did not write, [`OutputError::CreateDir`]
/// for a folder that cannot be read or an `out` that is no folder.
pub(super) fn carried(
    out: &Path,
    layout: Layout,
    new_folders: &[&str],
) -> Result<Vec<PathBuf>, OutputError> {
    let meta = match fs::symlink_metadata(out) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(source) => {
            return Err(OutputError::CreateDir {
                dir: out.to_path_buf(),
                source,
            });
        }
    };
    if !meta.is_dir() {
        return Err(OutputError::CreateDir {
            dir: out.to_path_buf(),
            source: io::Error::new(io::ErrorKind::NotADirectory, "it exists and is no folder"),
        });
    }
    let mut keep = Vec::new();
    match layout {
        Layout::Run => run_folder(out, Path::new(""), &mut keep)?,
        Layout::Missions(ext) => missions_folder(out, Path::new(""), Some(ext), &mut keep)?,
        Layout::Swarm => {
            for e in entries(out)? {
                let rel = Path::new(&e.name);
                let sub = out.join(&e.name);
                if new_folders.contains(&e.name.as_str()) {
                    if !e.is_dir {
                        return Err(foreign(out, &e.name));
                    }
                    run_folder(&sub, rel, &mut keep)?;
                } else if e.is_file
                    && (RUN_FILES.contains(&e.name.as_str()) || is_temp_name(&e.name))
                {
                    // A single run's files: replaced by the swarm.
                } else if e.is_file && MISSION_FILES.contains(&e.name.as_str()) {
                    keep.push(rel.to_path_buf());
                } else if is_writer_name(&e.name) && (e.is_file || e.is_dir) {
                    // Swept with the previous swarm.
                } else if e.is_dir && e.name == MISSIONS_FOLDER {
                    missions_folder(&sub, rel, None, &mut keep)?;
                } else if e.is_dir {
                    // A UAV no longer in the scenario: removed, if it is a run's folder.
                    run_folder(&sub, rel, &mut Vec::new())?;
                } else {
                    return Err(foreign(out, &e.name));
                }
            }
        }
    }
    keep.sort();
    Ok(keep)
}

/// Checks a [`Layout::Run`] folder `dir` (at `rel` in the output) and adds its mission
/// files to `keep`.
fn run_folder(dir: &Path, rel: &Path, keep: &mut Vec<PathBuf>) -> Result<(), OutputError> {
    for e in entries(dir)? {
        let name = e.name.as_str();
        if !(e.is_file
            && (RUN_FILES.contains(&name) || MISSION_FILES.contains(&name) || is_temp_name(name)))
        {
            return Err(foreign(dir, name));
        }
        if MISSION_FILES.contains(&name) {
            keep.push(rel.join(name));
        }
    }
    Ok(())
}

/// Checks a [`Layout::Missions`] folder `dir` (at `rel` in the output) and adds to `keep`
/// its mission files of another extension than `replaced` (all of them for `None`).
fn missions_folder(
    dir: &Path,
    rel: &Path,
    replaced: Option<&str>,
    keep: &mut Vec<PathBuf>,
) -> Result<(), OutputError> {
    for e in entries(dir)? {
        let name = e.name.as_str();
        match mission_extension(name) {
            Some(ext) if e.is_file => {
                if replaced != Some(ext) {
                    keep.push(rel.join(name));
                }
            }
            _ if e.is_file && is_temp_name(name) => {}
            _ => return Err(foreign(dir, name)),
        }
    }
    Ok(())
}
