//! QPmR: the quasi-polynomial mapping-based root finder.
//!
//! Vyhlidal & Zitek, "Mapping based algorithm for large-scale computation of quasi-polynomial
//! zeros", *IEEE Trans. Automat. Control* 54 (2009) 171-177, and "QPmR - Quasi-polynomial
//! root-finder: algorithm update and examples", in *Delay Systems*, Springer 2014, 299-312.
//!
//! A root of `h` is an intersection of the zero-level curves `Re h = 0` and `Im h = 0`.
//! 1. `Re h` is evaluated on a uniform grid of step `ds` covering the region plus a margin of
//!    three steps (rows in parallel with rayon; `e^{-(x + iy) tau} = e^{-x tau} e^{-i y tau}`
//!    factorises, so a row costs one complex exponential per delay).
//! 2. The curves `Re h = 0` are traced cell by cell (marching squares: a crossing on each cell
//!    edge where `Re h` changes sign, located by linear interpolation; saddle cells resolved by
//!    the centre value). `Im h` is evaluated exactly at the crossings; where it changes sign along
//!    a segment, the interpolated point is a seed.
//! 3. Each seed is polished by Newton's method ([`crate::roots::newton`]); a result that moved more than
//!    [`QpmrOptions::max_seed_move`] grid steps from its seed, or left the region, is dropped;
//!    duplicates are merged.
//! 4. The roots are compared with the argument-principle count. On a mismatch the grid step is
//!    halved, up to [`QpmrOptions::max_refinements`] times. If the counts still disagree, the
//!    region is split in two across its longer side and each half is solved the same way from
//!    half the last step, up to [`QpmrOptions::max_splits`] levels; the
//!    merged roots are counted again on the whole region. A result whose counts never agree is
//!    returned uncertified with its [`StopReason`], never silently.
//!
//! The default step is the 2009 paper's heuristic `ds = pi / (10 tau_max)` (the distance between
//! asymptotic root chains is about `2 pi / tau_max`), capped at a twentieth of the shorter side
//! of the region; without delays it is that cap alone.
//!
//! Memory: a grid of more than [`QpmrOptions::max_grid_points`] points is split into tiles
//! (sharing one grid line), evaluated one after the other; needing more than
//! [`QpmrOptions::max_tiles`] tiles is a [`SpectralError::MemoryBudget`] error for the initial
//! grid, and ends the refinement (uncertified, [`StopReason::BudgetExhausted`]) later.
//!
//! Neutral quasi-polynomials are handled alike; the result carries the chain bound `c_D`
//! ([`crate::roots::chain_bound`]).

use std::time::Instant;

use num_complex::Complex64;
use rayon::prelude::*;

use crate::characteristic::Characteristic;
use crate::error::SpectralError;
use crate::roots::finder::RootFinder;
use crate::roots::kernels::argument::ArgumentOptions;
use crate::roots::kernels::certify::{certify, check_problem};
use crate::roots::kernels::newton::{newton_batch, NewtonOptions};
use crate::roots::problem::Problem;
use crate::roots::vocabulary::{Region, Root, RootsResult, Stats, StopReason};

/// Options of [`Qpmr`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QpmrOptions {
    /// Grid step; `None` for the heuristic (module docs).
    pub grid_step: Option<f64>,
    /// Halvings of the step allowed when the count disagrees.
    pub max_refinements: usize,
    /// Levels of splitting the region in two when refining alone does not make the counts agree.
    pub max_splits: usize,
    /// Largest number of grid points held in memory at once (8 bytes each).
    pub max_grid_points: usize,
    /// Largest number of tiles a grid may be split into.
    pub max_tiles: usize,
    /// Drop a polished root farther than this many grid steps from its seed.
    pub max_seed_move: f64,
    /// Newton options for the polish.
    pub newton: NewtonOptions,
    /// Argument-principle options.
    pub argument: ArgumentOptions,
}

