//! The first real root of a polynomial (degree ≤ 6) past a point, without
//! finding the others: the polynomial on the interval is written in the
//! Bernstein basis, whose coefficients bound it (the convex-hull property)
//! and whose sign changes bound its roots (Descartes' rule of signs for
//! Bernstein coefficients). Halving the interval leftmost first (de
//! Casteljau) isolates the nearest root, which the bracketed solver of
//! [`crate::poly`] then polishes to full precision. An interval whose
//! coefficients share one sign is dismissed at the cost of one change of
//! basis, which is what makes a search bounded by a known answer cheap.
//!
//! As in [`crate::poly`], a root where the polynomial only touches zero
//! may be missed. Coefficients lowest degree first.

use crate::poly::{FULL_PRECISION, eval, real_roots, safeguarded_newton};

/// Binomial coefficients C(n, k) for n ≤ 6.
const BINOMIAL: [[f64; 7]; 7] = [
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 2.0, 1.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 3.0, 3.0, 1.0, 0.0, 0.0, 0.0],
    [1.0, 4.0, 6.0, 4.0, 1.0, 0.0, 0.0],
    [1.0, 5.0, 10.0, 10.0, 5.0, 1.0, 0.0],
    [1.0, 6.0, 15.0, 20.0, 15.0, 6.0, 1.0],
];

/// `TO_BERNSTEIN[n][i][k]` = C(i, k)/C(n, k): the weight of the k-th power
/// coefficient in the i-th Bernstein coefficient of degree n (zero for
/// k > i), computed once, so that a change of basis costs no division.
const TO_BERNSTEIN: [[[f64; 7]; 7]; 7] = {
    let mut out = [[[0.0; 7]; 7]; 7];
    let mut n = 0;
    while n < 7 {
        let mut i = 0;
        while i <= n {
            let mut k = 0;
            while k <= i {
                out[n][i][k] = BINOMIAL[i][k] / BINOMIAL[n][k];
                k += 1;
            }
            i += 1;
        }
        n += 1;
    }
    out
};

/// Halvings before an undecided piece is given up (2⁻⁴⁰ of the interval).
const MAX_DEPTH: u32 = 40;

/// The sign-changing root of `p` (at most seven coefficients) in the
/// half-open interval from `from` (excluded) to `to` (included) that lies
/// nearest `from`; `from` may exceed `to`. `None` when there is none.
pub(crate) fn first_root(p: &[f64], from: f64, to: f64) -> Option<f64> {
    let mut n = p.len().min(7);
    while n > 0 && p[n - 1] == 0.0 {
        n -= 1;
    }
    let p = &p[..n];
    if n < 2 || from == to {
        return None;
    }
    if n <= 3 {
        return first_low_root(p, from, to);
    }
    let h = to - from;
    let (b, c, deg) = bernstein_on(p, from, h)?;
    let (u0, u1) = isolate(b, deg, 0.0, 1.0, MAX_DEPTH)?;
    // Solved on the shifted polynomial in u, whose root at `from` is
    // divided out, so that a start on a root cannot stall the solver.
    let c = &c[..=deg];
    let (fa, fb) = (eval(c, u0).0, eval(c, u1).0);
    let u = if fb == 0.0 || u0 == u1 {
        u1
    } else if fa == 0.0 {
        u0
    } else if fa * fb < 0.0 {
        safeguarded_newton(c, u0, u1, fa, fb, FULL_PRECISION)
    } else if fa.abs() < fb.abs() {
        // Rounding put both ends on one side: the root is at the flatter end.
        u0
    } else {
        u1
    };
    Some(from + u * h)
}

/// [`first_root`] of a line or a parabola, in closed form.
fn first_low_root(p: &[f64], from: f64, to: f64) -> Option<f64> {
    let dir = (to - from).signum();
    let within = |t: f64| dir * (t - from) > 0.0 && dir * (to - t) >= 0.0;
    let roots = real_roots(p, from.min(to), from.max(to));
    let mut found = roots.as_slice().iter().copied().filter(|&t| within(t));
    if dir > 0.0 {
        found.next()
    } else {
        found.next_back()
    }
}

/// The Bernstein coefficients on u ∈ [0, 1] of p(from + u·h), its power
/// coefficients in u and its degree, with every factor u (a root at
/// `from`) divided out (and the rest scaled by a power of h); `None` when
/// nothing is left.
fn bernstein_on(p: &[f64], from: f64, h: f64) -> Option<([f64; 7], [f64; 7], usize)> {
    // Taylor shift by Horner's rule: a(s) = p(from + s).
    let mut a = [0.0; 7];
    a[..p.len()].copy_from_slice(p);
    let n = p.len() - 1;
    if from != 0.0 {
        for k in 0..n {
            for j in (k..n).rev() {
                a[j] += from * a[j + 1];
            }
        }
    }
    // Roots at s = 0 exactly are `from` itself, which is excluded.
    let zeros = a[..n].iter().take_while(|&&c| c == 0.0).count();
    let deg = n - zeros;
    if deg == 0 {
        return None;
    }
    let mut c = [0.0; 7];
    let mut hk = h.powi(zeros as i32);
    for k in 0..=deg {
        c[k] = a[k + zeros] * hk;
        hk *= h;
    }
    let mut b = [0.0; 7];
    for (bi, w) in b.iter_mut().zip(&TO_BERNSTEIN[deg]).take(deg + 1) {
        // The zero weights past k = i make a fixed-length sum, unrolled.
        *bi = w.iter().zip(&c).map(|(w, c)| w * c).sum();
    }
    Some((b, c, deg))
}

