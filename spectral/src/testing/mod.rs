//! A public gallery of problems with known roots, and a harness that checks any
//! [`RootFinder`] against it (feature `testing`).
//!
//! Every problem's roots are known independently of the finders: from the Lambert W function
//! (`s - a - b e^{-s tau} = 0` has the roots `a + W_k(b tau e^{-a tau}) / tau`, Corless et al.,
//! *Adv. Comput. Math.* 5 (1996) 329-359), from a factorised quasi-polynomial, or from a
//! block-triangular system whose determinant is the product of its diagonal blocks'. The
//! harness ([`check_root_finder`], [`evaluate_root_finder`]) runs a finder on each, and a
//! finder passes when its result is certified, holds exactly the known roots (with
//! multiplicity), and every error disc it reports holds the root it stands for: the promise of
//! a certified result (docs/accuracy.md, "What certified means"). A finder that declines a
//! problem with [`SpectralError::NotApplicable`] (spectral collocation on a neutral problem) is
//! reported as such, not failed.
//!
//! ```
//! use spectral::roots::Qpmr;
//! use spectral::testing::check_root_finder;
//!
//! let report = check_root_finder(&Qpmr::default());
//! assert!(report.passed());
//! println!("{report}");
//! ```
//!
//! Large sparse problems: [`torsional_chain`] (a chain of inertias carrying the extended
//! delayed resonator, any size), [`passive_chain`] with its closed-form spectrum
//! ([`passive_chain_roots`]), and [`planted_sparse_system`] (random sparse systems whose
//! rightmost pair is known by the Lambert W function), [`modal_system`] (many damped modes with
//! delayed feedback, each mode's roots known from its own quasi-polynomial).

mod chain;
mod modal;
mod planted;
mod planted_dense;

pub use chain::{
    passive_chain, passive_chain_eigenvalues, passive_chain_roots, torsional_chain, ChainParameters,
};
pub use modal::{modal_system, ModalParameters, ModalSystem};
pub use planted::{planted_sparse_system, SplitMix64, PLANTED_DELAYS, PLANTED_MARGIN};
pub use planted_dense::{
    planted_dense_system, planted_dense_system_coupled, PlantedDense, PLANTED_DENSE_MARGIN,
};

use std::fmt;

use nalgebra::DMatrix;
use num_complex::Complex64;

use crate::error::SpectralError;
use crate::lambert_w::lambert_w;
use crate::linear_system::{DelayedTerm, LinearDelaySystem};
use crate::quasi_polynomial::QuasiPolynomial;
use crate::roots::{Problem, Region, RootFinder};

/// One problem of the gallery.
#[derive(Debug, Clone)]
pub struct GalleryProblem {
    /// A short name.
    pub name: &'static str,
    /// The problem.
    pub problem: Problem,
    /// The region searched.
    pub region: Region,
    /// The roots in `region`, each repeated by its multiplicity.
    pub roots: Vec<Complex64>,
    /// How far a known root may be from the exact root of the problem in floating point (a
    /// double root of exact data splits by about `sqrt(eps)` once the data are rounded).
    pub tolerance: f64,
    /// How the roots are known.
    pub source: &'static str,
}

/// The roots of `s - a - b e^{-s tau}` on the branches `-branches..=branches`.
pub fn lambert_roots(a: f64, b: f64, tau: f64, branches: i64) -> Vec<Complex64> {
    let z = Complex64::new(b * tau * (-a * tau).exp(), 0.0);
    (-branches..=branches)
        .map(|k| a + lambert_w(k, z) / tau)
        .collect()
}

fn in_region(region: &Region, roots: impl IntoIterator<Item = Complex64>) -> Vec<Complex64> {
    let mut v: Vec<Complex64> = roots
        .into_iter()
        .filter(|s| region.contains_with_tolerance(*s, 1e-12))
        .map(|s| {
            if s.im.abs() < 1e-14 {
                Complex64::new(s.re, 0.0)
            } else {
                s
            }
        })
        .collect();
    v.sort_by(|x, y| y.re.total_cmp(&x.re).then(x.im.total_cmp(&y.im)));
    v
}

fn scalar(a: f64, b: f64, tau: f64) -> QuasiPolynomial {
    QuasiPolynomial::new(vec![0.0, tau], vec![vec![-a, 1.0], vec![-b]]).expect("valid")
}

