//! `depsim spectrum SCENE --frequencies START:STOP:N [--json]`: an AC frequency sweep,
//! logarithmic from START to STOP Hz in N points. At each frequency, the time-averaged DEP
//! force and torque on every particle of the scene; and each particle alone in the cell, at
//! its place: its induced dipole along the field as the factor `K` of `p = 2π a b K E₀`,
//! beside the analytic 2D factor `K_a cos²θ + K_b sin²θ` ([`crate::physics::ac`]). The
//! analytic crossovers (both principal axes of an ellipse) and the frequencies where the
//! computed `Re K` changes sign are listed per particle. As the scene's `[output]` asks,
//! `spectrum_force.png` and `spectrum_dipole.png` plot them against log₁₀ f.
//!
//! The sweep keeps one solver per configuration (the scene, then each particle alone): the
//! multigrid hierarchy and the electrodes' solution do not depend on ω, and each solve starts
//! from the previous frequency's jumps.

use super::{electric_options, slab_grid, Error};
use crate::io::{plot_lines, LinePlot, Series};
use crate::physics::ac::{depolarisation, dipole_factor, Material};
use crate::physics::electrostatics::dipole::jump_moment;
use crate::physics::electrostatics::{ElectricSolver, GridReport};
use crate::physics::{admittivity, FluidParams};
use crate::scene::Scene;
use decomposition::Comm;
use num_complex::Complex64;
use std::time::Instant;

/// Most frequencies of one sweep.
pub const MAX_FREQUENCIES: usize = 10_000;

/// A logarithmic sweep `START:STOP:N`, START ≤ STOP, both in (0, 1e11] Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    pub start: f64,
    pub stop: f64,
    pub count: usize,
}

impl std::str::FromStr for Sweep {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let parts: Vec<&str> = s.split(':').collect();
        let [a, b, n] = parts[..] else {
            return Err(format!("expected START:STOP:N (Hz, Hz, count), got `{s}`"));
        };
        let freq = |v: &str, what: &str| -> Result<f64, String> {
            let f: f64 = v
                .trim()
                .parse()
                .map_err(|_| format!("{what} `{v}` is not a number"))?;
            let max = crate::scene::MAX_FREQUENCY;
            if f.is_finite() && f > 0.0 && f <= max {
                Ok(f)
            } else {
                Err(format!("{what} must lie in (0, {max:e}] Hz, got {f}"))
            }
        };
        let (start, stop) = (freq(a, "START")?, freq(b, "STOP")?);
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("N `{n}` is not a whole number"))?;
        if !(1..=MAX_FREQUENCIES).contains(&count) {
            return Err(format!("N must lie in 1..={MAX_FREQUENCIES}, got {count}"));
        }
        if stop < start || (count == 1 && stop != start) {
            return Err(format!(
                "STOP must not be below START, and N = 1 needs START = STOP (got {start}:{stop}:{count})"
            ));
        }
        Ok(Self { start, stop, count })
    }
}

