//! Key paths (`fluid[1].min`) and where a key is in the scene file's text, for errors that point at its
//! line.

use super::error::SceneError;
use std::fmt;
use std::ops::Range;

/// One step of a key path: a table key or an array index.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Seg {
    Key(String),
    Index(usize),
}

pub(super) struct KeyPath(pub(super) Vec<Seg>);

impl fmt::Display for KeyPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (n, s) in self.0.iter().enumerate() {
            match s {
                Seg::Key(k) if n == 0 => write!(f, "{k}")?,
                Seg::Key(k) => write!(f, ".{k}")?,
                Seg::Index(i) => write!(f, "[{i}]")?,
            }
        }
        Ok(())
    }
}

/// Parses `a.b[2].c` (or `a.b.2.c`).
pub(super) fn parse_path(s: &str) -> Option<KeyPath> {
    let mut segs = Vec::new();
    for part in s.split('.') {
        let (key, rest) = match part.find('[') {
            Some(p) => (&part[..p], &part[p..]),
            None => (part, ""),
        };
        if let Ok(i) = key.parse::<usize>() {
            segs.push(Seg::Index(i));
        } else if !key.is_empty() {
            segs.push(Seg::Key(key.to_string()));
        } else if rest.is_empty() {
            return None;
        }
        let mut rest = rest;
        while !rest.is_empty() {
            let close = rest.find(']')?;
            segs.push(Seg::Index(rest[1..close].parse().ok()?));
            rest = &rest[close + 1..];
        }
    }
    (!segs.is_empty()).then_some(KeyPath(segs))
}

/// 1-based line and column of a byte offset.
pub(super) fn line_col(source: &str, offset: usize) -> (usize, usize) {
    let before = &source[..offset.min(source.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.len(), |p| before.len() - p - 1)
        + 1;
    (line, column)
}

/// Byte span of the key at `path` in the document, or of its closest parent that is there (a key left at
/// its default has no line of its own).
pub(super) fn locate(source: &str, path: &[Seg]) -> Option<Range<usize>> {
    let doc = toml_edit::ImDocument::parse(source).ok()?;
    let mut table: &dyn toml_edit::TableLike = doc.as_table();
    let mut best = None;
    let mut segs = path.iter().peekable();
    while let Some(seg) = segs.next() {
        let Seg::Key(k) = seg else { return best };
        let Some((key, value)) = table.get_key_value(k) else {
            return best;
        };
        best = key.span().or(best);
        if let Some(Seg::Index(n)) = segs.peek() {
            segs.next();
            let Some(t) = value.as_array_of_tables().and_then(|a| a.get(*n)) else {
                return best;
            };
            best = t.span().or(best);
            table = t;
            continue;
        }
        match value.as_table_like() {
            Some(t) => table = t,
            None => return best,
        }
    }
    best
}

/// An error at byte span `span` of `source` (the text of `file`), or about the file as a whole.
pub(super) fn error_in(
    file: &str,
    source: &str,
    span: Option<Range<usize>>,
    message: String,
) -> SceneError {
    match span {
        Some(s) => {
            let (line, column) = line_col(source, s.start);
            SceneError::At {
                file: file.to_string(),
                line,
                column,
                message,
            }
        }
        None => SceneError::File {
            file: file.to_string(),
            message,
        },
    }
}

/// An error about the key at `path` (e.g. `boundaries[0].mesh`) of `source`, pointing at its line (or its
/// closest parent's), the message headed by the path.
pub(super) fn error_at(file: &str, source: &str, path: &str, message: String) -> SceneError {
    let span = parse_path(path).and_then(|segs| locate(source, &segs.0));
    error_in(file, source, span, format!("{path}: {message}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_parse() {
        assert_eq!(
            parse_path("fluid[1].min").unwrap().to_string(),
            "fluid[1].min"
        );
        assert_eq!(
            parse_path("fluid.1.min").unwrap().to_string(),
            "fluid[1].min"
        );
        assert!(parse_path("").is_none());
        assert!(parse_path("a[x]").is_none());
    }

    #[test]
    fn line_and_column() {
        assert_eq!(line_col("a\nbc = 1\n", 2), (2, 1));
        assert_eq!(line_col("a\nbc = 1\n", 5), (2, 4));
    }
}
