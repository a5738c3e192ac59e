//! Encounter draws: every random number of encounter i comes from one
//! ChaCha8 stream keyed by (campaign seed, i), drawn in a fixed order, so an
//! encounter does not depend on the thread count, the order of the runs or
//! the shard split.

use crate::file::{GeometrySection, MAX_INTRUDERS};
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
    /// The (first) intruder's manoeuvre; [`Manoeuvre::NONE`] without one.
    pub manoeuvre: Manoeuvre,
    /// How many intruders the encounter has: this one and the first
    /// `intruders − 1` of [`Draw::others`].
    pub intruders: u32,
    /// The further intruders' draws, the same quantities as this one's.
    pub others: [Intruder; MAX_INTRUDERS - 1],
}

/// An intruder's manoeuvre before its CPA: from `before_cpa_s` before the
/// CPA time until it, a coordinated turn at `turn_rate_rad_s` while its
/// climb rate changes by `climb_change_m_s` (one fly-by arc in the plane
/// of its velocities before and after, [`crate::encounter`]); straight
/// before and after. At the CPA its course, speed and climb are the
/// drawn ones.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Manoeuvre {
    /// Turn rate, rad/s (positive: to the right, clockwise seen from above).
    pub turn_rate_rad_s: f64,
    /// Climb rate at the CPA minus the climb rate before, m/s.
    pub climb_change_m_s: f64,
    /// When it starts, s before the CPA (0: no manoeuvre).
    pub before_cpa_s: f64,
}

impl Manoeuvre {
    /// No manoeuvre: straight flight.
    pub const NONE: Self = Self {
        turn_rate_rad_s: 0.0,
        climb_change_m_s: 0.0,
        before_cpa_s: 0.0,
    };
}

/// One intruder's drawn geometry, as [`Draw`]'s own fields give the
/// first's.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Intruder {
    /// Time of the closest approach, s.
    pub time_to_cpa_s: f64,
    /// Horizontal miss distance, m.
    pub horizontal_miss_m: f64,
    /// +1: on the ownship's right of the relative track; −1: its left.
    pub side: f64,
    /// Vertical miss distance, m (positive: above).
    pub vertical_miss_m: f64,
    /// Course relative to the ownship's at CPA, rad.
    pub approach_angle_rad: f64,
    /// Horizontal speed, m/s.
    pub intruder_speed_m_s: f64,
    /// Climb rate, m/s (positive up).
    pub intruder_climb_m_s: f64,
    /// Its manoeuvre.
    pub manoeuvre: Manoeuvre,
}

impl Draw {
    /// The encounter's intruders, the first (this draw's own fields) first.
    #[must_use]
    pub fn all_intruders(&self) -> Vec<Intruder> {
        let first = Intruder {
            time_to_cpa_s: self.time_to_cpa_s,
            horizontal_miss_m: self.horizontal_miss_m,
            side: self.side,
            vertical_miss_m: self.vertical_miss_m,
            approach_angle_rad: self.approach_angle_rad,
            intruder_speed_m_s: self.intruder_speed_m_s,
            intruder_climb_m_s: self.intruder_climb_m_s,
            manoeuvre: self.manoeuvre,
        };
        let more = self.intruders.saturating_sub(1) as usize;
        std::iter::once(first)
            .chain(self.others.iter().take(more).copied())
            .collect()
    }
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

/// The next draw from `rng`: the first intruder's seven uniforms and the
/// noise seed, as before manoeuvres and several intruders existed (so a
/// file without their keys draws what it always drew); then, with
/// manoeuvres, the first intruder's four; then, with `intruders`, the
/// count and every further intruder's eleven (all [`MAX_INTRUDERS`] − 1
/// of them, whatever the count, so one intruder's values do not depend on
/// how many fly).
fn one(g: &GeometrySection, index: u64, rng: &mut ChaCha8Rng) -> Draw {
    let first = draw_intruder(g, rng);
    let noise_seed = rng.next_u64();
    let manoeuvre = draw_manoeuvre(g, rng);
    let mut others = [Intruder::default(); MAX_INTRUDERS - 1];
    let mut intruders = 1;
    if let Some(n) = g.intruders {
        let u = rng.random::<f64>();
        // A whole number, uniform on [lo, hi]: [lo, hi + 1) floored.
        intruders = match n {
            crate::file::Span::Fixed(v) => v,
            crate::file::Span::Uniform([lo, hi]) => (lo + (hi - lo + 1.0) * u).floor().min(hi),
        } as u32;
        for o in &mut others {
            *o = draw_intruder(g, rng);
            o.manoeuvre = draw_manoeuvre(g, rng);
        }
    }
    Draw {
        index,
        time_to_cpa_s: first.time_to_cpa_s,
        horizontal_miss_m: first.horizontal_miss_m,
        side: first.side,
        vertical_miss_m: first.vertical_miss_m,
        approach_angle_rad: first.approach_angle_rad,
        intruder_speed_m_s: first.intruder_speed_m_s,
        intruder_climb_m_s: first.intruder_climb_m_s,
        noise_seed,
        redraws: 0,
        table_id: None,
        manoeuvre,
        intruders,
        others,
    }
}

/// One intruder's seven uniforms (no manoeuvre).
fn draw_intruder(g: &GeometrySection, rng: &mut ChaCha8Rng) -> Intruder {
    let mut u = [0.0; 7];
    for x in &mut u {
        *x = rng.random::<f64>();
    }
    Intruder {
        time_to_cpa_s: g.time_to_cpa_s.at(u[0]),
        horizontal_miss_m: g.horizontal_miss_m.at(u[1]),
        side: if u[2] < 0.5 { 1.0 } else { -1.0 },
        vertical_miss_m: g.vertical_miss_m.at(u[3]),
        approach_angle_rad: g.approach_angle_deg.at(u[4]).to_radians(),
        intruder_speed_m_s: g.intruder_speed_m_s.at(u[5]),
        intruder_climb_m_s: g.intruder_climb_m_s.at(u[6]),
        manoeuvre: Manoeuvre::NONE,
    }
}

/// A manoeuvre's four uniforms (rate, sense, climb change, start), when
/// the geometry has manoeuvres; none drawn otherwise.
fn draw_manoeuvre(g: &GeometrySection, rng: &mut ChaCha8Rng) -> Manoeuvre {
    let Some(before) = g.manoeuvre_before_cpa_s else {
        return Manoeuvre::NONE;
    };
    let mut u = [0.0; 4];
    for x in &mut u {
        *x = rng.random::<f64>();
    }
    let rate = g.intruder_turn_rate_deg_s.map_or(0.0, |r| r.at(u[0]));
    let sense = if u[1] < 0.5 { 1.0 } else { -1.0 };
    Manoeuvre {
        turn_rate_rad_s: sense * rate.to_radians(),
        climb_change_m_s: g.intruder_climb_change_m_s.map_or(0.0, |c| c.at(u[2])),
        before_cpa_s: before.at(u[3]),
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
            intruders: None,
            intruder_turn_rate_deg_s: None,
            intruder_climb_change_m_s: None,
            manoeuvre_before_cpa_s: None,
            start_well_clear: false,
            intruders_avoid: crate::file::IntrudersAvoid::None,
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
