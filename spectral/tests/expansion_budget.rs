//! The exact expansion of `det M(s)`: deterministic, refuses overflow and work over its budget.

use nalgebra::DMatrix;
use spectral::linear_system::EXPANSION_WORK_BUDGET;
use spectral::{DelayedTerm, LinearDelaySystem, SpectralError};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    fn matrix(&mut self, n: usize, density: f64) -> DMatrix<f64> {
        DMatrix::from_fn(n, n, |_, _| {
            let v = self.next();
            if (v + 1.0) / 2.0 < density {
                self.next()
            } else {
                0.0
            }
        })
    }
}

fn system(n: usize, k: usize, density: f64, seed: u64) -> LinearDelaySystem {
    let mut rng = Rng(seed);
    let delayed = (0..k)
        .map(|j| DelayedTerm {
            tau: 0.37 + 0.61 * j as f64,
            matrix: rng.matrix(n, density),
        })
        .collect();
    LinearDelaySystem::new(rng.matrix(n, density), delayed).unwrap()
}

#[test]
fn overflowing_coefficient_is_an_error_not_zero() {
    // det(sI - A0) = s^2 - 1e400: the constant overflows; it used to be shown as s^2.
    let sys = LinearDelaySystem::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1e200, 1e200, 0.0]),
        vec![],
    )
    .unwrap();
    match sys.try_characteristic_quasi_polynomial() {
        Err(SpectralError::ExpansionOverflow { power: 0, .. }) => {}
        other => panic!("expected an overflow of the s^0 coefficient, got {other:?}"),
    }
    // inf - inf = NaN (it used to panic in QuasiPolynomial::new).
    let big = DMatrix::from_element(2, 2, 1e300);
    let sys = LinearDelaySystem::new(
        big.clone(),
        vec![DelayedTerm {
            tau: 1.0,
            matrix: big,
        }],
    )
    .unwrap();
    let e = sys.try_characteristic_quasi_polynomial().unwrap_err();
    assert!(matches!(e, SpectralError::ExpansionOverflow { .. }), "{e}");
    assert!(e.to_string().contains("overflows"), "{e}");
}

#[test]
fn rounding_noise_is_still_zeroed() {
    // A singular A whose determinant rounds to about 1e-17 instead of 0: noise, zeroed.
    let a = DMatrix::from_row_slice(2, 2, &[0.1, 0.3, 3.0 * 0.1, 3.0 * 0.3]);
    assert_ne!(a[(0, 0)] * a[(1, 1)] - a[(0, 1)] * a[(1, 0)], 0.0);
    let sys = LinearDelaySystem::new(a, vec![]).unwrap();
    let q = sys.try_characteristic_quasi_polynomial().unwrap();
    assert_eq!(q.coefficients()[0][0], 0.0);
    assert_eq!(q.coefficients()[0][2], 1.0);
}

#[test]
fn dense_16_with_3_delays_is_refused_at_once() {
    let sys = system(16, 3, 1.0, 3);
    let (products, _) = sys.expansion_cost();
    assert!(products > EXPANSION_WORK_BUDGET);
    let start = std::time::Instant::now();
    let e = sys.try_characteristic_quasi_polynomial().unwrap_err();
    assert!(
        start.elapsed().as_secs_f64() < 1.0,
        "the refusal took too long"
    );
    assert!(
        matches!(
            e,
            SpectralError::ExpansionTooLarge {
                dim: 16,
                delays: 3,
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("too large"), "{e}");
}

#[test]
fn estimate_bounds_the_work_of_sparse_systems() {
    // A sparse system of dimension 16 with a delay: cheap, so within the budget.
    let sys = system(16, 1, 0.1, 5);
    let (products, terms) = sys.expansion_cost();
    assert!(products < EXPANSION_WORK_BUDGET, "{products:e}");
    assert!(terms >= 1.0);
    let q = sys.try_characteristic_quasi_polynomial().unwrap();
    assert_eq!(q.degree(), 16);
}

#[test]
fn expansion_is_bitwise_deterministic() {
    let sys = system(7, 3, 1.0, 11);
    let first = sys.try_characteristic_quasi_polynomial().unwrap();
    for _ in 0..10 {
        let again = sys.try_characteristic_quasi_polynomial().unwrap();
        let bits = |q: &spectral::QuasiPolynomial| -> Vec<u64> {
            q.coefficients()
                .iter()
                .flatten()
                .chain(q.delays())
                .map(|v| v.to_bits())
                .collect()
        };
        assert_eq!(bits(&first), bits(&again));
    }
}
