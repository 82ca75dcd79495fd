//! The argument principle on a rectangle.
//!
//! For `h` analytic on and inside a closed contour `C` with no zero on `C`, the number of zeros
//! inside, with multiplicity, is `N = (1 / 2 pi) Delta_C arg h` (Henrici, *Applied and
//! Computational Complex Analysis* vol. 1, Wiley 1974, sec. 4.10). The change of argument is
//! accumulated along the four edges of the rectangle, counter-clockwise, from samples of `h`:
//! the principal value of `arg(h(b) / h(a))` between neighbouring samples is the true change
//! when that change is below `pi` in modulus, so every interval whose increment exceeds
//! [`ArgumentOptions::max_phase_step`] (default `pi/4`) is bisected; so is every interval over
//! which `|h'/h| |ds| > 1` at either end (`h` changes by more than its own size), which a zero
//! within about one interval length of the edge causes — this is what keeps two close zeros
//! between two samples from being missed when the phase at the ends happens to agree. The initial samples are at
//! most `pi / (4 tau_max)` apart along vertical edges, where `e^{-s tau}` rotates, and at
//! most an eighth of the edge apart otherwise.
//!
//! # A root on or near an edge
//! Near a zero on the contour the phase jumps by up to `pi` over a vanishing length. When an
//! interval shrinks below `1e-9` of the contour size without meeting the phase criterion, or a
//! sample has `|h| < 1e-13 sum_j |p_j| |e^{-s tau_j}|`, that edge is moved outward by
//! `1e-5` of the region size (then 10 and 100 times more), and the count restarts; the moved
//! region is returned with a note. Moving outward keeps the closed-region meaning: a root
//! exactly on the edge (for instance a real root on `im_min = 0`) is counted.

use std::f64::consts::PI;

use num_complex::Complex64;

use crate::characteristic::Characteristic;
use crate::roots::vocabulary::Region;

/// Options of [`count_roots`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArgumentOptions {
    /// Largest phase change accepted between neighbouring samples (radians).
    pub max_phase_step: f64,
    /// Budget of evaluations of `h` for one count (all attempts).
    pub max_samples: usize,
    /// How many times an edge may be moved off a root.
    pub max_edge_moves: usize,
    /// First edge move, relative to the region size.
    pub edge_move: f64,
}

impl Default for ArgumentOptions {
    fn default() -> Self {
        Self {
            max_phase_step: PI / 4.0,
            max_samples: 2_000_000,
            max_edge_moves: 6,
            edge_move: 1e-5,
        }
    }
}

/// The result of [`count_roots`].
#[derive(Debug, Clone, PartialEq)]
pub struct RootCount {
    /// Number of roots with multiplicity.
    pub count: usize,
    /// The rectangle actually counted (edges may have moved off roots).
    pub region: Region,
    /// Evaluations of `h`.
    pub evaluations: u64,
    /// Notes on edges moved.
    pub notes: Vec<String>,
}

/// Why [`count_roots`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CountError {
    /// A root stays on an edge after every move allowed.
    #[error("a root stays on the {0} edge after every move allowed")]
    EdgeOnRoot(String),
    /// More samples than the budget.
    #[error("more than {0} samples needed")]
    SampleBudget(usize),
    /// The winding is not close to a non-negative integer.
    #[error("winding number {0} is not an integer")]
    NotInteger(f64),
}

const EDGE_NAMES: [&str; 4] = ["bottom", "right", "top", "left"];

enum EdgeOutcome {
    Phase(f64),
    NearRoot,
    Budget,
}

/// The number of roots of `q` in the closed rectangle `region`, by the argument principle (see
/// the module docs).
///
/// # Errors
/// [`CountError`] when a root cannot be moved off an edge, the sample budget is exceeded or the
/// winding is not an integer.
pub fn count_roots(
    q: &dyn Characteristic,
    region: &Region,
    options: &ArgumentOptions,
) -> Result<RootCount, CountError> {
    let r = *region;
    // Edges bottom, right, top, left; each offset moves its edge outward.
    let moved = |o: &[f64]| Region {
        re_min: r.re_min - o[3],
        re_max: r.re_max + o[1],
        im_min: r.im_min - o[0],
        im_max: r.im_max + o[2],
    };
    let w = wind(q, options, region.size(), &EDGE_NAMES, |o| {
        let m = moved(o);
        vec![
            Complex64::new(m.re_min, m.im_min),
            Complex64::new(m.re_max, m.im_min),
            Complex64::new(m.re_max, m.im_max),
            Complex64::new(m.re_min, m.im_max),
            Complex64::new(m.re_min, m.im_min),
        ]
    })?;
    let winding = w.phase / (2.0 * PI);
    let n = winding.round();
    if (winding - n).abs() > 0.05 || n < 0.0 {
        return Err(CountError::NotInteger(winding));
    }
    Ok(RootCount {
        count: n as usize,
        region: moved(&w.offsets),
        evaluations: w.evaluations,
        notes: w.notes,
    })
}

