//! Spectral abscissa (the real part of the rightmost characteristic root) by two independent
//! methods, each certified by the argument principle.
//!
//! - [`AbscissaMethod::Spectral`]: `spectral::roots::rightmost`: candidates from a small
//!   Chebyshev collocation of the infinitesimal generator (or from guesses), polished by Newton;
//!   certified when the argument-principle count in `[c, R(c)] x [0, R(c)]` equals the roots
//!   found there, where `R(c)` bounds `|s|` for every root with `Re s >= c`.
//! - [`AbscissaMethod::Qpmr`]: QPmR on the same kind of rectangle, with no collocation: start at
//!   `c = 0` and move `c` left until the rectangle holds a root; QPmR's own argument-principle
//!   check certifies the roots it returns.
//!
//! The two share only the quasi-polynomial and the modulus bound, so their agreement confirms a
//! result (the stable-interval ends of a sweep are checked that way).

use num_complex::Complex64;
use spectral::roots::rightmost::{rightmost_with_guesses, root_modulus_bound, RightmostOptions};
use spectral::roots::{Problem, Qpmr, Region, Root, RootFinder};
use spectral::SpectralError;

/// Which method computes the abscissa.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AbscissaMethod {
    /// Collocation candidates + Newton + argument principle (fast; the default).
    Spectral,
    /// QPmR on a bounded right half-plane rectangle.
    Qpmr,
}

impl std::str::FromStr for AbscissaMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" | "spectral" | "newton" => Ok(AbscissaMethod::Spectral),
            "qpmr" => Ok(AbscissaMethod::Qpmr),
            other => Err(format!(
                "unknown method `{other}` (expected auto, spectral, newton or qpmr)"
            )),
        }
    }
}

/// A spectral abscissa with its certificate.
#[derive(Debug, Clone)]
pub struct Abscissa {
    /// `max Re s` over the roots.
    pub abscissa: f64,
    /// The rightmost root (upper half-plane member of a conjugate pair).
    pub rightmost: Root,
    /// True when an argument-principle count confirmed that no root lies further right.
    pub certified: bool,
    /// `Some(abscissa < 0)` when certified, `None` when unknown.
    pub stable: Option<bool>,
    /// Roots located on the way (for warm starts of a sweep).
    pub located: Vec<Root>,
    /// Characteristic-function evaluations.
    pub evaluations: u64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// What happened, for the record.
    pub notes: Vec<String>,
}

/// The certified spectral abscissa of a retarded problem.
///
/// # Errors
/// A neutral or advanced problem, or a failure of the underlying finder.
pub fn abscissa(problem: &Problem, method: AbscissaMethod) -> Result<Abscissa, SpectralError> {
    abscissa_with_guesses(problem, method, &[])
}

/// As [`abscissa`], starting the spectral method from `guesses` (e.g. the previous point of a
/// sweep); QPmR ignores them.
///
/// # Errors
/// As [`abscissa`].
pub fn abscissa_with_guesses(
    problem: &Problem,
    method: AbscissaMethod,
    guesses: &[Complex64],
) -> Result<Abscissa, SpectralError> {
    match method {
        AbscissaMethod::Spectral => {
            let r = rightmost_with_guesses(problem, guesses, &RightmostOptions::default())?;
            Ok(Abscissa {
                abscissa: r.abscissa,
                rightmost: r.rightmost,
                certified: r.certified,
                stable: r.stable,
                located: r.located,
                evaluations: r.stats.evaluations,
                wall_time_s: r.stats.wall_time_s,
                notes: r.notes,
            })
        }
        AbscissaMethod::Qpmr => qpmr_abscissa(problem),
    }
}

fn qpmr_abscissa(problem: &Problem) -> Result<Abscissa, SpectralError> {
    let start = std::time::Instant::now();
    if problem.delay_type() != spectral::DelayType::Retarded {
        return Err(SpectralError::NotApplicable {
            method: "qpmr abscissa".into(),
            reason: format!("the problem is {}, not retarded", problem.delay_type()),
        });
    }
    if problem.quasi_polynomial().degree() == 0 {
        return Err(SpectralError::NotApplicable {
            method: "qpmr abscissa".into(),
            reason: "a degree-0 retarded quasi-polynomial has no roots".into(),
        });
    }
    let finder = Qpmr::default();
    let mut notes = Vec::new();
    let mut evaluations = 0;
    let mut c = 0.0f64;
    let mut all_certified = true;
    for _ in 0..60 {
        let r = root_modulus_bound(problem, c);
        let top = r * (1.0 + 1e-6) + 1e-6;
        let region = Region::new(c, top.max(c + 1e-3), 0.0, top.max(1e-3))?;
        let res = finder.find(problem, &region)?;
        evaluations += res.stats.evaluations;
        all_certified &= res.certified;
        notes.push(format!(
            "qpmr on {region}: {} roots, count {:?}, {}",
            res.roots.len(),
            res.count,
            res.stop_reason
        ));
        if let Some(best) = res
            .roots
            .iter()
            .copied()
            .max_by(|a, b| a.value.re.total_cmp(&b.value.re))
        {
            return Ok(Abscissa {
                abscissa: best.value.re,
                rightmost: best,
                certified: all_certified,
                stable: all_certified.then_some(best.value.re < 0.0),
                located: res.roots,
                evaluations,
                wall_time_s: start.elapsed().as_secs_f64(),
                notes,
            });
        }
        c -= c.abs().max(1.0);
    }
    Err(SpectralError::NotApplicable {
        method: "qpmr abscissa".into(),
        reason: format!("no root found with Re s >= {c}"),
    })
}
