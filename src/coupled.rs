//! The coupled system: the primary inertia `J_1` on its shaft `k_1, b_1`, carrying the absorber
//! (paper eqs. 12-13, corrected).
//!
//! With state `x = [th_a, th_a', th_1, th_1']` and the feedback
//! `u = g_v th_a'(t - tau) + g_p th_a(t)`:
//! ```text
//! x'(t) = A0 x(t) + A1 x(t - tau) + B f(t),
//! A0 = [[0, 1, 0, 0],
//!       [-(k_a - g_p)/J_a, -b_a/J_a,  k_a/J_a,          b_a/J_a],
//!       [0, 0, 0, 1],
//!       [ (k_a - g_p)/J_1,  b_a/J_1, -(k_a + k_1)/J_1, -(b_a + b_1)/J_1]],
//! A1[1][1] = g_v/J_a,  A1[3][1] = -g_v/J_1  (0-based; zero elsewhere),  B = [0, 0, 0, 1/J_1].
//! ```
//! The paper's eq. 16 puts `g_p` into the delayed matrix, but `g_p th_a(t)` is not delayed; its
//! eq. 15 is typeset with an extra row. `det(sI - A0 - A1 e^{-s tau})` is
//! ```text
//! s^4 + s^3 ((b_a + b_1)/J_1 + (b_a - g_v e^{-s tau})/J_a)
//!     + s^2 ((k_a - g_p)/J_a + (k_a + k_1)/J_1 + b_1 (b_a - g_v e^{-s tau})/(J_a J_1))
//!     + s (b_1 (k_a - g_p) + k_1 (b_a - g_v e^{-s tau}))/(J_a J_1)
//!     + k_1 (k_a - g_p)/(J_a J_1),
//! ```
//! whose constant term the paper's eq. 17 prints as `b_1 (k_a - g_p)/(J_a J_1)`.
//! The system is retarded: the delay never multiplies the highest derivative.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use spectral::{DelayedTerm, LinearDelaySystem};

use crate::error::ModelError;
use crate::params::Parameters;
use crate::tuning::Tuning;

/// Index of `th_1` in the state vector.
pub const THETA_1: usize = 2;
/// Index of `th_a` in the state vector.
pub const THETA_A: usize = 0;
/// The names of the state's components, in order (`dth` for a time derivative).
pub const STATE_NAMES: [&str; 4] = ["th_a", "dth_a", "th_1", "dth_1"];

/// An entry of the matrices: its formula, its value, and the inputs it depends on.
type Entry<'a> = (&'a str, f64, &'a [(&'a str, f64)]);

/// The primary system with a tuned absorber.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoupledSystem {
    /// Physical parameters.
    pub params: Parameters,
    /// The absorber's tuning.
    pub tuning: Tuning,
}

impl CoupledSystem {
    /// Couples the absorber tuned by `tuning` to the primary of `params`.
    pub fn new(params: Parameters, tuning: Tuning) -> Self {
        Self { params, tuning }
    }

    /// `A0` (see the module docs).
    pub fn a0(&self) -> DMatrix<f64> {
        let Parameters {
            k_a,
            b_a,
            j_a,
            k_1,
            b_1,
            j_1,
        } = self.params;
        let k_eff = k_a - self.tuning.g_p;
        DMatrix::from_row_slice(
            4,
            4,
            &[
                0.0,
                1.0,
                0.0,
                0.0,
                -k_eff / j_a,
                -b_a / j_a,
                k_a / j_a,
                b_a / j_a,
                0.0,
                0.0,
                0.0,
                1.0,
                k_eff / j_1,
                b_a / j_1,
                -(k_a + k_1) / j_1,
                -(b_a + b_1) / j_1,
            ],
        )
    }

    /// `A1` (see the module docs).
    pub fn a1(&self) -> DMatrix<f64> {
        let mut a1 = DMatrix::zeros(4, 4);
        a1[(1, 1)] = self.tuning.g_v / self.params.j_a;
        a1[(3, 1)] = -self.tuning.g_v / self.params.j_1;
        a1
    }

