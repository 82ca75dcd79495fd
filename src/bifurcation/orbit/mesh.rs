//! Mesh adaptation: the interval endpoints are redistributed so that every interval carries
//! the same share of the local error estimate of degree-`m` interpolation,
//! `h_i^{m+1} |u^{(m+1)}|` (Engelborghs et al. 2000, §3.3; DDE-BIFTOOL's `auto_mesh`, after
//! de Boor's equidistribution). On each interval `u^{(m)}` is a constant; `u^{(m+1)}` at a
//! mesh point is estimated by the divided difference of the neighbouring constants, `2
//! (u^{(m)}_{i+1} - u^{(m)}_i) / (h_i + h_{i+1})` (periodically wrapped), and on an interval by
//! the mean of its two endpoint estimates. The new mesh equidistributes `int |u^{(m+1)}|^{1/(m+1)}
//! ds`; the monitor is floored at a fraction of its mean so that flat stretches keep intervals
//! of bounded size. The profile is then interpolated onto the new mesh and corrected again.

use super::collocation::{correct, OrbitOptions};
use super::error::OrbitError;
use super::profile::{Lagrange, PeriodicOrbit};
use crate::nonlinear::NonlinearSystem;

/// The monitor is floored at this fraction of its mean.
const MONITOR_FLOOR: f64 = 0.05;

/// The equidistributing mesh of the same number of intervals for `orbit` (not corrected).
pub fn equidistributed_mesh(orbit: &PeriodicOrbit) -> Vec<f64> {
    let l = orbit.intervals();
    let m = orbit.degree;
    let n = orbit.dim();
    let top = Lagrange::new(m).top_derivatives();
    let h: Vec<f64> = orbit.mesh.windows(2).map(|w| w[1] - w[0]).collect();
    // u^{(m)} on each interval (per state), in the scaled time.
    let dm: Vec<Vec<f64>> = (0..l)
        .map(|i| {
            (0..n)
                .map(|c| {
                    (0..=m)
                        .map(|j| top[j] * orbit.values[i * m + j][c])
                        .sum::<f64>()
                        / h[i].powi(m as i32)
                })
                .collect()
        })
        .collect();
    // At the mesh point t_i (between intervals i - 1 and i, wrapped).
    let at_point: Vec<f64> = (0..l)
        .map(|i| {
            let prev = (i + l - 1) % l;
            let norm = (0..n)
                .map(|c| (dm[i][c] - dm[prev][c]).powi(2))
                .sum::<f64>()
                .sqrt();
            2.0 * norm / (h[i] + h[prev])
        })
        .collect();
    let mut monitor: Vec<f64> = (0..l)
        .map(|i| (0.5 * (at_point[i] + at_point[(i + 1) % l])).powf(1.0 / (m as f64 + 1.0)))
        .collect();
    let mean = monitor.iter().zip(&h).map(|(g, h)| g * h).sum::<f64>();
    if !(mean.is_finite() && mean > 0.0) {
        return orbit.mesh.clone();
    }
    monitor
        .iter_mut()
        .for_each(|g| *g = g.max(MONITOR_FLOOR * mean));
    let mut cumulative = vec![0.0; l + 1];
    for i in 0..l {
        cumulative[i + 1] = cumulative[i] + monitor[i] * h[i];
    }
    let total = cumulative[l];
    let mut mesh = Vec::with_capacity(l + 1);
    mesh.push(0.0);
    let mut i = 0;
    for k in 1..l {
        let target = total * k as f64 / l as f64;
        while cumulative[i + 1] < target {
            i += 1;
        }
        let frac = (target - cumulative[i]) / (cumulative[i + 1] - cumulative[i]);
        mesh.push(orbit.mesh[i] + frac * h[i]);
    }
    mesh.push(1.0);
    mesh
}

/// `orbit` on an equidistributing mesh (see the module documentation), corrected at the
/// system's parameters.
///
/// # Errors
/// Those of [`correct`].
pub fn adapt_mesh(
    system: &NonlinearSystem,
    orbit: &PeriodicOrbit,
    options: &OrbitOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    orbit.validate()?;
    let mesh = equidistributed_mesh(orbit);
    let guess = orbit.resampled(mesh, orbit.degree);
    correct(system, &guess, options)
}
