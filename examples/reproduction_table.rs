//! Writes `docs/reproduction.md` from the runs of `scripts/reproduce.sh`.
//!
//! `reproduction_table RUNS DOC PICTURES [COMMAND]`: for every paper case (`inputs/paper/*.toml`)
//! it reads `RUNS/CASE/scene.toml` and `RUNS/CASE/trajectories.csv` and reports
//!
//! - the orientation measure: for two particles the line of centres from particle 0 to 1
//!   (`summary::pair_series`); for more, the nematic director of the nearest-neighbour bonds
//!   (`summary::chain_director`: ψ = ½ arg Σ exp(2iφ_b), with its order S = |mean exp(2iφ_b)|),
//!   both unwrapped in time;
//! - its start and end angle and the end angle from the field (x), folded to 0…90°;
//! - the rotation sense (end − start: negative is clockwise);
//! - the expectation from the conductivities (all particles on the same side of the fluid's:
//!   similar, a chain along the field; otherwise dissimilar, across it) and the first output
//!   time from which the measure stays within 5° of that orientation to the end of the run;
//! - pictures: the last snapshot and the pair-angle plot (particles 0 and 1), copied to
//!   `PICTURES`.
//!
//! Runs made at another grid or end time than the case's own scene are marked as such.

use depsim::app::summary::{chain_angles, chain_director, from_field, pair_series, time_within};
use depsim::io::trajectory::{self, Output};
use depsim::scene::{Limits, Scene};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Tolerance of "within" the expected orientation, degrees (the criterion).
const WITHIN: f64 = 5.0;

struct Row {
    case: String,
    /// Markdown cells after the case name, or a reason it was not run.
    cells: Result<Vec<String>, String>,
    pictures: Vec<(String, String)>,
}

fn load(path: &Path) -> Result<Scene, String> {
    Scene::load(path, &Limits::serial()).map_err(|e| e.to_string())
}

/// First line of a log that says what went wrong.
fn reason(dir: &Path) -> String {
    for log in ["check.log", "run.log"] {
        if let Ok(text) = std::fs::read_to_string(dir.join(log)) {
            if let Some(l) = text.lines().find(|l| l.contains("error")) {
                return l.replace('|', "\\|");
            }
        }
    }
    format!("no run in {}", dir.display())
}

fn row(case: &str, own: &Scene, dir: &Path, pictures: &Path) -> Row {
    let mut r = Row {
        case: case.to_string(),
        cells: Err(String::new()),
        pictures: Vec::new(),
    };
    let traj = dir.join("trajectories.csv");
    if !traj.exists() {
        r.cells = Err(reason(dir));
        return r;
    }
    let (scene, history) = match (load(&dir.join("scene.toml")), trajectory::read(&traj)) {
        (Ok(s), Ok(h)) if h.len() >= 2 => (s, h),
        (Err(e), _) | (_, Err(e)) => {
            r.cells = Err(e);
            return r;
        }
        _ => {
            r.cells = Err(format!("fewer than two output times; {}", reason(dir)));
            return r;
        }
    };
    r.cells = Ok(measure(own, &scene, &history));
    r.pictures = copy_pictures(case, dir, pictures);
    r
}

