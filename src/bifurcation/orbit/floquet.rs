//! Floquet multipliers of a periodic orbit: the eigenvalues of a discretised monodromy
//! operator of the variational equation
//!
//! ```text
//! y'(t) = A_0(t) y(t) + sum_k A_k(t) y(t - tau_k),   A_k(t) = df/dx_k at the orbit,
//! ```
//!
//! (T-periodic coefficients), which maps a solution segment on `[-tau_max, 0]` to the segment
//! one period later (Hale & Verduyn Lunel 1993, ch. 8; Engelborghs et al. 2000, §4). As in
//! DDE-BIFTOOL, the segment is represented by the orbit's own piecewise polynomials extended
//! periodically backwards over the whole mesh intervals that cover `[-tau_max / T, 0]` (in
//! scaled time; any number of periods, so `tau_max > T` is allowed). The collocation of the
//! variational equation on `[0, 1]` with the orbit's mesh and Gauss points, `y'(c) = T (A_0(c)
//! y(c) + sum_k A_k(c) y(c - tau_k / T))`, is a linear system `B_1 y_new = -B_0 y_old` for the
//! values on `(0, 1]` given those on the segment; the monodromy matrix maps `y_old` to the
//! values on the segment shifted by one period (new values, and old ones when the segment is
//! longer than a period). Its eigenvalues approximate the multipliers of modulus not too small;
//! the trivial multiplier 1 (eigenfunction `u'`) is approximated to the accuracy of the
//! collocation, and its distance from 1 is the accuracy check [`Floquet::trivial_error`].

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::collocation::{check, MAX_UNKNOWNS};
use super::error::OrbitError;
use super::profile::{Lagrange, PeriodicOrbit};
use super::quadrature::gauss_legendre;
use crate::nonlinear::NonlinearSystem;

/// Multipliers of smaller modulus are not reported (the discretisation resolves the small ones
/// poorly, and they never decide stability).
pub const MIN_REPORTED_MODULUS: f64 = 1e-3;

/// The Floquet multipliers of an orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// The multipliers of modulus above [`MIN_REPORTED_MODULUS`] (at least the largest one),
    /// sorted by modulus, descending; the trivial one included.
    pub multipliers: Vec<Complex64>,
    /// `|mu - 1|` of the multiplier closest to 1 (the trivial one): the accuracy check.
    pub trivial_error: f64,
}

impl Floquet {
    /// The index in [`Floquet::multipliers`] of the trivial multiplier (the closest to 1).
    pub fn trivial_index(&self) -> usize {
        self.multipliers
            .iter()
            .enumerate()
            .min_by(|a, b| (a.1 - 1.0).norm().total_cmp(&(b.1 - 1.0).norm()))
            .map_or(0, |p| p.0)
    }

    /// The multipliers without the trivial one, by modulus, descending.
    pub fn nontrivial(&self) -> Vec<Complex64> {
        let t = self.trivial_index();
        self.multipliers
            .iter()
            .enumerate()
            .filter(|&(i, _)| i != t)
            .map(|p| *p.1)
            .collect()
    }

    /// The nontrivial multiplier of largest modulus, if any is reported.
    pub fn dominant(&self) -> Option<Complex64> {
        self.nontrivial().first().copied()
    }

    /// The margin around the unit circle within which stability is undecided:
    /// `max(10 * trivial_error, 1e-6)` (the trivial multiplier's error measures the
    /// discretisation error of the multipliers near the unit circle).
    pub fn margin(&self) -> f64 {
        (10.0 * self.trivial_error).max(1e-6)
    }

    /// The stability verdict: `Some(true)` when every nontrivial multiplier has modulus below
    /// `1 - margin` (orbitally asymptotically stable), `Some(false)` when one has modulus above
    /// `1 + margin` (unstable), `None` when the largest is within the margin of the unit circle.
    pub fn stable(&self) -> Option<bool> {
        let margin = self.margin();
        let largest = self.dominant().map_or(0.0, |m| m.norm());
        if largest > 1.0 + margin {
            Some(false)
        } else if largest < 1.0 - margin {
            Some(true)
        } else {
            None
        }
    }
}

/// The Floquet multipliers of `orbit` as an orbit of `system` (see the module documentation).
///
/// # Errors
/// [`OrbitError::Invalid`] for an invalid orbit; [`OrbitError::TooLarge`] when the collocation
/// or monodromy matrix exceeds [`MAX_UNKNOWNS`]; [`OrbitError::Floquet`] for a singular
/// collocation matrix, non-finite entries or a failed eigenvalue iteration.
pub fn floquet(system: &NonlinearSystem, orbit: &PeriodicOrbit) -> Result<Floquet, OrbitError> {
    check(system, orbit, 0)?;
    let monodromy = monodromy(system, orbit)?;
    let fail = |message: &str| OrbitError::Floquet {
        message: message.into(),
    };
    let dim = monodromy.nrows();
    let schur = nalgebra::linalg::Schur::try_new(monodromy, f64::EPSILON, 100 * dim + 1000)
        .ok_or_else(|| fail("the Schur iteration did not converge"))?;
    let mut multipliers: Vec<Complex64> = schur
        .complex_eigenvalues()
        .iter()
        .map(|z| Complex64::new(z.re, z.im))
        .collect();
    if multipliers
        .iter()
        .any(|z| !(z.re.is_finite() && z.im.is_finite()))
    {
        return Err(fail("a non-finite multiplier"));
    }
    multipliers.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    let keep = multipliers
        .iter()
        .take_while(|z| z.norm() > MIN_REPORTED_MODULUS)
        .count()
        .max(1);
    multipliers.truncate(keep);
    let trivial_error = multipliers
        .iter()
        .map(|z| (z - 1.0).norm())
        .fold(f64::INFINITY, f64::min);
    Ok(Floquet {
        multipliers,
        trivial_error,
    })
}

