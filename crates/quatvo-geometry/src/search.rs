//! The smallest free |α| over a plane set, for [`crate::avoid()`]: half-plane
//! by half-plane, and lazily.
//!
//! Each plane δ has two half-planes, α > 0 and α < 0. Each half-plane's
//! value is its first α (from 0, that way) outside every VO, or none within
//! α_max. The choice is defined on those values: the smallest |α| = m, and
//! among the half-planes within [`TIE_RAD`] of m, the earliest plane, and in
//! it +α.
//!
//! The half-planes are taken in the order of a first-order estimate of
//! their value ([`Cones::estimates`]). The first is solved by the walk
//! ([`exit_toward`]). Every other is then either shown beaten or solved.
//! It is shown beaten when one cone that blocks α = 0 blocks the whole arc
//! out to the best value so far plus about 3·`TIE_RAD`
//! ([`BoundaryQuartic::blocks_between`], a Bernstein bound); its value is
//! then at least m + `TIE_RAD`, so skipping it never changes the choice.
//!
//! In the walk, each cone's exit is found fast where it can be: Halley's
//! method on its boundary quartic from an estimate, the root polished on
//! the exact boundary function and stepped outside, then shown to be the
//! first exit by the same Bernstein bound ([`fast_exit`]). Where that fails,
//! the quartic's roots are isolated in full (its monotone pieces, from the
//! closed-form cubic of its derivative). Conventions: n-frame, m/s, rad;
//! t = tan(α/2).

use crate::circles::BoundaryQuartic;
use crate::cone::VoCone;
use crate::cones::{Cones, Lead, TIE_RAD, margin_gradient};
use crate::plane::{AvoidancePlane, SFrame};
use crate::poly::{eval, eval2};
use crate::velocity::{
    blocked_arcs, blocks, boundary_quartic, direction_t, exit_from, root_toward, step_outside,
};
use arrayvec::ArrayVec;
use glam::DVec3;

/// The most planes one plane set may hold.
pub const MAX_PLANES: usize = 32;

/// A free candidate of one half-plane: α (rad), t = tan(α/2) and its
/// velocity (n-frame, m/s), the very vector found outside every cone.
pub(crate) type Free = (f64, f64, DVec3);

/// What is known of one half-plane's value.
#[derive(Clone, Copy, PartialEq)]
enum Known {
    /// Not looked at yet.
    Unknown,
    /// Shown unable to come within [`TIE_RAD`] of the best value.
    Beaten,
    /// Solved (the value, if any, is in the list of free candidates).
    Solved,
}

/// The smallest free |α| over `planes` (at most [`MAX_PLANES`]) for the
/// ownship frame `frame` at `speed`: `(δ, α, velocity)`, or `None` when no
/// half-plane has a free α within ±α_max. Half-plane `2k` is plane k's
/// α > 0 side, `2k + 1` its α < 0 side.
pub(crate) fn best_free(
    cones: &Cones,
    frame: &SFrame,
    speed: f64,
    planes: &[f64],
    alpha_max: f64,
) -> Option<(f64, f64, DVec3)> {
    let mut built: ArrayVec<AvoidancePlane, MAX_PLANES> = ArrayVec::new();
    for &d in planes.iter().take(MAX_PLANES) {
        built.push(AvoidancePlane::new(frame, d));
    }
    let mut known = [Known::Unknown; 2 * MAX_PLANES];
    // The free candidates found, with their half-planes, in search order.
    let mut found: ArrayVec<(usize, Free), { 2 * MAX_PLANES }> = ArrayVec::new();
    let order = search_order(cones, &built, speed);
    let mut bound = Bound::new(alpha_max);
    for &i in &order[..2 * built.len()] {
        let i = i as usize;
        let k = i / 2;
        if known[i] == Known::Unknown && bound.best.is_finite() {
            let open = [2 * k, 2 * k + 1].map(|j| known[j] == Known::Unknown);
            let shown = beaten(cones, &built[k], bound.t_end(), open);
            for (j, b) in [(2 * k, shown[0]), (2 * k + 1, shown[1])] {
                if b {
                    known[j] = Known::Beaten;
                }
            }
        }
        if known[i] != Known::Unknown {
            continue;
        }
        known[i] = Known::Solved;
        if let Some(v) = half_value(cones, &built[k], speed, side(i), alpha_max, bound.t_max) {
            bound.lower_to(v.0, v.1);
            found.push((i, v));
        }
    }
    // The earliest half-plane within TIE_RAD of the smallest |α|.
    found
        .iter()
        .filter(|(_, v)| v.0.abs() < bound.best + TIE_RAD)
        .min_by_key(|(i, _)| *i)
        .map(|&(i, (a, _, v))| (planes[i / 2], a, v))
}

