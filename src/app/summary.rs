//! The one-screen summary at the end of a run: where the pair (or chain) ended relative to
//! the field, which way it turned, when it settled, and how far each particle travelled.

use crate::dynamics::stepper::BodyState;
use crate::dynamics::time_loop::RunSummary;
use crate::io::trajectory::Output;
use std::fmt::Write as _;

/// Angle of the line from particle `i` to particle `j`, degrees, folded to (−90°, 90°]
/// (a line of centres has no direction: θ and θ + 180° are the same chain).
pub fn line_angle(states: &[BodyState], i: usize, j: usize) -> f64 {
    let (a, b) = (states[i].center, states[j].center);
    let t = (b[1] - a[1]).atan2(b[0] - a[0]).to_degrees();
    let mut f = t.rem_euclid(180.0);
    if f > 90.0 {
        f -= 180.0;
    }
    f
}

/// Pair-angle series of particles 0 and 1, unwrapped so it is continuous in time.
pub fn pair_angles(summary: &RunSummary) -> Vec<(f64, f64)> {
    pair_series(&summary.history)
}

/// [`pair_angles`] of a history of output times.
pub fn pair_series(history: &[Output]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(history.len());
    for (t, s, _) in history {
        let (a, b) = (s[0].center, s[1].center);
        let mut th = (b[1] - a[1]).atan2(b[0] - a[0]).to_degrees();
        if let Some(&(_, prev)) = out.last() {
            th += 360.0 * ((prev - th) / 360.0).round();
        }
        out.push((*t, th));
    }
    out
}

/// Chain orientation of many particles: each particle's bond to its nearest neighbour (by
/// centre distance; a bond two particles share counts once), and the nematic mean of the bond
/// angles φ_b: `Q = (1/N) Σ_b exp(2iφ_b)`. Returns `(ψ, S)` with the director angle
/// `ψ = arg(Q)/2` in degrees, in (−90°, 90°], and the order `S = |Q|` (1: all bonds parallel,
/// 0: no common direction). For two particles ψ is the line of centres. `None` with fewer
/// than two particles.
pub fn chain_director(states: &[BodyState]) -> Option<(f64, f64)> {
    let n = states.len();
    if n < 2 {
        return None;
    }
    let dist = |i: usize, j: usize| {
        let (a, b) = (states[i].center, states[j].center);
        (b[0] - a[0]).hypot(b[1] - a[1])
    };
    let mut bonds: Vec<(usize, usize)> = (0..n)
        .map(|i| {
            let j = (0..n)
                .filter(|&j| j != i)
                .min_by(|&a, &b| dist(i, a).total_cmp(&dist(i, b)))
                .expect("n ≥ 2");
            (i.min(j), i.max(j))
        })
        .collect();
    bonds.sort_unstable();
    bonds.dedup();
    let (mut c, mut s) = (0.0, 0.0);
    for &(i, j) in &bonds {
        let phi = line_angle(states, i, j).to_radians();
        c += (2.0 * phi).cos();
        s += (2.0 * phi).sin();
    }
    let m = bonds.len() as f64;
    let psi = 0.5 * s.atan2(c).to_degrees();
    let psi = if psi <= -90.0 { psi + 180.0 } else { psi };
    Some((psi, (c / m).hypot(s / m)))
}

/// Director series of [`chain_director`], unwrapped by 180° so it is continuous in time.
pub fn chain_angles(
    history: &[(
        f64,
        Vec<BodyState>,
        Vec<crate::dynamics::stepper::Evaluation>,
    )],
) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(history.len());
    for (t, s, _) in history {
        let Some((mut psi, _)) = chain_director(s) else {
            continue;
        };
        if let Some(&(_, prev)) = out.last() {
            psi += 180.0 * ((prev - psi) / 180.0).round();
        }
        out.push((*t, psi));
    }
    out
}

