//! A sparse modal system: many moderately damped modes, each with delayed feedback, known mode
//! by mode.
//!
//! # Construction
//! `M` modes `q_j'' + 2 zeta_j w_j q_j' + w_j^2 q_j = u_j` with `zeta_j` uniform in
//! `[0.01, 0.05]`, `w_j` log-spaced from 1 to 10 rad/s (each jittered by up to a quarter of the
//! spacing), and delayed position feedback `u_j = -g_j q_j(t - tau)` with a common delay `tau`
//! and the small gain `g_j = r_j zeta_j w_j^2`, `r_j` uniform in `[0, 1]`. To first order the
//! feedback moves the mode's root `-zeta w + i w` by `g e^{-i w tau} / (-2 i w)`, whose real
//! part is `g sin(w tau) / (2 w) <= r zeta w / 2`: every mode stays stable, by at least about
//! half its own damping (a margin of a few thousandths for the lowest modes). The states are
//! `[q_1, q_1', ..., q_M, q_M']` (`n = 2 M`).
//!
//! Uncoupled ([`ModalParameters::coupling`] 0) the system is block diagonal, and its roots are
//! those of the modes' quasi-polynomials `s^2 + 2 zeta_j w_j s + w_j^2 + g_j e^{-s tau}`
//! ([`ModalSystem::mode_quasi_polynomial`]), whose rightmost roots the scalar finder certifies
//! independently of any sparse method ([`ModalSystem::planted_rightmost`]). With a coupling
//! `eps > 0`, neighbouring modes are joined by springs of stiffness `eps w_j w_{j+1}`
//! (`q_j'' += -k (q_j - q_{j+1})`, `q_{j+1}'' += -k (q_{j+1} - q_j)`): one connected system,
//! whose roots only an independent method (the dense path at a small size) knows.

use num_complex::Complex64;

use super::SplitMix64;
use crate::quasi_polynomial::QuasiPolynomial;
use crate::roots::{rightmost, Problem, RightmostOptions};
use crate::sparse::{SparseDelaySystem, SparseDelayedTerm, SparseMatrix};

/// The parameters of [`modal_system`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalParameters {
    /// Number of modes `M` (`n = 2 M` states).
    pub modes: usize,
    /// The seed of the damping ratios, gains and frequency jitter.
    pub seed: u64,
    /// The common delay of the feedback.
    pub tau: f64,
    /// The relative stiffness `eps` of the springs between neighbouring modes (0: uncoupled).
    pub coupling: f64,
}

impl ModalParameters {
    /// `modes` uncoupled modes, the delay 0.5.
    pub fn uncoupled(modes: usize, seed: u64) -> Self {
        Self {
            modes,
            seed,
            tau: 0.5,
            coupling: 0.0,
        }
    }
}

/// A modal system and its modes' data.
#[derive(Debug, Clone)]
pub struct ModalSystem {
    /// The parameters it was built from.
    pub parameters: ModalParameters,
    /// The sparse system (`n = 2 M`).
    pub system: SparseDelaySystem,
    /// The damping ratios `zeta_j`.
    pub zeta: Vec<f64>,
    /// The natural frequencies `w_j` (rad/s).
    pub omega: Vec<f64>,
    /// The feedback gains `g_j`.
    pub gain: Vec<f64>,
}

