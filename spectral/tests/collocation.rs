//! Oracles for the Chebyshev collocation of the infinitesimal generator.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use spectral::collocation::{
    default_nodes, generator_eigenvalues, generator_matrix, MAX_GENERATOR_ROWS,
};
use spectral::{Complex64, DelayedTerm, LinearDelaySystem, SpectralError};

fn system(a0: DMatrix<f64>, delayed: &[(f64, DMatrix<f64>)]) -> LinearDelaySystem {
    let delayed = delayed
        .iter()
        .map(|(tau, matrix)| DelayedTerm {
            tau: *tau,
            matrix: matrix.clone(),
        })
        .collect();
    LinearDelaySystem::new(a0, delayed).unwrap()
}

fn scalar(a: f64, delayed: &[(f64, f64)]) -> LinearDelaySystem {
    let terms: Vec<(f64, DMatrix<f64>)> = delayed
        .iter()
        .map(|&(tau, b)| (tau, DMatrix::from_element(1, 1, b)))
        .collect();
    system(DMatrix::from_element(1, 1, a), &terms)
}

/// `h(s) = s - a - sum_k b_k e^{-s tau_k}`, `h'(s)` and the scale `|s| + |a| + sum |b_k e^{..}|`.
fn scalar_h(a: f64, delayed: &[(f64, f64)], s: Complex64) -> (Complex64, Complex64, f64) {
    let mut h = s - a;
    let mut dh = Complex64::new(1.0, 0.0);
    let mut scale = s.norm() + a.abs();
    for &(tau, b) in delayed {
        let e = (-s * tau).exp() * b;
        h -= e;
        dh += e * tau;
        scale += e.norm();
    }
    (h, dh, scale)
}

/// Newton's method on the scalar characteristic function; returns the root and `|h|`.
fn newton_scalar(a: f64, delayed: &[(f64, f64)], mut s: Complex64) -> (Complex64, f64) {
    for _ in 0..50 {
        let (h, dh, _) = scalar_h(a, delayed, s);
        let step = h / dh;
        s -= step;
        if step.norm() <= 1e-15 * s.norm().max(1.0) {
            break;
        }
    }
    (s, scalar_h(a, delayed, s).0.norm())
}

/// Newton's method on `det M(s)`: `s <- s - 1 / tr(M(s)^{-1} M'(s))`.
fn newton_det(sys: &LinearDelaySystem, mut s: Complex64) -> (Complex64, f64) {
    let mut last_step = f64::INFINITY;
    for _ in 0..50 {
        let lu = sys.characteristic_matrix(s).lu();
        let x = lu
            .solve(&sys.characteristic_matrix_derivative(s))
            .expect("M(s) is regular near a simple root");
        let step = 1.0 / x.trace();
        s -= step;
        last_step = step.norm();
        if last_step <= 1e-15 * s.norm().max(1.0) {
            break;
        }
    }
    (s, last_step)
}

fn distance_to_nearest(values: &[Complex64], s: Complex64) -> f64 {
    values
        .iter()
        .map(|z| (z - s).norm())
        .fold(f64::INFINITY, f64::min)
}

/// The eigenvalues with `Im >= 0` and `|s| tau <= rho`, sorted by decreasing real part.
fn resolved(values: &[Complex64], tau: f64, rho: f64) -> Vec<Complex64> {
    let mut v: Vec<Complex64> = values
        .iter()
        .copied()
        .filter(|z| z.im >= 0.0 && z.norm() * tau <= rho)
        .collect();
    v.sort_by(|x, y| y.re.total_cmp(&x.re));
    v
}

