//! The periodic profile `u : R -> R^n`, `u(s + 1) = u(s)`, of an orbit `x(t) = u(t / T)`:
//! a continuous piecewise polynomial of degree `m` on a mesh `0 = t_0 < ... < t_L = 1`, given by
//! its values at the `m + 1` equidistant representation points `t_i + j h_i / m` of each
//! interval (Lagrange form; neighbouring intervals share their endpoint, and the last point
//! `t_L = 1` is the first, so periodicity is built in). This is the representation of
//! Engelborghs, Luzyanina, in 't Hout & Roose, "Collocation methods for the computation of
//! periodic solutions of delay differential equations", SIAM J. Sci. Comput. 22 (2000)
//! 1593-1609, and of DDE-BIFTOOL (Engelborghs, Luzyanina & Roose, TW-330, 2001).

use num_complex::Complex64;

use super::error::{invalid, OrbitError};

/// The smallest supported polynomial degree.
pub const MIN_DEGREE: usize = 3;
/// The largest supported polynomial degree.
pub const MAX_DEGREE: usize = 5;
/// The largest number of mesh intervals.
pub const MAX_INTERVALS: usize = 2000;

/// A periodic orbit `x(t) = u(t / period)` of a delay system at one parameter value.
#[derive(Debug, Clone, PartialEq)]
pub struct PeriodicOrbit {
    /// The value of the continuation parameter (informative for a fixed-parameter correction).
    pub parameter: f64,
    /// The period `T > 0`.
    pub period: f64,
    /// The mesh `0 = t_0 < t_1 < ... < t_L = 1` of the scaled time `s = t / T`.
    pub mesh: Vec<f64>,
    /// The polynomial degree `m` on each interval, `3..=5`.
    pub degree: usize,
    /// The state at the `L m + 1` representation points (`m + 1` equidistant points per
    /// interval, shared endpoints once); the last equals the first.
    pub values: Vec<Vec<f64>>,
}

/// The Lagrange basis on the `m + 1` equidistant nodes `j / m` of `[0, 1]`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Lagrange {
    m: usize,
}

impl Lagrange {
    pub(crate) fn new(m: usize) -> Self {
        Lagrange { m }
    }

    fn node(&self, j: usize) -> f64 {
        j as f64 / self.m as f64
    }

    /// `l_j(x)`, `j = 0..=m`.
    pub(crate) fn values(&self, x: f64) -> [f64; MAX_DEGREE + 1] {
        let mut out = [0.0; MAX_DEGREE + 1];
        for (j, o) in out.iter_mut().enumerate().take(self.m + 1) {
            let mut p = 1.0;
            for k in 0..=self.m {
                if k != j {
                    p *= (x - self.node(k)) / (self.node(j) - self.node(k));
                }
            }
            *o = p;
        }
        out
    }

    /// `l_j'(x)`, `j = 0..=m`.
    pub(crate) fn derivatives(&self, x: f64) -> [f64; MAX_DEGREE + 1] {
        let mut out = [0.0; MAX_DEGREE + 1];
        for (j, o) in out.iter_mut().enumerate().take(self.m + 1) {
            let mut sum = 0.0;
            for i in (0..=self.m).filter(|&i| i != j) {
                let mut p = 1.0 / (self.node(j) - self.node(i));
                for k in (0..=self.m).filter(|&k| k != j && k != i) {
                    p *= (x - self.node(k)) / (self.node(j) - self.node(k));
                }
                sum += p;
            }
            *o = sum;
        }
        out
    }

    /// `l_j^{(m)}`, constant: `m! / prod_{k != j} (x_j - x_k)`.
    pub(crate) fn top_derivatives(&self) -> [f64; MAX_DEGREE + 1] {
        let factorial: f64 = (1..=self.m).map(|k| k as f64).product();
        let mut out = [0.0; MAX_DEGREE + 1];
        for (j, o) in out.iter_mut().enumerate().take(self.m + 1) {
            let p: f64 = (0..=self.m)
                .filter(|&k| k != j)
                .map(|k| self.node(j) - self.node(k))
                .product();
            *o = factorial / p;
        }
        out
    }
}

/// The uniform mesh of `intervals` intervals.
pub(crate) fn uniform_mesh(intervals: usize) -> Vec<f64> {
    (0..=intervals)
        .map(|i| i as f64 / intervals as f64)
        .collect()
}

pub(crate) fn check_degree(degree: usize) -> Result<(), OrbitError> {
    if (MIN_DEGREE..=MAX_DEGREE).contains(&degree) {
        Ok(())
    } else {
        Err(invalid(
            "degree",
            format!("{degree} is outside {MIN_DEGREE}..={MAX_DEGREE}"),
        ))
    }
}

