//! Spectral abscissa (the real part of the rightmost characteristic root) by two independent
//! methods, each certified by the argument principle.
//!
//! Both run `spectral::roots::rightmost`, which certifies a set of candidate roots by the
//! argument-principle count in `[c, R(c)] x [-R(c), R(c)]`, where `R(c)` bounds `|s|` for every
//! root with `Re s >= c`, and decides the verdict from the abscissa and its error bound. They
//! differ in where the candidates come from:
//! - [`AbscissaMethod::Spectral`]: a small Chebyshev collocation of the infinitesimal generator
//!   (or the guesses), polished by Newton;
//! - [`AbscissaMethod::Qpmr`]: QPmR on rectangles `[c, R(c)] x [0, R(c)]`, `c` moving left from
//!   0 until one holds a root; no collocation.
//!
//! Their candidates are independent, so their agreement confirms a result (the stable-interval
//! ends of a sweep are checked that way); the verdict rule is the same for both, so they cannot
//! disagree on a verdict by rounding.

use num_complex::Complex64;
use spectral::roots::rightmost::{rightmost_with_guesses, CandidateSource, RightmostOptions};
use spectral::roots::{Problem, Region, Root};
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
            "auto" | "spectral" => Ok(AbscissaMethod::Spectral),
            "qpmr" => Ok(AbscissaMethod::Qpmr),
            other => Err(format!(
                "unknown method `{other}` (expected auto, spectral or qpmr)"
            )),
        }
    }
}

/// A spectral abscissa with its certificate (see `spectral::roots::rightmost`).
#[derive(Debug, Clone)]
pub struct Abscissa {
    /// `max Re s` over the roots (for a neutral problem, the strong spectral abscissa).
    pub abscissa: f64,
    /// The true abscissa lies within this distance of `abscissa`.
    pub abscissa_error: f64,
    /// The rightmost root (upper half-plane member of a conjugate pair); `None` for a neutral
    /// problem whose abscissa is its chain bound.
    pub rightmost: Option<Root>,
    /// True when an argument-principle count confirmed that no root lies further right.
    pub certified: bool,
    /// The verdict: `Some(true)` stable, `Some(false)` not, `None` undecided.
    pub stable: Option<bool>,
    /// Why `stable` is what it is.
    pub verdict: String,
    /// The rectangle `[c, R] x [-R, R]` whose count certifies the result.
    pub certification_region: Region,
    /// Its argument-principle count (conjugates included), when it could be computed.
    pub count: Option<usize>,
    /// A neutral problem's nominal chain bound `c_D` (a rigorous upper bound) and whether it is
    /// exact.
    pub chain_bound: Option<(f64, bool)>,
    /// A neutral problem's strong spectral abscissa and strong-stability verdict.
    pub strong: Option<spectral::roots::StrongAbscissa>,
    /// Roots located on the way (for warm starts of a sweep).
    pub located: Vec<Root>,
    /// Characteristic-function evaluations.
    pub evaluations: u64,
    /// Shift-and-invert Arnoldi runs (the large sparse path; 0 on the dense path).
    pub krylov_shifts: u64,
    /// Wall time (s).
    pub wall_time_s: f64,
    /// What happened, for the record.
    pub notes: Vec<String>,
}

/// The certified spectral abscissa of a retarded or neutral problem.
///
/// # Errors
/// An advanced problem, or a failure of the underlying finder.
pub fn abscissa(problem: &Problem, method: AbscissaMethod) -> Result<Abscissa, SpectralError> {
    abscissa_with_guesses(problem, method, &[])
}

/// As [`abscissa`], starting Newton from `guesses` (e.g. the previous point of a sweep).
///
/// # Errors
/// As [`abscissa`].
pub fn abscissa_with_guesses(
    problem: &Problem,
    method: AbscissaMethod,
    guesses: &[Complex64],
) -> Result<Abscissa, SpectralError> {
    let options = RightmostOptions {
        source: match method {
            AbscissaMethod::Spectral => CandidateSource::Collocation,
            AbscissaMethod::Qpmr => CandidateSource::Qpmr,
        },
        ..RightmostOptions::default()
    };
    let guesses = match method {
        AbscissaMethod::Spectral => guesses,
        AbscissaMethod::Qpmr => &[],
    };
    let r = rightmost_with_guesses(problem, guesses, &options)?;
    Ok(Abscissa {
        abscissa: r.abscissa,
        abscissa_error: r.abscissa_error,
        rightmost: r.rightmost,
        certified: r.certified,
        stable: r.stable,
        verdict: r.verdict,
        certification_region: r.certification_region,
        count: r.count,
        chain_bound: r.chain_bound,
        strong: r.strong,
        located: r.located,
        evaluations: r.stats.evaluations,
        krylov_shifts: r.stats.krylov_shifts,
        wall_time_s: r.stats.wall_time_s,
        notes: r.notes,
    })
}
