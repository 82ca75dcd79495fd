//! Bounds on the root chains of neutral quasi-polynomials.
//!
//! A neutral quasi-polynomial `h(s) = s^n D(s) + (lower powers)` has infinitely many roots in
//! every vertical strip containing a chain; the chains approach the vertical lines at the real
//! parts of the roots of the associated difference equation `D(s) = sum_j a_j e^{-s tau_j}`
//! (`a_j` the coefficients of `s^n`; Hale & Verduyn Lunel 1993, ch. 9). Two suprema matter:
//!
//! - the **nominal** chain bound `c_N`: the supremum of the real parts of the roots of `D` for
//!   the delays as given. With one delayed term it is `ln|a_1 / a_0| / r_1`; with commensurate
//!   delays `r_j = n_j r` (`r_j = tau_j - tau_0`) it is `max_k -ln|z_k| / r` over the roots
//!   `z_k` of the polynomial `p(z) = sum_j (a_j / a_0) z^{n_j}` ([`CommensurateDifference`]);
//! - the **strong** chain bound `c_S`: the supremum over arbitrarily small changes of the
//!   delays, the unique real root of `sum_{j>=1} |a_j / a_0| e^{-c r_j} = 1`
//!   ([`torus_chain_bound`]; Hale & Verduyn Lunel, "Strong stabilization of neutral functional
//!   differential equations", *IMA J. Math. Control Inform.* 19 (2002) 5-23; Michiels &
//!   Vyhlidal, *Automatica* 41 (2005) 991-998). `c_N <= c_S`, with equality for one delayed
//!   term and for rationally independent delays.
//!
//! Right of `c_S` the triangle inequality gives `|D(s) e^{s tau_0} / a_0| >= 1 - sum_{j>=1}
//! |a_j / a_0| e^{-c r_j} > 0`. Between `c_N` and `c_S` (commensurate delays only) a lower
//! bound on `|D|` comes from the polynomial: `Re s >= c` is `0 < |z| <= rho = e^{-c r}` with
//! `z = e^{-s r}`, and when `p` has no zero in the closed disc its modulus there is smallest on
//! the circle `|z| = rho` (the minimum modulus principle), which
//! [`CommensurateDifference::min_modulus`] bounds from below by sampling with a Lipschitz
//! bound, having checked by the winding number on the same samples that the disc is zero-free.
//! That bound is what lets the rightmost-root certificate count roots right of any line
//! `c > c_N` (`root_modulus_bound` of [`crate::roots::rightmost()`]).

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::quasi_polynomial::QuasiPolynomial;

/// Largest degree `max n_j` of the polynomial of commensurate delays: its roots come from a
/// companion matrix of that size.
pub const MAX_COMMENSURATE_DEGREE: usize = 320;

/// Relative tolerance to which delays must match integer multiples of a common base.
const COMMENSURATE_TOLERANCE: f64 = 1e-12;

/// Most samples of the circle in [`CommensurateDifference::min_modulus`].
const MAX_CIRCLE_SAMPLES: usize = 1 << 20;

/// The nominal chain bound `(c_N, exact)` of a neutral quasi-polynomial (module docs): `exact`
/// when there is one delayed leading term or the delays are commensurate (then `c_N` is the
/// supremum to rounding: the polynomial's roots polished by Newton's method); otherwise the
/// strong bound [`torus_chain_bound`], a rigorous upper bound that equals `c_N` when the delays
/// are rationally independent (`exact` true when they read so, `independent_delays`; false
/// when some but not all are commensurate, where `c_N` may lie below). `None` unless neutral.
pub fn chain_bound(q: &QuasiPolynomial) -> Option<(f64, bool)> {
    let ade = q.associated_difference_equation()?;
    let delays = ade.delays();
    let a: Vec<f64> = ade.coefficients().iter().map(|r| r[0]).collect();
    if delays.len() < 2 || a[0] == 0.0 {
        return None;
    }
    if delays.len() == 2 {
        return Some(((a[1] / a[0]).abs().ln() / (delays[1] - delays[0]), true));
    }
    if let Some(c) = commensurate_difference(q).and_then(|d| d.chain_bound()) {
        return Some((c, true));
    }
    let r: Vec<f64> = delays[1..].iter().map(|t| t - delays[0]).collect();
    let independent = independent_delays(&r);
    torus_chain_bound(q).map(|c| (c, independent))
}

