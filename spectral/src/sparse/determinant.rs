//! `det M(s)` of a sparse system, by sparse LU, in a scaled form that never overflows.
//!
//! For thousands of states `det M(s)` leaves the range of `f64` (it grows like `|s|^n`), so
//! [`SparseDeterminant`] reports every sample divided by a positive number: at `s`, `h(s)`,
//! `h'(s)`, the scale and the rounding floor are all divided by the scale
//! `||M(s)||_inf ||adj M(s)||_1 = |det M(s)| ||M(s)||_inf ||M(s)^{-1}||_1` (which is what
//! [`crate::Determinant`] uses as its scale). What the root finders read off a sample is
//! invariant under that: the phase of `h` (the argument principle), `h'/h` (its step control
//! and Newton's method), `|h| / scale` (residuals) and `|h| / floor` (the test for a point too
//! close to a root). So a sample is `h = phase(det M) / (||M||_inf ||M^{-1}||_1)`, scale 1,
//! floor `8 w eps rho (1 + |s| tau_max)` as for the dense determinant (module docs of
//! [`crate::characteristic`]) with `n` replaced by `w`, the largest column count of the sparse
//! factors (the number of products summed in an entry of `L U`, Higham 2002 sec. 9.3),
//! `||M^{-1}||_1` by Hager-Higham's estimate ([`super::lu`]).
//!
//! `h'/h = tr(M^{-1} M')` would take `n` solves; a sample instead takes it from a second
//! factorisation at `s + delta`, `delta = 1e-8 (1 + |s|)`:
//! `h'/h ~ (log h(s + delta) - log h(s)) / delta`, with the logarithms from the LU factors.
//! Its error is about `delta / d` relative, `d` the distance to the nearest root, which is what
//! the argument principle's step control needs (it bisects where `|h'/h| |ds| > 1`, that is
//! where a root lies within about `|ds|` of a sample; the test is not sharp).
//!
//! Derivatives of every order ([`Characteristic::derivatives`]) come from the Cauchy integral
//! on a circle around `s` of `h / e^{L}` (`L` the largest `ln|h|` on the circle, so nothing
//! overflows), with as many samples as needed for two resolutions to agree; they are returned
//! divided by the same `e^{L}`, so every ratio of derivatives at `s` is exact. That costs tens
//! of factorisations; the sparse rightmost root ([`crate::roots::rightmost()`]) therefore polishes
//! its candidates by Newton's method on `M(s) v = 0` and verifies them by the argument
//! principle on a small disc, without derivatives.

use std::f64::consts::PI;

use num_complex::Complex64;

use super::lu::{LogDet, SparseLuFactor, SparseLuSymbolic};
use super::perron::modulus_bound;
use super::SparseDelaySystem;
use crate::characteristic::{Characteristic, Sample};
use crate::error::SpectralError;
use crate::quasi_polynomial::DelayType;

/// `det M(s)` of a [`SparseDelaySystem`], by sparse LU (module docs).
#[derive(Debug, Clone)]
pub struct SparseDeterminant {
    system: SparseDelaySystem,
    symbolic: SparseLuSymbolic,
    span: f64,
}

impl PartialEq for SparseDeterminant {
    fn eq(&self, other: &Self) -> bool {
        self.system == other.system
    }
}

/// One factorisation of `M(s)` and what the samples read off it.
pub(crate) struct Factored {
    pub(crate) factor: SparseLuFactor,
    pub(crate) log_det: LogDet,
    pub(crate) norm_inf: f64,
}

impl SparseDeterminant {
    /// The determinant of `system`'s characteristic matrix.
    ///
    /// # Errors
    /// [`SpectralError::SparseLu`] when the column ordering fails.
    pub fn new(system: SparseDelaySystem) -> Result<Self, SpectralError> {
        let symbolic = SparseLuSymbolic::new(system.pattern())?;
        // As for the dense determinant: the largest exponent of a Leibniz term is at most the
        // sum over the rows of the largest delay in that row.
        let n = system.dim();
        let mut row_max = vec![0.0f64; n];
        for t in system.delayed() {
            for (i, _, v) in t.matrix.triplets() {
                if v != 0.0 {
                    row_max[i] = row_max[i].max(t.tau);
                }
            }
        }
        let span = row_max.iter().sum();
        Ok(Self {
            system,
            symbolic,
            span,
        })
    }

