//! Wind and turbulence against their physics: Galilean invariance in a
//! steady wind (ground velocity = air velocity + wind), the Dryden power
//! spectral densities of MIL-F-8785C (a Welch estimate of a long gust
//! record), and determinism by seed.

use crate::common::load_raw;
use glam::DVec3;
use quatvo_dynamics::{AircraftModel, AircraftParams, air_velocity_b, rk4_step_in_wind, trim};
use quatvo_io::LoadScenario as _;
use quatvo_sim::{Dryden, DrydenParams, SimConfig, Turbulence, run};
use std::f64::consts::PI;

/// Trimmed flight in a steady wind is trimmed flight in the air mass,
/// carried along by it (Galilean invariance): against the same flight in
/// still air, the position is offset by exactly w·t, the attitude and the
/// air-relative velocity are the same, and the ground velocity is the air
/// velocity plus the wind.
#[test]
fn galilean_trimmed_flight_in_steady_wind_drifts_with_the_wind() {
    let model = AircraftModel::new(AircraftParams::builtin("paper-uav").unwrap());
    let tr = trim(&model, 40.0, 0.0).unwrap();
    let wind_n = DVec3::new(-3.0, 8.0, 0.5);
    let calm0 = tr.state(DVec3::new(0.0, 0.0, -100.0), 0.3);
    let mut calm = calm0;
    let mut windy = calm0;
    windy.v_b = calm0.v_b + calm0.q_nb.inverse() * wind_n;
    let dt = 0.001;
    for k in 1..=20_000 {
        calm = rk4_step_in_wind(&model, &calm, &tr.controls, dt, DVec3::ZERO).unwrap();
        windy = rk4_step_in_wind(&model, &windy, &tr.controls, dt, wind_n).unwrap();
        if k % 5000 == 0 {
            let t = k as f64 * dt;
            let drift = windy.p_n - calm.p_n - wind_n * t;
            assert!(drift.length() < 1e-6, "t = {t} s: drift error {drift}");
            let v_air = air_velocity_b(&windy, wind_n);
            assert!((v_air - calm.v_b).length() < 1e-9);
            assert!((windy.v_n() - (calm.v_n() + wind_n)).length() < 1e-9);
            assert!(windy.q_nb.angle_between(calm.q_nb) < 1e-9);
        }
    }
    // Still trimmed: the air-relative speed is the trim airspeed.
    assert!((air_velocity_b(&windy, wind_n).length() - 40.0).abs() < 1e-3);
}

/// An in-place radix-2 FFT (length a power of two).
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (ang * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let (xr, xi) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - xr;
                im[b] = im[a] - xi;
                re[a] += xr;
                im[a] += xi;
            }
        }
        len <<= 1;
    }
}

/// Welch's one-sided PSD estimate per Hz (Hann window, 50 % overlap).
fn welch(x: &[f64], dt: f64, n: usize) -> Vec<f64> {
    let w: Vec<f64> = (0..n)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / n as f64).cos())
        .collect();
    let u: f64 = w.iter().map(|v| v * v).sum();
    let mut psd = vec![0.0; n / 2];
    let mut segments = 0;
    for start in (0..=x.len() - n).step_by(n / 2) {
        let mut re: Vec<f64> = (0..n).map(|i| x[start + i] * w[i]).collect();
        let mut im = vec![0.0; n];
        fft(&mut re, &mut im);
        for k in 0..n / 2 {
            psd[k] += 2.0 * dt * (re[k] * re[k] + im[k] * im[k]) / u;
        }
        segments += 1;
    }
    psd.iter().map(|p| p / segments as f64).collect()
}

/// The Dryden spectra of MIL-F-8785C, one-sided in ω (rad/s) so that
/// ∫₀^∞ Φ dω = σ²: Φ_u = σ²(2L/πV)/(1 + (Lω/V)²) and Φ_v,w =
/// σ²(L/πV)(1 + 3(Lω/V)²)/(1 + (Lω/V)²)².
fn dryden_psd(longitudinal: bool, sigma: f64, l: f64, v: f64, omega: f64) -> f64 {
    let x = l * omega / v;
    if longitudinal {
        sigma * sigma * 2.0 * l / (PI * v) / (1.0 + x * x)
    } else {
        sigma * sigma * l / (PI * v) * (1.0 + 3.0 * x * x) / ((1.0 + x * x) * (1.0 + x * x))
    }
}

