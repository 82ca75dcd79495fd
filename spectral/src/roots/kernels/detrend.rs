//! Detrending the argument principle: the same count from far fewer samples when the phase of
//! `h` turns many times along the contour.
//!
//! For any entire function `phi`, `e^{-phi}` has no zeros, so `g = h e^{-phi}` has exactly the
//! zeros of `h` with the same multiplicities, and its winding number around every closed contour
//! is that of `h` (Henrici 1974, sec. 4.10). Counting `g` instead of `h` changes nothing but the
//! work: the samples the step control of [`super::argument`] takes are set by how fast
//! `arg g` turns and by `|g'/g| = |h'/h - phi'|`. For a system with `n` states whose roots fill
//! the rectangle's height (a chain of thousands of lightly damped modes), `arg h` turns about
//! `n pi / 2` along each long edge and the count needs `O(n)` samples; with `phi'` a polynomial
//! close to `h'/h` on the contour only the roots close to an edge still make `arg g` turn fast.
//!
//! [`Detrended::fit`] takes `phi'` as the least-squares polynomial (real coefficients, so that
//! `g` stays real on the real axis and the symmetric count of
//! [`super::argument::count_roots_symmetric`] applies) through samples of `h'/h` on the upper
//! half of the contour, after dropping outliers (samples next to a root, where `h'/h` has a
//! pole). The fit only decides the efficiency: whatever `phi` it returns, the count is that of
//! `h`, because the winding of `e^{-phi}` is zero exactly. A sample of `g` reports `h e^{-i Im
//! phi}` and scales, floors and residual tests unchanged (every test of the count is invariant
//! under the positive factor `e^{-Re phi}`, which is never formed, so nothing overflows).

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use crate::characteristic::{Characteristic, Sample};
use crate::quasi_polynomial::DelayType;

/// `h e^{-phi}` with `phi' = P((s - centre) / radius)`, `P` a real polynomial (module docs).
#[derive(Debug)]
pub struct Detrended<'a> {
    inner: &'a dyn Characteristic,
    centre: f64,
    radius: f64,
    /// Coefficients of `P` in `w = (s - centre) / radius`, lowest first.
    slope: Vec<f64>,
}

impl<'a> Detrended<'a> {
    /// Fits `phi'` of degree at most `degree` to `h'/h` on the upper half of the symmetric
    /// rectangle `[re_min, re_max] x [-im_top, im_top]` from `per_edge` samples on each of its
    /// three edges there; also returns the samples taken. `None` when too few samples are
    /// usable (then count `h` itself).
    pub fn fit(
        inner: &'a dyn Characteristic,
        re_min: f64,
        re_max: f64,
        im_top: f64,
        degree: usize,
        per_edge: usize,
    ) -> (Option<Self>, u64) {
        let centre = 0.5 * (re_min + re_max);
        let radius = Complex64::new(re_max - centre, im_top).norm();
        let mut points: Vec<(Complex64, Complex64)> = Vec::with_capacity(3 * per_edge);
        let mut evaluations = 0u64;
        let corners = [
            Complex64::new(re_max, 0.0),
            Complex64::new(re_max, im_top),
            Complex64::new(re_min, im_top),
            Complex64::new(re_min, 0.0),
        ];
        for edge in corners.windows(2) {
            for k in 0..per_edge {
                // Midpoints of equal pieces: never a corner, never the real axis.
                let t = (k as f64 + 0.5) / per_edge as f64;
                let s = edge[0] + (edge[1] - edge[0]) * t;
                evaluations += 1;
                let Sample { h, dh, .. } = inner.sample(s, false);
                let d = dh / h;
                if h.norm() > 0.0 && d.is_finite() {
                    points.push((s, d));
                }
            }
        }
        let unknowns = degree + 1;
        if !radius.is_finite() || radius <= 0.0 || points.len() < 2 * unknowns {
            return (None, evaluations);
        }
        let mut keep = vec![true; points.len()];
        let mut slope = None;
        // Least squares, then once more without the samples the fit misses by far (poles).
        for _ in 0..2 {
            let rows: Vec<usize> = (0..points.len()).filter(|&i| keep[i]).collect();
            if rows.len() < 2 * unknowns {
                break;
            }
            let mut a = DMatrix::<f64>::zeros(2 * rows.len(), unknowns);
            let mut b = DVector::<f64>::zeros(2 * rows.len());
            for (r, &i) in rows.iter().enumerate() {
                let (s, d) = points[i];
                let w = (s - centre) / radius;
                let mut power = Complex64::new(1.0, 0.0);
                for k in 0..unknowns {
                    a[(2 * r, k)] = power.re;
                    a[(2 * r + 1, k)] = power.im;
                    power *= w;
                }
                b[2 * r] = d.re;
                b[2 * r + 1] = d.im;
            }
            let Ok(p) = a.svd(true, true).solve(&b, 1e-12) else {
                break;
            };
            if p.iter().any(|x| !x.is_finite()) {
                break;
            }
            let coefficients: Vec<f64> = p.iter().copied().collect();
            let misfit: Vec<f64> = points
                .iter()
                .map(|&(s, d)| (evaluate(&coefficients, (s - centre) / radius) - d).norm())
                .collect();
            let mut sorted: Vec<f64> = rows.iter().map(|&i| misfit[i]).collect();
            sorted.sort_by(f64::total_cmp);
            let median = sorted[sorted.len() / 2];
            for (k, m) in keep.iter_mut().zip(&misfit) {
                *k = *m <= 4.0 * median;
            }
            slope = Some(coefficients);
        }
        (
            slope.map(|slope| Self {
                inner,
                centre,
                radius,
                slope,
            }),
            evaluations,
        )
    }

