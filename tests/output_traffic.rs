//! No output gathers a field: the bytes each rank sends while writing a checkpoint, reading it
//! back by slab and drawing a picture with equipotentials (`examples/output_traffic`), on
//! 2 and 3 ranks, stay below bounds set by the picture and the checksum chunks, well below
//! what one all-gathered field costs. The picture is the 1-rank one, byte for byte.
//!
//! `cargo build --release --example output_traffic && cargo test --release --test output_traffic`

use depsim::io::checkpoint::CHUNK;
use testing::Bounded;

use std::collections::BTreeMap;
use std::path::Path;

const NX: usize = 2048;
const NY: usize = 1024;
/// Equipotential levels the example draws.
const LEVELS: usize = 24;
/// Grid arrays in the checkpoint.
const ARRAYS: usize = 2;

/// Per rank: (columns, checkpoint write, checkpoint read, picture) bytes sent.
fn run(ranks: usize, dir: &Path) -> BTreeMap<usize, [u64; 4]> {
    let out = testing::mpirun(ranks, &testing::example("output_traffic"))
        .arg(dir)
        .args(["--cells", &NX.to_string(), &NY.to_string()])
        .bounded_output()
        .unwrap_or_else(|e| panic!("cannot start mpirun (install OpenMPI): {e}"));
    assert!(
        out.status.success(),
        "{ranks} ranks: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let mut rows = BTreeMap::new();
    for line in text.lines().filter(|l| l.starts_with("rank ")) {
        let w: Vec<&str> = line.split_whitespace().collect();
        let n = |k: usize| w[k].parse::<u64>().unwrap();
        rows.insert(n(1) as usize, [n(3), n(5), n(7), n(9)]);
    }
    assert_eq!(rows.len(), ranks, "one line per rank: {text}");
    rows
}

/// The header length of the checkpoint the example wrote (preamble bytes 24..32).
fn header_len(dir: &Path) -> u64 {
    let bytes = std::fs::read(dir.join("checkpoint_00000007.bin")).unwrap();
    u64::from_le_bytes(bytes[24..32].try_into().unwrap())
}

#[test]
fn outputs_send_no_field() {
    // The map: 640 pixels high, as wide as the domain's 2:1 aspect (io::raster::MapFrame).
    let (h, w) = (640u64, 1280u64);
    let base = std::env::temp_dir().join(format!("depsim-traffic-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    let one = base.join("1");
    run(1, &one);
    let picture = std::fs::read(one.join("picture.png")).unwrap();
    let chunks = ARRAYS as u64 * (NX * NY).div_ceil(CHUNK) as u64;
    for ranks in [2usize, 3] {
        let dir = base.join(ranks.to_string());
        let rows = run(ranks, &dir);
        let header = header_len(&dir);
        for (&rank, &[cols, write, read, pic]) in &rows {
            let others = ranks as u64 - 1;
            // One all-gathered field: this rank's slab to every other rank.
            let gather = 8 * cols * NY as u64 * others;
            // Writing: the chunk sums (one u64 each) reduced, and a few agreed verdicts.
            let write_bound = 8 * chunks + 256;
            // Reading: rank 0 broadcasts the header; every rank agrees on its verdicts.
            let read_bound = if rank == 0 { header * others } else { 0 } + 256;
            // Picture: this rank's pixel columns (at most w · cols / nx + 1, 3 bytes a
            // pixel), and per level the segments of a level line, a graph over y, through a
            // slab of `cols` columns (at most ny − 1 + cols squares, 4 values each), plus
            // its first column to the left neighbour and the extremes.
            let pixels = 3 * h * (w * cols / NX as u64 + 1);
            let contours = LEVELS as u64 * (32 * (NY as u64 + cols) + 8);
            let pic_bound = pixels + contours + 8 * NY as u64 + 256;
            for (what, got, bound) in [
                ("checkpoint write", write, write_bound),
                ("checkpoint read", read, read_bound),
                ("picture", pic, pic_bound),
            ] {
                assert!(
                    2 * bound < gather,
                    "{what}: the bound {bound} does not tell a gathered field ({gather} B)"
                );
                assert!(
                    got <= bound,
                    "{ranks} ranks, rank {rank}: {what} sent {got} bytes, more than {bound}"
                );
            }
        }
        assert!(
            std::fs::read(dir.join("picture.png")).unwrap() == picture,
            "the picture on {ranks} ranks differs from the 1-rank one"
        );
    }
    let _ = std::fs::remove_dir_all(&base);
}
