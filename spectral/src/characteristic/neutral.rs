//! Bounds on the root chains of neutral quasi-polynomials.
//!
//! A neutral quasi-polynomial has infinitely many roots in every vertical strip containing a
//! chain; the chains approach the vertical lines at the real parts of the roots of the
//! associated difference equation (Hale & Verduyn Lunel 1993, ch. 9). [`chain_bound`] gives
//! their supremum, exactly where it can.

use nalgebra::DMatrix;

use crate::quasi_polynomial::QuasiPolynomial;

/// The chain bound `c_D` of a neutral quasi-polynomial, as a rigorous upper bound: returns
/// `(c, exact)` with every root of the associated difference equation `D(s) = sum_j a_j
/// e^{-s tau_j}` (`a_j` the coefficients of `s^n`) satisfying `Re s <= c`. Neutral root chains
/// approach the vertical lines at those real parts, so `c` bounds the real parts of all but
/// finitely many roots (Hale & Verduyn Lunel 1993, ch. 9; Michiels & Niculescu 2007, ch. 1).
///
/// Divide by `a_0 e^{-s tau_0}`: a root needs `1 = |sum_{j>=1} (a_j / a_0) e^{-s r_j}|
/// <= sum_{j>=1} |a_j / a_0| e^{-Re(s) r_j}` (`r_j = tau_j - tau_0 > 0`), so `Re s <= c`, the
/// unique real solution of `sum_{j>=1} |a_j / a_0| e^{-c r_j} = 1` (the left side decreases
/// strictly). This is the supremum of the real parts over the whole torus of phases
/// `e^{-i omega r_j}`, which is what the chains reach when the delays are rationally
/// independent, and the *strong* chain bound: the supremum over arbitrarily small perturbations
/// of the delays (Hale & Verduyn Lunel, "Strong stabilization of neutral functional differential
/// equations", *IMA J. Math. Control Inform.* 19 (2002) 5-23). With one delayed term it is the
/// exact `ln|a_1 / a_0| / r_1`, and `exact` is true; with several it is an upper bound, equal to
/// the supremum for independent delays and possibly above it for commensurate ones, and `exact`
/// is false. The bisection returns its upper end, so rounding cannot move the bound below the
/// true value by more than about `1e-15 (1 + |c|)`. `None` unless neutral.
pub fn chain_bound(q: &QuasiPolynomial) -> Option<(f64, bool)> {
    let ade = q.associated_difference_equation()?;
    let delays = ade.delays();
    let a: Vec<f64> = ade.coefficients().iter().map(|r| r[0]).collect();
    if delays.len() < 2 || a[0] == 0.0 {
        return None;
    }
    if delays.len() == 2 {
        return Some(((a[1] / a[0]).abs().ln() / (delays[1] - delays[0]), true));
    }
    let r: Vec<f64> = delays[1..].iter().map(|t| t - delays[0]).collect();
    if let Some(c) = commensurate_chain_bound(&a, &r) {
        return Some((c, true));
    }
    torus_chain_bound(q).map(|c| (c, false))
}

/// The supremum over the torus of phases of the chains' real parts (see [`chain_bound`]): the
/// root `c` of `sum_{j>=1} |a_j / a_0| e^{-c r_j} = 1`, an upper bound for any delays, and the
/// line right of which the triangle inequality bounds the roots' moduli (the bound of
/// [`crate::roots::rightmost::root_modulus_bound`]). `None` unless neutral.
pub fn torus_chain_bound(q: &QuasiPolynomial) -> Option<f64> {
    let ade = q.associated_difference_equation()?;
    let delays = ade.delays();
    let a: Vec<f64> = ade.coefficients().iter().map(|r| r[0]).collect();
    if delays.len() < 2 || a[0] == 0.0 {
        return None;
    }
    let m: Vec<f64> = a[1..].iter().map(|aj| (aj / a[0]).abs()).collect();
    let r: Vec<f64> = delays[1..].iter().map(|t| t - delays[0]).collect();
    let f = |c: f64| {
        m.iter()
            .zip(&r)
            .map(|(mj, rj)| mj * (-c * rj).exp())
            .sum::<f64>()
            - 1.0
    };
    let (mut lo, mut hi) = (-1.0f64, 1.0f64);
    while f(lo) <= 0.0 && lo > -1e300 {
        lo *= 2.0;
    }
    while f(hi) > 0.0 && hi < 1e300 {
        hi *= 2.0;
    }
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi + 4.0 * f64::EPSILON * (1.0 + hi.abs()))
}

/// The chain bound for commensurate delays `r_j = n_j r` (integers `n_j <= 64`, matched to
/// `1e-12` relative): with `z = e^{-s r}` the difference equation is the polynomial
/// `a_0 + sum_j a_j z^{n_j}`, whose roots `z_k` give the chains' real parts `-ln|z_k| / r`
/// exactly; the largest, plus `1e-9 (1 + |c|)` for the eigenvalue error of the companion
/// matrix. `None` when the delays are not commensurate in that sense.
fn commensurate_chain_bound(a: &[f64], r: &[f64]) -> Option<f64> {
    let r_min = r.iter().copied().fold(f64::INFINITY, f64::min);
    if r_min.is_nan() || r_min <= 0.0 {
        return None;
    }
    for k in 1..=64u32 {
        let base = r_min / f64::from(k);
        let n: Vec<u32> = r.iter().map(|&rj| (rj / base).round() as u32).collect();
        let fits = r.iter().zip(&n).all(|(&rj, &nj)| {
            (1..=64).contains(&nj) && (rj - f64::from(nj) * base).abs() <= 1e-12 * rj
        });
        if !fits {
            continue;
        }
        let deg = *n.iter().max()? as usize;
        // p(z) = a_0 + sum_j a_j z^{n_j}, ascending.
        let mut p = vec![0.0; deg + 1];
        p[0] = a[0];
        for (&nj, &aj) in n.iter().zip(&a[1..]) {
            p[nj as usize] += aj;
        }
        if p[deg] == 0.0 {
            return None;
        }
        let companion = DMatrix::from_fn(deg, deg, |i, j| {
            if i == deg - 1 {
                -p[j] / p[deg]
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let roots = companion.complex_eigenvalues();
        let c = roots
            .iter()
            .filter(|z| z.norm() > 0.0)
            .map(|z| -z.norm().ln() / base)
            .fold(f64::NEG_INFINITY, f64::max);
        return c.is_finite().then(|| c + 1e-9 * (1.0 + c.abs()));
    }
    None
}