pub(crate) fn check_intervals(intervals: usize) -> Result<(), OrbitError> {
    if (1..=MAX_INTERVALS).contains(&intervals) {
        Ok(())
    } else {
        Err(invalid(
            "intervals",
            format!("{intervals} mesh intervals; at least 1 and at most {MAX_INTERVALS}"),
        ))
    }
}

impl PeriodicOrbit {
    /// The first approximation near a Hopf point: `u(s) = x* + amplitude Re(v e^{2 pi i s})`
    /// with `v` scaled so that the largest component of `Re(v e^{2 pi i s})` over `s` has size 1
    /// (that is, `max_j |v_j| = 1`), period `T = 2 pi / omega`, on a uniform mesh. `x(t) =
    /// u(t / T)` is then `x* + amplitude Re(v e^{i omega t})`, the oscillation the eigenvalue
    /// `i omega` with eigenvector `v` of the linearisation predicts.
    ///
    /// # Errors
    /// [`OrbitError::Invalid`] for a degree outside `3..=5`, no (or too many) intervals,
    /// `omega <= 0`, an eigenvector of the wrong length or zero, or a non-finite input.
    pub fn from_hopf(
        parameter: f64,
        equilibrium: &[f64],
        omega: f64,
        eigenvector: &[Complex64],
        amplitude: f64,
        intervals: usize,
        degree: usize,
    ) -> Result<Self, OrbitError> {
        check_degree(degree)?;
        check_intervals(intervals)?;
        if equilibrium.is_empty() || eigenvector.len() != equilibrium.len() {
            return Err(invalid(
                "eigenvector",
                format!(
                    "{} components for an equilibrium of {} (they must match, at least 1)",
                    eigenvector.len(),
                    equilibrium.len()
                ),
            ));
        }
        let finite = parameter.is_finite()
            && amplitude.is_finite()
            && equilibrium.iter().all(|v| v.is_finite())
            && eigenvector
                .iter()
                .all(|v| v.re.is_finite() && v.im.is_finite());
        if !finite {
            return Err(invalid("from_hopf", "a non-finite input"));
        }
        if !(omega.is_finite() && omega > 0.0) {
            return Err(invalid("omega", format!("{omega} must be positive")));
        }
        let scale = eigenvector.iter().map(|v| v.norm()).fold(0.0, f64::max);
        if scale == 0.0 {
            return Err(invalid("eigenvector", "is zero"));
        }
        let mesh = uniform_mesh(intervals);
        let values = representation_points(&mesh, degree)
            .into_iter()
            .map(|s| {
                let e = Complex64::from_polar(1.0, 2.0 * std::f64::consts::PI * s);
                equilibrium
                    .iter()
                    .zip(eigenvector)
                    .map(|(x, v)| x + amplitude * (v * e).re / scale)
                    .collect()
            })
            .collect();
        Ok(PeriodicOrbit {
            parameter,
            period: 2.0 * std::f64::consts::PI / omega,
            mesh,
            degree,
            values,
        })
    }

    /// Checks the invariants: degree `3..=5`, a strictly increasing mesh from 0 to 1 of at most
    /// [`MAX_INTERVALS`] intervals, `L m + 1` values of one dimension `>= 1`, finite, a finite
    /// positive period.
    ///
    /// # Errors
    /// [`OrbitError::Invalid`] naming the first violated invariant.
    pub fn validate(&self) -> Result<(), OrbitError> {
        check_degree(self.degree)?;
        check_intervals(self.mesh.len().saturating_sub(1))?;
        let mesh_ok = self.mesh.first() == Some(&0.0)
            && self.mesh.last() == Some(&1.0)
            && self.mesh.windows(2).all(|w| w[1] > w[0]);
        if !mesh_ok {
            return Err(invalid(
                "mesh",
                "must increase strictly from 0 to 1 (0 = t_0 < ... < t_L = 1)",
            ));
        }
        let expected = self.intervals() * self.degree + 1;
        if self.values.len() != expected {
            return Err(invalid(
                "values",
                format!(
                    "{} points for {} intervals of degree {} (expected {expected})",
                    self.values.len(),
                    self.intervals(),
                    self.degree
                ),
            ));
        }
        let n = self.values[0].len();
        if n == 0 {
            return Err(invalid("values[0]", "has no component"));
        }
        for (q, v) in self.values.iter().enumerate() {
            if v.len() != n {
                return Err(invalid(
                    format!("values[{q}]"),
                    format!("{} components, expected {n}", v.len()),
                ));
            }
            if v.iter().any(|x| !x.is_finite()) {
                return Err(invalid(format!("values[{q}]"), "a non-finite value"));
            }
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(invalid(
                "period",
                format!("{} must be finite and positive", self.period),
            ));
        }
        if !self.parameter.is_finite() {
            return Err(invalid("parameter", "is not finite"));
        }
        Ok(())
    }

