//! Wind: a steady wind plus Dryden turbulence (MIL-F-8785C, low altitude,
//! as Beard & McLain §4.4 use it), seeded and reproducible bit for bit.
//!
//! Conventions: the steady wind is the air mass's velocity, n-frame (NED),
//! m/s; the gusts are along the body axes (u along x_b, v along y_b, w along
//! z_b), m/s, as in Beard & McLain. The total wind at the aircraft is
//! `steady_n + R_b^n gust_b`. Scale lengths and intensities follow the
//! low-altitude model at the height above ground `h`, clamped to
//! [10 ft, 1000 ft], the model's range (docs/deviations.md D33).
//!
//! The shaping filters are discretised exactly (the transition matrix and
//! the integrated noise covariance of each filter over one step), so the
//! sampled gusts have the Dryden covariance at any step and airspeed.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// One foot, m.
const FT_M: f64 = 0.3048;
/// One knot, m/s.
const KNOT_M_S: f64 = 1852.0 / 3600.0;

/// Turbulence intensity, by the wind speed at 20 ft (MIL-F-8785C: light
/// 15 kt, moderate 30 kt, severe 45 kt).
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum Turbulence {
    /// No gusts.
    #[default]
    None,
    /// W₂₀ = 15 kt.
    Light,
    /// W₂₀ = 30 kt.
    Moderate,
    /// W₂₀ = 45 kt.
    Severe,
}

impl Turbulence {
    /// The wind speed at 20 ft, W₂₀, m/s.
    #[must_use]
    pub fn w20_m_s(self) -> f64 {
        KNOT_M_S
            * match self {
                Turbulence::None => 0.0,
                Turbulence::Light => 15.0,
                Turbulence::Moderate => 30.0,
                Turbulence::Severe => 45.0,
            }
    }
}

/// Dryden intensities σ and scale lengths L for the u, v, w gusts, m/s and
/// m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DrydenParams {
    /// σ_u, σ_v, σ_w, m/s.
    pub sigma_m_s: [f64; 3],
    /// L_u, L_v, L_w, m.
    pub length_m: [f64; 3],
}

impl DrydenParams {
    /// MIL-F-8785C's low-altitude model at height `height_m` above ground
    /// (clamped to [10 ft, 1000 ft]): L_w = h, L_u = L_v = h/(0.177 +
    /// 0.000823 h)^1.2, σ_w = 0.1 W₂₀, σ_u = σ_v = σ_w/(0.177 +
    /// 0.000823 h)^0.4, h in feet.
    #[must_use]
    pub fn low_altitude(turbulence: Turbulence, height_m: f64) -> Self {
        let h_ft = (height_m / FT_M).clamp(10.0, 1000.0);
        let k = 0.177 + 0.000823 * h_ft;
        let l_uv = h_ft / k.powf(1.2) * FT_M;
        let sigma_w = 0.1 * turbulence.w20_m_s();
        let sigma_uv = sigma_w / k.powf(0.4);
        Self {
            sigma_m_s: [sigma_uv, sigma_uv, sigma_w],
            length_m: [l_uv, l_uv, h_ft * FT_M],
        }
    }
}

/// The wind of one run, as given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindSpec {
    /// Steady wind, n-frame, m/s.
    pub steady_n: DVec3,
    /// Turbulence intensity.
    pub turbulence: Turbulence,
    /// Seed of the gusts.
    pub seed: u64,
}

impl WindSpec {
    /// Still air (Assumption 5).
    pub const CALM: Self = Self {
        steady_n: DVec3::ZERO,
        turbulence: Turbulence::None,
        seed: 0,
    };

    /// Whether there is any wind.
    #[must_use]
    pub fn is_calm(&self) -> bool {
        self.steady_n == DVec3::ZERO && self.turbulence == Turbulence::None
    }
}

/// The Dryden gust generator of one aircraft: three shaping filters driven
/// by seeded Gaussian noise.
#[derive(Clone, Debug)]
pub struct Dryden {
    turbulence: Turbulence,
    rng: ChaCha8Rng,
    /// The u filter's state (a first-order Gauss–Markov process).
    u: f64,
    /// The v and w filters' states (two cascaded lags each).
    vw: [[f64; 2]; 2],
}

impl Dryden {
    /// A generator for `turbulence`, seeded by `seed` and `stream` (one
    /// stream per aircraft), started at rest on the filters' stationary
    /// distribution's mean (zero).
    #[must_use]
    pub fn new(turbulence: Turbulence, seed: u64, stream: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(stream);
        Self {
            turbulence,
            rng,
            u: 0.0,
            vw: [[0.0; 2]; 2],
        }
    }

