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
//!
//! # Deflation
//! What the fit cannot remove are the roots next to the contour: a root at distance `d` from
//! an edge makes `|g'/g|` about `1/d` there, and the step control spends some `2 log2(L/d)`
//! samples resolving it (`L` the first pass's spacing). A lightly damped structure has many
//! roots just left of the counted line (the chain's low modes, `1e-5` to `1e-3` away). So `g`
//! is also divided by `p(s) = prod_j (s - lambda_j)(s - conj lambda_j)` over approximations
//! `lambda_j` of those roots (the eigenvalues the caller's Krylov run found): `g = h e^{-phi} / p`
//! is meromorphic, its winding around a contour is its zeros minus its poles inside
//! (Henrici 1974, sec. 4.10), and the poles are known exactly, so the count of `h` is the
//! winding of `g` plus the `lambda_j` inside ([`Detrended::count_symmetric`]). Near a root `r`
//! with `|r - lambda| = e`, `g` behaves like `(s - r) / (s - lambda)` and `|g'/g|` is about
//! `e / d^2` instead of `1/d`. As with `phi`, the points decide only the samples the count
//! takes: any points, good, poor or spurious, give the count of `h` (tested with random
//! ones). A sample still reports `|h|` unchanged, times the unit factor of `e^{-phi} / p`.
//!
//! # The first pass
//! The count's first samples along a vertical edge are at most `pi / (4 tau)` apart
//! ([`super::argument`]), `tau` the rate at which the function turns there. For `h = det M(s)`
//! that is the largest exponent of a Leibniz term, about `n tau_max / 2` for a chain of `n`
//! states (so `O(n)` samples), of which the fitted `phi` takes out the trend. So the fit samples
//! the first pass at the rate of one factor `e^{-s tau}`
//! ([`crate::characteristic::Characteristic::entry_delay`]), and `g`'s first pass runs at the
//! largest `|g'/g|` among the fit's samples away from roots (the residual of the fit), at least
//! that rate and at most `h`'s own; the step control of the count then bisects wherever
//! `g` turns faster (a phase step above `pi / 4`, or `|g'/g| |ds| > 1` at either end, which a
//! root within about one interval of the edge causes). The samples decide the work only:
//! every test of the count is applied to every interval as before.
//!
//! # Sampling ahead
//! [`Detrended::fit`] samples `h` at the points of the count's first pass
//! ([`super::argument`]), all at once and in parallel, and keeps them: the count reads them
//! back ([`Detrended::cache_hits`]) and evaluates `h` only where it refines.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use super::argument::{
    count_roots_symmetric_with_poles, symmetric_first_pass, ArgumentOptions, CountError, RootCount,
};
use crate::characteristic::{Characteristic, Sample};
use crate::quasi_polynomial::DelayType;
use crate::roots::vocabulary::Region;

/// `g = h e^{-phi} / p` with `phi' = P((s - centre) / radius)`, `P` a real polynomial, and
/// `p(s) = prod_j (s - lambda_j)(s - conj lambda_j)` over the deflated points (module docs).
#[derive(Debug)]
pub struct Detrended<'a> {
    inner: &'a dyn Characteristic,
    centre: f64,
    radius: f64,
    /// Coefficients of `P` in `w = (s - centre) / radius`, lowest first.
    slope: Vec<f64>,
    /// The deflated points `lambda_j`, in the closed upper half-plane (each non-real one stands
    /// for itself and its conjugate).
    poles: Vec<Complex64>,
    /// Samples of `h` taken by the fit, by the bits of `s` ([`key`]).
    cache: HashMap<[u64; 2], Sample>,
    /// Samples served from the cache (they cost no evaluation of `h`).
    hits: AtomicU64,
    /// The rate of the count's first pass ([`Characteristic::max_delay`] of `g`; module docs,
    /// "The first pass").
    first_pass_delay: f64,
}

/// Most first-pass points per edge sampled ahead of the count.
const MAX_PREFETCH: usize = 100_000;

/// The bits of `s`: a cached sample is used only at exactly the point it was taken.
fn key(s: Complex64) -> [u64; 2] {
    [s.re.to_bits(), s.im.to_bits()]
}

