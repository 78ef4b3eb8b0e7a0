//! Writing output whole: a run's folder ([`write_run`]), a swarm's tree of folders
//! ([`write_swarm`]), a swarm's mission files ([`write_missions`]) and one mission file
//! ([`write_file`]).
//!
//! A run of `plan` or `track` writes a set of files into its output folder `OUT` (in the
//! folder `P`, named `N`); a swarm's `plan` writes a folder per UAV and `swarm/` into it. After
//! any failure or kill, `OUT` holds either the previous complete output or the new complete
//! output, never a mix (for a swarm: every UAV's folder and `swarm/` of one run, and the folders
//! of UAVs no longer in the scenario gone only with the new run), and what a killed run left
//! beside it is removed by the next run. The three writers are one mechanism, [`Layout`]
//! telling only what `OUT` may hold; they go through these steps:
//!
//! 1. **Lock.** `P/.N.apfplan-lock`, an empty file, is locked exclusively
//!    ([`std::fs::File::lock`]) for the rest of the write, so runs into one folder take turns:
//!    a later run waits, then replaces the earlier run whole. The lock file stays (a lock file
//!    removed after use would let two runs lock two different files of one name). The lock is
//!    taken after planning, so concurrent runs plan in parallel and wait only for each
//!    other's writing.
//! 2. **Recover and sweep.** `P/.N.apfplan-new` (a staging folder) and `P/.N.apfplan-old`
//!    (the previous run during a swap) exist only while a run holds the lock, so under the
//!    lock they are provably left by a killed run. If `OUT` is missing and `.N.apfplan-old`
//!    exists (a kill inside the two-rename fallback of step 5), the previous run is renamed
//!    back to `OUT`; then both are removed.
//! 3. **Check.** Every entry of an existing `OUT` must be one apfplan writes ([`Layout`]):
//!    for a run, the run files of `plan`, `track` and `fly` ([`RUN_FILES`]), the mission files
//!    of `export` ([`MISSION_FILES`]) or a temporary file of the per-file writer
//!    (`.apfplan-*.tmp`); for a swarm, folders holding only those, the swarm's mission folder
//!    ([`MISSIONS_FOLDER`]) and what a single run or a per-folder write left; for a swarm's
//!    missions, `<uav>.plan`, `.waypoints`, `.geojson`. Anything else (a folder, a file of
//!    another name, a link) refuses the run with [`OutputError::Foreign`] (exit 2) naming
//!    it, before anything is changed. So is an `OUT` that is the current folder or holds it.
//! 4. **Stage.** `P/.N.apfplan-new` is created beside `OUT` (so on the same filesystem), every
//!    file is written into it (a swarm's in their folders) and synced, the files the layout
//!    carries over (`export`'s mission files, which a run does not replace; a swarm's
//!    missions; the other formats of a swarm's missions) are hard-linked (or copied) into it,
//!    and every folder is synced. Old run files and stale temporary files are not carried over.
//! 5. **Swap.** Without `OUT`, the staging folder is renamed to `OUT`. Otherwise Linux's
//!    `renameat2(RENAME_EXCHANGE)` swaps the two folders in one step; where the system or the
//!    filesystem refuses it, `OUT` is renamed to `.N.apfplan-old` and the staging folder to
//!    `OUT` (a kill between the two renames leaves no `OUT`, the previous run whole in
//!    `.N.apfplan-old`, restored by the next run's step 2). `P` is synced.
//! 6. **Remove** the previous run, now under a hidden name (a failure here leaves it for the
//!    next run's sweep; the new run is in place either way).
//!
//! A failure before step 5 removes the staging folder and leaves `OUT` as it was.
//!
//! `export` of one UAV writes one file, which [`write_file`] replaces atomically (a temporary
//! file in the same folder, synced, renamed into place); it takes no lock, so an `export` into
//! a run's folder at the same moment as a `plan` into it may be lost with the previous run.

use std::ffi::OsString;
use std::fs::{self, File};
use std::io::{self, Write as _};
use std::path::{Path, PathBuf};

