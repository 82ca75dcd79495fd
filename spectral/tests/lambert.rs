use std::f64::consts::PI;

use spectral::lambert_w::lambert_w;
use spectral::Complex64;

#[test]
fn known_values() {
    let w = lambert_w(0, Complex64::new(1.0, 0.0));
    assert!((w - Complex64::new(0.5671432904097838, 0.0)).norm() < 1e-15);
    let w = lambert_w(0, Complex64::new(-1.0, 0.0));
    assert!((w - Complex64::new(-0.3181315052047641, 1.3372357014306895)).norm() < 1e-15);
    // W_0(e) = 1, W_{-1}(-1/e) = W_0(-1/e) = -1, W_{-1}(-ln2 / 2) = -ln 4.
    let e = std::f64::consts::E;
    assert!((lambert_w(0, Complex64::new(e, 0.0)) - 1.0).norm() < 1e-15);
    assert!((lambert_w(0, Complex64::new(-1.0 / e, 0.0)) + 1.0).norm() < 1e-7);
    assert!((lambert_w(-1, Complex64::new(-1.0 / e, 0.0)) + 1.0).norm() < 1e-7);
    let z = Complex64::new(-(2f64.ln()) / 2.0, 0.0);
    assert!((lambert_w(-1, z) + 4f64.ln()).norm() < 1e-14);
    assert!((lambert_w(0, z) + 2f64.ln()).norm() < 1e-14);
}

#[test]
fn identity_and_branch_ranges_on_a_grid() {
    let mut worst = 0.0f64;
    for &r in &[1e-6, 0.01, 0.3, 0.36, 0.37, 0.5, 1.0, 3.0, 30.0, 1e4, 1e8] {
        for t in 0..24 {
            let z = Complex64::from_polar(r, -PI + (t as f64 + 0.5) * 2.0 * PI / 24.0);
            for k in -6i64..=6 {
                let w = lambert_w(k, z);
                let err = (w * w.exp() - z).norm() / z.norm();
                worst = worst.max(err);
                let (lo, hi) = match k {
                    0 => (-PI, PI),
                    k if k > 0 => ((2 * k - 2) as f64 * PI, (2 * k + 1) as f64 * PI),
                    k => ((2 * k - 1) as f64 * PI, (2 * k + 2) as f64 * PI),
                };
                assert!(
                    w.im > lo - 1e-12 && w.im < hi + 1e-12,
                    "W_{k}({z}) = {w} outside its branch's strip ({lo}, {hi})"
                );
            }
        }
    }
    assert!(worst < 1e-13, "worst relative |W e^W - z| = {worst}");
}

#[test]
fn branches_are_distinct_and_near_branch_point() {
    // Near -1/e the three branches 0, -1 (above) and 1 (below) are distinct solutions.
    for &dz in &[
        Complex64::new(1e-3, 1e-4),
        Complex64::new(-1e-3, 1e-6),
        Complex64::new(1e-4, -1e-3),
    ] {
        let z = Complex64::new(-1.0 / std::f64::consts::E, 0.0) + dz;
        let ws: Vec<Complex64> = (-3..=3).map(|k| lambert_w(k, z)).collect();
        for (i, a) in ws.iter().enumerate() {
            assert!(
                (a * a.exp() - z).norm() < 1e-14,
                "k = {} at {z}",
                i as i64 - 3
            );
            for b in &ws[i + 1..] {
                assert!((a - b).norm() > 1e-3, "two branches agree at {z}: {a} {b}");
            }
        }
    }
}
