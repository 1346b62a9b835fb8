//! `--set KEY=VALUE` overrides, applied to the parsed document before it is read as a [`Scene`].
//!
//! [`Scene`]: super::schema::Scene

use super::error::SceneError;
use super::keys::{parse_path, Seg};
use super::schema::Scene;

/// Applies one `KEY=VALUE` to the parsed document; VALUE is TOML (`0.5`, `[0, -9.81, 0]`, `true`) or, if it
/// does not parse as TOML, a plain string (`dfsph`). Returns the key path.
pub(super) fn apply_set(table: &mut toml::Table, arg: &str) -> Result<String, SceneError> {
    let err = |message: String| SceneError::Set {
        arg: arg.to_string(),
        message,
    };
    let (key, value) = arg
        .split_once('=')
        .ok_or_else(|| err("expected KEY=VALUE, e.g. simulation.end_time=0.5".into()))?;
    let path = parse_path(key.trim()).ok_or_else(|| {
        err(format!(
            "`{key}` is not a key path like simulation.end_time or fluid[0].min"
        ))
    })?;
    let value = value.trim();
    let value = toml::from_str::<toml::Table>(&format!("v = {value}"))
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| toml::Value::String(value.to_string()));
    let mut cur = table;
    let segs = &path.0;
    for (n, seg) in segs.iter().enumerate() {
        let last = n + 1 == segs.len();
        match seg {
            Seg::Key(k) if last => {
                cur.insert(k.clone(), value);
                return Ok(path.to_string());
            }
            Seg::Key(k) => {
                let entry = cur
                    .entry(k.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                match (entry, &segs[n + 1]) {
                    (toml::Value::Array(a), Seg::Index(i)) => {
                        let len = a.len();
                        let Some(toml::Value::Table(t)) = a.get_mut(*i) else {
                            return Err(err(format!(
                                "`{k}` has {len} entries, so [{i}] does not exist"
                            )));
                        };
                        if n + 2 == segs.len() {
                            return Err(err(
                                "cannot replace a whole table entry; set one of its keys".into(),
                            ));
                        }
                        cur = t;
                    }
                    (toml::Value::Table(t), Seg::Key(_)) => cur = t,
                    _ => return Err(err(format!("`{k}` is not a table here"))),
                }
            }
            Seg::Index(_) => continue,
        }
    }
    Err(err("empty key".into()))
}

/// The first of `sets` after which the document `table` fails to read as a [`Scene`] with the reader's
/// `message` (that of all the overrides together): the override a type error comes from, when several are
/// given.
pub(super) fn culprit(table: &toml::Table, sets: &[String], message: &str) -> Option<String> {
    let mut t = table.clone();
    sets.iter()
        .find(|arg| {
            apply_set(&mut t, arg).is_ok()
                && toml::Value::Table(t.clone())
                    .try_into::<Scene>()
                    .is_err_and(|e| e.message() == message)
        })
        .cloned()
}
