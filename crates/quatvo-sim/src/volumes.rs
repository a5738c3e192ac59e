//! The volumes the field scores a pair by, beside quatvo's own protected
//! sphere: the NMAC cylinder and DO-365 "DAA well clear", as NASA's
//! DAIDALUS defines it (its `WCV_TAUMOD` detector with the `WCV_TCOA`
//! vertical test), and [`VolumeLosses`], one UAV's losses of them over a
//! run.
//!
//! For a pair, s is the relative position and v the relative velocity
//! (ownship minus intruder; n-frame, m and m/s), s_h and v_h their
//! horizontal parts, s_z and v_z their vertical ones.
//! - **NMAC:** |s_h| < `nmac_horizontal_m` and |s_z| < `nmac_vertical_m`.
//! - **Loss of well clear:** the horizontal test and the vertical test
//!   hold together. Horizontal: |s_h| ≤ DTHR, or the horizontal miss at
//!   the horizontal CPA, |s_h + t_cpa·v_h| with t_cpa = −s_h·v_h/|v_h|²,
//!   is at most DTHR and the modified tau τ_mod = (DTHR² − |s_h|²)/(s_h·v_h)
//!   (closing only: s_h·v_h < 0) lies in [0, TTHR]. Vertical: |s_z| ≤
//!   ZTHR, or the time to co-altitude −s_z/v_z (converging only) lies in
//!   [0, TCOA].

use crate::{Observer, SimConfig, SimError, StepView};
use glam::{DVec2, DVec3};
use quatvo_math::require::{Violation, bounded, non_negative, positive};

/// The largest distance threshold accepted, m (100 km: far beyond any
/// separation standard).
pub const MAX_DISTANCE_M: f64 = 1e5;

/// The largest time threshold accepted, s.
pub const MAX_TIME_S: f64 = 1e4;

/// The field's volumes, with the published defaults: NMAC 500 ft by
/// 100 ft, and DO-365's Phase I well clear (DTHR 0.66 nmi, ZTHR 450 ft,
/// τ_mod 35 s, TCOA 0). `[separation]` in a scenario file.
#[derive(
    Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(deny_unknown_fields, default)]
pub struct FieldVolumes {
    /// NMAC: horizontal separation below this, m (default 152.4: 500 ft).
    pub nmac_horizontal_m: f64,
    /// NMAC: with the vertical separation below this, m (default 30.48:
    /// 100 ft).
    pub nmac_vertical_m: f64,
    /// Well clear: the distance threshold DTHR, m (default 1,219.2:
    /// 0.66 nmi, DO-365 Phase I).
    pub dthr_m: f64,
    /// Well clear: the vertical threshold ZTHR, m (default 137.16: 450 ft).
    pub zthr_m: f64,
    /// Well clear: the modified-tau threshold TTHR, s (default 35).
    pub tau_mod_s: f64,
    /// Well clear: the time-to-co-altitude threshold TCOA, s (default 0).
    pub tcoa_s: f64,
}

impl Default for FieldVolumes {
    fn default() -> Self {
        Self::DO_365
    }
}

impl FieldVolumes {
    /// NMAC 500 ft × 100 ft; DO-365 Phase I DAA well clear.
    pub const DO_365: Self = Self {
        nmac_horizontal_m: 152.4,
        nmac_vertical_m: 30.48,
        dthr_m: 1219.2,
        zthr_m: 137.16,
        tau_mod_s: 35.0,
        tcoa_s: 0.0,
    };

    /// Whether these are the defaults (a file need not write them).
    #[must_use]
    pub fn is_default(&self) -> bool {
        *self == Self::DO_365
    }

    /// Checks each threshold: the distances positive and at most
    /// [`MAX_DISTANCE_M`], the times zero or positive and at most
    /// [`MAX_TIME_S`], all finite; the failing parameter
    /// (`separation.dthr_m`) and the problem.
    pub fn validate(&self) -> Result<(), (&'static str, Violation)> {
        let distance = |name, v: f64| {
            positive(v)
                .and_then(|_| bounded(&[v], MAX_DISTANCE_M))
                .map_err(|e| (name, e))
        };
        let time = |name, v: f64| {
            non_negative(v)
                .and_then(|_| bounded(&[v], MAX_TIME_S))
                .map_err(|e| (name, e))
        };
        distance("separation.nmac_horizontal_m", self.nmac_horizontal_m)?;
        distance("separation.nmac_vertical_m", self.nmac_vertical_m)?;
        distance("separation.dthr_m", self.dthr_m)?;
        distance("separation.zthr_m", self.zthr_m)?;
        time("separation.tau_mod_s", self.tau_mod_s)?;
        time("separation.tcoa_s", self.tcoa_s)
    }

    /// Whether relative position `s_n` is a near mid-air collision.
    #[must_use]
    pub fn nmac(&self, s_n: DVec3) -> bool {
        let r = self.nmac_horizontal_m;
        s_n.z.abs() < self.nmac_vertical_m && s_n.truncate().length_squared() < r * r
    }

