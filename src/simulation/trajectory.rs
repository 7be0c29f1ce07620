//! `trajectories.csv`: one row per particle per output time, long format, SI units.
//!
//! Header, exactly: `time,particle,x,y,angle,vx,vy,omega,fx,fy,torque` (s, index from 0 in
//! scene order, m, m, rad, m/s, m/s, rad/s, N/m, N/m, N m/m). Numbers are printed in Rust's
//! shortest round-trip form, so equal values give equal text (restart comparisons are
//! byte-for-byte) and the file reads back losslessly.

use super::stepper::{BodyState, Evaluation};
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
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
