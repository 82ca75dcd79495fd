//! The characteristic matrix of the linearisation at a (not necessarily equilibrium) constant
//! state: `Delta(lambda) = lambda I - A0 - sum_k A_k e^{-lambda tau_k}` with `A0 = df/dx(t)` and
//! `A_k = df/dx(t - tau_k)` exact (symbolic), and its derivative
//! `Delta'(lambda) = I + sum_k tau_k A_k e^{-lambda tau_k}` (Hale & Verduyn Lunel 1993, ch. 7;
//! the sign convention of Janssens 2010 and of DDE-BIFTOOL's normal-form extension).

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::nonlinear::NonlinearSystem;

/// The Jacobians of a system at a constant state, with the delays they belong to.
#[derive(Debug, Clone)]
pub struct Linearised {
    /// `df/dx(t)`.
    pub a0: DMatrix<f64>,
    /// `df/dx(t - tau_k)`, one per [`Linearised::delays`].
    pub ak: Vec<DMatrix<f64>>,
    /// The distinct positive delays `tau_k`.
    pub delays: Vec<f64>,
}

impl Linearised {
    /// The Jacobians of `system` at the constant state `x`.
    pub fn at(system: &NonlinearSystem, x: &[f64]) -> Self {
        let (a0, ak) = system.jacobians(x);
        Self {
            a0,
            ak,
            delays: system.delay_values().to_vec(),
        }
    }

    /// The state dimension.
    pub fn dim(&self) -> usize {
        self.a0.nrows()
    }

    /// `A0 + sum_k A_k`: the Jacobian of `x -> f(x, ..., x)`, `-Delta(0)`.
    pub fn equilibrium_jacobian(&self) -> DMatrix<f64> {
        self.ak.iter().fold(self.a0.clone(), |acc, a| acc + a)
    }

    /// `Delta(lambda)`.
    pub fn delta(&self, lambda: Complex64) -> DMatrix<Complex64> {
        let n = self.dim();
        let mut m = DMatrix::from_fn(n, n, |i, j| {
            Complex64::new(-self.a0[(i, j)], 0.0) + if i == j { lambda } else { 0.0.into() }
        });
        for (a, &tau) in self.ak.iter().zip(&self.delays) {
            let e = (-lambda * tau).exp();
            m.zip_apply(a, |mij, aij| *mij -= e * aij);
        }
        m
    }

    /// `Delta'(lambda) = I + sum_k tau_k A_k e^{-lambda tau_k}`.
    pub fn delta_prime(&self, lambda: Complex64) -> DMatrix<Complex64> {
        let n = self.dim();
        let mut m = DMatrix::<Complex64>::identity(n, n);
        for (a, &tau) in self.ak.iter().zip(&self.delays) {
            let e = (-lambda * tau).exp() * tau;
            m.zip_apply(a, |mij, aij| *mij += e * aij);
        }
        m
    }
}

/// The right and left null vectors `(v, w)` of a (numerically) singular square matrix `m`:
/// the singular vectors of its smallest singular value, with that value. `m v ~ 0`,
/// `w^H m ~ 0`, both of unit norm.
pub fn null_vectors(m: &DMatrix<Complex64>) -> (Vec<Complex64>, Vec<Complex64>, f64) {
    let svd = m.clone().svd(true, true);
    let (j, sigma) =
        svd.singular_values
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (j, s)| {
                    if s < best.1 {
                        (j, s)
                    } else {
                        best
                    }
                },
            );
    let (Some(u), Some(v_t)) = (svd.u.as_ref(), svd.v_t.as_ref()) else {
        unreachable!("svd(true, true) computes both factors")
    };
    // m = U S V^H: the right singular vector is the conjugate of row j of V^H.
    let right = v_t.row(j).iter().map(|z| z.conj()).collect();
    let left = u.column(j).iter().copied().collect();
    (right, left, sigma)
}
