//! The first Lyapunov coefficient of a Hopf point of `x'(t) = f(x(t), x(t - tau_1), ...,
//! x(t - tau_K))`, from the normal form on the centre manifold.
//!
//! At a Hopf point `x*` with the simple pair `+-i omega`, let `v` and `w` solve
//! `Delta(i omega) v = 0`, `w^H Delta(i omega) = 0`, `w^H Delta'(i omega) v = 1`
//! ([`super::characteristic`]), and `phi(theta) = v e^{i omega theta}` the critical
//! eigenfunction on `[-tau_max, 0]`. With `B` and `C` the second and third derivatives of `f` at
//! the equilibrium as multilinear forms of functions (`B(phi, psi)` evaluates `phi` and `psi` at
//! `theta = 0` for the argument `x(t)` and at `theta = -tau_k` for `x(t - tau_k)`),
//!
//! ```text
//! h20(theta) = e^{2 i omega theta} Delta(2 i omega)^{-1} B(phi, phi)
//! h11        = Delta(0)^{-1} B(phi, conj phi)
//! c1 = 1/2 w^H [ C(phi, phi, conj phi) + B(conj phi, h20) + 2 B(phi, h11) ]
//! l1 = Re c1 / omega
//! ```
//!
//! (Faria & Magalhaes, *J. Differential Equations* 122 (1995) 181-200; Janssens, *On a
//! normalization technique for codimension two bifurcations of equilibria of delay differential
//! equations*, MSc thesis, Utrecht 2010, the formulae of DDE-BIFTOOL's normal-form extension;
//! for `tau = 0` they reduce to Kuznetsov, *Elements of Applied Bifurcation Theory*, 3rd ed.,
//! eq. (3.20)). `l1 < 0`: the Hopf bifurcation is supercritical (stable periodic orbits on the
//! side where the equilibrium is unstable); `l1 > 0`: subcritical. The amplitude of the orbits is
//! `|z| = sqrt(-mu Re lambda'(mu) / Re c1)` to leading order in the distance `mu` from the Hopf
//! point, `x(t) = x* + 2 Re(z v e^{i omega t})`.
//!
//! The derivatives are symbolic ([`crate::expr::Expr::derivative`]), so `c1` is exact up to
//! the rounding of the linear solves: no finite differences.

use std::collections::BTreeMap;

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use super::characteristic::{null_vectors, Linearised};
use super::error::BifurcationError;
use crate::expr::{Bindings, Expr, Variable};
use crate::nonlinear::NonlinearSystem;

/// Largest number of distinct arguments (state values at distinct delays) of one equation for
/// which the third-derivative tensor is formed (`m^3` symbolic derivatives).
pub const MAX_ARGUMENTS_PER_EQUATION: usize = 24;

/// One argument of `f_i`: `state` at `slot` (0 for `x(t)`, `k + 1` for `x(t - tau_k)`).
type Slot = (usize, usize);

/// The non-zero entries of the second and third derivatives of `f` at an equilibrium.
#[derive(Debug, Clone, Default)]
pub struct Derivatives {
    /// `(equation, [a, b], d^2 f_i / da db)` over ordered pairs.
    second: Vec<(usize, [Slot; 2], f64)>,
    /// `(equation, [a, b, c], d^3 f_i / da db dc)` over ordered triples.
    third: Vec<(usize, [Slot; 3], f64)>,
}

/// A function on `[-tau_max, 0]` by its values at `theta = 0` and `theta = -tau_k`:
/// `values[slot][state]`.
type Sampled = Vec<Vec<Complex64>>;

/// `v e^{lambda theta}` sampled at the slots.
fn exponential(v: &[Complex64], lambda: Complex64, delays: &[f64]) -> Sampled {
    std::iter::once(0.0)
        .chain(delays.iter().copied())
        .map(|tau| {
            let e = (-lambda * tau).exp();
            v.iter().map(|z| z * e).collect()
        })
        .collect()
}