/// Angle between a line at `angle_deg` and the field (x), folded to [0°, 90°].
pub fn from_field(angle_deg: f64) -> f64 {
    let a = angle_deg.rem_euclid(180.0);
    a.min(180.0 - a)
}

/// First output time after which the series stays within `tol` degrees of the line at
/// `target_deg` (mod 180°) to its end; `None` if it is not there at the end.
pub fn time_within(series: &[(f64, f64)], target_deg: f64, tol: f64) -> Option<f64> {
    let off = |a: f64| from_field(a - target_deg);
    let mut settled = None;
    for &(t, a) in series {
        if off(a) <= tol {
            settled.get_or_insert(t);
        } else {
            settled = None;
        }
    }
    settled
}

/// Orientation of a chain relative to the field (x): "parallel" within 5°, "perpendicular"
/// within 5° of 90°, else the angle.
pub fn orientation(angle_deg: f64) -> String {
    let a = angle_deg.rem_euclid(180.0);
    let off_parallel = a.min(180.0 - a);
    if off_parallel <= 5.0 {
        "parallel to the field".into()
    } else if (a - 90.0).abs() <= 5.0 {
        "perpendicular to the field".into()
    } else {
        format!("at {off_parallel:.1}° from the field")
    }
}

/// First output time after which the pair angle stays within `tol` degrees of the nearest of
/// 0° and 90° (mod 180°) that it ends at; `None` if it never settles there.
pub fn settle_time(series: &[(f64, f64)], tol: f64) -> Option<f64> {
    let &(_, last) = series.last()?;
    let off = |a: f64| {
        let r = a.rem_euclid(90.0);
        r.min(90.0 - r)
    };
    if off(last) > tol {
        return None;
    }
    let mut settled = None;
    for &(t, a) in series {
        if off(a) <= tol {
            settled.get_or_insert(t);
        } else {
            settled = None;
        }
    }
    settled
}

/// An output time as printed: rounded to 1e-9 s, so that `3 · 0.1` reads 0.3.
fn shown(t: f64) -> f64 {
    (t * 1e9).round() / 1e9
}