impl Default for QpmrOptions {
    fn default() -> Self {
        Self {
            grid_step: None,
            max_refinements: 3,
            max_splits: 3,
            max_grid_points: 4_000_000,
            max_tiles: 64,
            max_seed_move: 2.0,
            newton: NewtonOptions::default(),
            argument: ArgumentOptions::default(),
        }
    }
}

/// The QPmR finder (module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct Qpmr {
    /// Its options.
    pub options: QpmrOptions,
}

/// The default grid step (module docs).
pub fn default_grid_step(q: &dyn Characteristic, region: &Region) -> f64 {
    let cap = region.width().min(region.height()) / 20.0;
    let tau = q.delay_span();
    if tau > 0.0 {
        (std::f64::consts::PI / (10.0 * tau)).min(cap)
    } else {
        cap
    }
}

struct Grid {
    x0: f64,
    y0: f64,
    ds: f64,
    nx: usize,
    ny: usize,
}

impl Grid {
    fn new(region: &Region, ds: f64) -> Self {
        let margin = 3.0 * ds;
        let x0 = region.re_min - margin;
        let y0 = region.im_min - margin;
        // A line count that does not fit (a step of zero or near it, a huge region) becomes a
        // sentinel far over any budget, so that the budget check rejects it with a typed error.
        let lines = |extent: f64| {
            let n = ((extent + 2.0 * margin) / ds).ceil();
            if n.is_finite() && n < 1e12 {
                n as usize + 1
            } else {
                1 << 40
            }
        };
        let (nx, ny) = (lines(region.width()), lines(region.height()));
        Self { x0, y0, ds, nx, ny }
    }

    fn points(&self) -> u128 {
        self.nx as u128 * self.ny as u128
    }

    /// Tiles `(i0, i1, k0, k1)` (inclusive grid-line ranges) within the budget.
    fn tiles(&self, max_points: usize) -> Vec<(usize, usize, usize, usize)> {
        let max_points = max_points.max(4);
        if self.points() <= max_points as u128 {
            return vec![(0, self.nx - 1, 0, self.ny - 1)];
        }
        let (tx, ty) = if max_points / self.nx >= 2 {
            (self.nx, max_points / self.nx)
        } else {
            let t = ((max_points as f64).sqrt() as usize).max(2);
            (t, t)
        };
        let mut out = Vec::new();
        let mut k0 = 0;
        while k0 < self.ny - 1 {
            let k1 = (k0 + ty - 1).min(self.ny - 1);
            let mut i0 = 0;
            while i0 < self.nx - 1 {
                let i1 = (i0 + tx - 1).min(self.nx - 1);
                out.push((i0, i1, k0, k1));
                i0 = i1;
            }
            k0 = k1;
        }
        out
    }

    fn tile_count(&self, max_points: usize) -> u128 {
        let max_points = max_points.max(4) as u128;
        if self.points() <= max_points {
            return 1;
        }
        let (nx, ny) = (self.nx as u128, self.ny as u128);
        let (tx, ty) = if max_points / nx >= 2 {
            (nx, max_points / nx)
        } else {
            let t = ((max_points as f64).sqrt() as u128).max(2);
            (t, t)
        };
        (nx - 1).div_ceil(tx - 1).max(1) * (ny - 1).div_ceil(ty - 1).max(1)
    }
}