use apfplan::output::OutputFile;

mod layout;
#[cfg(test)]
mod tests;

pub use layout::Layout;

/// The files a run of `plan`, `track` or `fly` writes: a folder holding only these (and
/// [`MISSION_FILES`]) is apfplan's to replace.
pub const RUN_FILES: &[&str] = &[
    "traditional.csv",
    "improved.csv",
    "guided.csv",
    "summary.json",
    "track.csv",
    "plan-top.svg",
    "plan-3d.svg",
    "profiles.svg",
    "track.svg",
    "view.html",
    "fly.csv",
    "obstacles.csv",
    "first-window.csv",
    "fly-top.svg",
    "fly-profiles.svg",
];

/// The default files of `export` (`out/<scenario name>/mission.*`): kept across a run's
/// replacement of the folder.
pub const MISSION_FILES: &[&str] = &["mission.plan", "mission.waypoints", "mission.geojson"];

/// The extensions of the mission files, one per format of `export` (a swarm's export writes
/// `<uav>.<extension>`).
pub const MISSION_EXTENSIONS: &[&str] = &["plan", "waypoints", "geojson"];

/// The default folder of a swarm's mission files inside the swarm's output folder
/// (`out/<scenario name>/missions/`): carried over by a `plan` of the swarm.
pub const MISSIONS_FOLDER: &str = "missions";

/// Why the output could not be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The output folder (or the folder it goes in) cannot be created.
    #[error("cannot create the output folder `{dir}`")]
    CreateDir {
        /// The folder.
        dir: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
    /// A file cannot be written or renamed into place.
    #[error("cannot write `{path}`")]
    Write {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
    /// The output folder holds something apfplan did not write (exit 2).
    #[error(
        "the output folder `{dir}` holds `{entry}`, which apfplan did not write; apfplan \
         replaces its output folder whole, so choose an --out folder of its own"
    )]
    Foreign {
        /// The folder.
        dir: PathBuf,
        /// The foreign entry's name.
        entry: String,
    },
}

impl OutputError {
    /// The output folder the user named cannot be used as given (exit 2), rather than a
    /// failure of the system.
    pub fn is_input(&self) -> bool {
        matches!(self, OutputError::Foreign { .. })
    }
}

/// Where a run's folder lives: `OUT = parent/name` and the hidden names beside it.
struct Place {
    out: PathBuf,
    parent: PathBuf,
    stage: PathBuf,
    old: PathBuf,
    lock: PathBuf,
}

impl Place {
    fn new(out: &Path) -> Result<Self, OutputError> {
        // `--out .` or `--out a/..` name no folder of their own: find the real one.
        let resolved;
        let out_path = if out.file_name().is_some() {
            out
        } else {
            resolved = fs::canonicalize(out).map_err(|source| OutputError::CreateDir {
                dir: out.to_path_buf(),
                source,
            })?;
            &resolved
        };
        let (Some(parent), Some(name)) = (out_path.parent(), out_path.file_name()) else {
            return Err(OutputError::Foreign {
                dir: out.to_path_buf(),
                entry: out.display().to_string(),
            });
        };
        let parent = if parent.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            parent.to_path_buf()
        };
        let hidden = |suffix: &str| {
            let mut n = OsString::from(".");
            n.push(name);
            n.push(suffix);
            parent.join(n)
        };
        Ok(Place {
            out: out.to_path_buf(),
            stage: hidden(".apfplan-new"),
            old: hidden(".apfplan-old"),
            lock: hidden(".apfplan-lock"),
            parent,
        })
    }
}

fn write_err(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// Whether `path` exists (a link counts, whatever it points to).
fn exists(path: &Path) -> bool {
    fs::symlink_metadata(path).is_ok()
}

/// Removes a folder or file left by a killed run; a missing one is fine.
fn remove_any(path: &Path) -> io::Result<()> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.is_dir() => fs::remove_dir_all(path),
        Ok(_) => fs::remove_file(path),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    }
}

/// Makes the entries of a folder durable (a no-op where folders cannot be opened).
fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
    }
}

