//! The paper's printed numbers (Table 2) against the tuning laws, and the correction of eq. 5.

use std::f64::consts::PI;

use torsional_dr::tuning::{classical, extended};
use torsional_dr::{ModelError, Parameters};

fn omega(freq_hz: f64) -> f64 {
    2.0 * PI * freq_hz
}

/// `x` rounded to `decimals` places, as the paper prints it.
fn printed(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$}")
}

#[test]
fn table_2_extended_dr_every_printed_digit() {
    let p = Parameters::TABLE_1;
    // (Hz, wbar, g_p, g_v, tau) exactly as printed in Table 2.
    let rows = [
        (15.0, "0.5", "240.056", "0.01", "0.0667"),
        (30.0, "1.0", "0.2248", "0.01", "0.0333"),
        (80.0, "2.67", "-1954", "0.01", "0.0125"),
    ];
    for (hz, wbar, g_p, g_v, tau) in rows {
        let t = extended(&p, omega(hz), 1.0, 2).unwrap();
        let wbar_decimals = wbar.split('.').nth(1).map_or(0, str::len);
        assert_eq!(
            printed(t.omega / p.natural_frequency(), wbar_decimals),
            wbar,
            "wbar at {hz} Hz"
        );
        let d = |s: &str| s.split('.').nth(1).map_or(0, str::len);
        assert_eq!(printed(t.g_p, d(g_p)), g_p, "g_p at {hz} Hz");
        assert_eq!(printed(t.g_v, d(g_v)), g_v, "g_v at {hz} Hz");
        assert_eq!(printed(t.tau, d(tau)), tau, "tau at {hz} Hz");
    }
}

#[test]
fn table_2_classical_dr_at_30_hz() {
    let t = classical(&Parameters::TABLE_1, omega(30.0), 2).unwrap();
    assert_eq!(printed(t.g_v, 4), "0.0101");
    assert_eq!(printed(t.tau, 3), "0.034");
    assert_eq!(t.g_p, 0.0);
}

#[test]
fn printed_eq_5_without_pi_does_not_reproduce_table_2() {
    // Eq. 5 as printed: tau = (atan2(k_a - J_a w^2, b_a w) + 2 (l - 1)) / w.
    let p = Parameters::TABLE_1;
    let w = omega(30.0);
    let as_printed = ((p.k_a - p.j_a * w * w).atan2(p.b_a * w) + 2.0) / w;
    assert_ne!(printed(as_printed, 3), "0.034");
    assert!((as_printed - 0.0112).abs() < 1e-4);
}

#[test]
fn extended_alpha_one_closed_form() {
    // alpha = 1 sets the absorber's natural frequency to w: g_v = b_a, tau = 2 pi (l - 1) / w.
    let p = Parameters::TABLE_1;
    for hz in [5.0, 15.0, 30.0, 55.0, 80.0, 120.0] {
        for l in 1..=4 {
            let t = extended(&p, omega(hz), 1.0, l).unwrap();
            assert!((t.g_v - p.b_a).abs() < 1e-12 * p.b_a.max(1.0) * 1e3);
            let expected = 2.0 * PI * f64::from(l - 1) / omega(hz);
            assert!((t.tau - expected).abs() < 1e-12, "{hz} Hz branch {l}");
        }
    }
}

#[test]
fn delay_branches_differ_by_one_period() {
    let p = Parameters::TABLE_1;
    for hz in [10.0, 20.0, 29.0] {
        let w = omega(hz);
        let first = classical(&p, w, 1).unwrap();
        for l in 2..=5 {
            let t = classical(&p, w, l).unwrap();
            let expected = first.tau + 2.0 * PI * f64::from(l - 1) / w;
            assert!((t.tau - expected).abs() < 1e-14, "{hz} Hz branch {l}");
            assert_eq!(t.g_v, first.g_v);
        }
    }
}

#[test]
fn a_branch_with_negative_delay_is_an_error_not_a_clamp() {
    // Above the natural frequency k_a - J_a w^2 < 0, so branch 1 would need tau < 0.
    let p = Parameters::TABLE_1;
    let w = omega(80.0);
    match classical(&p, w, 1) {
        Err(ModelError::NegativeDelayBranch { branch: 1, tau, .. }) => assert!(tau < 0.0),
        other => panic!("expected a negative-delay error, got {other:?}"),
    }
    assert!(classical(&p, w, 2).unwrap().tau > 0.0);
    assert!(matches!(
        classical(&p, w, 0),
        Err(ModelError::BranchZero(0))
    ));
}

#[test]
fn natural_frequency_uses_the_absorber_inertia() {
    let p = Parameters::TABLE_1;
    assert!((p.natural_frequency() - (320.0f64 / 0.009).sqrt()).abs() < 1e-12);
}