/// The number of roots of `q` (real coefficients) in the closed rectangle
/// `[re_min, re_max] x [-im_top, im_top]`, symmetric about the real axis, from the argument
/// along its upper half only.
///
/// With real coefficients `h(conj s) = conj h(s)`, so the change of argument along the lower
/// half of the boundary equals that along the upper half, the path
/// `re_max -> re_max + i im_top -> re_min + i im_top -> re_min`, whose ends are real, where `h`
/// is real: the count is that change divided by `pi`. No edge runs along the real axis, so real
/// roots need no edge moves; an end on a real root moves that edge outward, as in
/// [`count_roots`]. The returned region is the symmetric rectangle actually counted.
///
/// # Errors
/// As [`count_roots`].
pub fn count_roots_symmetric(
    q: &dyn Characteristic,
    re_min: f64,
    re_max: f64,
    im_top: f64,
    options: &ArgumentOptions,
) -> Result<RootCount, CountError> {
    count_roots_symmetric_with_poles(q, re_min, re_max, im_top, options, &|_| 0)
}

/// As [`count_roots_symmetric`] for a `q` that is meromorphic with known poles: the winding is
/// zeros minus poles (Henrici 1974, sec. 4.10), so the count of zeros is the winding plus
/// `poles_inside(region)` for the rectangle actually counted (which edge moves may have
/// enlarged). [`super::detrend::Detrended`] divides `h` by a polynomial with known zeros.
///
/// # Errors
/// As [`count_roots`]; [`CountError::NotInteger`] also when zeros minus poles plus the poles
/// inside is negative.
pub fn count_roots_symmetric_with_poles(
    q: &dyn Characteristic,
    re_min: f64,
    re_max: f64,
    im_top: f64,
    options: &ArgumentOptions,
    poles_inside: &dyn Fn(&Region) -> usize,
) -> Result<RootCount, CountError> {
    let size = (re_max - re_min).max(im_top);
    if !size.is_finite()
        || size.is_nan()
        || size <= 0.0
        || re_max.partial_cmp(&re_min) != Some(std::cmp::Ordering::Greater)
        || im_top.is_nan()
        || im_top <= 0.0
    {
        return Err(CountError::NotInteger(f64::NAN));
    }
    // Edges right, top, left; each offset moves its edge outward.
    let moved = |o: &[f64]| symmetric_moved(re_min, re_max, im_top, o);
    let w = wind(q, options, size, &["right", "top", "left"], |o| {
        symmetric_corners(&moved, o)
    })?;
    let region = moved(&w.offsets);
    let winding = w.phase / PI;
    let n = winding.round();
    let count = n + poles_inside(&region) as f64;
    if (winding - n).abs() > 0.05 || count < 0.0 {
        return Err(CountError::NotInteger(winding / 2.0));
    }
    Ok(RootCount {
        count: count as usize,
        region,
        evaluations: w.evaluations,
        notes: w.notes,
    })
}

/// The change of argument along a polyline, with its edges moved off roots.
struct Winding {
    /// Total change of argument (radians).
    phase: f64,
    /// How far each edge was moved outward.
    offsets: Vec<f64>,
    evaluations: u64,
    notes: Vec<String>,
}

/// The change of argument of `q` along the polyline `path(offsets)` (edge `e` joins points `e`
/// and `e + 1`; `names[e]` names it). When an edge passes on or near a root it is moved outward
/// (its offset grows by `edge_move * size`, ten times more every second move) and the whole path
/// is sampled again (module docs). Only outward: the counted region always contains the one
/// asked for, so a root between the old and the new edge is counted (and must be found), never
/// silently left out.
fn wind(
    q: &dyn Characteristic,
    options: &ArgumentOptions,
    size: f64,
    names: &[&str],
    path: impl Fn(&[f64]) -> Vec<Complex64>,
) -> Result<Winding, CountError> {
    let tau_max = q.max_delay();
    let mut offsets = vec![0.0; names.len()];
    let mut notes = Vec::new();
    let mut evaluations = 0u64;
    let mut moves = 0usize;
    'attempt: loop {
        let points = path(&offsets);
        let mut total = 0.0;
        for (e, w) in points.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            let step = initial_step(a, b, tau_max);
            let budget_left = options.max_samples.saturating_sub(evaluations as usize);
            match edge_phase(
                q,
                a,
                b,
                step,
                size * 1e-9,
                options,
                budget_left,
                &mut evaluations,
            ) {
                EdgeOutcome::Phase(p) => total += p,
                EdgeOutcome::Budget => return Err(CountError::SampleBudget(options.max_samples)),
                EdgeOutcome::NearRoot => {
                    if moves >= options.max_edge_moves {
                        return Err(CountError::EdgeOnRoot(names[e].into()));
                    }
                    let d = options.edge_move * size * 10f64.powi((moves / 2) as i32);
                    offsets[e] += d;
                    moves += 1;
                    notes.push(format!(
                        "edge moved: a root lies on or near the {} edge; moved it outward by {:.3e}",
                        names[e], d
                    ));
                    continue 'attempt;
                }
            }
        }
        return Ok(Winding {
            phase: total,
            offsets,
            evaluations,
            notes,
        });
    }
}