fn measure(own: &Scene, scene: &Scene, history: &[Output]) -> Vec<String> {
    let n = history[0].1.len();
    let sf = scene.fluid.conductivity;
    let sides: Vec<bool> = scene
        .particles
        .iter()
        .map(|p| p.conductivity > sf)
        .collect();
    let similar = sides.iter().all(|&s| s == sides[0]);
    // Perpendicular is the outcome of a dissimilar pair; a dissimilar set of more than two
    // forms a block whose similar bonds are parallel, so its director need not turn
    // (docs/reproduction/longer/README.md, 9f).
    let (target, expect) = if similar {
        (0.0, "parallel")
    } else if n == 2 {
        (90.0, "perpendicular")
    } else {
        (
            90.0,
            "perpendicular (each dissimilar pair, not the set's director)",
        )
    };
    let series = if n == 2 {
        pair_series(history)
    } else {
        chain_angles(history)
    };
    let (a0, a1) = (series[0].1, series.last().unwrap().1);
    let t_end = history.last().unwrap().0;
    let sense = if (a1 - a0).abs() < 0.05 {
        "none".to_string()
    } else if a1 < a0 {
        "clockwise".to_string()
    } else {
        "counter-clockwise".to_string()
    };
    let within = match time_within(&series, target, WITHIN) {
        Some(t) => format!("{t:.2} s"),
        None => format!("not by {t_end} s"),
    };
    let measure = if n == 2 {
        "line of centres".to_string()
    } else {
        let (_, s) = chain_director(&history.last().unwrap().1).unwrap();
        format!("bond director, S = {s:.2} at the end")
    };
    let mut run = format!("{}², to {t_end} s", scene.grid.nx);
    if scene.grid.nx != own.grid.nx || t_end != own.time.end {
        run.push_str(&format!(" (scene: {}², {} s)", own.grid.nx, own.time.end));
    }
    vec![
        run,
        format!("{n}, {}", if similar { "similar" } else { "dissimilar" }),
        measure,
        format!("{a0:.1}° → {a1:.1}°"),
        format!("{:.1}°", from_field(a1)),
        sense,
        format!("{expect}: {within}"),
    ]
}

