//! The characteristic function: what every root finder sees.
//!
//! A root finder needs only a few things from the function `h` whose zeros it looks for:
//! its value and derivatives at a point, the size of the terms that cancel in it (to judge a
//! residual), a model of its evaluation error (to know when a small value is noise), and a few
//! global facts (the degree in `s`, the spread of its exponentials, whether it is retarded or
//! neutral, where its roots can lie). [`Characteristic`] is that interface (in the spirit of
//! NEP-PACK, where solvers see only the nonlinear eigenproblem's function); the finders,
//! the argument principle, Newton's method, the root verification and the certified rightmost
//! root of [`crate::roots`] take a `&dyn Characteristic`.
//!
//! Two implementations:
//! - [`QuasiPolynomial`]: `h(s) = sum_j p_j(s) e^{-s tau_j}`, given or the exact expansion of
//!   `det M(s)`.
//! - [`Determinant`]: `h(s) = det M(s)` of a linear delay system, `M(s) = s I - A0 -
//!   sum_k A_k e^{-s tau_k}`, evaluated by LU decomposition with partial pivoting, its
//!   derivative by Jacobi's formula `h' = h tr(M^{-1} M')`, its second derivative by
//!   `h'' = h [tr(M^{-1} M')^2 - tr((M^{-1} M')^2) + tr(M^{-1} M'')]`, higher ones by the
//!   Cauchy integral on a small circle. No expansion, so any dimension works (cost `O(n^3)`
//!   per evaluation).
//!
//! # The rounding floor of an LU determinant
//! LU with partial pivoting computes the factors of `M + E` with `|E| <= gamma_n |L| |U|`
//! (Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., SIAM 2002, thm. 9.3),
//! so the computed determinant is `det(M + E) = det M + tr(adj(M) E) + O(E^2)`, and
//! `|tr(adj(M) E)| <= ||adj M||_1 ||E||_inf`. [`Determinant`] takes
//! `phi(s) = 8 n eps rho (1 + |s| tau_max) ||M(s)||_inf ||adj M(s)||_1`, with `rho =
//! max|U| / max|M|` the observed growth factor and `adj M = det(M) M^{-1}` from the same
//! factors; the factor `1 + |s| tau_max` covers the rounding of the phases `s tau_k`. The
//! scale against which `|det M(s)|` is judged is `||M(s)||_inf ||adj M(s)||_1`: their ratio
//! is about `1 / cond(M(s))`, zero at a root, and the floor is `8 n eps rho (1 + |s| tau_max)`
//! times the scale, as a quasi-polynomial's floor is a small multiple of its scale. This is a
//! first-order model, as is the quasi-polynomial's (docs/accuracy.md, "What certified means"):
//! it is the size of the noise in the computed `det M(s)` near a root, where `adj M` stays
//! finite while `M^{-1}` does not.

use std::fmt;

use num_complex::Complex64;

use crate::quasi_polynomial::{DelayType, QuasiPolynomial};

mod determinant;
mod expansion;
pub mod neutral;

pub use determinant::Determinant;
pub(crate) use expansion::cauchy_bound;
pub use neutral::{
    chain_bound, commensurate_difference, torus_chain_bound, CommensurateDifference,
};

/// The highest derivative order [`Characteristic::derivatives`] must support.
pub const MAX_DERIVATIVE_ORDER: usize = 16;

/// A characteristic function `h`, entire in `s`, with real coefficients
/// (`h(conj s) = conj h(s)`), as the root finders see it (module docs).
pub trait Characteristic: Send + Sync + fmt::Debug {
    /// The degree of `h` in `s` (the number of roots of the principal part; for a system its
    /// dimension).
    fn degree(&self) -> usize;

    /// The spread of the exponentials of `h`: the largest minus the smallest `tau` of its terms
    /// `e^{-s tau}` (an upper bound when not known exactly). Along a vertical line `h` turns at
    /// most about this fast; QPmR's default grid step and the argument principle's initial
    /// sampling are set from it.
    fn delay_span(&self) -> f64;

    /// The largest `tau` of the terms `e^{-s tau}` of `h` (an upper bound when not known
    /// exactly): the rate at which the phase of its slowest-decaying term turns along a
    /// vertical line.
    fn max_delay(&self) -> f64;

