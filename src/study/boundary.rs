//! Stability boundary curves of a two-parameter family, traced by pseudo-arclength continuation.
//!
//! # Curves
//! A root of `h(s; x, y)` on the imaginary axis at `s = i omega` satisfies, for `omega > 0`
//! (a crossing pair, a Hopf curve),
//! `F(x, y, omega) = (Re h(i omega; x, y), Im h(i omega; x, y)) = 0`: two real equations in three
//! unknowns, a curve in `(x, y, omega)` (the D-subdivision / stability crossing curves: Neimark
//! 1949; Michiels & Niculescu, *Stability and Stabilization of Time-Delay Systems*, SIAM 2007,
//! ch. 4; Gu, Niculescu & Chen, J. Math. Anal. Appl. 311, 2005). For a real root through zero,
//! `h(0; x, y) = 0` is one real equation (its imaginary part vanishes identically for real
//! data), a curve in the plane; it is traced with the same machinery as the system
//! `(h(0; x, y), omega) = 0`.
//!
//! `h`, `dh/ds` and the parameter derivatives come from [`Family2::sample`]: for a linear
//! system `h = det M(s)` (an expansion or an LU determinant, as the family evaluates it), so
//! `F = 0` is `M(i omega; x, y)` singular.
//!
//! # Continuation
//! The unknowns are scaled to the box, `u = ((x - x_min)/L_x, (y - y_min)/L_y, omega/W)`.
//! Pseudo-arclength (Keller 1977; Allgower & Georg, *Introduction to Numerical Continuation
//! Methods*, SIAM 2003, ch. 2): the tangent `t` is the cross product of the two rows of the
//! Jacobian `dF/du` (oriented like the previous one), the predictor `u + ds t`, and Newton
//! corrects on `(F(u), t . (u - u_pred)) = 0`. `dF/domega` is `i h'(s)`; the parameter
//! derivatives are the family's ([`Family2::sample`]: central differences at the fixed `s`
//! with steps `1e-7` of the box, or closed forms). The step `ds` halves when Newton fails or the tangent turns more than
//! [`TraceOptions::max_turn`], and grows after quick convergence.
//!
//! A curve ends where it leaves the box (the last point is solved on the box edge), where
//! `omega` reaches 0 (a Hopf curve meeting the real-root curve), where the family stops
//! existing, or after [`TraceOptions::max_points`]; it is closed when it returns to its first
//! point. Seeds come from the grid rows ([`crate::study::chart::seeds`]); a seed is first solved
//! on the curve along its row and skipped when it lies on a curve already traced.
//!
//! # Confirmation
//! Every traced point is confirmed by an argument-principle count
//! (`spectral::roots::count_roots`) on a small box around `i omega` (half-width
//! [`TraceOptions::confirm_radius`] `max(1, omega)`) that straddles the axis: it must hold
//! exactly the one root traced (two when `omega` is below the box, a pair). The count is of
//! [`Family2::at`]'s characteristic function, the one the grid certifies, whatever
//! [`Family2::sample`] evaluates.

use nalgebra::{Matrix3, Vector3};
use num_complex::Complex64;
use rayon::prelude::*;
use spectral::roots::{count_roots, ArgumentOptions, Region};

use crate::study::plane::{Axis, Family2, Seed};

/// Newton steps below this (in units of the box) that stop decreasing are at the rounding floor.
const NEWTON_FLOOR: f64 = 1e-10;

/// Options of the tracing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TraceOptions {
    /// First step, in units of the box.
    pub initial_step: f64,
    /// Largest step.
    pub max_step: f64,
    /// Smallest step before a curve is given up.
    pub min_step: f64,
    /// Largest angle between successive tangents (radians).
    pub max_turn: f64,
    /// Most points on one curve.
    pub max_points: usize,
    /// Relative half-width of the confirmation box.
    pub confirm_radius: f64,
    /// Count roots at every traced point (false: skip the confirmation).
    pub confirm: bool,
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            initial_step: 0.01,
            max_step: 0.02,
            min_step: 1e-7,
            max_turn: 0.2,
            max_points: 5000,
            confirm_radius: 1e-3,
            confirm: true,
        }
    }
}

