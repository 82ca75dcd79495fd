//! The Dormand-Prince 5(4) pair (Dormand & Prince, *J. Comput. Appl. Math.* 6, 1980) with the
//! continuous extension of order 4 of Hairer's `DOPRI5` (Hairer, Norsett & Wanner, *Solving
//! Ordinary Differential Equations I*, 2nd ed., §II.6):
//! `x(t_n + theta h) = r1 + theta (r2 + (1-theta) (r3 + theta (r4 + (1-theta) r5)))`. Seven
//! stages, the last the first of the next step (FSAL); the error estimate is the difference to
//! the embedded 4th-order solution, in the root-mean-square norm; PI controller with
//! `beta = 0.04`.

use super::dense::alternating_horner;
use super::pair::EmbeddedPair;

/// Dormand-Prince 5(4) (Dormand & Prince 1980) with the continuous extension of `DOPRI5`.
#[derive(Debug, Clone, Copy, Default)]
pub struct Dp54;

impl EmbeddedPair for Dp54 {
    const INTEGRATOR_NAME: &'static str = "method-of-steps";
    const ORDER: u32 = 5;
    const EMBEDDED_ORDER: u32 = 4;
    const STAGES: usize = 7;
    const EXTRA: usize = 0;
    const NCOEF: usize = 5;
    const C: &'static [f64] = &[0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    const A: &'static [&'static [f64]] = &[
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    const D: &'static [&'static [f64]] = &[&[
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ]];
    const EXPO1: f64 = 0.2 - 0.75 * 0.04;
    const BETA: f64 = 0.04;
    const SAFE: f64 = 0.9;
    const FAC_MIN: f64 = 0.2;
    const FAC_MAX: f64 = 10.0;
    const MIN_BREAKPOINT_ORDER: usize = 0;

    #[inline(always)]
    fn dense_eval(r: &[f64], dim: usize, theta: f64, out: &mut [f64]) {
        alternating_horner::<5>(r, dim, theta, out);
    }

    #[inline]
    fn error_norm(k: &[f64], dim: usize, h: f64, scale: &[f64]) -> f64 {
        /// Error coefficients `b - b_hat` for k1..k7.
        const E: [f64; 7] = [
            71.0 / 57600.0,
            0.0,
            -71.0 / 16695.0,
            71.0 / 1920.0,
            -17253.0 / 339200.0,
            22.0 / 525.0,
            -1.0 / 40.0,
        ];
        let mut sum = 0.0;
        for (i, s) in scale.iter().enumerate().take(dim) {
            let mut acc = 0.0;
            for (j, e) in E.iter().enumerate() {
                acc += e * k[j * dim + i];
            }
            let v = h * acc / s;
            sum += v * v;
        }
        (sum / dim as f64).sqrt()
    }
}
