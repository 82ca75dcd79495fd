//! Verification of computed roots: error bounds, clusters, and exact roots at zero.
//!
//! A root finder's output is only as good as the check behind it. Every root that leaves a
//! finder has passed [`verify_root`], which gives it an error bound [`Root::error`]: a radius
//! `r` such that the disc `|s - value| <= r` holds the root (or, for `multiplicity > 1`, exactly
//! `multiplicity` roots counted with multiplicity).
//!
//! # Simple roots
//! At a point `s` with computed value `h(s)`, evaluation in floating point is wrong by at most
//! about the *rounding floor* `phi(s) = K eps sum_j |p_j|(|s|) |e^{-s tau_j}| (1 + |s| tau_j)`
//! ([`rounding_floor`], `K = 4 (deg + terms)`, `eps = 2^-52`; the factor `1 + |s| tau_j` is the
//! phase error of `e^{-s tau_j}` from rounding `s tau_j`), raised for an expansion of
//! `det M(s)` to the bound on its coefficients' error
//! ([`crate::quasi_polynomial::ErrorModel`]), so the exact `|h(s)|` is at most
//! `|h(s)| + phi(s)`. The Newton-Kantorovich argument to first order puts the root within
//! `eta = (|h(s)| + phi(s)) / |h'(s)|`; the step is trusted only where the second-order term is
//! small, `|h''(s)| 2 eta <= |h'(s)| / 2`, and the reported bound is `2 eta`. Where that test
//! fails the point is treated as a cluster (next section).
//!
//! # Clusters and multiple roots
//! A multiple root of multiplicity `m` is, in floating point, a cluster of `m` roots within
//! about `(m! phi / |h^{(m)}|)^{1/m}` of its centre, which no finite-precision method can
//! resolve; two genuinely distinct close roots, on the other hand, must not be merged. Given a
//! centre `c` (where `h^{(m-1)}(c) = 0`, from Newton's method on `h^{(m-1)}`):
//! 1. *Separation*: Taylor's formula `h(c + d) ~ h(c) + h^{(m)}(c) d^m / m!` puts the cluster's
//!    members near the `m` roots `d_k` of `d^m = -m! h(c) / h^{(m)}(c)`. Newton's method on `h`
//!    from each `c + d_k`; if it gives `m` simple roots, each verified as above and farther
//!    apart than their bounds, and the argument principle on a disc around them counts exactly
//!    `m`, they are returned separately (each with a residual at rounding level).
//! 2. Otherwise the cluster is returned as one root of multiplicity `m'`, where `m'` is the
//!    argument-principle count on the smallest disc (radii growing by 4 from the cluster's
//!    expected spread) whose count is robust (every sample of `|h|` on the circle exceeds
//!    `10^3 phi`, so rounding cannot change the winding) and is the same on the disc four times
//!    larger (so the cluster is isolated). Its error bound, reported as the cluster radius, is
//!    that disc's radius.
//!
//! A cluster whose disc meets the real axis is re-centred on it (the disc `|s - Re c| <=
//! r + |Im c|`), so that a real multiple root and a close conjugate pair are counted once.
//!
//! These are floating-point checks, not interval arithmetic: the winding is sampled, and the
//! rounding floor is a model of the evaluation error, not a proof (docs/accuracy.md, "What
//! certified means").
//!
//!
//! Exact roots at zero are decided without rounding in [`crate::roots::exact_zero`].

use std::f64::consts::PI;

use num_complex::Complex64;

use super::argument::count_in_disc;
use crate::characteristic::Characteristic;
use crate::roots::vocabulary::Root;

/// The model of the evaluation error of `q` at `s` ([`Characteristic::rounding_floor`]; for a
/// quasi-polynomial see the module docs), including the error of its coefficients when they
/// were computed in floating point ([`crate::quasi_polynomial::ErrorModel`]).
pub fn rounding_floor(q: &dyn Characteristic, s: Complex64) -> f64 {
    q.rounding_floor(s)
}