/// A block-triangular system: the diagonal holds the scalar equations
/// `x_i' = a_i x_i + b_i x_i(t - tau_i)` and the strict upper triangle couples them (which
/// changes no root), so that `det M(s)` is the product of the scalar factors.
fn triangular(blocks: &[(f64, f64, f64)]) -> LinearDelaySystem {
    let n = blocks.len();
    let mut delays: Vec<f64> = blocks.iter().map(|b| b.2).collect();
    delays.sort_by(f64::total_cmp);
    delays.dedup();
    let a0 = DMatrix::from_fn(n, n, |i, j| match i.cmp(&j) {
        std::cmp::Ordering::Equal => blocks[i].0,
        std::cmp::Ordering::Less => 0.3 + 0.1 * (i + 2 * j) as f64,
        std::cmp::Ordering::Greater => 0.0,
    });
    let delayed = delays
        .iter()
        .map(|&tau| DelayedTerm {
            tau,
            matrix: DMatrix::from_fn(n, n, |i, j| {
                if i == j && blocks[i].2 == tau {
                    blocks[i].1
                } else if i < j {
                    -0.2 + 0.05 * (i + j) as f64
                } else {
                    0.0
                }
            }),
        })
        .collect();
    LinearDelaySystem::new(a0, delayed).expect("valid")
}

/// The gallery: scalar retarded equations (Lambert W), a double root, a neutral equation with
/// a factorised characteristic function, and block-triangular systems, one small enough to
/// expand and one evaluated by LU.
pub fn gallery() -> Vec<GalleryProblem> {
    let mut g = Vec::new();

    let region = Region::new(-4.0, 1.0, 0.0, 30.0).expect("valid");
    g.push(GalleryProblem {
        name: "s + e^{-s}",
        problem: Problem::from_quasi_polynomial(scalar(0.0, -1.0, 1.0)),
        roots: in_region(&region, lambert_roots(0.0, -1.0, 1.0, 8)),
        region,
        tolerance: 1e-12,
        source: "Lambert W: s = W_k(-1)",
    });

    let region = Region::new(-3.0, 1.0, 0.0, 20.0).expect("valid");
    g.push(GalleryProblem {
        name: "s + 1 - 0.5 e^{-2 s}",
        problem: Problem::from_quasi_polynomial(scalar(-1.0, 0.5, 2.0)),
        roots: in_region(&region, lambert_roots(-1.0, 0.5, 2.0, 10)),
        region,
        tolerance: 1e-12,
        source: "Lambert W: s = -1 + W_k(e^2) / 2 (a real rightmost root)",
    });

    // s + e^{-1} e^{-s}: b tau e^{-a tau} = -1/e, the branch point: a double root at s = -1.
    let region = Region::new(-3.0, 0.5, 0.0, 25.0).expect("valid");
    let mut roots = vec![Complex64::new(-1.0, 0.0), Complex64::new(-1.0, 0.0)];
    roots.extend(
        in_region(&region, lambert_roots(0.0, -(-1.0f64).exp(), 1.0, 6))
            .into_iter()
            .filter(|s| s.im.abs() > 0.5),
    );
    g.push(GalleryProblem {
        name: "s + e^{-1-s} (double root)",
        problem: Problem::from_quasi_polynomial(scalar(0.0, -(-1.0f64).exp(), 1.0)),
        roots,
        region,
        tolerance: 1e-7,
        source: "Lambert W at its branch point -1/e: W = -1 twice; the other branches",
    });

    // (s + 1)(1 + 0.5 e^{-s}) = s + 1 + 0.5 s e^{-s} + 0.5 e^{-s}: neutral, roots -1 and the
    // chain ln 0.5 + i (2k + 1) pi.
    let region = Region::new(-2.0, 1.0, 0.0, 12.0).expect("valid");
    let q =
        QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![1.0, 1.0], vec![0.5, 0.5]]).expect("valid");
    let mut roots = vec![Complex64::new(-1.0, 0.0)];
    roots.extend(
        (0..2).map(|k| Complex64::new(0.5f64.ln(), (2 * k + 1) as f64 * std::f64::consts::PI)),
    );
    g.push(GalleryProblem {
        name: "(s + 1)(1 + 0.5 e^{-s}) (neutral)",
        problem: Problem::from_quasi_polynomial(q),
        roots: in_region(&region, roots),
        region,
        tolerance: 1e-12,
        source: "factorised: s = -1 and e^{-s} = -2",
    });

    // Block-triangular systems: the union of the diagonal's Lambert W roots.
    let blocks = [(-0.5, -0.8, 1.0), (-1.0, 0.4, 0.5), (-0.2, -0.3, 1.0)];
    let region = Region::new(-3.0, 0.5, 0.0, 12.0).expect("valid");
    let expected: Vec<Complex64> = blocks
        .iter()
        .flat_map(|&(a, b, tau)| lambert_roots(a, b, tau, 8))
        .collect();
    g.push(GalleryProblem {
        name: "triangular 3 x 3 system, two delays (expansion)",
        problem: Problem::from_system(triangular(&blocks)),
        roots: in_region(&region, expected.clone()),
        region,
        tolerance: 1e-12,
        source: "det M = product of the diagonal's scalar factors; Lambert W",
    });
    g.push(GalleryProblem {
        name: "triangular 3 x 3 system, two delays (LU)",
        problem: Problem::from_system_determinant(triangular(&blocks)),
        roots: in_region(&region, expected),
        region,
        tolerance: 1e-12,
        source: "as above, det M(s) evaluated by LU instead of expanded",
    });
    g
}