impl<'a> Detrended<'a> {
    /// Fits `phi'` of degree at most `degree` to `h'/h - p'/p` on the upper half of the
    /// symmetric rectangle `[re_min, re_max] x [-im_top, im_top]`, `p` with the zeros `poles`
    /// and their conjugates (module docs), from the count's first pass there and, on an edge
    /// where that pass has fewer than `per_edge` points, `per_edge` more; also returns the
    /// samples taken. `None` when too few samples are usable (then count `h` itself).
    pub fn fit(
        inner: &'a dyn Characteristic,
        re_min: f64,
        re_max: f64,
        im_top: f64,
        degree: usize,
        per_edge: usize,
        poles: &[Complex64],
    ) -> (Option<Self>, u64) {
        let poles = upper_half(poles);
        let centre = 0.5 * (re_min + re_max);
        let radius = Complex64::new(re_max - centre, im_top).norm();
        // The count's first pass, plus equally spaced midpoints on an edge the first pass
        // leaves with fewer than `per_edge` points, all sampled at once (in parallel): the
        // count reads its first pass from the cache.
        let mut at: Vec<Complex64> = Vec::new();
        // The fit's own samples: the first pass at the rate of one factor (module docs, "The
        // first pass"); the count's first pass is that of h itself when the two agree.
        let coarse = inner.entry_delay().min(inner.max_delay());
        let first_pass = symmetric_first_pass(coarse, re_min, re_max, im_top, MAX_PREFETCH);
        let corners = [
            Complex64::new(re_max, 0.0),
            Complex64::new(re_max, im_top),
            Complex64::new(re_min, im_top),
            Complex64::new(re_min, 0.0),
        ];
        for (e, edge) in corners.windows(2).enumerate() {
            let grid = first_pass.get(e).map_or(&[][..], Vec::as_slice);
            at.extend_from_slice(grid);
            if grid.len() < per_edge {
                // Midpoints of equal pieces: never a corner, never the real axis.
                at.extend((0..per_edge).map(|k| {
                    let t = (k as f64 + 0.5) / per_edge as f64;
                    edge[0] + (edge[1] - edge[0]) * t
                }));
            }
        }
        // A corner is the last point of one edge and the first of the next: sample it once.
        let mut seen = std::collections::HashSet::with_capacity(at.len());
        at.retain(|&s| seen.insert(key(s)));
        let mut cache: HashMap<[u64; 2], Sample> = HashMap::with_capacity(at.len());
        let sampled: Vec<(Complex64, Sample)> = at
            .par_iter()
            .map(|&s| (s, inner.sample(s, false)))
            .collect();
        let mut evaluations = sampled.len() as u64;
        let mut points: Vec<(Complex64, Complex64)> = Vec::with_capacity(sampled.len());
        for (s, sample) in sampled {
            cache.insert(key(s), sample);
            let Sample { h, dh, .. } = sample;
            let d = dh / h - pole_log_derivative(&poles, s);
            if h.norm() > 0.0 && d.is_finite() {
                points.push((s, d));
            }
        }
        let unknowns = degree + 1;
        if !radius.is_finite() || radius <= 0.0 || points.len() < 2 * unknowns {
            return (None, evaluations);
        }
        let mut keep = vec![true; points.len()];
        let mut slope = None;
        // The largest |g'/g| = |h'/h - p'/p - phi'| among the samples the fit keeps.
        let mut rate = f64::INFINITY;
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
            rate = misfit
                .iter()
                .zip(&keep)
                .filter(|(_, &k)| k)
                .map(|(m, _)| *m)
                .fold(0.0, f64::max);
            slope = Some(coefficients);
        }
        let Some(slope) = slope else {
            return (None, evaluations);
        };
        // The count's first pass: at the rate g turns where no root is near (the fit's
        // residual), at least that of one factor, at most that of h (module docs).
        let full = inner.max_delay();
        let first_pass_delay = if coarse < full && rate.is_finite() {
            rate.max(coarse).min(full)
        } else {
            full
        };
        if first_pass_delay > coarse {
            let more: Vec<Complex64> =
                symmetric_first_pass(first_pass_delay, re_min, re_max, im_top, MAX_PREFETCH)
                    .into_iter()
                    .flatten()
                    .filter(|&s| !cache.contains_key(&key(s)))
                    .collect();
            let mut seen = std::collections::HashSet::with_capacity(more.len());
            let more: Vec<Complex64> = more.into_iter().filter(|&s| seen.insert(key(s))).collect();
            let sampled: Vec<(Complex64, Sample)> = more
                .par_iter()
                .map(|&s| (s, inner.sample(s, false)))
                .collect();
            evaluations += sampled.len() as u64;
            for (s, sample) in sampled {
                cache.insert(key(s), sample);
            }
        }
        (
            Some(Self {
                inner,
                centre,
                radius,
                slope,
                poles,
                cache,
                hits: AtomicU64::new(0),
                first_pass_delay,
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

    /// `psi^{(k)}(s)` for `1 <= k <= order`, `psi = phi + log p` (so `g = h e^{-psi}`), at
    /// index `k - 1`.
    fn psi_derivatives(&self, s: Complex64, order: usize) -> Vec<Complex64> {
        let phi = self.phi_derivatives(s, order);
        let mut out: Vec<Complex64> = phi.into_iter().skip(1).collect();
        // (d/ds)^k log(s - lambda) = (-1)^(k-1) (k-1)! / (s - lambda)^k.
        for z in pole_factors(&self.poles, s) {
            let inv = 1.0 / z;
            let mut term = inv;
            let mut factorial = 1.0;
            for (k, o) in out.iter_mut().enumerate() {
                *o += term * factorial;
                term *= -inv;
                factorial *= (k + 1) as f64;
            }
        }
        out
    }

    /// The unit factor `e^{-i Im psi(s)}` that a sample of `h` is multiplied by: the phase of
    /// `e^{-phi} / p`, never its modulus.
    fn rotation(&self, s: Complex64) -> Complex64 {
        let phi = self.phi_derivatives(s, 0)[0];
        let mut unit = Complex64::from_polar(1.0, -phi.im);
        for (k, z) in pole_factors(&self.poles, s).enumerate() {
            unit *= z.conj() / z.norm();
            // Renormalise now and then: hundreds of unit factors drift by rounding.
            if k % 64 == 63 {
                unit /= unit.norm();
            }
        }
        unit
    }

    /// Samples of `h` this function served from the fit's cache so far: a count's evaluations
    /// less these are the evaluations of `h` it cost.
    pub fn cache_hits(&self) -> u64 {
        self.hits.load(Ordering::Relaxed)
    }

    /// How many deflated points (with their conjugates) lie in the closed rectangle `region`:
    /// the winding of `g` around its boundary plus this is the count of `h`.
    pub fn poles_inside(&self, region: &Region) -> usize {
        self.poles
            .iter()
            .flat_map(|&p| {
                let conj = (p.im != 0.0).then(|| p.conj());
                std::iter::once(p).chain(conj)
            })
            .filter(|p| region.contains(*p))
            .count()
    }

    /// The number of roots of `h` in the closed symmetric rectangle `[re_min, re_max] x
    /// [-im_top, im_top]`: the winding of `g` ([`count_roots_symmetric_with_poles`]) plus the
    /// deflated points inside.
    ///
    /// # Errors
    /// As [`super::argument::count_roots_symmetric`].
    pub fn count_symmetric(
        &self,
        re_min: f64,
        re_max: f64,
        im_top: f64,
        options: &ArgumentOptions,
    ) -> Result<RootCount, CountError> {
        count_roots_symmetric_with_poles(self, re_min, re_max, im_top, options, &|region| {
            self.poles_inside(region)
        })
    }
}

/// The points folded into the closed upper half-plane (a non-real point stands for itself and
/// its conjugate), non-finite ones dropped.
fn upper_half(points: &[Complex64]) -> Vec<Complex64> {
    points
        .iter()
        .filter(|p| p.is_finite())
        .map(|p| if p.im < 0.0 { p.conj() } else { *p })
        .collect()
}

/// The linear factors `s - lambda` of `p(s)` (conjugates included).
fn pole_factors(poles: &[Complex64], s: Complex64) -> impl Iterator<Item = Complex64> + '_ {
    poles.iter().flat_map(move |&p| {
        let conj = (p.im != 0.0).then(|| s - p.conj());
        std::iter::once(s - p).chain(conj)
    })
}

/// `p'(s) / p(s)`.
fn pole_log_derivative(poles: &[Complex64], s: Complex64) -> Complex64 {
    pole_factors(poles, s).map(|z| 1.0 / z).sum()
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

    /// The rate of the count's first pass (module docs, "The first pass").
    fn max_delay(&self) -> f64 {
        self.first_pass_delay
    }

    fn entry_delay(&self) -> f64 {
        self.first_pass_delay
    }

    fn delay_type(&self) -> DelayType {
        self.inner.delay_type()
    }

    /// `g^{(k)} = sum_j C(k, j) h^{(j)} E^{(k-j)}`, `E = e^{-psi}`, with `E^{(m)} / E` the
    /// complete Bell polynomial of `-psi', -psi'', ...` (Faa di Bruno), all times the unit
    /// factor of `E` instead of `E`.
    fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
        let mut h = vec![Complex64::new(0.0, 0.0); order + 1];
        self.inner.derivatives(s, order, &mut h);
        let x: Vec<Complex64> = self
            .psi_derivatives(s, order.max(1))
            .iter()
            .map(|d| -d)
            .collect();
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
        let rot = self.rotation(s);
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
        let cached = self
            .cache
            .get(&key(s))
            .filter(|c| !with_floor || c.floor.is_some());
        let Sample {
            h,
            dh,
            scale,
            floor,
        } = match cached {
            Some(c) => {
                self.hits.fetch_add(1, Ordering::Relaxed);
                *c
            }
            None => self.inner.sample(s, with_floor),
        };
        let rot = self.rotation(s);
        let psi1 = self.psi_derivatives(s, 1)[0];
        Sample {
            h: h * rot,
            dh: (dh - psi1 * h) * rot,
            scale,
            floor,
        }
    }
}

impl<'a> Detrended<'a> {
    /// `h e^{-phi} / p` with a given `phi'` and deflated points (for tests of the promise that
    /// any `phi` and any points give the count of `h`).
    #[cfg(test)]
    fn with_slope(
        inner: &'a dyn Characteristic,
        centre: f64,
        radius: f64,
        slope: Vec<f64>,
        poles: &[Complex64],
    ) -> Self {
        Self {
            inner,
            centre,
            radius,
            slope,
            poles: upper_half(poles),
            cache: HashMap::new(),
            hits: AtomicU64::new(0),
            first_pass_delay: inner.max_delay(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::roots::kernels::argument::{count_roots_symmetric, ArgumentOptions};

    /// `h(s) = prod_j (s - lambda_j)(s - conj lambda_j)`, evaluated in logarithms: any number
    /// of roots, known by construction; counts its evaluations.
    #[derive(Debug)]
    struct Planted {
        roots: Vec<Complex64>,
        calls: AtomicU64,
        /// What it reports as its `max_delay` and `entry_delay` (0: none), as a determinant
        /// whose Leibniz span is far above the delay of any one factor would.
        span: f64,
        entry: f64,
    }

    impl Planted {
        fn new(roots: Vec<Complex64>) -> Self {
            Self {
                roots,
                calls: AtomicU64::new(0),
                span: 0.0,
                entry: 0.0,
            }
        }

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
            self.span
        }
        fn entry_delay(&self) -> f64 {
            self.entry
        }
        fn delay_type(&self) -> DelayType {
            DelayType::Retarded
        }
        /// Scaled by `|h(s)|` (only the value and the first derivative are needed here).
        fn derivatives(&self, s: Complex64, order: usize, out: &mut [Complex64]) {
            self.calls.fetch_add(1, Ordering::Relaxed);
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
        Planted::new(roots)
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
            let (d, fit_samples) = Detrended::fit(&q, re_min, re_max, top, 24, 112, &[]);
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
            let d = Detrended::with_slope(&q, 12.0, 30.0, slope, &[]);
            let c = count_roots_symmetric(&d, re_min, re_max, top, &options).unwrap();
            assert_eq!(c.count, expected);
        }
    }

    /// Derivatives of `h e^{-phi} / p` against a finite difference of its values.
    #[test]
    fn derivatives_match_finite_differences() {
        let q = crate::quasi_polynomial::QuasiPolynomial::new(
            vec![0.0, 0.5],
            vec![vec![2.0, 1.0, 1.0], vec![0.5]],
        )
        .unwrap();
        let poles = [Complex64::new(0.5, 2.0), Complex64::new(-0.3, 0.0)];
        let d = Detrended::with_slope(&q, 1.0, 4.0, vec![0.3, -1.2, 0.7, 0.25], &poles);
        let s = Complex64::new(0.3, 1.7);
        let mut out = [Complex64::new(0.0, 0.0); 3];
        d.derivatives(s, 2, &mut out);
        // The values are reported times e^{Re phi} |p| (the unit factor of e^{-phi} / p
        // only): put the modulus back to difference g itself.
        let modulus = |z: Complex64| {
            let phi = d.phi_derivatives(z, 0)[0];
            let p: f64 = pole_factors(&d.poles, z).map(|f| f.norm()).product();
            (-phi.re).exp() / p
        };
        let g = |z: Complex64| d.eval(z) * modulus(z);
        let e = 1e-4;
        let fd1 = (g(s + e) - g(s - e)) / (2.0 * e);
        let fd2 = (g(s + e) - 2.0 * g(s) + g(s - e)) / (e * e);
        let m = modulus(s);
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

    /// A first pass at the rate of one factor (`entry_delay`) instead of the span: the same,
    /// planted count with good, poor or no deflation points, and fewer samples than the span's
    /// first pass.
    #[test]
    fn the_first_pass_at_the_entry_rate_gives_the_count_of_h() {
        let options = ArgumentOptions::default();
        let mut seed = 31u64;
        let (re_min, re_max, top) = (-0.055, 25.0, 25.0);
        for trial in 0..6 {
            let mut q = chain_like(200, 20.0, 1 + trial % 3, &mut seed);
            let expected = q.inside(re_min, re_max, top);
            let poles: Vec<Complex64> = match trial % 3 {
                0 => Vec::new(),
                // Most roots to 1e-8, some missing.
                1 => q
                    .roots
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| k % 7 != 0)
                    .map(|(_, r)| *r + Complex64::from_polar(1e-8, 6.3 * rng(&mut seed)))
                    .collect(),
                // Poor: off by up to 1e-2, and spurious ones.
                _ => {
                    let mut p: Vec<Complex64> = q
                        .roots
                        .iter()
                        .map(|r| {
                            *r + Complex64::from_polar(1e-2 * rng(&mut seed), 6.3 * rng(&mut seed))
                        })
                        .collect();
                    p.extend((0..20).map(|_| Complex64::new(-0.05, top * rng(&mut seed))));
                    p
                }
            };
            let mut evaluations = [0u64; 2];
            for (k, entry) in [200.0, 0.5].into_iter().enumerate() {
                q.span = 200.0;
                q.entry = entry;
                let (d, fit) = Detrended::fit(&q, re_min, re_max, top, 16, 24, &poles);
                let d = d.expect("a fit");
                let c = d.count_symmetric(re_min, re_max, top, &options).unwrap();
                assert_eq!(c.count, expected, "trial {trial}, entry {entry}");
                evaluations[k] = fit + c.evaluations - d.cache_hits();
            }
            assert!(
                evaluations[1] < evaluations[0],
                "trial {trial}: {evaluations:?}"
            );
        }
    }

    /// Whatever points `p` divides by (near roots, far from them, inside, outside, next to
    /// an edge) and whatever `phi` is, zeros minus poles plus the poles inside is the count of
    /// `h`.
    #[test]
    fn any_deflated_points_give_the_count_of_h() {
        let options = ArgumentOptions::default();
        let mut seed = 19u64;
        let q = chain_like(60, 20.0, 2, &mut seed);
        let (re_min, re_max, top) = (-0.055, 25.0, 25.0);
        let expected = q.inside(re_min, re_max, top);
        for trial in 0..8 {
            let mut poles = Vec::new();
            for r in q.roots.iter().step_by(2 + trial % 3) {
                // Near a root, at a random distance from 1e-10 to 1e-2.
                let d = 10f64.powf(-2.0 - 8.0 * (0.5 + 0.5 * rng(&mut seed)));
                poles.push(*r + Complex64::from_polar(d, 6.3 * rng(&mut seed)));
            }
            for _ in 0..10 {
                poles.push(Complex64::new(
                    re_min - 1.0 + (re_max - re_min + 2.0) * (0.5 + 0.5 * rng(&mut seed)),
                    (top + 1.0) * rng(&mut seed),
                ));
                // Next to the left edge, on either side.
                poles.push(Complex64::new(
                    re_min + 1e-3 * rng(&mut seed),
                    top * (0.5 + 0.5 * rng(&mut seed)),
                ));
            }
            poles.push(Complex64::new(3.0 + trial as f64, 0.0)); // a real point inside
            let slope: Vec<f64> = (0..3).map(|_| 10.0 * rng(&mut seed)).collect();
            let d = Detrended::with_slope(&q, 12.0, 30.0, slope, &poles);
            let c = d.count_symmetric(re_min, re_max, top, &options).unwrap();
            let region = c.region;
            assert_eq!(
                c.count,
                q.inside(region.re_min, region.re_max, region.im_max)
            );
            assert_eq!(c.count, expected, "trial {trial}");
        }
    }

    /// Dividing by approximations of the roots next to the counted line saves the samples
    /// that resolve them; the count stays the planted one.
    #[test]
    fn deflating_the_roots_next_to_the_line_saves_samples() {
        let options = ArgumentOptions::default();
        let mut seed = 23u64;
        let (re_min, re_max, top) = (-1e-3, 40.0, 40.0);
        // Modes 1e-5 to 1e-4 from the line on both sides, as a lightly damped chain's low
        // modes, then better damped ones.
        let mut roots: Vec<Complex64> = (0..30)
            .map(|k| {
                let side = if k % 3 == 0 { 1.0 } else { -1.0 };
                let d = 1e-5 * (1.0 + 9.0 * (0.5 + 0.5 * rng(&mut seed)));
                Complex64::new(re_min + side * d, 0.6 * (k as f64 + 0.5))
            })
            .collect();
        roots.extend((0..40).map(|k| Complex64::new(-0.5 - 0.1 * k as f64, 0.9 * k as f64 + 0.3)));
        let q = Planted::new(roots);
        let expected = q.inside(re_min, re_max, top);
        let (plain, plain_fit) = Detrended::fit(&q, re_min, re_max, top, 8, 32, &[]);
        let plain = plain.expect("a fit");
        let plain_count = plain
            .count_symmetric(re_min, re_max, top, &options)
            .unwrap();
        let approximations: Vec<Complex64> = q
            .roots
            .iter()
            .map(|r| *r + Complex64::from_polar(1e-11, 6.3 * rng(&mut seed)))
            .collect();
        let (deflated, deflated_fit) =
            Detrended::fit(&q, re_min, re_max, top, 8, 32, &approximations);
        let deflated = deflated.expect("a fit");
        let deflated_count = deflated
            .count_symmetric(re_min, re_max, top, &options)
            .unwrap();
        assert_eq!(plain_count.count, expected);
        assert_eq!(deflated_count.count, expected);
        let cost = |c: &RootCount, d: &Detrended, fit: u64| c.evaluations - d.cache_hits() + fit;
        assert!(
            4 * cost(&deflated_count, &deflated, deflated_fit)
                < cost(&plain_count, &plain, plain_fit),
            "{} vs {}",
            cost(&deflated_count, &deflated, deflated_fit),
            cost(&plain_count, &plain, plain_fit)
        );
    }

    /// The fit samples the count's first pass: the count takes every one of those points from
    /// the cache, and evaluates `h` only where it refines.
    #[test]
    fn the_count_reads_its_first_pass_from_the_fit() {
        let options = ArgumentOptions::default();
        let mut seed = 29u64;
        let q = chain_like(40, 20.0, 1, &mut seed);
        let (re_min, re_max, top) = (-0.055, 25.0, 25.0);
        let (d, fit_samples) = Detrended::fit(&q, re_min, re_max, top, 6, 24, &[]);
        let d = d.expect("a fit");
        assert_eq!(q.calls.load(Ordering::Relaxed), fit_samples);
        let c = d.count_symmetric(re_min, re_max, top, &options).unwrap();
        assert!(c.notes.is_empty(), "no edge moved");
        let first_pass: usize = symmetric_first_pass(0.0, re_min, re_max, top, 1000)
            .iter()
            .map(Vec::len)
            .sum();
        assert!(d.cache_hits() >= first_pass as u64);
        assert_eq!(
            q.calls.load(Ordering::Relaxed) - fit_samples,
            c.evaluations - d.cache_hits()
        );
        assert_eq!(c.count, q.inside(re_min, re_max, top));
    }
}
