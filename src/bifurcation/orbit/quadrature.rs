//! Gauss-Legendre nodes and weights on `[0, 1]`: the collocation points of the orbit's
//! piecewise polynomials (Engelborghs et al. 2000, §3: degree-`m` pieces collocated at the `m`
//! Gauss points of each interval, which makes the mesh values superconvergent) and the
//! quadrature of the integral phase condition (exact for the degree `2m - 1` integrand).

/// The `m` Gauss-Legendre nodes (increasing) and weights on `[0, 1]`, by Newton's method on the
/// Legendre polynomial `P_m` from Chebyshev-like initial guesses (accurate to rounding for the
/// small `m` used here).
pub(crate) fn gauss_legendre(m: usize) -> (Vec<f64>, Vec<f64>) {
    let mut nodes = Vec::with_capacity(m);
    let mut weights = Vec::with_capacity(m);
    for i in 0..m {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (m as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (p, d) = legendre(m, x);
            dp = d;
            let dx = p / d;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let (_, d) = legendre(m, x);
        if d.is_finite() {
            dp = d;
        }
        nodes.push(0.5 * (1.0 - x));
        weights.push(1.0 / ((1.0 - x * x) * dp * dp));
    }
    (nodes, weights)
}

/// `P_m(x)` and `P_m'(x)` by the three-term recurrence.
fn legendre(m: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=m {
        let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
        p0 = p1;
        p1 = p2;
    }
    let d = m as f64 * (x * p1 - p0) / (x * x - 1.0);
    (p1, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_degree_2m_minus_1() {
        for m in 3..=5 {
            let (x, w) = gauss_legendre(m);
            for d in 0..2 * m {
                let q: f64 = x.iter().zip(&w).map(|(x, w)| w * x.powi(d as i32)).sum();
                assert!(
                    (q - 1.0 / (d as f64 + 1.0)).abs() < 1e-15,
                    "m {m} d {d}: {q}"
                );
            }
            assert!(x.windows(2).all(|p| p[0] < p[1]));
        }
    }
}
