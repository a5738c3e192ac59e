//! The campaign's statistics: Wilson score intervals for a rate, exact
//! (Clopper–Pearson) binomial intervals, and the risk ratio of paired
//! encounters with an interval that holds at small counts: exact,
//! conditional on the discordant pairs (the safety primer's "Small
//! counts"; coverage checked by simulation in the tests).

/// z for a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of `k` successes in `n` trials at `z`:
/// (p̂ + z²/2n ± z·√(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n). `[0, 1]` for n = 0.
#[must_use]
pub fn wilson(k: u64, n: u64, z: f64) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = z / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

/// A risk ratio and its 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct RiskRatio {
    /// P(LoS | arm) / P(LoS | none); `None` when the reference has no LoS.
    pub ratio: Option<f64>,
    /// The interval (`None` with the ratio).
    pub ci95: Option<[f64; 2]>,
    /// How the interval was made.
    pub method: &'static str,
}

/// The exact (Clopper–Pearson) interval of `k` successes in `n` trials at
/// confidence 1 − `alpha`: the θ at which P(X ≥ k) and P(X ≤ k) are each
/// α/2, that is the α/2 quantile of Beta(k, n − k + 1) and the 1 − α/2
/// quantile of Beta(k + 1, n − k). `[0, 1]` for n = 0.
#[must_use]
pub fn clopper_pearson(k: u64, n: u64, alpha: f64) -> [f64; 2] {
    if n == 0 || k > n {
        return [0.0, 1.0];
    }
    let (kf, nf) = (k as f64, n as f64);
    let lo = if k == 0 {
        0.0
    } else {
        beta_quantile(alpha / 2.0, kf, nf - kf + 1.0)
    };
    let hi = if k == n {
        1.0
    } else {
        beta_quantile(1.0 - alpha / 2.0, kf + 1.0, nf - kf)
    };
    [lo, hi]
}

