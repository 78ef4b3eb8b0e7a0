//! What a check needs to write an error (the source and its spanned document) and the
//! checks of single values: finite, positive, non-negative, counts.

use std::ops::Range;

use nalgebra::Vector3;
use toml::Spanned;
use toml::de::DeTable;

use super::spans::{self, KeyPath, Position};
use super::{ErrorKind, ScenarioError, Source, keys};

/// What the checks need to write an error: the source and its spanned document.
pub(crate) struct Ctx<'a> {
    pub source: &'a Source,
    pub doc: &'a Spanned<DeTable<'a>>,
}

impl Ctx<'_> {
    /// An error at `path` (its span in the file, when the document has it).
    pub fn error(
        &self,
        kind: ErrorKind,
        path: &KeyPath,
        message: impl Into<String>,
    ) -> ScenarioError {
        let position = Some(Box::new(Position::of(
            &self.source.text,
            &spans::span_of(self.doc, path),
        )));
        ScenarioError {
            file: self.source.file.clone(),
            key: (!path.is_root()).then(|| path.to_string()),
            position,
            message: message.into(),
            kind,
        }
    }

    /// An [`ErrorKind::Invalid`] error at `path`.
    pub fn invalid(&self, path: &KeyPath, message: impl Into<String>) -> ScenarioError {
        self.error(ErrorKind::Invalid, path, message)
    }
}

/// A TOML syntax error (no `doc`) or a schema error from deserialising (`doc` given), with the
/// key path found from the error's span.
pub(crate) fn toml_error(
    source: &Source,
    doc: Option<&Spanned<DeTable<'_>>>,
    e: &toml::de::Error,
) -> ScenarioError {
    let span: Option<Range<usize>> = e.span();
    let path = match (doc, &span) {
        (Some(d), Some(s)) => Some(spans::path_of_span(d, s)),
        _ => None,
    };
    let key = path
        .as_ref()
        .and_then(|p| (!p.is_root()).then(|| p.to_string()));
    let mut message = e.message().trim().replace('\n', "; ");
    if let (Some(d), Some(p)) = (doc, &path)
        && let Some(keys) = keys::of_kind_at(d, p)
        && let Some(rest) = message.strip_prefix("unknown field `")
        && let Some((field, _)) = rest.split_once('`')
    {
        // serde offers every key of the flat table; only those of the table's kind apply.
        let offered: Vec<String> = keys.iter().map(|k| format!("`{k}`")).collect();
        message = format!(
            "unknown field `{field}`, expected one of {}",
            offered.join(", ")
        );
    }
    let message = if source.text.trim().is_empty() {
        format!(
            "the file is empty; a scenario needs at least `name`, `[space]` and `[mission]` ({message})"
        )
    } else {
        message
    };
    ScenarioError {
        file: source.file.clone(),
        key,
        position: span.map(|s| Box::new(Position::of(&source.text, &s))),
        message,
        kind: if doc.is_some() {
            ErrorKind::Schema
        } else {
            ErrorKind::Syntax
        },
    }
}

/// A vector from a TOML triple.
pub(crate) fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// The axis names, for messages.
pub(crate) const AXES: [&str; 3] = ["x", "y", "z"];

impl Ctx<'_> {
    /// `x`, if finite.
    pub fn finite(&self, path: &KeyPath, x: f64) -> Result<f64, ScenarioError> {
        if x.is_finite() {
            Ok(x)
        } else {
            Err(self.invalid(path, format!("must be a finite number, got {x}")))
        }
    }

    /// `x`, if `|x| <= bound` (`what`: whose bound it is, for the message).
    pub fn within(
        &self,
        path: &KeyPath,
        x: f64,
        bound: f64,
        what: &str,
    ) -> Result<f64, ScenarioError> {
        if x.abs() <= bound {
            Ok(x)
        } else {
            Err(self.invalid(
                path,
                format!("{x:e} m is beyond {what} bound of +-{bound:e} m"),
            ))
        }
    }

    /// `x`, if finite and > 0.
    pub fn positive(&self, path: &KeyPath, x: f64) -> Result<f64, ScenarioError> {
        self.finite(path, x)?;
        if x > 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(path, format!("must be > 0, got {x}")))
        }
    }

    /// `x`, if finite and >= 0.
    pub fn non_negative(&self, path: &KeyPath, x: f64) -> Result<f64, ScenarioError> {
        self.finite(path, x)?;
        if x >= 0.0 {
            Ok(x)
        } else {
            Err(self.invalid(path, format!("must be >= 0, got {x}")))
        }
    }

    /// The vector, if every component is finite.
    pub fn vec3(&self, path: &KeyPath, a: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in a.iter().enumerate() {
            self.finite(&path.index(i), *x)?;
        }
        Ok(v3(a))
    }

    /// The vector, if every component is finite and > 0.
    pub fn positive3(&self, path: &KeyPath, a: [f64; 3]) -> Result<Vector3<f64>, ScenarioError> {
        for (i, x) in a.iter().enumerate() {
            self.positive(&path.index(i), *x)?;
        }
        Ok(v3(a))
    }

    /// `n` as a count, if at least `at_least`.
    pub fn count(&self, path: &KeyPath, n: i64, at_least: i64) -> Result<usize, ScenarioError> {
        if n < at_least {
            return Err(self.invalid(path, format!("must be >= {at_least}, got {n}")));
        }
        usize::try_from(n).map_err(|_| self.invalid(path, format!("{n} is too large")))
    }
}
