//! A new root finder behind the `RootFinder` trait (see docs/adding-a-solver.md).
//!
//! `LatticeNewton` starts Newton's method from every point of a coarse lattice over the region,
//! keeps the converged roots inside it, and certifies them with the shared argument principle.
//! It is checked here on `s + e^{-s}` against the built-in QPmR.
//!
//! `cargo run -p dde-spectral --example custom_finder`
use std::time::Instant;

use spectral::roots::newton::newton;
use spectral::roots::{
    count_roots, ArgumentOptions, NewtonOptions, Qpmr, RootsResult, Stats, StopReason,
};
use spectral::{Complex64, Problem, QuasiPolynomial, Region, Root, RootFinder, SpectralError};

/// Newton from a lattice of starting points.
struct LatticeNewton {
    /// Lattice spacing.
    step: f64,
}

impl RootFinder for LatticeNewton {
    fn name(&self) -> &str {
        "lattice-newton"
    }

    fn find(&self, problem: &Problem, region: &Region) -> Result<RootsResult, SpectralError> {
        region.validate()?;
        let start = Instant::now();
        let q = problem.quasi_polynomial();
        let mut stats = Stats::default();
        let mut roots: Vec<Root> = Vec::new();
        let nx = (region.width() / self.step).ceil() as usize + 1;
        let ny = (region.height() / self.step).ceil() as usize + 1;
        for i in 0..nx {
            for k in 0..ny {
                let s0 = Complex64::new(
                    region.re_min + i as f64 * self.step,
                    region.im_min + k as f64 * self.step,
                );
                let o = newton(q, s0, &NewtonOptions::default());
                stats.evaluations += o.evaluations;
                stats.newton_iterations += o.iterations;
                if let Some(r) = o.root() {
                    let tol = 1e-9 * (1.0 + r.value.norm());
                    if region.contains_with_tolerance(r.value, tol)
                        && !roots.iter().any(|x| (x.value - r.value).norm() < tol)
                    {
                        roots.push(r);
                    }
                }
            }
        }
        let (count, counted_region, notes) =
            match count_roots(q, region, &ArgumentOptions::default()) {
                Ok(c) => {
                    stats.evaluations += c.evaluations;
                    (Some(c.count), c.region, c.notes)
                }
                Err(e) => (None, *region, vec![e.to_string()]),
            };
        let sum: usize = roots.iter().map(|r| r.multiplicity).sum();
        let certified = count == Some(sum);
        stats.wall_time_s = start.elapsed().as_secs_f64();
        Ok(RootsResult {
            method: self.name().into(),
            region: *region,
            counted_region,
            roots,
            count,
            certified,
            stats,
            stop_reason: if certified {
                StopReason::Certified
            } else {
                StopReason::RefinementLimit
            },
            notes,
            chain_bound: None,
        })
    }
}

fn main() {
    let q = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![0.0, 1.0], vec![1.0]]).unwrap();
    let problem = Problem::from_quasi_polynomial(q);
    let region = Region::new(-10.0, 2.0, 0.0, 30.0).unwrap();
    let finders: Vec<Box<dyn RootFinder>> = vec![
        Box::new(LatticeNewton { step: 0.5 }),
        Box::new(Qpmr::default()),
    ];
    let results: Vec<RootsResult> = finders
        .iter()
        .map(|f| f.find(&problem, &region).unwrap())
        .collect();
    for r in &results {
        println!(
            "{:>15}: {} roots, count {:?}, certified {}",
            r.method,
            r.roots.len(),
            r.count,
            r.certified
        );
    }
    assert!(results.iter().all(|r| r.certified));
    let mut a: Vec<Complex64> = results[0].roots.iter().map(|r| r.value).collect();
    a.sort_by(|x, y| x.im.total_cmp(&y.im));
    let mut b: Vec<Complex64> = results[1].roots.iter().map(|r| r.value).collect();
    b.sort_by(|x, y| x.im.total_cmp(&y.im));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).norm() < 1e-12, "{x} vs {y}");
    }
    println!("lattice-newton agrees with qpmr to 1e-12");
}
