//! Scene text for tests: the test suite's scene (`tests/inputs/two_circles.toml`), keys set in
//! scene text, and scratch directories holding a scene.

use std::path::PathBuf;

/// Two similar circles at 45° on 96² cells to t = 0.1 s (`tests/inputs/two_circles.toml`).
pub const TWO_CIRCLES: &str = include_str!("../../tests/inputs/two_circles.toml");

/// [`TWO_CIRCLES`] with `keys` set (see [`with_keys`]).
pub fn two_circles(keys: &[(&str, &str)]) -> String {
    with_keys(TWO_CIRCLES, keys)
}

/// `text` with each `("table.key", "value")` set: the line `key = …` of `[table]` replaced,
/// or added at the end of the table, or the table appended when the text has none. `value` is
/// TOML as written (`"1.0"`, `"false"`, `"\"out\""`). Only single tables (`[time]`), not
/// arrays of tables (`[[particles]]`).
pub fn with_keys(text: &str, keys: &[(&str, &str)]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for (path, value) in keys {
        let (table, key) = path
            .split_once('.')
            .unwrap_or_else(|| panic!("{path}: give keys as `table.key`"));
        let header = format!("[{table}]");
        let line = format!("{key} = {value}");
        let Some(start) = lines.iter().position(|l| l.trim() == header) else {
            lines.push(String::new());
            lines.push(header);
            lines.push(line);
            continue;
        };
        let end = lines[start + 1..]
            .iter()
            .position(|l| l.trim_start().starts_with('['))
            .map_or(lines.len(), |k| start + 1 + k);
        let is_key = |l: &String| {
            l.split_once('=')
                .is_some_and(|(k, _)| k.trim() == key && !l.trim_start().starts_with('#'))
        };
        match (start + 1..end).find(|&k| is_key(&lines[k])) {
            Some(k) => lines[k] = line,
            None => {
                // After the table's last key line, before the blank lines that end it.
                let last = (start..end)
                    .rev()
                    .find(|&k| !lines[k].trim().is_empty())
                    .unwrap_or(start);
                lines.insert(last + 1, line);
            }
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// A fresh directory `depsim-{name}-{pid}` in the temp dir holding `scene.toml` = `scene`.
pub fn scratch(name: &str, scene: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("depsim-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("scene.toml"), scene).unwrap();
    dir
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_replaced_added_and_their_tables_created() {
        let s = two_circles(&[
            ("time.end", "1.0"),
            ("output.png", "false"),
            ("fluid.model", "\"navier-stokes\""),
        ]);
        assert!(s.contains("[time]\nend = 1.0\nmax_step = 0.05\n"), "{s}");
        assert!(s.contains("checkpoint_every = 0.05\npng = false\n"), "{s}");
        assert!(s.ends_with("[fluid]\nmodel = \"navier-stokes\"\n"), "{s}");
        // Both particles untouched, and the result is TOML with each key once.
        let back: toml::Table = s.parse().expect("valid TOML");
        assert_eq!(back["time"]["end"].as_float(), Some(1.0));
        assert_eq!(back["output"]["every"].as_float(), Some(0.05));
        assert_eq!(back["output"]["png"].as_bool(), Some(false));
        assert_eq!(back["particles"].as_array().map(Vec::len), Some(2));
        assert_eq!(back["particles"][1]["radius"].as_float(), Some(7.0));
    }
}