    /// The number of mesh intervals `L`.
    pub fn intervals(&self) -> usize {
        self.mesh.len().saturating_sub(1)
    }

    /// The state dimension `n`.
    pub fn dim(&self) -> usize {
        self.values.first().map_or(0, Vec::len)
    }

    /// The number of distinct representation points, `L m`.
    pub fn points(&self) -> usize {
        self.intervals() * self.degree
    }

    /// The interval `i` holding `s` (wrapped into `[0, 1)`) and the local coordinate
    /// `(s - t_i) / h_i` in `[0, 1]`.
    pub(crate) fn locate(&self, s: f64) -> (usize, f64) {
        let w = s - s.floor();
        let l = self.intervals();
        let i = self
            .mesh
            .partition_point(|&t| t <= w)
            .saturating_sub(1)
            .min(l - 1);
        let (a, b) = (self.mesh[i], self.mesh[i + 1]);
        (i, ((w - a) / (b - a)).clamp(0.0, 1.0))
    }

    /// `u(s)` for any real `s` (the profile is 1-periodic), written into `out`.
    pub fn eval_into(&self, s: f64, out: &mut [f64]) {
        let (i, x) = self.locate(s);
        let l = Lagrange::new(self.degree).values(x);
        self.combine(i, &l, 1.0, out);
    }

    /// `u(s)` for any real `s`: the state at time `t = s T` (the profile is 1-periodic).
    pub fn eval(&self, s: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.dim()];
        self.eval_into(s, &mut out);
        out
    }

    /// `du/ds` at any real `s`, written into `out` (`dx/dt = (du/ds) / T`).
    pub fn derivative_into(&self, s: f64, out: &mut [f64]) {
        let (i, x) = self.locate(s);
        let d = Lagrange::new(self.degree).derivatives(x);
        let h = self.mesh[i + 1] - self.mesh[i];
        self.combine(i, &d, 1.0 / h, out);
    }

    /// `du/ds` at any real `s`, the derivative of the profile in the scaled time
    /// (`dx/dt = (du/ds) / T`).
    pub fn derivative(&self, s: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.dim()];
        self.derivative_into(s, &mut out);
        out
    }

    /// `out = factor * sum_j w_j u_{i m + j}`.
    fn combine(&self, i: usize, w: &[f64; MAX_DEGREE + 1], factor: f64, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for (j, wj) in w.iter().enumerate().take(self.degree + 1) {
            for (o, v) in out.iter_mut().zip(&self.values[i * self.degree + j]) {
                *o += factor * wj * v;
            }
        }
    }

    /// The representation points `t_i + j h_i / m` in `[0, 1)`, `L m` of them.
    pub fn point_positions(&self) -> Vec<f64> {
        let mut p = representation_points(&self.mesh, self.degree);
        p.pop();
        p
    }

    /// The same profile interpolated onto another mesh and degree (values at the new
    /// representation points; exact when the new pieces contain the old ones).
    pub(crate) fn resampled(&self, mesh: Vec<f64>, degree: usize) -> PeriodicOrbit {
        let values = representation_points(&mesh, degree)
            .into_iter()
            .map(|s| self.eval(s))
            .collect();
        PeriodicOrbit {
            parameter: self.parameter,
            period: self.period,
            mesh,
            degree,
            values,
        }
    }

    /// The maximum of each state over one period.
    pub fn max(&self) -> Vec<f64> {
        (0..self.dim()).map(|c| self.extremum(c, 1.0)).collect()
    }

    /// The minimum of each state over one period.
    pub fn min(&self) -> Vec<f64> {
        (0..self.dim()).map(|c| -self.extremum(c, -1.0)).collect()
    }

    /// Half the peak-to-peak range of each state, `(max - min) / 2`.
    pub fn amplitude(&self) -> Vec<f64> {
        self.max()
            .iter()
            .zip(self.min())
            .map(|(a, b)| 0.5 * (a - b))
            .collect()
    }

    /// `max_s sign * u_c(s)`: on each piece the candidates are the endpoints and the zeros of
    /// the derivative polynomial, bracketed on a fine grid and refined by bisection to
    /// rounding, so the extremum is that of the piecewise polynomial itself.
    fn extremum(&self, c: usize, sign: f64) -> f64 {
        let m = self.degree;
        let basis = Lagrange::new(m);
        let local = |i: usize, x: f64, derivative: bool| {
            let w = if derivative {
                basis.derivatives(x)
            } else {
                basis.values(x)
            };
            sign * (0..=m)
                .map(|j| w[j] * self.values[i * m + j][c])
                .sum::<f64>()
        };
        let grid = 4 * m;
        let mut best = f64::NEG_INFINITY;
        for i in 0..self.intervals() {
            let mut x0 = 0.0;
            let mut d0 = local(i, 0.0, true);
            best = best.max(local(i, 0.0, false));
            for k in 1..=grid {
                let x1 = k as f64 / grid as f64;
                let d1 = local(i, x1, true);
                best = best.max(local(i, x1, false));
                if d0 > 0.0 && d1 <= 0.0 {
                    let (mut a, mut b) = (x0, x1);
                    for _ in 0..60 {
                        let mid = 0.5 * (a + b);
                        if local(i, mid, true) > 0.0 {
                            a = mid;
                        } else {
                            b = mid;
                        }
                    }
                    best = best.max(local(i, 0.5 * (a + b), false));
                }
                x0 = x1;
                d0 = d1;
            }
        }
        best
    }
}