    /// The forcing vector `B = [0, 0, 0, 1/J_1]` of a torque `f(t)` on the primary.
    pub fn forcing_vector(&self) -> Vec<f64> {
        vec![0.0, 0.0, 0.0, 1.0 / self.params.j_1]
    }

    /// Checks that every entry of `A0`, `A1` and `B` is finite: finite parameters can still
    /// overflow (`b_1 = 1e308` makes `-(b_a + b_1)/J_1` infinite).
    ///
    /// # Errors
    /// [`ModelError::Overflow`] naming the entry and the most extreme parameter it depends on.
    pub fn check_finite(&self) -> Result<(), ModelError> {
        let p = &self.params;
        let t = &self.tuning;
        let (a0, a1) = (self.a0(), self.a1());
        let b = 1.0 / p.j_1;
        let entries: [Entry<'_>; 11] = [
            (
                "A0[1][0] = -(k_a - g_p)/j_a",
                a0[(1, 0)],
                &[("k_a", p.k_a), ("g_p", t.g_p), ("j_a", p.j_a)],
            ),
            (
                "A0[1][1] = -b_a/j_a",
                a0[(1, 1)],
                &[("b_a", p.b_a), ("j_a", p.j_a)],
            ),
            (
                "A0[1][2] = k_a/j_a",
                a0[(1, 2)],
                &[("k_a", p.k_a), ("j_a", p.j_a)],
            ),
            (
                "A0[1][3] = b_a/j_a",
                a0[(1, 3)],
                &[("b_a", p.b_a), ("j_a", p.j_a)],
            ),
            (
                "A0[3][0] = (k_a - g_p)/j_1",
                a0[(3, 0)],
                &[("k_a", p.k_a), ("g_p", t.g_p), ("j_1", p.j_1)],
            ),
            (
                "A0[3][1] = b_a/j_1",
                a0[(3, 1)],
                &[("b_a", p.b_a), ("j_1", p.j_1)],
            ),
            (
                "A0[3][2] = -(k_a + k_1)/j_1",
                a0[(3, 2)],
                &[("k_a", p.k_a), ("k_1", p.k_1), ("j_1", p.j_1)],
            ),
            (
                "A0[3][3] = -(b_a + b_1)/j_1",
                a0[(3, 3)],
                &[("b_a", p.b_a), ("b_1", p.b_1), ("j_1", p.j_1)],
            ),
            (
                "A1[1][1] = g_v/j_a",
                a1[(1, 1)],
                &[("g_v", t.g_v), ("j_a", p.j_a)],
            ),
            (
                "A1[3][1] = -g_v/j_1",
                a1[(3, 1)],
                &[("g_v", t.g_v), ("j_1", p.j_1)],
            ),
            ("B[3] = 1/j_1", b, &[("j_1", p.j_1)]),
        ];
        for (quantity, value, inputs) in entries {
            if value.is_finite() {
                continue;
            }
            // Blame the input farthest from 1 in orders of magnitude.
            let score = |v: f64| if v == 0.0 { 0.0 } else { v.abs().log10().abs() };
            let (field, v) = inputs
                .iter()
                .copied()
                .max_by(|a, b| score(a.1).total_cmp(&score(b.1)))
                .unwrap_or(("j_1", p.j_1));
            return Err(ModelError::Overflow {
                field: field.to_string(),
                value: v,
                quantity: quantity.to_string(),
            });
        }
        Ok(())
    }

    /// The linear delay system of [`CoupledSystem::linear_system`], checked.
    ///
    /// # Errors
    /// [`ModelError::Overflow`] when an entry overflows (see [`CoupledSystem::check_finite`]).
    pub fn try_linear_system(&self) -> Result<LinearDelaySystem, ModelError> {
        self.check_finite()?;
        self.assemble().map_err(|e| ModelError::Overflow {
            field: "g_v".into(),
            value: self.tuning.g_v,
            quantity: format!("A0 + A1 (the delay is zero): {e}"),
        })
    }