/// Whether delays are read as rationally independent, so that the strong chain bound is the
/// nominal one (Kronecker's theorem: the phases `omega r_j` then fill the torus): no two are
/// commensurate with multiples up to [`MAX_COMMENSURATE_DEGREE`], and no integer relation
/// `sum_j k_j r_j = 0` with `|k_j| <= 6` holds among up to five of them, both to `1e-12`
/// relative. Floating-point delays are all rational; this is the reading of the ones a user
/// writes (`1` and `2.3` are commensurate, `1` and `sqrt 2` are not).
fn independent_delays(r: &[f64]) -> bool {
    const K: i32 = 6;
    for (i, &a) in r.iter().enumerate() {
        for &b in &r[i + 1..] {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            for k in 1..=MAX_COMMENSURATE_DEGREE {
                let base = lo / k as f64;
                let n = (hi / base).round();
                if n <= MAX_COMMENSURATE_DEGREE as f64
                    && (hi - n * base).abs() <= COMMENSURATE_TOLERANCE * hi
                {
                    return false;
                }
            }
        }
    }
    if r.len() > 5 {
        return false;
    }
    let scale = r.iter().copied().fold(0.0, f64::max);
    let mut k = vec![-K; r.len()];
    loop {
        if k.iter().any(|&x| x != 0) {
            let sum: f64 = k.iter().zip(r).map(|(&kj, &rj)| f64::from(kj) * rj).sum();
            if sum.abs() <= COMMENSURATE_TOLERANCE * scale * f64::from(K) * r.len() as f64 {
                return false;
            }
        }
        let mut i = 0;
        loop {
            if i == k.len() {
                return true;
            }
            k[i] += 1;
            if k[i] <= K {
                break;
            }
            k[i] = -K;
            i += 1;
        }
    }
}

/// The strong chain bound `c_S` (module docs): the root `c` of `sum_{j>=1} |a_j / a_0|
/// e^{-c r_j} = 1`, an upper bound on the chains' real parts for any delays, their supremum
/// over arbitrarily small delay changes, and the line right of which the triangle inequality
/// bounds the roots' moduli. Returned as the upper end of a bisection plus `4 eps (1 + |c|)`,
/// so it lies above the true value by at most about `1e-15 (1 + |c|)`. `None` unless neutral.
pub fn torus_chain_bound(q: &QuasiPolynomial) -> Option<f64> {
    let ade = q.associated_difference_equation()?;
    let delays = ade.delays();
    let a: Vec<f64> = ade.coefficients().iter().map(|r| r[0]).collect();
    if delays.len() < 2 || a[0] == 0.0 {
        return None;
    }
    let m: Vec<f64> = a[1..].iter().map(|aj| (aj / a[0]).abs()).collect();
    let r: Vec<f64> = delays[1..].iter().map(|t| t - delays[0]).collect();
    let f = |c: f64| {
        m.iter()
            .zip(&r)
            .map(|(mj, rj)| mj * (-c * rj).exp())
            .sum::<f64>()
            - 1.0
    };
    let (mut lo, mut hi) = (-1.0f64, 1.0f64);
    while f(lo) <= 0.0 && lo > -1e300 {
        lo *= 2.0;
    }
    while f(hi) > 0.0 && hi < 1e300 {
        hi *= 2.0;
    }
    for _ in 0..2000 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(hi + 4.0 * f64::EPSILON * (1.0 + hi.abs()))
}

/// The difference operator of a neutral quasi-polynomial whose delays are commensurate:
/// `D(s) e^{s tau_0} / a_0 = p(e^{-s r})`, `p(z) = 1 + sum_{j>=1} p_j z^{n_j}` (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct CommensurateDifference {
    base: f64,
    /// `(n_j, p_j)`, `n_j` increasing, `(0, 1)` first.
    terms: Vec<(usize, f64)>,
}

