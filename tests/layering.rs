//! The layering of docs/architecture.md, checked on the source text:
//!
//! ```text
//!   geometry → grid → operators → solvers → physics → { scene, io } → dynamics → app
//! ```
//!
//! - a module of one layer imports (`crate::…` paths) only modules of layers before it; the
//!   two of one rank, scene and io, not each other;
//! - `app` uses what a solver module offers, not its internals: no path into a module below
//!   `solvers::<solver>` (such as `solvers::stokes::line_mg`);
//! - no two sibling modules import each other, directly or round a longer circle;
//! - depsim's own code (src/, tests/, examples/) names no `mpi` item: MPI lives in the
//!   `decomposition` crate, whose helpers it calls.
//!
//! Comments and string literals are ignored. The checks run on a copy of the text given to
//! them, so the test also shows each check failing on an upward import it is handed.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers in order; equal numbers are one rank (neither may import the other).
const LAYERS: [(&str, usize); 9] = [
    ("geometry", 0),
    ("grid", 1),
    ("operators", 2),
    ("solvers", 3),
    ("physics", 4),
    ("scene", 5),
    ("io", 5),
    ("dynamics", 6),
    ("app", 7),
];

fn rank(layer: &str) -> Option<usize> {
    LAYERS.iter().find(|(n, _)| *n == layer).map(|(_, r)| *r)
}