#[test]
fn scalar_rightmost_roots_match_newton_polished_characteristic_roots() {
    for &(a, b, tau) in &[
        (-1.0, -2.0, 1.0),
        (0.5, -1.0, 2.0),
        (-0.5, 0.8, 1.5),
        (0.0, -3.0, 0.7),
    ] {
        let sys = scalar(a, &[(tau, b)]);
        // The default (rightmost-only) rule resolves the rightmost pair; N = 30 the three
        // rightmost pairs.
        let mut rightmost = Vec::new();
        for (nodes, count) in [(default_nodes(&sys, None), 1), (30, 3)] {
            let values = generator_eigenvalues(&sys, nodes).unwrap();
            assert_eq!(values.len(), nodes + 1);
            rightmost = resolved(&values, tau, 25.0);
            assert!(
                rightmost.len() >= count,
                "a={a} b={b} tau={tau}: {values:?}"
            );
            for &z in rightmost.iter().take(count) {
                let (root, residual) = newton_scalar(a, &[(tau, b)], z);
                assert!(residual < 1e-13, "a={a} b={b} tau={tau}: |h| = {residual}");
                let error = (z - root).norm() / root.norm().max(1.0);
                assert!(
                    error < 1e-6,
                    "a={a} b={b} tau={tau} N={nodes}: eigenvalue {z} vs root {root}, \
                     relative error {error:e}"
                );
            }
        }
        let values = generator_eigenvalues(&sys, 30).unwrap();
        // The rightmost eigenvalue is the rightmost root: no polished root is to its right.
        let top = rightmost[0];
        for &z in &values {
            if z.norm() * tau <= 20.0 {
                let (root, residual) = newton_scalar(a, &[(tau, b)], z);
                if residual < 1e-12 {
                    assert!(root.re <= top.re + 1e-6, "{root} right of {top}");
                }
            }
        }
    }
}

#[test]
fn pure_delay_at_the_stability_boundary_has_roots_plus_minus_i_pi_over_2_tau() {
    // x' = -b x(t - tau) with b tau = pi / 2: the rightmost pair is exactly +-i pi / (2 tau).
    for &tau in &[0.3, 1.0, 4.5] {
        let b = PI / (2.0 * tau);
        let sys = scalar(0.0, &[(tau, -b)]);
        let nodes = default_nodes(&sys, None);
        let values = generator_eigenvalues(&sys, nodes).unwrap();
        let exact = Complex64::new(0.0, PI / (2.0 * tau));
        let rho = 2.0 * PI;
        let top = resolved(&values, tau, rho)[0];
        let error = (top - exact).norm() / exact.norm();
        assert!(error < 1e-6, "tau={tau}: {top} vs {exact} ({error:e})");
        assert!(distance_to_nearest(&values, exact.conj()) < 1e-6 * exact.norm());
        for z in resolved(&values, tau, rho).iter().skip(1) {
            assert!(z.re < -0.1 / tau, "tau={tau}: {z} not left of the pair");
        }
    }
}

/// The 4x4 coupled system of the torsional delayed resonator (extended DR, alpha = 1, at
/// wbar = 1): two rotors with stiffness/damping/inertia (ka, ba, Ja) and (k1, b1, J1).
fn coupled_resonator() -> LinearDelaySystem {
    let (ka, ba, ja, k1, b1, j1): (f64, f64, f64, f64, f64, f64) =
        (320.0, 0.01, 0.009, 6420.0, 90.0, 0.045);
    let w = (ka / ja).sqrt();
    let gp = ka - ja * w * w;
    let gv = ba;
    let tau = 2.0 * PI / w;
    #[rustfmt::skip]
    let a0 = DMatrix::from_row_slice(4, 4, &[
        0.0, 1.0, 0.0, 0.0,
        -(ka - gp) / ja, -ba / ja, ka / ja, ba / ja,
        0.0, 0.0, 0.0, 1.0,
        (ka - gp) / j1, ba / j1, -(ka + k1) / j1, -(ba + b1) / j1,
    ]);
    let mut a1 = DMatrix::zeros(4, 4);
    a1[(1, 1)] = gv / ja;
    a1[(3, 1)] = -gv / j1;
    system(a0, &[(tau, a1)])
}

fn rightmost_in(values: &[Complex64], tau: f64, rho: f64) -> Complex64 {
    resolved(values, tau, rho)[0]
}

#[test]
fn coupled_resonator_rightmost_root_converges_geometrically() {
    let sys = coupled_resonator();
    let tau = sys.max_delay();
    let start = rightmost_in(&generator_eigenvalues(&sys, 40).unwrap(), tau, 40.0);
    let (reference, last_step) = newton_det(&sys, start);
    assert!(
        last_step < 1e-12 * reference.norm(),
        "Newton step {last_step}"
    );
    // |det M| tiny relative to the size of its terms (|s|^2 |k / J| ~ 1e10 here).
    let det = sys.characteristic_determinant(reference).norm();
    assert!(det < 1e-12 * reference.norm().powi(4), "|det M| = {det}");

    let error = |nodes: usize| {
        let values = generator_eigenvalues(&sys, nodes).unwrap();
        distance_to_nearest(&values, reference) / reference.norm()
    };
    let errors: Vec<f64> = [6, 8, 10, 12, 14].iter().map(|&n| error(n)).collect();
    for (k, pair) in errors.windows(2).enumerate() {
        assert!(
            pair[1] < pair[0] / 10.0,
            "no geometric decrease from N = {} to N = {}: {errors:?}",
            6 + 2 * k,
            8 + 2 * k
        );
    }
    assert!(errors[4] < 1e-9, "{errors:?}");
    // The default rule (rightmost only) meets its 1e-6 target.
    let nodes = default_nodes(&sys, None);
    assert!(error(nodes) < 1e-6, "N = {nodes}: {}", error(nodes));
}

