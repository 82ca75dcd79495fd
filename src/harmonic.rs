//! The amplitude of one harmonic in sampled data, by linear least squares.
//!
//! The samples `(t_i, y_i)` are fitted by `y ~ trend(t) + a cos(w t) + b sin(w t)` with the
//! trend none, an offset `c0`, or an offset and a drift `c0 + c1 (t - t_mid)` ([`Trend`]); the
//! normal equations `(Phi^T Phi) c = Phi^T y` are solved by LU (Lawson & Hanson, *Solving Least
//! Squares Problems*, 1974; the basis is well conditioned over whole periods, where the normal
//! equations lose nothing that matters at the accuracy of a simulation). `hypot(a, b)` is the
//! amplitude. With whole periods and no trend this is the discrete Fourier coefficient at `w`.

use nalgebra::{DMatrix, DVector};

/// The slowly varying part fitted together with the harmonic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Trend {
    /// Nothing: `y ~ a cos(w t) + b sin(w t)`.
    None,
    /// An offset: `y ~ c0 + a cos(w t) + b sin(w t)`.
    Offset,
    /// An offset and a linear drift about the middle of the samples:
    /// `y ~ c0 + c1 (t - t_mid) + a cos(w t) + b sin(w t)`.
    OffsetDrift,
}

/// The coefficients `(a, b)` of `a cos(w t) + b sin(w t)` fitted with `trend` to the samples
/// `(times[i], values[i])`; `None` when there are fewer samples than unknowns, the lengths
/// differ, or the normal equations are singular (samples at the same phase, say).
pub fn harmonic_fit_with(
    times: &[f64],
    values: &[f64],
    omega: f64,
    trend: Trend,
) -> Option<(f64, f64)> {
    let extra = match trend {
        Trend::None => 0,
        Trend::Offset => 1,
        Trend::OffsetDrift => 2,
    };
    let k = extra + 2;
    if times.len() != values.len() || times.len() < k {
        return None;
    }
    let t_mid = 0.5 * (times[0] + times[times.len() - 1]);
    let mut ata = DMatrix::<f64>::zeros(k, k);
    let mut aty = DVector::<f64>::zeros(k);
    let mut row = DVector::<f64>::zeros(k);
    for (&t, &y) in times.iter().zip(values) {
        if extra >= 1 {
            row[0] = 1.0;
        }
        if extra == 2 {
            row[1] = t - t_mid;
        }
        row[extra] = (omega * t).cos();
        row[extra + 1] = (omega * t).sin();
        ata += &row * row.transpose();
        aty += &row * y;
    }
    let c = ata.lu().solve(&aty)?;
    Some((c[extra], c[extra + 1]))
}

/// [`harmonic_fit_with`] with an offset and a drift, `(0, 0)` for singular normal equations.
///
/// # Panics
/// Fewer than four samples, or `times` and `values` of different lengths.
pub fn harmonic_fit(times: &[f64], values: &[f64], omega: f64) -> (f64, f64) {
    assert!(times.len() >= 4 && times.len() == values.len());
    harmonic_fit_with(times, values, omega, Trend::OffsetDrift).unwrap_or((0.0, 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_harmonic_on_each_trend() {
        let w = 7.0;
        let ts: Vec<f64> = (0..400).map(|i| 0.003 * f64::from(i)).collect();
        for (trend, c0, c1) in [
            (Trend::None, 0.0, 0.0),
            (Trend::Offset, 0.4, 0.0),
            (Trend::OffsetDrift, 0.4, -0.2),
        ] {
            let ys: Vec<f64> = ts
                .iter()
                .map(|&t| c0 + c1 * t + 0.3 * (w * t).cos() - 1.25 * (w * t).sin())
                .collect();
            let (a, b) = harmonic_fit_with(&ts, &ys, w, trend).unwrap();
            assert!(
                (a - 0.3).abs() < 1e-12 && (b + 1.25).abs() < 1e-12,
                "{trend:?}: {a} {b}"
            );
        }
        // A drift left out of the model biases the fit: the trends are not interchangeable.
        let ys: Vec<f64> = ts.iter().map(|&t| t + (w * t).sin()).collect();
        let (_, b) = harmonic_fit_with(&ts, &ys, w, Trend::None).unwrap();
        assert!((b - 1.0).abs() > 1e-3);
        assert!(harmonic_fit_with(&ts[..2], &ys[..2], w, Trend::Offset).is_none());
    }
}
