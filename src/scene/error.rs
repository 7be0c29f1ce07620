//! Scene problems: each names the key path (`particles[1].radius`) and what is wrong with it.

use std::fmt;

/// One problem in a scene file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneError {
    /// Key path, e.g. `domain.cells` or `particles[1].radius`; empty for a syntax error.
    pub path: String,
    /// 1-based line in the scene text, when the problem has a place there.
    pub line: Option<usize>,
    pub message: String,
}

impl SceneError {
    pub fn new(path: impl Into<String>, line: Option<usize>, message: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            line,
            message: message.into(),
        }
    }
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.path.is_empty(), self.line) {
            (true, Some(l)) => write!(f, "line {l}: {}", self.message),
            (true, None) => write!(f, "{}", self.message),
            (false, Some(l)) => write!(f, "{}: {} (line {l})", self.path, self.message),
            (false, None) => write!(f, "{}: {}", self.path, self.message),
        }
    }
}

/// All problems found in a scene, in the order of the file; never empty.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SceneErrors {
    /// Where the scene came from (a path, or `<default scene>`).
    pub source: String,
    pub errors: Vec<SceneError>,
}

impl SceneErrors {
    pub fn len(&self) -> usize {
        self.errors.len()
    }

    pub fn is_empty(&self) -> bool {
        self.errors.is_empty()
    }

    /// Whether some problem sits at `path` and its message contains `needle`.
    pub fn has(&self, path: &str, needle: &str) -> bool {
        self.errors
            .iter()
            .any(|e| e.path == path && e.message.contains(needle))
    }
}

impl fmt::Display for SceneErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.errors.len();
        write!(
            f,
            "{}: {n} problem{}",
            self.source,
            if n == 1 { "" } else { "s" }
        )?;
        for e in &self.errors {
            write!(f, "\n  {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for SceneErrors {}
