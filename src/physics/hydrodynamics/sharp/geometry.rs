//! The interface geometry of one sharp-interface solve as one rank holds it.
//!
//! A control point belongs to the rank whose slab holds its cell column, a body to the rank
//! whose slab holds its centre ([`MarkerLayout`], as the multiblob markers). A rank *reads* a
//! body when it owns it or when one of the body's near columns (its bounding box and two
//! cells, [`near_columns`]: every row the boundary can cross, and every control point) is in
//! its slab. Only readers build the body's control points, and each reader gets the whole
//! ring of control forces it needs to form the interface quantities (spectral derivatives
//! along the curve) from the ranks holding them ([`GhostPlan`]): only bodies cut by a slab
//! edge cost communication, and no rank holds the curves of bodies far from its slab.
//!
//! The discrete balance of each body (its corrections must add up to its force on the
//! fluid) needs the body's corrections summed over all its rows. They are summed per
//! (body, column) slot on the rank owning the column, and every rank that corrects rows of
//! the body adds the slots of all the body's near columns in global column order: bitwise
//! the same for any rank count, and the same sum as adding the columns on one rank.

use super::super::HydroError;
use super::control_count;
use crate::geometry::Body;
use crate::grid::SlabGrid;
use crate::operators::iim::regions::nearest_image;
use crate::operators::iim_stokes::{
    interface_quantities, near_columns, row_terms, ArcControls, Component, ComponentFit,
    LocalFrame, MacRegions, RowTerm, VelocityFit, NQ,
};
use crate::physics::Particle;
use crate::solvers::rigid::distributed::{BodyRing, MarkerLayout};
use crate::solvers::rigid::BodyMarkers;
use decomposition::{Comm, GhostPlan, Layout, Stagger};
use std::sync::Arc;

/// Ghost columns of the velocity copies the fits read (fit stencils reach 4 columns).
pub const FIT_GHOST: usize = 5;

/// The rank-independent owner column of a control point at abscissa `x` (m, any image).
fn owner_column(x: f64, h: f64, nx: usize) -> usize {
    ((x / h).floor() as isize).rem_euclid(nx as isize) as usize
}

/// The near columns of a body (cells, wrapped into `0..nx`, ascending, each once).
fn body_columns(slab: &SlabGrid, body: &Body) -> Vec<usize> {
    let nx = slab.grid.nx;
    let (i0, i1) = near_columns(&slab.grid, body);
    if i1 - i0 + 1 >= nx as isize {
        return (0..nx).collect();
    }
    let mut cols: Vec<usize> = (i0..=i1)
        .map(|i| i.rem_euclid(nx as isize) as usize)
        .collect();
    cols.sort_unstable();
    cols
}

/// Checks that every boundary stays `2 h` from the walls and `h` from every other boundary
/// (through the periodic seam too): then no stencil segment meets two boundaries. Gaps are
/// [`Body::gap`]'s, the one measure of the scene checks.
fn validate(slab: &SlabGrid, bodies: &[&Body]) -> Result<(), HydroError> {
    let g = &slab.grid;
    for a in 0..bodies.len() {
        for b in a + 1..bodies.len() {
            let mut other = bodies[b].clone();
            let ca = bodies[a].pose.center[0];
            other.pose.center[0] = nearest_image(&other, ca, Some(g.width)).center[0];
            // Bounding discs a cell apart settle it without the contact computation, which
            // for every pair of hundreds of particles cost more than the whole solve.
            if bodies[a].gap_lower_bound(&other) >= g.h {
                continue;
            }
            let gap = bodies[a].gap(&other);
            // One cell, less rounding.
            if gap < (1.0 - 1e-9) * g.h {
                return Err(HydroError::TooClose {
                    a,
                    b,
                    gap,
                    limit: g.h,
                });
            }
        }
    }
    for (k, body) in bodies.iter().enumerate() {
        let [_, _, bottom, top] = body.wall_gaps(g.width, g.height);
        let gap = bottom.0.min(top.0);
        // NaN (a body outside the box) fails too.
        if gap.is_nan() || gap < (1.0 - 1e-9) * 2.0 * g.h {
            return Err(HydroError::WallClearance {
                particle: k,
                gap,
                clearance: 2.0 * g.h,
            });
        }
    }
    Ok(())
}