/// Seeds of one tile: the interpolated points where `Im h` changes sign along `Re h = 0`.
fn tile_seeds(
    q: &dyn Characteristic,
    grid: &Grid,
    tile: (usize, usize, usize, usize),
    evaluations: &mut u64,
) -> Vec<Complex64> {
    let (i0, i1, k0, k1) = tile;
    let nx = i1 - i0 + 1;
    let ny = k1 - k0 + 1;
    let xs: Vec<f64> = (i0..=i1).map(|i| grid.x0 + i as f64 * grid.ds).collect();
    let ys: Vec<f64> = (k0..=k1).map(|k| grid.y0 + k as f64 * grid.ds).collect();
    let ev = q.row_evaluator(&xs);
    let mut re = vec![0.0f64; nx * ny];
    re.par_chunks_mut(nx)
        .zip(ys.par_iter())
        .for_each(|(row, &y)| ev.real_row(y, row));
    *evaluations += (nx * ny) as u64;
    let results: Vec<(Vec<Complex64>, u64)> = (0..ny - 1)
        .into_par_iter()
        .map(|k| {
            let mut seeds = Vec::new();
            let mut evals = 0u64;
            let y_lo = ys[k];
            let y_hi = ys[k + 1];
            for i in 0..nx - 1 {
                let v = [
                    re[k * nx + i],           // (x_i, y_lo)
                    re[k * nx + i + 1],       // (x_i+1, y_lo)
                    re[(k + 1) * nx + i + 1], // (x_i+1, y_hi)
                    re[(k + 1) * nx + i],     // (x_i, y_hi)
                ];
                if !v.iter().all(|x| x.is_finite()) {
                    continue;
                }
                let pos = v.map(|x| x >= 0.0);
                if pos.iter().all(|&p| p) || pos.iter().all(|&p| !p) {
                    continue;
                }
                let corner = [
                    Complex64::new(xs[i], y_lo),
                    Complex64::new(xs[i + 1], y_lo),
                    Complex64::new(xs[i + 1], y_hi),
                    Complex64::new(xs[i], y_hi),
                ];
                // Crossings on edges 0..4 (edge e joins corner e and e+1).
                let mut crossing: [Option<Complex64>; 4] = [None; 4];
                for (a, slot) in crossing.iter_mut().enumerate() {
                    let b = (a + 1) % 4;
                    if pos[a] != pos[b] {
                        let t = v[a] / (v[a] - v[b]);
                        *slot = Some(corner[a] + (corner[b] - corner[a]) * t);
                    }
                }
                let present: Vec<usize> = (0..4).filter(|&e| crossing[e].is_some()).collect();
                let segments: Vec<(usize, usize)> = if present.len() == 2 {
                    vec![(present[0], present[1])]
                } else {
                    // Saddle: corners 0 and 2 share a sign. The centre decides the pairing.
                    let centre = 0.25 * (v[0] + v[1] + v[2] + v[3]);
                    if (centre >= 0.0) == pos[0] {
                        // Region of corner 0's sign connects through the centre: separate 1 and 3.
                        vec![(0, 1), (2, 3)]
                    } else {
                        vec![(3, 0), (1, 2)]
                    }
                };
                for (ea, eb) in segments {
                    let (pa, pb) = (
                        crossing[ea].expect("present"),
                        crossing[eb].expect("present"),
                    );
                    let ia = q.eval(pa).im;
                    let ib = q.eval(pb).im;
                    evals += 2;
                    if ia == 0.0 {
                        seeds.push(pa);
                    } else if (ia > 0.0) != (ib > 0.0) {
                        let t = ia / (ia - ib);
                        seeds.push(pa + (pb - pa) * t);
                    }
                }
            }
            (seeds, evals)
        })
        .collect();
    let mut seeds = Vec::new();
    for (s, e) in results {
        *evaluations += e;
        seeds.extend(s);
    }
    seeds
}

impl RootFinder for Qpmr {
    fn name(&self) -> &str {
        "qpmr"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        let whole = self.find_once(problem, region)?;
        if whole.certified
            || whole.count.is_none()
            || whole.count == Some(whole.multiplicity_sum())
            || whole.stop_reason != StopReason::RefinementLimit
            || self.options.max_splits == 0
        {
            return Ok(whole);
        }
        self.split(problem, region, whole)
    }
}