    /// The system.
    pub fn system(&self) -> &SparseDelaySystem {
        &self.system
    }

    /// Factorises `M(s)`; `None` when the factorisation fails for a reason other than a zero
    /// pivot (out of memory).
    pub(crate) fn factor_at(&self, s: Complex64) -> Option<Factored> {
        let mut values = vec![Complex64::new(0.0, 0.0); self.symbolic.nnz()];
        self.system.characteristic_values(s, &mut values);
        self.factor_values(&values)
    }

    /// Factorises the matrix with `values` on the pattern of `M(s)`.
    pub(crate) fn factor_values(&self, values: &[Complex64]) -> Option<Factored> {
        let factor = self.symbolic.factor(values).ok()?;
        let pattern = self.system.pattern();
        let mut row_sums = vec![0.0f64; self.system.dim()];
        for (&i, v) in pattern.row_idx().iter().zip(values) {
            row_sums[i] += super::banded::modulus(*v);
        }
        let norm_inf = row_sums.into_iter().fold(0.0, f64::max);
        Some(Factored {
            log_det: factor.log_det(),
            factor,
            norm_inf,
        })
    }

    /// `ln|det M(s)|` and its phase only (no norms).
    fn log_det_only(&self, s: Complex64) -> Option<LogDet> {
        let mut values = vec![Complex64::new(0.0, 0.0); self.symbolic.nnz()];
        self.system.characteristic_values(s, &mut values);
        self.symbolic.factor(&values).ok().map(|f| f.log_det())
    }

    /// `h(s)` divided by the scale (module docs), and the relative floor.
    fn scaled_value(&self, s: Complex64, f: &Factored) -> (Complex64, f64) {
        let phase_error = 1.0 + s.norm() * self.system.max_delay();
        // gamma_w of the sparse backward error (`w` the largest column count of the factors,
        // not `n`: a banded system's entries sum a handful of products).
        let w = f.factor.max_column_count().min(self.system.dim()) as f64;
        let floor = 8.0 * w * f64::EPSILON * f.factor.growth() * phase_error;
        if f.log_det.is_zero() {
            return (Complex64::new(0.0, 0.0), floor);
        }
        let inverse_norm = f.factor.inverse_norm_1_estimate_with(1);
        let scale = f.norm_inf * inverse_norm;
        if !scale.is_finite() || scale <= 0.0 {
            return (Complex64::new(0.0, 0.0), floor);
        }
        (f.log_det.phase / scale, floor)
    }

    /// `d/ds log det M` at `s` from the factorisation at `s + delta` (module docs); `None`
    /// when either determinant is zero.
    fn log_derivative(at_s: &LogDet, next: Option<LogDet>, delta: f64) -> Option<Complex64> {
        let next = next?;
        if at_s.is_zero() || next.is_zero() {
            return None;
        }
        let d_ln = next.ln_abs - at_s.ln_abs;
        let d_arg = (next.phase / at_s.phase).arg();
        Some(Complex64::new(d_ln, d_arg) / delta)
    }

    /// `ln|det M(s)|` and its phase (`None` when the factorisation fails).
    pub fn log_det(&self, s: Complex64) -> Option<LogDet> {
        self.log_det_only(s)
    }

