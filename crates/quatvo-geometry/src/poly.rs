//! Real roots of polynomials of degree ≤ 4 in a closed interval, without
//! allocation: the roots of the derivative split the interval into monotone
//! pieces, and each piece with a sign change is solved by Newton's method
//! safeguarded by bisection (every step stays inside the shrinking bracket).
//! Quadratics use the closed form. Every sign-changing root is found; a root where
//! the polynomial only touches zero (an exact tangency) may be missed, which
//! is harmless for the boundary crossings this crate needs.

/// Relative step size at which a root counts as converged to full precision.
pub(crate) const FULL_PRECISION: f64 = 4.0 * f64::EPSILON;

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
pub(crate) fn eval(p: &[f64], t: f64) -> (f64, f64) {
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
            let crit = critical_points(p, lo, hi);
            let mut a = lo;
            let mut fa = eval(p, a).0;
            for &b in crit.as_slice().iter().chain(core::iter::once(&hi)) {
                let fb = eval(p, b).0;
                if fa == 0.0 {
                    out.push(a);
                } else if fa * fb < 0.0 {
                    out.push(safeguarded_newton(p, a, b, fa, fb, FULL_PRECISION));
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

/// Real roots of `p` (coefficients lowest degree first, at most seven:
/// degree ≤ 6) in `[lo, hi]`, ascending, written into `out`; returns how
/// many. Degree ≤ 4 goes to [`real_roots`]; above, the roots of the
/// derivative (found the same way, one degree lower) split the interval
/// into monotone pieces, each sign change solved as in [`real_roots`].
pub(crate) fn real_roots_upto6(p: &[f64], lo: f64, hi: f64, out: &mut [f64; 6]) -> usize {
    let mut n = p.len().min(7);
    while n > 0 && p[n - 1] == 0.0 {
        n -= 1;
    }
    let p = &p[..n];
    if n <= 5 {
        let r = real_roots(p, lo, hi);
        out[..r.as_slice().len()].copy_from_slice(r.as_slice());
        return r.as_slice().len();
    }
    let mut dp = [0.0; 6];
    for i in 1..n {
        dp[i - 1] = p[i] * i as f64;
    }
    let mut crit = [0.0; 6];
    let nc = real_roots_upto6(&dp[..n - 1], lo, hi, &mut crit);
    let mut len = 0;
    let mut push = |t: f64| {
        if len < 6 && (len == 0 || t > out[len - 1]) {
            out[len] = t;
            len += 1;
        }
    };
    let (mut a, mut fa) = (lo, eval(p, lo).0);
    for &b in crit[..nc].iter().chain(core::iter::once(&hi)) {
        let fb = eval(p, b).0;
        if fa == 0.0 {
            push(a);
        } else if fa * fb < 0.0 {
            push(safeguarded_newton(p, a, b, fa, fb, FULL_PRECISION));
        }
        (a, fa) = (b, fb);
    }
    if fa == 0.0 {
        push(a);
    }
    len
}

/// The sign-changing roots of `p` (degree ≤ 4, lowest coefficient first)
/// nearest to `t0` on either side within `[lo, hi]`: `(below, above)`.
/// `p(t0)` must not be zero. Only the two pieces next to `t0` are solved, so
/// this is cheaper than [`real_roots`]. The roots are accurate to `rel_tol`
/// relative (callers that polish on their own function pass a loose one).
pub(crate) fn nearest_roots(
    p: &[f64],
    t0: f64,
    lo: f64,
    hi: f64,
    rel_tol: f64,
) -> (Option<f64>, Option<f64>) {
    let Some(q) = Monotone::new(p, lo, hi) else {
        return (None, None);
    };
    (
        q.root_from(t0, -1.0, rel_tol),
        q.root_from(t0, 1.0, rel_tol),
    )
}

/// The real roots in `[lo, hi]` of the derivative of `p` (degree 1 to 4,
/// no trailing zero): a quartic's in closed form ([`cubic_roots`]), lower
/// degrees by [`real_roots`].
fn critical_points(p: &[f64], lo: f64, hi: f64) -> Roots {
    let n = p.len();
    let mut dp = [0.0; 4];
    for i in 1..n {
        dp[i - 1] = p[i] * i as f64;
    }
    if n == 5 {
        cubic_roots(&[dp[0], dp[1], dp[2], dp[3]], lo, hi)
    } else {
        real_roots(&dp[..n - 1], lo, hi)
    }
}

/// A polynomial of degree ≤ 4 on `[lo, hi]` split into monotone pieces by
/// the roots of its derivative (closed form for a quartic's cubic).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Monotone<'a> {
    p: &'a [f64],
    crit: Roots,
    lo: f64,
    hi: f64,
}

impl<'a> Monotone<'a> {
    /// `p` (lowest coefficient first, trailing zeros dropped) on
    /// `[lo, hi]`; `None` below degree 1.
    pub(crate) fn new(p: &'a [f64], lo: f64, hi: f64) -> Option<Self> {
        let mut n = p.len().min(5);
        while n > 0 && p[n - 1] == 0.0 {
            n -= 1;
        }
        let p = &p[..n];
        if n < 2 {
            return None;
        }
        let crit = critical_points(p, lo, hi);
        Some(Self { p, crit, lo, hi })
    }

    /// The first sign-changing root past `t0` in direction `dir` (±1),
    /// within the interval, to `rel_tol` relative. `p(t0)` must not be zero.
    pub(crate) fn root_from(&self, t0: f64, dir: f64, rel_tol: f64) -> Option<f64> {
        let p = self.p;
        let c = self.crit.as_slice();
        let (mut a, mut fa) = (t0, eval(p, t0).0);
        let mut step = |b: f64| {
            let fb = eval(p, b).0;
            let hit = if fb == 0.0 {
                Some(b)
            } else if fa * fb < 0.0 {
                Some(safeguarded_newton(p, a, b, fa, fb, rel_tol))
            } else {
                None
            };
            (a, fa) = (b, fb);
            hit
        };
        if dir > 0.0 {
            let breaks = c.iter().copied().filter(|&x| x > t0);
            breaks.chain(core::iter::once(self.hi)).find_map(&mut step)
        } else {
            let breaks = c.iter().rev().copied().filter(|&x| x < t0);
            breaks.chain(core::iter::once(self.lo)).find_map(&mut step)
        }
    }
}

/// Whether the quartic `p` (lowest coefficient first) exceeds `thr` at
/// every t between `t0` and `t1` (either order), by its Bernstein
/// coefficients on that interval (the polynomial lies in their convex
/// hull), halving the interval up to `depth` times where they do not
/// decide. False means "not shown", not "no"; the caller's `thr` must
/// cover the rounding of `p`'s coefficients.
pub(crate) fn exceeds_on(p: &[f64; 5], t0: f64, t1: f64, thr: f64, depth: u32) -> bool {
    // r(s) = p(t0 + s) by Horner's shift, then q(u) = r((t1 − t0)·u).
    let mut a = *p;
    if t0 != 0.0 {
        for k in 0..4 {
            for j in (k..4).rev() {
                a[j] += t0 * a[j + 1];
            }
        }
    }
    let h = t1 - t0;
    let mut hk = 1.0;
    for x in &mut a {
        *x *= hk;
        hk *= h;
    }
    let b = [
        a[0],
        a[0] + 0.25 * a[1],
        a[0] + 0.5 * a[1] + a[2] * (1.0 / 6.0),
        a[0] + 0.75 * a[1] + 0.5 * a[2] + 0.25 * a[3],
        a[0] + a[1] + a[2] + a[3] + a[4],
    ];
    bernstein_exceeds(b, thr, depth)
}

/// [`exceeds_on`] on Bernstein coefficients `b` of degree 4.
fn bernstein_exceeds(b: [f64; 5], thr: f64, depth: u32) -> bool {
    if b.iter().all(|&x| x > thr) {
        return true;
    }
    // The ends are values of the polynomial itself: no split can help.
    if !(b[0] > thr && b[4] > thr) || depth == 0 {
        return false;
    }
    // De Casteljau at u = 1/2.
    let mut w = b;
    let mut left = [0.0; 5];
    let mut right = [0.0; 5];
    for k in 0..5 {
        left[k] = w[0];
        right[4 - k] = w[4 - k];
        for j in 0..4 - k {
            w[j] = 0.5 * (w[j] + w[j + 1]);
        }
    }
    bernstein_exceeds(left, thr, depth - 1) && bernstein_exceeds(right, thr, depth - 1)
}

/// Real roots of the cubic `p` in `[lo, hi]`, ascending: the closed form
/// (Cardano for one real root, the trigonometric form for three), each
/// polished by one Newton step. A nearly vanishing leading coefficient falls
/// back to [`real_roots`], which has no such conditioning problem.
fn cubic_roots(p: &[f64; 4], lo: f64, hi: f64) -> Roots {
    let scale = p.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    if !(p[3].abs() > 1e-6 * scale) {
        return real_roots(p, lo, hi);
    }
    let (b, c, d) = (p[2] / p[3], p[1] / p[3], p[0] / p[3]);
    // t = x − b/3: x³ + P x + Q = 0.
    let shift = b / 3.0;
    let pp = c - b * shift;
    let qq = 2.0 * shift * shift * shift - c * shift + d;
    let disc = 0.25 * qq * qq + pp * pp * pp / 27.0;
    let mut xs = [0.0; 3];
    let count = if disc > 0.0 {
        let u = (-0.5 * qq - qq.signum() * disc.sqrt()).cbrt();
        xs[0] = if u != 0.0 { u - pp / (3.0 * u) } else { 0.0 };
        1
    } else {
        let m = 2.0 * (-pp / 3.0).max(0.0).sqrt();
        let arg = if m != 0.0 {
            (3.0 * qq / (pp * m)).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let phi = arg.acos() / 3.0;
        let third = 2.0 * core::f64::consts::PI / 3.0;
        xs = [
            m * phi.cos(),
            m * (phi - third).cos(),
            m * (phi + third).cos(),
        ];
        3
    };
    let mut ts = [0.0; 3];
    for i in 0..count {
        let t = xs[i] - shift;
        let (f, df) = eval(p, t);
        ts[i] = if df != 0.0 { t - f / df } else { t };
    }
    let ts = &mut ts[..count];
    ts.sort_unstable_by(f64::total_cmp);
    let mut out = Roots::default();
    for &t in ts.iter() {
        if (lo..=hi).contains(&t) {
            out.push(t);
        }
    }
    out
}

/// `p`, `p'` and `p''` at `t`, by Horner's rule.
#[inline]
pub(crate) fn eval2(p: &[f64], t: f64) -> (f64, f64, f64) {
    p.iter().rev().fold((0.0, 0.0, 0.0), |(f, d, dd), c| {
        (f * t + c, d * t + f, dd * t + d)
    })
}

/// The root of `p` in `[a, b]`, where `p(a) = fa` and `p(b) = fb` have
/// opposite signs: Halley steps (cubically convergent, and far less prone
/// than Newton's to overshoot on a steep quartic), replaced by an Illinois
/// false-position step whenever a step would leave the shrinking bracket.
pub(crate) fn safeguarded_newton(p: &[f64], a: f64, b: f64, fa: f64, fb: f64, rel_tol: f64) -> f64 {
    // `neg` keeps the end where p < 0, `pos` the end where p > 0, with the
    // (Illinois-scaled) values used for false position.
    let ((mut neg, mut f_neg), (mut pos, mut f_pos)) = if fa < 0.0 {
        ((a, fa), (b, fb))
    } else {
        ((b, fb), (a, fa))
    };
    let false_position = |neg: f64, f_neg: f64, pos: f64, f_pos: f64| {
        let t = neg - f_neg * (pos - neg) / (f_pos - f_neg);
        if t.is_finite() { t } else { 0.5 * (neg + pos) }
    };
    // Start from the root of the quadratic that matches p(a), p'(a) and p(b)
    // (the walk starts `a` near the deepest point, where p is flat and a
    // Newton or Halley step from `a` would crawl); fall back to false
    // position.
    let (_, da) = eval(p, a);
    let h = b - a;
    let curv = (fb - fa - da * h) / (h * h);
    let disc = da * da - 4.0 * curv * fa;
    let mut t = false_position(neg, f_neg, pos, f_pos);
    if curv != 0.0 && disc >= 0.0 {
        // Roots a + x of fa + da x + curv x², in the cancellation-free form.
        let q = -0.5 * (da + da.signum() * disc.sqrt());
        for x in [q / curv, if q != 0.0 { fa / q } else { f64::NAN }] {
            let cand = a + x;
            if cand > a.min(b) && cand < a.max(b) {
                t = cand;
                break;
            }
        }
    }
    let mut last_side = 0i8;
    for _ in 0..100 {
        let (f, d, dd) = eval2(p, t);
        if f == 0.0 {
            return t;
        }
        // Illinois: if the same end moves twice in a row, halve the other
        // end's value so false position cannot stagnate.
        if f < 0.0 {
            neg = t;
            f_neg = f;
            if last_side == -1 {
                f_pos *= 0.5;
            }
            last_side = -1;
        } else {
            pos = t;
            f_pos = f;
            if last_side == 1 {
                f_neg *= 0.5;
            }
            last_side = 1;
        }
        let (lo, hi) = if neg < pos { (neg, pos) } else { (pos, neg) };
        let tol = rel_tol * (1.0 + t.abs());
        // eval2's second component is p''/2.
        let denom = d * d - f * dd;
        let halley = t - f * d / denom;
        // Near a critical point Halley's step is tiny but the root is far:
        // take it only where Newton's step would fit inside the bracket.
        let next = if f.abs() < d.abs() * (hi - lo) && denom != 0.0 && halley >= lo && halley <= hi
        {
            halley
        } else {
            false_position(neg, f_neg, pos, f_pos).clamp(lo, hi)
        };
        if (next - t).abs() <= tol || hi - lo <= tol {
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
    fn nearest_roots_match_the_full_set() {
        // (t+1.5)(t+0.2)(t-0.3)(t-1.1) = t^4 + 0.3 t^3 - 1.75 t^2 + 0.141 t + 0.099
        let p = [0.099, 0.141, -1.75, 0.3, 1.0];
        let (b, a) = nearest_roots(&p, 0.0, -2.0, 2.0, FULL_PRECISION);
        assert!((b.unwrap() + 0.2).abs() < 1e-13 && (a.unwrap() - 0.3).abs() < 1e-13);
        let (b, a) = nearest_roots(&p, 0.0, -0.1, 0.2, FULL_PRECISION);
        assert!(b.is_none() && a.is_none());
    }

    /// Oracle: the `roots` crate's closed-form cubic solver (a dev-dependency
    /// this crate does not use), for both of our cubic paths.
    #[test]
    fn cubic_roots_match_an_independent_solver() {
        for p in [
            [0.3, -1.2, 0.1, 1.0],
            [-0.5, 0.0, 0.0, 2.0],
            [0.01, -0.6, 0.0, 1.0],
            [1.0, 1.0, 1.0, 1.0],
            [-0.06, 0.11, -0.6, 1.0],
        ] {
            // roots takes a3 x^3 + a2 x^2 + a1 x + a0, highest first.
            let want: Vec<f64> = match roots::find_roots_cubic(p[3], p[2], p[1], p[0]) {
                roots::Roots::No(r) => r.to_vec(),
                roots::Roots::One(r) => r.to_vec(),
                roots::Roots::Two(r) => r.to_vec(),
                roots::Roots::Three(r) => r.to_vec(),
                roots::Roots::Four(r) => r.to_vec(),
            };
            let mut want: Vec<f64> = want
                .into_iter()
                .filter(|x| (-3.0..=3.0).contains(x))
                .collect();
            want.sort_by(f64::total_cmp);
            for got in [cubic_roots(&p, -3.0, 3.0), real_roots(&p, -3.0, 3.0)] {
                assert_eq!(
                    got.as_slice().len(),
                    want.len(),
                    "{p:?}: {:?} vs {want:?}",
                    got.as_slice()
                );
                for (x, y) in got.as_slice().iter().zip(&want) {
                    assert!((x - y).abs() < 1e-9, "{p:?}: {x} vs {y}");
                }
            }
        }
    }

    /// Oracle: a dense sampling of the polynomial itself (the bound may
    /// say "not shown" where it is positive, never "shown" where it is not).
    #[test]
    fn bernstein_bound_never_claims_a_dip_away() {
        // (t − 0.3)² + 0.01 dips to 0.01 at 0.3; times (1 + t²) for degree 4.
        let p = [0.1, -0.6, 1.1, -0.6, 1.0];
        let value = |t: f64| p.iter().rev().fold(0.0, |f, c| f * t + c);
        for (t0, t1) in [(0.0, 1.0), (0.2, 0.4), (-0.5, 0.0), (0.9, 0.1), (0.0, 0.3)] {
            let min = (0..=1000)
                .map(|i| value(t0 + (t1 - t0) * i as f64 / 1000.0))
                .fold(f64::INFINITY, f64::min);
            for thr in [0.0, 0.005, 0.0099, min * 0.999, min * 1.001, 0.02] {
                if exceeds_on(&p, t0, t1, thr, 3) {
                    assert!(min > thr, "[{t0}, {t1}] thr {thr}: min {min}");
                }
            }
            assert!(exceeds_on(&p, t0, t1, 0.5 * min, 6), "[{t0}, {t1}]");
        }
    }

    #[test]
    fn sextic_roots_match_its_factors() {
        // (t+2)(t+1)(t−0.5)(t−1)(t−1.5)(t−3): the roots by construction.
        let roots = [-2.0, -1.0, 0.5, 1.0, 1.5, 3.0];
        let mut p = vec![1.0];
        for r in roots {
            let mut q = vec![0.0; p.len() + 1];
            for (i, c) in p.iter().enumerate() {
                q[i] -= r * c;
                q[i + 1] += c;
            }
            p = q;
        }
        let mut out = [0.0; 6];
        let n = real_roots_upto6(&p, -5.0, 5.0, &mut out);
        assert_eq!(n, 6);
        for (a, b) in out.iter().zip(roots) {
            assert!((a - b).abs() < 1e-12, "{a} vs {b}");
        }
        let n = real_roots_upto6(&p, 0.0, 1.2, &mut out);
        assert_eq!(n, 2);
        assert!((out[0] - 0.5).abs() < 1e-12 && (out[1] - 1.0).abs() < 1e-12);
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
