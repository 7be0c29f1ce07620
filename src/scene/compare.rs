//! Whether a scene may continue a run started with another: a restart may change `[time]
//! end` and anything in `[output]`; every other key changes the physics or the
//! discretisation and must give the same value.
//!
//! ```text
//!   checkpoint's scene ─validate─┐                      same physics?  yes ─▶ restart
//!                                ├─ compare, [time] end and [output] left out
//!   this run's scene ───validate─┘                      no ─▶ name the keys: walk both key
//!        trees; a key whose value differs counts when putting this run's value into the
//!        checkpoint's scene changes the validated scene (so `150` = `150.0`, and a key
//!        written out at its default = the key left out)
//! ```
//!
//! "Same physics" is decided on the validated scenes (SI values, defaults filled in),
//! compared field by field through their complete `Debug` rendering (floats in shortest
//! round-trip form, so equal renderings are equal bits). The keys are named from the TOML
//! trees, so a key added to the scene format later is covered without a list to maintain.

use super::{Limits, Scene};
use toml::{Table, Value};

/// A key whose value a restart may not change.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyChange {
    /// Key path, e.g. `time.max_step` or `particles[1].radius`.
    pub key: String,
    /// The value in the checkpoint's scene and in this run's, as written (or "absent").
    pub before: String,
    pub after: String,
}

impl std::fmt::Display for KeyChange {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} in the checkpoint's scene, {} in this one; a restart may change only [time] \
             end and the [output] section",
            self.before, self.after
        )
    }
}

/// Keys a restart may change.
fn may_change(key: &str) -> bool {
    key == "time.end" || key == "output" || key.starts_with("output.")
}

/// The scene with `end` and `[output]` blanked, and the text and source: what must match.
fn physics(scene: &Scene) -> String {
    let mut s = scene.clone();
    s.time.end = 0.0;
    s.output = super::OutputParams {
        directory: Default::default(),
        every: 0.0,
        checkpoint_every: None,
        fields: false,
        png: false,
    };
    s.text.clear();
    s.source.clear();
    // A DC field never reads the particles' permittivities.
    if !s.electric.is_ac() {
        for p in &mut s.particles {
            p.relative_permittivity = 0.0;
        }
    }
    format!("{s:?}")
}

/// Leaves of a TOML tree by key path; an array of tables also records its length.
fn leaves(prefix: &str, table: &Table, out: &mut Vec<(String, Value)>) {
    for (k, v) in table {
        let path = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match v {
            Value::Table(t) => leaves(&path, t, out),
            Value::Array(items) if !items.is_empty() && items.iter().all(Value::is_table) => {
                out.push((path.clone(), Value::Integer(items.len() as i64)));
                for (i, item) in items.iter().enumerate() {
                    leaves(&format!("{path}[{i}]"), item.as_table().unwrap(), out);
                }
            }
            other => out.push((path, other.clone())),
        }
    }
}

/// Splits a key path into its steps: `particles[1].radius` → particles, #1, radius.
fn steps(key: &str) -> Vec<Result<&str, usize>> {
    let mut out = Vec::new();
    for part in key.split('.') {
        match part.split_once('[') {
            Some((name, rest)) => {
                out.push(Ok(name));
                out.push(Err(rest
                    .trim_end_matches(']')
                    .parse()
                    .unwrap_or(usize::MAX)));
            }
            None => out.push(Ok(part)),
        }
    }
    out
}

