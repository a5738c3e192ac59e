//! Encounter draws: every random number of encounter i comes from one
//! ChaCha8 stream keyed by (campaign seed, i), drawn in a fixed order, so an
//! encounter does not depend on the thread count, the order of the runs or
//! the shard split.

use crate::file::GeometrySection;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One encounter's drawn geometry and noise seed. Units as the fields say;
/// the angle in radians.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Draw {
    /// The encounter's index, from 0.
    pub index: u64,
    /// Time of the closest approach, s.
    pub time_to_cpa_s: f64,
    /// Horizontal miss distance at the horizontal CPA, m (≥ 0).
    pub horizontal_miss_m: f64,
    /// Which side the intruder passes: +1 on the ownship's right of the
    /// relative track, −1 on its left.
    pub side: f64,
    /// Vertical miss distance, m (positive: the intruder above).
    pub vertical_miss_m: f64,
    /// Intruder course relative to the ownship's at CPA, rad.
    pub approach_angle_rad: f64,
    /// Intruder horizontal speed, m/s.
    pub intruder_speed_m_s: f64,
    /// Intruder climb rate, m/s (positive up).
    pub intruder_climb_m_s: f64,
    /// The seed of the encounter's wind gusts and sensor noise.
    pub noise_seed: u64,
    /// How many draws of this encounter were refused before this one
    /// ([`redraw`]: they started within the alerting range).
    pub redraws: u32,
    /// The table row's own id, for an encounter from a table
    /// ([`crate::table`]); `None` for a drawn one.
    pub table_id: Option<u64>,
}

/// Encounter `index` of a campaign with `seed`: seven uniforms, one per
/// quantity (drawn whether its span is a range or a number, so a quantity's
/// value does not depend on how the others are given), then the noise seed.
#[must_use]
pub fn draw(g: &GeometrySection, seed: u64, index: u64) -> Draw {
    redraw(g, seed, index, 0)
}

/// Draw number `attempt` of encounter `index` (0: [`draw`]'s): the
/// encounter's own stream read on past the `attempt` draws before it, so a
/// redrawn encounter is still a function of (seed, index) alone.
#[must_use]
pub fn redraw(g: &GeometrySection, seed: u64, index: u64, attempt: u32) -> Draw {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    for _ in 0..attempt {
        let _ = one(g, index, &mut rng);
    }
    Draw {
        redraws: attempt,
        ..one(g, index, &mut rng)
    }
}

/// The next draw from `rng`.
fn one(g: &GeometrySection, index: u64, rng: &mut ChaCha8Rng) -> Draw {
    let mut u = [0.0; 7];
    for x in &mut u {
        *x = rng.random::<f64>();
    }
    Draw {
        index,
        time_to_cpa_s: g.time_to_cpa_s.at(u[0]),
        horizontal_miss_m: g.horizontal_miss_m.at(u[1]),
        side: if u[2] < 0.5 { 1.0 } else { -1.0 },
        vertical_miss_m: g.vertical_miss_m.at(u[3]),
        approach_angle_rad: g.approach_angle_deg.at(u[4]).to_radians(),
        intruder_speed_m_s: g.intruder_speed_m_s.at(u[5]),
        intruder_climb_m_s: g.intruder_climb_m_s.at(u[6]),
        noise_seed: rng.next_u64(),
        redraws: 0,
        table_id: None,
    }
}

/// The noise seed of encounter `index` of a campaign with `seed`: that of
/// its first draw (a table's rows are seeded as drawn encounters are).
#[must_use]
pub fn noise_seed(seed: u64, index: u64) -> u64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    for _ in 0..7 {
        let _ = rng.random::<f64>();
    }
    rng.next_u64()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file::Span;

    fn geometry() -> GeometrySection {
        GeometrySection {
            time_to_cpa_s: Span::Uniform([20.0, 40.0]),
            horizontal_miss_m: Span::Uniform([0.0, 200.0]),
            vertical_miss_m: Span::Fixed(-30.0),
            approach_angle_deg: Span::Uniform([0.0, 360.0]),
            intruder_speed_m_s: Span::Uniform([20.0, 80.0]),
            intruder_climb_m_s: Span::Uniform([-5.0, 5.0]),
        }
    }

    /// An encounter is a function of (seed, index) alone: drawn in any
    /// order, it is the same; other indices and seeds differ.
    #[test]
    fn regress_a_draw_depends_only_on_seed_and_index() {
        let g = geometry();
        let forward: Vec<Draw> = (0..100).map(|i| draw(&g, 7, i)).collect();
        let backward: Vec<Draw> = (0..100).rev().map(|i| draw(&g, 7, i)).collect();
        for (a, b) in forward.iter().zip(backward.iter().rev()) {
            assert_eq!(a, b);
        }
        assert_ne!(forward[0], forward[1]);
        assert_ne!(forward[0].time_to_cpa_s, draw(&g, 8, 0).time_to_cpa_s);
        for d in &forward {
            assert!((20.0..40.0).contains(&d.time_to_cpa_s));
            assert!((0.0..200.0).contains(&d.horizontal_miss_m));
            assert_eq!(d.vertical_miss_m, -30.0);
            assert!(d.side == 1.0 || d.side == -1.0);
        }
    }

    /// A table's row is seeded as a first draw: [`noise_seed`] is the
    /// noise seed [`draw`] gives, for every index and seed tried.
    #[test]
    fn the_noise_seed_of_an_index_is_its_first_draws() {
        let g = geometry();
        for (seed, i) in [(1, 0), (1, 7), (42, 12_345), (u64::MAX, 3)] {
            assert_eq!(noise_seed(seed, i), draw(&g, seed, i).noise_seed);
        }
    }

    /// Uniform draws: the sample mean of 10,000 within 2 % of the span's
    /// middle (its standard error is 0.3 % of the width).
    #[test]
    fn uniform_spans_are_uniform() {
        let g = geometry();
        let n = 10_000;
        let mean: f64 = (0..n).map(|i| draw(&g, 1, i).time_to_cpa_s).sum::<f64>() / n as f64;
        assert!((mean - 30.0).abs() < 0.4, "{mean}");
        let right = (0..n).filter(|&i| draw(&g, 1, i).side > 0.0).count();
        assert!((right as f64 / n as f64 - 0.5).abs() < 0.02);
    }
}
