//! The stability margin of a parameter: the largest interval around its nominal value on which
//! a problem stays stable, within a search range (the "delay margin" or "gain margin" of
//! control; Michiels & Niculescu, *Stability and Stabilization of Time-Delay Systems*, SIAM
//! 2007, ch. 4; TDS-CONTROL's margins).
//!
//! Two sweeps ([`super::sweep`]) share the nominal value as an end point, `[min, value]` and
//! `[value, max]`, so the nominal value is a grid point of both. The margin is the stable
//! interval of each that touches the nominal value: its far end is a refined, doubly confirmed
//! crossing (Brent to [`SweepOptions::end_tolerance`] on the certified abscissa, then both
//! root-finding methods certified negative inside and positive outside at
//! [`SweepOptions::confirm_offset`]), the end of the search range, or an uncertified point. The
//! crossing frequency and direction at each crossing end are those of the sweep.
//!
//! What the grid cannot see: an unstable window narrower than the grid spacing between two
//! certified stable grid points (the abscissa rising above 0 and falling back between them).
//! The result states the spacing; more `points` narrow it.

use super::sweep::{sweep, Crossing, End, EndKind, Family, SweepOptions};
use crate::error::Error;

/// Why a margin could not be computed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum MarginError {
    /// The search range is empty or not finite (bad input).
    #[error("the range [{min}, {max}] is empty or not finite")]
    Range {
        /// Its lower end.
        min: f64,
        /// Its upper end.
        max: f64,
    },
    /// The nominal value lies outside the search range (bad input).
    #[error("the nominal value {value} is not in the range [{min}, {max}]")]
    ValueOutside {
        /// The nominal value.
        value: f64,
        /// The range's lower end.
        min: f64,
        /// Its upper end.
        max: f64,
    },
    /// A sweep failed.
    #[error(transparent)]
    Study(#[from] Error),
}

/// The margin of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Margin {
    /// The nominal value.
    pub value: f64,
    /// The certified abscissa at the nominal value (`None` where the family has no member).
    pub abscissa: Option<f64>,
    /// Its verdict: `Some(true)` stable (only then are the ends below meaningful).
    pub stable: Option<bool>,
    /// The lower end of the stable interval around the nominal value.
    pub lo: Option<End>,
    /// The upper end.
    pub hi: Option<End>,
    /// The crossings at the two ends (those that are crossings).
    pub crossings: Vec<Crossing>,
    /// The largest grid spacing of the two sweeps.
    pub spacing: f64,
}

impl Margin {
    /// `[lo, hi]`, when the nominal value is stable.
    pub fn interval(&self) -> Option<[f64; 2]> {
        Some([self.lo.as_ref()?.value, self.hi.as_ref()?.value])
    }
}

/// The margin of `family` around `value` within `[min, max]`, with `points` grid points over
/// the whole range (module docs).
///
/// # Errors
/// A bad range or `value` outside it ([`MarginError`]); as [`sweep`].
pub fn margin(
    family: &dyn Family,
    value: f64,
    (min, max): (f64, f64),
    points: usize,
    options: &SweepOptions,
) -> Result<Margin, MarginError> {
    if !(min.is_finite() && max.is_finite() && min < max) {
        return Err(MarginError::Range { min, max });
    }
    if !(min..=max).contains(&value) {
        return Err(MarginError::ValueOutside { value, min, max });
    }
    let share = |a: f64, b: f64| {
        let n = (points as f64 * (b - a) / (max - min)).round() as usize;
        n.max(3)
    };
    let below = (value > min).then(|| {
        let n = share(min, value);
        sweep(family, min, value, n, options).map(|s| (s, (value - min) / (n - 1) as f64))
    });
    let above = (value < max).then(|| {
        let n = share(value, max);
        sweep(family, value, max, n, options).map(|s| (s, (max - value) / (n - 1) as f64))
    });
    let below = below.transpose()?;
    let above = above.transpose()?;
    let nominal = above
        .as_ref()
        .and_then(|(s, _)| s.points.first())
        .or_else(|| below.as_ref().and_then(|(s, _)| s.points.last()));
    let (abscissa, stable) = nominal.map_or((None, None), |p| (p.abscissa, p.stable));
    let spacing = below
        .iter()
        .chain(above.iter())
        .map(|(_, h)| *h)
        .fold(0.0, f64::max);
    let mut out = Margin {
        value,
        abscissa,
        stable,
        lo: None,
        hi: None,
        crossings: Vec::new(),
        spacing,
    };
    if stable != Some(true) {
        return Ok(out);
    }
    let range_end = |v: f64| End {
        value: v,
        kind: EndKind::RangeEnd,
        bracket: (v, v),
        crossing_root: None,
        checks: Vec::new(),
        confirmed: false,
        jump: None,
        brent_evaluations: 0,
    };
    out.lo = Some(match &below {
        None => range_end(min),
        Some((s, _)) => match s.stable_intervals.last() {
            Some(iv) if iv.hi.value == value => {
                out.crossings.extend(
                    s.crossings
                        .iter()
                        .filter(|c| c.value == iv.lo.value)
                        .copied(),
                );
                iv.lo.clone()
            }
            // The nominal point is stable, but its neighbour below is not certified stable:
            // the interval ends at the nominal point.
            _ => End {
                kind: EndKind::Uncertified,
                ..range_end(value)
            },
        },
    });
    out.hi = Some(match &above {
        None => range_end(max),
        Some((s, _)) => match s.stable_intervals.first() {
            Some(iv) if iv.lo.value == value => {
                out.crossings.extend(
                    s.crossings
                        .iter()
                        .filter(|c| c.value == iv.hi.value)
                        .copied(),
                );
                iv.hi.clone()
            }
            _ => End {
                kind: EndKind::Uncertified,
                ..range_end(value)
            },
        },
    });
    Ok(out)
}