impl Qpmr {
    /// Refines by splitting `region` in two across its longer side (see the module docs).
    fn split(
        &self,
        problem: &Problem,
        region: &Region,
        whole: RootsResult,
    ) -> Result<RootsResult, SpectralError> {
        let start = Instant::now();
        let q = problem.characteristic();
        let opts = &self.options;
        let first_step = opts
            .grid_step
            .unwrap_or_else(|| default_grid_step(q, region));
        let last_step = first_step * 0.5f64.powi(opts.max_refinements as i32);
        // Cut slightly off the middle so that a symmetric root pattern does not sit on the cut.
        let (lower, upper) = if region.width() >= region.height() {
            let cut = region.re_min + 0.4987 * region.width();
            (
                Region {
                    re_max: cut,
                    ..*region
                },
                Region {
                    re_min: cut,
                    ..*region
                },
            )
        } else {
            let cut = region.im_min + 0.4987 * region.height();
            (
                Region {
                    im_max: cut,
                    ..*region
                },
                Region {
                    im_min: cut,
                    ..*region
                },
            )
        };
        let half = Qpmr {
            options: QpmrOptions {
                grid_step: Some(0.5 * last_step),
                max_splits: opts.max_splits - 1,
                ..*opts
            },
        };
        let mut stats = whole.stats;
        let mut notes = whole.notes.clone();
        notes.push(format!(
            "counts disagree after {} refinements: split {region} into {lower} and {upper}",
            opts.max_refinements
        ));
        let mut roots = Vec::new();
        for part in [lower, upper] {
            let r = match half.find(problem, &part) {
                Ok(r) => r,
                Err(SpectralError::MemoryBudget { what, needed, .. }) => {
                    // The finer grid does not fit: keep the unsplit (uncertified) answer.
                    let mut whole = whole;
                    whole.notes = notes;
                    whole.notes.push(format!(
                        "stopped splitting: {what} would need {needed} bytes, over the budget"
                    ));
                    whole.stop_reason = StopReason::BudgetExhausted;
                    return Ok(whole);
                }
                Err(e) => return Err(e),
            };
            stats.absorb(&r.stats);
            if !r.certified {
                notes.extend(r.notes.into_iter().map(|n| format!("{part}: {n}")));
            }
            roots.extend(r.roots);
        }
        let a = certify(q, region, roots, &opts.argument);
        let stop_reason = a.stop_reason();
        stats.evaluations += a.evaluations;
        notes.extend(a.notes);
        stats.wall_time_s += start.elapsed().as_secs_f64();
        if !a.certified {
            notes.push(format!(
                "not certified after splitting: argument principle counts {:?}, roots found sum to {}",
                a.count,
                a.roots.iter().map(|r| r.multiplicity).sum::<usize>()
            ));
        }
        Ok(RootsResult {
            method: "qpmr".into(),
            region: *region,
            counted_region: a.counted_region,
            roots: a.roots,
            count: a.count,
            certified: a.certified,
            stats,
            stop_reason,
            notes,
            chain_bound: whole.chain_bound,
        })
    }