    /// `phi^{(k)}(s)` for `k = 0..=order` (`phi(centre) = 0`).
    fn phi_derivatives(&self, s: Complex64, order: usize) -> Vec<Complex64> {
        // phi(s) = radius sum_k p_k w^{k+1} / (k+1): coefficients of phi in w.
        let mut c: Vec<f64> = std::iter::once(0.0)
            .chain(
                self.slope
                    .iter()
                    .enumerate()
                    .map(|(k, p)| self.radius * p / (k + 1) as f64),
            )
            .collect();
        let w = (s - self.centre) / self.radius;
        let mut out = Vec::with_capacity(order + 1);
        for _ in 0..=order {
            out.push(evaluate(&c, w));
            // d/ds = (1 / radius) d/dw.
            c = c
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, v)| v * k as f64 / self.radius)
                .collect();
            if c.is_empty() {
                c.push(0.0);
            }
        }
        out
    }

    /// The unit factor `e^{-i Im phi(s)}` that a sample of `h` is multiplied by.
    fn rotation(phi: Complex64) -> Complex64 {
        Complex64::from_polar(1.0, -phi.im)
    }
}

/// `sum_k c_k w^k` by Horner's rule.
fn evaluate(c: &[f64], w: Complex64) -> Complex64 {
    c.iter()
        .rev()
        .fold(Complex64::new(0.0, 0.0), |acc, &ck| acc * w + ck)
}

