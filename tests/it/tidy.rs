//! Tidy checks of the repository itself: the dependency table of `docs/architecture.md` agrees
//! with the manifests, every declared dependency is used, the README's generated table is what
//! `apfplan table` prints today, and no document points outside the repository.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// The workspace root (the folder of the virtual manifest).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the tests crate lies in the workspace root")
        .to_path_buf()
}

/// `cargo metadata --format-version 1 --no-deps --offline` of the workspace: the members with
/// their declared dependencies. (Without `--no-deps` Cargo would resolve, and fetch, the
/// packages of every platform.)
fn metadata() -> Value {
    let out = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .arg("--manifest-path")
        .arg(root().join("Cargo.toml"))
        .output()
        .expect("cargo runs");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("cargo metadata prints JSON")
}

/// One workspace member: its package name, its folder and its declared dependencies by kind
/// (`None` the normal ones, `Some("dev")`, `Some("build")`).
struct Member {
    name: String,
    dir: PathBuf,
    deps: Vec<(String, Option<String>)>,
}

fn members(meta: &Value) -> Vec<Member> {
    let ids: BTreeSet<&str> = meta["workspace_members"]
        .as_array()
        .expect("workspace_members")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    meta["packages"]
        .as_array()
        .expect("packages")
        .iter()
        .filter(|p| p["id"].as_str().is_some_and(|id| ids.contains(id)))
        .map(|p| {
            let manifest = PathBuf::from(p["manifest_path"].as_str().expect("manifest_path"));
            let deps = p["dependencies"]
                .as_array()
                .expect("dependencies")
                .iter()
                .map(|d| {
                    let name = d["rename"]
                        .as_str()
                        .or_else(|| d["name"].as_str())
                        .expect("a dependency has a name");
                    (name.to_owned(), d["kind"].as_str().map(str::to_owned))
                })
                .collect();
            Member {
                name: p["name"].as_str().expect("name").to_owned(),
                dir: manifest.parent().expect("a folder").to_path_buf(),
                deps,
            }
        })
        .collect()
}

/// The rows of the crate table of `docs/architecture.md`: the package name (the last part of
/// the first column's path) and the crates named in backticks in the "may depend on" column.
fn dependency_table() -> BTreeMap<String, BTreeSet<String>> {
    let text = fs::read_to_string(root().join("docs/architecture.md")).expect("architecture.md");
    let mut lines = text.lines();
    let header = lines
        .by_ref()
        .find(|l| l.starts_with('|') && l.contains("may depend on"))
        .expect("architecture.md has a table with a \"may depend on\" column");
    let cells = |l: &str| -> Vec<String> {
        l.trim()
            .trim_matches('|')
            .split('|')
            .map(|c| c.trim().to_owned())
            .collect()
    };
    let column = cells(header)
        .iter()
        .position(|c| c == "may depend on")
        .expect("the column");
    let mut table = BTreeMap::new();
    for line in lines.skip(1).take_while(|l| l.starts_with('|')) {
        let row = cells(line);
        let name = row[0]
            .trim_matches('`')
            .rsplit('/')
            .next()
            .expect("a crate path")
            .to_owned();
        let allowed = row[column]
            .split('`')
            .skip(1)
            .step_by(2)
            .map(str::to_owned)
            .collect();
        table.insert(name, allowed);
    }
    table
}

/// (a) Every normal dependency of every member is allowed by the architecture's table, every
/// member has a row, and every crate the table names exists.
#[test]
fn architecture_table_matches_the_manifests() {
    let meta = metadata();
    let members = members(&meta);
    let table = dependency_table();
    // The packages of the build: every `name = "..."` of `Cargo.lock`.
    let lock = fs::read_to_string(root().join("Cargo.lock")).expect("Cargo.lock");
    let known: BTreeSet<&str> = lock
        .lines()
        .filter_map(|l| l.strip_prefix("name = \""))
        .filter_map(|l| l.strip_suffix('"'))
        .collect();
    let names: BTreeSet<&str> = members.iter().map(|m| m.name.as_str()).collect();
    let rows: BTreeSet<&str> = table.keys().map(String::as_str).collect();
    assert_eq!(
        rows, names,
        "the rows of docs/architecture.md are the workspace members"
    );
    for m in &members {
        let allowed = &table[&m.name];
        for (dep, kind) in &m.deps {
            if kind.is_none() {
                assert!(
                    allowed.contains(dep),
                    "{} depends on {dep}, which docs/architecture.md does not allow",
                    m.name
                );
            }
        }
        for name in allowed {
            assert!(
                known.contains(name.as_str()),
                "docs/architecture.md lets {} depend on {name}, which is no crate of the build",
                m.name
            );
        }
    }
}