impl Sweep {
    /// `start (stop/start)^(i/(N−1))`, i = 0..N; the end points exactly.
    pub fn frequencies(&self) -> Vec<f64> {
        let n = self.count;
        (0..n)
            .map(|i| match i {
                0 => self.start,
                i if i + 1 == n => self.stop,
                i => self.start * (self.stop / self.start).powf(i as f64 / (n - 1) as f64),
            })
            .collect()
    }
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct SpectrumParticle {
    pub index: usize,
    /// Time-averaged DEP force (the contour integral), N/m, per frequency.
    pub force: Vec<[f64; 2]>,
    /// Time-averaged DEP torque, N m/m, per frequency.
    pub torque: Vec<f64>,
    /// Alone in the cell: `[Re K, Im K]` of its induced dipole along the field.
    pub dipole_factor: Vec<[f64; 2]>,
    /// The analytic 2D factor along the field, `[Re, Im]`.
    pub analytic_factor: Vec<[f64; 2]>,
    /// Analytic crossovers in the sweep's range, Hz, sorted (each principal axis of an
    /// ellipse); empty when there is none.
    pub crossover_hz: Vec<f64>,
    /// Where the computed `Re K` changes sign between sweep points (log-linear), Hz.
    pub dipole_crossover_hz: Vec<f64>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct SpectrumReport {
    pub grid: GridReport,
    pub frequencies_hz: Vec<f64>,
    pub particles: Vec<SpectrumParticle>,
    /// Interface GMRES iterations of the scene's solve at each frequency.
    pub interface_iterations: Vec<usize>,
    pub wall_time_seconds: f64,
}

impl std::fmt::Display for SpectrumReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let g = &self.grid;
        writeln!(
            f,
            "grid {} x {}; {} frequencies; time-averaged loads; K of each particle alone, \
             computed and analytic; {:.3} s",
            g.cells[0],
            g.cells[1],
            self.frequencies_hz.len(),
            self.wall_time_seconds
        )?;
        writeln!(
            f,
            "frequency (Hz)  particle  force_x (N/m)  force_y (N/m)  torque (N m/m)  Re K     Im K     Re K exact  Im K exact"
        )?;
        for (i, fr) in self.frequencies_hz.iter().enumerate() {
            for p in &self.particles {
                writeln!(
                    f,
                    "{fr:14.6e}  {:8}  {:+.6e}  {:+.6e}  {:+.6e}   {:+.5}  {:+.5}  {:+.5}    {:+.5}",
                    p.index,
                    p.force[i][0],
                    p.force[i][1],
                    p.torque[i],
                    p.dipole_factor[i][0],
                    p.dipole_factor[i][1],
                    p.analytic_factor[i][0],
                    p.analytic_factor[i][1]
                )?;
            }
        }
        for p in &self.particles {
            writeln!(
                f,
                "particle {}: crossover (analytic) {:?} Hz, computed Re K changes sign at {:?} Hz",
                p.index, p.crossover_hz, p.dipole_crossover_hz
            )?;
        }
        Ok(())
    }
}

/// The sweep; the report is the same on every rank. The scene's own frequency is replaced by
/// the sweep's; every particle needs a relative permittivity (checked by the caller).
pub fn spectrum(scene: &Scene, comm: &Comm, sweep: &Sweep) -> Result<SpectrumReport, Error> {
    let t0 = Instant::now();
    let slab = slab_grid(scene, comm)?;
    let freqs = sweep.frequencies();
    let electric = scene.electric.at_frequency(freqs[0]);
    let fluid = scene.fluid;
    let mut solver = ElectricSolver::new(&slab, comm, &electric, &fluid, electric_options(scene))?;
    let n = scene.particles.len();
    let mut force = vec![vec![]; n];
    let mut torque = vec![vec![]; n];
    let mut iterations = vec![];
    // The loads only: a sweep writes no fields.
    for &f in &freqs {
        solver.set_frequency(f)?;
        let sol = solver.solve_potential(comm, &scene.particles)?;
        let (loads, _, _) = solver.loads(comm, &sol, &scene.particles, fluid.permittivity());
        for (k, pf) in loads.iter().enumerate() {
            force[k].push(pf.dep_force());
            torque[k].push(pf.torque);
        }
        iterations.push(sol.iterations);
    }
    // E₀ along x of the electrodes: φ goes from left to right across the width.
    let g = &scene.grid;
    let e0 = -(electric.right_potential - electric.left_potential) / g.width;
    let mut particles = Vec::with_capacity(n);
    for (k, p) in scene.particles.iter().enumerate() {
        let [a, b] = scene.info[k].semi_axes;
        let theta = p.body.pose.angle;
        let lone = std::slice::from_ref(p);
        let mut computed = Vec::with_capacity(freqs.len());
        for &f in &freqs {
            solver.set_frequency(f)?;
            let sol = solver.solve_potential(comm, lone)?;
            let [re, im] = jump_moment(comm, &sol, 0, p.body.pose.center);
            // p = −∮ q (x − c) ds = 2π a b K E₀ along the field.
            let scale = -1.0 / (std::f64::consts::TAU * a * b * e0);
            computed.push([scale * re[0], scale * im[0]]);
        }
        let material = Material {
            conductivity: p.conductivity,
            relative_permittivity: p.relative_permittivity,
        };
        let analytic: Vec<[f64; 2]> = freqs
            .iter()
            .map(|&f| {
                let k = along_field(material, &fluid, f, [a, b], theta);
                [k.re, k.im]
            })
            .collect();
        let fluid_m = Material {
            conductivity: fluid.conductivity,
            relative_permittivity: fluid.relative_permittivity,
        };
        let axes = if a == b {
            vec![0.5]
        } else {
            depolarisation(a, b).to_vec()
        };
        let mut crossover_hz: Vec<f64> = axes
            .iter()
            .filter_map(|&l| crate::physics::ac::crossover(material, fluid_m, l))
            .filter(|&c| (sweep.start..=sweep.stop).contains(&c))
            .collect();
        crossover_hz.sort_by(f64::total_cmp);
        particles.push(SpectrumParticle {
            index: k,
            force: std::mem::take(&mut force[k]),
            torque: std::mem::take(&mut torque[k]),
            dipole_crossover_hz: sign_changes(&freqs, &computed),
            dipole_factor: computed,
            analytic_factor: analytic,
            crossover_hz,
        });
        solver.reset();
    }
    Ok(SpectrumReport {
        grid: GridReport {
            cells: [g.nx, g.ny],
            spacing: g.h,
            size: [g.width, g.height],
        },
        frequencies_hz: freqs,
        particles,
        interface_iterations: iterations,
        wall_time_seconds: t0.elapsed().as_secs_f64(),
    })
}