/// Where one column's partial sums of a body come from: this rank's slot or a ghost value.
#[derive(Debug, Clone, Copy)]
enum Part {
    Local(usize),
    Ghost(usize),
}

/// The discrete balance of one body whose rows this rank corrects.
#[derive(Debug, Clone)]
pub(super) struct Balance {
    pub body: usize,
    /// The owned rows it corrects, per row kind (u-, v-momentum, continuity).
    pub cells: [Vec<(isize, isize)>; 3],
    /// The number of rows it corrects on all ranks, per kind (at least 1).
    pub counts: [f64; 3],
    /// Its near columns in global order, each as a base index (3 kinds follow).
    parts: Vec<Part>,
}

impl Balance {
    /// The body's corrections summed over all its rows, per kind, from this rank's slot
    /// totals and the ghost slot values (both 3 per slot).
    pub fn sums(&self, local: &[f64], ghost: &[f64]) -> [f64; 3] {
        let mut s = [0.0; 3];
        for p in &self.parts {
            let (v, at) = match *p {
                Part::Local(i) => (local, 3 * i),
                Part::Ghost(i) => (ghost, 3 * i),
            };
            for (c, sc) in s.iter_mut().enumerate() {
                *sc += v[at + c];
            }
        }
        s
    }
}

/// The interface geometry of one solve (grid units where noted).
#[derive(Debug, Clone)]
pub struct SharpGeometry {
    /// Control points of the bodies this rank reads (`None` for the others), by body.
    controls: Vec<Option<ArcControls>>,
    /// `offsets[k]..offsets[k + 1]`: the global ids of body k's control points.
    pub offsets: Vec<usize>,
    h: f64,
    pub(super) rows: Vec<RowTerm>,
    /// The (body, column) slot of each row term, and the slots in ascending order.
    pub(super) slot: Vec<usize>,
    slots: Vec<(usize, usize)>,
    pub(super) balance: Vec<Balance>,
    /// The ghost slot values the balances read.
    pub(super) sums_plan: GhostPlan,
    /// Fits of this rank's control points, in the layout's order.
    pub(super) fits: Vec<VelocityFit>,
    /// Layouts of the wide velocity copies.
    pub(super) wide: (Arc<Layout>, Arc<Layout>),
    /// Control points and bodies of this rank, and their owner exchanges.
    pub layout: MarkerLayout,
    /// Control points of every body, and every body's owner (replicated).
    pub counts: Vec<usize>,
    pub owners: Vec<usize>,
    /// The bodies this rank reads, ascending, with their rings' sources.
    read: ReadRings,
    ring_plan: GhostPlan,
}

impl SharpGeometry {
    /// Control points about `spacing` cells apart on every boundary, and the corrections and
    /// fits of this rank. Collective.
    pub fn new(
        comm: &Comm,
        slab: &SlabGrid,
        particles: &[Particle],
        spacing: f64,
    ) -> Result<Self, HydroError> {
        Self::with_min_count(comm, slab, particles, spacing, super::MIN_CONTROLS)
    }

