//! The shared tail of every finder: check the problem, merge duplicates, count, certify.
//!
//! A finder locates candidate roots its own way, verifies each ([`crate::roots::verify`], which
//! Newton's method [`crate::roots::newton`] does for it) and hands them to [`certify`]: duplicates are
//! merged, the roots in the region counted by the argument principle, an edge that a root's
//! error disc crosses moved outward past it, and the result is certified only when the count
//! equals the sum of the multiplicities. [`Certified::into_result`] turns that into the
//! [`RootsResult`] every finder returns, so that an outside finder cannot get the tail wrong:
//!
//! ```
//! use spectral::roots::{certify, newton::newton, ArgumentOptions, NewtonOptions, Stats};
//! use spectral::{Complex64, Problem, QuasiPolynomial, Region};
//!
//! // s + e^{-s}: its two rightmost roots from two guesses, certified on a rectangle.
//! let q = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap();
//! let problem = Problem::from_quasi_polynomial(q);
//! let region = Region::new(-1.0, 1.0, 0.0, 5.0).unwrap();
//! let started = std::time::Instant::now();
//! let h = problem.characteristic();
//! let roots = newton(h, Complex64::new(-0.3, 1.3), &NewtonOptions::default()).roots;
//! let result = certify(h, &region, roots, &ArgumentOptions::default())
//!     .into_result("two-guesses", &problem, &region, Stats::default(), Vec::new(), started);
//! assert!(result.certified);
//! assert_eq!(result.roots.len(), 1);
//! assert!((result.roots[0].value - Complex64::new(-0.318131505, 1.337235701)).norm() < 1e-8);
//! ```

use super::argument::{count_roots, ArgumentOptions, CountError};
use crate::characteristic::Characteristic;
use crate::error::SpectralError;
use crate::quasi_polynomial::DelayType;
use crate::roots::problem::Problem;
use crate::roots::vocabulary::{Region, Root, RootsResult, Stats, StopReason};

/// Checks that the problem can be handled by a finder over a region at all (not advanced).
///
/// # Errors
/// [`SpectralError::NotApplicable`] for an advanced problem.
pub fn check_problem(problem: &Problem, method: &str) -> Result<(), SpectralError> {
    if problem.delay_type() == DelayType::Advanced {
        return Err(SpectralError::NotApplicable {
            method: method.into(),
            reason: "the quasi-polynomial is of advanced type (a delayed term has a higher power \
                     of s than the principal term): every right half-plane holds infinitely \
                     many roots"
                .into(),
        });
    }
    Ok(())
}

/// Sorts roots by decreasing real part, then increasing imaginary part.
pub fn sort_roots(roots: &mut [Root]) {
    roots.sort_by(|a, b| {
        b.value
            .re
            .total_cmp(&a.value.re)
            .then(a.value.im.total_cmp(&b.value.im))
    });
}

/// Merges duplicates: two roots whose distance is within four times the sum of their error
/// bounds (or `64 eps (1 + |s|)`) are one. A cluster absorbs the simple roots inside its disc;
/// of two simple roots the smaller residual is kept.
pub fn dedup_roots(mut roots: Vec<Root>) -> Vec<Root> {
    // Clusters first, so that they absorb their members.
    roots.sort_by(|a, b| {
        b.multiplicity
            .cmp(&a.multiplicity)
            .then(b.value.re.total_cmp(&a.value.re))
            .then(a.value.im.total_cmp(&b.value.im))
    });
    let mut out: Vec<Root> = Vec::with_capacity(roots.len());
    for r in roots {
        let same = |e: &Root| {
            let d = (e.value - r.value).norm();
            let floor = 64.0 * f64::EPSILON * (1.0 + r.value.norm());
            if e.multiplicity > 1 || r.multiplicity > 1 {
                d <= e.error.max(r.error) + floor
            } else {
                d <= 4.0 * (e.error + r.error) + floor
            }
        };
        if let Some(existing) = out.iter_mut().find(|e| same(e)) {
            let better = r.error < existing.error
                || (r.error == existing.error && r.residual < existing.residual);
            if existing.multiplicity == r.multiplicity && better {
                *existing = r;
            }
        } else {
            out.push(r);
        }
    }
    sort_roots(&mut out);
    out
}

/// What [`certify`] returns: the roots in the counted region, its count, the verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct Certified {
    /// The roots (deduplicated) in `counted_region`.
    pub roots: Vec<Root>,
    /// The argument-principle count of `counted_region` (`None` when it failed).
    pub count: Option<usize>,
    /// The region counted (edges moved off roots or past error discs).
    pub counted_region: Region,
    /// True only when `count` equals the sum of the multiplicities of `roots` and no root's
    /// error disc crosses the boundary.
    pub certified: bool,
    /// Notes on edges moved and on failures.
    pub notes: Vec<String>,
    /// Evaluations spent counting.
    pub evaluations: u64,
}

