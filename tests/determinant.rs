//! The exact expansion of `det M(s)`: against the corrected eq. 17 of the paper, coefficient by
//! coefficient, and against LU determinants of random systems.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use num_complex::Complex64;
use spectral::{DelayedTerm, LinearDelaySystem};
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::tuning::{classical, extended, passive};
use torsional_dr::{Parameters, Tuning};

/// Corrected eq. 17, derived by hand from eqs. 12-13: `p0 + p1 e^{-s tau}`, ascending powers.
fn eq17_corrected(p: &Parameters, t: &Tuning) -> (Vec<f64>, Vec<f64>) {
    let (ka, ba, ja, k1, b1, j1) = (p.k_a, p.b_a, p.j_a, p.k_1, p.b_1, p.j_1);
    let (gp, gv) = (t.g_p, t.g_v);
    let p0 = vec![
        k1 * (ka - gp) / (ja * j1),
        (b1 * (ka - gp) + ba * k1) / (ja * j1),
        (ka - gp) / ja + (ka + k1) / j1 + b1 * ba / (ja * j1),
        (ba + b1) / j1 + ba / ja,
        1.0,
    ];
    let p1 = vec![0.0, -k1 * gv / (ja * j1), -b1 * gv / (ja * j1), -gv / ja];
    (p0, p1)
}

fn assert_close(a: f64, b: f64, rel: f64, what: &str) {
    assert!(
        (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300),
        "{what}: {a} vs {b}"
    );
}

#[test]
fn coupled_system_expansion_equals_corrected_eq_17() {
    let p = Parameters::TABLE_1;
    let mut tunings = Vec::new();
    for hz in [15.0, 30.0, 80.0] {
        let w = 2.0 * PI * hz;
        tunings.push(extended(&p, w, 1.0, 2).unwrap());
        tunings.push(extended(&p, w, 0.7, 3).unwrap());
        tunings.push(classical(&p, w, 2).unwrap());
    }
    for t in tunings {
        let cs = CoupledSystem::new(p, t);
        let q = cs.linear_system().characteristic_quasi_polynomial();
        let (p0, p1) = eq17_corrected(&p, &t);
        assert_eq!(q.delays().len(), 2);
        assert_close(q.delays()[1], t.tau, 1e-15, "delay");
        assert_eq!(q.coefficients()[0].len(), p0.len());
        for (i, (&a, &b)) in q.coefficients()[0].iter().zip(&p0).enumerate() {
            assert_close(a, b, 1e-13, &format!("p0 s^{i}"));
        }
        assert_eq!(q.coefficients()[1].len(), p1.len());
        for (i, (&a, &b)) in q.coefficients()[1].iter().zip(&p1).enumerate() {
            assert_close(a, b, 1e-13, &format!("p1 s^{i}"));
        }
        // The constant term as printed in eq. 17, b_1 (k_a - g_p)/(J_a J_1), is wrong.
        let printed_constant = p.b_1 * (p.k_a - t.g_p) / (p.j_a * p.j_1);
        let c0 = q.coefficients()[0][0];
        assert!((c0 - printed_constant).abs() > 1e-3 * c0.abs());
    }
}

#[test]
fn passive_absorber_has_no_delay() {
    let p = Parameters::TABLE_1;
    let t = passive(&p, 2.0 * PI * 30.0).unwrap();
    let q = CoupledSystem::new(p, t)
        .linear_system()
        .characteristic_quasi_polynomial();
    assert_eq!(q.delays(), &[0.0]);
    let (p0, _) = eq17_corrected(&p, &t);
    for (&a, &b) in q.coefficients()[0].iter().zip(&p0) {
        assert_close(a, b, 1e-13, "passive");
    }
}

/// xorshift64*: a reproducible generator, so a failure can be replayed.
struct Rng(u64);
impl Rng {
    fn next_f64(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    fn matrix(&mut self, n: usize, density: f64) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| {
            if self.next_f64() < density {
                self.uniform(-2.0, 2.0)
            } else {
                0.0
            }
        })
    }
}

#[test]
fn expansion_equals_lu_determinant_of_random_systems() {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    let mut checked = 0;
    for n in 1..=6 {
        for k in 1..=3 {
            for trial in 0..4 {
                let density = if trial % 2 == 0 { 1.0 } else { 0.5 };
                // Commensurate delays on odd trials, so that monomials merge.
                let delayed = (0..k)
                    .map(|j| DelayedTerm {
                        tau: if trial % 2 == 1 {
                            0.5 * (j + 1) as f64
                        } else {
                            rng.uniform(0.1, 2.0)
                        },
                        matrix: rng.matrix(n, density),
                    })
                    .collect();
                let sys = LinearDelaySystem::new(rng.matrix(n, density), delayed).unwrap();
                let q = sys.characteristic_quasi_polynomial();
                for _ in 0..5 {
                    let s = Complex64::new(rng.uniform(-1.0, 1.0), rng.uniform(-3.0, 3.0));
                    let expanded = q.eval(s);
                    let lu = sys.characteristic_determinant(s);
                    let err = (expanded - lu).norm() / lu.norm().max(expanded.norm());
                    assert!(
                        err < 1e-12,
                        "n={n} k={k} trial={trial} s={s}: rel err {err}"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 6 * 3 * 4 * 5);
}

#[test]
fn expansion_handles_dimension_8_with_3_delays() {
    let mut rng = Rng(42);
    let delayed = (0..3)
        .map(|j| DelayedTerm {
            tau: 0.3 + 0.7 * j as f64,
            matrix: rng.matrix(8, 1.0),
        })
        .collect();
    let sys = LinearDelaySystem::new(rng.matrix(8, 1.0), delayed).unwrap();
    let q = sys.characteristic_quasi_polynomial();
    assert_eq!(q.degree(), 8);
    // Total delay exponents m1 0.3 + m2 1.0 + m3 1.7 with m1 + m2 + m3 <= 8.
    assert!(q.num_terms() > 10);
    for s in [Complex64::new(0.2, 1.0), Complex64::new(-0.5, 2.5)] {
        let lu = sys.characteristic_determinant(s);
        let err = (q.eval(s) - lu).norm() / lu.norm();
        assert!(err < 1e-11, "rel err {err}");
    }
}
