//! Checksums of a checkpoint: FNV-1a over the preamble and the header, and for the arrays a
//! sum of keyed terms per fixed-size chunk that composes over any split of the indices.
//!
//! ```text
//!   chunk c of an array = values i ∈ [c·C, (c+1)·C)            C = CHUNK values (32 KiB)
//!   sum(c) = Σ_{i in chunk c} t(i, bits(v_i))   (mod 2⁶⁴)
//!   t(i, b) = fmix(b ⊕ fmix(i + K))            fmix: MurmurHash3's 64-bit finaliser
//! ```
//!
//! `fmix` is a bijection of 64-bit words (xor-shifts and odd multiplications), so for fixed
//! `i` so is `b ↦ t(i, b)`: any change of one value, in any of its bits, changes its term and
//! so the chunk's sum. Several changed values cancel only by chance, with probability about
//! 2⁻⁶⁴ (the terms behave as independent random words; this is the additive multiset hash
//! AdHASH of Bellare & Micciancio, 1997, keyed by position). Keying the term by the global
//! index `i` makes a value moved to another place count as changed.
//!
//! Because the sum is a plain wrapping sum, each rank adds the terms of the values it holds,
//! whatever columns its slab covers, and the partial sums of all ranks add up to the chunk's
//! sum ([`decomposition::Comm::wrapping_sums`]): the writer's chunking does not depend on the
//! rank count, and a reader on any rank count verifies whole chunks it reads.
//!
//! FNV-1a (h ← (h ⊕ byte) · p) over a byte string changes its result for any change of one
//! byte: each step is a bijection of the state for a fixed byte and of the byte for a fixed
//! state.

/// Values per checksum chunk.
pub const CHUNK: usize = 4096;

const KEY: u64 = 0x9e37_79b9_7f4a_7c15;

/// MurmurHash3's finaliser: a bijection that mixes every input bit into every output bit.
#[inline]
fn fmix(mut k: u64) -> u64 {
    k ^= k >> 33;
    k = k.wrapping_mul(0xff51_afd7_ed55_8ccd);
    k ^= k >> 33;
    k = k.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    k ^ (k >> 33)
}

/// The term of value `bits` at global index `index`.
#[inline]
fn term(index: usize, bits: u64) -> u64 {
    fmix(bits ^ fmix((index as u64).wrapping_add(KEY)))
}

/// Number of chunks of an array of `len` values.
pub fn chunks(len: usize) -> usize {
    len.div_ceil(CHUNK)
}

/// Adds the terms of `values`, global indices `first..`, to the per-chunk sums `sums` (one
/// entry per chunk of the whole array).
pub fn add_terms(sums: &mut [u64], first: usize, values: &[f64]) {
    for (k, v) in values.iter().enumerate() {
        let i = first + k;
        let s = &mut sums[i / CHUNK];
        *s = s.wrapping_add(term(i, v.to_bits()));
    }
}

/// The sum of one whole chunk whose first value has global index `first`.
pub fn chunk_sum(first: usize, values: &[f64]) -> u64 {
    values.iter().enumerate().fold(0u64, |s, (k, v)| {
        s.wrapping_add(term(first + k, v.to_bits()))
    })
}

/// FNV-1a, 64 bits.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values(n: usize) -> Vec<f64> {
        (0..n).map(|i| (i as f64 * 0.37).sin() * 1e-3).collect()
    }

    /// Any split of the indices (as slabs on any rank count give) sums to the same chunk
    /// checksums as the whole.
    #[test]
    fn sums_compose_over_any_split() {
        let v = values(3 * CHUNK + 123);
        let mut whole = vec![0; chunks(v.len())];
        add_terms(&mut whole, 0, &v);
        for c in 0..whole.len() {
            let hi = ((c + 1) * CHUNK).min(v.len());
            assert_eq!(whole[c], chunk_sum(c * CHUNK, &v[c * CHUNK..hi]));
        }
        for cuts in [
            vec![1],
            vec![CHUNK - 1, CHUNK + 7],
            vec![5, 900, 2 * CHUNK, 3 * CHUNK],
        ] {
            let mut parts = vec![vec![0u64; whole.len()]; cuts.len() + 1];
            let mut bounds = vec![0];
            bounds.extend(&cuts);
            bounds.push(v.len());
            for (p, w) in bounds.windows(2).enumerate() {
                add_terms(&mut parts[p], w[0], &v[w[0]..w[1]]);
            }
            let total: Vec<u64> = (0..whole.len())
                .map(|c| parts.iter().fold(0u64, |s, p| s.wrapping_add(p[c])))
                .collect();
            assert_eq!(total, whole, "cuts {cuts:?}");
        }
    }

    /// Every single-bit flip of every value of a chunk changes its sum, and so does moving a
    /// value (two values swapped).
    #[test]
    fn every_single_bit_flip_and_a_swap_is_seen() {
        let v = values(CHUNK);
        let sum = chunk_sum(0, &v);
        for i in (0..CHUNK).step_by(97) {
            for bit in 0..64 {
                let mut w = v.clone();
                w[i] = f64::from_bits(w[i].to_bits() ^ (1 << bit));
                assert_ne!(chunk_sum(0, &w), sum, "value {i}, bit {bit}");
            }
        }
        let mut w = v.clone();
        w.swap(10, 11);
        assert_ne!(chunk_sum(0, &w), sum);
        // The same values at other indices: another sum.
        assert_ne!(chunk_sum(CHUNK, &v), sum);
    }

    #[test]
    fn fnv_sees_every_byte_change() {
        let text = b"{\"time\": 0.25, \"scene\": \"[domain]\"}";
        let h = fnv1a(text);
        for i in 0..text.len() {
            for bit in 0..8 {
                let mut t = text.to_vec();
                t[i] ^= 1 << bit;
                assert_ne!(fnv1a(&t), h);
            }
        }
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        // The published FNV-1a 64 test vector ("a").
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