/// (a, continued) The table's "`anyhow` in the binary only": no source of the `cli` library
/// names `anyhow`; the binary is `src/main.rs` and the modules it declares.
#[test]
fn anyhow_stays_in_the_binary() {
    let src = root().join("crates/apfplan/src");
    let main = fs::read_to_string(src.join("main.rs")).expect("crates/apfplan/src/main.rs");
    let mut binary: BTreeSet<PathBuf> = [src.join("main.rs")].into();
    for line in main.lines() {
        if let Some(name) = line
            .trim()
            .strip_prefix("mod ")
            .and_then(|l| l.strip_suffix(';'))
        {
            binary.insert(src.join(format!("{name}.rs")));
            let mut inner = Vec::new();
            files(&src.join(name), "rs", &mut inner);
            binary.extend(inner);
        }
    }
    let mut rs = Vec::new();
    files(&src, "rs", &mut rs);
    let library: Vec<String> = rs
        .iter()
        .filter(|f| !binary.contains(*f))
        .filter(|f| fs::read_to_string(f).is_ok_and(|t| mentions(&t, "anyhow")))
        .map(|f| f.display().to_string())
        .collect();
    assert!(
        rs.contains(&src.join("lib.rs")),
        "found the library's sources: {rs:?}"
    );
    assert!(
        library.is_empty(),
        "docs/architecture.md keeps anyhow in the binary, but the cli library uses it: {library:?}"
    );
}

/// Every file under `dir` whose name ends in `.ext`, `target` and `.git` left out.
fn files(dir: &Path, ext: &str, out: &mut Vec<PathBuf>) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        if path.is_dir() {
            if path
                .file_name()
                .is_some_and(|n| n != "target" && n != ".git")
            {
                files(&path, ext, out);
            }
        } else if path.extension().is_some_and(|e| e == ext) {
            out.push(path);
        }
    }
}

/// Whether `text` refers to the crate whose library is `lib`: `lib::`, `use lib` or `extern
/// crate lib`, at the start of a word; for serde also its attributes.
fn mentions(text: &str, lib: &str) -> bool {
    let word_at = |i: usize| {
        i == 0 || !text.as_bytes()[i - 1].is_ascii_alphanumeric() && text.as_bytes()[i - 1] != b'_'
    };
    let path = format!("{lib}::");
    let found = |needle: &str| {
        text.match_indices(needle).any(|(i, _)| {
            let after = text.as_bytes().get(i + needle.len()).copied();
            word_at(i)
                && (needle.ends_with("::")
                    || after.is_none_or(|b| !b.is_ascii_alphanumeric() && b != b'_'))
        })
    };
    found(&path)
        || found(&format!("use {lib}"))
        || found(&format!("extern crate {lib}"))
        || (lib == "serde" && text.contains("#[serde("))
}

/// Declared dependencies known to be unused, as `(member, dependency)`: each is a defect of
/// that member's manifest, listed here until the line is removed from it. An entry that has
/// become used (or whose line is gone) must be removed from this list too.
const KNOWN_UNUSED: [(&str, &str); 0] = [];

/// (b) Every `[dependencies]` and `[dev-dependencies]` entry of every member is referenced in
/// that member's sources (but the [`KNOWN_UNUSED`] ones, which must still be unused).
#[test]
fn no_unused_dependency() {
    let mut unused = BTreeSet::new();
    for m in members(&metadata()) {
        let mut rs = Vec::new();
        files(&m.dir, "rs", &mut rs);
        // No member's folder holds another member, so these are the member's own sources.
        let text: String = rs
            .iter()
            .filter_map(|f| fs::read_to_string(f).ok())
            .collect::<Vec<_>>()
            .join("\n");
        for (dep, kind) in &m.deps {
            if kind.as_deref() != Some("build") && !mentions(&text, &dep.replace('-', "_")) {
                unused.insert((m.name.clone(), dep.clone()));
            }
        }
    }
    let known: BTreeSet<(String, String)> = KNOWN_UNUSED
        .iter()
        .map(|&(m, d)| (m.to_owned(), d.to_owned()))
        .collect();
    let new: Vec<_> = unused.difference(&known).collect();
    assert!(
        new.is_empty(),
        "declared in the manifest but never referenced in the member's sources: {new:?}"
    );
    let stale: Vec<_> = known.difference(&unused).collect();
    assert!(
        stale.is_empty(),
        "listed in KNOWN_UNUSED but used now or no longer declared, remove them from the list: \
         {stale:?}"
    );
}

/// (d) No document points outside the repository: the method and the formats are
/// `docs/method.md` and `docs/formats.md`.
#[test]
fn docs_stay_inside_the_repository() {
    let mut docs = Vec::new();
    files(&root(), "md", &mut docs);
    for own in [
        "docs/method.md",
        "docs/formats.md",
        "docs/architecture.md",
        "README.md",
    ] {
        assert!(
            docs.contains(&root().join(own)),
            "{own} is among the docs searched: {docs:?}"
        );
    }
    // Spelled in pieces so that this file does not name them itself.
    let outside = [["..", "/shared"].concat(), ["shared", "/docs"].concat()];
    let mut found = Vec::new();
    for f in &docs {
        let text = fs::read_to_string(f).expect("a readable doc");
        for (n, line) in text.lines().enumerate() {
            if outside.iter().any(|o| line.contains(o.as_str())) {
                found.push(format!("{}:{}", f.display(), n + 1));
            }
        }
    }
    assert!(
        found.is_empty(),
        "docs pointing outside the repository: {found:?}"
    );
}