    /// Whether relative position `s_n` and velocity `v_n` are a loss of
    /// DAA well clear.
    #[must_use]
    pub fn lowc(&self, s_n: DVec3, v_n: DVec3) -> bool {
        self.vertical(s_n.z, v_n.z) && self.horizontal(s_n.truncate(), v_n.truncate())
    }

    /// Whether, at constant velocities, relative position `s_n` and velocity
    /// `v_n` can be neither an NMAC nor a loss of well clear, now or later:
    /// horizontally diverging (s·v ≥ 0, so the horizontal range never
    /// shrinks and τ_mod's closing test never holds) and beyond both DTHR
    /// and the NMAC radius. A campaign's early end waits for it, so the
    /// time in loss of well clear is not cut short.
    #[must_use]
    pub fn clear_for_good(&self, s_n: DVec3, v_n: DVec3) -> bool {
        let (s, v) = (s_n.truncate(), v_n.truncate());
        let r = self.dthr_m.max(self.nmac_horizontal_m);
        s.dot(v) >= 0.0 && s.length_squared() > r * r
    }

    /// The horizontal test, without square roots: every comparison of a
    /// distance with DTHR is made on squares (the same verdicts).
    fn horizontal(&self, s: DVec2, v: DVec2) -> bool {
        let d2 = self.dthr_m * self.dthr_m;
        let ss = s.length_squared();
        if ss <= d2 {
            return true;
        }
        let sv = s.dot(v);
        let vv = v.length_squared();
        if vv == 0.0 || sv >= 0.0 {
            return false;
        }
        // |s + t_cpa·v|² with t_cpa = −s·v/|v|², and τ_mod = (D² − |s|²)/(s·v).
        let miss2 = (ss - sv * sv / vv).max(0.0);
        miss2 <= d2 && (d2 - ss) / sv <= self.tau_mod_s
    }

    fn vertical(&self, sz: f64, vz: f64) -> bool {
        if sz.abs() <= self.zthr_m {
            return true;
        }
        sz * vz < 0.0 && -sz / vz <= self.tcoa_s
    }
}

/// The modified tau of horizontal relative position `s` and velocity `v`
/// for the distance `dmod_m`: (DMOD² − |s|²)/(s·v) when closing (s·v < 0),
/// s; `None` when not closing. Negative inside DMOD.
#[must_use]
pub fn tau_mod_s(dmod_m: f64, s: DVec2, v: DVec2) -> Option<f64> {
    let sv = s.dot(v);
    (sv < 0.0).then(|| (dmod_m * dmod_m - s.length_squared()) / sv)
}

/// One UAV's losses of the field's volumes against every obstacle and
/// every other UAV, on the true states: whether it had an NMAC or a loss
/// of well clear, the time it spent in loss of well clear (plant steps ×
/// the step), and when that began. An [`Observer`] of that UAV alone.
#[derive(Clone, Debug)]
pub struct VolumeLosses {
    uav: usize,
    volumes: FieldVolumes,
    dt_s: f64,
    nmac: bool,
    lowc_time_s: f64,
    first_lowc_s: Option<f64>,
    /// The other UAVs are taken once per pair by [`crate::Metrics`], which
    /// hands this UAV its pairs' losses of the step ([`Self::note_pair`])
    /// before its view.
    pairs_elsewhere: bool,
    /// This step's NMAC and loss of well clear from those pairs.
    pair_step: (bool, bool),
}

impl VolumeLosses {
    /// The losses of UAV `uav` of `config`, against its volumes.
    #[must_use]
    pub fn new(config: &SimConfig, uav: usize) -> Self {
        Self {
            uav,
            volumes: *config.volumes(),
            dt_s: config.time().spec.plant_step_s,
            nmac: false,
            lowc_time_s: 0.0,
            first_lowc_s: None,
            pairs_elsewhere: false,
            pair_step: (false, false),
        }
    }

    /// Leave the other UAVs to the caller's pairs ([`Self::note_pair`]).
    pub(crate) fn take_pairs_elsewhere(&mut self) {
        self.pairs_elsewhere = true;
    }

    /// One pair's NMAC and loss of well clear at the coming step. A pair's
    /// tests are the same bits from either side: (−s, −v) is exact, and
    /// every test of [`FieldVolumes`] takes |s_z|, |s_h|², s·v, |v_h|² and
    /// the sign of s_z·v_z, or −s_z/v_z, each unchanged by it.
    pub(crate) fn note_pair(&mut self, nmac: bool, lost: bool) {
        self.pair_step.0 |= nmac;
        self.pair_step.1 |= lost;
    }

    /// Whether any pair was ever a near mid-air collision.
    #[must_use]
    pub fn nmac(&self) -> bool {
        self.nmac
    }