impl Derivatives {
    /// The derivatives of `system` at the constant state `x`.
    ///
    /// # Errors
    /// An equation with more than [`MAX_ARGUMENTS_PER_EQUATION`] arguments, or a derivative
    /// that is not finite at `x`.
    pub fn at(system: &NonlinearSystem, x: &[f64]) -> Result<Self, BifurcationError> {
        let states = system.states();
        let delays = system.delay_values();
        let mut env = Bindings::new();
        for (name, value) in system.parameters().iter() {
            env = env.with(name, value);
        }
        for (j, s) in states.iter().enumerate() {
            env = env.with_current(s, x[j]);
            for &(_, tau) in system.delay_expressions() {
                env = env.with_delayed(s, tau, x[j]);
            }
        }
        let slot_of = |tau: f64| delays.iter().position(|&d| d == tau).map_or(0, |k| k + 1);
        let mut out = Derivatives::default();
        for (i, f) in system.equations().iter().enumerate() {
            let usage = f.usage();
            let mut arguments: Vec<(Variable, Slot)> = Vec::new();
            for (j, s) in states.iter().enumerate() {
                if usage.names.contains(s) || usage.current.contains(s) {
                    arguments.push((Variable::Current(s.clone()), (0, j)));
                }
            }
            for (s, d) in &usage.delayed {
                let Some(j) = states.iter().position(|x| x == s) else {
                    continue;
                };
                let tau = system
                    .delay_expressions()
                    .iter()
                    .find(|(e, _)| e == d)
                    .map_or(0.0, |p| p.1);
                let variable = Variable::Delayed {
                    state: s.clone(),
                    delay: d.clone(),
                };
                if !arguments.iter().any(|(v, _)| *v == variable) {
                    arguments.push((variable, (slot_of(tau), j)));
                }
            }
            if arguments.len() > MAX_ARGUMENTS_PER_EQUATION {
                return Err(BifurcationError::Invalid {
                    field: format!("nonlinear_system.equations[{i}]"),
                    message: format!(
                        "{} distinct arguments: the normal form forms the third derivatives of equations with at most {MAX_ARGUMENTS_PER_EQUATION}",
                        arguments.len()
                    ),
                });
            }
            let value = |e: &Expr| -> Result<f64, BifurcationError> {
                match e {
                    Expr::Number(v) => Ok(*v),
                    _ => e.eval(&env).map_err(|err| {
                        BifurcationError::Numerical(format!(
                            "a derivative of nonlinear_system.equations[{i}] at {x:?}: {err}"
                        ))
                    }),
                }
            };
            // Symmetric in the arguments: each derivative tree is formed once per sorted
            // multi-index and its value stored under every ordering.
            let mut second: BTreeMap<(usize, usize), f64> = BTreeMap::new();
            let mut third: BTreeMap<(usize, usize, usize), f64> = BTreeMap::new();
            for a in 0..arguments.len() {
                let da = f.derivative(&arguments[a].0).simplified();
                if da == Expr::Number(0.0) {
                    continue;
                }
                for b in a..arguments.len() {
                    let dab = da.derivative(&arguments[b].0).simplified();
                    if dab == Expr::Number(0.0) {
                        continue;
                    }
                    second.insert((a, b), value(&dab)?);
                    for (c, (wrt, _)) in arguments.iter().enumerate().skip(b) {
                        let dabc = dab.derivative(wrt).simplified();
                        if dabc != Expr::Number(0.0) {
                            third.insert((a, b, c), value(&dabc)?);
                        }
                    }
                }
            }
            let slot = |k: usize| arguments[k].1;
            for (&(a, b), &v) in &second {
                for [p, q] in distinct_orderings2(a, b) {
                    out.second.push((i, [slot(p), slot(q)], v));
                }
            }
            for (&(a, b, c), &v) in &third {
                for [p, q, r] in distinct_orderings3(a, b, c) {
                    out.third.push((i, [slot(p), slot(q), slot(r)], v));
                }
            }
        }
        Ok(out)
    }

    /// `B(u, w)`, one value per equation.
    fn second(&self, n: usize, u: &Sampled, w: &Sampled) -> Vec<Complex64> {
        let mut out = vec![Complex64::new(0.0, 0.0); n];
        for &(i, [a, b], v) in &self.second {
            out[i] += u[a.0][a.1] * w[b.0][b.1] * v;
        }
        out
    }

    /// `C(u, w, z)`, one value per equation.
    fn third(&self, n: usize, u: &Sampled, w: &Sampled, z: &Sampled) -> Vec<Complex64> {
        let mut out = vec![Complex64::new(0.0, 0.0); n];
        for &(i, [a, b, c], v) in &self.third {
            out[i] += u[a.0][a.1] * w[b.0][b.1] * z[c.0][c.1] * v;
        }
        out
    }
}

