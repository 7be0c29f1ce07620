//! Self-check of the decomposition layer on however many ranks it is started with.
//!
//! Prints `FAIL ...` lines for any broken property and exits non-zero; prints `sum ...` lines
//! with the bits of deterministic reductions so that runs on different rank counts can be
//! compared by the caller (`tests/mpi.rs`).

use decomposition::{Environment, Field, Layout, Partition, PointSet, SharedFile, Side, Stagger};
use std::sync::Arc;

/// A value that identifies its global point, so a ghost shows where it was copied from.
fn tag(i: usize, j: isize) -> f64 {
    (i * 1000) as f64 + j as f64
}

fn main() {
    let env = Environment::init().expect("MPI");
    let comm = env.comm();
    let (nx, ny, g) = (23, 7, 3);
    let part = Partition::new(nx, comm.size(), g).expect("partition");
    let mut failures = Vec::new();

    for stagger in [Stagger::Cell, Stagger::FaceX, Stagger::FaceY] {
        for periodic in [false, true] {
            let layout =
                Arc::new(Layout::new(&part, comm.rank(), ny, stagger, g, periodic).unwrap());
            let (gnx, gny) = (layout.nx as isize, layout.ny as isize);
            // Halo fill: every ghost equals the owner's value at the (wrapped) global index.
            let mut f = Field::zeros(layout.clone());
            for i in f.owned_x() {
                for j in -(g as isize)..gny + g as isize {
                    f[(i as isize, j)] = tag(i, j);
                }
            }
            f.fill_halo(comm);
            for i in f.stored_x() {
                if f.owned_x().contains(&(i as usize)) {
                    continue;
                }
                let outside = i < 0 || i >= gnx;
                for j in -(g as isize)..gny + g as isize {
                    let want = if !outside {
                        tag(i as usize, j)
                    } else if periodic {
                        tag(i.rem_euclid(gnx) as usize, j)
                    } else {
                        0.0 // physical side: untouched
                    };
                    if f[(i, j)] != want {
                        failures.push(format!(
                            "halo {stagger:?} periodic={periodic} ({i},{j}) = {} want {want}",
                            f[(i, j)]
                        ));
                    }
                }
            }
            // Reverse exchange: ghost contributions land on their owners; integer values make
            // the sums exact, so conservation is checked exactly.
            let mut f = Field::zeros(layout.clone());
            for i in f.stored_x() {
                for j in 0..gny {
                    f[(i, j)] = ((i + 7).rem_euclid(5) + j) as f64;
                }
            }
            let lost_to_walls = |f: &Field| -> f64 {
                f.stored_x()
                    .filter(|&i| i < 0 || i >= gnx)
                    .filter(|_| !periodic)
                    .map(|i| (0..gny).map(|j| f[(i, j)]).sum::<f64>())
                    .sum()
            };
            let stored: f64 = f
                .stored_x()
                .map(|i| (0..gny).map(|j| f[(i, j)]).sum::<f64>())
                .sum();
            let before = comm.ordered_sum(&[stored - lost_to_walls(&f)]);
            f.accumulate_halo(comm);
            let owned = comm.ordered_sum(&f.column_sums(|v, _, _| v));
            if owned != before {
                failures.push(format!(
                    "accumulate {stagger:?} periodic={periodic}: owned sum {owned} != {before}"
                ));
            }
            let ghosts_left: f64 = f
                .stored_x()
                .filter(|&i| !f.owned_x().contains(&(i as usize)))
                .filter(|&i| {
                    let interior = i >= 0 && i < gnx;
                    interior || periodic
                })
                .map(|i| (0..gny).map(|j| f[(i, j)].abs()).sum::<f64>())
                .sum();
            if ghosts_left != 0.0 {
                failures.push(format!(
                    "accumulate {stagger:?} periodic={periodic}: ghosts not zeroed"
                ));
            }
            let sides_ok = match (periodic, comm.size()) {
                (false, _) => (comm.rank() == 0) == (layout.left == Side::Physical),
                (true, 1) => layout.left == Side::Periodic && layout.right == Side::Periodic,
                (true, _) => {
                    matches!(layout.left, Side::Neighbour(_))
                        && matches!(layout.right, Side::Neighbour(_))
                }
            };
            if !sides_ok {
                failures.push(format!(
                    "sides {stagger:?} periodic={periodic}: {:?} {:?}",
                    layout.left, layout.right
                ));
            }
        }
    }

    // Gather: the global x-major array is the same on every rank count.
    let layout = Arc::new(Layout::new(&part, comm.rank(), ny, Stagger::Cell, g, false).unwrap());
    let f = Field::from_fn(layout.clone(), |i, j| {
        ((i * 31 + j * 17) % 11) as f64 * 0.1 + (i as f64).sin()
    });
    let global = f.gather_global(comm);
    let expect: Vec<f64> = (0..nx)
        .flat_map(|i| {
            (0..ny).map(move |j| ((i * 31 + j * 17) % 11) as f64 * 0.1 + (i as f64).sin())
        })
        .collect();
    if global != expect {
        failures.push("gather_global differs from the analytic array".into());
    }
    let mut back = Field::zeros(layout.clone());
    back.set_owned_from_global(&global);
    if back.owned_values() != f.owned_values() {
        failures.push("set_owned_from_global does not invert gather_global".into());
    }

    // Personalised exchange: rank r sends r + s + 1 values `1000 r + s + i/8` to rank s; the
    // swapping form receives what the copying one does.
    let (me, p) = (comm.rank(), comm.size());
    let send_counts: Vec<usize> = (0..p).map(|s| me + s + 1).collect();
    let recv_counts: Vec<usize> = (0..p).map(|r| r + me + 1).collect();
    let mut send: Vec<f64> = (0..p)
        .flat_map(|s| (0..me + s + 1).map(move |i| (1000 * me + s) as f64 + i as f64 / 8.0))
        .collect();
    let copied = comm.all_to_all_f64(&send, &send_counts, &recv_counts);
    let expect: Vec<f64> = (0..p)
        .flat_map(|r| (0..r + me + 1).map(move |i| (1000 * r + me) as f64 + i as f64 / 8.0))
        .collect();
    let mut swapped = vec![-1.0; 3];
    comm.all_to_all_f64_swap(&mut send, &send_counts, &recv_counts, &mut swapped);
    if copied != expect || swapped != expect {
        failures.push(format!(
            "all_to_all: copied {copied:?}, swapped {swapped:?}, want {expect:?}"
        ));
    }

    // Deterministic reductions: sums of values spanning many magnitudes (order-sensitive).
    let noisy = Field::from_fn(layout.clone(), |i, j| {
        ((i * 7 + j * 3) as f64).sin() * 10f64.powi(((i + j) % 9) as i32 - 4)
    });
    let sum = comm.ordered_sum(&noisy.column_sums(|v, _, _| v));
    let dot = comm.ordered_sum(&noisy.column_sums(|v, i, j| v * (i as f64 + 0.5 * j as f64)));
    // Exact sums: every value on its own (no per-column parts), summed in whatever order
    // the slab holds them, must still give the same bits on any rank count; and they must
    // equal a single rank's exact sum of the gathered values.
    let owned = noisy.owned_values();
    let exact = comm.exact_sum(&owned);
    let pairs: Vec<f64> = owned.iter().rev().flat_map(|&v| [v, -2.0 * v]).collect();
    let exact2 = comm.exact_sums(&pairs, 2);
    let mut single = decomposition::ExactSum::new();
    single.add_all(&comm.all_gather_f64(&owned));
    if exact.to_bits() != single.value().to_bits() || exact2[0].to_bits() != exact.to_bits() {
        failures.push(format!(
            "exact sums disagree: {exact} {} {}",
            single.value(),
            exact2[0]
        ));
    }
    if exact2[1].to_bits() != (-2.0 * exact).to_bits() {
        failures.push(format!(
            "exact sum of −2v: {} != {}",
            exact2[1],
            -2.0 * exact
        ));
    }
    let local_max = noisy.owned_values().into_iter().fold(f64::MIN, f64::max);
    let max = comm.max(local_max);
    let keys: Vec<u64> = f.owned_x().map(|i| (nx - i) as u64).collect();
    let bins: Vec<usize> = f.owned_x().map(|i| i % 3).collect();
    let vals: Vec<f64> = f
        .owned_x()
        .flat_map(|i| [(i as f64).cos() * 1e3, 1.0 / (1.0 + i as f64)])
        .collect();
    // Each bin summed on its owner in key order (keys descend with the column here).
    let owners: Vec<usize> = (0..3).map(|b| (b + 1) % comm.size()).collect();
    let keyed = comm.owner_sums(&keys, &bins, &vals, 2, &owners);
    let mut order: Vec<usize> = (0..nx).collect();
    order.sort_by_key(|&i| nx - i);
    let mut expected = [0.0f64; 6];
    for i in order {
        expected[2 * (i % 3)] += (i as f64).cos() * 1e3;
        expected[2 * (i % 3) + 1] += 1.0 / (1.0 + i as f64);
    }
    if keyed
        .iter()
        .zip(&expected)
        .any(|(a, b)| a.to_bits() != b.to_bits())
    {
        failures.push(format!(
            "owner sums {keyed:?} != {expected:?} (key order on one rank)"
        ));
    }

    // Ghost copies: each rank reads the value of the column left and right of its slab
    // (wrapping) from their owners.
    let own = part.range(comm.rank());
    let needed: Vec<(u64, usize)> = [(own.start + nx - 1) % nx, own.end % nx]
        .into_iter()
        .filter(|c| !own.contains(c))
        .map(|c| (c as u64, part.owner(c)))
        .collect();
    let owned_values: Vec<f64> = own.clone().map(|i| (i as f64).sin()).collect();
    match decomposition::GhostPlan::new(comm, &needed, |id| {
        own.contains(&(id as usize))
            .then(|| id as usize - own.start)
    }) {
        Ok(plan) => {
            let got = plan.fill(comm, &owned_values);
            for ((c, _), v) in needed.iter().zip(&got) {
                if v.to_bits() != (*c as f64).sin().to_bits() {
                    failures.push(format!("ghost of column {c}: {v}"));
                }
            }
        }
        Err(id) => failures.push(format!("ghost plan: id {id} has no owner")),
    }

    // Migration: points spread over the domain move right by up to one slab and wrap.
    let h = 1.0 / nx as f64;
    let min_width = (0..comm.size()).map(|r| part.range(r).len()).min().unwrap();
    let mut pts = PointSet::new(1);
    let n_points = 200u64;
    // Pushed in descending id order: migration must leave them sorted on any rank count.
    for id in (0..n_points).rev() {
        let x = (id as f64 + 0.5) / n_points as f64;
        let col = (x / h).floor() as usize;
        if part.owner(col) == comm.rank() {
            pts.push(id, x, 0.3, &[id as f64 * 2.0]);
        }
    }
    for k in 0..pts.len() {
        let shift = ((pts.ids[k] % 5) as f64 / 5.0) * (min_width as f64 * h) * 0.99;
        // Past x = 1 on purpose: migration wraps periodic positions.
        pts.pos[2 * k] += shift;
    }
    let cells = Arc::new(Layout::new(&part, comm.rank(), ny, Stagger::Cell, g, true).unwrap());
    if let Err(e) = pts.migrate(comm, &cells, h) {
        failures.push(format!("migrate: {e}"));
    }
    for k in 0..pts.len() {
        if !(0.0..1.0).contains(&pts.pos[2 * k]) {
            failures.push(format!(
                "point {} not wrapped: x = {}",
                pts.ids[k],
                pts.pos[2 * k]
            ));
        }
        let col = (pts.pos[2 * k] / h).floor() as usize;
        if part.owner(col.min(nx - 1)) != comm.rank() {
            failures.push(format!(
                "point {} at x={} on the wrong rank",
                pts.ids[k],
                pts.pos[2 * k]
            ));
        }
        if pts.data[k] != pts.ids[k] as f64 * 2.0 {
            failures.push(format!("point {} lost its payload", pts.ids[k]));
        }
    }
    if !pts.ids.windows(2).all(|w| w[0] < w[1]) {
        failures.push("points not sorted by id".into());
    }
    let mut all_ids = comm.all_gather_u64(&pts.ids);
    all_ids.sort_unstable();
    if all_ids != (0..n_points).collect::<Vec<_>>() {
        failures.push(format!(
            "migration lost or duplicated points: {} ids",
            all_ids.len()
        ));
    }
    // A point that jumps across several slabs is an error on every rank, not a hang.
    if comm.size() >= 4 {
        let mut far = PointSet::new(0);
        if comm.rank() == 0 {
            far.push(999, 0.5 + 0.5 * h, 0.0, &[]);
        }
        if far.migrate(comm, &cells, h).is_ok() {
            failures.push("a point moving two slabs was accepted".into());
        }
    }

    // Broadcasts, the empty one included (some MPI builds refuse zero-length messages).
    for text in [&b""[..], &b"scene text"[..]] {
        let mine = if comm.is_root() {
            text.to_vec()
        } else {
            b"other".to_vec()
        };
        if comm.broadcast_bytes(0, &mine) != text {
            failures.push(format!("broadcast of {} bytes", text.len()));
        }
    }

    // Agreement with a reason: the lowest failing rank's message reaches every rank.
    let last = comm.size() - 1;
    let local = if comm.rank() == last {
        Err("disk full".to_string())
    } else {
        Ok(comm.rank())
    };
    let want = if comm.rank() == last {
        Err("disk full".to_string())
    } else {
        Err(format!("rank {last}: disk full"))
    };
    if comm.agree_reason(local) != want {
        failures.push("agree_reason did not pass the failing rank's message".into());
    }
    if comm.agree_reason(Ok::<usize, String>(comm.rank())) != Ok(comm.rank()) {
        failures.push("agree_reason failed where no rank did".into());
    }
    // Wrapping sums: exact modulo 2^64, whatever the order.
    let r = comm.rank() as u64;
    let sums = comm.wrapping_sums(&[u64::MAX - r, r + 1]);
    let p = comm.size() as u64;
    let want = [
        (0..p).fold(0u64, |s, q| s.wrapping_add(u64::MAX - q)),
        p * (p + 1) / 2,
    ];
    if sums != want {
        failures.push(format!("wrapping sums {sums:?}, want {want:?}"));
    }
    // Owned values set from a slab's own values read back the same.
    let layout = Arc::new(Layout::new(&part, comm.rank(), ny, Stagger::FaceX, g, false).unwrap());
    let mut f = Field::zeros(layout.clone());
    for i in f.owned_x() {
        for j in 0..ny as isize {
            f[(i as isize, j)] = tag(i, j);
        }
    }
    let mut back = Field::zeros(layout.clone());
    back.set_owned_values(&f.owned_values());
    if back.owned_values() != f.owned_values() {
        failures.push("set_owned_values did not restore the owned values".into());
    }
    // A shared file: every rank writes its slab of a global array in one collective call,
    // rank 0 a trailer; every rank reads back any range; reads past the end fail.
    let stamp = comm.broadcast_bytes(0, std::process::id().to_string().as_bytes());
    let name = format!("decomp-check-{}.bin", String::from_utf8_lossy(&stamp));
    let path = std::env::temp_dir().join(name);
    let global: Vec<u8> = (0..layout.nx * ny)
        .flat_map(|k| (k as u64).to_le_bytes())
        .collect();
    let x0 = layout.owned_x().start;
    let mine = &global[8 * x0 * ny..8 * layout.owned_x().end * ny];
    let trailer = b"trailer";
    let size = (global.len() + trailer.len()) as u64;
    match SharedFile::create(comm, &path) {
        Ok(file) => {
            let mut r = file.write_at_all(8 * (x0 * ny) as u64, mine);
            if comm.is_root() {
                r = r.and(file.write_at(global.len() as u64, trailer));
            }
            let r = r
                .and(file.set_size(size))
                .and(file.sync())
                .and(file.close());
            if let Err(e) = r {
                failures.push(format!("writing a shared file: {e}"));
            }
        }
        Err(e) => failures.push(format!("creating a shared file: {e}")),
    }
    comm.barrier();
    match SharedFile::open(comm, &path) {
        Ok(file) => {
            let mut all = vec![0u8; size as usize];
            let whole = file.read_at(0, &mut all);
            if whole.is_err()
                || all[..global.len()] != global[..]
                || &all[global.len()..] != trailer
            {
                failures.push(format!("a shared file read back wrong: {whole:?}"));
            }
            if file.size().ok() != Some(size) {
                failures.push(format!("shared file size {:?}, want {size}", file.size()));
            }
            let mut past = vec![0u8; 16];
            if file.read_at(size - 8, &mut past).is_ok() {
                failures.push("a read past the end of a shared file succeeded".into());
            }
            if let Err(e) = file.close() {
                failures.push(format!("closing a shared file: {e}"));
            }
        }
        Err(e) => failures.push(format!("opening a shared file: {e}")),
    }
    comm.barrier();
    if comm.is_root() {
        let _ = std::fs::remove_file(&path);
    }
    let missing = SharedFile::open(comm, &path.with_extension("missing")).map(|f| f.close());
    if missing.is_ok() {
        failures.push("opening a missing shared file succeeded".into());
    }

    // Gather onto one rank: rank r holds r + 1 values tagged by (r, k); the
    // last rank is the root (not rank 0), and only the non-root parts count as sent.
    let (me, p) = (comm.rank(), comm.size());
    let root = p - 1;
    let part: Vec<f64> = (0..=me).map(|k| tag(me, k as isize)).collect();
    let before = comm.times();
    let all = comm.gather_f64_to(root, &part);
    let sent = comm.times().since(&before).bytes_sent;
    let want: Vec<f64> = (0..p)
        .flat_map(|r| (0..=r).map(move |k| tag(r, k as isize)))
        .collect();
    let want_sent = if me == root || p == 1 {
        0
    } else {
        8 * part.len() as u64
    };
    if (me == root && all != want) || (me != root && !all.is_empty()) || sent != want_sent {
        failures.push(format!("gather to {root}: {all:?}, {sent} bytes sent"));
    }
    // Scatter from the last rank: rank r receives r + 2 values, overlapping blocks of one
    // sequence (as windows of a field with ghosts).
    let (blocks, counts): (Vec<f64>, Vec<usize>) = if me == root {
        (
            (0..p)
                .flat_map(|r| (r..2 * r + 2).map(|k| k as f64))
                .collect(),
            (0..p).map(|r| r + 2).collect(),
        )
    } else {
        (Vec::new(), Vec::new())
    };
    let before = comm.times();
    let mine = comm.scatter_f64_from(root, &blocks, &counts);
    let sent = comm.times().since(&before).bytes_sent;
    let want: Vec<f64> = (me..2 * me + 2).map(|k| k as f64).collect();
    let want_sent = if me == root && p > 1 {
        8 * (0..p)
            .filter(|&r| r != root)
            .map(|r| r as u64 + 2)
            .sum::<u64>()
    } else {
        0
    };
    if mine != want || sent != want_sent {
        failures.push(format!("scatter from {root}: {mine:?}, {sent} bytes sent"));
    }
    let bytes = comm.gather_bytes_to(0, &[me as u8; 3]);
    let want: Vec<u8> = (0..p).flat_map(|r| [r as u8; 3]).collect();
    if (me == 0 && bytes != want) || (me != 0 && !bytes.is_empty()) {
        failures.push(format!("byte gather to 0: {bytes:?}"));
    }

    // Communication timers: every timed call counts, time only grows, reset zeroes.
    let before = comm.times();
    let _ = comm.max(1.0);
    let _ = comm.min(1.0);
    let after = comm.times();
    let d = after.since(&before);
    let want_bytes = if comm.size() > 1 { 16 } else { 0 };
    if d.bytes_sent != want_bytes {
        failures.push(format!(
            "two 8-byte reductions counted {} bytes",
            d.bytes_sent
        ));
    }
    if d.calls != 2 || d.collective < 0.0 || d.halo != 0.0 || d.all_to_all != 0.0 {
        failures.push(format!("two collectives timed as {d:?}"));
    }
    if !(after.total() >= before.total() && after.halo > 0.0 && after.collective > 0.0) {
        failures.push(format!("accumulated times {after:?}"));
    }
    comm.reset_times();
    if comm.times() != decomposition::CommTimes::default() {
        failures.push("reset_times left time behind".into());
    }

    let failed = comm.any(!failures.is_empty());
    for f in &failures {
        println!("FAIL rank {}: {f}", comm.rank());
    }
    if comm.is_root() {
        println!("sum {:016x}", sum.to_bits());
        println!("dot {:016x}", dot.to_bits());
        println!("max {:016x}", max.to_bits());
        println!("exact {:016x}", exact.to_bits());
        let bits: Vec<String> = keyed
            .iter()
            .map(|v| format!("{:016x}", v.to_bits()))
            .collect();
        println!("keyed {}", bits.join(" "));
    }
    drop(env);
    std::process::exit(i32::from(failed));
}
