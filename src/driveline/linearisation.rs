//! The linearisation of the driveline about its operating point, `x' = A0 x + A1 x(t - tau) +
//! B T_ripple sin(w t)` in deviations (see the [module documentation](super)), as a
//! [`LinearDelaySystem`] for the `spectral` crate, and its frequency response
//! `X(j w) = M(j w)^{-1} B`, `M(s) = s I - A0 - A1 e^{-s tau}`.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use spectral::{DelayedTerm, LinearDelaySystem};

use super::model::Driveline;
use super::{DIM, PHI_1, PHI_C, TH_R, W_1, W_E, W_L, W_R};
use crate::params::Parameters;

impl Driveline {
    /// The linearisation about the operating point, with the DR's feedback on (`dr_on`, using
    /// the tuning of the control) or off (`u = 0`). States are deviations from
    /// [`super::OperatingPoint::state`]; with the DR off (or no tuning) there is no delayed term.
    pub fn linear_system(&self, dr_on: bool) -> LinearDelaySystem {
        let (a0, a1) = self.matrices(dr_on);
        let delayed = match (dr_on, self.control.tuning()) {
            (true, Some(t)) => vec![DelayedTerm {
                tau: t.tau,
                matrix: a1,
            }],
            _ => vec![],
        };
        LinearDelaySystem::new(a0, delayed)
            .expect("validated parameters give finite square matrices")
    }

    /// `A0` and `A1` of the linearisation (see [`Driveline::linear_system`]).
    pub fn matrices(&self, dr_on: bool) -> (DMatrix<f64>, DMatrix<f64>) {
        let p = &self.params;
        let Parameters {
            k_a,
            b_a,
            j_a,
            k_1,
            b_1,
            j_1,
        } = p.table_1;
        let (g_p, g_v) = match (dr_on, self.control.tuning()) {
            (true, Some(t)) => (t.g_p, t.g_v),
            _ => (0.0, 0.0),
        };
        let (i_t, k_c, b_c, j_e) = (p.i_t, p.k_c, p.b_c, p.j_e);
        let c_aero = self.op.road_damping;
        let mut a0 = DMatrix::zeros(DIM, DIM);
        let mut a1 = DMatrix::zeros(DIM, DIM);
        // phi_c' = w_e - i_t w_1
        a0[(PHI_C, W_E)] = 1.0;
        a0[(PHI_C, W_1)] = -i_t;
        // J_e w_e' = -T_c
        a0[(W_E, PHI_C)] = -k_c / j_e;
        a0[(W_E, W_E)] = -b_c / j_e;
        a0[(W_E, W_1)] = b_c * i_t / j_e;
        // J_1 w_1' = i_t T_c - T_s + (k_a - g_p) th_r + b_a w_r - g_v w_r(t - tau)
        let row_1 = [
            (PHI_C, i_t * k_c),
            (W_E, i_t * b_c),
            (W_1, -(i_t * i_t * b_c + b_1)),
            (PHI_1, -k_1),
            (W_L, b_1),
            (TH_R, k_a - g_p),
            (W_R, b_a),
        ];
        for &(j, v) in &row_1 {
            a0[(W_1, j)] = v / j_1;
        }
        a1[(W_1, W_R)] = -g_v / j_1;
        // phi_1' = w_1 - w_L
        a0[(PHI_1, W_1)] = 1.0;
        a0[(PHI_1, W_L)] = -1.0;
        // J_load w_L' = T_s - c_aero w_L
        a0[(W_L, W_1)] = b_1 / self.j_load;
        a0[(W_L, PHI_1)] = k_1 / self.j_load;
        a0[(W_L, W_L)] = -(b_1 + c_aero) / self.j_load;
        // th_r' = w_r
        a0[(TH_R, W_R)] = 1.0;
        // w_r' = (-(k_a - g_p) th_r - b_a w_r + g_v w_r(t - tau)) / J_a - w_1'
        for &(j, v) in &row_1 {
            a0[(W_R, j)] = -v / j_1;
        }
        a0[(W_R, TH_R)] -= (k_a - g_p) / j_a;
        a0[(W_R, W_R)] -= b_a / j_a;
        a1[(W_R, W_R)] = g_v / j_a + g_v / j_1;
        (a0, a1)
    }

    /// The input vector of the ripple torque, `B = e_{w_e} / J_e`.
    pub fn forcing_vector(&self) -> Vec<f64> {
        let mut b = vec![0.0; DIM];
        b[W_E] = 1.0 / self.params.j_e;
        b
    }

    /// The complex steady-state response `X(j w) = M(j w)^{-1} B` of the linearisation's state
    /// to a unit ripple `e^{j w t}` (N m), DR on or off; `None` when `M(j w)` is singular.
    pub fn frequency_response(&self, omega: f64, dr_on: bool) -> Option<Vec<Complex64>> {
        let m = self
            .linear_system(dr_on)
            .characteristic_matrix(Complex64::new(0.0, omega));
        let b = DVector::from_iterator(DIM, self.forcing_vector().into_iter().map(Complex64::from));
        m.lu().solve(&b).map(|x| x.iter().copied().collect())
    }
}