/// `|h(s)| / sum_j |p_j|(|s|) |e^{-s tau_j}|`, and 0 where `h(s)` is exactly zero (the ratio is
/// 0/0 at a root at `s = 0` of a quasi-polynomial without constant terms).
pub fn relative_residual(q: &dyn Characteristic, h: Complex64, s: Complex64) -> f64 {
    if h == Complex64::new(0.0, 0.0) {
        return 0.0;
    }
    let scale = q.scale(s);
    if scale > 0.0 {
        h.norm() / scale
    } else {
        f64::INFINITY
    }
}

/// Largest multiplicity handled (the derivative evaluation supports order 16).
pub const MAX_MULTIPLICITY: usize = 15;

/// What [`verify_root`] returns: the verified roots (none when the point is not a root, several
/// when a suspected cluster separates) and the evaluations spent.
#[derive(Debug, Clone, Default)]
pub struct Verification {
    /// The verified roots.
    pub roots: Vec<Root>,
    /// Evaluations of `h` and its derivatives spent.
    pub evaluations: u64,
}

/// The error bound of a simple root at `s` (module docs), or `None` when the second-order test
/// fails (the point is then a cluster candidate).
fn simple_bound(q: &dyn Characteristic, s: Complex64, ev: &mut u64) -> Option<(f64, Complex64)> {
    let mut d = [Complex64::new(0.0, 0.0); 3];
    q.derivatives(s, 2, &mut d);
    *ev += 1;
    let dh = d[1].norm();
    if dh == 0.0 || !dh.is_finite() || !d[0].is_finite() {
        return None;
    }
    let eta = (d[0].norm() + rounding_floor(q, s)) / dh;
    (d[2].norm() * 2.0 * eta <= 0.5 * dh).then_some((2.0 * eta, d[0]))
}

/// Verifies the point `s` that Newton's method reached, with multiplicity estimate `m`
/// (module docs). `residual_tolerance` is the largest relative residual accepted for a simple
/// root.
pub fn verify_root(
    q: &dyn Characteristic,
    s: Complex64,
    m: usize,
    residual_tolerance: f64,
) -> Verification {
    let mut v = Verification::default();
    if !s.is_finite() {
        return v;
    }
    if m <= 1 {
        if let Some((err, h)) = simple_bound(q, s, &mut v.evaluations) {
            let residual = relative_residual(q, h, s);
            if residual <= residual_tolerance {
                let root = Root {
                    value: s,
                    residual,
                    multiplicity: 1,
                    error: err,
                };
                v.roots = vec![on_axis(q, root, &mut v.evaluations)];
            }
            return v;
        }
    }
    let m = m.clamp(2, MAX_MULTIPLICITY);
    v.roots = verify_cluster(q, s, m, residual_tolerance, &mut v.evaluations);
    v
}

/// A simple root whose bound reaches the real axis: re-centred there and counted, so that a
/// real root is reported as real (`Im = 0`) and a conjugate pair closer than its bounds as a
/// cluster of two.
fn on_axis(q: &dyn Characteristic, root: Root, ev: &mut u64) -> Root {
    if root.value.im == 0.0 || root.value.im.abs() > root.error {
        return root;
    }
    let centre = Complex64::new(root.value.re, 0.0);
    let radius = root.error + root.value.im.abs();
    match robust_count(q, centre, radius, ev) {
        Some(1) => Root {
            value: centre,
            residual: relative_residual(q, q.eval(centre), centre),
            multiplicity: 1,
            error: radius,
        },
        Some(c) if c >= 2 => Root {
            value: centre,
            residual: relative_residual(q, q.eval(centre), centre),
            multiplicity: c,
            error: radius,
        },
        _ => root,
    }
}

/// The argument-principle count in `|s - centre| < radius`, only when no sample on the circle
/// is within `10^3` rounding floors of zero (so that rounding cannot change the winding).
pub(crate) fn robust_count(
    q: &dyn Characteristic,
    centre: Complex64,
    radius: f64,
    ev: &mut u64,
) -> Option<usize> {
    count_in_disc(q, centre, radius, 64, 1e3, ev)
}