    /// The linear delay system `x' = A0 x + A1 x(t - tau)`. A zero delay (the extended DR on
    /// branch 1 with `alpha = 1`) or a zero gain (the passive absorber) is folded into `A0`, so
    /// the result then has no delayed term.
    ///
    /// # Panics
    /// When an entry overflows; [`CoupledSystem::try_linear_system`] reports it instead (problem
    /// files and the command line check it when they read the parameters).
    pub fn linear_system(&self) -> LinearDelaySystem {
        match self.assemble() {
            Ok(sys) => sys,
            Err(e) => panic!("coupled system with unchecked parameters: {e}"),
        }
    }

    fn assemble(&self) -> Result<LinearDelaySystem, spectral::SpectralError> {
        let mut a0 = self.a0();
        let a1 = self.a1();
        let delayed = if self.tuning.g_v == 0.0 {
            vec![]
        } else if self.tuning.tau == 0.0 {
            a0 += a1;
            vec![]
        } else {
            vec![DelayedTerm {
                tau: self.tuning.tau,
                matrix: a1,
            }]
        };
        LinearDelaySystem::new(a0, delayed)
    }

    /// Why `s = 0` is an exact characteristic root, when the parameters make it one: the
    /// constant term of `det M(s)`, `k_1 (k_a - g_p) / (J_a J_1)` (corrected eq. 17), vanishes
    /// exactly when `k_1 = 0` (the primary has no ground spring: a rigid-body mode) or
    /// `g_p = k_a` (the absorber's net stiffness is zero). Floating-point matrices cannot show
    /// this exactly, the closed form can.
    pub fn exact_zero_root(&self) -> Option<String> {
        if self.params.k_1 == 0.0 {
            Some("s = 0 is an exact root: k_1 = 0 leaves the primary a rigid-body mode (det M(0) = k_1 (k_a - g_p) / (J_a J_1) = 0)".into())
        } else if self.params.k_a - self.tuning.g_p == 0.0 {
            Some("s = 0 is an exact root: g_p = k_a leaves the absorber no net stiffness (det M(0) = k_1 (k_a - g_p) / (J_a J_1) = 0)".into())
        } else {
            None
        }
    }

    /// The root finders' problem: [`CoupledSystem::linear_system`] with the exact zero root
    /// of [`CoupledSystem::exact_zero_root`] when there is one.
    ///
    /// # Errors
    /// Matrices that overflow ([`CoupledSystem::try_linear_system`]) or an expansion of
    /// `det M(s)` that overflows.
    pub fn try_root_problem(&self) -> Result<spectral::roots::Problem, crate::Error> {
        let problem = spectral::roots::Problem::try_from_system(self.try_linear_system()?)?;
        Ok(match self.exact_zero_root() {
            Some(reason) => problem.with_exact_zero_root(reason),
            None => problem,
        })
    }

    /// The complex frequency response `X(j w) = M(j w)^{-1} B` of the state to `f = e^{j w t}`;
    /// `None` when `M(j w)` is singular (a root on the imaginary axis at `w`).
    pub fn frequency_response(&self, omega: f64) -> Option<Vec<Complex64>> {
        let sys = self.linear_system();
        let m = sys.characteristic_matrix(Complex64::new(0.0, omega));
        let b = DVector::from_iterator(4, self.forcing_vector().into_iter().map(Complex64::from));
        m.lu().solve(&b).map(|x| x.iter().copied().collect())
    }

    /// The receptance `|Theta_1 / F (j w)|` [rad/(N m)]: the steady-state amplitude of `th_1`
    /// per unit torque amplitude at `w` (when the coupled system is stable).
    pub fn receptance(&self, omega: f64) -> f64 {
        self.frequency_response(omega)
            .map_or(f64::INFINITY, |x| x[THETA_1].norm())
    }
}
