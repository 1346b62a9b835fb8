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

/// The key path of the value that holds byte `offset` of the document (`simulation.end_time`,
/// `fluid[0].min`, `simulation.gravity[1]`), so an error the TOML reader reports at a value (a wrong type, an
/// unknown variant) names its key; `None` where the offset is on a key or a table header, or the text does
/// not parse.
pub(super) fn path_at(source: &str, offset: usize) -> Option<String> {
    use toml_edit::{Item, TableLike, Value};
    fn table(t: &dyn TableLike, offset: usize, path: &mut Vec<Seg>) -> bool {
        t.iter().any(|(k, item)| {
            path.push(Seg::Key(k.to_string()));
            let found = match item {
                Item::Value(v) => value(v, offset, path),
                Item::Table(t) => table(t, offset, path),
                Item::ArrayOfTables(a) => a.iter().enumerate().any(|(i, t)| {
                    path.push(Seg::Index(i));
                    let found = table(t, offset, path);
                    if !found {
                        path.pop();
                    }
                    found
                }),
                Item::None => false,
            };
            if !found {
                path.pop();
            }
            found
        })
    }
    fn value(v: &Value, offset: usize, path: &mut Vec<Seg>) -> bool {
        if !v.span().is_some_and(|s| s.contains(&offset)) {
            return false;
        }
        match v {
            Value::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    path.push(Seg::Index(i));
                    if value(e, offset, path) {
                        return true;
                    }
                    path.pop();
                }
            }
            Value::InlineTable(t) => {
                table(t, offset, path);
            }
            _ => {}
        }
        true
    }
    let doc = toml_edit::ImDocument::parse(source).ok()?;
    let mut path = Vec::new();
    table(doc.as_table(), offset, &mut path).then(|| KeyPath(path).to_string())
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
    fn the_key_of_a_value() {
        let doc = "[simulation]\nend_time = \"soon\"\n[[fluid]]\nmin = [1, 2, 3]\n\
                   box = { min = [0.0, 0.0, 0.0] }\n";
        let at = |needle: &str| path_at(doc, doc.find(needle).unwrap());
        assert_eq!(at("\"soon").as_deref(), Some("simulation.end_time"));
        assert_eq!(at("[1, 2").as_deref(), Some("fluid[0].min"));
        assert_eq!(at("2, 3").as_deref(), Some("fluid[0].min[1]"));
        assert_eq!(at("{ min").as_deref(), Some("fluid[0].box"));
        assert_eq!(at("[0.0, 0.0, 0.0] }").as_deref(), Some("fluid[0].box.min"));
        assert_eq!(at("end_time"), None, "on a key");
        assert_eq!(at("[simulation]"), None, "on a header");
        assert_eq!(path_at("[a\n", 1), None, "not TOML");
    }

    #[test]
    fn line_and_column() {
        assert_eq!(line_col("a\nbc = 1\n", 2), (2, 1));
        assert_eq!(line_col("a\nbc = 1\n", 5), (2, 4));
    }
}
