//! Key paths (`obstacle[3].radius`) and the source spans they point at, from the spanned TOML
//! document (`toml::de::DeTable`). Used only to write error messages.

use std::fmt;
use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One step of a key path: a table key or an array index (0-based).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A key of a table.
    Key(String),
    /// An index into an array (0-based, in file order).
    Index(usize),
}

/// A path from the document root to a value, written `obstacle[3].radius`.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct KeyPath(pub Vec<Segment>);

impl KeyPath {
    /// The empty path (the document itself).
    pub fn root() -> Self {
        KeyPath(Vec::new())
    }

    /// This path with a key appended.
    #[must_use]
    pub fn key(&self, key: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Key(key.to_owned()));
        p
    }

    /// This path with an index appended.
    #[must_use]
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Index(i));
        p
    }

    /// True for the root path.
    pub fn is_root(&self) -> bool {
        self.0.is_empty()
    }
}

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Segment::Key(k) if i == 0 => write!(f, "{k}")?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// The span of the value at `path`; for a missing key, the span of the
/// deepest existing table on the path (so the message points at that table).
pub fn span_of(doc: &Spanned<DeTable<'_>>, path: &KeyPath) -> Range<usize> {
    let mut span = doc.span();
    let mut table: Option<&DeTable<'_>> = Some(doc.get_ref());
    let mut value: Option<&DeValue<'_>> = None;
    for seg in &path.0 {
        let next = match (seg, table, value) {
            (Segment::Key(k), Some(t), _) | (Segment::Key(k), None, Some(DeValue::Table(t))) => {
                t.get(k.as_str())
            }
            (Segment::Index(i), _, Some(DeValue::Array(a))) => a.get(*i),
            _ => None,
        };
        let Some(next) = next else { break };
        span = next.span();
        value = Some(next.get_ref());
        table = None;
    }
    span
}

/// The string at `path`, if the document has one there.
pub fn str_at<'d>(doc: &'d Spanned<DeTable<'_>>, path: &KeyPath) -> Option<&'d str> {
    let mut value: Option<&DeValue<'_>> = None;
    for (i, seg) in path.0.iter().enumerate() {
        value = Some(
            match (seg, value) {
                (Segment::Key(k), None) if i == 0 => doc.get_ref().get(k.as_str()),
                (Segment::Key(k), Some(DeValue::Table(t))) => t.get(k.as_str()),
                (Segment::Index(n), Some(DeValue::Array(a))) => a.get(*n),
                _ => None,
            }?
            .get_ref(),
        );
    }
    value?.as_str()
}

/// The path of the value whose span is exactly `span` (a table an error is about, e.g. one
/// with a missing key), or else the deepest key path containing `span.start`.
pub fn path_of_span(doc: &Spanned<DeTable<'_>>, span: &Range<usize>) -> KeyPath {
    if doc.span() == *span {
        return KeyPath::root();
    }
    let mut path = KeyPath::root();
    if table_exact(doc.get_ref(), span, &mut path) {
        return path;
    }
    path_at(doc, span.start)
}

fn table_exact(table: &DeTable<'_>, span: &Range<usize>, path: &mut KeyPath) -> bool {
    for (k, v) in table {
        path.0.push(Segment::Key(k.get_ref().to_string()));
        // The deepest match first: an array of tables and its only table share a span.
        if value_exact(v.get_ref(), span, path) || v.span() == *span {
            return true;
        }
        path.0.pop();
    }
    false
}

fn value_exact(value: &DeValue<'_>, span: &Range<usize>, path: &mut KeyPath) -> bool {
    match value {
        DeValue::Table(t) => table_exact(t, span, path),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                path.0.push(Segment::Index(i));
                if value_exact(item.get_ref(), span, path) || item.span() == *span {
                    return true;
                }
                path.0.pop();
            }
            false
        }
        _ => false,
    }
}

/// The deepest key path whose key or value span contains `offset`.
pub fn path_at(doc: &Spanned<DeTable<'_>>, offset: usize) -> KeyPath {
    let mut path = KeyPath::root();
    table_path_at(doc.get_ref(), offset, &mut path);
    path
}

fn contains(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

/// Appends to `path` the deepest match inside `table`; true if anything matched.
fn table_path_at(table: &DeTable<'_>, offset: usize, path: &mut KeyPath) -> bool {
    for (k, v) in table {
        if contains(&k.span(), offset) {
            path.0.push(Segment::Key(k.get_ref().to_string()));
            return true;
        }
        let before = path.0.len();
        path.0.push(Segment::Key(k.get_ref().to_string()));
        if value_path_at(v.get_ref(), offset, path) || contains(&v.span(), offset) {
            return true;
        }
        path.0.truncate(before);
    }
    false
}

fn value_path_at(value: &DeValue<'_>, offset: usize, path: &mut KeyPath) -> bool {
    match value {
        DeValue::Table(t) => table_path_at(t, offset, path),
        DeValue::Array(a) => {
            for (i, item) in a.iter().enumerate() {
                let before = path.0.len();
                path.0.push(Segment::Index(i));
                if value_path_at(item.get_ref(), offset, path) || contains(&item.span(), offset) {
                    return true;
                }
                path.0.truncate(before);
            }
            false
        }
        _ => false,
    }
}

/// A 1-based line and column (in characters) of a byte offset, with the line's text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Position {
    /// Line, 1-based.
    pub line: usize,
    /// Column in characters, 1-based.
    pub column: usize,
    /// The text of that line (without its end of line).
    pub text: String,
    /// How many characters of the line to underline (at least 1).
    pub width: usize,
}

impl Position {
    /// The position of `span` in `source` (offsets beyond the end are clamped).
    pub fn of(source: &str, span: &Range<usize>) -> Position {
        let mut start = span.start.min(source.len());
        while !source.is_char_boundary(start) {
            start -= 1;
        }
        let line_start = source[..start].rfind('\n').map_or(0, |i| i + 1);
        let line_end = source[start..]
            .find('\n')
            .map_or(source.len(), |i| start + i);
        let text = source[line_start..line_end].trim_end_matches('\r');
        let line = source[..line_start].matches('\n').count() + 1;
        let column = source[line_start..start].chars().count() + 1;
        let mut end = span.end.clamp(start, line_end);
        while !source.is_char_boundary(end) {
            end -= 1;
        }
        let width = source[start..end].chars().count().max(1);
        Position {
            line,
            column,
            text: text.to_owned(),
            width,
        }
    }
}