    /// The same with at least `min_count` control points per body ([`control_count`]).
    pub fn with_min_count(
        comm: &Comm,
        slab: &SlabGrid,
        particles: &[Particle],
        spacing: f64,
        min_count: usize,
    ) -> Result<Self, HydroError> {
        let bodies: Vec<&Body> = particles.iter().map(|p| &p.body).collect();
        validate(slab, &bodies)?;
        let g = &slab.grid;
        let (h, nx, me) = (g.h, g.nx, slab.rank);
        let wu = slab.layout(Stagger::FaceX, FIT_GHOST, true)?;
        let wv = slab.layout(Stagger::FaceY, FIT_GHOST, true)?;
        let own = wu.owned_x();
        let counts: Vec<usize> = bodies
            .iter()
            .map(|p| control_count(p.shape.perimeter() / h, spacing, min_count))
            .collect();
        let mut offsets = vec![0];
        for n in &counts {
            offsets.push(offsets.last().unwrap() + n);
        }
        let owners: Vec<usize> = bodies
            .iter()
            .map(|p| slab.partition.owner(owner_column(p.pose.center[0], h, nx)))
            .collect();
        let columns: Vec<Vec<usize>> = bodies.iter().map(|p| body_columns(slab, p)).collect();
        let reads = |k: usize| owners[k] == me || columns[k].iter().any(|c| own.contains(c));
        let gh = FIT_GHOST as isize;
        let regions = MacRegions::new(g, &bodies, own.start as isize - gh..own.end as isize + gh);
        let mut controls: Vec<Option<ArcControls>> = vec![None; bodies.len()];
        let mut rings = Vec::new();
        for (k, p) in bodies.iter().enumerate() {
            if !reads(k) {
                continue;
            }
            let c = ArcControls::new(p.shape.as_ref(), &p.frame(), counts[k]);
            let cen = p.pose.center;
            rings.push(BodyRing {
                index: k,
                owner: owners[k],
                offset: offsets[k],
                rel: c
                    .x
                    .iter()
                    .map(|x| [(x[0] - cen[0]) / h, (x[1] - cen[1]) / h])
                    .collect(),
                ranks: c
                    .x
                    .iter()
                    .map(|x| slab.partition.owner(owner_column(x[0], h, nx)))
                    .collect(),
            });
            controls[k] = Some(c);
        }
        let rows = row_terms(g, &bodies, &controls, &regions, own.clone()).map_err(|e| {
            HydroError::Options(format!("interface coupling: {e}; refine the grid"))
        })?;
        // Fits of the control points in this rank's columns, ring by ring: the layout's order.
        let mut fits = Vec::new();
        for ring in &rings {
            let k = ring.index;
            let c = controls[k].as_ref().expect("read body");
            for (m, (xm, &t)) in c.x.iter().zip(&c.t).enumerate() {
                if ring.ranks[m] != me {
                    continue;
                }
                let col = owner_column(xm[0], h, nx);
                // The point in grid units, moved by whole periods next to its owner column.
                let xg = xm[0] / h;
                let x = [xg - (xg.floor() - col as f64), xm[1] / h];
                let frame = LocalFrame::of(bodies[k].shape.as_ref(), &bodies[k].frame(), t, h);
                let label = k as u32 + 1;
                let fit = |comp| {
                    ComponentFit::new(x, comp, &regions, label, &frame).ok_or_else(|| {
                        HydroError::Options(format!(
                            "particle {k}: no least-squares stencil at boundary point {m}; the grid is too coarse"
                        ))
                    })
                };
                fits.push(VelocityFit {
                    body: k,
                    index: m,
                    u: fit(Component::U)?,
                    v: fit(Component::V)?,
                });
            }
        }
        let layout = MarkerLayout::new(me, comm.size(), rings);
        debug_assert_eq!(layout.markers(), fits.len());
        let (read, ring_plan) = ring_plan(comm, &layout)?;
        let Balances {
            slot,
            slots,
            balance,
            plan: sums_plan,
        } = balances(comm, slab, &rows, &columns)?;
        Ok(Self {
            controls,
            offsets,
            h,
            rows,
            slot,
            slots,
            balance,
            sums_plan,
            fits,
            wide: (wu, wv),
            layout,
            counts,
            owners,
            read,
            ring_plan,
        })
    }