/// The side of half-plane `i`: +1 for α > 0 (even), −1 for α < 0 (odd).
pub(crate) fn side(i: usize) -> f64 {
    if i % 2 == 0 { 1.0 } else { -1.0 }
}

/// The half-planes of `planes` in the order of their estimates
/// ([`Cones::estimates`]; ties to the lower index). Only the first
/// `2·planes.len()` entries are meaningful.
fn search_order(cones: &Cones, planes: &[AvoidancePlane], speed: f64) -> [u8; 2 * MAX_PLANES] {
    let mut est: ArrayVec<f64, { 2 * MAX_PLANES }> = ArrayVec::new();
    for plane in planes {
        let (up, down) = cones.estimates(plane, speed);
        est.push(up);
        est.push(down);
    }
    order_of(&est)
}

/// The indices of `est` (at most 2·[`MAX_PLANES`], never NaN) in
/// increasing order of their values, ties to the lower index; the entries
/// past `est.len()` are meaningless.
pub(crate) fn order_of(est: &[f64]) -> [u8; 2 * MAX_PLANES] {
    let mut order = [0u8; 2 * MAX_PLANES];
    // Insertion sort (a handful of entries).
    for i in 0..est.len().min(2 * MAX_PLANES) {
        let mut j = i;
        while j > 0 && est[order[j - 1] as usize] > est[i] {
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = i as u8;
    }
    order
}

/// The best free |α| found so far and the arc it asks a cone to block.
struct Bound {
    /// The smallest free |α| found, rad (∞ before the first).
    best: f64,
    /// Its |t| = |tan(α/2)|.
    best_t: f64,
    /// tan(α_max/2).
    t_max: f64,
}

impl Bound {
    fn new(alpha_max: f64) -> Self {
        Self {
            best: f64::INFINITY,
            best_t: f64::INFINITY,
            t_max: half_tan(alpha_max),
        }
    }

    /// A free candidate (α, t = tan(α/2)) found.
    fn lower_to(&mut self, alpha: f64, t: f64) {
        if alpha.abs() < self.best {
            (self.best, self.best_t) = (alpha.abs(), t.abs());
        }
    }

    /// The t out to which a half-plane must be blocked to be beaten:
    /// `|t_best| + 1.5·TIE_RAD·(1 + t_best²)`, whose α = 2 atan t is
    /// `best + 3·TIE_RAD` to first order (dα/dt = 2/(1 + t²)), so a value
    /// past it is at least `best + TIE_RAD` after any rounding; capped at
    /// tan(α_max/2) (beyond which a half-plane has no value at all).
    fn t_end(&self) -> f64 {
        let t = self.best_t;
        (t + 1.5 * TIE_RAD * (1.0 + t * t)).min(self.t_max)
    }
}

/// `tan(alpha_max/2)`, remembered per thread for the last α_max (every
/// decision of a run asks for the same one).
fn half_tan(alpha_max: f64) -> f64 {
    use std::cell::Cell;
    thread_local! {
        static LAST: Cell<(u64, f64)> = const { Cell::new((u64::MAX, f64::NAN)) };
    }
    LAST.with(|last| {
        let (bits, t) = last.get();
        if bits == alpha_max.to_bits() {
            return t;
        }
        let t = (0.5 * alpha_max).tan();
        last.set((alpha_max.to_bits(), t));
        t
    })
}

/// For the two half-planes of `plane` (α > 0, α < 0) that are `open`:
/// whether each is shown beaten, that is, some cone that blocks α = 0
/// blocks the whole arc out to ±`t_end` ([`BoundaryQuartic::blocks_between`]).
/// Each such cone's quartic serves both sides.
pub(crate) fn beaten(
    cones: &Cones,
    plane: &AvoidancePlane,
    t_end: f64,
    open: [bool; 2],
) -> [bool; 2] {
    let mut shown = [false; 2];
    for c in cones.leads() {
        let Some(q) = c.circles.quartic(plane) else {
            continue;
        };
        for (s, (o, t)) in shown.iter_mut().zip([(open[0], t_end), (open[1], -t_end)]) {
            *s = *s || (o && q.blocks_between(0.0, t));
        }
        if shown[0] == open[0] && shown[1] == open[1] {
            break;
        }
    }
    shown
}

/// The value of one half-plane: its first α outside every cone, or `None`
/// within ±α_max. The walk ([`exit_toward`]), or the union of every cone's
/// arcs in the plane when the walk cannot decide.
fn half_value(
    cones: &Cones,
    plane: &AvoidancePlane,
    speed: f64,
    dir: f64,
    alpha_max: f64,
    t_max: f64,
) -> Option<Free> {
    match exit_toward(cones, plane, speed, dir, t_max) {
        Ok(t) => t.map(|t| (2.0 * t.atan(), t, direction_t(plane, t).0 * speed)),
        Err(()) => {
            let (below, above) = free_by_union(cones, plane, speed, alpha_max);
            let a = if dir > 0.0 { above } else { below };
            a.map(|a| (a, (0.5 * a).tan(), plane.velocity(a, speed)))
        }
    }
}

/// For a cone that [`blocks`] the candidate at `t0` (t = tan(α/2)) in
/// `plane`: its exit past `t0` in direction `dir` (±1), found fast.
/// Halley's method on its boundary quartic from a first-order estimate
/// (margin over its rate of decrease along the circle; eight samples of the
/// quartic where that fails), polished and stepped outside ([`exit_from`]),
/// then shown to be the first exit by a Bernstein bound:
/// the cone blocks every candidate from `t0` to within 10⁻⁹·(1 + |t|) of
/// it. `None` when any step fails; the caller then isolates the root in
/// full.
pub(crate) fn fast_exit(
    cone: &VoCone,
    lead: Option<&Lead>,
    plane: &AvoidancePlane,
    speed: f64,
    t0: f64,
    dir: f64,
    t_max: f64,
) -> Option<f64> {
    let q = match lead {
        Some(l) => l.circles.quartic(plane)?,
        None => BoundaryQuartic::new(cone, plane, speed)?,
    };
    let step = match lead {
        // At t0 = 0 the lead's margin and gradient are known.
        Some(l) => l.estimate(plane, speed, dir),
        None => first_order_step(cone, plane, speed, t0, dir),
    };
    let seed = if step < 2.0 {
        // tan(α0/2 + dir·step/2) from t0 = tan(α0/2).
        let x = 0.5 * step;
        let tau = dir * (x + x * x * x / 3.0);
        (t0 + tau) / (1.0 - t0 * tau)
    } else {
        sampled_seed(&q.p, t0, dir, t_max)?
    };
    let root = newton_from(&q.p, seed, dir)?;
    if !((root - t0) * dir > 0.0 && root.abs() < t_max) {
        return None;
    }
    let e = exit_from(cone, plane, speed, Some(root), t0, dir, t_max)?;
    let inner = e - dir * 1e-9 * (1.0 + e.abs());
    ((inner - t0) * dir <= 0.0 || q.blocks_between(t0, inner)).then_some(e)
}

/// The first-order estimate of how far α must turn from `t0` (t =
/// tan(α/2)) in direction `dir` for `cone` to stop blocking: its margin
/// over its rate of decrease along the circle, rad (∞ where it grows).
fn first_order_step(cone: &VoCone, plane: &AvoidancePlane, speed: f64, t0: f64, dir: f64) -> f64 {
    let (u, du_dt) = direction_t(plane, t0);
    let v = u * speed;
    // dα/dt = 2/(1 + t²).
    let du_dalpha = du_dt * (0.5 * (1.0 + t0 * t0));
    let rate = -dir * speed * margin_gradient(cone, v).dot(du_dalpha);
    if rate > 0.0 {
        cone.margin(v) / rate
    } else {
        f64::INFINITY
    }
}

/// A seed for the first root of the quartic `p` past `t0` in direction
/// `dir`, where the first-order estimate fails: eight samples out to
/// ±`t_max`, and false position in the first interval where `p` changes
/// sign. `None` if it does not (the full isolation then decides).
fn sampled_seed(p: &[f64; 5], t0: f64, dir: f64, t_max: f64) -> Option<f64> {
    let value = |t: f64| eval(p, t).0;
    let h = dir * (t_max - dir * t0) / 8.0;
    let (mut a, mut fa) = (t0, value(t0));
    for k in 1..=8 {
        let b = t0 + h * k as f64;
        let fb = value(b);
        if fb <= 0.0 {
            let seed = a - fa * (b - a) / (fb - fa);
            return seed.is_finite().then_some(seed);
        }
        (a, fa) = (b, fb);
    }
    None
}

/// A root of `p` by Halley's method from `t`, in at most 12 steps, where
/// `p` falls through zero in direction `dir` (a crossing out of the cone);
/// `None` otherwise. It stops after a step below 10⁻⁵·(1 + |t|), which
/// leaves an error near its cube (cubic convergence); [`exit_from`] then
/// polishes the root on the exact boundary function.
fn newton_from(p: &[f64; 5], mut t: f64, dir: f64) -> Option<f64> {
    for _ in 0..12 {
        // f, f' and f''/2.
        let (f, d, dd) = eval2(p, t);
        let denom = d * d - f * dd;
        if !(denom != 0.0 && d != 0.0) {
            return None;
        }
        let step = f * d / denom;
        t -= step;
        if step.abs() <= 1e-5 * (1.0 + t.abs()) {
            return (d * dir < 0.0 && t.is_finite()).then_some(t);
        }
    }
    None
}

/// The first t (= tan(α/2)) from 0 in direction `dir` (±1) that no cone
/// blocks: from t = 0 (blocked), each cone that blocks the current t moves
/// it to the end of its blocked arc (the nearest root of its quartic that
/// way), until none blocks. Every point passed is blocked by the cone that
/// moved past it, so no free point is skipped; only cones that block a
/// point on the way are solved. Returns `Err(())` if a quartic vanishes or
/// the walk does not settle, `Ok(None)` if the walk reaches ±α_max.
pub(crate) fn exit_toward(
    cones: &Cones,
    plane: &AvoidancePlane,
    speed: f64,
    dir: f64,
    t_max: f64,
) -> Result<Option<f64>, ()> {
    let mut t = 0.0;
    let mut v = plane.x * speed;
    // The cone that moved t last: known to be left at t.
    let mut left = usize::MAX;
    for _ in 0..4 * cones.len() + 8 {
        let mut moved = false;
        for (i, c) in cones.iter().enumerate() {
            // At t = 0 every plane's candidate is x̂_s·speed: known per cone.
            let blocked = if t == 0.0 {
                cones.at_zero(i)
            } else {
                i != left && blocks(c, v)
            };
            if !blocked {
                continue;
            }
            let lead = if t == 0.0 { cones.lead_of(i) } else { None };
            let exit = match fast_exit(c, lead, plane, speed, t, dir, t_max) {
                Some(e) => Some(e),
                None => {
                    let p = boundary_quartic(c, plane, speed).ok_or(())?;
                    let root = root_toward(&p, t, dir, t_max);
                    exit_from(c, plane, speed, root, t, dir, t_max)
                }
            };
            match exit {
                Some(e) => t = e,
                None => return Ok(None),
            }
            v = direction_t(plane, t).0 * speed;
            left = i;
            moved = true;
        }
        if !moved {
            return Ok(Some(t));
        }
    }
    Err(())
}

/// The free α nearest 0 below and above it in one plane, from the union of
/// every cone's blocked arcs: `(below, above)`.
fn free_by_union(
    cones: &Cones,
    plane: &AvoidancePlane,
    speed: f64,
    alpha_max: f64,
) -> (Option<f64>, Option<f64>) {
    const MAX_ARCS: usize = 3 * crate::cones::MAX_INTRUDERS;
    let mut arcs: ArrayVec<(f64, f64), MAX_ARCS> = ArrayVec::new();
    for c in cones.iter() {
        for &a in blocked_arcs(c, plane, speed, alpha_max).as_slice() {
            // At most three arcs per cone: never full.
            let _ = arcs.try_push(a);
        }
    }
    let arcs = arcs.as_mut_slice();
    arcs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
    // Merge the sorted arcs; keep the merged interval that contains α = 0.
    let mut component = None;
    let mut current: Option<(f64, f64)> = None;
    for &(a, b) in arcs.iter() {
        current = match current {
            Some((l, h)) if a <= h => Some((l, h.max(b))),
            done => {
                component = component.or(done.filter(|&(l, h)| l <= 0.0 && 0.0 <= h));
                Some((a, b))
            }
        };
    }
    component = component.or(current.filter(|&(l, h)| l <= 0.0 && 0.0 <= h));
    // None: the arcs missed v_UAV by a rounding; leave from α = 0 itself.
    let (lo, hi) = component.unwrap_or((0.0, 0.0));
    let outside = |a: f64, dir: f64| leave_all(cones, plane, speed, a, dir, alpha_max);
    (
        (lo > -alpha_max)
            .then_some(lo)
            .and_then(|a| outside(a, -1.0)),
        (hi < alpha_max).then_some(hi).and_then(|a| outside(a, 1.0)),
    )
}

/// `alpha` if its velocity is outside every cone; else the first point
/// outside in direction `dir` (±1, away from α = 0), by
/// [`step_outside`] (the arcs' ends are polished roots, which can sit a
/// hair inside). `None` beyond ±α_max.
fn leave_all(
    cones: &Cones,
    plane: &AvoidancePlane,
    speed: f64,
    alpha: f64,
    dir: f64,
    alpha_max: f64,
) -> Option<f64> {
    // A hair of slack so that α = ±α_max itself can be the answer.
    let limit = alpha_max * (1.0 + 1e-15) + f64::MIN_POSITIVE;
    step_outside(alpha, dir, limit, |a| {
        cones.blocks(plane.velocity(a, speed))
    })
}
