//! TOML text → [`RawScene`], collecting every syntax, unknown-key and type problem.
//!
//! serde stops at the first error, so the document is not deserialized in one go. It is
//! parsed into toml's spanned tree first (all syntax errors, with lines), then each section is
//! read key by key: a key that is not a field of the section's serde struct is unknown; a
//! known key is deserialized alone (every field is optional) and a failure is that key's type
//! error; the keys that passed are then deserialized together. The serde structs stay the
//! only statement of the schema: field names are read from them by [`field_names`].

use super::error::SceneError;
use super::raw::RawScene;
use serde::de::{self, Deserialize, Deserializer, Visitor};
use std::collections::HashMap;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

/// Line numbers (1-based) of every key and table in the file, by key path.
#[derive(Debug, Default, Clone)]
pub struct Lines {
    by_path: HashMap<String, usize>,
}

impl Lines {
    pub fn get(&self, path: &str) -> Option<usize> {
        self.by_path.get(path).copied()
    }
}

/// Byte offset → line, by binary search over line starts.
struct LineIndex(Vec<usize>);

impl LineIndex {
    fn new(text: &str) -> Self {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Self(starts)
    }
    fn line(&self, offset: usize) -> usize {
        self.0.partition_point(|&s| s <= offset).max(1)
    }
    fn column(&self, text: &str, offset: usize) -> usize {
        let start = self.0[self.line(offset) - 1];
        text.get(start..offset.min(text.len()))
            .map_or(1, |s| s.chars().count() + 1)
    }
}

struct Reader<'t> {
    index: LineIndex,
    text: &'t str,
    lines: Lines,
    errors: Vec<SceneError>,
}