/// The commensurate form of `q`'s difference operator: delays `tau_j - tau_0 = n_j r` with
/// integers `1 <= n_j <= MAX_COMMENSURATE_DEGREE`, matched to `1e-12` relative (the largest
/// such `r`, so that `p` has the smallest degree). `None` when `q` is not neutral, its principal
/// term carries no `s^n`, the delays are not commensurate in that sense, or there is a single
/// delayed term (no polynomial needed).
pub fn commensurate_difference(q: &QuasiPolynomial) -> Option<CommensurateDifference> {
    let ade = q.associated_difference_equation()?;
    let delays = ade.delays();
    if delays.len() < 3 || delays[0] != q.delays()[0] {
        return None;
    }
    let a: Vec<f64> = ade.coefficients().iter().map(|r| r[0]).collect();
    if a[0] == 0.0 || !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    let r: Vec<f64> = delays[1..].iter().map(|t| t - delays[0]).collect();
    let r_min = r.iter().copied().fold(f64::INFINITY, f64::min);
    if !(r_min > 0.0 && r_min.is_finite()) {
        return None;
    }
    for k in 1..=MAX_COMMENSURATE_DEGREE {
        let base = r_min / k as f64;
        let n: Vec<f64> = r.iter().map(|&rj| (rj / base).round()).collect();
        let fits = r.iter().zip(&n).all(|(&rj, &nj)| {
            (1.0..=MAX_COMMENSURATE_DEGREE as f64).contains(&nj)
                && (rj - nj * base).abs() <= COMMENSURATE_TOLERANCE * rj
        });
        if !fits {
            continue;
        }
        let mut terms = vec![(0usize, 1.0)];
        for (&nj, &aj) in n.iter().zip(&a[1..]) {
            terms.push((nj as usize, aj / a[0]));
        }
        terms.sort_by_key(|t| t.0);
        return Some(CommensurateDifference { base, terms });
    }
    None
}

impl CommensurateDifference {
    /// The common base `r` of the delays.
    pub fn base(&self) -> f64 {
        self.base
    }

    /// The degree of `p`.
    pub fn degree(&self) -> usize {
        self.terms.last().map_or(0, |t| t.0)
    }

    /// `p(z)` and `p'(z)`.
    fn eval(&self, z: Complex64) -> (Complex64, Complex64) {
        let mut p = Complex64::new(0.0, 0.0);
        let mut dp = Complex64::new(0.0, 0.0);
        for &(n, c) in &self.terms {
            let zn = z.powu(n as u32);
            p += c * zn;
            if n > 0 {
                dp += c * n as f64 * zn / z;
            }
        }
        (p, dp)
    }

    /// The roots `z_k` of `p` with their error bounds: eigenvalues of the companion matrix
    /// polished by Newton's method on `p` (to rounding for simple roots; a multiple root keeps
    /// the eigenvalue, accurate to about `eps^{1/m}`, with the error `1e-6 |z|`).
    pub fn roots(&self) -> Vec<(Complex64, f64)> {
        let deg = self.degree();
        let mut dense = vec![0.0; deg + 1];
        for &(n, c) in &self.terms {
            dense[n] += c;
        }
        let lead = dense[deg];
        if lead == 0.0 || deg == 0 {
            return Vec::new();
        }
        let companion = DMatrix::from_fn(deg, deg, |i, j| {
            if i == deg - 1 {
                -dense[j] / lead
            } else if j == i + 1 {
                1.0
            } else {
                0.0
            }
        });
        let mut out = Vec::with_capacity(deg);
        for &z0 in companion.complex_eigenvalues().iter() {
            if z0.norm() <= 0.0 || !z0.is_finite() {
                continue;
            }
            let mut z = z0;
            let mut step_norm = f64::INFINITY;
            for _ in 0..30 {
                let (p, dp) = self.eval(z);
                let step = p / dp;
                if !step.is_finite() {
                    break;
                }
                z -= step;
                step_norm = step.norm();
                if step_norm <= 4.0 * f64::EPSILON * z.norm() {
                    break;
                }
            }
            out.push(if z.is_finite() && (z - z0).norm() <= 1e-3 * z0.norm() {
                (z, step_norm.min((z - z0).norm()))
            } else {
                (z0, 1e-6 * z0.norm())
            });
        }
        out
    }