fn distinct_orderings2(a: usize, b: usize) -> Vec<[usize; 2]> {
    if a == b {
        vec![[a, a]]
    } else {
        vec![[a, b], [b, a]]
    }
}

fn distinct_orderings3(a: usize, b: usize, c: usize) -> Vec<[usize; 3]> {
    let mut all = vec![
        [a, b, c],
        [a, c, b],
        [b, a, c],
        [b, c, a],
        [c, a, b],
        [c, b, a],
    ];
    all.sort_unstable();
    all.dedup();
    all
}

/// The normal-form coefficients of a Hopf point.
#[derive(Debug, Clone, PartialEq)]
pub struct HopfNormalForm {
    /// `c1` (module docs).
    pub c1: Complex64,
    /// The first Lyapunov coefficient `Re c1 / omega`: negative for a supercritical Hopf point.
    pub lyapunov: f64,
    /// The critical eigenvector `v` (`Delta(i omega) v = 0`, unit norm).
    pub eigenvector: Vec<Complex64>,
}

fn solve(
    m: DMatrix<Complex64>,
    rhs: &[Complex64],
    what: &str,
) -> Result<Vec<Complex64>, BifurcationError> {
    let b = DVector::from_column_slice(rhs);
    m.lu()
        .solve(&b)
        .filter(|x| x.iter().all(|z| z.is_finite()))
        .map(|x| x.iter().copied().collect())
        .ok_or_else(|| BifurcationError::Numerical(format!("{what} is singular at the Hopf point")))
}

/// The first Lyapunov coefficient of the Hopf point of `system` at the equilibrium `x` with
/// the critical pair `+-i omega` (module docs).
///
/// # Errors
/// `Delta(0)` or `Delta(2 i omega)` singular (a fold-Hopf or a 1:2 resonance: codimension
/// two), `w^H Delta'(i omega) v = 0` (a double pair), or as [`Derivatives::at`].
pub fn hopf_normal_form(
    system: &NonlinearSystem,
    x: &[f64],
    omega: f64,
) -> Result<HopfNormalForm, BifurcationError> {
    let n = system.dim();
    let lin = Linearised::at(system, x);
    let iw = Complex64::new(0.0, omega);
    let (v, w, _) = null_vectors(&lin.delta(iw));
    let dp = lin.delta_prime(iw);
    let dv = &dp * DVector::from_column_slice(&v);
    let norm: Complex64 = w.iter().zip(dv.iter()).map(|(a, b)| a.conj() * b).sum();
    if norm.norm().is_nan() || norm.norm() <= 1e-12 {
        return Err(BifurcationError::Numerical(format!(
            "w^H Delta'(i omega) v = {norm:e} at omega = {omega}: the critical root is not simple"
        )));
    }
    // Scale w so that w^H Delta' v = 1.
    let w: Vec<Complex64> = w.iter().map(|z| z / norm.conj()).collect();
    let d = Derivatives::at(system, x)?;
    let delays = &lin.delays;
    let phi = exponential(&v, iw, delays);
    let phi_bar_v: Vec<Complex64> = v.iter().map(|z| z.conj()).collect();
    let phi_bar = exponential(&phi_bar_v, -iw, delays);
    let b20 = d.second(n, &phi, &phi);
    let h20 = solve(lin.delta(2.0 * iw), &b20, "Delta(2 i omega)")?;
    let b11 = d.second(n, &phi, &phi_bar);
    let h11 = solve(lin.delta(Complex64::new(0.0, 0.0)), &b11, "Delta(0)")?;
    let h20s = exponential(&h20, 2.0 * iw, delays);
    let h11s = exponential(&h11, Complex64::new(0.0, 0.0), delays);
    let c = d.third(n, &phi, &phi, &phi_bar);
    let b1 = d.second(n, &phi_bar, &h20s);
    let b2 = d.second(n, &phi, &h11s);
    let c1: Complex64 = 0.5
        * (0..n)
            .map(|i| w[i].conj() * (c[i] + b1[i] + 2.0 * b2[i]))
            .sum::<Complex64>();
    Ok(HopfNormalForm {
        c1,
        lyapunov: c1.re / omega,
        eigenvector: v,
    })
}