/// The modal system of `p` (module docs).
///
/// # Panics
/// When `p.modes` is 0, or `p.tau` or `p.coupling` is negative or not finite.
pub fn modal_system(p: &ModalParameters) -> ModalSystem {
    assert!(p.modes > 0, "a modal system needs at least one mode");
    assert!(p.tau.is_finite() && p.tau >= 0.0, "the delay must be >= 0");
    assert!(
        p.coupling.is_finite() && p.coupling >= 0.0,
        "the coupling must be >= 0"
    );
    let m = p.modes;
    let mut rng = SplitMix64::new(p.seed ^ 0x40DA_1F00);
    let step = if m > 1 { 1.0 / (m - 1) as f64 } else { 0.0 };
    let mut zeta = Vec::with_capacity(m);
    let mut omega = Vec::with_capacity(m);
    let mut gain = Vec::with_capacity(m);
    for j in 0..m {
        let z = rng.range(0.01, 0.05);
        let jitter = if m > 1 { rng.range(-0.25, 0.25) } else { 0.0 };
        let w = 10f64.powf(((j as f64 + jitter) * step).clamp(0.0, 1.0));
        let g = rng.range(0.0, 1.0) * z * w * w;
        zeta.push(z);
        omega.push(w);
        gain.push(g);
    }
    let n = 2 * m;
    let mut a0 = Vec::with_capacity(4 * m);
    let mut a1 = Vec::with_capacity(m);
    for j in 0..m {
        let (q, v) = (2 * j, 2 * j + 1);
        let (z, w) = (zeta[j], omega[j]);
        a0.push((q, v, 1.0));
        a0.push((v, q, -w * w));
        a0.push((v, v, -2.0 * z * w));
        a1.push((v, q, -gain[j]));
    }
    if p.coupling > 0.0 {
        for j in 0..m.saturating_sub(1) {
            let k = p.coupling * omega[j] * omega[j + 1];
            let (qa, va, qb, vb) = (2 * j, 2 * j + 1, 2 * j + 2, 2 * j + 3);
            a0.extend([(va, qa, -k), (va, qb, k), (vb, qb, -k), (vb, qa, k)]);
        }
    }
    let a0 = SparseMatrix::from_triplets("a0", n, n, &a0).expect("finite parameters");
    let a1 = SparseMatrix::from_triplets("a1", n, n, &a1).expect("finite parameters");
    let system = SparseDelaySystem::new(
        a0,
        vec![SparseDelayedTerm {
            tau: p.tau,
            matrix: a1,
        }],
    )
    .expect("valid modal parameters");
    ModalSystem {
        parameters: *p,
        system,
        zeta,
        omega,
        gain,
    }
}

impl ModalSystem {
    /// Mode `j`'s characteristic quasi-polynomial `s^2 + 2 zeta w s + w^2 + g e^{-s tau}`
    /// (the system's determinant is their product when uncoupled).
    pub fn mode_quasi_polynomial(&self, j: usize) -> QuasiPolynomial {
        let (z, w, g) = (self.zeta[j], self.omega[j], self.gain[j]);
        QuasiPolynomial::new(
            vec![0.0, self.parameters.tau],
            vec![vec![w * w, 2.0 * z * w, 1.0], vec![g]],
        )
        .expect("finite mode parameters")
    }

    /// The uncoupled system's rightmost root (`Im >= 0`) and its error bound: the rightmost of
    /// the modes' rightmost roots, each certified by [`rightmost()`] on the mode's
    /// quasi-polynomial (an independent method). `None` when the system is coupled or a
    /// mode's certificate fails.
    pub fn planted_rightmost(&self) -> Option<(Complex64, f64)> {
        if self.parameters.coupling != 0.0 {
            return None;
        }
        let mut best: Option<(Complex64, f64)> = None;
        for j in 0..self.zeta.len() {
            let problem = Problem::from_quasi_polynomial(self.mode_quasi_polynomial(j));
            let r = rightmost(&problem, &RightmostOptions::default()).ok()?;
            if !r.certified {
                return None;
            }
            let root = r.rightmost?;
            if best.is_none_or(|(b, _)| root.value.re > b.re) {
                best = Some((root.value, r.abscissa_error));
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn modes_are_stable_with_a_small_margin() {
        let m = modal_system(&ModalParameters::uncoupled(16, 1));
        assert_eq!(m.system.dim(), 32);
        let (s, e) = m.planted_rightmost().unwrap();
        assert!(s.re < 0.0 && s.re > -0.05, "{s}");
        assert!(e < 1e-9);
        assert!(m.omega.iter().all(|w| (1.0..=10.0).contains(w)));
    }
}