/// The spacing of the first pass along the edge from `a` to `b` (module docs): an eighth of
/// the edge, and at most `pi / (4 tau_max)` along a vertical edge, where `e^{-s tau}` rotates.
fn initial_step(a: Complex64, b: Complex64, tau_max: f64) -> f64 {
    let len = (b - a).norm();
    let step = len / 8.0;
    if a.re == b.re && tau_max > 0.0 {
        step.min(PI / (4.0 * tau_max))
    } else {
        step
    }
}

/// The point at parameter `t` of the edge from `a` along `dir`: the one expression both the
/// count and [`symmetric_first_pass`] use, so that their points agree to the bit.
fn edge_point(a: Complex64, dir: Complex64, t: f64) -> Complex64 {
    a + dir * t
}

/// The points of the first pass of [`count_roots_symmetric`] on `[re_min, re_max] x [-im_top,
/// im_top]` (before any edge move), edge by edge (right, top, left), each edge with both ends:
/// samples taken there beforehand (in parallel, or for a fit) are the ones the count needs
/// first. Empty when an edge's first pass would exceed `max_points`.
pub(crate) fn symmetric_first_pass(
    tau_max: f64,
    re_min: f64,
    re_max: f64,
    im_top: f64,
    max_points: usize,
) -> Vec<Vec<Complex64>> {
    let corners = symmetric_corners(
        &|o: &[f64]| symmetric_moved(re_min, re_max, im_top, o),
        &[0.0; 3],
    );
    let mut edges = Vec::new();
    for w in corners.windows(2) {
        let (a, b) = (w[0], w[1]);
        let first_pass = (b - a).norm() / initial_step(a, b, tau_max);
        if !first_pass.is_finite() || first_pass > max_points as f64 {
            return Vec::new();
        }
        let n0 = (first_pass.ceil() as usize).max(1);
        let dir = b - a;
        edges.push(
            (0..=n0)
                .map(|k| edge_point(a, dir, k as f64 / n0 as f64))
                .collect(),
        );
    }
    edges
}

/// The symmetric rectangle with its right, top and left edges moved outward by `o`.
fn symmetric_moved(re_min: f64, re_max: f64, im_top: f64, o: &[f64]) -> Region {
    Region {
        re_min: re_min - o[2],
        re_max: re_max + o[0],
        im_min: -(im_top + o[1]),
        im_max: im_top + o[1],
    }
}

/// The upper half of the boundary of `moved(o)`: right, top and left edges.
fn symmetric_corners(moved: &dyn Fn(&[f64]) -> Region, o: &[f64]) -> Vec<Complex64> {
    let m = moved(o);
    vec![
        Complex64::new(m.re_max, 0.0),
        Complex64::new(m.re_max, m.im_max),
        Complex64::new(m.re_min, m.im_max),
        Complex64::new(m.re_min, 0.0),
    ]
}