    /// One grid, refined by halving the step (module docs, steps 1-4 without splitting).
    fn find_once(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        check_problem(problem, "qpmr")?;
        let start = Instant::now();
        let q = problem.characteristic();
        let opts = &self.options;
        let mut ds = match opts.grid_step {
            Some(d) if d.is_finite() && d > 0.0 => d,
            Some(d) => {
                return Err(SpectralError::InvalidOption {
                    name: "grid_step".into(),
                    reason: format!("must be positive and finite, got {d}"),
                })
            }
            None => default_grid_step(q, region),
        };
        let mut stats = Stats::default();
        let mut notes = Vec::new();
        let mut refinement = 0;
        let mut last_roots: Vec<Root> = Vec::new();
        loop {
            let grid = Grid::new(region, ds);
            let tiles_needed = grid.tile_count(opts.max_grid_points);
            if tiles_needed > opts.max_tiles as u128 {
                let needed = grid.points().saturating_mul(8).min(u64::MAX as u128) as u64;
                let budget = (opts.max_grid_points as u64)
                    .saturating_mul(opts.max_tiles as u64)
                    .saturating_mul(8);
                if refinement == 0 {
                    return Err(SpectralError::MemoryBudget {
                        what: format!(
                            "QPmR grid of {} x {} points (step {ds:.3e}) over {region}",
                            grid.nx, grid.ny
                        ),
                        needed,
                        budget,
                    });
                }
                notes.push(format!(
                    "stopped refining: a grid of step {ds:.3e} needs {needed} bytes, over the budget of {budget}"
                ));
                return Ok(finish(
                    problem, region, last_roots, stats, notes, start, opts,
                ));
            }
            let mut seeds = Vec::new();
            for tile in grid.tiles(opts.max_grid_points) {
                let mut e = 0;
                seeds.extend(tile_seeds(q, &grid, tile, &mut e));
                stats.evaluations += e;
            }
            stats.grid_points += grid.points() as u64;
            let polished: Vec<(Complex64, crate::roots::kernels::newton::NewtonOutcome)> = seeds
                .iter()
                .copied()
                .zip(newton_batch(q, &seeds, &opts.newton))
                .collect();
            let inside_tol = 1e-9 * (1.0 + region.size());
            let mut roots: Vec<Root> = Vec::new();
            let mut moved = 0;
            for (seed, o) in polished {
                stats.evaluations += o.evaluations;
                stats.newton_iterations += o.iterations;
                for r in o.roots {
                    if (r.value - seed).norm() > opts.max_seed_move * ds + r.error {
                        moved += 1;
                        continue;
                    }
                    if region
                        .expanded(ds, ds)
                        .contains_with_tolerance(r.value, inside_tol)
                    {
                        roots.push(r);
                    }
                }
            }
            if moved > 0 {
                notes.push(format!(
                    "step {ds:.3e}: dropped {moved} polished seeds that moved more than {} steps",
                    opts.max_seed_move
                ));
            }
            let a = certify(q, region, roots, &opts.argument);
            let stop_reason = a.stop_reason();
            stats.evaluations += a.evaluations;
            // Counts that agree but do not certify (a cluster's disc across the boundary) are
            // not helped by a finer grid.
            let agree = a.count == Some(a.roots.iter().map(|r| r.multiplicity).sum::<usize>());
            if a.certified || refinement >= opts.max_refinements || a.count.is_none() || agree {
                let mut notes = notes;
                notes.extend(a.notes);
                stats.wall_time_s = start.elapsed().as_secs_f64();
                if !a.certified {
                    notes.push(format!(
                        "not certified: argument principle counts {:?}, roots found sum to {} (grid step {ds:.3e})",
                        a.count,
                        a.roots.iter().map(|r| r.multiplicity).sum::<usize>()
                    ));
                }
                return Ok(RootsResult {
                    method: "qpmr".into(),
                    region: *region,
                    counted_region: a.counted_region,
                    roots: a.roots,
                    count: a.count,
                    certified: a.certified,
                    stats,
                    stop_reason,
                    notes,
                    chain_bound: problem.chain_bound().map(|c| c.0),
                });
            }
            notes.push(format!(
                "count {:?} but roots sum to {} with step {ds:.3e}: halving the step",
                a.count,
                a.roots.iter().map(|r| r.multiplicity).sum::<usize>()
            ));
            last_roots = a.roots;
            ds *= 0.5;
            refinement += 1;
        }
    }
}

/// The result when the grid budget is spent: the roots found, counted, never certified.
fn finish(
    problem: &Problem,
    region: &Region,
    roots: Vec<Root>,
    stats: Stats,
    notes: Vec<String>,
    start: Instant,
    opts: &QpmrOptions,
) -> RootsResult {
    let mut r = certify(problem.characteristic(), region, roots, &opts.argument)
        .into_result("qpmr", problem, region, stats, notes, start);
    r.certified = false;
    r.stop_reason = StopReason::BudgetExhausted;
    r
}