/// The monodromy matrix on the segment's representation points.
fn monodromy(system: &NonlinearSystem, orbit: &PeriodicOrbit) -> Result<DMatrix<f64>, OrbitError> {
    let n = orbit.dim();
    let m = orbit.degree;
    let l = orbit.intervals();
    let np = orbit.points();
    let period = orbit.period;
    let delays = system.delay_values();
    let reach = delays.iter().copied().fold(0.0, f64::max) / period;
    // The segment: whole intervals of the periodic mesh, back from 0 until they cover -reach.
    let mut back = 0usize;
    loop {
        let periods = back / l;
        let start = -(periods as f64) - (1.0 - orbit.mesh[l - back % l]);
        if start <= -reach + 1e-14 * (1.0 + reach) || back > MAX_UNKNOWNS {
            break;
        }
        back += 1;
    }
    let hist = back * m;
    let old = (hist + 1) * n;
    let new = np * n;
    if old.max(new) + old > MAX_UNKNOWNS * 2 || old > MAX_UNKNOWNS || new > MAX_UNKNOWNS {
        return Err(OrbitError::TooLarge {
            what: "the monodromy matrix".into(),
            size: old + new,
            limit: MAX_UNKNOWNS,
        });
    }
    let basis = Lagrange::new(m);
    let (gauss, _) = gauss_legendre(m);
    let mut b_new = DMatrix::<f64>::zeros(new, new);
    let mut b_old = DMatrix::<f64>::zeros(new, old);
    // Global point index q in -hist..=np: q <= 0 are old unknowns (column (q + hist) n), q >= 1
    // new ones (column (q - 1) n).
    let mut add = |row: usize, q: i64, block: &DMatrix<f64>, factor: f64| {
        let (target, col) = if q <= 0 {
            (&mut b_old, (q + hist as i64) as usize * n)
        } else {
            (&mut b_new, (q - 1) as usize * n)
        };
        for a in 0..n {
            for b in 0..n {
                target[(row + a, col + b)] += factor * block[(a, b)];
            }
        }
    };
    let identity = DMatrix::<f64>::identity(n, n);
    let mut u = vec![0.0; n];
    let mut lags = vec![vec![0.0; n]; delays.len()];
    for i in 0..l {
        let h = orbit.mesh[i + 1] - orbit.mesh[i];
        for (g, &x) in gauss.iter().enumerate() {
            let c = orbit.mesh[i] + x * h;
            let row = (i * m + g) * n;
            orbit.eval_into(c, &mut u);
            for (k, &tau) in delays.iter().enumerate() {
                orbit.eval_into(c - tau / period, &mut lags[k]);
            }
            let lag_refs: Vec<&[f64]> = lags.iter().map(Vec::as_slice).collect();
            let (a0, ak) = system.jacobians_at(&u, &lag_refs);
            let lv = basis.values(x);
            let ld = basis.derivatives(x);
            for j in 0..=m {
                let q = (i * m + j) as i64;
                add(row, q, &identity, ld[j] / h);
                add(row, q, &a0, -period * lv[j]);
            }
            for (k, &tau) in delays.iter().enumerate() {
                let s = c - tau / period;
                let periods = s.floor();
                let (ik, xk) = orbit.locate(s);
                let lk = basis.values(xk);
                for (j, lkj) in lk.iter().enumerate().take(m + 1) {
                    let q = periods as i64 * np as i64 + (ik * m + j) as i64;
                    add(row, q, &ak[k], -period * lkj);
                }
            }
        }
    }
    if b_new.iter().chain(b_old.iter()).any(|v| !v.is_finite()) {
        return Err(OrbitError::Floquet {
            message: "a non-finite Jacobian along the orbit".into(),
        });
    }
    let x = b_new
        .lu()
        .solve(&b_old)
        .ok_or_else(|| OrbitError::Floquet {
            message: "singular collocation matrix of the variational equation".into(),
        })?;
    // The new segment: points q' = -hist..=0 one period later, at q' + np.
    let mut mono = DMatrix::<f64>::zeros(old, old);
    for a in 0..=hist {
        let q = a as i64 - hist as i64 + np as i64;
        for c in 0..n {
            let row = a * n + c;
            if q >= 1 {
                let src = (q - 1) as usize * n + c;
                for col in 0..old {
                    mono[(row, col)] = -x[(src, col)];
                }
            } else {
                mono[(row, (q + hist as i64) as usize * n + c)] = 1.0;
            }
        }
    }
    Ok(mono)
}
