//! The loader's one error type: it names the file, the key path and the line and column.

use std::fmt;

use super::spans::Position;

/// What class of problem a [`ScenarioError`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The scenario file (or a mesh or grid file it names) cannot be read.
    Io,
    /// The file is not valid TOML, or not UTF-8 text.
    Syntax,
    /// Valid TOML that does not fit the schema: an unknown key, a wrong type, a missing key.
    Schema,
    /// A value of the right type that is out of range or inconsistent (negative radius,
    /// `min >= max`, a start inside an obstacle, ...).
    Invalid,
    /// The file exceeds a documented size limit (bytes, obstacles, terrain samples).
    Limit,
}

/// An invalid scenario: every message names the file, the key path (`obstacle[3].radius`, with
/// 0-based indices in file order) when there is one, and the line and column with the offending
/// line shown when the problem has a place in the file.
///
/// Display:
///
/// ```text
/// bad.toml:12:10: obstacle[3].radius: must be > 0, got -5
///    |
/// 12 | radius = -5.0
///    |          ^^^^
/// ```
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct ScenarioError {
    /// The scenario file as the user named it (`<built-in>` for the compiled-in default).
    pub file: String,
    /// The key path, if the problem belongs to one key.
    pub key: Option<String>,
    /// The place in the scenario file, if known.
    pub position: Option<Box<Position>>,
    /// What is wrong, in one sentence.
    pub message: String,
    /// The class of the problem.
    pub kind: ErrorKind,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some(p) = &self.position {
            write!(f, ":{}:{}", p.line, p.column)?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "{k}: ")?;
        }
        write!(f, "{}", self.message)?;
        if let Some(p) = &self.position {
            let gutter = p.line.to_string().len();
            let pad = " ".repeat(gutter);
            // Long lines (binary garbage, generated files) are cut for the snippet.
            let text: String = p
                .text
                .chars()
                .take(160)
                .map(|c| {
                    if c.is_control() && c != '\t' {
                        '\u{fffd}'
                    } else {
                        c
                    }
                })
                .collect();
            let column = p.column.min(161);
            let width = p.width.min(161 - column + 1).max(1);
            write!(
                f,
                "\n{pad} |\n{} | {text}\n{pad} | {}{}",
                p.line,
                " ".repeat(column - 1),
                "^".repeat(width)
            )?;
        }
        Ok(())
    }
}
