//! The broad phase of an airspace: a uniform horizontal grid ([`Grid`])
//! that finds every point within a horizontal radius of another, in time
//! about linear in the number of points at a fixed density.
//!
//! Conventions: points are n-frame positions; only north and east shape a
//! cell. A query's radius must not exceed the cell size, so the 3 × 3
//! cells around a point hold every neighbour; [`Grid::build`] takes the
//! radius and sizes the cells to it. Entries are sorted by cell and then
//! by index, so every query lists its neighbours in a fixed order; the
//! callers sort by index where order shapes a result. Nothing allocates
//! once the buffers have grown to the traffic.

use glam::DVec3;

/// A uniform horizontal grid over a set of points.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    cell_m: f64,
    /// (cell key, point index), sorted.
    entries: Vec<(u64, u32)>,
}

fn cell_of(p: DVec3, cell_m: f64) -> (i64, i64) {
    // Positions are bounded (MAX_POSITION_M = 10⁷ m), cells at least 1 m:
    // the indices fit an i32 with room to spare.
    ((p.x / cell_m).floor() as i64, (p.y / cell_m).floor() as i64)
}

fn key(ix: i64, iy: i64) -> u64 {
    ((ix as i32 as u32 as u64) << 32) | (iy as i32 as u32 as u64)
}

impl Grid {
    /// Rebuilds the grid over `points` (`None`: absent) for queries of
    /// horizontal radius up to `radius_m` (cells of that size, at least
    /// 1 m).
    pub fn build(&mut self, points: impl Iterator<Item = Option<DVec3>>, radius_m: f64) {
        self.cell_m = radius_m.max(1.0);
        self.entries.clear();
        for (i, p) in points.enumerate() {
            if let Some(p) = p {
                let (ix, iy) = cell_of(p, self.cell_m);
                self.entries.push((key(ix, iy), i as u32));
            }
        }
        self.entries.sort_unstable();
    }

    /// The cell size, m.
    #[must_use]
    pub fn cell_m(&self) -> f64 {
        self.cell_m
    }

    /// Calls `f` with the index of every point in the 3 × 3 cells around
    /// `p` (a superset of those within the cell size of `p`, `p`'s own
    /// index included when it is one of the points).
    pub fn for_each_near(&self, p: DVec3, mut f: impl FnMut(usize)) {
        let (ix, iy) = cell_of(p, self.cell_m);
        for dx in -1..=1 {
            for dy in -1..=1 {
                let k = key(ix + dx, iy + dy);
                let start = self.entries.partition_point(|e| e.0 < k);
                for e in self.entries[start..].iter().take_while(|e| e.0 == k) {
                    f(e.1 as usize);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn finds_every_point_a_brute_force_search_finds() {
        // Oracle: all pairs by brute force, 400 points in a 5 km square.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<DVec3> = (0..400)
            .map(|_| {
                DVec3::new(
                    rng.random_range(-2500.0..2500.0),
                    rng.random_range(-2500.0..2500.0),
                    rng.random_range(-200.0..0.0),
                )
            })
            .collect();
        for radius in [50.0, 333.0, 1200.0] {
            let mut g = Grid::default();
            g.build(pts.iter().map(|p| Some(*p)), radius);
            for (i, p) in pts.iter().enumerate() {
                let mut near = Vec::new();
                g.for_each_near(*p, |j| near.push(j));
                for (j, q) in pts.iter().enumerate() {
                    if (*q - *p).truncate().length() <= radius {
                        assert!(near.contains(&j), "{i} {j} {radius}");
                    }
                }
            }
        }
    }
}
