//! Overrides of scene values by key path (`combustion.c_min`,
//! `tree[0].combustion.moisture`, `emitter[1].temperature`, …), applied to
//! the scene's TOML before it is deserialised, so every field of a scene file
//! can be set from the command line (`treefire sweep --set`). A bad key or
//! value is an error naming the override.

use std::path::Path;

use crate::params::CombustionParams;
use crate::scene::{Scene, SceneError};

/// One `key = value` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Key path, e.g. `tree[0].combustion.moisture`.
    pub key: String,
    /// The value as written by the user, e.g. `0.3`.
    pub text: String,
    /// The value as TOML.
    pub value: toml::Value,
}

impl Override {
    /// `key` = `text`; `text` is read as a TOML value (number, boolean,
    /// array, quoted string), else taken as a bare string (`fir`).
    pub fn new(key: &str, text: &str) -> Result<Override, String> {
        parse_key(key)?;
        Ok(Override { key: key.into(), text: text.into(), value: parse_value(text) })
    }
}

/// A TOML value from user text; text that is not TOML is a string.
pub fn parse_value(text: &str) -> toml::Value {
    let t = text.trim();
    match toml::from_str::<toml::Table>(&format!("v = {t}")) {
        Ok(mut table) => table.remove("v").unwrap_or_else(|| toml::Value::String(t.into())),
        Err(_) => toml::Value::String(t.into()),
    }
}

/// One segment of a key path: a table key with an optional array index.
#[derive(Debug, Clone, PartialEq)]
struct Segment {
    name: String,
    index: Option<usize>,
}

fn parse_key(key: &str) -> Result<Vec<Segment>, String> {
    let bad = |why: &str| format!("key `{key}`: {why}");
    if key.trim().is_empty() {
        return Err(bad("empty"));
    }
    key.split('.')
        .map(|seg| {
            let (name, index) = match seg.split_once('[') {
                None => (seg, None),
                Some((n, rest)) => {
                    let i = rest
                        .strip_suffix(']')
                        .and_then(|i| i.parse::<usize>().ok())
                        .ok_or_else(|| bad(&format!("`{seg}`: write an index as name[0]")))?;
                    (n, Some(i))
                }
            };
            let ok = !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
            if !ok {
                return Err(bad(&format!("`{seg}` is not a field name")));
            }
            Ok(Segment { name: name.into(), index })
        })
        .collect()
}

/// The TOML name of a scene key: the scene file writes `[[tree]]` and
/// `[[emitter]]`, which a key may also call `trees` / `emitters`.
fn toml_name(name: &str) -> &str {
    match name {
        "trees" => "tree",
        "emitters" => "emitter",
        n => n,
    }
}

/// Sets `key` to `value` inside `doc`, creating missing tables; an index must
/// name an existing element of an array of tables. An integer written where
/// the scene has a float becomes a float.
pub fn set_path(doc: &mut toml::Table, key: &str, value: toml::Value) -> Result<(), String> {
    let segs = parse_key(key)?;
    let mut table = doc;
    for (n, seg) in segs.iter().enumerate() {
        let name = toml_name(&seg.name);
        let last = n + 1 == segs.len();
        match seg.index {
            Some(i) => {
                let arr = match table.get_mut(name) {
                    Some(toml::Value::Array(a)) => a,
                    Some(_) => return Err(format!("key `{key}`: `{name}` is not a list")),
                    None => return Err(format!("key `{key}`: the scene has no `{name}` list")),
                };
                let len = arr.len();
                let Some(item) = arr.get_mut(i) else {
                    return Err(format!("key `{key}`: index {i} out of range (the scene has {len} `{name}`)"));
                };
                if last {
                    *item = coerce(Some(item), value);
                    return Ok(());
                }
                table = match item {
                    toml::Value::Table(t) => t,
                    _ => return Err(format!("key `{key}`: `{name}[{i}]` is not a table")),
                };
            }
            None if last => {
                // A combustion key may be given by its older name: set the
                // current one, so the two spellings never meet in one table.
                let in_combustion = n > 0 && segs[n - 1].name == "combustion";
                let name = if in_combustion { CombustionParams::canonical_key(name) } else { name };
                let old = if in_combustion {
                    let alias = CombustionParams::FIELDS.iter().find(|d| d.name == name).and_then(|d| d.alias);
                    alias.and_then(|a| table.remove(a))
                } else {
                    None
                };
                let v = coerce(table.get(name).or(old.as_ref()), value);
                table.insert(name.into(), v);
                return Ok(());
            }
            None => {
                let entry = table.entry(name).or_insert_with(|| toml::Value::Table(toml::Table::new()));
                table = match entry {
                    toml::Value::Table(t) => t,
                    _ => return Err(format!("key `{key}`: `{name}` is a value, not a table")),
                };
            }
        }
    }
    Ok(())
}

fn coerce(old: Option<&toml::Value>, new: toml::Value) -> toml::Value {
    match (old, new) {
        (Some(toml::Value::Float(_)), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
        (_, v) => v,
    }
}

/// Reads the scene file at `path`, applies `overrides` in order, then
/// deserialises and validates it. Errors name the file and the first
/// override that breaks the scene. Relative tree files resolve against the
/// scene's folder, as [`Scene::load`].
pub fn load_with_overrides(path: &Path, overrides: &[Override]) -> Result<Scene, SceneError> {
    let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io { path: path.into(), source })?;
    let mut scene = parse_with_overrides(&text, path, overrides)?;
    let base = path.parent().unwrap_or(Path::new(""));
    for t in &mut scene.trees {
        if let Some(f) = &t.file {
            if f.is_relative() {
                t.file = Some(base.join(f));
            }
        }
    }
    Ok(scene)
}