#[test]
fn two_incommensurate_delays_match_newton_polished_roots() {
    // x' = -x(t - 1) - 0.5 x(t - 2.3): -1 is not a collocation node.
    let delayed = [(1.0, -1.0), (2.3, -0.5)];
    let sys = scalar(0.0, &delayed);
    let (im_max, re_min) = (20.0, -3.0);
    let nodes = default_nodes(&sys, Some((im_max, re_min)));
    let values = generator_eigenvalues(&sys, nodes).unwrap();
    let in_region: Vec<Complex64> = values
        .iter()
        .copied()
        .filter(|z| z.im >= 0.0 && z.im <= im_max && z.re >= re_min)
        .collect();
    assert!(in_region.len() >= 6, "{in_region:?}");
    let mut roots: Vec<Complex64> = Vec::new();
    for &z in &in_region {
        let (root, residual) = newton_scalar(0.0, &delayed, z);
        let (_, _, scale) = scalar_h(0.0, &delayed, root);
        assert!(residual < 1e-14 * scale, "|h({root})| = {residual}");
        let error = (z - root).norm() / root.norm().max(1.0);
        assert!(error < 1e-6, "{z} vs {root}: {error:e}");
        assert!(
            roots.iter().all(|r| (r - root).norm() > 1e-6),
            "{root} twice"
        );
        roots.push(root);
    }
}

#[test]
fn rejects_too_few_nodes_and_too_large_matrices() {
    let sys = coupled_resonator();
    for nodes in [0, 1] {
        for result in [
            generator_matrix(&sys, nodes).map(|_| ()),
            generator_eigenvalues(&sys, nodes).map(|_| ()),
        ] {
            assert!(
                matches!(result, Err(SpectralError::InvalidOption { .. })),
                "nodes = {nodes}: {result:?}"
            );
        }
    }
    let too_many = MAX_GENERATOR_ROWS / 4;
    let result = generator_matrix(&sys, too_many);
    assert!(
        matches!(result, Err(SpectralError::MemoryBudget { .. })),
        "{result:?}"
    );
    assert!(generator_matrix(&sys, too_many - 1).is_ok());
    assert!(generator_matrix(&sys, usize::MAX).is_err());
}

#[test]
fn ode_generator_is_the_matrix_itself() {
    let a0 = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.2]);
    let ode = system(a0.clone(), &[]);
    let m = generator_matrix(&ode, 10).unwrap();
    assert_eq!((m.nrows(), m.ncols()), (2, 2));
    for i in 0..2 {
        for j in 0..2 {
            assert_eq!(m[(i, j)], a0[(i, j)]);
        }
    }
    let mut values = generator_eigenvalues(&ode, 10).unwrap();
    values.sort_by(|x, y| x.im.total_cmp(&y.im));
    let exact = Complex64::new(-0.1, (4.0f64 - 0.01).sqrt());
    assert!((values[1] - exact).norm() < 1e-13);
    assert!((values[0] - exact.conj()).norm() < 1e-13);
}

#[test]
fn delay_on_a_node_and_off_a_node_agree_with_the_same_roots() {
    // Adding a zero-coefficient longer delay moves -1 off the nodes without changing the roots.
    let on = scalar(-0.5, &[(1.0, -2.0)]);
    let off = scalar(-0.5, &[(1.0, -2.0), (1.7, 0.0)]);
    let values_on = generator_eigenvalues(&on, 30).unwrap();
    let values_off = generator_eigenvalues(&off, 50).unwrap();
    for &z in &resolved(&values_on, 1.0, 10.0) {
        let (root, residual) = newton_scalar(-0.5, &[(1.0, -2.0)], z);
        assert!(residual < 1e-13);
        assert!(distance_to_nearest(&values_off, root) < 1e-6 * root.norm().max(1.0));
    }
}