/// Step 3: the files of `OUT` to carry into the new content, or the foreign entry that
/// refuses the write.
fn check_entries(
    place: &Place,
    layout: Layout,
    new_folders: &[&str],
) -> Result<Vec<PathBuf>, OutputError> {
    let keep = layout::carried(&place.out, layout, new_folders)?;
    // Replacing the current folder (or one holding it) would pull it from under the shell.
    if let (Ok(out), Ok(cwd)) = (
        fs::canonicalize(&place.out),
        std::env::current_dir().and_then(fs::canonicalize),
    ) && cwd.starts_with(&out)
    {
        return Err(OutputError::Foreign {
            dir: place.out.clone(),
            entry: "the current folder".into(),
        });
    }
    Ok(keep)
}

/// Step 4: the new content at `place.stage`, every file and folder synced. `folders` are
/// `(folder, files)` with `""` for the top.
fn stage(
    place: &Place,
    folders: &[(&str, &[OutputFile])],
    keep: &[PathBuf],
) -> Result<(), OutputError> {
    fs::create_dir(&place.stage).map_err(write_err(&place.stage))?;
    let mut made: Vec<PathBuf> = vec![place.stage.clone()];
    for &(folder, files) in folders {
        let dir = place.stage.join(folder);
        if !folder.is_empty() {
            fs::create_dir(&dir).map_err(write_err(&place.out.join(folder)))?;
            made.push(dir.clone());
        }
        for f in files {
            // Errors name the file where the user looks for it.
            let shown = place.out.join(folder).join(&f.name);
            let mut file = File::create(dir.join(&f.name)).map_err(write_err(&shown))?;
            file.write_all(&f.bytes).map_err(write_err(&shown))?;
            file.sync_all().map_err(write_err(&shown))?;
        }
    }
    for rel in keep {
        let (from, to) = (place.out.join(rel), place.stage.join(rel));
        if let Some(dir) = to.parent()
            && !dir.exists()
        {
            fs::create_dir_all(dir).map_err(write_err(dir))?;
            made.push(dir.to_path_buf());
        }
        if fs::hard_link(&from, &to).is_err() {
            fs::copy(&from, &to).map_err(write_err(&to))?;
            File::open(&to)
                .and_then(|f| f.sync_all())
                .map_err(write_err(&to))?;
        }
    }
    // The inner folders first, the staging folder last.
    for dir in made.iter().rev() {
        sync_dir(dir).map_err(write_err(dir))?;
    }
    Ok(())
}

/// `renameat2(a, b, RENAME_EXCHANGE)`: both exist, their names swap in one step.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> io::Result<()> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE).map_err(io::Error::from)
}

#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> io::Result<()> {
    Err(io::Error::from(io::ErrorKind::Unsupported))
}

/// Step 5: the staged run becomes `OUT`; returns where the previous run is now, if any.
fn swap(place: &Place) -> Result<Option<&Path>, OutputError> {
    let err = write_err(&place.out);
    if !exists(&place.out) {
        fs::rename(&place.stage, &place.out).map_err(err)?;
        return Ok(None);
    }
    if exchange(&place.stage, &place.out).is_ok() {
        return Ok(Some(&place.stage));
    }
    fs::rename(&place.out, &place.old).map_err(write_err(&place.out))?;
    fs::rename(&place.stage, &place.out).map_err(err)?;
    Ok(Some(&place.old))
}

/// Writes a run's `files` as the whole content of the folder `out` (with the mission files
/// it already holds), as the module documentation describes.
///
/// # Errors
/// [`OutputError::Foreign`] for a folder holding what apfplan did not write (nothing is
/// changed), [`OutputError::CreateDir`] or [`OutputError::Write`] for the first step that
/// fails (the previous run is then left in place).
pub fn write_run(out: &Path, files: &[OutputFile]) -> Result<(), OutputError> {
    write_whole(out, Layout::Run, &[("", files)])
}