    /// The largest `tau` of any one factor `e^{-s tau}` that `h` is built from, when `h` is a
    /// product or determinant of such factors (for `det M(s)`, the largest delay of the
    /// system, where [`Characteristic::max_delay`] is the largest exponent of a Leibniz term);
    /// by default [`Characteristic::max_delay`]. The detrended count
    /// ([`crate::roots::kernels::detrend`]) starts its first pass at this rate, where the fitted
    /// trend has taken out the turning of the products.
    fn entry_delay(&self) -> f64 {
        self.max_delay()
    }

    /// Retarded, neutral or advanced.
    fn delay_type(&self) -> DelayType;

    /// `h(s), h'(s), ..., h^{(order)}(s)` into `out[0..=order]`
    /// (`order <= MAX_DERIVATIVE_ORDER`, `out.len() > order`).
    fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]);

    /// The size of the terms that cancel in `h(s)`: the relative residual of a root is
    /// `|h(s)| / scale(s)`.
    fn scale(&self, s: Complex64) -> f64;

    /// The model of the error of the computed `h(s)` (module docs).
    fn rounding_floor(&self, s: Complex64) -> f64;

    /// An upper bound on `|s|` over the roots with `Re s >= c` (`+inf` when none is known, for
    /// instance left of a neutral problem's chain bound).
    fn modulus_bound(&self, c: f64) -> f64;

    /// For a neutral `h`, the chain bound `(c_D, exact)` (see [`crate::roots::chain_bound`]);
    /// `None` otherwise.
    fn chain_bound(&self) -> Option<(f64, bool)> {
        None
    }

    /// The quasi-polynomial, when `h` is one.
    fn as_quasi_polynomial(&self) -> Option<&QuasiPolynomial> {
        None
    }

    /// `h(s)`.
    fn eval(&self, s: Complex64) -> Complex64 {
        let mut d = [Complex64::new(0.0, 0.0); 1];
        self.derivatives(s, 0, &mut d);
        d[0]
    }

    /// `(h(s), h'(s))`.
    fn eval_with_derivative(&self, s: Complex64) -> (Complex64, Complex64) {
        let mut d = [Complex64::new(0.0, 0.0); 2];
        self.derivatives(s, 1, &mut d);
        (d[0], d[1])
    }

    /// `h(s)`, `h'(s)`, the scale and, when `with_floor` (or when it costs nothing more), the
    /// rounding floor at `s`, in one call: implementations that factorise a matrix do it once.
    fn sample(&self, s: Complex64, with_floor: bool) -> Sample {
        let (h, dh) = self.eval_with_derivative(s);
        Sample {
            h,
            dh,
            scale: self.scale(s),
            floor: with_floor.then(|| self.rounding_floor(s)),
        }
    }

    /// An evaluator of `Re h` along rows of a grid with the given real parts (QPmR's inner
    /// loop); implementations may precompute what the rows share.
    fn row_evaluator<'a>(&'a self, xs: &[f64]) -> Box<dyn RowEvaluator + 'a> {
        Box::new(PointwiseRows {
            h: self,
            xs: xs.to_vec(),
        })
    }
}

/// What [`Characteristic::sample`] returns.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// `h(s)`.
    pub h: Complex64,
    /// `h'(s)`.
    pub dh: Complex64,
    /// [`Characteristic::scale`].
    pub scale: f64,
    /// [`Characteristic::rounding_floor`], when it was asked for or came for free.
    pub floor: Option<f64>,
}

/// `Re h(x_i + i y)` along one grid row ([`Characteristic::row_evaluator`]).
pub trait RowEvaluator: Send + Sync {
    /// `Re h(x_i + i y)` for every column `i`, into `out`.
    fn real_row(&self, y: f64, out: &mut [f64]);
}

struct PointwiseRows<'a, C: ?Sized> {
    h: &'a C,
    xs: Vec<f64>,
}

impl<C: Characteristic + ?Sized> RowEvaluator for PointwiseRows<'_, C> {
    fn real_row(&self, y: f64, out: &mut [f64]) {
        for (o, &x) in out.iter_mut().zip(&self.xs) {
            *o = self.h.eval(Complex64::new(x, y)).re;
        }
    }
}
