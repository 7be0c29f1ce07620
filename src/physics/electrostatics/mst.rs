//! Maxwell stress tensor forces and torques on particles.
//!
//! ```text
//!   T = ε_f (E E − ½ |E|² I),   T·n = ε_f ((E·n) E − ½ |E|² n)
//!   F_k = ∮_Γk T·n ds,   τ_k = ∮_Γk (x − c_k) × (T·n) ds   (z-component)
//! ```
//! Surface integrals use the fluid-side E at the control points of the IIM solve (jump-aware
//! fits) and the trapezoidal rule in the curve parameter (spectrally accurate for smooth
//! closed curves). Since `div T = 0` in the uniform fluid, the same force and torque follow
//! from any fluid contour enclosing particle k alone: the cross-check integrates over the
//! offset curve `X(t) + δ n(t)` (`ds = |X'|(1 + κ δ) dt`) with E from fluid-only fits.
//! Per-marker contributions are computed on the rank that owns the marker and sent to the
//! particle's owner, which sums them in marker-id order ([`Comm::owner_sums`]), so the
//! result is independent of the decomposition. The marker records stay where they were
//! computed; [`gather_records`] brings them to rank 0 only when an output asks for them.

use super::geometry::{owner_column, InterfaceGeometry};
use crate::geometry::Vec2;
use crate::operators::iim::LocalFit;
use crate::physics::Particle;
use decomposition::{Comm, Field};

/// `T·n` for field `e` and unit normal `n`.
#[inline]
pub fn traction(eps: f64, e: Vec2, n: Vec2) -> Vec2 {
    let en = e[0] * n[0] + e[1] * n[1];
    let e2 = e[0] * e[0] + e[1] * e[1];
    [
        eps * (en * e[0] - 0.5 * e2 * n[0]),
        eps * (en * e[1] - 0.5 * e2 * n[1]),
    ]
}

/// One boundary marker with its fields and traction.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MarkerRecord {
    pub particle: usize,
    pub index: usize,
    /// Position, m.
    pub position: Vec2,
    pub normal: Vec2,
    /// Trapezoid weight, m.
    pub weight: f64,
    /// Fluid-side and particle-side E, V/m.
    pub field_fluid: Vec2,
    pub field_particle: Vec2,
    /// `T·n` on the fluid side, N/m².
    pub traction: Vec2,
}

const RECORD: usize = 13;

impl MarkerRecord {
    /// The record as `RECORD` doubles (indices stored exactly: they are far below 2⁵³).
    fn flat(&self) -> [f64; RECORD] {
        [
            self.particle as f64,
            self.index as f64,
            self.position[0],
            self.position[1],
            self.normal[0],
            self.normal[1],
            self.weight,
            self.field_fluid[0],
            self.field_fluid[1],
            self.field_particle[0],
            self.field_particle[1],
            self.traction[0],
            self.traction[1],
        ]
    }
}

fn key(k: usize, m: usize) -> u64 {
    ((k as u64) << 32) | m as u64
}

/// Force `[Fx, Fy]` and torque per particle from the surface traction (replicated), and the
/// records of this rank's markers (ordered by particle then index). `qs`, `dq`: `(q_k,
/// dq_k/dt)` per particle where this rank reads them.
pub fn surface_forces(
    comm: &Comm,
    geo: &InterfaceGeometry,
    potential: &Field,
    qs: &[Vec<f64>],
    dq: &[Vec<f64>],
    particles: &[Particle],
    eps: f64,
) -> (Vec<[f64; 3]>, Vec<MarkerRecord>) {
    let (mut keys, mut bins, mut vals, mut recs) = (vec![], vec![], vec![], vec![]);
    for f in &geo.fits {
        let (k, m) = (f.particle, f.index);
        let jd = geo.control(k).at_control(m, &qs[k], &dq[k]);
        let g = f.fit.eval(potential, jd.q, jd.dq_ds);
        let ef = [-g[1], -g[2]];
        let ep = [ef[0] + jd.q * jd.normal[0], ef[1] + jd.q * jd.normal[1]];
        let mk = &geo.control(k).markers.markers[m];
        let tn = traction(eps, ef, mk.normal);
        let c = particles[k].body.pose.center;
        let r = [mk.x[0] - c[0], mk.x[1] - c[1]];
        let w = mk.weight;
        keys.push(key(k, m));
        bins.push(k);
        vals.extend([w * tn[0], w * tn[1], w * (r[0] * tn[1] - r[1] * tn[0])]);
        recs.push(MarkerRecord {
            particle: k,
            index: m,
            position: mk.x,
            normal: mk.normal,
            weight: w,
            field_fluid: ef,
            field_particle: ep,
            traction: tn,
        });
    }
    let sums = comm.owner_sums(&keys, &bins, &vals, 3, &geo.owners);
    let forces = sums.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    recs.sort_by_key(|m| key(m.particle, m.index));
    (forces, recs)
}