    /// `h^{(k)}(s) / e^{L}` for `k <= order` by the Cauchy integral (module docs).
    fn cauchy(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
        let mut radius = 0.25 / (1.0 + self.span);
        let mut previous: Option<Vec<Complex64>> = None;
        for attempt in 0..12 {
            let samples = (16 * (order + 2)) << attempt.min(4);
            let logs: Vec<(Complex64, LogDet)> = (0..samples)
                .filter_map(|j| {
                    let w = Complex64::from_polar(1.0, 2.0 * PI * j as f64 / samples as f64);
                    self.log_det(s + w * radius).map(|l| (w, l))
                })
                .collect();
            if logs.len() < samples {
                radius *= 0.5;
                continue;
            }
            let centre = self.log_det(s);
            let l_max = logs
                .iter()
                .map(|(_, l)| l.ln_abs)
                .chain(centre.map(|c| c.ln_abs))
                .filter(|x| x.is_finite())
                .fold(f64::NEG_INFINITY, f64::max);
            if !l_max.is_finite() {
                radius *= 0.5;
                continue;
            }
            let mut d = vec![Complex64::new(0.0, 0.0); order + 1];
            d[0] = centre.map_or(Complex64::new(0.0, 0.0), |c| {
                c.phase * (c.ln_abs - l_max).exp()
            });
            let mut factorial = 1.0;
            for (k, dk) in d.iter_mut().enumerate().skip(1) {
                factorial *= k as f64;
                let sum: Complex64 = logs
                    .iter()
                    .map(|(w, l)| l.phase * (l.ln_abs - l_max).exp() * w.powi(-(k as i32)))
                    .sum();
                *dk = sum * (factorial / (samples as f64 * radius.powi(k as i32)));
            }
            // Converged when doubling the samples changes no derivative by more than 1e-8
            // of the largest term it is made of.
            let converged = previous.as_ref().is_some_and(|p| {
                p.iter().zip(&d).enumerate().all(|(k, (a, b))| {
                    let size = (1..=k).product::<usize>() as f64 / radius.powi(k as i32);
                    (a - b).norm() <= 1e-8 * size
                })
            });
            if converged || attempt == 11 {
                out[..=order].copy_from_slice(&d);
                return;
            }
            // Halve the radius when doubling no longer helps (rounding, not aliasing).
            if attempt >= 4 {
                radius *= 0.5;
                previous = None;
            } else {
                previous = Some(d);
            }
        }
    }
}

impl Characteristic for SparseDeterminant {
    fn degree(&self) -> usize {
        self.system.dim()
    }

    fn delay_span(&self) -> f64 {
        self.span
    }

    fn max_delay(&self) -> f64 {
        self.span
    }

    fn entry_delay(&self) -> f64 {
        self.system.max_delay()
    }

    fn delay_type(&self) -> DelayType {
        DelayType::Retarded
    }

    fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
        if order == 0 {
            out[0] = self.eval(s);
            return;
        }
        self.cauchy(s, order, out);
    }

    fn eval(&self, s: Complex64) -> Complex64 {
        match self.factor_at(s) {
            Some(f) => self.scaled_value(s, &f).0,
            None => Complex64::new(f64::NAN, f64::NAN),
        }
    }

    fn scale(&self, _s: Complex64) -> f64 {
        1.0
    }

    fn rounding_floor(&self, s: Complex64) -> f64 {
        match self.factor_at(s) {
            Some(f) => self.scaled_value(s, &f).1,
            None => f64::INFINITY,
        }
    }

    fn sample(&self, s: Complex64, _with_floor: bool) -> Sample {
        // The two factorisations (and the norm estimate on the first) are independent: on two
        // cores they run side by side.
        let delta = 1e-8 * (1.0 + s.norm());
        let (scaled, next) = rayon::join(
            || {
                self.factor_at(s)
                    .map(|f| (self.scaled_value(s, &f), f.log_det))
            },
            || self.log_det_only(s + delta),
        );
        let Some(((h, floor), at_s)) = scaled else {
            let nan = Complex64::new(f64::NAN, f64::NAN);
            return Sample {
                h: nan,
                dh: nan,
                scale: 1.0,
                floor: Some(f64::INFINITY),
            };
        };
        let dh = match Self::log_derivative(&at_s, next, delta) {
            Some(d) => h * d,
            None => Complex64::new(0.0, 0.0),
        };
        Sample {
            h,
            dh,
            scale: 1.0,
            floor: Some(floor),
        }
    }

    fn modulus_bound(&self, c: f64) -> f64 {
        modulus_bound(&self.system, c)
    }
}