/// [`load_with_overrides`] on scene text (`path` names it in messages).
pub fn parse_with_overrides(text: &str, path: &Path, overrides: &[Override]) -> Result<Scene, SceneError> {
    // The file alone first, so its own errors keep their line numbers.
    let mut scene = Scene::parse(text, path)?;
    let mut doc: toml::Table = toml::from_str(text).map_err(|e| SceneError::Parse {
        path: path.into(),
        line: None,
        message: e.message().replace('\n', " "),
    })?;
    let invalid = |o: &Override, message: String| SceneError::Invalid {
        path: path.into(),
        message: format!("override {}={}: {message}", o.key, o.text),
    };
    for o in overrides {
        set_path(&mut doc, &o.key, o.value.clone()).map_err(|m| invalid(o, m))?;
        scene = toml::Value::Table(doc.clone())
            .try_into()
            .map_err(|e: toml::de::Error| invalid(o, e.message().replace('\n', " ")))?;
        scene.validate(path).map_err(|e| invalid(o, without_path(e)))?;
    }
    Ok(scene)
}

/// The message of a validation error without the file (already named).
fn without_path(e: SceneError) -> String {
    match e {
        SceneError::Param { source, .. } => source.to_string(),
        SceneError::Invalid { message, .. } => message,
        other => other.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: &str = "s.toml";
    const TEXT: &str = "[combustion]\nc_min = 0.2\n[[tree]]\npreset = \"fir\"\n[[emitter]]\ntype = \"fire\"\nposition = [0, 0.3, 0]\nradius = 0.3\n";

    fn with(o: &[(&str, &str)]) -> Result<Scene, SceneError> {
        let o: Vec<Override> = o.iter().map(|(k, v)| Override::new(k, v).unwrap()).collect();
        parse_with_overrides(TEXT, Path::new(P), &o)
    }

    #[test]
    fn sets_existing_new_nested_and_indexed_values() {
        let s = with(&[
            ("combustion.c_min", "0.5"),
            ("combustion.moisture", "1"),
            ("simulation.dt", "0.02"),
            ("tree[0].combustion.moisture", "0.7"),
            ("tree[0].preset", "deciduous"),
            ("tree[0].position", "[1, 0, 2]"),
            ("emitter[0].temperature", "900"),
            ("fire.velocity_resolution", "24"),
        ])
        .unwrap();
        assert_eq!(s.combustion.c_min, 0.5);
        assert_eq!(s.combustion.moisture, 1.0);
        assert_eq!(s.simulation.dt, 0.02);
        assert_eq!(s.tree_combustion(0).unwrap().moisture, 0.7);
        assert_eq!(s.trees[0].preset.as_deref(), Some("deciduous"));
        assert_eq!(s.trees[0].position, [1.0, 0.0, 2.0]);
        assert_eq!(s.fire.velocity_resolution, 24);
        match &s.emitters[0] {
            crate::fluid::Emitter::Fire(f) => assert_eq!(f.temperature, 900.0),
            e => panic!("{e:?}"),
        }
    }

    #[test]
    fn bad_keys_and_values_name_the_override() {
        for (k, v, needle) in [
            ("combustion.cmin", "0.1", "cmin"),
            ("combustion.c_min", "2.0", "combustion.c_min"),
            ("combustion.c_min", "abc", "combustion.c_min=abc"),
            ("tree[3].scale", "2", "index 3 out of range"),
            ("combustion.c_min.x", "1", "not a table"),
        ] {
            let e = with(&[(k, v)]).unwrap_err().to_string();
            assert!(e.contains(needle) && e.contains(P), "{k}={v}: {e}");
        }
        assert!(Override::new("tree[x].scale", "1").unwrap_err().contains("tree[x]"));
        assert!(Override::new("a..b", "1").is_err());
    }

    /// An older key name and the current one are one parameter, whichever the
    /// scene and the override use.
    #[test]
    fn old_and_new_names_are_one_key() {
        let text = "[combustion]\nc_d = 0.2\n[[tree]]\npreset = \"fir\"\n[tree.combustion]\nw = 2e-3\n";
        for key in ["combustion.c_d", "combustion.breaking_coefficient"] {
            let o = [Override::new(key, "0.7").unwrap()];
            let s = parse_with_overrides(text, Path::new(P), &o).unwrap();
            assert_eq!(s.combustion.breaking_coefficient, 0.7, "{key}");
            assert_eq!(s.tree_combustion(0).unwrap().evaporation_rate, 2e-3);
            assert_eq!(s.tree_combustion(0).unwrap().breaking_coefficient, 0.7);
        }
        let o = [Override::new("tree[0].combustion.evaporation_rate", "3e-3").unwrap()];
        let s = parse_with_overrides(text, Path::new(P), &o).unwrap();
        assert_eq!(s.tree_combustion(0).unwrap().evaporation_rate, 3e-3);
    }
}