/// The `p` quantile of Beta(a, b) (a, b ≥ 1): the x in [0, 1] where
/// [`incomplete_beta`] reaches p, by bisection, which stays in [0, 1] for
/// any count.
fn beta_quantile(p: f64, a: f64, b: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if incomplete_beta(a, b, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The regularised lower incomplete gamma function P(a, x) (a > 0,
/// x ≥ 0): its series below x = a + 1, else 1 − its continued fraction
/// (modified Lentz), each with the prefactor x^a e^(−x) / Γ(a) in logs.
fn lower_gamma_p(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let ln_front = a * x.ln() - x - puruspe::ln_gamma(a);
    if x < a + 1.0 {
        let (mut term, mut sum, mut n) = (1.0 / a, 1.0 / a, a);
        for _ in 0..10_000_000 {
            n += 1.0;
            term *= x / n;
            sum += term;
            if term < sum * 1e-16 {
                break;
            }
        }
        return (sum.ln() + ln_front).exp().min(1.0);
    }
    let tiny = 1e-300;
    let mut b = x + 1.0 - a;
    let (mut c, mut d) = (1.0 / tiny, 1.0 / b);
    let mut h = d;
    for i in 1..10_000_000u64 {
        let an = -(i as f64) * (i as f64 - a);
        b += 2.0;
        d = an * d + b;
        d = if d.abs() < tiny { tiny } else { d };
        c = b + an / c;
        c = if c.abs() < tiny { tiny } else { c };
        d = 1.0 / d;
        let step = d * c;
        h *= step;
        if (step - 1.0).abs() < 1e-16 {
            break;
        }
    }
    (1.0 - (h.ln() + ln_front).exp()).max(0.0)
}

/// The regularized incomplete beta function I_x(a, b) (a, b > 0, x in
/// [0, 1]): the prefactor x^a (1 − x)^b / (a B(a, b)) from puruspe's
/// `ln_gamma`, times the continued fraction of I_x evaluated by the
/// modified Lentz method, on the side of x where it converges (x below
/// (a + 1)/(a + b + 2), else through I_x(a, b) = 1 − I_{1−x}(b, a)).
/// puruspe's own `betai` returned 0 for a = 10⁴, b = 10⁴ + 1 at x = 0.5
/// (measured, 0.4.4); this one is checked against closed forms, the
/// binomial tails summed term by term, and the normal limit (`tests`).
fn incomplete_beta(a: f64, b: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = puruspe::ln_gamma(a + b) - puruspe::ln_gamma(a) - puruspe::ln_gamma(b)
        + a * x.ln()
        + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        (ln_front.exp() * continued_fraction(a, b, x) / a).clamp(0.0, 1.0)
    } else {
        (1.0 - ln_front.exp() * continued_fraction(b, a, 1.0 - x) / b).clamp(0.0, 1.0)
    }
}

/// The continued fraction of I_x(a, b), by the modified Lentz method.
fn continued_fraction(a: f64, b: f64, x: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let small = |v: f64| if v.abs() < TINY { TINY } else { v };
    let (qab, qap, qam) = (a + b, a + 1.0, a - 1.0);
    let mut c = 1.0;
    let mut d = 1.0 / small(1.0 - qab * x / qap);
    let mut h = d;
    for m in 1..100_000 {
        let m = f64::from(m);
        let m2 = 2.0 * m;
        let even = m * (b - m) * x / ((qam + m2) * (a + m2));
        d = 1.0 / small(1.0 + even * d);
        c = small(1.0 + even / c);
        h *= d * c;
        let odd = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
        d = 1.0 / small(1.0 + odd * d);
        c = small(1.0 + odd / c);
        let step = d * c;
        h *= step;
        if (step - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// The 2×2 table of paired outcomes: (LoS without, LoS with) per encounter.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Paired {
    /// Both lost separation.
    pub both: u64,
    /// Only the reference (`none`) did.
    pub only_without: u64,
    /// Only the arm did.
    pub only_with: u64,
    /// Neither.
    pub neither: u64,
}

impl Paired {
    /// The table of `pairs[i] = (LoS without, LoS with)`.
    #[must_use]
    pub fn of(pairs: &[(bool, bool)]) -> Self {
        let mut t = Self::default();
        for &(x, y) in pairs {
            match (x, y) {
                (true, true) => t.both += 1,
                (true, false) => t.only_without += 1,
                (false, true) => t.only_with += 1,
                (false, false) => t.neither += 1,
            }
        }
        t
    }
}

/// The risk ratio of an arm against the reference over the same
/// encounters: `pairs[i] = (LoS without, LoS with)`, RR = x/y with x the
/// arm's losses of separation and y the reference's (a + c and a + b in
/// the paired table [`Paired`]).
///
/// The interval is exact and conditional: given x + y = t, x is
/// Binomial(t, RR/(1 + RR)) when the two counts are independent Poisson
/// counts over the same n encounters, so the Clopper–Pearson interval of
/// that share maps to one of RR (θ/(1 − θ)). The pairing makes x and y
/// positively correlated when losses are shared, and the reference's count
/// is binomial, not Poisson: both make the true spread smaller than this
/// interval assumes, so it errs wide. With no loss in the arm it is
/// [0, upper bound]. It covers at least 95 % at the counts of a campaign
/// (0–20 losses in the arm, none or half of them shared with the
/// reference), where the percentile bootstrap it replaces, and the
/// interval conditional on the discordant pairs alone, did not (`tests`:
/// 2,400 synthetic campaigns).
#[must_use]
pub fn risk_ratio(pairs: &[(bool, bool)]) -> RiskRatio {
    let t = Paired::of(pairs);
    let (x, y) = (t.both + t.only_with, t.both + t.only_without);
    if y == 0 {
        return RiskRatio {
            ratio: None,
            ci95: None,
            method: "undefined: no loss of separation without avoidance",
        };
    }
    let [lo, hi] = clopper_pearson(x, x + y, 0.05);
    let odds = |theta: f64| {
        if theta >= 1.0 {
            f64::INFINITY
        } else {
            theta / (1.0 - theta)
        }
    };
    RiskRatio {
        ratio: Some(x as f64 / y as f64),
        ci95: Some([odds(lo), odds(hi)]),
        method: "exact conditional (Clopper-Pearson on x/(x + y), as a ratio)",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Newcombe (Statistics in Medicine 17, 1998, Table II): 81/263 gives
    /// the Wilson interval 0.2553–0.3662; and 0/n has the closed-form
    /// upper end z²/(n + z²), 0.2775 for n = 10.
    #[test]
    fn paper_newcombe_1998_wilson_intervals() {
        let [lo, hi] = wilson(81, 263, Z95);
        assert!(
            (lo - 0.2553).abs() < 5e-5 && (hi - 0.3662).abs() < 5e-5,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson(0, 10, Z95);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 5e-5, "{hi}");
    }

    /// P(X ≤ k) of Binomial(n, θ), summed term by term: the oracle.
    fn binomial_cdf(k: u64, n: u64, theta: f64) -> f64 {
        let mut pmf = (1.0 - theta).powi(n as i32);
        let mut sum = pmf;
        for i in 1..=k {
            pmf *= (n - i + 1) as f64 / i as f64 * theta / (1.0 - theta);
            sum += pmf;
        }
        sum
    }

    /// The exact interval's ends: the closed forms 1 − (α/2)^(1/n) for
    /// k = 0 and (α/2)^(1/n) for k = n, and inside, the binomial tails
    /// summed term by term are α/2 at each end.
    #[test]
    fn clopper_pearson_has_the_closed_form_ends_and_the_binomial_tails() {
        for n in [1u64, 10, 100, 376] {
            let [lo, hi] = clopper_pearson(0, n, 0.05);
            assert!(lo == 0.0 && (hi - (1.0 - 0.025f64.powf(1.0 / n as f64))).abs() < 1e-12);
            let [lo, hi] = clopper_pearson(n, n, 0.05);
            assert!(hi == 1.0 && (lo - 0.025f64.powf(1.0 / n as f64)).abs() < 1e-12);
        }
        for (k, n) in [(1u64, 10u64), (3, 20), (1, 376), (17, 300), (150, 300)] {
            let [lo, hi] = clopper_pearson(k, n, 0.05);
            let upper_tail = 1.0 - binomial_cdf(k - 1, n, lo);
            let lower_tail = binomial_cdf(k, n, hi);
            assert!((upper_tail - 0.025).abs() < 1e-9, "{k}/{n}: {upper_tail}");
            assert!((lower_tail - 0.025).abs() < 1e-9, "{k}/{n}: {lower_tail}");
        }
    }

    /// Counts of a large campaign (every encounter lost well clear in both
    /// arms: 10⁴ of 2·10⁴) give a finite interval around 1, not a panic;
    /// its ends hold the binomial tails by the normal approximation, whose
    /// error is far below the 1e-3 asked at n = 2·10⁴.
    #[test]
    fn regress_large_counts_give_an_interval_not_a_panic() {
        let [lo, hi] = clopper_pearson(10_000, 20_000, 0.05);
        let sd = (0.25f64 / 20_000.0).sqrt();
        assert!((lo - (0.5 - Z95 * sd)).abs() < 1e-3, "{lo}");
        assert!((hi - (0.5 + Z95 * sd)).abs() < 1e-3, "{hi}");
        let pairs = vec![(true, true); 10_000];
        let [lo, hi] = risk_ratio(&pairs).ci95.unwrap();
        assert!(lo < 1.0 && 1.0 < hi && hi < 1.1, "{lo} {hi}");
    }

    /// With many discordant pairs the exact interval meets the delta
    /// method's for paired outcomes with no concordant loss: Var(ln RR) ≈
    /// 1/b + 1/c (Agresti, Categorical Data Analysis, §10.1), within 5 %.
    #[test]
    fn at_large_counts_the_interval_meets_the_paired_delta_method() {
        let (b, c, d) = (400usize, 60usize, 1540usize);
        let mut pairs = Vec::new();
        pairs.extend(std::iter::repeat_n((true, false), b));
        pairs.extend(std::iter::repeat_n((false, true), c));
        pairs.extend(std::iter::repeat_n((false, false), d));
        let r = risk_ratio(&pairs);
        let rr = c as f64 / b as f64;
        assert!((r.ratio.unwrap() - rr).abs() < 1e-12);
        let s = (1.0 / b as f64 + 1.0 / c as f64).sqrt();
        let [lo, hi] = r.ci95.unwrap();
        let (dlo, dhi) = ((rr.ln() - Z95 * s).exp(), (rr.ln() + Z95 * s).exp());
        assert!((lo / dlo - 1.0).abs() < 0.05, "{lo} vs {dlo}");
        assert!((hi / dhi - 1.0).abs() < 0.05, "{hi} vs {dhi}");
    }

    /// Coverage by simulation: 2,400 synthetic campaigns of 2,000 paired
    /// encounters with a known risk ratio (the reference loses separation
    /// in 40 %; the arm in 0.5–20 expected encounters, none or half of its
    /// losses also the reference's), drawn from a seeded stream. The
    /// interval holds the true ratio in at least 95 % of them.
    #[test]
    fn the_interval_covers_95_percent_at_small_counts() {
        use rand::{Rng, SeedableRng};
        let (n, p_none) = (2000usize, 0.4);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let (mut covered, mut total) = (0, 0);
        let mut lines = Vec::new();
        for lambda in [0.5, 1.0, 2.0, 5.0, 10.0, 20.0] {
            for shared in [0.0, 0.5] {
                let q = lambda / n as f64;
                let truth = q / p_none;
                let mut hit = 0;
                for _ in 0..200 {
                    let pairs: Vec<(bool, bool)> = (0..n)
                        .map(|_| {
                            let without = rng.random::<f64>() < p_none;
                            let p_with = if without {
                                shared * q / p_none
                            } else {
                                (1.0 - shared) * q / (1.0 - p_none)
                            };
                            (without, rng.random::<f64>() < p_with)
                        })
                        .collect();
                    let [lo, hi] = risk_ratio(&pairs).ci95.unwrap();
                    hit += usize::from(lo <= truth && truth <= hi);
                }
                lines.push(format!("λ {lambda}, shared {shared}: {hit}/200"));
                covered += hit;
                total += 200;
            }
        }
        let share = covered as f64 / total as f64;
        assert!(share >= 0.95, "covered {share}: {lines:?}");
        eprintln!("covered {share}: {lines:?}");
    }

    /// No loss in the arm: the ratio is 0 and the upper end is the exact
    /// bound of 0 of the y = 30 losses in all, θ = 1 − 0.025^(1/30), as a
    /// ratio θ/(1 − θ); no loss without avoidance leaves it undefined.
    #[test]
    fn no_loss_in_the_arm_gives_the_exact_upper_bound() {
        let mut pairs = vec![(true, false); 30];
        pairs.extend(vec![(false, false); 70]);
        let r = risk_ratio(&pairs);
        assert_eq!(r.ratio, Some(0.0));
        let theta = 1.0 - 0.025f64.powf(1.0 / 30.0);
        let [lo, hi] = r.ci95.unwrap();
        assert!(lo == 0.0 && (hi - theta / (1.0 - theta)).abs() < 1e-12);
        assert_eq!(risk_ratio(&[(false, false); 5]).ratio, None);
    }
}

/// The exact (Garwood) interval of a Poisson mean from `k` events at
/// confidence 1 − `alpha`: the α/2 quantile of Gamma(k, 1) (0 for k = 0)
/// and the 1 − α/2 quantile of Gamma(k + 1, 1). Divide by the exposure
/// (flight hours) for a rate's interval.
#[must_use]
pub fn poisson_exact(k: u64, alpha: f64) -> [f64; 2] {
    let kf = k as f64;
    let lo = if k == 0 {
        0.0
    } else {
        gamma_quantile(alpha / 2.0, kf)
    };
    [lo, gamma_quantile(1.0 - alpha / 2.0, kf + 1.0)]
}

/// The `p` quantile of Gamma(a, 1) (a ≥ 1, 0 < p < 1), by bisection on
/// [`lower_gamma_p`] within a ± 12√a + 12, which holds every quantile
/// from 10⁻¹⁰ to 1 − 10⁻¹⁰. (puruspe's `invgammp` stepped to a negative
/// x and panicked at a = 17,000, and its `gammp` gave P(100, 21) ≈ 0.03.)
fn gamma_quantile(p: f64, a: f64) -> f64 {
    let spread = 12.0 * a.sqrt() + 12.0;
    let (mut lo, mut hi) = ((a - spread).max(0.0), a + spread);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if lower_gamma_p(a, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod poisson_tests {
    use super::poisson_exact;

    /// Garwood's exact 95 % limits as tabulated (e.g. Ulm 1990, Am. J.
    /// Epidemiol. 131:373): k = 0: [0, 3.689]; 1: [0.0253, 5.572];
    /// 10: [4.795, 18.39]; 100: [81.36, 121.6].
    #[test]
    fn matches_garwoods_published_limits() {
        for (k, lo, hi) in [
            (0, 0.0, 3.689),
            (1, 0.0253, 5.572),
            (10, 4.795, 18.39),
            (100, 81.36, 121.6),
        ] {
            let [l, h] = poisson_exact(k, 0.05);
            assert!((l - lo).abs() <= 5e-4 * lo.max(1.0), "{k}: {l}");
            assert!((h - hi).abs() <= 5e-4 * hi, "{k}: {h}");
        }
    }

    /// At large counts the exact limits are Wilson and Hilferty's cube-root
    /// approximation of the gamma quantiles (Wilson & Hilferty 1931):
    /// k(1 − 1/9k − z/3√k)³ and (k+1)(1 − 1/9(k+1) + z/3√(k+1))³, to
    /// 10⁻⁵ relative at k = 17,000 (where puruspe's inverse panicked); they
    /// stay finite up to 10⁹ events.
    #[test]
    fn large_counts_match_wilson_hilferty() {
        let z = 1.959_963_984_540_054;
        let wh =
            |a: f64, sign: f64| a * (1.0 - 1.0 / (9.0 * a) + sign * z / (3.0 * a.sqrt())).powi(3);
        let k = 17_000u64;
        let [l, h] = poisson_exact(k, 0.05);
        assert!((l / wh(k as f64, -1.0) - 1.0).abs() < 1e-5, "{l}");
        assert!((h / wh(k as f64 + 1.0, 1.0) - 1.0).abs() < 1e-5, "{h}");
        let [l, h] = poisson_exact(1_000_000_000, 0.05);
        assert!(l.is_finite() && h.is_finite() && l < 1e9 && h > 1e9);
    }
}