/// Every `.rs` file below `dir`.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// The text with comments and string and char literals blanked out (code only).
fn code_of(text: &str) -> String {
    let b: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        let next = b.get(i + 1).copied();
        if c == '/' && next == Some('/') {
            while i < b.len() && b[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && next == Some('*') {
            let mut depth = 0;
            while i < b.len() {
                if b[i] == '/' && b.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if b[i] == '*' && b.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if c == 'r' && (next == Some('"') || next == Some('#')) && !ident_before(&b, i) {
            // Raw string r"…" or r#"…"#.
            let mut j = i + 1;
            let mut hashes = 0;
            while b.get(j) == Some(&'#') {
                hashes += 1;
                j += 1;
            }
            if b.get(j) != Some(&'"') {
                out.push(c);
                i += 1;
                continue;
            }
            j += 1;
            loop {
                if j >= b.len() {
                    break;
                }
                if b[j] == '"' && (0..hashes).all(|k| b.get(j + 1 + k) == Some(&'#')) {
                    j += 1 + hashes;
                    break;
                }
                j += 1;
            }
            out.push_str("\"\"");
            i = j;
        } else if c == '"' {
            i += 1;
            while i < b.len() && b[i] != '"' {
                if b[i] == '\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            out.push_str("\"\"");
        } else if c == '\'' && next.is_some() && b.get(i + 2) == Some(&'\'') {
            out.push_str("' '");
            i += 3;
        } else if c == '\'' && next == Some('\\') {
            while i + 1 < b.len() && b[i + 1] != '\'' {
                i += 1;
            }
            out.push_str("' '");
            i += 2;
        } else {
            out.push(c);
            i += 1;
        }
    }
    out
}

fn ident_before(b: &[char], i: usize) -> bool {
    i > 0 && (b[i - 1].is_alphanumeric() || b[i - 1] == '_')
}

/// The module path of a file below src/: `physics/electrostatics/mst.rs` →
/// `[physics, electrostatics, mst]`, `io/mod.rs` → `[io]`.
fn module_of(rel: &Path) -> Vec<String> {
    let mut parts: Vec<String> = rel
        .iter()
        .map(|c| c.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    if parts.last().is_some_and(|l| l == "mod" || l == "lib") {
        parts.pop();
    }
    parts
}

/// Every path a file's code names from the crate root, `crate::a::b` (also in `use
/// crate::{a, b::c}` groups) and `super::…` resolved against the file's module; each as its
/// segments.
fn crate_paths(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let chars: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < chars.len() {
        let at_word = i == 0 || !(chars[i - 1].is_alphanumeric() || chars[i - 1] == '_');
        let rest: String = chars[i..chars.len().min(i + 8)].iter().collect();
        let (base, skip) = if at_word && rest.starts_with("crate::") {
            (Vec::new(), 7)
        } else if at_word && rest.starts_with("super::") {
            // The parent module (of `a/b.rs`, module a::b: a; of `a/mod.rs`, module a: the
            // crate), once per `super::`.
            let mut base = module.to_vec();
            base.pop();
            let mut j = i + 7;
            while chars[j..].iter().take(7).collect::<String>() == "super::" {
                base.pop();
                j += 7;
            }
            (base, j - i)
        } else {
            i += 1;
            continue;
        };
        let j = i + skip;
        for tail in path_tails(&chars, j) {
            let mut p = base.clone();
            p.extend(tail);
            out.push(p);
        }
        i = j;
    }
    out
}

/// The paths after `crate::` at `j`: one path `a::b::c`, or each of a `{…}` group.
fn path_tails(chars: &[char], j: usize) -> Vec<Vec<String>> {
    let mut segs = Vec::new();
    let mut k = j;
    if chars.get(k) == Some(&'{') {
        return group_tails(chars, k, &segs);
    }
    loop {
        let start = k;
        while k < chars.len() && (chars[k].is_alphanumeric() || chars[k] == '_') {
            k += 1;
        }
        if k > start {
            segs.push(chars[start..k].iter().collect::<String>());
        }
        if chars[k..].iter().take(2).collect::<String>() == "::" {
            k += 2;
            if chars.get(k) == Some(&'{') {
                return group_tails(chars, k, &segs);
            }
            continue;
        }
        break;
    }
    vec![segs]
}

/// The paths of the `{…}` group at `k`, each after `segs`.
fn group_tails(chars: &[char], k: usize, segs: &[String]) -> Vec<Vec<String>> {
    // Split the group's top level at commas.
    let mut depth = 0;
    let mut e = k;
    while e < chars.len() {
        match chars[e] {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    break;
                }
            }
            _ => {}
        }
        e += 1;
    }
    let inner: String = chars[k + 1..e.min(chars.len())].iter().collect();
    let mut parts = Vec::new();
    let (mut d, mut cur) = (0, String::new());
    for c in inner.chars() {
        match c {
            '{' => d += 1,
            '}' => d -= 1,
            _ => {}
        }
        if c == ',' && d == 0 {
            parts.push(std::mem::take(&mut cur));
        } else {
            cur.push(c);
        }
    }
    parts.push(cur);
    let mut out = Vec::new();
    for part in parts {
        let pc: Vec<char> = part.trim().chars().collect();
        if pc.is_empty() {
            continue;
        }
        for t in path_tails(&pc, 0) {
            let mut p = segs.to_vec();
            p.extend(t);
            out.push(p);
        }
    }
    out
}

/// The longest prefix of `path` that is a module of the crate (`modules`).
fn resolve(path: &[String], modules: &BTreeSet<Vec<String>>) -> Option<Vec<String>> {
    (1..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|p| modules.contains(p))
}

/// The source files: (module path, code).
type Sources = Vec<(Vec<String>, String)>;

fn sources(src: &Path) -> Sources {
    rust_files(src)
        .into_iter()
        .filter(|p| p.file_name().is_some_and(|n| n != "main.rs"))
        .map(|p| {
            let rel = p.strip_prefix(src).unwrap();
            let text = std::fs::read_to_string(&p).unwrap();
            (module_of(rel), code_of(&text))
        })
        .collect()
}

/// Every (importing module, imported module) pair of the crate.
fn imports(files: &Sources) -> BTreeSet<(Vec<String>, Vec<String>)> {
    let modules: BTreeSet<Vec<String>> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut out = BTreeSet::new();
    for (module, code) in files {
        for p in crate_paths(code, module) {
            if let Some(target) = resolve(&p, &modules) {
                out.insert((module.clone(), target));
            }
        }
    }
    out
}

/// Imports against the layers, and `app` importing solvers.
fn layer_violations(imports: &BTreeSet<(Vec<String>, Vec<String>)>) -> Vec<String> {
    let mut bad = Vec::new();
    for (from, to) in imports {
        let (Some(a), Some(b)) = (from.first(), to.first()) else {
            continue;
        };
        if a == b {
            continue;
        }
        match (rank(a), rank(b)) {
            (Some(ra), Some(rb)) if rb >= ra => bad.push(format!(
                "{} imports {} ({a} may import only layers before it)",
                from.join("::"),
                to.join("::")
            )),
            (None, _) | (_, None) => bad.push(format!(
                "{} imports {}: a top-level module not in the layer list",
                from.join("::"),
                to.join("::")
            )),
            _ => {}
        }
        if a == "app" && b == "solvers" && to.len() > 2 {
            bad.push(format!(
                "{} imports {} (a solver's internals: app uses what solvers::<solver> offers)",
                from.join("::"),
                to.join("::")
            ));
        }
    }
    bad
}

/// Circles among sibling modules: for each parent, the import graph of its children
/// (a child stands for everything below it); every strongly connected set of two or more.
fn sibling_cycles(imports: &BTreeSet<(Vec<String>, Vec<String>)>) -> Vec<String> {
    let mut graph: BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for (from, to) in imports {
        // The deepest common parent, and the two children of it on each side.
        let common = from.iter().zip(to).take_while(|(a, b)| a == b).count();
        if common >= from.len() || common >= to.len() {
            continue; // one is inside the other: parent and child
        }
        let parent = from[..common].to_vec();
        graph
            .entry(parent)
            .or_default()
            .entry(from[common].clone())
            .or_default()
            .insert(to[common].clone());
    }
    let mut out = Vec::new();
    for (parent, edges) in &graph {
        // Reachability by repeated expansion (the graphs are small).
        let nodes: BTreeSet<&String> = edges.keys().chain(edges.values().flatten()).collect();
        let reach = |start: &String| {
            let mut seen = BTreeSet::new();
            let mut stack = vec![start.clone()];
            while let Some(n) = stack.pop() {
                for m in edges.get(&n).into_iter().flatten() {
                    if seen.insert(m.clone()) {
                        stack.push(m.clone());
                    }
                }
            }
            seen
        };
        let mut done = BTreeSet::new();
        for n in &nodes {
            if done.contains(*n) {
                continue;
            }
            let from_n = reach(n);
            if !from_n.contains(*n) {
                continue;
            }
            let circle: BTreeSet<String> = from_n
                .iter()
                .filter(|m| reach(m).contains(*n))
                .cloned()
                .collect();
            done.extend(circle.iter().cloned());
            let where_ = if parent.is_empty() {
                "crate".to_string()
            } else {
                parent.join("::")
            };
            out.push(format!(
                "{where_}: {} import each other",
                circle.into_iter().collect::<Vec<_>>().join(", ")
            ));
        }
    }
    out
}

/// Files of depsim's own code that name an `mpi` item.
fn mpi_mentions(files: &[(PathBuf, String)]) -> Vec<String> {
    let mut out = Vec::new();
    for (path, code) in files {
        let chars: Vec<char> = code.chars().collect();
        for (i, _) in code.match_indices("mpi::") {
            let ci = code[..i].chars().count();
            if ci == 0 || !(chars[ci - 1].is_alphanumeric() || chars[ci - 1] == '_') {
                out.push(format!("{} names mpi::", path.display()));
                break;
            }
        }
        if code.contains("use mpi") || code.contains("extern crate mpi") {
            out.push(format!("{} uses the mpi crate", path.display()));
        }
    }
    out
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn layers_are_only_imported_downwards() {
    let files = sources(&root().join("src"));
    let bad = layer_violations(&imports(&files));
    assert!(bad.is_empty(), "upward imports:\n{}", bad.join("\n"));
    // Every top-level module is in the layer list (or the check above would not see it).
    for (m, _) in &files {
        if let Some(top) = m.first() {
            assert!(rank(top).is_some(), "{top} is not in the layer list");
        }
    }
}

#[test]
fn sibling_modules_do_not_import_each_other() {
    let files = sources(&root().join("src"));
    let bad = sibling_cycles(&imports(&files));
    assert!(bad.is_empty(), "circles:\n{}", bad.join("\n"));
}

#[test]
fn depsim_names_no_mpi_item() {
    let mut files = Vec::new();
    for dir in ["src", "tests", "examples"] {
        for p in rust_files(&root().join(dir)) {
            if p.file_name().is_some_and(|n| n == "layering.rs") {
                continue;
            }
            let code = code_of(&std::fs::read_to_string(&p).unwrap());
            files.push((p, code));
        }
    }
    let bad = mpi_mentions(&files);
    assert!(bad.is_empty(), "{}", bad.join("\n"));
    let manifest = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let deps = manifest
        .split("[dependencies]")
        .nth(1)
        .and_then(|s| s.split("\n[").next())
        .unwrap();
    assert!(
        !deps.lines().any(|l| l.trim_start().starts_with("mpi ")),
        "depsim depends on mpi directly; go through decomposition"
    );
}

/// The checks on sources they are handed: an upward import, a circle, an `mpi` path and
/// the other cases each fail, and comments or strings that mention them do not.
#[test]
fn the_checks_catch_what_they_are_for() {
    let file = |m: &str, code: &str| {
        let module: Vec<String> = m.split("::").map(str::to_string).collect();
        (module, code_of(code))
    };
    // The crate as it is, plus one upward import in geometry.
    let mut files = sources(&root().join("src"));
    files.push(file(
        "geometry::upward",
        "use crate::physics::Particle;\nfn f() {}",
    ));
    let bad = layer_violations(&imports(&files));
    assert_eq!(bad.len(), 1, "{bad:?}");
    assert!(
        bad[0].contains("geometry::upward imports physics"),
        "{bad:?}"
    );
    // Grouped, and in a `super::` path: scene importing io, app importing a solver.
    let files = vec![
        file("scene", ""),
        file("io", ""),
        file("app", ""),
        file("solvers", ""),
        file("solvers::krylov", ""),
        file(
            "scene::validate",
            "use crate::{grid::Grid, io::{write_snapshot}};",
        ),
        file("solvers::stokes", ""),
        file("solvers::stokes::line_mg", ""),
        file(
            "app::bench",
            "fn f() { crate::solvers::stokes::line_mg::LineMultigrid::new(); }",
        ),
        file("app::ok", "fn f() { crate::solvers::krylov::fgmres(); }"),
    ];
    let bad = layer_violations(&imports(&files));
    assert!(
        bad.iter().any(|b| b.contains("scene::validate imports io")),
        "{bad:?}"
    );
    assert!(
        bad.iter()
            .any(|b| b.contains("app::bench imports solvers::stokes::line_mg")),
        "{bad:?}"
    );
    assert_eq!(bad.len(), 2, "{bad:?}");
    // Mentions in comments, doc comments and strings are not imports.
    let files = vec![
        file("geometry", ""),
        file("physics", ""),
        file(
            "geometry::quiet",
            "//! [`crate::physics`]\n// crate::physics\nconst S: &str = \"crate::physics\";\n/* crate::physics */",
        ),
    ];
    assert!(layer_violations(&imports(&files)).is_empty());
    // A circle of three siblings through `super::`, and a pair.
    let files = vec![
        file("io", ""),
        file("io::a", "use super::b::X;"),
        file("io::b", "use super::c::Y;"),
        file("io::c", "use crate::io::a::Z;"),
        file("io::d", "use super::a::X;"),
        file("scene", ""),
        file("scene::p", "use super::q::X;"),
        file("scene::q", "fn f() { super::p::g(); }"),
    ];
    let cycles = sibling_cycles(&imports(&files));
    assert_eq!(cycles.len(), 2, "{cycles:?}");
    assert!(
        cycles.contains(&"io: a, b, c import each other".to_string()),
        "{cycles:?}"
    );
    assert!(
        cycles.contains(&"scene: p, q import each other".to_string()),
        "{cycles:?}"
    );
    // mpi: a path and a use fail; a comment, a string and `decomposition::` do not.
    let named = |code: &str| mpi_mentions(&[(PathBuf::from("x.rs"), code_of(code))]);
    assert!(!named("fn f() { let c = mpi::topology::SimpleCommunicator::world(); }").is_empty());
    assert!(!named("use mpi::traits::*;").is_empty());
    assert!(named(
        "// mpi::x\nconst S: &str = \"mpi::x\"; use decomposition::Comm; fn ompi::x() {}"
    )
    .is_empty());
}