/// Writes a swarm's output as the whole content of the folder `out`: one folder per entry of
/// `folders` (`(name, files)`: each UAV's and `swarm`), every other UAV folder of the previous
/// swarm removed, the mission files it holds carried over ([`Layout::Swarm`]); all of it
/// appears in one step, or none of it.
///
/// # Errors
/// As [`write_run`]; a folder name of `folders` that is not one plain name is
/// [`OutputError::Write`].
pub fn write_swarm(out: &Path, folders: &[(String, Vec<OutputFile>)]) -> Result<(), OutputError> {
    for (name, _) in folders {
        let mut parts = Path::new(name).components();
        if !matches!(
            (parts.next(), parts.next()),
            (Some(std::path::Component::Normal(_)), None)
        ) {
            return Err(OutputError::Write {
                path: out.join(name),
                source: io::Error::new(io::ErrorKind::InvalidInput, "not a plain folder name"),
            });
        }
    }
    let folders: Vec<(&str, &[OutputFile])> = folders
        .iter()
        .map(|(n, f)| (n.as_str(), f.as_slice()))
        .collect();
    write_whole(out, Layout::Swarm, &folders)
}

/// Writes the mission files of one format of a swarm's export (`<uav>.<extension>`) as the
/// whole set of that format in the folder `out`, the files of the other formats kept
/// ([`Layout::Missions`]).
///
/// # Errors
/// As [`write_run`].
pub fn write_missions(
    out: &Path,
    extension: &'static str,
    files: &[OutputFile],
) -> Result<(), OutputError> {
    write_whole(out, Layout::Missions(extension), &[("", files)])
}

/// Steps 1 to 6 of the module documentation for the content `folders` of `layout`.
fn write_whole(
    out: &Path,
    layout: Layout,
    folders: &[(&str, &[OutputFile])],
) -> Result<(), OutputError> {
    let place = Place::new(out)?;
    fs::create_dir_all(&place.parent).map_err(|source| OutputError::CreateDir {
        dir: out.to_path_buf(),
        source,
    })?;
    let lock = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&place.lock)
        .map_err(write_err(&place.lock))?;
    lock.lock().map_err(write_err(&place.lock))?;
    if !exists(&place.out) && exists(&place.old) {
        fs::rename(&place.old, &place.out).map_err(write_err(&place.old))?;
    }
    remove_any(&place.stage).map_err(write_err(&place.stage))?;
    remove_any(&place.old).map_err(write_err(&place.old))?;
    let new_folders: Vec<&str> = folders
        .iter()
        .map(|f| f.0)
        .filter(|n| !n.is_empty())
        .collect();
    let keep = check_entries(&place, layout, &new_folders)?;
    let staged = stage(&place, folders, &keep).and_then(|()| swap(&place));
    match staged {
        Ok(previous) => {
            // The new run is in place; what follows only tidies up.
            let _ = sync_dir(&place.parent);
            if let Some(previous) = previous {
                let _ = remove_any(previous);
            }
            Ok(())
        }
        Err(e) => {
            let _ = remove_any(&place.stage);
            Err(e)
        }
    }
}

/// Writes one file atomically: a temporary file in the same folder (created with its
/// parents), flushed and synced, then renamed onto `path`.
///
/// # Errors
/// [`OutputError::CreateDir`] if the folder cannot be created, [`OutputError::Write`] if any
/// other step fails (the temporary file is then removed).
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    fs::create_dir_all(dir).map_err(|source| OutputError::CreateDir {
        dir: dir.to_path_buf(),
        source,
    })?;
    let err = write_err(path);
    let mut builder = tempfile::Builder::new();
    builder.prefix(".apfplan-").suffix(".tmp");
    // A temporary file is private (0600); the result is an ordinary file (0644).
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        builder.permissions(fs::Permissions::from_mode(0o644));
    }
    let mut tmp = builder.tempfile_in(dir).map_err(write_err(path))?;
    tmp.write_all(bytes).map_err(write_err(path))?;
    tmp.as_file().sync_all().map_err(write_err(path))?;
    tmp.persist(path).map_err(|e| err(e.error))?;
    Ok(())
}
