//! Sets of angle intervals: the rotation angles α (eq. 22) whose candidate
//! velocity lies inside a VO. Fixed capacity, no allocation; the union of
//! several obstacles' sets is again an [`ArcSet`].

/// Most disjoint intervals an [`ArcSet`] holds. One cone gives at most two
/// inside `[−α_max, α_max]`; the rest leaves room for unions.
pub const ARC_CAPACITY: usize = 8;

/// A sorted set of disjoint closed intervals `[lo, hi]` of α, rad.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct ArcSet {
    arcs: [(f64, f64); ARC_CAPACITY],
    len: usize,
}

impl ArcSet {
    /// The empty set.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            arcs: [(0.0, 0.0); ARC_CAPACITY],
            len: 0,
        }
    }

    /// The intervals, ascending.
    #[must_use]
    pub fn as_slice(&self) -> &[(f64, f64)] {
        &self.arcs[..self.len]
    }

    /// No intervals.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds `[lo, hi]`, merging it with any interval it touches. If the set
    /// is full, the new interval is merged into its nearest neighbour (the
    /// set then over-approximates, which is the safe side for obstacles).
    pub fn insert(&mut self, lo: f64, hi: f64) {
        if !(lo <= hi) {
            return;
        }
        let (mut lo, mut hi) = (lo, hi);
        let mut out = [(0.0, 0.0); ARC_CAPACITY + 1];
        let mut n = 0;
        let mut placed = false;
        for &(a, b) in self.as_slice() {
            if b < lo {
                out[n] = (a, b);
                n += 1;
            } else if a > hi {
                if !placed {
                    out[n] = (lo, hi);
                    n += 1;
                    placed = true;
                }
                out[n] = (a, b);
                n += 1;
            } else {
                lo = lo.min(a);
                hi = hi.max(b);
            }
        }
        if !placed {
            out[n] = (lo, hi);
            n += 1;
        }
        while n > ARC_CAPACITY {
            // Merge the closest pair.
            let mut best = 0;
            for i in 1..n - 1 {
                if out[i + 1].0 - out[i].1 < out[best + 1].0 - out[best].1 {
                    best = i;
                }
            }
            out[best].1 = out[best + 1].1;
            out.copy_within(best + 2..n, best + 1);
            n -= 1;
        }
        self.arcs[..n].copy_from_slice(&out[..n]);
        self.len = n;
    }

    /// The union with another set.
    pub fn union_with(&mut self, other: &ArcSet) {
        for &(a, b) in other.as_slice() {
            self.insert(a, b);
        }
    }

    /// The interval containing `alpha`, if any.
    #[must_use]
    pub fn containing(&self, alpha: f64) -> Option<(f64, f64)> {
        self.as_slice()
            .iter()
            .copied()
            .find(|&(a, b)| a <= alpha && alpha <= b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn insert_merges_overlaps_and_keeps_order() {
        let mut s = ArcSet::new();
        s.insert(0.5, 0.7);
        s.insert(-1.0, -0.8);
        s.insert(0.6, 0.9);
        assert_eq!(s.as_slice(), &[(-1.0, -0.8), (0.5, 0.9)]);
        s.insert(-0.9, 0.55);
        assert_eq!(s.as_slice(), &[(-1.0, 0.9)]);
        assert_eq!(s.containing(0.0), Some((-1.0, 0.9)));
        assert_eq!(s.containing(1.0), None);
    }

    #[test]
    fn overflow_over_approximates() {
        let mut s = ArcSet::new();
        for i in 0..12 {
            let a = i as f64;
            s.insert(a, a + 0.1);
        }
        assert_eq!(s.as_slice().len(), ARC_CAPACITY);
        for i in 0..12 {
            assert!(s.containing(i as f64 + 0.05).is_some());
        }
    }
}