    /// Total number of control points.
    pub fn len(&self) -> usize {
        *self.offsets.last().unwrap()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Control points of this rank.
    pub fn local_len(&self) -> usize {
        self.layout.markers()
    }

    /// The bodies this rank reads as a replicated constraint solve sees them (global control
    /// ids, positions relative to the centre in cells; on one rank, every body). For probing.
    pub fn bodies(&self) -> Vec<BodyMarkers> {
        self.layout
            .rings()
            .iter()
            .map(|r| BodyMarkers {
                range: r.offset..r.offset + r.rel.len(),
                rel: r.rel.clone(),
            })
            .collect()
    }

    /// Body k's control points, if this rank reads the body.
    pub fn control(&self, k: usize) -> Option<&ArcControls> {
        self.controls[k].as_ref()
    }

    /// Arc weight `|X'| Δt` of each control point of body k, cells (a body this rank reads).
    pub fn weights(&self, k: usize) -> Vec<f64> {
        let c = self.control(k).expect("a body this rank reads");
        vec![c.spacing() / self.h; c.len()]
    }

    /// Number of (body, column) slots of this rank's corrections.
    pub(super) fn slot_count(&self) -> usize {
        self.slots.len()
    }

    /// The whole ring of control forces (2 per point) of every body this rank reads, from
    /// this rank's values `local` (2 per control point, the layout's order), with the
    /// interface quantities of each. Collective.
    pub(super) fn rings(&self, comm: &Comm, local: &[f64]) -> Rings {
        assert_eq!(local.len(), 2 * self.local_len());
        let ghost = self.ring_plan.fill(comm, local);
        let mut lambda = Vec::with_capacity(self.read.len());
        let mut q: Vec<[Vec<f64>; NQ]> = vec![Default::default(); self.controls.len()];
        for (k, index) in &self.read {
            let ring: Vec<f64> = index
                .iter()
                .map(|&i| {
                    if i < local.len() {
                        local[i]
                    } else {
                        ghost[i - local.len()]
                    }
                })
                .collect();
            let c = self.controls[*k].as_ref().expect("read body");
            q[*k] = interface_quantities(c, self.h, &ring);
            lambda.push((*k, ring));
        }
        Rings { lambda, q }
    }

    /// Adds `n_m (Σ_l n_l·λ_l)/P` to the boundary velocities `vel` of this rank's control
    /// points (P the perimeter, cells; `rings` of the same λ). A uniform normal force density
    /// only raises the pressure inside and moves nothing (`M n = 0`, exactly also for the
    /// discrete operator); this term makes `∮ F·n ds` part of the system (zero at the
    /// solution, up to the discrete flux defect of the rigid motion), so the constraint
    /// system is not singular.
    pub(super) fn add_normal_mode(&self, rings: &Rings, vel: &mut [f64]) {
        let mut mode = vec![0.0; self.controls.len()];
        for (k, lam) in &rings.lambda {
            let c = self.controls[*k].as_ref().expect("read body");
            let per = c.spacing() / self.h * c.len() as f64;
            mode[*k] = c
                .normal
                .iter()
                .enumerate()
                .map(|(m, n)| n[0] * lam[2 * m] + n[1] * lam[2 * m + 1])
                .sum::<f64>()
                / per;
        }
        for (i, f) in self.fits.iter().enumerate() {
            let n = self.controls[f.body].as_ref().expect("read body").normal[f.index];
            vel[2 * i] += mode[f.body] * n[0];
            vel[2 * i + 1] += mode[f.body] * n[1];
        }
    }

    /// This rank's values (2 per control point) of a vector over every control point.
    pub fn local_of(&self, global: &[f64]) -> Vec<f64> {
        assert_eq!(global.len(), 2 * self.len());
        self.layout
            .marker_ids()
            .flat_map(|id| [global[2 * id], global[2 * id + 1]])
            .collect()
    }

    /// Every control point's values from each rank's `local` ones. Collective; for
    /// verification and probing (its size grows with all control points).
    pub fn global_of(&self, comm: &Comm, local: &[f64]) -> Vec<f64> {
        let tagged: Vec<f64> = self
            .layout
            .marker_ids()
            .zip(local.chunks_exact(2))
            .flat_map(|(id, v)| [id as f64, v[0], v[1]])
            .collect();
        let mut out = vec![0.0; 2 * self.len()];
        for t in comm.all_gather_f64(&tagged).chunks_exact(3) {
            let id = t[0] as usize;
            out[2 * id] = t[1];
            out[2 * id + 1] = t[2];
        }
        out
    }
}

/// The whole control-force rings of the bodies a rank reads and their interface quantities
/// (`q[k]` empty for the bodies it does not read).
pub(super) struct Rings {
    pub lambda: Vec<(usize, Vec<f64>)>,
    pub q: Vec<[Vec<f64>; NQ]>,
}

/// Each read body and the position of every control force of its ring (2 per point) in
/// `[this rank's values | ring ghosts]`.
type ReadRings = Vec<(usize, Vec<usize>)>;

/// Which control forces each read ring takes from other ranks. Collective.
fn ring_plan(comm: &Comm, layout: &MarkerLayout) -> Result<(ReadRings, GhostPlan), HydroError> {
    let me = comm.rank();
    let ids: Vec<usize> = layout.marker_ids().collect();
    let nl = 2 * ids.len();
    let mut needed = Vec::new();
    let mut read = Vec::new();
    let mut local = 0;
    for ring in layout.rings() {
        let mut index = Vec::with_capacity(2 * ring.rel.len());
        for (a, &holder) in ring.ranks.iter().enumerate() {
            if holder == me {
                index.extend([local, local + 1]);
                local += 2;
            } else {
                let id = 2 * (ring.offset + a) as u64;
                index.extend([nl + needed.len(), nl + needed.len() + 1]);
                needed.extend([(id, holder), (id + 1, holder)]);
            }
        }
        read.push((ring.index, index));
    }
    let plan = GhostPlan::new(comm, &needed, |id| {
        let gid = (id / 2) as usize;
        ids.binary_search(&gid)
            .ok()
            .map(|p| 2 * p + (id % 2) as usize)
    })
    .map_err(|id| {
        HydroError::Options(format!(
            "interface coupling: control point {} is owned by no rank",
            id / 2
        ))
    })?;
    Ok((read, plan))
}

/// The slots of a rank's row corrections and the balances they feed.
struct Balances {
    /// The (body, column) slot of every row term, and the slots in ascending order.
    slot: Vec<usize>,
    slots: Vec<(usize, usize)>,
    /// The bodies whose rows this rank corrects.
    balance: Vec<Balance>,
    /// Brings them the other ranks' slots.
    plan: GhostPlan,
}

/// The [`Balances`] of this rank's row terms. Collective.
fn balances(
    comm: &Comm,
    slab: &SlabGrid,
    rows: &[RowTerm],
    columns: &[Vec<usize>],
) -> Result<Balances, HydroError> {
    let nx = slab.grid.nx;
    let own = slab.partition.range(slab.rank);
    let key = |t: &RowTerm| (t.body, t.cell.0.rem_euclid(nx as isize) as usize);
    let mut slots: Vec<(usize, usize)> = rows.iter().map(key).collect();
    slots.sort_unstable();
    slots.dedup();
    let slot: Vec<usize> = rows
        .iter()
        .map(|t| slots.binary_search(&key(t)).expect("slot"))
        .collect();
    let kind = |t: &RowTerm| match t.row {
        Component::U => 0,
        Component::V => 1,
        Component::P => 2,
    };
    // Rows corrected per slot and kind (a row has several crossed terms).
    let mut cells: Vec<[Vec<(isize, isize)>; 3]> = vec![Default::default(); slots.len()];
    for (t, &s) in rows.iter().zip(&slot) {
        let list = &mut cells[s][kind(t)];
        if !list.contains(&t.cell) {
            list.push(t.cell);
        }
    }
    let mut needed = Vec::new();
    let mut balance: Vec<Balance> = Vec::new();
    for (s, &(body, _)) in slots.iter().enumerate() {
        if balance.last().map(|b| b.body) != Some(body) {
            let mut parts = Vec::with_capacity(columns[body].len());
            for &col in &columns[body] {
                if own.contains(&col) {
                    if let Ok(i) = slots.binary_search(&(body, col)) {
                        parts.push(Part::Local(i));
                    }
                } else {
                    let owner = slab.partition.owner(col);
                    let id = 3 * (body * nx + col) as u64;
                    parts.push(Part::Ghost(needed.len() / 3));
                    needed.extend([(id, owner), (id + 1, owner), (id + 2, owner)]);
                }
            }
            balance.push(Balance {
                body,
                cells: Default::default(),
                counts: [0.0; 3],
                parts,
            });
        }
        let b = balance.last_mut().expect("just pushed");
        for (c, list) in cells[s].iter().enumerate() {
            b.cells[c].extend_from_slice(list);
        }
    }
    let zero = 3 * slots.len();
    let plan = GhostPlan::new(comm, &needed, |id| {
        let (cell, c) = ((id / 3) as usize, (id % 3) as usize);
        let (body, col) = (cell / nx, cell % nx);
        own.contains(&col).then(|| {
            slots
                .binary_search(&(body, col))
                .map_or(zero, |i| 3 * i + c)
        })
    })
    .map_err(|id| {
        HydroError::Options(format!(
            "interface coupling: column {} of particle {} is owned by no rank",
            (id / 3) as usize % nx,
            (id / 3) as usize / nx
        ))
    })?;
    // Rows corrected on every rank, per body and kind: the same ordered sums of counts.
    let mut local_counts: Vec<f64> = cells
        .iter()
        .flat_map(|c| c.each_ref().map(|l| l.len() as f64))
        .collect();
    local_counts.push(0.0);
    let ghost = plan.fill(comm, &local_counts);
    for b in &mut balance {
        let s = b.sums(&local_counts, &ghost);
        b.counts = s.map(|v| v.max(1.0));
    }
    Ok(Balances {
        slot,
        slots,
        balance,
        plan,
    })
}