#[allow(clippy::too_many_arguments)]
fn edge_phase(
    q: &dyn Characteristic,
    a: Complex64,
    b: Complex64,
    step: f64,
    min_len: f64,
    options: &ArgumentOptions,
    budget: usize,
    evaluations: &mut u64,
) -> EdgeOutcome {
    let len = (b - a).norm();
    // The first pass alone must fit the sample budget (a zero or denormal step, or an edge of
    // astronomical length, would otherwise loop or exhaust memory).
    let first_pass = len / step;
    if step.is_nan() || step <= 0.0 || !first_pass.is_finite() || first_pass > budget as f64 {
        return EdgeOutcome::Budget;
    }
    let n0 = (first_pass.ceil() as usize).max(1);
    let start_evals = *evaluations;
    let dir = b - a;
    // (h, the logarithmic derivative h'/h times the edge vector) at parameter t.
    let sample = |t: f64, ev: &mut u64| -> Option<(Complex64, Complex64)> {
        *ev += 1;
        let s = edge_point(a, dir, t);
        let crate::characteristic::Sample {
            h,
            dh,
            scale,
            floor,
        } = q.sample(s, false);
        // The rounding floor (which for an expansion can exceed the scale) only where h is
        // small relative to its terms: elsewhere it cannot matter.
        if h.norm() <= 1e-13 * scale
            || !h.is_finite()
            || (h.norm() <= 1e-3 * scale
                && h.norm() <= 4.0 * floor.unwrap_or_else(|| q.rounding_floor(s)))
        {
            None
        } else {
            Some((h, dh / h * dir))
        }
    };
    let mut total = 0.0;
    let mut t_prev = 0.0;
    let Some(mut prev) = sample(0.0, evaluations) else {
        return EdgeOutcome::NearRoot;
    };
    // Explicit stack of pending right ends (t, h, L), processed left to right.
    let mut stack: Vec<(f64, (Complex64, Complex64))> = Vec::new();
    for k in (1..=n0).rev() {
        let t = k as f64 / n0 as f64;
        let Some(v) = sample(t, evaluations) else {
            return EdgeOutcome::NearRoot;
        };
        stack.push((t, v));
    }
    while let Some(&(t, v)) = stack.last() {
        if (*evaluations - start_evals) as usize > budget {
            return EdgeOutcome::Budget;
        }
        let dt = t - t_prev;
        let dphi = (v.0 / prev.0).arg();
        // Accept when the phase step is small and h varies little relative to itself over the
        // interval at both ends (|h'/h| |ds| <= 1): a zero within about one interval length of
        // the edge makes |h'/h| large and forces refinement, so no winding is skipped.
        let smooth = prev.1.norm() * dt <= 1.0 && v.1.norm() * dt <= 1.0;
        if dphi.abs() <= options.max_phase_step && smooth {
            total += dphi;
            t_prev = t;
            prev = v;
            stack.pop();
            continue;
        }
        if dt * len < min_len {
            return EdgeOutcome::NearRoot;
        }
        let tm = 0.5 * (t + t_prev);
        let Some(vm) = sample(tm, evaluations) else {
            return EdgeOutcome::NearRoot;
        };
        stack.push((tm, vm));
    }
    EdgeOutcome::Phase(total)
}

/// The number of roots of `q` inside the circle `|s - centre| = radius`, from `samples` equally
/// spaced points, refined as in [`count_roots`] (phase steps above `pi/4`, or `|h'/h| |ds| > 1`
/// at an end, are bisected). `None` when the circle passes through or too near a root: a sample
/// with `|h| <= robust_factor * phi(s)` ([`crate::roots::verify::rounding_floor`]), so that the count
/// cannot be an artefact of rounding.
pub(crate) fn count_in_disc(
    q: &dyn Characteristic,
    centre: Complex64,
    radius: f64,
    samples: usize,
    robust_factor: f64,
    evaluations: &mut u64,
) -> Option<usize> {
    if radius.is_nan() || radius <= 0.0 || !radius.is_finite() || !centre.is_finite() {
        return None;
    }
    let point = |t: f64| centre + Complex64::from_polar(radius, 2.0 * PI * t);
    let arc = 2.0 * PI * radius;
    // (h, |h'/h| times the arc length per unit t) at parameter t; None near a root.
    let sample = |t: f64, ev: &mut u64| -> Option<(Complex64, f64)> {
        *ev += 1;
        let s = point(t);
        let crate::characteristic::Sample { h, dh, floor, .. } = q.sample(s, true);
        let floor = floor.unwrap_or_else(|| q.rounding_floor(s));
        if !h.is_finite() || h.norm() <= robust_factor * floor {
            return None;
        }
        Some((h, (dh / h).norm() * arc))
    };
    let mut total = 0.0;
    let mut t_prev = 0.0;
    let mut prev = sample(0.0, evaluations)?;
    let mut stack: Vec<(f64, (Complex64, f64))> = Vec::with_capacity(samples + 16);
    for k in (1..=samples).rev() {
        let t = k as f64 / samples as f64;
        stack.push((t, sample(t, evaluations)?));
    }
    let mut extra = 0;
    while let Some(&(t, v)) = stack.last() {
        let dt = t - t_prev;
        let dphi = (v.0 / prev.0).arg();
        if dphi.abs() <= PI / 4.0 && prev.1 * dt <= 1.0 && v.1 * dt <= 1.0 {
            total += dphi;
            t_prev = t;
            prev = v;
            stack.pop();
            continue;
        }
        extra += 1;
        if extra > 40 * samples || dt < 1e-9 {
            return None;
        }
        let tm = 0.5 * (t + t_prev);
        stack.push((tm, sample(tm, evaluations)?));
    }
    let w = total / (2.0 * PI);
    let n = w.round();
    if (w - n).abs() > 0.05 || n < 0.0 {
        None
    } else {
        Some(n as usize)
    }
}