impl Characteristic for Detrended<'_> {
    fn degree(&self) -> usize {
        self.inner.degree()
    }

    fn delay_span(&self) -> f64 {
        self.inner.delay_span()
    }

    fn max_delay(&self) -> f64 {
        self.inner.max_delay()
    }

    fn delay_type(&self) -> DelayType {
        self.inner.delay_type()
    }

    /// `g^{(k)} = sum_j C(k, j) h^{(j)} E^{(k-j)}`, `E = e^{-phi}`, with `E^{(m)} / E` the
    /// complete Bell polynomial of `-phi', -phi'', ...` (Faa di Bruno), all times
    /// `e^{-i Im phi}` instead of `E`.
    fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
        let mut h = vec![Complex64::new(0.0, 0.0); order + 1];
        self.inner.derivatives(s, order, &mut h);
        let phi = self.phi_derivatives(s, order + 1);
        let x: Vec<Complex64> = phi.iter().skip(1).map(|d| -d).collect();
        // bell[m] = E^{(m)} / E: B_{m+1} = sum_{i=0}^{m} C(m, i) B_{m-i} x_{i+1}.
        let mut bell = vec![Complex64::new(1.0, 0.0)];
        for m in 0..order {
            let mut next = Complex64::new(0.0, 0.0);
            let mut binomial = 1.0;
            for i in 0..=m {
                next += bell[m - i] * x[i] * binomial;
                binomial = binomial * (m - i) as f64 / (i + 1) as f64;
            }
            bell.push(next);
        }
        let rot = Self::rotation(phi[0]);
        for (k, o) in out.iter_mut().enumerate().take(order + 1) {
            let mut sum = Complex64::new(0.0, 0.0);
            let mut binomial = 1.0;
            for j in 0..=k {
                sum += h[j] * bell[k - j] * binomial;
                binomial = binomial * (k - j) as f64 / (j + 1) as f64;
            }
            *o = sum * rot;
        }
    }

    fn scale(&self, s: Complex64) -> f64 {
        self.inner.scale(s)
    }

    fn rounding_floor(&self, s: Complex64) -> f64 {
        self.inner.rounding_floor(s)
    }

    fn modulus_bound(&self, c: f64) -> f64 {
        self.inner.modulus_bound(c)
    }

    fn sample(&self, s: Complex64, with_floor: bool) -> Sample {
        let Sample {
            h,
            dh,
            scale,
            floor,
        } = self.inner.sample(s, with_floor);
        let phi = self.phi_derivatives(s, 1);
        let rot = Self::rotation(phi[0]);
        Sample {
            h: h * rot,
            dh: (dh - phi[1] * h) * rot,
            scale,
            floor,
        }
    }
}