/// `table` with the value at `key` set to `value` (removed when `None`); `None` when the
/// path does not exist in it (a particle only one scene has).
fn with_value(table: &Table, key: &str, value: Option<&Value>) -> Option<Table> {
    let mut root = Value::Table(table.clone());
    let steps = steps(key);
    let (last, path) = steps.split_last()?;
    let mut here = &mut root;
    for s in path {
        here = match (s, here) {
            (Ok(name), Value::Table(t)) => t
                .entry(name.to_string())
                .or_insert_with(|| Value::Table(Table::new())),
            (Err(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    match (last, here, value) {
        (Ok(name), Value::Table(t), Some(v)) => {
            t.insert(name.to_string(), v.clone());
        }
        (Ok(name), Value::Table(t), None) => {
            t.remove(*name);
        }
        _ => return None,
    }
    match root {
        Value::Table(t) => Some(t),
        _ => None,
    }
}

fn shown(v: Option<&Value>) -> String {
    v.map_or("absent (the default)".to_string(), written)
}

/// A value as a person writes it: floats in shortest round-trip form (`1e-6`, not
/// `0.000001`).
fn written(v: &Value) -> String {
    match v {
        Value::Float(x) => format!("{x:?}"),
        Value::Array(items) => {
            let parts: Vec<String> = items.iter().map(written).collect();
            format!("[{}]", parts.join(", "))
        }
        other => other.to_string(),
    }
}

/// The keys of `scene` whose values differ from those of the scene `before` (the text a
/// checkpoint holds) in a way a restart may not allow; empty when it may continue. Both are
/// validated for `limits`.
pub fn restart_changes(
    before: &Scene,
    scene: &Scene,
    limits: &Limits,
) -> Result<Vec<KeyChange>, String> {
    if physics(before) == physics(scene) {
        return Ok(Vec::new());
    }
    let parse =
        |text: &str| -> Result<Table, String> { text.parse::<Table>().map_err(|e| e.to_string()) };
    let (old, new) = (parse(&before.text)?, parse(&scene.text)?);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    leaves("", &old, &mut a);
    leaves("", &new, &mut b);
    let mut keys: Vec<&String> = a.iter().chain(&b).map(|(k, _)| k).collect();
    keys.sort();
    keys.dedup();
    let find = |list: &[(String, Value)], k: &str| {
        list.iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
    };
    let mut changes = Vec::new();
    let reference = physics(before);
    for key in keys {
        if may_change(key) {
            continue;
        }
        let (x, y) = (find(&a, key), find(&b, key));
        if x == y {
            continue;
        }
        // Does this key alone change the validated scene?
        let alone = with_value(&old, key, y.as_ref())
            .and_then(|t| toml::to_string(&t).ok())
            .and_then(|text| Scene::from_toml(&text, "", limits).ok());
        if alone.is_some_and(|s| physics(&s) == reference) {
            continue;
        }
        changes.push(KeyChange {
            key: key.clone(),
            before: shown(x.as_ref()),
            after: shown(y.as_ref()),
        });
    }
    if changes.is_empty() {
        changes.push(KeyChange {
            key: String::new(),
            before: "one set of values".into(),
            after: "another, though no single key differs".into(),
        });
    }
    Ok(changes)
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
[domain]
width = 150.0
cells = [128, 128]

[[particles]]
shape = "circle"
radius = 9.0
center = [60.0, 60.0]
conductivity = 1e-5

[[particles]]
shape = "ellipse"
semi_axes = [9.0, 4.5]
center = [90.0, 90.0]
conductivity = 1e-5

[time]
end = 1.0
max_step = 0.05

[output]
directory = "out"
every = 0.1
"#;

    fn scene(text: &str) -> Scene {
        Scene::from_toml(text, "test", &Limits::serial()).unwrap()
    }

    fn changes(text: &str) -> Vec<String> {
        restart_changes(&scene(BASE), &scene(text), &Limits::serial())
            .unwrap()
            .into_iter()
            .map(|c| c.key)
            .collect()
    }

    #[test]
    fn end_time_and_output_may_change() {
        let t = BASE
            .replace("end = 1.0", "end = 3.0")
            .replace(
                "every = 0.1",
                "every = 0.25\ncheckpoint_every = 0.5\npng = false",
            )
            .replace("directory = \"out\"", "directory = \"elsewhere\"");
        assert!(changes(&t).is_empty());
    }

    #[test]
    fn the_same_values_written_otherwise_are_the_same_scene() {
        // 150 for 150.0, a default written out, comments, another order of the sections.
        let t = BASE
            .replace("width = 150.0", "width = 150 # µm")
            .replace("max_step = 0.05", "max_step = 5e-2\ncfl = 0.5");
        let moved = format!("{}\n[electric]\nleft_potential = -0.5\n", t);
        assert!(changes(&moved).is_empty(), "{:?}", changes(&moved));
    }

    #[test]
    fn permittivities_matter_in_ac_only() {
        let eps = BASE.replacen(
            "conductivity = 1e-5",
            "conductivity = 1e-5\nrelative_permittivity = 2.5",
            1,
        );
        assert!(changes(&eps).is_empty(), "{:?}", changes(&eps));
        let ac = |e: &str| {
            format!(
                "[electric]\nfrequency = 1e5\n{}",
                BASE.replace(
                    "conductivity = 1e-5",
                    &format!("conductivity = 1e-5\nrelative_permittivity = {e}"),
                )
            )
        };
        let c = restart_changes(&scene(&ac("2.5")), &scene(&ac("3.0")), &Limits::serial()).unwrap();
        let keys: Vec<&str> = c.iter().map(|c| c.key.as_str()).collect();
        assert_eq!(
            keys,
            [
                "particles[0].relative_permittivity",
                "particles[1].relative_permittivity"
            ]
        );
    }

    #[test]
    fn every_other_key_is_named() {
        for (from, to, key) in [
            ("cells = [128, 128]", "cells = [160, 160]", "domain.cells"),
            (
                "[time]",
                "[electric]\nright_potential = 1.0\n\n[time]",
                "electric.right_potential",
            ),
            ("max_step = 0.05", "max_step = 0.025", "time.max_step"),
            ("max_step = 0.05", "max_step = 0.05\ncfl = 0.4", "time.cfl"),
            ("radius = 9.0", "radius = 8.0", "particles[0].radius"),
            (
                "center = [90.0, 90.0]",
                "center = [90.0, 91.0]",
                "particles[1].center",
            ),
            (
                "semi_axes = [9.0, 4.5]",
                "semi_axes = [9.0, 4.5]\nangle = 10.0",
                "particles[1].angle",
            ),
            (
                "[time]",
                "[solver]\nelectric_tolerance = 1e-6\n\n[time]",
                "solver.electric_tolerance",
            ),
            (
                "[time]",
                "[repulsion]\nstrength = 2e-5\n\n[time]",
                "repulsion.strength",
            ),
            (
                "[time]",
                "[fluid]\nmodel = \"navier-stokes\"\n\n[time]",
                "fluid.model",
            ),
        ] {
            let t = BASE.replacen(from, to, 1);
            assert_eq!(changes(&t), vec![key.to_string()], "{from} → {to}");
        }
        // A particle more: the count, and each of its keys.
        let three = format!(
            "{BASE}\n[[particles]]\nshape = \"circle\"\nradius = 5.0\ncenter = [30.0, 120.0]\nconductivity = 1e-3\n"
        );
        let c = changes(&three);
        assert!(
            c.contains(&"particles".to_string()) && c.contains(&"particles[2].radius".to_string()),
            "{c:?}"
        );
        // The first change's message, for `from` replaced by `to`.
        let message = |from: &str, to: &str| {
            let changed = scene(&BASE.replace(from, to));
            restart_changes(&scene(BASE), &changed, &Limits::serial()).unwrap()[0].to_string()
        };
        let m = message("max_step = 0.05", "max_step = 0.025");
        assert!(
            m.contains("0.05 in the checkpoint's scene, 0.025 in this one"),
            "{m}"
        );
        let m = message("[time]", "[solver]\nelectric_tolerance = 3e-8\n\n[time]");
        assert!(
            m.starts_with("absent (the default) in the checkpoint's scene, 3e-8 in"),
            "{m}"
        );
    }
}