impl Certified {
    /// The result a finder returns: `stats` and `notes` (the finder's own) with the counting's
    /// evaluations and notes added, the wall time since `started`, and the problem's chain
    /// bound.
    pub fn into_result(
        self,
        method: &str,
        problem: &Problem,
        region: &Region,
        mut stats: Stats,
        mut notes: Vec<String>,
        started: std::time::Instant,
    ) -> RootsResult {
        let stop_reason = self.stop_reason();
        stats.evaluations += self.evaluations;
        notes.extend(self.notes);
        stats.wall_time_s = started.elapsed().as_secs_f64();
        RootsResult {
            method: method.into(),
            region: *region,
            counted_region: self.counted_region,
            roots: self.roots,
            count: self.count,
            certified: self.certified,
            stats,
            stop_reason,
            notes,
            chain_bound: problem.chain_bound().map(|c| c.0),
        }
    }

    /// Why a finder that stops with this assembly stopped: certified, no count, or a count the
    /// roots do not match.
    pub fn stop_reason(&self) -> StopReason {
        if self.certified {
            StopReason::Certified
        } else if self.count.is_none() {
            StopReason::CountFailed
        } else {
            StopReason::RefinementLimit
        }
    }
}

/// True when the error disc of `r` meets the boundary of `region` (the root is in the region,
/// but its disc reaches outside).
pub fn straddles(region: &Region, r: &Root) -> bool {
    let e = r.error;
    let v = r.value;
    v.re - e < region.re_min
        || v.re + e > region.re_max
        || v.im - e < region.im_min
        || v.im + e > region.im_max
}

/// Counts the roots of `q` in `region` and compares with `roots` (verified roots, from any
/// finder), which are deduplicated and filtered to the counted region (module docs).
pub fn certify(
    q: &dyn Characteristic,
    region: &Region,
    roots: Vec<Root>,
    options: &ArgumentOptions,
) -> Certified {
    let roots = dedup_roots(roots);
    let mut target = *region;
    let mut notes = Vec::new();
    let mut evaluations = 0;
    let mut attempt = 0;
    loop {
        let c = match count_roots(q, &target, options) {
            Ok(c) => c,
            Err(e) => return count_failed(region, roots, e, notes, evaluations),
        };
        evaluations += c.evaluations;
        let tol = 1e-12 * (1.0 + c.region.size());
        let kept: Vec<Root> = roots
            .iter()
            .copied()
            .filter(|r| c.region.contains_with_tolerance(r.value, tol))
            .collect();
        let sum: usize = kept.iter().map(|r| r.multiplicity).sum();
        notes.extend(c.notes);
        // A root whose error disc crosses the boundary may lie on either side of it: the count
        // cannot confirm the list then. Move those edges outward past the discs and count again.
        let straddling: Vec<Root> = kept
            .iter()
            .copied()
            .filter(|r| straddles(&c.region, r))
            .collect();
        if straddling.is_empty() || attempt == 3 {
            if !straddling.is_empty() {
                notes.push(format!(
                    "{} roots lie within their error bound of the boundary of {}: not certified",
                    straddling.len(),
                    c.region
                ));
            }
            return Certified {
                certified: sum == c.count && straddling.is_empty(),
                roots: kept,
                count: Some(c.count),
                counted_region: c.region,
                notes,
                evaluations,
            };
        }
        let margin = 1e-3 * c.region.size();
        let mut grown = c.region;
        for r in &straddling {
            grown.re_min = grown.re_min.min(r.value.re - r.error - margin);
            grown.re_max = grown.re_max.max(r.value.re + r.error + margin);
            grown.im_min = grown.im_min.min(r.value.im - r.error - margin);
            grown.im_max = grown.im_max.max(r.value.im + r.error + margin);
        }
        notes.push(format!(
            "{} root clusters reach across the boundary of {}: counting {grown} instead",
            straddling.len(),
            c.region
        ));
        target = grown;
        attempt += 1;
    }
}

/// The result when no count was possible.
fn count_failed(
    region: &Region,
    roots: Vec<Root>,
    e: CountError,
    mut notes: Vec<String>,
    evaluations: u64,
) -> Certified {
    notes.push(format!("argument principle failed: {e}"));
    let kept: Vec<Root> = roots
        .into_iter()
        .filter(|r| region.contains(r.value))
        .collect();
    Certified {
        roots: kept,
        count: None,
        counted_region: *region,
        certified: false,
        notes,
        evaluations,
    }
}