    /// Whether any pair ever lost well clear.
    #[must_use]
    pub fn lowc(&self) -> bool {
        self.first_lowc_s.is_some()
    }

    /// Time in loss of well clear with any pair, s.
    #[must_use]
    pub fn lowc_time_s(&self) -> f64 {
        self.lowc_time_s
    }

    /// When the first loss of well clear began, s.
    #[must_use]
    pub fn first_lowc_s(&self) -> Option<f64> {
        self.first_lowc_s
    }
}

impl Observer for VolumeLosses {
    fn on_step(&mut self, v: &StepView<'_>) -> Result<(), SimError> {
        if v.uav != self.uav {
            return Ok(());
        }
        let p = v.state.p_n;
        // The step's traffic holds this UAV's velocity (`state.v_n()`).
        let own = v.uav_velocities_n.get(self.uav).copied().flatten();
        let vel = own.unwrap_or_else(|| v.state.v_n());
        // Plain loops, not a chain of options: this runs at every plant
        // step, and the iterator adaptors cost more than the tests.
        let (mut nmac, mut lost) = (false, false);
        let mut pair = |q: DVec3, w: DVec3| {
            let s = p - q;
            nmac |= self.volumes.nmac(s);
            lost |= self.volumes.lowc(s, vel - w);
        };
        for o in v.obstacle_states {
            pair(o.p_n, o.v_n);
        }
        if self.pairs_elsewhere {
            let (n, l) = std::mem::take(&mut self.pair_step);
            nmac |= n;
            lost |= l;
        } else {
            let n = v.uav_positions_n.len().min(v.uav_velocities_n.len());
            for j in (0..n).filter(|&j| j != self.uav) {
                if let (Some(q), Some(w)) = (v.uav_positions_n[j], v.uav_velocities_n[j]) {
                    pair(q, w);
                }
            }
        }
        self.nmac |= nmac;
        if lost {
            self.lowc_time_s += self.dt_s;
            self.first_lowc_s.get_or_insert(v.t_s);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand, with the defaults: a pair 150 m apart and 30 m above is an
    /// NMAC, 153 m or 31 m is not; both thresholds are strict.
    #[test]
    fn the_nmac_cylinder_by_hand_geometry() {
        let v = FieldVolumes::DO_365;
        assert!(v.nmac(DVec3::new(150.0, 0.0, -30.0)));
        assert!(v.nmac(DVec3::new(100.0, 100.0, 0.0)));
        assert!(!v.nmac(DVec3::new(153.0, 0.0, 0.0)));
        assert!(!v.nmac(DVec3::new(0.0, 0.0, 31.0)));
        assert!(!v.nmac(DVec3::new(152.4, 0.0, 0.0)));
    }

    /// DAIDALUS's τ_mod by hand: head-on at 100 m/s from 5 km, DMOD
    /// 1,219.2 m: (1,219.2² − 5,000²)/(−5,000·100) = 47.027 s; so not yet
    /// a loss (TTHR 35 s), but 3.7 km out (τ_mod 33.0 s) it is; a pass
    /// 1.3 km abeam (beyond DTHR at the CPA) never is; nor is a pair
    /// opening, nor one 500 ft above (ZTHR 450 ft) with no vertical speed.
    #[test]
    fn lowc_follows_daidaluss_taumod_definition_on_constructed_encounters() {
        let w = FieldVolumes::DO_365;
        let tau = tau_mod_s(1219.2, DVec2::new(5000.0, 0.0), DVec2::new(-100.0, 0.0)).unwrap();
        assert!((tau - (1219.2f64.powi(2) - 5000f64.powi(2)) / -500_000.0).abs() < 1e-12);
        assert!((tau - 47.027).abs() < 1e-3, "{tau}");
        let head_on = DVec3::new(-100.0, 0.0, 0.0);
        assert!(!w.lowc(DVec3::new(5000.0, 0.0, 0.0), head_on));
        assert!(w.lowc(DVec3::new(3700.0, 0.0, 0.0), head_on));
        assert!(!w.lowc(DVec3::new(3700.0, 1300.0, 0.0), head_on));
        assert!(!w.lowc(DVec3::new(3700.0, 0.0, 0.0), -head_on));
        assert!(!w.lowc(DVec3::new(3700.0, 0.0, 152.4), head_on));
        assert!(w.lowc(DVec3::new(1000.0, 0.0, 100.0), DVec3::ZERO));
        // TCOA: 300 m above, closing vertically at 20 m/s: co-altitude in
        // 15 s; a TCOA of 20 s counts it, the default 0 does not.
        let tcoa = FieldVolumes { tcoa_s: 20.0, ..w };
        let s = DVec3::new(1000.0, 0.0, -300.0);
        let v = DVec3::new(0.0, 0.0, 20.0);
        assert!(tcoa.lowc(s, v) && !w.lowc(s, v));
    }
}