/// Which kind of axis crossing a curve holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveKind {
    /// A pair `+- i omega`, `omega > 0`.
    Hopf,
    /// A real root at `s = 0`.
    Real,
}

/// A traced boundary curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Boundary {
    /// Hopf or real-root curve.
    pub kind: CurveKind,
    /// `[x, y, omega]` along the curve.
    pub points: Vec<[f64; 3]>,
    /// True when the curve returns to its first point.
    pub closed: bool,
    /// Per point, whether the root count confirmed it (module docs).
    pub confirmed: Vec<bool>,
}

/// Evaluations of `F` on one curve.
struct Curve<'a> {
    family: &'a dyn Family2,
    x: &'a Axis,
    y: &'a Axis,
    kind: CurveKind,
    /// Scale of omega.
    w: f64,
    /// Scale of `h`.
    scale: f64,
}

impl Curve<'_> {
    fn params(&self, u: &Vector3<f64>) -> (f64, f64, f64) {
        (
            self.x.min + u[0] * (self.x.max - self.x.min),
            self.y.min + u[1] * (self.y.max - self.y.min),
            u[2] * self.w,
        )
    }

    fn s(&self, omega: f64) -> Complex64 {
        match self.kind {
            CurveKind::Hopf => Complex64::new(0.0, omega),
            CurveKind::Real => Complex64::new(0.0, 0.0),
        }
    }

    /// `F(u)` and its Jacobian rows.
    fn eval(&self, u: &Vector3<f64>) -> Option<(Vector3<f64>, [Vector3<f64>; 2])> {
        let (x, y, omega) = self.params(u);
        let s = self.s(omega);
        let lx = self.x.max - self.x.min;
        let ly = self.y.max - self.y.min;
        let sample = self.family.sample(x, y, s, 1e-7 * lx, 1e-7 * ly).ok()??;
        if !sample.is_finite() {
            return None;
        }
        let (h, dh) = (sample.h, sample.dh_ds);
        let hx = sample.dh_dx * lx;
        let hy = sample.dh_dy * ly;
        let k = 1.0 / self.scale;
        match self.kind {
            CurveKind::Hopf => {
                // dh/domega = i h'(s), times W for the scaled unknown.
                let hw = Complex64::new(0.0, 1.0) * dh * self.w;
                Some((
                    Vector3::new(h.re * k, h.im * k, 0.0),
                    [
                        Vector3::new(hx.re * k, hy.re * k, hw.re * k),
                        Vector3::new(hx.im * k, hy.im * k, hw.im * k),
                    ],
                ))
            }
            CurveKind::Real => Some((
                Vector3::new(h.re * k, u[2], 0.0),
                [
                    Vector3::new(hx.re * k, hy.re * k, 0.0),
                    Vector3::new(0.0, 0.0, 1.0),
                ],
            )),
        }
    }

    /// Newton on `(F(u), g(u)) = 0`, `g` linear: `g(u) = a . u - b`.
    /// Converged when the step is at rounding level, or has stopped decreasing below
    /// [`NEWTON_FLOOR`] (the rounding of `h` itself, e.g. of an expanded determinant).
    fn newton(
        &self,
        mut u: Vector3<f64>,
        a: Vector3<f64>,
        b: f64,
    ) -> Option<(Vector3<f64>, usize)> {
        let mut previous = f64::INFINITY;
        for it in 0..30 {
            let (f, [r1, r2]) = self.eval(&u)?;
            let m = Matrix3::from_rows(&[r1.transpose(), r2.transpose(), a.transpose()]);
            let rhs = Vector3::new(f[0], f[1], a.dot(&u) - b);
            let du = m.lu().solve(&rhs)?;
            let step = du.norm();
            if step < NEWTON_FLOOR && step > 0.5 * previous {
                // Stagnating at the rounding floor: the last iterate is as good as it gets.
                return Some((u, it + 1));
            }
            u -= du;
            if !u.iter().all(|v| v.is_finite()) {
                return None;
            }
            if step < 1e-14 * (1.0 + u.norm()) {
                return Some((u, it + 1));
            }
            if it > 8 && step > 1e-8 {
                return None;
            }
            previous = step;
        }
        (previous < NEWTON_FLOOR).then_some((u, 30))
    }

    fn tangent(&self, u: &Vector3<f64>, previous: Option<&Vector3<f64>>) -> Option<Vector3<f64>> {
        let (_, [r1, r2]) = self.eval(u)?;
        let t = r1.cross(&r2);
        let n = t.norm();
        if !(n > 0.0 && n.is_finite()) {
            return None;
        }
        let t = t / n;
        Some(match previous {
            Some(p) if p.dot(&t) < 0.0 => -t,
            _ => t,
        })
    }

    fn inside(u: &Vector3<f64>) -> bool {
        (0.0..=1.0).contains(&u[0]) && (0.0..=1.0).contains(&u[1])
    }

    /// The point where the segment `a -> b` (a inside, b outside) leaves the box, on the curve.
    fn edge_point(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> Option<Vector3<f64>> {
        // Which edge is crossed first along the segment.
        let mut best: Option<(f64, usize, f64)> = None;
        for k in 0..2 {
            for edge in [0.0, 1.0] {
                let d = b[k] - a[k];
                if d == 0.0 {
                    continue;
                }
                let t = (edge - a[k]) / d;
                if (0.0..=1.0).contains(&t) && best.is_none_or(|(bt, _, _)| t < bt) {
                    best = Some((t, k, edge));
                }
            }
        }
        let (t, k, edge) = best?;
        let guess = a + (b - a) * t;
        let mut e = Vector3::zeros();
        e[k] = 1.0;
        let (u, _) = self.newton(guess, e, edge)?;
        ((u - guess).norm() < 0.1).then_some(u)
    }

    /// Traces from `u0` along `t0`; returns the points after `u0` and whether it closed.
    fn walk(
        &self,
        u0: &Vector3<f64>,
        t0: &Vector3<f64>,
        opts: &TraceOptions,
    ) -> (Vec<Vector3<f64>>, bool) {
        let mut out = Vec::new();
        let mut u = *u0;
        let mut t = *t0;
        let mut ds = opts.initial_step;
        let mut travelled = 0.0;
        while out.len() < opts.max_points {
            let pred = u + t * ds;
            let step = self
                .newton(pred, t, t.dot(&pred))
                .and_then(|(v, its)| self.tangent(&v, Some(&t)).map(|tv| (v, its, tv)));
            let Some((v, its, tv)) = step else {
                ds *= 0.5;
                if ds < opts.min_step {
                    break;
                }
                continue;
            };
            if tv.dot(&t).clamp(-1.0, 1.0).acos() > opts.max_turn || (v - pred).norm() > 0.5 * ds {
                ds *= 0.5;
                if ds < opts.min_step {
                    break;
                }
                continue;
            }
            if self.kind == CurveKind::Hopf && v[2] <= 0.0 {
                break;
            }
            if !Self::inside(&v) {
                if let Some(e) = self.edge_point(&u, &v) {
                    out.push(e);
                }
                return (out, false);
            }
            travelled += (v - u).norm();
            // Back at the start: a closed curve.
            if travelled > 4.0 * opts.max_step && (v - u0).norm() < 1.5 * ds.max(opts.initial_step)
            {
                return (out, true);
            }
            out.push(v);
            u = v;
            t = tv;
            if its <= 3 {
                ds = (ds * 1.5).min(opts.max_step);
            }
        }
        (out, false)
    }
}