/// How one finder did on one gallery problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The problem's name.
    pub problem: &'static str,
    /// `None` when the finder passed or declined; what went wrong otherwise.
    pub failure: Option<String>,
    /// The finder declined the problem ([`SpectralError::NotApplicable`]).
    pub not_applicable: bool,
    /// The largest distance from a known root to the root reported for it.
    pub max_error: f64,
    /// Wall time of the call, in seconds.
    pub wall_time_s: f64,
}

/// The outcomes of one finder on the whole gallery.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The finder's name.
    pub finder: String,
    /// One row per gallery problem.
    pub outcomes: Vec<Outcome>,
}

impl Report {
    /// True when no problem failed (declined ones do not fail).
    pub fn passed(&self) -> bool {
        self.outcomes.iter().all(|o| o.failure.is_none())
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}:", self.finder)?;
        for o in &self.outcomes {
            let status = match (&o.failure, o.not_applicable) {
                (Some(why), _) => format!("FAILED: {why}"),
                (None, true) => "not applicable".to_string(),
                (None, false) => format!("ok, max error {:.2e}", o.max_error),
            };
            writeln!(f, "  {:<48} {:>8.3} s  {status}", o.problem, o.wall_time_s)?;
        }
        Ok(())
    }
}

/// Runs `finder` on every gallery problem and judges each result (module docs).
pub fn evaluate_root_finder(finder: &dyn RootFinder) -> Report {
    let outcomes = gallery()
        .iter()
        .map(|g| {
            let start = std::time::Instant::now();
            let result = finder.find(&g.problem, &g.region);
            let wall_time_s = start.elapsed().as_secs_f64();
            let mut outcome = Outcome {
                problem: g.name,
                failure: None,
                not_applicable: false,
                max_error: 0.0,
                wall_time_s,
            };
            match result {
                Err(SpectralError::NotApplicable { .. }) => outcome.not_applicable = true,
                Err(e) => outcome.failure = Some(format!("error: {e}")),
                Ok(r) => match judge(g, &r.roots, r.certified, r.count) {
                    Ok(e) => outcome.max_error = e,
                    Err(why) => outcome.failure = Some(why),
                },
            }
            outcome
        })
        .collect();
    Report {
        finder: finder.name().to_string(),
        outcomes,
    }
}

/// As [`evaluate_root_finder`], panicking with the report when a problem fails.
///
/// # Panics
/// When the finder fails on a gallery problem.
pub fn check_root_finder(finder: &dyn RootFinder) -> Report {
    let report = evaluate_root_finder(finder);
    assert!(report.passed(), "{report}");
    report
}

/// Matches the reported roots with the known ones: certified, the same total multiplicity, and
/// each known root inside the error disc of a reported root (a cluster of multiplicity `m`
/// holding `m` of them). Returns the largest distance from a known root to its reported root.
fn judge(
    g: &GalleryProblem,
    roots: &[crate::roots::Root],
    certified: bool,
    count: Option<usize>,
) -> Result<f64, String> {
    if !certified {
        return Err(format!(
            "not certified (count {count:?}, {} roots)",
            roots.len()
        ));
    }
    let total: usize = roots.iter().map(|r| r.multiplicity).sum();
    if total != g.roots.len() {
        return Err(format!(
            "{total} roots with multiplicity, {} known",
            g.roots.len()
        ));
    }
    let mut capacity: Vec<usize> = roots.iter().map(|r| r.multiplicity).collect();
    let mut max_error: f64 = 0.0;
    for known in &g.roots {
        let slack = g.tolerance * (1.0 + known.norm());
        let holder = roots
            .iter()
            .enumerate()
            .filter(|(i, r)| capacity[*i] > 0 && (r.value - known).norm() <= r.error + slack)
            .min_by(|a, b| {
                (a.1.value - known)
                    .norm()
                    .total_cmp(&(b.1.value - known).norm())
            });
        match holder {
            Some((i, r)) => {
                capacity[i] -= 1;
                max_error = max_error.max((r.value - known).norm());
            }
            None => {
                let nearest = roots
                    .iter()
                    .map(|r| (r.value - known).norm())
                    .fold(f64::INFINITY, f64::min);
                return Err(format!(
                    "the known root {known} is in no reported error disc (nearest root at {nearest:.2e})"
                ));
            }
        }
    }
    Ok(max_error)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gallery's known roots are roots: the residual of each is at rounding level.
    #[test]
    fn known_roots_are_roots() {
        for g in gallery() {
            let h = g.problem.characteristic();
            assert!(!g.roots.is_empty(), "{}", g.name);
            for s in &g.roots {
                let r = h.eval(*s).norm() / h.scale(*s);
                assert!(r < 1e-12, "{}: residual {r:e} at {s}", g.name);
            }
        }
    }
}
