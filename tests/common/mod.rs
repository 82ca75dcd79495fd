//! Helpers shared by the integration tests.

/// Least-squares amplitude of `a sin(w t) + b cos(w t) + c` fitted to `(t, y)` samples.
pub fn fitted_amplitude(samples: &[(f64, f64)], w: f64) -> f64 {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut r = nalgebra::Vector3::<f64>::zeros();
    for &(t, y) in samples {
        let phi = nalgebra::Vector3::new((w * t).sin(), (w * t).cos(), 1.0);
        m += phi * phi.transpose();
        r += phi * y;
    }
    let c = m.lu().solve(&r).expect("samples span more than one period");
    c[0].hypot(c[1])
}