impl<'a> Detrended<'a> {
    /// `h e^{-phi}` with a given `phi'` (for tests of the promise that any `phi` gives the
    /// count of `h`).
    #[cfg(test)]
    fn with_slope(
        inner: &'a dyn Characteristic,
        centre: f64,
        radius: f64,
        slope: Vec<f64>,
    ) -> Self {
        Self {
            inner,
            centre,
            radius,
            slope,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roots::kernels::argument::{count_roots_symmetric, ArgumentOptions};

    /// `h(s) = prod_j (s - lambda_j)(s - conj lambda_j)`, evaluated in logarithms: any number
    /// of roots, known by construction.
    #[derive(Debug)]
    struct Planted {
        roots: Vec<Complex64>,
    }

    impl Planted {
        fn log_and_derivative(&self, s: Complex64) -> (f64, Complex64, Complex64) {
            let mut ln_abs = 0.0;
            let mut phase = Complex64::new(1.0, 0.0);
            let mut d = Complex64::new(0.0, 0.0);
            for &r in &self.roots {
                for z in [s - r, s - r.conj()] {
                    ln_abs += z.norm().ln();
                    phase *= z / z.norm();
                    d += 1.0 / z;
                }
            }
            (ln_abs, phase / phase.norm(), d)
        }

        /// Roots (with their conjugates) in the closed symmetric rectangle.
        fn inside(&self, re_min: f64, re_max: f64, im_top: f64) -> usize {
            2 * self
                .roots
                .iter()
                .filter(|r| r.re >= re_min && r.re <= re_max && r.im.abs() <= im_top)
                .count()
        }
    }

    impl Characteristic for Planted {
        fn degree(&self) -> usize {
            2 * self.roots.len()
        }
        fn delay_span(&self) -> f64 {
            0.0
        }
        fn max_delay(&self) -> f64 {
            0.0
        }
        fn delay_type(&self) -> DelayType {
            DelayType::Retarded
        }
        /// Scaled by `|h(s)|` (only the value and the first derivative are needed here).
        fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
            let (_, phase, d) = self.log_and_derivative(s);
            out[0] = phase;
            if order >= 1 {
                out[1] = phase * d;
            }
        }
        fn scale(&self, _s: Complex64) -> f64 {
            1.0
        }
        fn rounding_floor(&self, _s: Complex64) -> f64 {
            1e-15
        }
        fn modulus_bound(&self, _c: f64) -> f64 {
            f64::INFINITY
        }
    }

    fn rng(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A chain-like spectrum: `count` lightly damped modes up to `top`, damping growing with
    /// the square of the frequency, plus `right` roots scattered right of `-0.05`.
    fn chain_like(count: usize, top: f64, right: usize, seed: &mut u64) -> Planted {
        let mut roots: Vec<Complex64> = (0..count)
            .map(|k| {
                let w = top * ((k as f64 + 0.5) / count as f64).sqrt().min(1.0);
                Complex64::new(-0.06 - 5e-4 * w * w * (1.0 + 0.2 * rng(seed)), w)
            })
            .collect();
        for _ in 0..right {
            roots.push(Complex64::new(
                -0.05 + 0.5 * rng(seed),
                0.1 + top * rng(seed),
            ));
        }
        Planted { roots }
    }

    /// The count of the detrended function is the planted count, and it takes a fraction of
    /// the samples, on random chain-like spectra of 300 to 700 modes.
    #[test]
    fn same_count_as_planted_with_fewer_samples() {
        let options = ArgumentOptions::default();
        let mut seed = 42u64;
        for trial in 0..4 {
            let modes = 300 + 100 * trial;
            let right = trial % 3;
            let q = chain_like(modes, 150.0, right, &mut seed);
            let (re_min, re_max, top) = (-0.055, 160.0, 160.0);
            let expected = q.inside(re_min, re_max, top);
            let plain = count_roots_symmetric(&q, re_min, re_max, top, &options).unwrap();
            let (d, fit_samples) = Detrended::fit(&q, re_min, re_max, top, 24, 112);
            let d = d.expect("a fit");
            let detrended = count_roots_symmetric(&d, re_min, re_max, top, &options).unwrap();
            assert_eq!(plain.count, expected, "trial {trial}");
            assert_eq!(detrended.count, expected, "trial {trial}");
            assert!(
                3 * (detrended.evaluations + fit_samples) < plain.evaluations,
                "trial {trial}: {} + {fit_samples} vs {}",
                detrended.evaluations,
                plain.evaluations
            );
        }
    }

    /// Whatever `phi` is (here random polynomials, poor fits), the count is that of `h`.
    #[test]
    fn any_phi_gives_the_count_of_h() {
        let options = ArgumentOptions::default();
        let mut seed = 7u64;
        let q = chain_like(60, 20.0, 2, &mut seed);
        let (re_min, re_max, top) = (-0.055, 25.0, 25.0);
        let expected = q.inside(re_min, re_max, top);
        for _ in 0..6 {
            let slope: Vec<f64> = (0..5).map(|_| 40.0 * (rng(&mut seed) - 0.5)).collect();
            let d = Detrended::with_slope(&q, 12.0, 30.0, slope);
            let c = count_roots_symmetric(&d, re_min, re_max, top, &options).unwrap();
            assert_eq!(c.count, expected);
        }
    }

    /// Derivatives of `h e^{-phi}` against a finite difference of its values.
    #[test]
    fn derivatives_match_finite_differences() {
        let q = crate::quasi_polynomial::QuasiPolynomial::new(
            vec![0.0, 0.5],
            vec![vec![2.0, 1.0, 1.0], vec![0.5]],
        )
        .unwrap();
        let d = Detrended::with_slope(&q, 1.0, 4.0, vec![0.3, -1.2, 0.7, 0.25]);
        let s = Complex64::new(0.3, 1.7);
        let mut out = [Complex64::new(0.0, 0.0); 3];
        d.derivatives(s, 2, &mut out);
        // The values are reported times e^{Re phi} (unit factor e^{-i Im phi} only): put the
        // modulus back to difference g itself.
        let g = |z: Complex64| {
            let phi = d.phi_derivatives(z, 0)[0];
            d.eval(z) * (-phi.re).exp()
        };
        let e = 1e-4;
        let fd1 = (g(s + e) - g(s - e)) / (2.0 * e);
        let fd2 = (g(s + e) - 2.0 * g(s) + g(s - e)) / (e * e);
        let m = (-d.phi_derivatives(s, 0)[0].re).exp();
        assert!((out[0] * m - g(s)).norm() <= 1e-12 * g(s).norm());
        assert!(
            (out[1] * m - fd1).norm() <= 1e-7 * fd1.norm(),
            "{} {}",
            out[1] * m,
            fd1
        );
        assert!(
            (out[2] * m - fd2).norm() <= 1e-5 * fd2.norm(),
            "{} {}",
            out[2] * m,
            fd2
        );
        let sample = d.sample(s, false);
        assert!((sample.dh - out[1]).norm() <= 1e-12 * out[1].norm());
    }
}