pub fn render(summary: &RunSummary) -> String {
    let mut s = String::new();
    let (t_end, last, _) = summary
        .history
        .last()
        .expect("a run has at least its initial output");
    let first = &summary.history[0].1;
    let since = summary.resumed_from.map_or(String::new(), |t| {
        format!(" since the restart at t = {} s", shown(t))
    });
    let _ = writeln!(
        s,
        "finished at t = {t_end} s: {} steps ({} rejected, {} coupled evaluations{since})",
        summary.steps, summary.rejected, summary.evaluations
    );
    if last.len() >= 2 {
        let series = pair_angles(summary);
        let (a0, a1) = (series[0].1, series.last().unwrap().1);
        let turn = if a1 < a0 {
            "clockwise"
        } else {
            "counter-clockwise"
        };
        let _ = writeln!(
            s,
            "pair 0-1: line of centres from {a0:.2}° to {:.2}° ({turn} by {:.2}°), {}",
            line_angle(last, 0, 1),
            (a1 - a0).abs(),
            orientation(a1)
        );
        match settle_time(&series, 5.0) {
            Some(t) => {
                let _ = writeln!(
                    s,
                    "pair 0-1: within 5° of its final orientation from t = {} s",
                    shown(t)
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "pair 0-1: not yet within 5° of parallel or perpendicular"
                );
            }
        }
    }
    if last.len() > 2 {
        let series = chain_angles(&summary.history);
        let (a0, a1) = (series[0].1, series.last().unwrap().1);
        let (_, order) = chain_director(last).expect("more than two particles");
        let turn = if a1 < a0 {
            "clockwise"
        } else {
            "counter-clockwise"
        };
        let _ = writeln!(
            s,
            "chain (nearest-neighbour bonds): director from {a0:.2}° to {a1:.2}° ({turn} by \
             {:.2}°, order {order:.2}), {}",
            (a1 - a0).abs(),
            orientation(a1)
        );
        if let Some(t) = settle_time(&series, 5.0) {
            let _ = writeln!(
                s,
                "chain: within 5° of its final orientation from t = {} s",
                shown(t)
            );
        }
    }
    // (distance along the path, net displacement, rotation in degrees) per particle.
    let moves: Vec<(f64, f64, f64)> = (0..last.len())
        .map(|k| {
            let path: f64 = summary
                .history
                .windows(2)
                .map(|w| {
                    let (a, b) = (w[0].1[k].center, w[1].1[k].center);
                    (b[0] - a[0]).hypot(b[1] - a[1])
                })
                .sum();
            let (c, c0) = (last[k].center, first[k].center);
            let net = (c[0] - c0[0]).hypot(c[1] - c0[1]);
            (path, net, (last[k].angle - first[k].angle).to_degrees())
        })
        .collect();
    if moves.len() <= MAX_LISTED {
        for (k, (path, net, turn)) in moves.iter().enumerate() {
            let _ = writeln!(
                s,
                "particle {k}: travelled {:.3} µm (net {:.3} µm), turned {turn:.2}°",
                path * 1e6,
                net * 1e6,
            );
        }
    } else {
        // A suspension: one line, not one per particle.
        let n = moves.len() as f64;
        let (far, &(path_max, _, _)) = moves
            .iter()
            .enumerate()
            .max_by(|a, b| a.1 .0.total_cmp(&b.1 .0))
            .expect("particles");
        let _ = writeln!(
            s,
            "{} particles: travelled {:.3} µm on average (net {:.3} µm), at most {:.3} µm (particle {far})",
            moves.len(),
            moves.iter().map(|m| m.0).sum::<f64>() / n * 1e6,
            moves.iter().map(|m| m.1).sum::<f64>() / n * 1e6,
            path_max * 1e6
        );
    }
    s
}

