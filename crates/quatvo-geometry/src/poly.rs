//! Real roots of polynomials of degree ≤ 4 in a closed interval, without
//! allocation: the roots of the derivative split the interval into monotone
//! pieces, and each piece with a sign change is solved by Newton's method
//! safeguarded by bisection (every step stays inside the shrinking bracket).
//! Quadratics use the closed form. Every sign-changing root is found; a root where
//! the polynomial only touches zero (an exact tangency) may be missed, which
//! is harmless for the boundary crossings this crate needs.

/// Up to four roots, ascending.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Roots {
    vals: [f64; 4],
    len: usize,
}

impl Roots {
    fn push(&mut self, t: f64) {
        if self.len < 4 && (self.len == 0 || t > self.vals[self.len - 1]) {
            self.vals[self.len] = t;
            self.len += 1;
        }
    }

    pub(crate) fn as_slice(&self) -> &[f64] {
        &self.vals[..self.len]
    }
}

/// `p[0] + p[1] t + … + p[n] tⁿ` and its derivative, by Horner's rule.
#[inline]
fn eval(p: &[f64], t: f64) -> (f64, f64) {
    p.iter()
        .rev()
        .fold((0.0, 0.0), |(f, d), c| (f * t + c, d * t + f))
}

/// Real roots of `p` (coefficients lowest degree first, at most five) in
/// `[lo, hi]`, ascending. Trailing zero coefficients lower the degree.
pub(crate) fn real_roots(p: &[f64], lo: f64, hi: f64) -> Roots {
    let mut n = p.len().min(5);
    while n > 0 && p[n - 1] == 0.0 {
        n -= 1;
    }
    let p = &p[..n];
    let mut out = Roots::default();
    match n {
        0 | 1 => {}
        2 => {
            let t = -p[0] / p[1];
            if (lo..=hi).contains(&t) {
                out.push(t);
            }
        }
        3 => {
            // Closed form without cancellation: q = −(b + sign(b)√Δ)/2.
            let (c, b, a) = (p[0], p[1], p[2]);
            let disc = b * b - 4.0 * a * c;
            if disc >= 0.0 {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                let (mut r1, mut r2) = (q / a, if q != 0.0 { c / q } else { q / a });
                if r1 > r2 {
                    core::mem::swap(&mut r1, &mut r2);
                }
                for r in [r1, r2] {
                    if (lo..=hi).contains(&r) {
                        out.push(r);
                    }
                }
            }
        }
        _ => {
            let mut dp = [0.0; 4];
            for i in 1..n {
                dp[i - 1] = p[i] * i as f64;
            }
            let crit = real_roots(&dp[..n - 1], lo, hi);
            let mut a = lo;
            let mut fa = eval(p, a).0;
            for &b in crit.as_slice().iter().chain(core::iter::once(&hi)) {
                let fb = eval(p, b).0;
                if fa == 0.0 {
                    out.push(a);
                } else if fa * fb < 0.0 {
                    out.push(safeguarded_newton(p, a, b, fa, fb));
                }
                a = b;
                fa = fb;
            }
            if fa == 0.0 {
                out.push(a);
            }
        }
    }
    out
}

/// The root of `p` in `[a, b]`, where `p(a) = fa` and `p(b) = fb` have
/// opposite signs: Newton steps, replaced by bisection whenever a step would
/// leave the bracket.
fn safeguarded_newton(p: &[f64], a: f64, b: f64, fa: f64, fb: f64) -> f64 {
    // `neg` keeps the end where p < 0, `pos` the end where p > 0.
    let (mut neg, mut pos) = if fa < 0.0 { (a, b) } else { (b, a) };
    // Start from the regula-falsi point: on a monotone piece it is usually
    // much closer to the root than the midpoint.
    let mut t = a - fa * (b - a) / (fb - fa);
    if !(t > a.min(b) && t < a.max(b)) {
        t = 0.5 * (a + b);
    }
    for _ in 0..100 {
        let (f, d) = eval(p, t);
        if f == 0.0 {
            return t;
        }
        if f < 0.0 {
            neg = t;
        } else {
            pos = t;
        }
        let (lo, hi) = if neg < pos { (neg, pos) } else { (pos, neg) };
        let newton = t - f / d;
        let next = if d != 0.0 && newton >= lo && newton <= hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - t).abs() <= 4.0 * f64::EPSILON * (1.0 + t.abs())
            || hi - lo <= 4.0 * f64::EPSILON * (1.0 + t.abs())
        {
            return next;
        }
        t = next;
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quartic_with_four_roots() {
        // (t+1.5)(t+0.2)(t-0.3)(t-1.1)
        let r = [-1.5, -0.2, 0.3, 1.1];
        let mut p = [1.0, 0.0, 0.0, 0.0, 0.0];
        for (k, root) in r.iter().enumerate() {
            // multiply by (t - root)
            let mut q = [0.0; 5];
            for i in 0..=k {
                q[i + 1] += p[i];
                q[i] -= root * p[i];
            }
            p = q;
        }
        let got = real_roots(&p, -2.0, 2.0);
        assert_eq!(got.as_slice().len(), 4);
        for (g, w) in got.as_slice().iter().zip(r) {
            assert!((g - w).abs() < 1e-13, "{g} vs {w}");
        }
        assert_eq!(real_roots(&p, 0.0, 1.0).as_slice().len(), 1);
    }

    #[test]
    fn degenerate_degrees() {
        assert!(
            real_roots(&[1.0, 0.0, 0.0], -1.0, 1.0)
                .as_slice()
                .is_empty()
        );
        assert_eq!(
            real_roots(&[-1.0, 2.0, 0.0, 0.0, 0.0], -1.0, 1.0).as_slice(),
            &[0.5]
        );
        assert!(
            real_roots(&[1.0, 0.0, 1.0], -5.0, 5.0)
                .as_slice()
                .is_empty()
        );
    }
}
