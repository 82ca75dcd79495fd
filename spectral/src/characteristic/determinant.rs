//! `det M(s)` by LU decomposition (see the parent module's docs for the mathematics).

use std::f64::consts::PI;

use nalgebra::DMatrix;
use num_complex::Complex64;

use super::{Characteristic, Sample};
use crate::linear_system::LinearDelaySystem;
use crate::quasi_polynomial::{exp_neg, DelayType};

/// `det M(s)` of a linear delay system, by LU decomposition (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Determinant {
    system: LinearDelaySystem,
    span: f64,
    /// Induced 1- and infinity-norms of `A0` and of each `A_k`.
    norms_1: (f64, Vec<f64>),
    norms_inf: (f64, Vec<f64>),
}

impl Determinant {
    /// The determinant of `system`'s characteristic matrix.
    pub fn new(system: LinearDelaySystem) -> Self {
        // Each Leibniz term takes one entry per row: the largest exponent is at most the sum
        // over the rows of the largest delay present in that row.
        let n = system.dim();
        let span = (0..n)
            .map(|i| {
                system
                    .delayed()
                    .iter()
                    .filter(|t| t.matrix.row(i).iter().any(|&a| a != 0.0))
                    .map(|t| t.tau)
                    .fold(0.0, f64::max)
            })
            .sum();
        let norm_1 = |a: &DMatrix<f64>| {
            (0..a.ncols())
                .map(|j| a.column(j).iter().map(|x| x.abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let norm_inf = |a: &DMatrix<f64>| {
            (0..a.nrows())
                .map(|i| a.row(i).iter().map(|x| x.abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let norms_1 = (
            norm_1(system.a0()),
            system.delayed().iter().map(|t| norm_1(&t.matrix)).collect(),
        );
        let norms_inf = (
            norm_inf(system.a0()),
            system
                .delayed()
                .iter()
                .map(|t| norm_inf(&t.matrix))
                .collect(),
        );
        Self {
            system,
            span,
            norms_1,
            norms_inf,
        }
    }

    /// The system.
    pub fn system(&self) -> &LinearDelaySystem {
        &self.system
    }

    /// The LU factors of `M(s)`, `det M(s)`, the scale `||M||_inf ||adj M||_1` and the rounding
    /// floor of the module docs.
    fn factorised(&self, s: Complex64) -> Factorised {
        let n = self.system.dim();
        let m = self.system.characteristic_matrix(s);
        let norm_m = (0..n)
            .map(|i| m.row(i).iter().map(modulus).sum::<f64>())
            .fold(0.0, f64::max);
        let max_m = m.iter().map(modulus).fold(0.0, f64::max);
        let lu = m.lu();
        let det = lu.determinant();
        let max_u = lu.u().iter().map(modulus).fold(0.0, f64::max);
        let rho = if max_m > 0.0 {
            (max_u / max_m).max(1.0)
        } else {
            1.0
        };
        let inverse = lu
            .try_inverse()
            .filter(|_| det != Complex64::new(0.0, 0.0) && det.is_finite());
        let adj_norm = match &inverse {
            Some(inv) => {
                let d = det.norm();
                (0..n)
                    .map(|j| inv.column(j).iter().map(modulus).sum::<f64>() * d)
                    .fold(0.0, f64::max)
            }
            // Singular to working precision: Hadamard's bound on the cofactors (the product of
            // the row sums of |M| without the largest).
            _ => {
                let sums: Vec<f64> = (0..n)
                    .map(|i| m_row_sum(&lu, i).max(f64::MIN_POSITIVE))
                    .collect();
                sums.iter().product::<f64>() / norm_m.max(f64::MIN_POSITIVE)
            }
        };
        let scale = norm_m * adj_norm;
        let phase = 1.0 + s.norm() * self.system.max_delay();
        let floor = 8.0 * n as f64 * f64::EPSILON * rho * phase * scale;
        Factorised {
            lu,
            inverse,
            det,
            scale,
            floor,
        }
    }

    /// `tr(M^{-1} M'(s)) = tr(M^{-1}) + sum_k tau_k e^{-s tau_k} tr(M^{-1} A_k)`, with
    /// `tr(M^{-1} A_k) = sum_ij (M^{-1})_ij (A_k)_ji` over the real matrices' nonzeros: no
    /// complex `M'(s)` is formed.
    fn trace_of_inverse_times_derivative(
        &self,
        inv: &DMatrix<Complex64>,
        s: Complex64,
    ) -> Complex64 {
        let n = self.system.dim();
        let mut t: Complex64 = (0..n).map(|i| inv[(i, i)]).sum();
        for term in self.system.delayed() {
            let mut acc = Complex64::new(0.0, 0.0);
            for i in 0..n {
                for j in 0..n {
                    let a = term.matrix[(j, i)];
                    if a != 0.0 {
                        acc += inv[(i, j)] * a;
                    }
                }
            }
            t += exp_neg(s, term.tau) * term.tau * acc;
        }
        t
    }

    /// `M''(s) = -sum_k tau_k^2 A_k e^{-s tau_k}`.
    fn second_derivative_matrix(&self, s: Complex64) -> DMatrix<Complex64> {
        let n = self.system.dim();
        let mut m = DMatrix::from_element(n, n, Complex64::new(0.0, 0.0));
        for term in self.system.delayed() {
            let e = crate::quasi_polynomial::exp_neg(s, term.tau) * (term.tau * term.tau);
            for (dst, &a) in m.iter_mut().zip(term.matrix.iter()) {
                if a != 0.0 {
                    *dst -= e * a;
                }
            }
        }
        m
    }

    /// `h^{(k)}(s)` for `first <= k <= order` by the trapezoidal rule on the Cauchy integral
    /// `h^{(k)}(s) = k! / (2 pi i) oint h(z) / (z - s)^{k+1} dz` over `|z - s| = r`, which
    /// converges geometrically for an entire `h`.
    fn cauchy_derivatives(&self, s: Complex64, first: usize, order: usize, out: &mut [Complex64]) {
        // The radius balances rounding (which grows like k! eps max|h| / r^k) against the
        // aliasing of the trapezoidal rule (like (r / rho)^samples, rho the scale on which h
        // changes, about 1 / span for the exponentials).
        let samples = 8 * (order + 4);
        let r = 0.5 / (1.0 + self.span);
        let values: Vec<(Complex64, Complex64)> = (0..samples)
            .map(|j| {
                let w = Complex64::from_polar(1.0, 2.0 * PI * j as f64 / samples as f64);
                (
                    w,
                    self.system
                        .characteristic_matrix(s + w * r)
                        .lu()
                        .determinant(),
                )
            })
            .collect();
        let mut factorial = 1.0;
        for (k, o) in out.iter_mut().enumerate().take(order + 1).skip(1) {
            factorial *= k as f64;
            if k < first {
                continue;
            }
            let sum: Complex64 = values.iter().map(|(w, h)| h * w.powi(-(k as i32))).sum();
            *o = sum * (factorial / (samples as f64 * r.powi(k as i32)));
        }
    }
}

/// One factorisation of `M(s)` and what is read off it.
struct Factorised {
    lu: nalgebra::linalg::LU<Complex64, nalgebra::Dyn, nalgebra::Dyn>,
    /// `M(s)^{-1}`, `None` when `M(s)` is singular to working precision.
    inverse: Option<DMatrix<Complex64>>,
    det: Complex64,
    scale: f64,
    floor: f64,
}

/// The `i`-th row sum of `|L U|`, which is `|P M|`'s: the rows of `M` permuted.
/// `|z|` as `sqrt(re^2 + im^2)`, `hypot`'s care for overflow and underflow only where the
/// square is not a normal number: the scales of a sample sum `n^2` moduli, and `hypot` was a
/// sixth of a 20-state chart's time.
fn modulus(z: &Complex64) -> f64 {
    let r = z.norm_sqr();
    if r.is_normal() {
        r.sqrt()
    } else {
        z.norm()
    }
}

fn m_row_sum(lu: &nalgebra::linalg::LU<Complex64, nalgebra::Dyn, nalgebra::Dyn>, i: usize) -> f64 {
    let (l, u) = (lu.l(), lu.u());
    (0..u.ncols())
        .map(|j| {
            (0..=i.min(j))
                .map(|k| l[(i, k)] * u[(k, j)])
                .sum::<Complex64>()
                .norm()
        })
        .sum()
}

impl Characteristic for Determinant {
    fn degree(&self) -> usize {
        self.system.dim()
    }

    fn delay_span(&self) -> f64 {
        self.span
    }

    fn max_delay(&self) -> f64 {
        self.span
    }

    fn delay_type(&self) -> DelayType {
        DelayType::Retarded
    }

    fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
        let m = self.system.characteristic_matrix(s);
        let lu = m.lu();
        let det = lu.determinant();
        out[0] = det;
        if order == 0 {
            return;
        }
        let Some(x) = lu.solve(&self.system.characteristic_matrix_derivative(s)) else {
            // Exactly singular: every derivative from the Cauchy integral.
            self.cauchy_derivatives(s, 1, order, out);
            return;
        };
        let t1 = x.trace();
        out[1] = det * t1;
        if order >= 2 {
            let y = lu
                .solve(&self.second_derivative_matrix(s))
                .map_or(Complex64::new(0.0, 0.0), |y| y.trace());
            let x2 = (&x * &x).trace();
            out[2] = det * (t1 * t1 - x2 + y);
        }
        if order >= 3 {
            self.cauchy_derivatives(s, 3, order, out);
        }
    }

    fn eval(&self, s: Complex64) -> Complex64 {
        self.system.characteristic_determinant(s)
    }

    fn scale(&self, s: Complex64) -> f64 {
        self.factorised(s).scale
    }

    fn rounding_floor(&self, s: Complex64) -> f64 {
        self.factorised(s).floor
    }

    fn sample(&self, s: Complex64, _with_floor: bool) -> Sample {
        let f = self.factorised(s);
        // (det M)' = det M tr(M^{-1} M') (Jacobi's formula), the trace from the inverse the
        // scale needs anyway: sum_ij (M^{-1})_ij M'_ji, no further solve.
        let inverse_trace = f
            .inverse
            .as_ref()
            .map(|inv| self.trace_of_inverse_times_derivative(inv, s));
        let dh = match inverse_trace.or_else(|| {
            f.lu.solve(&self.system.characteristic_matrix_derivative(s))
                .map(|x| x.trace())
        }) {
            Some(t) => f.det * t,
            None => {
                let mut d = [Complex64::new(0.0, 0.0); 2];
                self.cauchy_derivatives(s, 1, 1, &mut d);
                d[1]
            }
        };
        Sample {
            h: f.det,
            dh,
            scale: f.scale,
            floor: Some(f.floor),
        }
    }

    fn modulus_bound(&self, c: f64) -> f64 {
        // A root is an eigenvalue of A0 + sum_k A_k e^{-s tau_k}: |s| is at most any induced
        // norm of that matrix, and |e^{-s tau_k}| <= e^{-c tau_k} for Re s >= c.
        let bound = |(n0, nk): &(f64, Vec<f64>)| {
            n0 + nk
                .iter()
                .zip(self.system.delayed())
                .map(|(n, t)| n * (-c * t.tau).exp())
                .sum::<f64>()
        };
        bound(&self.norms_1).min(bound(&self.norms_inf))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear_system::DelayedTerm;

    fn system() -> LinearDelaySystem {
        LinearDelaySystem::new(
            DMatrix::from_row_slice(3, 3, &[0.0, 1.0, 0.0, -4.0, -0.2, 0.5, 0.3, 0.0, -1.0]),
            vec![
                DelayedTerm {
                    tau: 1.3,
                    matrix: DMatrix::from_row_slice(
                        3,
                        3,
                        &[0.0, 0.0, 0.0, 0.1, 0.3, 0.0, 0.0, -0.7, 0.2],
                    ),
                },
                DelayedTerm {
                    tau: 0.4,
                    matrix: DMatrix::from_row_slice(
                        3,
                        3,
                        &[0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.9],
                    ),
                },
            ],
        )
        .unwrap()
    }

    /// The LU determinant and its derivatives (Jacobi, second-order formula, Cauchy) against
    /// the exact expansion of the same determinant, an independent computation.
    #[test]
    fn derivatives_match_the_expansion() {
        let sys = system();
        let q = sys.characteristic_quasi_polynomial();
        let d = Determinant::new(sys);
        for s in [
            Complex64::new(0.3, 2.0),
            Complex64::new(-1.0, 0.5),
            Complex64::new(0.0, 7.0),
        ] {
            let mut a = [Complex64::new(0.0, 0.0); 6];
            let mut b = [Complex64::new(0.0, 0.0); 6];
            d.derivatives(s, 5, &mut a);
            q.derivatives(s, 5, &mut b);
            for k in 0..=5 {
                let tol = if k <= 2 { 1e-12 } else { 1e-7 };
                assert!(
                    (a[k] - b[k]).norm() <= tol * (1.0 + b[k].norm()),
                    "k = {k} at {s}: {} vs {}",
                    a[k],
                    b[k]
                );
            }
            // |det M| <= ||M|| ||adj M|| = |det M| cond(M), and the floor is a small multiple.
            let sample = d.sample(s, true);
            assert!(sample.h.norm() <= sample.scale * (1.0 + 1e-12));
            assert!((sample.h - b[0]).norm() <= 1e-12 * b[0].norm());
            assert!((sample.dh - b[1]).norm() <= 1e-12 * b[1].norm());
            let floor = sample.floor.unwrap();
            assert!(floor > 0.0 && floor < 1e-12 * sample.scale);
        }
        assert!((d.delay_span() - (0.4 + 1.3 + 1.3)).abs() < 1e-15);
        assert!(d.delay_span() >= q.max_delay() - q.delays()[0]);
    }
}