/// Particles listed one per line in the summary; more are summed up in one line.
const MAX_LISTED: usize = 8;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn angles_fold_unwrap_and_settle() {
        let st = |x: f64, y: f64| {
            vec![
                BodyState {
                    center: [0.0, 0.0],
                    angle: 0.0,
                },
                BodyState {
                    center: [x, y],
                    angle: 0.0,
                },
            ]
        };
        assert!((line_angle(&st(-1.0, -1.0), 0, 1) - 45.0).abs() < 1e-12);
        assert!((line_angle(&st(1.0, -1.0), 0, 1) + 45.0).abs() < 1e-12);
        assert_eq!(orientation(178.0), "parallel to the field");
        assert_eq!(orientation(-87.0), "perpendicular to the field");
        let series = [
            (0.0, 45.0),
            (1.0, 20.0),
            (2.0, 4.0),
            (3.0, 6.0),
            (4.0, 3.0),
            (5.0, 0.5),
        ];
        assert_eq!(settle_time(&series, 5.0), Some(4.0));
        assert_eq!(settle_time(&[(0.0, 45.0), (1.0, 30.0)], 5.0), None);
        // Unwrapping: a chain crossing ±180° stays continuous.
        let h = RunSummary {
            steps: 2,
            rejected: 0,
            evaluations: 3,
            time: 1.0,
            resumed_from: None,
            stopped_at: None,
            history: vec![
                (0.0, st(-1.0, 0.01), vec![]),
                (1.0, st(-1.0, -0.01), vec![]),
            ],
        };
        let p = pair_angles(&h);
        assert!((p[1].1 - p[0].1).abs() < 2.0, "{p:?}");
        assert!((from_field(-170.0) - 10.0).abs() < 1e-12);
        assert!((from_field(95.0) - 85.0).abs() < 1e-12);
        assert_eq!(time_within(&series, 0.0, 5.0), Some(4.0));
        assert_eq!(
            time_within(&[(0.0, 45.0), (1.0, 88.0)], 90.0, 5.0),
            Some(1.0)
        );
        assert_eq!(time_within(&[(0.0, 45.0), (1.0, 88.0)], 0.0, 5.0), None);
        let c = chain_angles(&h.history);
        assert!(
            (c[0].1 + 0.573).abs() < 1e-3 && (c[1].1 - 0.573).abs() < 1e-3,
            "{c:?}"
        );
    }

    #[test]
    fn render_reports_a_chain_of_three() {
        let at = |c: [[f64; 2]; 3]| -> Vec<BodyState> {
            c.iter()
                .map(|&center| BodyState { center, angle: 0.0 })
                .collect()
        };
        // Three in a row turning from 30° to 2°: clockwise, ending parallel.
        let row = |deg: f64| {
            let (c, s) = (deg.to_radians().cos(), deg.to_radians().sin());
            at([[0.0, 0.0], [c, s], [2.0 * c, 2.0 * s]])
        };
        let h = RunSummary {
            steps: 2,
            rejected: 0,
            evaluations: 3,
            time: 2.0,
            resumed_from: Some(1.0),
            stopped_at: None,
            history: vec![
                (0.0, row(30.0), vec![]),
                (1.0, row(10.0), vec![]),
                (2.0, row(2.0), vec![]),
            ],
        };
        let text = render(&h);
        assert!(
            text.starts_with("finished at t = 2 s: 2 steps (0 rejected, 3 coupled evaluations since the restart at t = 1 s)"),
            "{text}"
        );
        assert!(
            text.contains("director from 30.00° to 2.00° (clockwise by 28.00°, order 1.00), parallel to the field"),
            "{text}"
        );
        assert!(
            text.contains("chain: within 5° of its final orientation from t = 2 s"),
            "{text}"
        );
    }

    #[test]
    fn render_sums_up_a_suspension_in_one_line() {
        // Ten particles in a row; particle k moves k µm along y.
        let at = |t: f64| -> Vec<BodyState> {
            (0..10)
                .map(|k| BodyState {
                    center: [k as f64 * 1e-5, t * k as f64 * 1e-6],
                    angle: 0.0,
                })
                .collect()
        };
        let h = RunSummary {
            steps: 1,
            rejected: 0,
            evaluations: 2,
            time: 1.0,
            resumed_from: None,
            stopped_at: None,
            history: vec![(0.0, at(0.0), vec![]), (1.0, at(1.0), vec![])],
        };
        let text = render(&h);
        assert!(!text.contains("particle 0:"), "{text}");
        assert!(
            text.contains("10 particles: travelled 4.500 µm on average (net 4.500 µm), at most 9.000 µm (particle 9)"),
            "{text}"
        );
    }

    #[test]
    fn chain_director_of_bonds() {
        let at = |c: &[[f64; 2]]| -> Vec<BodyState> {
            c.iter()
                .map(|&center| BodyState { center, angle: 0.0 })
                .collect()
        };
        // Two particles: the line of centres, order 1.
        let (psi, s) = chain_director(&at(&[[0.0, 0.0], [1.0, 1.0]])).unwrap();
        assert!((psi - 45.0).abs() < 1e-12 && (s - 1.0).abs() < 1e-12);
        // Two chains along y far apart: bonds within each chain only, director 90°.
        let two = at(&[[0.0, 0.0], [0.0, 1.0], [0.0, 2.0], [5.0, 0.0], [5.0, 1.1]]);
        let (psi, s) = chain_director(&two).unwrap();
        assert!(
            (psi - 90.0).abs() < 1e-9 && (s - 1.0).abs() < 1e-12,
            "{psi} {s}"
        );
        // An L: one bond along x, one along y: no common direction.
        let l = at(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        let (_, s) = chain_director(&l).unwrap();
        assert!(s < 1e-12, "{s}");
        assert_eq!(chain_director(&at(&[[0.0, 0.0]])), None);
    }
}
