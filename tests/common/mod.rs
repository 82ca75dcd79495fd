//! Helpers shared by the integration tests.

use torsional_dr::harmonic::Trend;

/// Least-squares amplitude of `a sin(w t) + b cos(w t) + c` fitted to `(t, y)` samples
/// (the library's one harmonic fit, with an offset).
pub fn fitted_amplitude(samples: &[(f64, f64)], w: f64) -> f64 {
    let (ts, ys): (Vec<f64>, Vec<f64>) = samples.iter().copied().unzip();
    let (a, b) = torsional_dr::harmonic::harmonic_fit_with(&ts, &ys, w, Trend::Offset)
        .expect("samples span more than one period");
    a.hypot(b)
}