fn confirm(family: &dyn Family2, kind: CurveKind, p: &[f64; 3], radius: f64) -> bool {
    let Ok(Some(problem)) = family.at(p[0], p[1]) else {
        return false;
    };
    let omega = match kind {
        CurveKind::Hopf => p[2],
        CurveKind::Real => 0.0,
    };
    let r = radius * omega.max(1.0);
    let (region, expected) = match kind {
        CurveKind::Real => (Region::new(-r, r, -r, r), 1),
        CurveKind::Hopf if omega > 2.0 * r => (Region::new(-r, r, omega - r, omega + r), 1),
        CurveKind::Hopf => (Region::new(-r, r, -omega - r, omega + r), 2),
    };
    let Ok(region) = region else {
        return false;
    };
    count_roots(
        problem.characteristic(),
        &region,
        &ArgumentOptions::default(),
    )
    .is_ok_and(|c| c.count == expected)
}

fn distance_to_polyline(p: &Vector3<f64>, line: &[Vector3<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for w in line.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = b - a;
        let l2 = d.norm_squared();
        let t = if l2 > 0.0 {
            ((p - a).dot(&d) / l2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        best = best.min((p - (a + d * t)).norm());
    }
    if line.len() == 1 {
        best = (p - line[0]).norm();
    }
    best
}

/// Traces the curves through `seeds` (in order), skipping seeds on a curve already traced (see
/// the module docs).
pub fn trace_all(
    family: &dyn Family2,
    x: &Axis,
    y: &Axis,
    seeds: &[Seed],
    opts: &TraceOptions,
) -> Vec<Boundary> {
    let mut traced: Vec<(CurveKind, f64, Vec<Vector3<f64>>, bool)> = Vec::new();
    let lx = x.max - x.min;
    let ly = y.max - y.min;
    for seed in seeds {
        let seed_along = seed.along;
        let mut attempts: Vec<(CurveKind, f64)> = Vec::with_capacity(4);
        for &omega in &seed.omegas {
            if omega > 1e-6 {
                attempts.push((CurveKind::Hopf, omega));
            }
        }
        attempts.push((CurveKind::Real, 0.0));
        let (sx, sy) = (seed.x, seed.y);
        for (kind, omega) in attempts {
            let seed = [sx, sy, omega];
            let w = seed[2].max(1.0);
            let u0 = Vector3::new((seed[0] - x.min) / lx, (seed[1] - y.min) / ly, seed[2] / w);
            let scale = family
                .scale(seed[0], seed[1], Complex64::new(0.0, seed[2]))
                .ok()
                .flatten()
                .map_or(1.0, |v| v.max(f64::MIN_POSITIVE));
            let curve = Curve {
                family,
                x,
                y,
                kind,
                w,
                scale,
            };
            // Solve on the curve along the seed's row or column (the other coordinate fixed).
            let mut fixed = Vector3::zeros();
            fixed[1 - seed_along] = 1.0;
            let Some((start, _)) = curve.newton(u0, fixed, u0[1 - seed_along]) else {
                continue;
            };
            if !Curve::inside(&start) || (kind == CurveKind::Hopf && start[2] <= 1e-9) {
                continue;
            }
            let known = traced.iter().any(|(k, wk, line, _)| {
                *k == kind && {
                    let p = Vector3::new(start[0], start[1], start[2] * w / wk);
                    distance_to_polyline(&p, line) < 2.0 * opts.max_step
                }
            });
            if known {
                break;
            }
            // A seed solved onto the curve far from its grid cell belongs to another one.
            let moved = (start - u0)
                .component_mul(&Vector3::new(1.0, 1.0, 0.0))
                .norm();
            if moved > 0.5 {
                continue;
            }
            let Some(t0) = curve.tangent(&start, None) else {
                continue;
            };
            let (fwd, closed) = curve.walk(&start, &t0, opts);
            let mut line: Vec<Vector3<f64>> = Vec::new();
            if !closed {
                let (bwd, _) = curve.walk(&start, &-t0, opts);
                line.extend(bwd.into_iter().rev());
            }
            line.push(start);
            line.extend(fwd);
            if closed {
                line.push(start);
            }
            traced.push((kind, w, line, closed));
            break;
        }
    }
    traced
        .into_iter()
        .map(|(kind, w, line, closed)| {
            let points: Vec<[f64; 3]> = line
                .iter()
                .map(|u| {
                    [
                        x.min + u[0] * lx,
                        y.min + u[1] * ly,
                        match kind {
                            CurveKind::Hopf => u[2] * w,
                            CurveKind::Real => 0.0,
                        },
                    ]
                })
                .collect();
            let confirmed = if opts.confirm {
                points
                    .par_iter()
                    .map(|p| confirm(family, kind, p, opts.confirm_radius))
                    .collect()
            } else {
                vec![false; points.len()]
            };
            Boundary {
                kind,
                points,
                closed,
                confirmed,
            }
        })
        .collect()
}