/// Copies the last snapshot and the pair-angle plot; (label, file name) of each.
fn copy_pictures(case: &str, dir: &Path, to: &Path) -> Vec<(String, String)> {
    let mut snaps: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.file_name()
                        .and_then(|n| n.to_str())
                        .is_some_and(|n| n.starts_with("snapshot_") && n.ends_with(".png"))
                })
                .collect()
        })
        .unwrap_or_default();
    snaps.sort();
    let mut chosen = Vec::new();
    // The start is the scene itself; the last snapshot and the angle plot tell the story.
    if let Some(l) = snaps.last() {
        chosen.push(("end", l.clone()));
    }
    let angle = dir.join("pair_angle.png");
    if angle.exists() {
        chosen.push(("pair 0-1 angle", angle));
    }
    let mut out = Vec::new();
    for (label, src) in chosen {
        let name = format!(
            "{case}_{}.png",
            label.split(' ').next_back().unwrap_or(label)
        );
        if std::fs::copy(&src, to.join(&name)).is_ok() {
            out.push((label.to_string(), name));
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: reproduction_table RUNS DOC PICTURES [COMMAND]");
        std::process::exit(2);
    }
    let (runs, doc, pictures) = (
        Path::new(&args[0]),
        Path::new(&args[1]),
        Path::new(&args[2]),
    );
    let command = args.get(3).cloned();
    let mut cases: Vec<PathBuf> = std::fs::read_dir("inputs/paper")
        .expect("run from the repository root: inputs/paper/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    cases.sort();
    // Only the pictures this writes are replaced: the directory also holds hand-run studies
    // in subdirectories (docs/reproduction/longer/), which a regeneration must keep.
    std::fs::create_dir_all(pictures).expect("pictures directory");
    for old in std::fs::read_dir(pictures)
        .expect("pictures directory")
        .flatten()
    {
        let path = old.path();
        if path.is_file() && path.extension().is_some_and(|x| x == "png") {
            let _ = std::fs::remove_file(path);
        }
    }
    let rows: Vec<Row> = cases
        .iter()
        .map(|p| {
            let case = p.file_stem().unwrap().to_string_lossy().to_string();
            let own = load(p).unwrap_or_else(|e| panic!("{e}"));
            row(&case, &own, &runs.join(&case), pictures)
        })
        .collect();
    let text = render(&rows, runs, pictures, command.as_deref(), doc);
    std::fs::write(doc, text).unwrap_or_else(|e| panic!("{}: {e}", doc.display()));
    let ran = rows.iter().filter(|r| r.cells.is_ok()).count();
    println!("{}: {ran} of {} cases", doc.display(), rows.len());
}

fn render(rows: &[Row], runs: &Path, pictures: &Path, command: Option<&str>, doc: &Path) -> String {
    let rel = relative(pictures, doc);
    let mut s = String::new();
    let _ = writeln!(s, "# Reproduction of the paper's cases\n");
    let _ = writeln!(
        s,
        "Generated by `examples/reproduction_table.rs` from the runs in `{}/`; regenerate with \
         `scripts/reproduce.sh` (every case at its scene's grid and end time; `-c CELLS`, `-e \
         END`, case names to restrict). Do not edit by hand.",
        runs.display()
    );
    if let Some(c) = command {
        let _ = writeln!(
            s,
            "\nTable last written by `{c}`; runs kept from earlier invocations are included, \
             each row's \"run\" column gives its grid and end time."
        );
    }
    let _ = writeln!(
        s,
        "\nAngles are degrees counter-clockwise from the field (+x). Two particles: the line of \
         centres from particle 0 to particle 1. More: the nematic director ψ = ½ arg Σ exp(2iφ_b) \
         of the bonds φ_b from each particle to its nearest neighbour (by centre distance, each \
         bond once), with its order S (1: all bonds parallel). Both are unwrapped in time; the \
         sense is that of end − start (clockwise: θ decreases). Expected: the paper's outcome, \
         parallel for electrically similar particles (all more, or all less, conductive than the \
         fluid), perpendicular otherwise, for a set of more than two dissimilar particles each \
         dissimilar pair (the set forms a block whose similar bonds are parallel, so its director \
         need not turn: docs/reproduction/longer/README.md); \"within 5°\" is the first output \
         time from which the measure stays within 5° of it to the end of the run."
    );
    if rows
        .iter()
        .any(|r| r.cells.as_ref().is_ok_and(|c| c[0].contains("scene:")))
    {
        let _ = writeln!(
            s,
            "\n**Some runs below are not at their scene's grid or end time** (marked \
             \"scene: …\"): they check the machinery, not the physics of the paper's \
             resolution; regenerate with `scripts/reproduce.sh` for the real table."
        );
    }
    let _ = writeln!(
        s,
        "\n| case | run | particles | measure | start → end | end from field | sense | within 5° of |\n|---|---|---|---|---|---|---|---|"
    );
    for r in rows {
        match &r.cells {
            Ok(c) => {
                let _ = writeln!(s, "| {} | {} |", r.case, c.join(" | "));
            }
            Err(e) => {
                let _ = writeln!(s, "| {} | not run: {e} | | | | | | |", r.case);
            }
        }
    }
    let _ = writeln!(
        s,
        "\nBeyond the paper: the unsettled cases run longer (docs/reproduction/longer/README.md), \
         and a pair in AC fields that turns perpendicular at 10 kHz and parallel at 1 MHz \
         (docs/reproduction/ac/README.md), both hand-run."
    );
    let with_pictures: Vec<&Row> = rows.iter().filter(|r| !r.pictures.is_empty()).collect();
    if !with_pictures.is_empty() {
        let _ = writeln!(s, "\n## Pictures\n");
        for r in with_pictures {
            let links: Vec<String> = r
                .pictures
                .iter()
                .map(|(label, name)| format!("[{label}]({rel}/{name})"))
                .collect();
            let _ = writeln!(s, "- {}: {}", r.case, links.join(", "));
        }
    }
    s
}

/// `pictures` as seen from the directory of `doc` (both relative to the working directory).
fn relative(pictures: &Path, doc: &Path) -> String {
    let base = doc.parent().unwrap_or(Path::new(""));
    pictures.strip_prefix(base).map_or_else(
        |_| pictures.display().to_string(),
        |p| p.display().to_string(),
    )
}