fn verify_cluster(
    q: &dyn Characteristic,
    centre: Complex64,
    m: usize,
    residual_tolerance: f64,
    ev: &mut u64,
) -> Vec<Root> {
    let centre = polish_centre(q, centre, m, ev);
    let mut d = [Complex64::new(0.0, 0.0); 17];
    q.derivatives(centre, m, &mut d);
    *ev += 1;
    let fact: f64 = (1..=m).map(|k| k as f64).product();
    let hm = d[m];
    let scale_s = 1.0 + centre.norm();
    // The cluster's expected spread, from h(c) + h^{(m)}(c) d^m / m! = 0.
    let target = if hm != Complex64::new(0.0, 0.0) && hm.is_finite() {
        -d[0] * fact / hm
    } else {
        Complex64::new(0.0, 0.0)
    };
    let spread = target.norm().powf(1.0 / m as f64);
    // 1. Separation.
    if spread > 0.0 && spread.is_finite() && spread < 0.05 * scale_s {
        let phase0 = target.arg() / m as f64;
        let mut members: Vec<Root> = Vec::new();
        for k in 0..m {
            let start =
                centre + Complex64::from_polar(spread, phase0 + 2.0 * PI * k as f64 / m as f64);
            if let Some(r) = plain_newton(q, start, ev) {
                if let Some((err, h)) = simple_bound(q, r, ev) {
                    let residual = relative_residual(q, h, r);
                    if residual <= residual_tolerance.min(1e-10) {
                        members.push(Root {
                            value: r,
                            residual,
                            multiplicity: 1,
                            error: err,
                        });
                    }
                }
            }
        }
        let distinct = members.len() == m
            && members.iter().enumerate().all(|(i, a)| {
                members[i + 1..]
                    .iter()
                    .all(|b| (a.value - b.value).norm() > 4.0 * (a.error + b.error))
            });
        if distinct {
            let reach = members
                .iter()
                .map(|r| (r.value - centre).norm() + r.error)
                .fold(0.0, f64::max);
            if robust_count(q, centre, 1.5 * reach, ev) == Some(m) {
                return members
                    .into_iter()
                    .map(|r| on_axis(q, r, ev))
                    .collect::<Vec<_>>();
            }
        }
    }
    // 2. One cluster, counted on the smallest robust disc whose count is stable.
    let first = (2.0 * spread).max(1e-14 * scale_s);
    let first = if first.is_finite() {
        first
    } else {
        1e-14 * scale_s
    };
    let mut radius = first;
    let mut previous: Option<(f64, usize)> = None;
    while radius <= 0.25 * scale_s {
        let c = robust_count(q, centre, radius, ev);
        if let (Some((r0, c0)), Some(c1)) = (previous, c) {
            if c0 == c1 && c0 >= 1 {
                let (centre, r0) = tighten(q, centre, r0, c0, ev);
                return cluster_root(q, centre, c0, r0, residual_tolerance, ev)
                    .into_iter()
                    .collect();
            }
        }
        previous = match c {
            Some(c) if c >= 1 => Some((radius, c)),
            _ => None,
        };
        radius *= 4.0;
    }
    Vec::new()
}

/// Re-centres a cluster of `count` roots in the disc of `radius` about `centre` on its
/// centroid, `(1 / 2 pi i count) \oint s h'(s) / h(s) ds` (the trapezoidal rule on the circle,
/// which converges geometrically for roots well inside), and shrinks the disc about it while
/// the robust count stays `count` and the new disc lies inside the old one.
fn tighten(
    q: &dyn Characteristic,
    centre: Complex64,
    radius: f64,
    count: usize,
    ev: &mut u64,
) -> (Complex64, f64) {
    let n = 128;
    let mut sum = Complex64::new(0.0, 0.0);
    for k in 0..n {
        let w = Complex64::from_polar(radius, 2.0 * PI * k as f64 / n as f64);
        let s = centre + w;
        let (h, dh) = q.eval_with_derivative(s);
        *ev += 1;
        if h == Complex64::new(0.0, 0.0) || !h.is_finite() || !dh.is_finite() {
            return (centre, radius);
        }
        sum += s * dh / h * w;
    }
    let centroid = sum / (n as f64 * count as f64);
    let shift = (centroid - centre).norm();
    if !centroid.is_finite() || shift >= 0.5 * radius {
        return (centre, radius);
    }
    let (mut best_c, mut best_r) = (centre, radius);
    let mut r = 0.5 * radius;
    while r > 1e-15 * (1.0 + centroid.norm()) && shift + r <= radius {
        if robust_count(q, centroid, r, ev) != Some(count) {
            break;
        }
        best_c = centroid;
        best_r = r;
        r *= 0.5;
    }
    // Newton's centre (a root of h^{(m-1)}) is the more accurate one for a true multiple root:
    // keep it when its disc of the tightened radius holds the cluster as well.
    if best_c != centre && robust_count(q, centre, best_r, ev) == Some(count) {
        return (centre, best_r);
    }
    (best_c, best_r)
}

