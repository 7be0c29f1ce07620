//! `trajectories.csv`: one row per particle per output time, long format, SI units.
//!
//! Header, exactly: `time,particle,x,y,angle,vx,vy,omega,fx,fy,torque` (s, index from 0 in
//! scene order, m, m, rad, m/s, m/s, rad/s, N/m, N/m, N m/m). Numbers are printed in Rust's
//! shortest round-trip form, so equal values give equal text (restart comparisons are
//! byte-for-byte) and the file reads back losslessly ([`parse`]).

use crate::physics::motion::{BodyState, Evaluation};
use std::fmt::Write as _;
use std::io::Write;
use std::path::Path;

pub const HEADER: &str = "time,particle,x,y,angle,vx,vy,omega,fx,fy,torque";

/// Rows of one output time.
pub fn rows(time: f64, states: &[BodyState], evals: &[Evaluation]) -> String {
    let mut s = String::new();
    for (k, (b, e)) in states.iter().zip(evals).enumerate() {
        let _ = writeln!(
            s,
            "{time},{k},{},{},{},{},{},{},{},{},{}",
            b.center[0],
            b.center[1],
            b.angle,
            e.velocity[0],
            e.velocity[1],
            e.angular_velocity,
            e.force[0],
            e.force[1],
            e.torque
        );
    }
    s
}

/// Appends text to `path`, creating it with the header first if it does not exist.
pub fn append(path: &Path, text: &str) -> std::io::Result<()> {
    let new = !path.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)?;
    if new {
        writeln!(f, "{HEADER}")?;
    }
    f.write_all(text.as_bytes())?;
    f.flush()
}

/// Cuts `path` back to the rows with `time <= t_max` (restart: rows written after the
/// checkpoint by the interrupted run are dropped, the run rewrites them).
pub fn truncate_after(path: &Path, t_max: f64) -> std::io::Result<()> {
    if !path.exists() {
        return Ok(());
    }
    let text = std::fs::read_to_string(path)?;
    let mut out = String::with_capacity(text.len());
    for (i, line) in text.lines().enumerate() {
        let keep = i == 0
            || line
                .split(',')
                .next()
                .and_then(|t| t.parse::<f64>().ok())
                .is_some_and(|t| t <= t_max);
        if keep {
            out.push_str(line);
            out.push('\n');
        }
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, out)?;
    std::fs::rename(tmp, path)
}

/// One output time: the time, every particle's state and evaluation.
pub type Output = (f64, Vec<BodyState>, Vec<Evaluation>);

/// Reads the text of a `trajectories.csv` back into output times (rows grouped by time, in
/// file order). Checks the header, the column count, the numbers, and that each time lists its
/// particles 0, 1, … with the same count throughout; the message names the line.
pub fn parse(text: &str) -> Result<Vec<Output>, String> {
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, h)) if h == HEADER => {}
        Some((_, h)) => return Err(format!("line 1: header is `{h}`, expected `{HEADER}`")),
        None => return Err("empty file: no header".into()),
    }
    let mut out: Vec<Output> = Vec::new();
    for (i, line) in lines {
        let v: Vec<f64> = line
            .split(',')
            .map(str::parse)
            .collect::<Result<_, _>>()
            .map_err(|e| format!("line {}: {e}", i + 1))?;
        if v.len() != 11 {
            return Err(format!("line {}: {} columns, expected 11", i + 1, v.len()));
        }
        let (t, k) = (v[0], v[1]);
        let b = BodyState {
            center: [v[2], v[3]],
            angle: v[4],
        };
        let e = Evaluation {
            velocity: [v[5], v[6]],
            angular_velocity: v[7],
            force: [v[8], v[9]],
            torque: v[10],
        };
        match out.last_mut() {
            Some((t0, s, ev)) if *t0 == t => {
                if k != s.len() as f64 {
                    return Err(format!(
                        "line {}: particle {k} at t = {t}, expected {}",
                        i + 1,
                        s.len()
                    ));
                }
                s.push(b);
                ev.push(e);
            }
            _ => {
                if k != 0.0 {
                    return Err(format!(
                        "line {}: t = {t} starts with particle {k}, expected 0",
                        i + 1
                    ));
                }
                if let Some((t0, s, _)) = out.last() {
                    let increasing = t > *t0;
                    if !increasing || out.first().is_some_and(|f| f.1.len() != s.len()) {
                        return Err(format!(
                            "line {}: t = {t} after t = {t0} with {} particles: times must \
                             increase and every time list the same particles",
                            i + 1,
                            s.len()
                        ));
                    }
                }
                out.push((t, vec![b], vec![e]));
            }
        }
    }
    if let (Some(f), Some(l)) = (out.first(), out.last()) {
        if f.1.len() != l.1.len() {
            return Err(format!(
                "last time t = {} lists {} particles, the first {}",
                l.0,
                l.1.len(),
                f.1.len()
            ));
        }
    }
    Ok(out)
}

/// [`parse`] of the file at `path`.
pub fn read(path: &Path) -> Result<Vec<Output>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse(&text).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_and_truncate_keeps_the_past() {
        let dir = std::env::temp_dir().join(format!("depsim-traj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trajectories.csv");
        let _ = std::fs::remove_file(&path);
        let b = [BodyState {
            center: [1.0e-5 / 3.0, 2e-5],
            angle: -0.1,
        }];
        let e = [Evaluation {
            velocity: [1e-7, -2e-7],
            angular_velocity: 0.3,
            force: [1e-9, 2e-9],
            torque: 1e-15,
        }];
        for t in [0.0, 0.1, 0.2] {
            append(&path, &rows(t, &b, &e)).unwrap();
        }
        truncate_after(&path, 0.1).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], HEADER);
        assert_eq!(lines.len(), 3);
        let x: f64 = lines[1].split(',').nth(2).unwrap().parse().unwrap();
        assert_eq!(x, 1.0e-5 / 3.0);
        let back = read(&path).unwrap();
        assert_eq!(
            back,
            vec![(0.0, b.to_vec(), e.to_vec()), (0.1, b.to_vec(), e.to_vec())]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn parse_groups_times_and_names_bad_lines() {
        let b = [BodyState {
            center: [1.0, 2.0],
            angle: 0.5,
        }; 2];
        let e = [Evaluation {
            velocity: [3.0, 4.0],
            angular_velocity: 5.0,
            force: [6.0, 7.0],
            torque: 8.0,
        }; 2];
        let good = format!("{HEADER}\n{}{}", rows(0.0, &b, &e), rows(0.5, &b, &e));
        let p = parse(&good).unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!((p[1].0, p[1].1.len(), p[1].2[1]), (0.5, 2, e[1]));
        let cases = [
            ("time,x\n".to_string(), "line 1: header"),
            (format!("{HEADER}\n0,0,1,2\n"), "line 2: 4 columns"),
            (
                format!("{HEADER}\n0,0,1,2,x,0,0,0,0,0,0\n"),
                "line 2: invalid float",
            ),
            (
                format!("{HEADER}\n0,1,1,2,3,0,0,0,0,0,0\n"),
                "starts with particle 1",
            ),
            (
                format!("{HEADER}\n{}0.5,0,1,2,3,0,0,0,0,0,0\n", rows(0.0, &b, &e)),
                "lists 1 particles",
            ),
            (
                format!("{HEADER}\n{}{}", rows(0.5, &b, &e), rows(0.1, &b, &e)),
                "must increase",
            ),
        ];
        for (text, want) in cases {
            let err = parse(&text).unwrap_err();
            assert!(err.contains(want), "{err:?} lacks {want:?}");
        }
    }
}