/// A long gust record's Welch PSD matches the Dryden spectra within 10 %
/// in each of four bands from 0.01 to 0.5 Hz (averaged over the band's
/// bins; 200 Hann segments of 409.6 s at 10 Hz, moderate turbulence, 40
/// m/s, 100 m above ground). The filters are discretised exactly, so the
/// only differences are the estimate's scatter and aliasing (≤ 0.3 % below
/// 0.5 Hz at a 5 Hz Nyquist frequency).
#[test]
fn mil_f_8785c_dryden_psd_matches_within_10_percent() {
    let (dt, v, h, n) = (0.1, 40.0, 100.0, 4096);
    let p = DrydenParams::low_altitude(Turbulence::Moderate, h);
    let mut d = Dryden::new(Turbulence::Moderate, 11, 0);
    let len = n / 2 * 201;
    // Start from the stationary state: drop the first 2000 s.
    for _ in 0..20_000 {
        d.step(dt, v, h);
    }
    let gusts: Vec<glam::DVec3> = (0..len).map(|_| d.step(dt, v, h)).collect();
    let rec: Vec<Vec<f64>> = (0..3)
        .map(|c| gusts.iter().map(|g| g[c]).collect())
        .collect();
    let df = 1.0 / (n as f64 * dt);
    let bands = [(0.01, 0.03), (0.03, 0.1), (0.1, 0.3), (0.3, 0.5)];
    for (c, rec) in rec.iter().enumerate() {
        // The variance is σ² (the spectrum's integral): within 6 %, about
        // 3σ of the estimate over some 6,000 correlation times.
        let var = rec.iter().map(|x| x * x).sum::<f64>() / len as f64;
        let sigma = p.sigma_m_s[c];
        eprintln!("c{c} variance / σ² = {:.4}", var / (sigma * sigma));
        assert!((var / (sigma * sigma) - 1.0).abs() < 0.06, "component {c}");
        let est = welch(rec, dt, n);
        for (lo, hi) in bands {
            let bins: Vec<usize> = (1..n / 2)
                .filter(|&k| (lo..hi).contains(&(k as f64 * df)))
                .collect();
            let mean_est: f64 = bins.iter().map(|&k| est[k]).sum::<f64>() / bins.len() as f64;
            let model: f64 = bins
                .iter()
                .map(|&k| {
                    let omega = 2.0 * PI * k as f64 * df;
                    // Per Hz: S(f) = 2π Φ(2πf).
                    2.0 * PI * dryden_psd(c == 0, p.sigma_m_s[c], p.length_m[c], v, omega)
                })
                .sum::<f64>()
                / bins.len() as f64;
            let ratio = mean_est / model;
            eprintln!("c{c} {lo}-{hi}: {ratio:.4} ({} bins)", bins.len());
            assert!(
                (ratio - 1.0).abs() < 0.10,
                "component {c}, {lo}–{hi} Hz: estimate/Dryden = {ratio:.3}"
            );
        }
    }
}

fn windy_head_on(seed: u64) -> SimConfig {
    let mut raw = load_raw("examples/head-on.toml");
    raw.time.duration_s = 20.0;
    raw.wind = Some(quatvo_io::scenario::WindSection {
        steady_n_m_s: [0.0, 8.0, 0.0],
        turbulence: Turbulence::Moderate,
        seed,
    });
    SimConfig::from_file(&raw, "windy", None).unwrap()
}

/// One seed, one run, bit for bit; another seed, another run.
#[test]
fn regress_turbulent_runs_repeat_by_seed_and_differ_across_seeds() {
    let a = run(&windy_head_on(7)).unwrap();
    let b = run(&windy_head_on(7)).unwrap();
    let c = run(&windy_head_on(8)).unwrap();
    let last = |r: &quatvo_sim::RunResult| r.records.last().unwrap().clone();
    assert_eq!(a.records, b.records);
    assert_ne!(last(&a).p_n, last(&c).p_n);
    // The gusts are there: the wind at the UAV is not the steady wind.
    let w = last(&a).wind_n;
    assert!((w - DVec3::new(0.0, 8.0, 0.0)).length() > 1e-3, "{w}");
}
