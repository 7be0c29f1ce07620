//! Contiguous slab partition of `n` columns over `p` ranks (uneven splits allowed).
//!
//! The first `n % p` ranks own one column more than the others, so widths differ by at most 1.

use crate::DecompositionError;
use std::ops::Range;

#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Partition {
    /// `starts[r]..starts[r + 1]` are the columns of rank `r`; `starts[p] = n`.
    starts: Vec<usize>,
}

impl Partition {
    /// Splits `columns` over `ranks`, each rank getting at least `min_width` columns.
    pub fn new(columns: usize, ranks: usize, min_width: usize) -> Result<Self, DecompositionError> {
        let min_width = min_width.max(1);
        if ranks == 0 || columns < ranks * min_width {
            return Err(DecompositionError::TooManyRanks {
                ranks,
                columns,
                min_width,
            });
        }
        let (base, extra) = (columns / ranks, columns % ranks);
        let mut starts = Vec::with_capacity(ranks + 1);
        let mut s = 0;
        for r in 0..ranks {
            starts.push(s);
            s += base + usize::from(r < extra);
        }
        starts.push(s);
        Ok(Self { starts })
    }

    /// Builds a partition from explicit slab starts (`starts[0] = 0`, increasing, last = n).
    pub fn from_starts(starts: Vec<usize>) -> Self {
        assert!(starts.len() >= 2 && starts[0] == 0);
        assert!(
            starts.windows(2).all(|w| w[0] < w[1]),
            "slabs must be non-empty"
        );
        Self { starts }
    }

    pub fn ranks(&self) -> usize {
        self.starts.len() - 1
    }

    pub fn columns(&self) -> usize {
        *self.starts.last().unwrap()
    }

    /// Columns owned by `rank`.
    pub fn range(&self, rank: usize) -> Range<usize> {
        self.starts[rank]..self.starts[rank + 1]
    }

    /// Rank owning column `col` (`col < columns`).
    pub fn owner(&self, col: usize) -> usize {
        debug_assert!(col < self.columns());
        self.starts.partition_point(|&s| s <= col) - 1
    }

    /// The slab starts, `ranks + 1` entries.
    pub fn starts(&self) -> &[usize] {
        &self.starts
    }

    /// The smallest slab width.
    pub fn min_width(&self) -> usize {
        self.starts.windows(2).map(|w| w[1] - w[0]).min().unwrap()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uneven_split_covers_all_columns_once() {
        for n in 1..40 {
            for p in 1..=n.min(7) {
                let part = Partition::new(n, p, 1).unwrap();
                let mut seen = vec![0; n];
                for r in 0..p {
                    for c in part.range(r) {
                        seen[c] += 1;
                        assert_eq!(part.owner(c), r);
                    }
                }
                assert!(seen.iter().all(|&k| k == 1));
                let widths: Vec<_> = (0..p).map(|r| part.range(r).len()).collect();
                assert!(widths.iter().max().unwrap() - widths.iter().min().unwrap() <= 1);
            }
        }
    }

    #[test]
    fn too_many_ranks_is_an_error() {
        assert!(Partition::new(4, 5, 1).is_err());
        assert!(Partition::new(8, 3, 3).is_err());
        assert!(Partition::new(9, 3, 3).is_ok());
        let msg = Partition::new(4, 5, 1).unwrap_err().to_string();
        assert!(
            msg.contains("5 ranks") && msg.contains("4 grid columns"),
            "{msg}"
        );
    }
}