    /// Whether it makes gusts at all.
    #[must_use]
    pub fn is_active(&self) -> bool {
        self.turbulence != Turbulence::None
    }

    /// Advances the gusts by `dt_s` at airspeed `airspeed_m_s` and height
    /// `height_m`, and returns them along the body axes, m/s. Zero for no
    /// turbulence, and for an airspeed below 1 m/s (the frozen-field model
    /// does not hold there; the filters are left as they are).
    pub fn step(&mut self, dt_s: f64, airspeed_m_s: f64, height_m: f64) -> DVec3 {
        if self.turbulence == Turbulence::None {
            return DVec3::ZERO;
        }
        let p = DrydenParams::low_altitude(self.turbulence, height_m);
        if !(airspeed_m_s >= 1.0 && dt_s > 0.0) {
            return self.output(&p, airspeed_m_s.max(1.0));
        }
        let v = airspeed_m_s;
        let n: [f64; 5] = core::array::from_fn(|_| self.rng.sample(StandardNormal));
        // u: x' = −a x + σ√(2a) n(t), exactly discretised.
        let a = v / p.length_m[0];
        let phi = (-a * dt_s).exp();
        self.u = phi * self.u + p.sigma_m_s[0] * (-(-2.0 * a * dt_s).exp_m1()).sqrt() * n[0];
        for (k, state) in self.vw.iter_mut().enumerate() {
            let a = v / p.length_m[k + 1];
            second_order_step(state, a, dt_s, [n[1 + 2 * k], n[2 + 2 * k]]);
        }
        self.output(&p, v)
    }

    /// The gusts from the filters' states at airspeed `v`.
    fn output(&self, p: &DrydenParams, v: f64) -> DVec3 {
        let lateral = |k: usize| {
            let a = v / p.length_m[k + 1];
            let [x1, x2] = self.vw[k];
            // H(s) = σ√(3a)·(s + a/√3)/(s + a)² on x1 = n/(s+a), x2 = x1/(s+a).
            p.sigma_m_s[k + 1] * (3.0 * a).sqrt() * (x1 + (1.0 / 3f64.sqrt() - 1.0) * a * x2)
        };
        DVec3::new(self.u, lateral(0), lateral(1))
    }
}

/// One exact step of x₁' = −a x₁ + n, x₂' = −a x₂ + x₁ (n of unit
/// intensity): x ← e^{Ah} x + L ν, with L the Cholesky factor of the
/// integrated covariance ∫₀ʰ e^{As} B Bᵀ e^{Aᵀs} ds.
fn second_order_step(x: &mut [f64; 2], a: f64, h: f64, nu: [f64; 2]) {
    let e = (-a * h).exp();
    let [x1, x2] = *x;
    let (y1, y2) = (e * x1, e * (h * x1 + x2));
    let b = 2.0 * a;
    let bh = b * h;
    let eb = (-bh).exp();
    let i0 = -(-bh).exp_m1() / b;
    let i1 = (1.0 - eb * (1.0 + bh)) / (b * b);
    let i2 = (2.0 - eb * (2.0 + 2.0 * bh + bh * bh)) / (b * b * b);
    let l11 = i0.max(0.0).sqrt();
    let l21 = if l11 > 0.0 { i1 / l11 } else { 0.0 };
    let l22 = (i2 - l21 * l21).max(0.0).sqrt();
    *x = [y1 + l11 * nu[0], y2 + l21 * nu[0] + l22 * nu[1]];
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MIL-F-8785C at 1000 ft: the low-altitude model meets the isotropic
    /// one (σ_u = σ_v = σ_w, L = 1000 ft).
    #[test]
    fn mil_f_8785c_low_altitude_model_is_isotropic_at_1000_ft() {
        let p = DrydenParams::low_altitude(Turbulence::Moderate, 1000.0 * FT_M);
        let sigma_w = 0.1 * 30.0 * KNOT_M_S;
        for k in 0..3 {
            assert!((p.sigma_m_s[k] - sigma_w).abs() < 1e-12);
            assert!((p.length_m[k] - 304.8).abs() < 1e-9);
        }
    }

    #[test]
    fn calm_air_has_no_gusts() {
        let mut d = Dryden::new(Turbulence::None, 1, 0);
        assert_eq!(d.step(0.01, 40.0, 100.0), DVec3::ZERO);
    }
}