    /// The nominal chain bound `max_k -ln|z_k| / r` over the roots of `p` ([`Self::roots`]),
    /// each moved right by its error, plus `8 deg eps (1 + |c|)`. `None` if the roots cannot
    /// be computed.
    pub fn chain_bound(&self) -> Option<f64> {
        let best = self
            .roots()
            .into_iter()
            .map(|(z, err)| -(z.norm() - err).max(f64::MIN_POSITIVE).ln() / self.base)
            .fold(f64::NEG_INFINITY, f64::max);
        best.is_finite()
            .then(|| best + 8.0 * f64::EPSILON * (1.0 + best.abs()) * self.degree() as f64)
    }

    /// Asymptotic positions of the roots of `h` on the chains whose real part is at least
    /// `re_min`: `s = (-ln z_k + 2 pi i m) / r`, `0 <= Im s <= im_max`, at most `limit` of them
    /// (starting points for Newton's method; Hale & Verduyn Lunel 1993, ch. 9). `roots` are
    /// [`Self::roots`], computed once by the caller (an eigenproblem of the degree's size).
    pub fn chain_starts(
        &self,
        roots: &[(Complex64, f64)],
        re_min: f64,
        im_max: f64,
        limit: usize,
    ) -> Vec<Complex64> {
        let mut out = Vec::new();
        for &(z, _) in roots {
            let base = -z.ln() / self.base;
            if base.re < re_min {
                continue;
            }
            let step = 2.0 * std::f64::consts::PI / self.base;
            let m0 = (-base.im / step).ceil() as i64;
            let mut m = m0;
            loop {
                let s = Complex64::new(base.re, base.im + step * m as f64);
                if s.im > im_max || out.len() >= limit {
                    break;
                }
                out.push(s);
                m += 1;
            }
        }
        out
    }