/// The analytic factor along the field x̂ of a particle whose body x axis (semi-axis `a`) is
/// at `theta` from it: `K_a cos²θ + K_b sin²θ`, `K_L` with `L = b/(a+b)`, `a/(a+b)`.
fn along_field(
    p: Material,
    fluid: &FluidParams,
    f: f64,
    [a, b]: [f64; 2],
    theta: f64,
) -> Complex64 {
    let omega = std::f64::consts::TAU * f;
    let sf = admittivity(fluid.conductivity, fluid.relative_permittivity, omega);
    let sp = p.admittivity(f);
    let [la, lb] = depolarisation(a, b);
    let (c, s) = (theta.cos(), theta.sin());
    dipole_factor(sp, sf, la) * (c * c) + dipole_factor(sp, sf, lb) * (s * s)
}

/// Frequencies where `Re K` changes sign between consecutive points, interpolated linearly
/// in log f.
fn sign_changes(freqs: &[f64], k: &[[f64; 2]]) -> Vec<f64> {
    freqs
        .windows(2)
        .zip(k.windows(2))
        .filter(|(_, k)| k[0][0] * k[1][0] < 0.0)
        .map(|(f, k)| {
            let t = k[0][0] / (k[0][0] - k[1][0]);
            (f[0].ln() + t * (f[1].ln() - f[0].ln())).exp()
        })
        .collect()
}

/// `spectrum_force.png` (force components against log₁₀ f) and `spectrum_dipole.png`
/// (`Re K` computed and analytic) into `dir`. Rank 0 only.
pub fn draw(report: &SpectrumReport, dir: &std::path::Path) -> Result<(), Error> {
    let lf: Vec<f64> = report.frequencies_hz.iter().map(|f| f.log10()).collect();
    let line = |v: &dyn Fn(usize) -> f64| -> Vec<(f64, f64)> {
        lf.iter().enumerate().map(|(i, &x)| (x, v(i))).collect()
    };
    let mut force = vec![];
    let mut dipole = vec![];
    for p in &report.particles {
        let k = p.index;
        force.push((format!("particle {k} F_x"), line(&|i| p.force[i][0])));
        force.push((format!("particle {k} F_y"), line(&|i| p.force[i][1])));
        dipole.push((
            format!("particle {k} alone, computed"),
            line(&|i| p.dipole_factor[i][0]),
        ));
        dipole.push((
            format!("particle {k} analytic"),
            line(&|i| p.analytic_factor[i][0]),
        ));
    }
    let plot = |name: &str, title: &str, y: &str, lines: &[(String, Vec<(f64, f64)>)]| {
        let series: Vec<Series> = lines
            .iter()
            .map(|(label, points)| Series { label, points })
            .collect();
        plot_lines(
            &dir.join(name),
            &LinePlot::new(title, "log10 frequency (Hz)", y, &series),
        )
    };
    plot(
        "spectrum_force.png",
        "Time-averaged DEP force",
        "force (N/m)",
        &force,
    )?;
    plot(
        "spectrum_dipole.png",
        "Induced dipole along the field",
        "Re K",
        &dipole,
    )?;
    Ok(())
}