/// Every rank's marker records on rank 0, ordered by particle then index (empty on the other
/// ranks). Collective; for outputs only.
pub fn gather_records(comm: &Comm, local: &[MarkerRecord]) -> Vec<MarkerRecord> {
    let flat: Vec<f64> = local.iter().flat_map(MarkerRecord::flat).collect();
    let mut markers: Vec<MarkerRecord> = comm
        .gather_f64_to(0, &flat)
        .chunks_exact(RECORD)
        .map(|r| MarkerRecord {
            particle: r[0] as usize,
            index: r[1] as usize,
            position: [r[2], r[3]],
            normal: [r[4], r[5]],
            weight: r[6],
            field_fluid: [r[7], r[8]],
            field_particle: [r[9], r[10]],
            traction: [r[11], r[12]],
        })
        .collect();
    markers.sort_by_key(|m| key(m.particle, m.index));
    markers
}

/// Offset of the cross-check contour from particle k: half the gap to the nearest other
/// particle or wall ([`crate::geometry::Body::gap`], [`crate::geometry::Body::wall_clearance`]),
/// at most the particle's bounding radius.
pub fn contour_offset(k: usize, particles: &[Particle], width: f64, height: f64) -> f64 {
    let p = &particles[k].body;
    let mut clear = p.shape.bounding_radius();
    for (l, o) in particles.iter().enumerate() {
        // A pair whose bounding discs are more than twice the clearance apart cannot lower it.
        if l != k && 0.5 * p.gap_lower_bound(&o.body) < clear {
            clear = clear.min(0.5 * p.gap(&o.body));
        }
    }
    clear.min(0.5 * p.wall_clearance(width, height))
}

/// Force and torque per particle by the trapezoidal rule on the offset contour at `delta[k]`
/// with `n` points per particle; `NaN` where a fit could not be formed.
#[allow(clippy::too_many_arguments)]
pub fn contour_forces(
    comm: &Comm,
    geo: &InterfaceGeometry,
    potential: &Field,
    particles: &[Particle],
    eps: f64,
    h: f64,
    nx: usize,
    delta: &[f64],
) -> Vec<[f64; 3]> {
    let own = potential.owned_x();
    let (mut keys, mut bins, mut vals) = (vec![], vec![], vec![]);
    for (k, p) in particles.iter().enumerate() {
        let d = delta[k];
        let frame = p.body.frame();
        let len = p.body.shape.perimeter() + std::f64::consts::TAU * d;
        let n = crate::geometry::symmetric_count(2.0 * len / h, 64);
        let dt = std::f64::consts::TAU / n as f64;
        for m in 0..n {
            let t = m as f64 * dt;
            let nb = p.body.shape.normal(t);
            let xb = p.body.shape.point(t);
            let x = frame.to_world([xb[0] + d * nb[0], xb[1] + d * nb[1]]);
            if !own.contains(&owner_column(x[0], h, nx)) {
                continue;
            }
            let nw = frame.rotate(nb);
            let w = p.body.shape.speed(t) * (1.0 + p.body.shape.curvature(t) * d) * dt;
            let vals3 = match LocalFit::new(x, h, &geo.regions, None) {
                Some(f) => {
                    let g = f.eval(potential, 0.0, 0.0);
                    let tn = traction(eps, [-g[1], -g[2]], nw);
                    let c = p.body.pose.center;
                    let r = [x[0] - c[0], x[1] - c[1]];
                    [w * tn[0], w * tn[1], w * (r[0] * tn[1] - r[1] * tn[0])]
                }
                None => [f64::NAN; 3],
            };
            keys.push(key(k, m));
            bins.push(k);
            vals.extend(vals3);
        }
    }
    let sums = comm.owner_sums(&keys, &bins, &vals, 3, &geo.owners);
    sums.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}
