//! A DEP field figure from the analytic solution: |E| around a circle of radius a in a uniform
//! field E0 (unbounded; DESIGN §6), with the Maxwell-stress traction on its boundary.
//!
//! ```text
//! cargo run --release --example dep_picture -- OUT.png [K]
//! ```
//!
//! Outside `φ = −E0 (r − K a²/r) cos t`, so `E_r = E0 (1 + K a²/r²) cos t`,
//! `E_t = −E0 (1 − K a²/r²) sin t`; inside `E = E0 (1 − K) x̂`. The fluid-side traction is
//! `ε_f ((E·n) E − ½ |E|² n)` with `n = r̂`. `K = (σ_p − σ_f)/(σ_p + σ_f)`, default that of a
//! particle ten times less conductive than the fluid (K = −9/11).

use depsim::io::{plot_field, Arrow, FieldPlot, Outline};
use depsim::physics::{Particle, EPSILON_0};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(out) = args.get(1) else {
        eprintln!("usage: dep_picture OUT.png [K]");
        std::process::exit(2);
    };
    let k: f64 = match args.get(2).map(|s| s.parse()) {
        None => (1e-5 - 1e-4) / (1e-5 + 1e-4),
        Some(Ok(k)) => k,
        Some(Err(e)) => {
            eprintln!("dep_picture: K: {e}");
            std::process::exit(2);
        }
    };
    let (w, n, a) = (150e-6, 256usize, 9e-6);
    let h = w / n as f64;
    let e0 = 1.0 / w; // 1 V across the box
    let c = [0.5 * w, 0.5 * w];
    let field = |x: f64, y: f64| -> [f64; 2] {
        let (dx, dy) = (x - c[0], y - c[1]);
        let r2 = dx * dx + dy * dy;
        if r2 < a * a {
            return [e0 * (1.0 - k), 0.0];
        }
        let t = dy.atan2(dx);
        let er = e0 * (1.0 + k * a * a / r2) * t.cos();
        let et = -e0 * (1.0 - k * a * a / r2) * t.sin();
        [er * t.cos() - et * t.sin(), er * t.sin() + et * t.cos()]
    };
    // Cell values in gather_global order: values[i * ny + j].
    let values: Vec<f64> = (0..n)
        .flat_map(|i| {
            (0..n).map(move |j| {
                let e = field((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
                e[0].hypot(e[1])
            })
        })
        .collect();
    let eps = 80.0 * EPSILON_0;
    let arrows: Vec<Arrow> = (0..24)
        .map(|m| {
            let t = std::f64::consts::TAU * m as f64 / 24.0;
            let nrm = [t.cos(), t.sin()];
            let at = [c[0] + a * nrm[0], c[1] + a * nrm[1]];
            // Fluid side: just outside the boundary.
            let e = field(c[0] + a * 1.000001 * nrm[0], c[1] + a * 1.000001 * nrm[1]);
            let en = e[0] * nrm[0] + e[1] * nrm[1];
            let e2 = e[0] * e[0] + e[1] * e[1];
            Arrow {
                at,
                vector: [
                    eps * (en * e[0] - 0.5 * e2 * nrm[0]),
                    eps * (en * e[1] - 0.5 * e2 * nrm[1]),
                ],
            }
        })
        .collect();
    let particle = Particle::circle(a, c, 1e-5);
    let outlines = [Outline::of_particle(&particle)];
    let title = format!("|E| around a circle, K = {k:.3} (analytic), traction arrows");
    let mut plot = FieldPlot::cells(&values, n, n, w, w);
    plot.title = &title;
    plot.label = "|E| (V/m)";
    plot.outlines = &outlines;
    plot.arrows = &arrows;
    plot.arrow_length = 5e-6;
    // The neighbourhood of the particle, as in a paper's figure.
    plot.view = Some([
        c[0] - 4.0 * a,
        c[0] + 4.0 * a,
        c[1] - 3.0 * a,
        c[1] + 3.0 * a,
    ]);
    if let Err(e) = plot_field(std::path::Path::new(out), &plot) {
        eprintln!("dep_picture: {e}");
        std::process::exit(1);
    }
}