/// The `L m + 1` representation points of a mesh, the last being 1.
pub(crate) fn representation_points(mesh: &[f64], degree: usize) -> Vec<f64> {
    let mut p = Vec::with_capacity((mesh.len() - 1) * degree + 1);
    for w in mesh.windows(2) {
        for j in 0..degree {
            p.push(w[0] + (w[1] - w[0]) * j as f64 / degree as f64);
        }
    }
    p.push(1.0);
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cosine(intervals: usize, degree: usize) -> PeriodicOrbit {
        PeriodicOrbit::from_hopf(
            0.0,
            &[0.5, -1.0],
            2.0,
            &[Complex64::new(0.0, 2.0), Complex64::new(1.0, 0.0)],
            0.3,
            intervals,
            degree,
        )
        .unwrap()
    }

    #[test]
    fn hopf_guess_is_the_scaled_cosine_and_wraps() {
        let o = cosine(30, 4);
        o.validate().unwrap();
        assert_eq!(o.values.len(), 121);
        assert!((o.period - std::f64::consts::PI).abs() < 1e-15);
        let tau = 2.0 * std::f64::consts::PI;
        for &s in &[0.0, 0.123, 0.5, 0.999, -0.3, 3.7] {
            let u = o.eval(s);
            // v = (2i, 1) / 2: Re(i e^{i 2 pi s}) = -sin, Re(e^{..}) / 2 = cos / 2.
            assert!((u[0] - (0.5 - 0.3 * (tau * s).sin())).abs() < 2e-6, "{s}");
            assert!((u[1] - (-1.0 + 0.15 * (tau * s).cos())).abs() < 2e-6);
            let d = o.derivative(s);
            assert!((d[0] + 0.3 * tau * (tau * s).cos()).abs() < 1e-4);
        }
    }

    #[test]
    fn extrema_are_those_of_the_polynomials_not_the_nodes() {
        // 7 intervals: the maxima of the cosine fall between representation points.
        let o = cosine(7, 5);
        let (max, min) = (o.max(), o.min());
        assert!((max[0] - 0.8).abs() < 1e-5 && (min[0] - 0.2).abs() < 1e-5);
        assert!((max[1] + 0.85).abs() < 1e-5 && (min[1] + 1.15).abs() < 1e-5);
        let nodes = o.values.iter().map(|v| v[0]).fold(f64::MIN, f64::max);
        assert!(max[0] > nodes);
        // A polynomial profile is represented exactly: its maximum to rounding.
        let mut p = o.clone();
        let f = |s: f64| s * (1.0 - s) * (s - 0.3);
        let pos = representation_points(&p.mesh, p.degree);
        p.values = pos.iter().map(|&s| vec![f(s), 0.0]).collect();
        let s_star = (1.3 + (1.69f64 - 0.9).sqrt()) / 3.0;
        assert!((p.max()[0] - f(s_star)).abs() < 1e-15);
    }

    #[test]
    fn bad_input_is_rejected() {
        let v = [Complex64::new(1.0, 0.0)];
        let e = PeriodicOrbit::from_hopf(0.0, &[0.0], 1.0, &v, 0.1, 10, 2).unwrap_err();
        assert!(matches!(e, OrbitError::Invalid { ref field, .. } if field == "degree"));
        let e = PeriodicOrbit::from_hopf(0.0, &[0.0], 1.0, &v, 0.1, 0, 3).unwrap_err();
        assert!(matches!(e, OrbitError::Invalid { ref field, .. } if field == "intervals"));
        assert!(PeriodicOrbit::from_hopf(0.0, &[f64::NAN], 1.0, &v, 0.1, 4, 3).is_err());
        assert!(PeriodicOrbit::from_hopf(0.0, &[0.0], -1.0, &v, 0.1, 4, 3).is_err());
        let mut o = cosine(4, 3);
        o.values[3][1] = f64::INFINITY;
        assert!(o.validate().is_err());
    }
}