    /// A lower bound on `|p(z)|` over `0 < |z| <= e^{-c r}`, the image of `Re s >= c`; `None`
    /// when `p` has a zero in that disc or none could be shown positive (module docs). The
    /// circle is cut into arcs, split where needed (at most `2^20`
    /// evaluations): on an arc of angle `w` `|p|` is within `L w / 2` of one of its ends
    /// (`L = sum n_j |p_j| rho^{n_j}` bounds `|dp/dtheta|`), each end's rounding within
    /// `sum |p_j| rho^{n_j} (8 + 4 pi n_j) eps`. An arc whose ends both exceed that slack cannot
    /// pass through 0 and turns the phase by the principal argument of their ratio, so the
    /// summed turns give the winding number: the number of zeros inside.
    pub fn min_modulus(&self, c: f64) -> Option<f64> {
        use std::f64::consts::PI;
        let rho = (-c * self.base).exp();
        if !(rho.is_finite() && rho > 0.0) {
            return None;
        }
        let sizes: Vec<f64> = self
            .terms
            .iter()
            .map(|&(n, p)| p.abs() * rho.powi(n as i32))
            .collect();
        if !sizes.iter().all(|x| x.is_finite()) {
            return None;
        }
        let lipschitz: f64 = self
            .terms
            .iter()
            .zip(&sizes)
            .map(|(&(n, _), s)| n as f64 * s)
            .sum();
        let rounding: f64 = self
            .terms
            .iter()
            .zip(&sizes)
            .map(|(&(n, _), s)| s * (8.0 + 4.0 * PI * n as f64))
            .sum::<f64>()
            * f64::EPSILON;
        let at = |theta: f64| -> Complex64 {
            self.terms
                .iter()
                .zip(&sizes)
                .map(|(&(n, p), s)| Complex64::from_polar(s * p.signum(), n as f64 * theta))
                .sum()
        };
        let m = (8 * self.degree()).max(64);
        let mut evaluations = m;
        let mut lower = f64::INFINITY;
        let mut turn = 0.0;
        // Arcs still to settle, as (start angle, width, value at start, value at end).
        let mut stack = Vec::with_capacity(64);
        let first = at(0.0);
        let mut previous = first;
        for k in 1..=m {
            let theta = 2.0 * PI * k as f64 / m as f64;
            let v = if k == m { first } else { at(theta) };
            stack.push((
                theta - 2.0 * PI / m as f64,
                2.0 * PI / m as f64,
                previous,
                v,
            ));
            previous = v;
        }
        while let Some((a, w, va, vb)) = stack.pop() {
            let slack = 0.5 * lipschitz * w + rounding;
            let end = va.norm().min(vb.norm());
            // Split until the slack is a quarter of the ends (a bound within 25 % of the
            // sampled minimum), while the budget lasts.
            if slack <= 0.25 * end || (end > slack && evaluations >= MAX_CIRCLE_SAMPLES) {
                lower = lower.min(end - slack);
                turn += (vb / va).arg();
                continue;
            }
            if end <= rounding || evaluations >= MAX_CIRCLE_SAMPLES || w < 1e-14 {
                return None;
            }
            let mid = at(a + 0.5 * w);
            evaluations += 1;
            stack.push((a, 0.5 * w, va, mid));
            stack.push((a + 0.5 * w, 0.5 * w, mid, vb));
        }
        let winding = (turn / (2.0 * PI)).round();
        (winding == 0.0 && lower > 0.0).then_some(lower)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `s (1 + 0.5 e^{-s})^2 + 1`: `p(z) = (1 + z / 2)^2`, a double zero at `z = -2`.
    fn squared() -> QuasiPolynomial {
        QuasiPolynomial::new(
            vec![0.0, 1.0, 2.0],
            vec![vec![1.0, 1.0], vec![0.0, 1.0], vec![0.0, 0.25]],
        )
        .unwrap()
    }

    #[test]
    fn min_modulus_is_below_the_closed_form_and_close_to_it() {
        let cd = commensurate_difference(&squared()).expect("commensurate");
        assert_eq!(cd.degree(), 2);
        // On |z| = rho < 2 the minimum of |1 + z/2|^2 is (1 - rho/2)^2, at z = -rho.
        for c in [-0.6, -0.5, -0.2, 0.0, 1.0] {
            let rho = (-c * cd.base()).exp();
            let exact = (1.0 - 0.5 * rho).powi(2);
            let m = cd.min_modulus(c).expect("zero-free disc");
            assert!(m <= exact && m >= 0.7 * exact, "c = {c}: {m} vs {exact}");
        }
        // Left of c_N = -ln 2 the disc holds the double zero.
        assert!(cd.min_modulus(-0.75).is_none());
    }

    #[test]
    fn chain_bounds_of_a_double_zero_and_of_rational_float_delays() {
        let (c, exact) = chain_bound(&squared()).unwrap();
        assert!(exact);
        // A double root: the eigenvalues are good to about sqrt(eps).
        assert!(c >= -(2f64.ln()) && c + 2f64.ln() < 1e-6, "{c}");
        // (1 + e^{-s}/2)(1 + e^{-1.4140625 s}/2), 1.4140625 = 181/128: degree 309.
        let q = QuasiPolynomial::new(
            vec![0.0, 1.0, 1.4140625, 2.4140625],
            vec![
                vec![1.0, 1.0],
                vec![0.0, 0.5],
                vec![0.0, 0.5],
                vec![0.0, 0.25],
            ],
        )
        .unwrap();
        let (c, exact) = chain_bound(&q).unwrap();
        assert!(exact);
        let c_n = -(2f64.ln()) / 1.4140625;
        assert!(c >= c_n && c - c_n < 1e-12, "{c} vs {c_n}");
        assert!(torus_chain_bound(&q).unwrap() > 0.15);
    }

    #[test]
    fn chain_starts_lie_on_the_chains() {
        let cd = commensurate_difference(&squared()).unwrap();
        let starts = cd.chain_starts(&cd.roots(), -1.0, 100.0, 1000);
        // z = -2: s = (-ln 2 + i pi (2m + 1)), 0 <= Im s <= 100, twice (the double zero).
        assert_eq!(starts.len(), 2 * 16);
        for s in starts {
            assert!((s.re + 2f64.ln()).abs() < 1e-6, "{s}");
            let m = (s.im / std::f64::consts::PI - 1.0) / 2.0;
            assert!((m - m.round()).abs() < 1e-6, "{s}");
        }
    }

    #[test]
    fn independence_of_delays_as_written() {
        assert!(independent_delays(&[1.0, std::f64::consts::SQRT_2]));
        assert!(!independent_delays(&[1.0, 2.3]));
        assert!(!independent_delays(&[
            1.0,
            std::f64::consts::SQRT_2,
            1.0 + std::f64::consts::SQRT_2
        ]));
    }
}
