//! The checks every scene key goes through: each problem is recorded with its key path and
//! the line of the key (or of its table when the key is missing), and checking goes on.

use super::error::SceneError;
use super::read::Lines;

/// µm → m.
pub(super) const UM: f64 = 1e-6;

/// Collects the problems of one scene.
pub(super) struct Checker<'a> {
    lines: &'a Lines,
    errors: &'a mut Vec<SceneError>,
}

impl<'a> Checker<'a> {
    pub(super) fn new(lines: &'a Lines, errors: &'a mut Vec<SceneError>) -> Self {
        Self { lines, errors }
    }

    pub(super) fn err(&mut self, path: &str, msg: impl Into<String>) {
        // A key without a line of its own (missing) points at its table.
        let line = self.lines.get(path).or_else(|| {
            let parent = path.rsplit_once('.').map_or("", |(p, _)| p);
            self.lines.get(parent)
        });
        self.errors.push(SceneError::new(path, line, msg));
    }

    pub(super) fn required<T>(&mut self, path: &str, v: Option<T>, what: &str) -> Option<T> {
        // A key the reader dropped for its type is not also missing.
        if v.is_none() && !self.errors.iter().any(|e| e.path == path) {
            self.err(path, format!("missing required key ({what})"));
        }
        v
    }

    pub(super) fn finite(&mut self, path: &str, v: f64) -> Option<f64> {
        if v.is_finite() {
            Some(v)
        } else {
            self.err(path, format!("must be a finite number, got {v}"));
            None
        }
    }

    /// `v > 0` and finite.
    pub(super) fn positive(&mut self, path: &str, v: f64, unit: &str) -> Option<f64> {
        let v = self.finite(path, v)?;
        if v > 0.0 {
            Some(v)
        } else {
            self.err(path, format!("must be positive, got {v}{unit}"));
            None
        }
    }

    /// `v` (finite, already checked against its lower bound) at most `max`; `why` says
    /// what the bound is.
    pub(super) fn at_most(
        &mut self,
        path: &str,
        v: f64,
        max: f64,
        unit: &str,
        why: &str,
    ) -> Option<f64> {
        if v <= max {
            Some(v)
        } else {
            self.err(
                path,
                format!("must be at most {max}{unit} ({why}), got {v}{unit}"),
            );
            None
        }
    }

    /// An integer in `lo..=hi`; `why` says what the upper bound is.
    pub(super) fn count(
        &mut self,
        path: &str,
        v: i64,
        (lo, hi): (i64, i64),
        why: &str,
    ) -> Option<usize> {
        if (lo..=hi).contains(&v) {
            Some(v as usize)
        } else if v < lo {
            self.err(path, format!("must be at least {lo}, got {v}"));
            None
        } else {
            self.err(path, format!("must be at most {hi} ({why}), got {v}"));
            None
        }
    }

    pub(super) fn positive_or(
        &mut self,
        path: &str,
        v: Option<f64>,
        default: f64,
        unit: &str,
    ) -> Option<f64> {
        self.positive(path, v.unwrap_or(default), unit)
    }

    /// `v` (or `default`) passed through a physics rule; its error is reported at `path`.
    pub(super) fn rule<E: std::fmt::Display>(
        &mut self,
        path: &str,
        v: f64,
        rule: impl FnOnce(f64) -> Result<f64, E>,
    ) -> Option<f64> {
        match rule(v) {
            Ok(v) => Some(v),
            Err(e) => {
                self.err(path, e.to_string());
                None
            }
        }
    }

    /// Exactly two entries.
    pub(super) fn two<T: Copy + std::fmt::Debug>(&mut self, path: &str, v: &[T]) -> Option<[T; 2]> {
        match v {
            [a, b] => Some([*a, *b]),
            _ => {
                self.err(
                    path,
                    format!("must have exactly 2 entries, got {}: {v:?}", v.len()),
                );
                None
            }
        }
    }

    /// Two finite numbers.
    pub(super) fn finite_pair(&mut self, path: &str, v: &[f64]) -> Option<[f64; 2]> {
        let v = self.two(path, v)?;
        if v.iter().all(|x| x.is_finite()) {
            Some(v)
        } else {
            self.err(path, format!("must be finite numbers, got {v:?}"));
            None
        }
    }
}