/// The root for a cluster of `count` roots in the disc of `radius` about `centre`.
fn cluster_root(
    q: &dyn Characteristic,
    centre: Complex64,
    count: usize,
    radius: f64,
    residual_tolerance: f64,
    ev: &mut u64,
) -> Option<Root> {
    if count == 1 {
        // An isolated simple root after all: polish it as one.
        let r = plain_newton(q, centre, ev)?;
        let (err, h) = simple_bound(q, r, ev)?;
        let residual = relative_residual(q, h, r);
        return (residual <= residual_tolerance && (r - centre).norm() <= radius).then(|| {
            on_axis(
                q,
                Root {
                    value: r,
                    residual,
                    multiplicity: 1,
                    error: err,
                },
                ev,
            )
        });
    }
    let h = q.eval(centre);
    *ev += 1;
    let root = Root {
        value: centre,
        residual: relative_residual(q, h, centre),
        multiplicity: count,
        error: radius,
    };
    if centre.im == 0.0 || centre.im.abs() > radius {
        return Some(root);
    }
    // The disc meets the real axis: count the conjugate-symmetric disc centred on it.
    let axis = Complex64::new(centre.re, 0.0);
    let r2 = radius + centre.im.abs();
    let c2 = robust_count(q, axis, r2, ev)?;
    Some(Root {
        value: axis,
        residual: relative_residual(q, q.eval(axis), axis),
        multiplicity: c2,
        error: r2,
    })
}

/// Newton's method on `h^{(m-1)}` from `centre` until its steps stop decreasing: the centre
/// of an `m`-fold cluster, where that derivative has a simple root. The start is kept if the
/// iteration wanders off (farther than `1e-3 (1 + |centre|)`).
fn polish_centre(q: &dyn Characteristic, centre: Complex64, m: usize, ev: &mut u64) -> Complex64 {
    let mut d = [Complex64::new(0.0, 0.0); 17];
    let mut s = centre;
    let mut prev = f64::INFINITY;
    for _ in 0..30 {
        q.derivatives(s, m, &mut d);
        *ev += 1;
        let (g, dg) = (d[m - 1], d[m]);
        if g == Complex64::new(0.0, 0.0) || dg == Complex64::new(0.0, 0.0) || !dg.is_finite() {
            break;
        }
        let step = g / dg;
        let size = step.norm();
        if size.is_nan() || size >= prev {
            break;
        }
        s -= step;
        prev = size;
        if size <= 1e-16 * (1.0 + s.norm()) {
            break;
        }
    }
    if s.is_finite() && (s - centre).norm() <= 1e-3 * (1.0 + centre.norm()) {
        s
    } else {
        centre
    }
}

/// Newton's method on `h` alone (no multiplicity detection), to a relative step of `1e-15` or
/// until the steps stall at the noise level (below `1e-8` relative and no longer halving).
fn plain_newton(q: &dyn Characteristic, start: Complex64, ev: &mut u64) -> Option<Complex64> {
    let mut s = start;
    let mut prev = f64::INFINITY;
    for _ in 0..50 {
        let (h, dh) = q.eval_with_derivative(s);
        *ev += 1;
        if h == Complex64::new(0.0, 0.0) {
            return Some(s);
        }
        if dh == Complex64::new(0.0, 0.0) || !dh.is_finite() || !h.is_finite() {
            return None;
        }
        let step = h / dh;
        s -= step;
        if !s.is_finite() {
            return None;
        }
        let size = step.norm();
        if size <= 1e-15 * (1.0 + s.norm())
            || (size < 1e-8 * (1.0 + s.norm()) && size >= 0.5 * prev)
        {
            return Some(s);
        }
        prev = size;
    }
    None
}