/// Reads `text` into a [`RawScene`]. Returns `None` only for syntax errors (then nothing of
/// the document is trusted); other problems are pushed to `errors` and their keys dropped.
pub fn read(text: &str, errors: &mut Vec<SceneError>) -> Option<(RawScene, Lines)> {
    let index = LineIndex::new(text);
    let (doc, syntax) = DeTable::parse_recoverable(text);
    if !syntax.is_empty() {
        for e in syntax {
            let (line, msg) = match e.span() {
                Some(s) => (
                    Some(index.line(s.start)),
                    format!(
                        "TOML syntax error at column {}: {}",
                        index.column(text, s.start),
                        e.message()
                    ),
                ),
                None => (None, format!("TOML syntax error: {}", e.message())),
            };
            errors.push(SceneError::new("", line, msg));
        }
        return None;
    }
    let mut r = Reader {
        index,
        text,
        lines: Lines::default(),
        errors: Vec::new(),
    };
    let raw = r.read_scene(doc.get_ref());
    errors.append(&mut r.errors);
    Some((raw, r.lines))
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

impl Reader<'_> {
    fn line(&self, span: std::ops::Range<usize>) -> usize {
        self.index.line(span.start.min(self.text.len()))
    }

    fn err(&mut self, path: &str, line: usize, msg: impl Into<String>) {
        self.errors.push(SceneError::new(path, Some(line), msg));
    }

    fn read_scene(&mut self, doc: &DeTable<'_>) -> RawScene {
        let known = field_names::<RawScene>();
        let mut raw = RawScene::default();
        for (k, v) in doc.iter() {
            let key: &str = k.get_ref();
            let line = self.line(k.span());
            self.lines.by_path.insert(key.to_string(), line);
            match key {
                "domain" => raw.domain = Some(self.read_struct(v, key)),
                "electric" => raw.electric = Some(self.read_struct(v, key)),
                "fluid" => raw.fluid = Some(self.read_struct(v, key)),
                "time" => raw.time = Some(self.read_struct(v, key)),
                "output" => raw.output = Some(self.read_struct(v, key)),
                "repulsion" => raw.repulsion = Some(self.read_struct(v, key)),
                "solver" => raw.solver = Some(self.read_struct(v, key)),
                "particles" => raw.particles = Some(self.read_particles(v)),
                _ => self.err(key, line, unknown(known)),
            }
        }
        raw
    }

    fn read_particles(&mut self, v: &Spanned<DeValue<'_>>) -> Vec<super::raw::RawParticle> {
        let line = self.line(v.span());
        let DeValue::Array(items) = v.get_ref() else {
            let found = v.get_ref().type_str();
            self.err(
                "particles",
                line,
                format!("expected an array of tables ([[particles]]), found {found}"),
            );
            return Vec::new();
        };
        items
            .iter()
            .enumerate()
            .map(|(i, item)| {
                let path = format!("particles[{i}]");
                let l = self.line(item.span());
                self.lines.by_path.insert(path.clone(), l);
                self.read_struct(item, &path)
            })
            .collect()
    }

    /// Reads one table into `T`, reporting each unknown or ill-typed key on its own.
    fn read_struct<T>(&mut self, v: &Spanned<DeValue<'_>>, path: &str) -> T
    where
        T: for<'de> Deserialize<'de> + Default,
    {
        let line = self.line(v.span());
        let DeValue::Table(table) = v.get_ref() else {
            let found = v.get_ref().type_str();
            self.err(path, line, format!("expected a table, found {found}"));
            return T::default();
        };
        let known = field_names::<T>();
        let mut good = DeTable::new();
        for (k, val) in table.iter() {
            let key: &str = k.get_ref();
            let kpath = join(path, key);
            let kline = self.line(k.span());
            self.lines.by_path.insert(kpath.clone(), kline);
            if !known.contains(&key) {
                self.err(&kpath, kline, unknown(known));
                continue;
            }
            let mut one = DeTable::new();
            one.insert(k.clone(), val.clone());
            match deserialize::<T>(one, v.span()) {
                Ok(_) => {
                    good.insert(k.clone(), val.clone());
                }
                Err(e) => {
                    let msg = match e.message() {
                        // toml's wording for a non-string where an enum (a keyword) goes.
                        "wanted string or table" => format!(
                            "invalid type: {}, expected a string (one of the keywords)",
                            val.get_ref().type_str()
                        ),
                        m => m.to_string(),
                    };
                    self.err(&kpath, kline, msg)
                }
            }
        }
        deserialize::<T>(good, v.span()).unwrap_or_else(|e| {
            // Keys that pass alone pass together; kept as a report, not a panic.
            self.err(path, line, e.message().to_string());
            T::default()
        })
    }
}

fn deserialize<T: for<'de> Deserialize<'de>>(
    table: DeTable<'_>,
    span: std::ops::Range<usize>,
) -> Result<T, toml::de::Error> {
    T::deserialize(toml::de::Deserializer::from(Spanned::new(span, table)))
}

fn unknown(known: &[&str]) -> String {
    let list: Vec<String> = known.iter().map(|k| format!("`{k}`")).collect();
    format!("unknown key (expected one of {})", list.join(", "))
}

/// The field names of a serde struct, as its derived `Deserialize` announces them.
pub fn field_names<T: for<'de> Deserialize<'de>>() -> &'static [&'static str] {
    struct Probe<'a>(&'a mut &'static [&'static str]);

    impl<'de> Deserializer<'de> for Probe<'_> {
        type Error = de::value::Error;

        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
            Err(de::Error::custom("not a struct"))
        }

        fn deserialize_struct<V: Visitor<'de>>(
            self,
            _name: &'static str,
            fields: &'static [&'static str],
            _visitor: V,
        ) -> Result<V::Value, Self::Error> {
            *self.0 = fields;
            Err(de::Error::custom("probe"))
        }

        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes
            byte_buf option unit unit_struct newtype_struct seq tuple tuple_struct map enum
            identifier ignored_any
        }
    }

    let mut fields: &'static [&'static str] = &[];
    let _ = T::deserialize(Probe(&mut fields));
    fields
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_section_of_the_schema_is_read() {
        // A section added to `RawScene` without a reader arm would be called unknown.
        for name in field_names::<RawScene>() {
            let text = if *name == "particles" {
                "[[particles]]\n".to_string()
            } else {
                format!("[{name}]\n")
            };
            let mut errors = Vec::new();
            read(&text, &mut errors).unwrap();
            assert!(errors.is_empty(), "{name}: {errors:?}");
        }
        assert_eq!(field_names::<RawScene>().len(), 8);
    }
}