/// Sign changes along `b`, zeros skipped.
fn variations(b: &[f64]) -> usize {
    let mut last = 0.0f64;
    let mut count = 0;
    for &x in b {
        if x != 0.0 {
            if last != 0.0 && (x > 0.0) != (last > 0.0) {
                count += 1;
            }
            last = x;
        }
    }
    count
}

/// The leftmost sub-interval of [u0, u1] holding exactly one root, as a
/// bracket; `(u1, u1)` for a root exactly at u1 found at the last depth.
fn isolate(b: [f64; 7], deg: usize, u0: f64, u1: f64, depth: u32) -> Option<(f64, f64)> {
    let var = variations(&b[..=deg]);
    if var == 0 {
        return None;
    }
    let (first, last) = (b[0], b[deg]);
    if var == 1 && first != 0.0 && last != 0.0 {
        return Some((u0, u1));
    }
    if depth == 0 {
        return if first * last < 0.0 {
            Some((u0, u1))
        } else if last == 0.0 {
            Some((u1, u1))
        } else {
            None
        };
    }
    let (left, right) = halves(&b, deg);
    let mid = 0.5 * (u0 + u1);
    isolate(left, deg, u0, mid, depth - 1).or_else(|| isolate(right, deg, mid, u1, depth - 1))
}

/// De Casteljau's split of Bernstein coefficients at u = 1/2.
fn halves(b: &[f64; 7], deg: usize) -> ([f64; 7], [f64; 7]) {
    let mut w = *b;
    let (mut left, mut right) = ([0.0; 7], [0.0; 7]);
    for k in 0..=deg {
        left[k] = w[0];
        right[deg - k] = w[deg - k];
        for j in 0..deg - k {
            w[j] = 0.5 * (w[j] + w[j + 1]);
        }
    }
    (left, right)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (t − r₁)(t − r₂)… expanded, lowest coefficient first.
    fn from_roots(roots: &[f64]) -> [f64; 7] {
        let mut p = [0.0; 7];
        p[0] = 1.0;
        for (n, &r) in roots.iter().enumerate() {
            for j in (0..=n + 1).rev() {
                let lower = if j > 0 { p[j - 1] } else { 0.0 };
                p[j] = lower - r * p[j];
            }
        }
        p
    }

    #[test]
    fn the_nearest_root_in_either_direction_is_the_one_its_factors_put_there() {
        let roots = [-0.9, -0.35, 0.05, 0.2, 0.21, 0.8];
        let p = from_roots(&roots);
        for (from, to, want) in [
            (0.0, 1.0, Some(0.05)),
            (0.0, -1.0, Some(-0.35)),
            (0.05 + 1e-12, 1.0, Some(0.2)),
            (0.2 + 1e-12, 1.0, Some(0.21)),
            (0.21 + 1e-12, 0.7, None),
            (-0.5, 1.0, Some(-0.35)),
            (0.05 - 1e-12, -1.0, Some(-0.35)),
        ] {
            let got = first_root(&p, from, to);
            match (got, want) {
                (Some(g), Some(w)) => assert!((g - w).abs() < 1e-12, "{from}→{to}: {g} vs {w}"),
                (g, w) => assert_eq!(g, w, "{from}→{to}"),
            }
        }
    }

    #[test]
    fn a_root_at_the_start_is_excluded_and_a_constant_has_none() {
        let p = from_roots(&[0.0, 0.5]);
        assert!((first_root(&p[..3], 0.0, 1.0).unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(first_root(&p[..3], 0.0, -1.0), None);
        assert_eq!(first_root(&[3.0, 0.0, 0.0], -1.0, 1.0), None);
        assert_eq!(first_root(&[0.0; 7], -1.0, 1.0), None);
        // A line and a parabola, in closed form.
        assert_eq!(first_root(&[-0.5, 1.0], 0.0, 1.0), Some(0.5));
        assert_eq!(first_root(&[-0.5, 1.0], 0.5, 1.0), None);
        assert!((first_root(&p[..3], 1.0, -1.0).unwrap() - 0.5).abs() < 1e-15);
        assert_eq!(
            first_root(&p[..3], 0.4, -1.0).map(|r| r.abs() < 1e-15),
            Some(true)
        );
    }

    /// Against a dense sign scan of random sextics with a root near 0.
    #[test]
    fn random_sextics_agree_with_a_sign_scan() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..2000 {
            let p: [f64; 7] = core::array::from_fn(|_| next());
            let (from, to) = (0.3 * next(), next() * 1.5);
            let scan = (1..=50_000).find_map(|k| {
                let t0 = from + (to - from) * (k - 1) as f64 / 50_000.0;
                let t = from + (to - from) * k as f64 / 50_000.0;
                (eval(&p, t0).0 * eval(&p, t).0 <= 0.0).then_some(t)
            });
            let got = first_root(&p, from, to);
            match (got, scan) {
                (Some(g), Some(s)) => assert!((g - s).abs() < 2.5e-5 * (to - from).abs(), "{p:?}"),
                (g, s) => assert_eq!(g, s, "{p:?} from {from} to {to}"),
            }
        }
    }
}
