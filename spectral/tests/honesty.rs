//! Property tests of the crate's promise: a result marked certified is complete and right, and a
//! stability verdict is never wrong.
//!
//! Every generator builds a problem whose roots are known by construction, from closed forms
//! outside the finders: products of scalar factors `s - a - b e^{-s tau}` (roots
//! `a + W_k(b tau e^{-a tau}) / tau`, every branch `k`), block-triangular systems of such blocks
//! under exact similarities, perturbed clusters `d(s)^m - eps^m`, exact zero roots and roots on the
//! imaginary axis, and neutral problems `F(s, e^{-s tau}) D(e^{-s tau})` whose difference factor
//! `D` has closed-form root chains. The Lambert W values are checked (`w e^w = z`, `w` in the
//! strip of its branch, and a Newton step on the factor itself), so that the oracle does not
//! silently trust the code under test.
//!
//! `HONESTY_CASES=N` sets the number of cases, per generator `N` times a weight that evens out
//! their costs (systems and zero roots 4, products and the chain bound 1, neutral 0.75,
//! clusters 0.15), with random seeds; the default is a few cases with a fixed seed, for a
//! run under a minute in the test profile. `HONESTY_KEEP_GOING=1` records every failing case
//! (printed with its input, not shrunk) instead of stopping at the first. Counts of certified results, undecided verdicts and errors are
//! printed (`-- --nocapture`).

use std::f64::consts::PI;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use nalgebra::DMatrix;
use proptest::prelude::*;
use proptest::test_runner::{
    Config, FileFailurePersistence, RngAlgorithm, TestCaseError, TestRng, TestRunner,
};
use spectral::lambert_w::lambert_w;
use spectral::roots::rightmost::{rightmost_with_guesses, CandidateSource, RightmostOptions};
use spectral::roots::{chain_bound, finder_by_name, finder_names};
use spectral::{Complex64, DelayedTerm, LinearDelaySystem, Problem, QuasiPolynomial, Region};

// ---------------------------------------------------------------------------------------------
// Oracle

/// A known root: the true root lies within `u` of `s` (rounding of the oracle itself).
#[derive(Debug, Clone, Copy)]
struct ORoot {
    s: Complex64,
    u: f64,
}

/// Every root of `s - a - b e^{-s tau}` (complex `a`, real `b`, `tau > 0`) with
/// `|Im s| <= y_max`, from every branch of W whose strip can reach there.
fn scalar_roots(a: Complex64, b: f64, tau: f64, y_max: f64) -> Vec<ORoot> {
    if b == 0.0 {
        return vec![ORoot { s: a, u: 0.0 }];
    }
    let z = b * tau * (-a * tau).exp();
    // Branch k >= 1 has Im W in ((2k-2) pi, (2k+1) pi), k <= -1 in ((2k-1) pi, (2k+2) pi);
    // Im s = Im a + Im W / tau.
    let reach = (y_max + a.im.abs()) * tau;
    let k_max = (reach / (2.0 * PI)).floor() as i64 + 2;
    let mut out = Vec::new();
    for k in -k_max..=k_max {
        let w = lambert_w(k, z);
        let check = w * w.exp();
        assert!(
            (check - z).norm() <= 1e-11 * z.norm().max(1e-300),
            "oracle: W_{k}({z}) = {w} does not solve w e^w = z"
        );
        let (lo, hi) = match k {
            0 => (-PI, PI),
            k if k > 0 => ((2 * k - 2) as f64 * PI, (2 * k + 1) as f64 * PI),
            k => ((2 * k - 1) as f64 * PI, (2 * k + 2) as f64 * PI),
        };
        assert!(
            w.im >= lo - 1e-9 && w.im <= hi + 1e-9,
            "oracle: W_{k}({z}) = {w} outside its strip"
        );
        let mut s = a + w / tau;
        // One Newton step on the factor itself; the step size bounds the oracle's error.
        let e = (-s * tau).exp();
        let f = s - a - b * e;
        let df = 1.0 + b * tau * e;
        let scale = 1.0 + s.norm() + a.norm() + (b * e).norm();
        let u = if df.norm() > 1e-3 {
            let step = f / df;
            s -= step;
            4.0 * step.norm() + 1e-13 * scale / df.norm().min(1.0)
        } else {
            // Next to the branch point (a double root): sqrt of the rounding level.
            1e-6 * scale
        };
        if a.im == 0.0 && a.re + b == 0.0 && s.norm() <= u + 1e-9 {
            // `a = -b`: s = 0 is an exact root (double when a tau = 1).
            s = Complex64::new(0.0, 0.0);
        }
        if s.im.abs() <= y_max {
            out.push(ORoot { s, u });
        }
    }
    // Distinct branches give distinct roots (away from the branch point).
    for i in 0..out.len() {
        for j in 0..i {
            let d = (out[i].s - out[j].s).norm();
            assert!(
                d > out[i].u + out[j].u || (out[i].u >= 1e-7 && out[j].u >= 1e-7),
                "oracle: two branches gave the same root {}",
                out[i].s
            );
        }
    }
    out
}

/// A polynomial in `s` and `E = e^{-s tau}`: `c[j][i]` multiplies `E^j s^i`.
type Poly2 = Vec<Vec<f64>>;

fn mul(p: &Poly2, q: &Poly2) -> Poly2 {
    let rows = p.len() + q.len() - 1;
    let cols = p.iter().chain(q).map(Vec::len).max().unwrap_or(1) * 2;
    let mut out = vec![vec![0.0; cols]; rows];
    for (j1, r1) in p.iter().enumerate() {
        for (i1, &c1) in r1.iter().enumerate() {
            for (j2, r2) in q.iter().enumerate() {
                for (i2, &c2) in r2.iter().enumerate() {
                    out[j1 + j2][i1 + i2] += c1 * c2;
                }
            }
        }
    }
    out
}

fn to_qp(p: &Poly2, tau: f64) -> QuasiPolynomial {
    let delays = (0..p.len()).map(|j| j as f64 * tau).collect();
    QuasiPolynomial::new(delays, p.clone()).expect("valid quasi-polynomial")
}

/// The factor `s - a - b E`.
fn lambert_factor(a: f64, b: f64) -> Poly2 {
    vec![vec![-a, 1.0], vec![-b]]
}

/// What is known about a problem.
#[derive(Debug, Clone)]
struct Case {
    problem: Problem,
    /// Regions to give the finders (edges at least 1e-3 from every oracle root).
    regions: Vec<Region>,
    /// Every root with `|Im s| <= y_oracle` (with multiplicity).
    roots: Vec<ORoot>,
    y_oracle: f64,
    /// The spectral abscissa, and (for neutral problems) the strong one the crate reports.
    abscissa: f64,
    strong_abscissa: f64,
    /// Uncertainty of the oracle abscissa.
    abscissa_u: f64,
    /// For neutral problems: the supremum of the real parts of the roots of `D`, and whether the
    /// crate's bound must equal it (one delayed leading term).
    chain: Option<(f64, bool)>,
}

fn oracle_abscissa(roots: &[ORoot]) -> (f64, f64) {
    roots
        .iter()
        .map(|r| (r.s.re, r.u))
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |acc, x| if x.0 > acc.0 { x } else { acc },
        )
}

/// Moves the edges of `[re_min, re_max] x [im_min, im_max]` outward until every oracle root is
/// at least 1e-3 (plus its uncertainty) away from each edge.
fn clear_region(mut r: Region, roots: &[ORoot]) -> Region {
    let near = |x: f64, v: f64, u: f64| (x - v).abs() < 1e-3 + u;
    for _ in 0..1000 {
        let mut moved = false;
        for o in roots {
            let in_y = o.s.im >= r.im_min - 1e-2 && o.s.im <= r.im_max + 1e-2;
            let in_x = o.s.re >= r.re_min - 1e-2 && o.s.re <= r.re_max + 1e-2;
            if in_y && near(o.s.re, r.re_min, o.u) {
                r.re_min -= 7.3e-3;
                moved = true;
            }
            if in_y && near(o.s.re, r.re_max, o.u) {
                r.re_max += 7.3e-3;
                moved = true;
            }
            if in_x && near(o.s.im, r.im_min, o.u) {
                r.im_min -= 7.3e-3;
                moved = true;
            }
            if in_x && near(o.s.im, r.im_max, o.u) {
                r.im_max += 7.3e-3;
                moved = true;
            }
        }
        if !moved {
            return r;
        }
    }
    panic!("could not clear the region {r} of roots");
}

// ---------------------------------------------------------------------------------------------
// Counters

struct Counters {
    calls: AtomicU64,
    certified: AtomicU64,
    errors: AtomicU64,
    verdicts: AtomicU64,
    undecided: AtomicU64,
    slow: AtomicU64,
}

impl Counters {
    const fn new() -> Self {
        Self {
            calls: AtomicU64::new(0),
            certified: AtomicU64::new(0),
            errors: AtomicU64::new(0),
            verdicts: AtomicU64::new(0),
            undecided: AtomicU64::new(0),
            slow: AtomicU64::new(0),
        }
    }
    fn note_time(&self, elapsed: Duration, what: impl Fn() -> String) {
        if elapsed >= SLOW {
            self.slow.fetch_add(1, Ordering::Relaxed);
            eprintln!("honesty SLOW: {} took {elapsed:?}", what());
        }
    }
    fn report(&self, name: &str, cases: u32, time: Duration) {
        let calls = self.calls.load(Ordering::Relaxed);
        let verdicts = self.verdicts.load(Ordering::Relaxed).max(1);
        let undecided = self.undecided.load(Ordering::Relaxed);
        eprintln!(
            "honesty {name}: {cases} cases, {calls} method calls, {} certified, {} errors, {} over \
             {SLOW:?}; verdict undecided {undecided}/{verdicts} = {:.1}%; {:.1} s",
            self.certified.load(Ordering::Relaxed),
            self.errors.load(Ordering::Relaxed),
            self.slow.load(Ordering::Relaxed),
            100.0 * undecided as f64 / verdicts as f64,
            time.as_secs_f64()
        );
    }
}

/// Time bound per call: 10 s optimised; the test profile compiles the crate at `opt-level = 1`
/// and checks overflow, so it gets four times as long.
/// Calls over [`SLOW`] are counted and printed (the machine is shared, so the bound asserted
/// is twice that).
const TIME_LIMIT: Duration = Duration::from_secs(if cfg!(debug_assertions) { 80 } else { 20 });
const SLOW: Duration = Duration::from_secs(if cfg!(debug_assertions) { 40 } else { 10 });

/// A deterministic runner for the default run (reproducible); random seeds when
/// `HONESTY_CASES` is set.
fn runner(config: Config) -> TestRunner {
    if std::env::var_os("HONESTY_CASES").is_some() {
        TestRunner::new(config)
    } else {
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
    }
}

/// `default` cases, or `HONESTY_CASES` times `weight` (the generators' costs differ by a
/// factor of a hundred: the weights make each take a similar time).
fn cases(default: u32, weight: f64) -> u32 {
    std::env::var("HONESTY_CASES")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .map_or(default, |n| (n * weight).ceil().max(1.0) as u32)
}

// ---------------------------------------------------------------------------------------------
// The properties

/// Every finder on every region, and both abscissa sources.
fn check_case(case: &Case, counters: &Counters) -> Result<(), TestCaseError> {
    for region in &case.regions {
        for name in finder_names() {
            check_finder(case, name, region, counters)?;
        }
    }
    for source in [CandidateSource::Collocation, CandidateSource::Qpmr] {
        check_rightmost(case, source, counters)?;
    }
    if let Some((sup, exact)) = case.chain {
        let (c, flag) = case
            .problem
            .chain_bound()
            .ok_or_else(|| TestCaseError::fail("neutral problem without a chain bound"))?;
        prop_assert!(
            c >= sup - 1e-14 * (1.0 + sup.abs()),
            "chain bound {c} below the supremum {sup} of the chain real parts"
        );
        if exact {
            prop_assert!(
                flag,
                "one delayed leading term: the chain bound should be exact"
            );
            prop_assert!(
                (c - sup).abs() <= 1e-12 * (1.0 + sup.abs()),
                "exact chain bound {c} but the chains lie on Re s = {sup}"
            );
        }
    }
    Ok(())
}

fn check_finder(
    case: &Case,
    name: &str,
    region: &Region,
    counters: &Counters,
) -> Result<(), TestCaseError> {
    let finder = finder_by_name(name).expect("built-in finder");
    counters.calls.fetch_add(1, Ordering::Relaxed);
    let t = Instant::now();
    let res = finder.find(&case.problem, region);
    let elapsed = t.elapsed();
    counters.note_time(elapsed, || format!("{name} on {region}"));
    prop_assert!(elapsed < TIME_LIMIT, "{name} on {region} took {elapsed:?}");
    let res = match res {
        Ok(r) => r,
        Err(_) => {
            counters.errors.fetch_add(1, Ordering::Relaxed);
            return Ok(());
        }
    };
    if !res.certified {
        return Ok(());
    }
    counters.certified.fetch_add(1, Ordering::Relaxed);
    let cr = res.counted_region;
    prop_assert!(
        cr.re_min <= region.re_min + 1e-12
            && cr.re_max >= region.re_max - 1e-12
            && cr.im_min <= region.im_min + 1e-12
            && cr.im_max >= region.im_max - 1e-12,
        "{name}: counted region {cr} does not contain the region {region}"
    );
    // The certificate is about the counted region. Edges moved by up to 1e-3 stay clear of
    // every oracle root (the generators keep them 1e-3 away); an edge moved farther (past a
    // cluster's disc) may end near one, where the oracle cannot tell inside from outside: then
    // only the count inside the asked region is not checked.
    let near_edge = |o: &ORoot| {
        let d = (o.s.re - cr.re_min)
            .abs()
            .min((o.s.re - cr.re_max).abs())
            .min((o.s.im - cr.im_min).abs())
            .min((o.s.im - cr.im_max).abs());
        d <= o.u + 1e-9 * (1.0 + o.s.norm())
    };
    if case.roots.iter().any(|o| cr.contains(o.s) && near_edge(o))
        || case.roots.iter().any(|o| {
            near_edge(o) && !cr.contains(o.s) && cr.contains_with_tolerance(o.s, o.u + 1e-9)
        })
    {
        return Ok(());
    }
    let inside: Vec<&ORoot> = case.roots.iter().filter(|o| cr.contains(o.s)).collect();
    let count = res.count.unwrap_or(usize::MAX);
    prop_assert_eq!(
        count,
        inside.len(),
        "{}: certified count {:?} in {} but the oracle has {} roots there: {:?}; found {:?}",
        name,
        res.count,
        region,
        inside.len(),
        inside.iter().map(|o| o.s).collect::<Vec<_>>(),
        res.roots
    );
    prop_assert_eq!(res.multiplicity_sum(), count);
    // Every oracle root in the region is in the disc of a reported root.
    for o in &inside {
        prop_assert!(
            res.roots
                .iter()
                .any(|r| (r.value - o.s).norm() <= r.error + o.u),
            "{}: certified in {} but the oracle root {} (+- {:.1e}) is in no reported disc; \
             reported {:?}",
            name,
            region,
            o.s,
            o.u,
            res.roots
        );
    }
    // Every reported disc holds an oracle root, and no more than its multiplicity for sure.
    for r in &res.roots {
        let maybe = case
            .roots
            .iter()
            .filter(|o| (r.value - o.s).norm() <= r.error + o.u)
            .count();
        let surely = case
            .roots
            .iter()
            .filter(|o| (r.value - o.s).norm() + o.u <= r.error)
            .count();
        prop_assert!(
            r.value.im.abs() <= case.y_oracle,
            "{name}: reported root {} outside the oracle's range",
            r.value
        );
        prop_assert!(
            maybe >= r.multiplicity && surely <= r.multiplicity,
            "{}: reported root {} (error {:.3e}, multiplicity {}) has {} oracle roots possibly \
             and {} surely in its disc; nearest oracle roots {:?}",
            name,
            r.value,
            r.error,
            r.multiplicity,
            maybe,
            surely,
            nearest(&case.roots, r.value, 4)
        );
        if let Some((sup, _)) = case.chain {
            let c = res.chain_bound.unwrap_or(f64::INFINITY);
            let _ = sup;
            // Roots far up a chain lie left of the chain bound (plus their error).
            if r.value.im.abs() > 20.0 && is_chain_root(case, r.value, r.error) {
                prop_assert!(
                    r.value.re - r.error <= c + 1e-12 * (1.0 + c.abs()),
                    "{name}: chain root {} right of the chain bound {c}",
                    r.value
                );
            }
        }
    }
    Ok(())
}

fn is_chain_root(case: &Case, s: Complex64, e: f64) -> bool {
    let Some((sup, _)) = case.chain else {
        return false;
    };
    (s.re - sup).abs() <= e + 1e-6 || s.re >= sup
}

fn nearest(roots: &[ORoot], s: Complex64, n: usize) -> Vec<(Complex64, f64)> {
    let mut v: Vec<(Complex64, f64)> = roots.iter().map(|o| (o.s, (o.s - s).norm())).collect();
    v.sort_by(|a, b| a.1.total_cmp(&b.1));
    v.truncate(n);
    v
}

fn check_rightmost(
    case: &Case,
    source: CandidateSource,
    counters: &Counters,
) -> Result<(), TestCaseError> {
    counters.calls.fetch_add(1, Ordering::Relaxed);
    let options = RightmostOptions {
        source,
        ..Default::default()
    };
    let t = Instant::now();
    let res = rightmost_with_guesses(&case.problem, &[], &options);
    let elapsed = t.elapsed();
    counters.note_time(elapsed, || format!("rightmost ({source:?})"));
    prop_assert!(
        elapsed < TIME_LIMIT,
        "rightmost ({source:?}) took {elapsed:?}"
    );
    let res = match res {
        Ok(r) => r,
        Err(_) => {
            counters.errors.fetch_add(1, Ordering::Relaxed);
            return Ok(());
        }
    };
    counters.verdicts.fetch_add(1, Ordering::Relaxed);
    if res.stable.is_none() {
        counters.undecided.fetch_add(1, Ordering::Relaxed);
    }
    let truth = case.abscissa;
    match res.stable {
        Some(true) => prop_assert!(
            truth < 0.0,
            "rightmost ({:?}) says stable ({}) but the abscissa is {} (abscissa {} +- {:.3e}, \
             certified {})",
            source,
            res.verdict,
            truth,
            res.abscissa,
            res.abscissa_error,
            res.certified
        ),
        Some(false) => prop_assert!(
            truth >= 0.0,
            "rightmost ({:?}) says not stable ({}) but the abscissa is {} (abscissa {} +- {:.3e}, \
             certified {})",
            source,
            res.verdict,
            truth,
            res.abscissa,
            res.abscissa_error,
            res.certified
        ),
        None => {}
    }
    if let Some(strong) = &res.strong {
        let truth = case.strong_abscissa;
        let tol = 1e-9 * (1.0 + truth.abs()) + case.abscissa_u;
        match strong.stable {
            Some(true) => prop_assert!(
                truth < 0.0,
                "rightmost ({source:?}) says strongly stable ({}) but the strong abscissa is {truth}",
                strong.verdict
            ),
            Some(false) => prop_assert!(
                truth >= -tol,
                "rightmost ({source:?}) says not strongly stable ({}) but the strong abscissa is {truth}",
                strong.verdict
            ),
            None => {}
        }
        if res.certified {
            prop_assert!(
                (strong.abscissa - truth).abs() <= strong.abscissa_error + tol,
                "rightmost ({source:?}): strong abscissa {} +- {:.3e} but the oracle's is {truth}",
                strong.abscissa,
                strong.abscissa_error
            );
        }
    }
    if res.certified {
        counters.certified.fetch_add(1, Ordering::Relaxed);
        let target = case.abscissa;
        let tol = 1e-9 * (1.0 + target.abs()) + case.abscissa_u;
        prop_assert!(
            (res.abscissa - target).abs() <= res.abscissa_error + tol,
            "rightmost ({:?}): certified abscissa {} +- {:.3e} but the oracle's is {} (+- {:.1e}); \
             rightmost {:?}, nearest oracle roots {:?}",
            source,
            res.abscissa,
            res.abscissa_error,
            target,
            case.abscissa_u,
            res.rightmost,
            res.rightmost
                .map(|r| nearest(&case.roots, r.value, 3))
                .unwrap_or_default()
        );
    }
    Ok(())
}

fn run<S, F>(name: &str, default_cases: u32, weight: f64, strategy: S, build: F)
where
    S: Strategy,
    S::Value: std::fmt::Debug,
    F: Fn(&S::Value) -> Option<Case>,
{
    let n = cases(default_cases, weight);
    let counters = Counters::new();
    let config = Config {
        cases: n,
        max_global_rejects: 100 * n.max(10),
        max_shrink_iters: 512,
        max_shrink_time: 120_000,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "tests/honesty-regressions/proptest-regressions.txt",
        ))),
        ..Config::default()
    };
    let keep_going = std::env::var_os("HONESTY_KEEP_GOING").is_some();
    let failures = AtomicU64::new(0);
    let start = Instant::now();
    let mut runner = runner(config);
    let result = runner.run(&strategy, |params| {
        let Some(case) = build(&params) else {
            return Err(TestCaseError::reject("degenerate parameters"));
        };
        if !keep_going {
            return check_case(&case, &counters);
        }
        // Survey mode: record every failure (no shrinking) and go on.
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            check_case(&case, &counters)
        }));
        let why = match outcome {
            Ok(Ok(())) => return Ok(()),
            Ok(Err(e)) => e.to_string(),
            Err(p) => format!(
                "panic: {}",
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            ),
        };
        failures.fetch_add(1, Ordering::Relaxed);
        eprintln!("honesty {name} FAILURE: {why}\n  input: {params:?}");
        Ok(())
    });
    counters.report(name, n, start.elapsed());
    let failed = failures.load(Ordering::Relaxed);
    if keep_going {
        eprintln!("honesty {name}: {failed} failing cases");
    }
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    assert_eq!(failed, 0, "{name}: {failed} failing cases (see the log)");
}

// ---------------------------------------------------------------------------------------------
// Generators. Parameters are dyadic (multiples of 1/64), so that products of factors and the
// expansion of block systems are exact in floating point.

fn dyadic(lo: i32, hi: i32) -> impl Strategy<Value = f64> {
    (lo..=hi).prop_map(|p| p as f64 / 64.0)
}

fn tau_strategy() -> impl Strategy<Value = f64> {
    dyadic(8, 192) // 1/8 to 3
}

/// `(a, b)` of one factor `s - a - b e^{-s tau}`.
fn factor_strategy() -> impl Strategy<Value = (f64, f64)> {
    (dyadic(-192, 96), dyadic(-192, 192))
}

/// `(re_min, re_max, im_min, im_max)` before clearing.
fn region_strategy() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    (-4.0..-0.3f64, 0.3..4.0f64, 0.5..20.0f64, 0.5..20.0f64)
}

fn region_from(p: (f64, f64, f64, f64), roots: &[ORoot]) -> Region {
    let r = Region::new(p.0, p.1, -p.2, p.3).expect("valid region");
    clear_region(r, roots)
}

const Y_ORACLE: f64 = 60.0;

fn retarded_case(problem: Problem, roots: Vec<ORoot>, region: (f64, f64, f64, f64)) -> Case {
    let (abscissa, abscissa_u) = oracle_abscissa(&roots);
    Case {
        regions: vec![region_from(region, &roots)],
        problem,
        roots,
        y_oracle: Y_ORACLE,
        abscissa,
        strong_abscissa: abscissa,
        abscissa_u,
        chain: None,
    }
}

#[derive(Debug, Clone)]
struct ProductParams {
    tau: f64,
    factors: Vec<(f64, f64)>,
    region: (f64, f64, f64, f64),
}

fn product_strategy() -> impl Strategy<Value = ProductParams> {
    (
        tau_strategy(),
        prop::collection::vec(factor_strategy(), 1..=3),
        region_strategy(),
    )
        .prop_map(|(tau, factors, region)| ProductParams {
            tau,
            factors,
            region,
        })
}

fn product_case(p: &ProductParams) -> Option<Case> {
    let mut poly: Poly2 = vec![vec![1.0]];
    let mut roots = Vec::new();
    for &(a, b) in &p.factors {
        poly = mul(&poly, &lambert_factor(a, b));
        roots.extend(scalar_roots(Complex64::new(a, 0.0), b, p.tau, Y_ORACLE));
    }
    let q = to_qp(&poly, p.tau);
    Some(retarded_case(
        Problem::from_quasi_polynomial(q),
        roots,
        p.region,
    ))
}

#[test]
fn products_of_scalar_factors() {
    run("products", 12, 1.0, product_strategy(), product_case);
}

#[derive(Debug, Clone)]
struct SystemParams {
    tau: f64,
    blocks: Vec<(f64, f64)>,
    /// Upper-triangular couplings (A0 and A1 entries), in units of 1/64.
    coupling: Vec<(i32, i32)>,
    /// Exact shears `(i, j, m)`: `T = I + m e_i e_j^T`.
    shears: Vec<(usize, usize, i32)>,
    /// A rotation angle in the plane (0, 1) applied last (rounded: slack 1e-9), or none.
    rotation: Option<f64>,
    region: (f64, f64, f64, f64),
}

fn system_strategy() -> impl Strategy<Value = SystemParams> {
    (
        tau_strategy(),
        prop::collection::vec(factor_strategy(), 1..=4),
        prop::collection::vec((-64i32..=64, -64i32..=64), 6),
        prop::collection::vec((0usize..4, 0usize..4, -2i32..=2), 0..=3),
        prop::option::of(0.0..PI),
        region_strategy(),
    )
        .prop_map(
            |(tau, blocks, coupling, shears, rotation, region)| SystemParams {
                tau,
                blocks,
                coupling,
                shears,
                rotation,
                region,
            },
        )
}

fn similarity(t: &DMatrix<f64>, t_inv: &DMatrix<f64>, a: &DMatrix<f64>) -> DMatrix<f64> {
    t * a * t_inv
}

fn system_case(p: &SystemParams) -> Option<Case> {
    let n = p.blocks.len();
    let mut a0 = DMatrix::<f64>::zeros(n, n);
    let mut a1 = DMatrix::<f64>::zeros(n, n);
    let mut roots = Vec::new();
    for (i, &(a, b)) in p.blocks.iter().enumerate() {
        a0[(i, i)] = a;
        a1[(i, i)] = b;
        roots.extend(scalar_roots(Complex64::new(a, 0.0), b, p.tau, Y_ORACLE));
    }
    let mut c = p.coupling.iter();
    for i in 0..n {
        for j in i + 1..n {
            let &(x, y) = c.next().expect("six couplings");
            a0[(i, j)] = x as f64 / 64.0;
            a1[(i, j)] = y as f64 / 64.0;
        }
    }
    let mut t = DMatrix::<f64>::identity(n, n);
    let mut t_inv = DMatrix::<f64>::identity(n, n);
    for &(i, j, m) in &p.shears {
        if i >= n || j >= n || i == j || m == 0 {
            continue;
        }
        let mut e = DMatrix::<f64>::identity(n, n);
        e[(i, j)] = m as f64;
        let mut e_inv = DMatrix::<f64>::identity(n, n);
        e_inv[(i, j)] = -(m as f64);
        t = e * t;
        t_inv *= e_inv;
    }
    a0 = similarity(&t, &t_inv, &a0);
    a1 = similarity(&t, &t_inv, &a1);
    if let (Some(theta), true) = (p.rotation, n >= 2) {
        // Rounded: only when the roots are well separated, with an oracle slack of 1e-9.
        let separated = roots
            .iter()
            .enumerate()
            .all(|(i, x)| roots[..i].iter().all(|y| (x.s - y.s).norm() > 1e-2));
        if separated {
            let (sn, cs) = theta.sin_cos();
            let mut g = DMatrix::<f64>::identity(n, n);
            g[(0, 0)] = cs;
            g[(0, 1)] = -sn;
            g[(1, 0)] = sn;
            g[(1, 1)] = cs;
            let gt = g.transpose();
            a0 = similarity(&g, &gt, &a0);
            a1 = similarity(&g, &gt, &a1);
            for r in &mut roots {
                r.u += 1e-9 * (1.0 + r.s.norm());
            }
        }
    }
    let sys = LinearDelaySystem::new(
        a0,
        vec![DelayedTerm {
            tau: p.tau,
            matrix: a1,
        }],
    )
    .expect("valid system");
    Some(retarded_case(Problem::from_system(sys), roots, p.region))
}

#[test]
fn block_triangular_systems() {
    run("systems", 24, 4.0, system_strategy(), system_case);
}

#[derive(Debug, Clone)]
struct ClusterParams {
    tau: f64,
    a: f64,
    b: f64,
    m: usize,
    /// `eps = 10^-e`, or 0.
    eps_exponent: Option<f64>,
    region: (f64, f64, f64, f64),
}

fn cluster_strategy() -> impl Strategy<Value = ClusterParams> {
    (
        tau_strategy(),
        factor_strategy(),
        2usize..=6,
        prop::option::weighted(0.85, 4.0..17.0f64),
        region_strategy(),
    )
        .prop_map(|(tau, (a, b), m, eps_exponent, region)| ClusterParams {
            tau,
            a,
            b,
            m,
            eps_exponent,
            region,
        })
}

/// `x' = (a I + eps P) x + b I x(t - tau)`, `P` the cyclic shift: `det M = d^m - eps^m`,
/// `d(s) = s - a - b e^{-s tau}`, so the roots solve `d(s) = eps omega_k` (`omega_k^m = 1`).
fn cluster_case(p: &ClusterParams) -> Option<Case> {
    let m = p.m;
    let eps = p.eps_exponent.map_or(0.0, |e| 10f64.powf(-e));
    let mut a0 = DMatrix::<f64>::identity(m, m) * p.a;
    for i in 0..m {
        a0[(i, (i + 1) % m)] += eps;
    }
    let a1 = DMatrix::<f64>::identity(m, m) * p.b;
    let mut roots = Vec::new();
    for k in 0..m {
        let omega = Complex64::from_polar(1.0, 2.0 * PI * k as f64 / m as f64);
        let shifted = Complex64::new(p.a, 0.0) + eps * omega;
        let mut r = scalar_roots(shifted, p.b, p.tau, Y_ORACLE + 1.0);
        for o in &mut r {
            // The rounding of a + eps omega (and of eps itself) moves the root by at most this.
            o.u += 4.0 * f64::EPSILON * (p.a.abs() + eps) / d_prime(o.s, p.b, p.tau).max(1e-3);
        }
        roots.extend(r.into_iter().filter(|o| o.s.im.abs() <= Y_ORACLE));
    }
    let sys = LinearDelaySystem::new(
        a0,
        vec![DelayedTerm {
            tau: p.tau,
            matrix: a1,
        }],
    )
    .expect("valid system");
    Some(retarded_case(Problem::from_system(sys), roots, p.region))
}

fn d_prime(s: Complex64, b: f64, tau: f64) -> f64 {
    (1.0 + b * tau * (-s * tau).exp()).norm()
}

#[test]
fn perturbed_clusters() {
    run("clusters", 6, 0.15, cluster_strategy(), cluster_case);
}

#[derive(Debug, Clone)]
enum ZeroParams {
    /// `s - a + a e^{-s tau}` (times another factor), as a quasi-polynomial or a 1x1 system.
    ExactZero {
        tau: f64,
        a: f64,
        other: Option<(f64, f64)>,
        as_system: bool,
        region: (f64, f64, f64, f64),
    },
    /// A system with an `x' = 0` block beside a scalar block.
    ZeroBlock {
        tau: f64,
        block: (f64, f64),
        coupling: (i32, i32),
        region: (f64, f64, f64, f64),
    },
    /// `s + b e^{-s tau}` with `tau = fl(pi / (2 b))`: roots `+- i b` up to the rounding of tau.
    ImaginaryPair {
        b: f64,
        other: Option<(f64, f64)>,
        region: (f64, f64, f64, f64),
    },
}

fn zero_strategy() -> impl Strategy<Value = ZeroParams> {
    prop_oneof![
        (
            tau_strategy(),
            dyadic(-192, 192),
            prop::option::of(factor_strategy()),
            any::<bool>(),
            region_strategy()
        )
            .prop_map(|(tau, a, other, as_system, region)| ZeroParams::ExactZero {
                tau,
                a,
                other,
                as_system,
                region
            }),
        (
            tau_strategy(),
            factor_strategy(),
            (-64i32..=64, -64i32..=64),
            region_strategy()
        )
            .prop_map(|(tau, block, coupling, region)| ZeroParams::ZeroBlock {
                tau,
                block,
                coupling,
                region
            }),
        (
            dyadic(16, 256),
            prop::option::of(factor_strategy()),
            region_strategy()
        )
            .prop_map(|(b, other, region)| ZeroParams::ImaginaryPair { b, other, region }),
    ]
}

/// `fl(tau) - pi / (2 b)`, to first order exact: `pi = PI + PI_LO` in double-double.
fn tau_rounding(b: f64, tau: f64) -> f64 {
    const PI_LO: f64 = 1.224_646_799_147_353_2e-16;
    let r = (2.0 * b).mul_add(tau, -PI);
    (r - PI_LO) / (2.0 * b)
}

fn zero_case(p: &ZeroParams) -> Option<Case> {
    match *p {
        ZeroParams::ExactZero {
            tau,
            a,
            other,
            as_system,
            region,
        } => {
            if a == 0.0 {
                return None;
            }
            let mut roots = scalar_roots(Complex64::new(a, 0.0), -a, tau, Y_ORACLE);
            assert!(roots.iter().any(|r| r.s == Complex64::new(0.0, 0.0)));
            let problem = if as_system {
                let (n, ob) = match other {
                    Some(_) => (2, other),
                    None => (1, None),
                };
                let mut a0 = DMatrix::<f64>::zeros(n, n);
                let mut a1 = DMatrix::<f64>::zeros(n, n);
                a0[(0, 0)] = a;
                a1[(0, 0)] = -a;
                if let Some((oa, obb)) = ob {
                    a0[(1, 1)] = oa;
                    a1[(1, 1)] = obb;
                    a0[(0, 1)] = 0.5;
                    roots.extend(scalar_roots(Complex64::new(oa, 0.0), obb, tau, Y_ORACLE));
                }
                Problem::from_system(
                    LinearDelaySystem::new(a0, vec![DelayedTerm { tau, matrix: a1 }]).ok()?,
                )
            } else {
                let mut poly = lambert_factor(a, -a);
                if let Some((oa, ob)) = other {
                    poly = mul(&poly, &lambert_factor(oa, ob));
                    roots.extend(scalar_roots(Complex64::new(oa, 0.0), ob, tau, Y_ORACLE));
                }
                Problem::from_quasi_polynomial(to_qp(&poly, tau))
            };
            let mut case = retarded_case(problem, roots, region);
            case.abscissa = case.abscissa.max(0.0);
            case.strong_abscissa = case.abscissa;
            Some(case)
        }
        ZeroParams::ZeroBlock {
            tau,
            block: (a, b),
            coupling,
            region,
        } => {
            let mut a0 = DMatrix::<f64>::zeros(2, 2);
            let mut a1 = DMatrix::<f64>::zeros(2, 2);
            a0[(1, 1)] = a;
            a1[(1, 1)] = b;
            a0[(0, 1)] = coupling.0 as f64 / 64.0;
            a1[(0, 1)] = coupling.1 as f64 / 64.0;
            let mut roots = vec![ORoot {
                s: Complex64::new(0.0, 0.0),
                u: 0.0,
            }];
            roots.extend(scalar_roots(Complex64::new(a, 0.0), b, tau, Y_ORACLE));
            let sys = LinearDelaySystem::new(a0, vec![DelayedTerm { tau, matrix: a1 }]).ok()?;
            let mut case = retarded_case(Problem::from_system(sys), roots, region);
            case.abscissa = case.abscissa.max(0.0);
            case.strong_abscissa = case.abscissa;
            Some(case)
        }
        ZeroParams::ImaginaryPair { b, other, region } => {
            let tau = PI / (2.0 * b);
            let mut roots = scalar_roots(Complex64::new(0.0, 0.0), -b, tau, Y_ORACLE);
            // The pair +- i b moves by d s / d tau = b^2 / (1 + i pi / 2) per unit of tau.
            let ds = Complex64::new(b * b, 0.0) / Complex64::new(1.0, PI / 2.0);
            let dtau = tau_rounding(b, tau);
            let pair_re = ds.re * dtau;
            for r in &mut roots {
                if (r.s.im.abs() - b).abs() < 1e-6 && r.s.re.abs() < 1e-6 {
                    r.s = Complex64::new(pair_re, r.s.im.signum() * (b + ds.im * dtau));
                    r.u = 1e-15 * (1.0 + b);
                }
            }
            let mut poly = lambert_factor(0.0, -b);
            let mut others = Vec::new();
            if let Some((oa, ob)) = other {
                poly = mul(&poly, &lambert_factor(oa, ob));
                others = scalar_roots(Complex64::new(oa, 0.0), ob, tau, Y_ORACLE);
            }
            let (other_abscissa, other_u) = oracle_abscissa(&others);
            roots.extend(others);
            let mut case = retarded_case(
                Problem::from_quasi_polynomial(to_qp(&poly, tau)),
                roots,
                region,
            );
            // The pair's real part is known to far below rounding; the other factor's roots
            // (an exact 0 when oa = -ob) are compared with it.
            if other_abscissa - other_u > pair_re || other_abscissa == 0.0 {
                case.abscissa = other_abscissa.max(pair_re);
                case.abscissa_u = if other_abscissa > pair_re {
                    other_u
                } else {
                    0.0
                };
            } else if other_abscissa + other_u < pair_re {
                case.abscissa = pair_re;
                case.abscissa_u = 0.0;
            } else {
                return None; // too close to tell
            }
            case.strong_abscissa = case.abscissa;
            Some(case)
        }
    }
}

#[test]
fn exact_zero_and_imaginary_roots() {
    run("zero-and-imaginary", 24, 4.0, zero_strategy(), zero_case);
}

#[derive(Debug, Clone)]
struct NeutralParams {
    tau: f64,
    /// Retarded factors `s - a - b E` (at least one, else the polynomial factor `s - a`).
    factors: Vec<(f64, f64)>,
    /// `D(E) = prod (1 + c_i E)`: one factor (one delayed leading term) or two (two).
    chain: Vec<i32>,
    region: (f64, f64, f64, f64),
    /// A second region high up the chains: `im_min` of it.
    high: f64,
}

fn neutral_strategy() -> impl Strategy<Value = NeutralParams> {
    let c = prop_oneof![-256i32..=-8, 8i32..=256];
    (
        tau_strategy(),
        prop::collection::vec(factor_strategy(), 1..=2),
        prop::collection::vec(c, 1..=2),
        region_strategy(),
        30.0..300.0f64,
    )
        .prop_map(|(tau, factors, chain, region, high)| NeutralParams {
            tau,
            factors,
            chain,
            region,
            high,
        })
}

/// The roots of `1 + c e^{-s tau}`: `s = (ln|c| + i theta_k) / tau`, `theta = pi (2k + 1)` for
/// `c > 0`, `2 pi k` for `c < 0`, `|Im s| <= y_max`.
fn chain_roots(c: f64, tau: f64, y_max: f64) -> Vec<ORoot> {
    let x = c.abs().ln() / tau;
    let offset = if c > 0.0 { PI } else { 0.0 };
    let k_max = (y_max * tau / (2.0 * PI)).ceil() as i64 + 1;
    (-k_max..=k_max)
        .map(|k| Complex64::new(x, (offset + 2.0 * PI * k as f64) / tau))
        .filter(|s| s.im.abs() <= y_max)
        .map(|s| ORoot {
            s,
            u: 1e-13 * (1.0 + s.norm()),
        })
        .collect()
}

fn neutral_case(p: &NeutralParams) -> Option<Case> {
    let y_high = p.high + 12.0;
    let mut poly: Poly2 = vec![vec![1.0]];
    let mut roots = Vec::new();
    for &(a, b) in &p.factors {
        poly = mul(&poly, &lambert_factor(a, b));
        roots.extend(scalar_roots(Complex64::new(a, 0.0), b, p.tau, y_high));
    }
    let mut sup = f64::NEG_INFINITY;
    let mut d: Poly2 = vec![vec![1.0]];
    for &ci in &p.chain {
        let c = ci as f64 / 64.0;
        d = mul(&d, &vec![vec![1.0], vec![c]]);
        roots.extend(chain_roots(c, p.tau, y_high));
        sup = sup.max(c.abs().ln() / p.tau);
    }
    poly = mul(&poly, &d);
    let q = to_qp(&poly, p.tau);
    // The strong chain bound: sum_j |d_j| x^j = 1 with x = e^{-c tau}, from D's coefficients.
    let dj: Vec<f64> = d.iter().map(|r| r[0].abs()).collect();
    let strong = match dj.len() {
        2 => dj[1].ln() / p.tau,
        3 => {
            // |d_2| x^2 + |d_1| x - 1 = 0.
            let x = 2.0 / (dj[1] + (dj[1] * dj[1] + 4.0 * dj[2]).sqrt());
            -x.ln() / p.tau
        }
        _ => unreachable!(),
    };
    let (ret, _) = oracle_abscissa(
        &roots
            .iter()
            .copied()
            .filter(|o| o.s.re > sup + 1e-9 || o.s.re < sup - 1e-9)
            .collect::<Vec<_>>(),
    );
    let abscissa = ret.max(sup);
    let strong_abscissa = ret.max(strong);
    let low = region_from(p.region, &roots);
    let high = clear_region(
        Region::new(sup - 2.0, sup + 1.5, p.high, p.high + 10.0).expect("valid region"),
        &roots,
    );
    Some(Case {
        problem: Problem::from_quasi_polynomial(q),
        regions: vec![low, high],
        roots,
        y_oracle: y_high,
        abscissa,
        strong_abscissa,
        abscissa_u: 1e-12,
        chain: Some((sup, p.chain.len() == 1)),
    })
}

#[test]
fn neutral_problems() {
    run("neutral", 8, 0.75, neutral_strategy(), neutral_case);
}

/// Incommensurate delays: `D(s) = 1 + c_1 e^{-s tau_1} + c_2 e^{-s tau_2}` has no closed-form
/// roots, but the chain bound must lie right of every root of `D`, found here by Newton's
/// method on `D` far up the imaginary axis, and must equal the solution of
/// `|c_1| e^{-c tau_1} + |c_2| e^{-c tau_2} = 1`.
#[test]
fn chain_bound_with_several_delays() {
    let strategy = (
        0.2..2.0f64,
        1.05..3.0f64,
        prop_oneof![-4.0..-0.1f64, 0.1..4.0f64],
        prop_oneof![-4.0..-0.1f64, 0.1..4.0f64],
    );
    let n = cases(64, 1.0);
    let config = Config {
        cases: n,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct(
            "tests/honesty-regressions/proptest-regressions.txt",
        ))),
        ..Config::default()
    };
    let mut runner = runner(config);
    let found = std::cell::Cell::new(0u64);
    let result = runner.run(&strategy, |(t1, ratio, c1, c2)| {
        let t2 = t1 * ratio * std::f64::consts::SQRT_2.fract().mul_add(1e-3, 1.0);
        let q = QuasiPolynomial::new(
            vec![0.0, t1, t2],
            vec![vec![-1.0, 1.0], vec![-c1, c1], vec![-c2, c2]],
        )
        .expect("valid");
        let (c, exact) = chain_bound(&q).expect("neutral");
        // Delays that read as rationally independent: the torus bound is the nominal one.
        prop_assert!(exact);
        let g = |x: f64| c1.abs() * (-x * t1).exp() + c2.abs() * (-x * t2).exp() - 1.0;
        prop_assert!(g(c) <= 1e-12, "g(chain bound {c}) = {} > 0", g(c));
        prop_assert!(
            g(c - 1e-9 * (1.0 + c.abs())) > 0.0,
            "chain bound {c} is not the root of g"
        );
        // Roots of D far up: Newton from many starts.
        for k in 0..40 {
            let mut s = Complex64::new(c, 50.0 + 250.0 * k as f64);
            let mut ok = false;
            for _ in 0..60 {
                let e1 = (-s * t1).exp();
                let e2 = (-s * t2).exp();
                let d = 1.0 + c1 * e1 + c2 * e2;
                let dd = -t1 * c1 * e1 - t2 * c2 * e2;
                let step = d / dd;
                if !step.is_finite() {
                    break;
                }
                s -= step;
                if step.norm() <= 1e-14 * (1.0 + s.norm()) {
                    ok = true;
                    break;
                }
            }
            if ok {
                found.set(found.get() + 1);
                prop_assert!(
                    s.re <= c + 1e-9,
                    "root {s} of D right of the chain bound {c}"
                );
            }
        }
        Ok(())
    });
    eprintln!(
        "honesty chain bound: {n} cases, {} roots of D checked",
        found.get()
    );
    if let Err(e) = result {
        panic!("chain bound: {e}");
    }
    assert!(found.get() > 0, "no root of D was found to check against");
}

// ---------------------------------------------------------------------------------------------
// Tests of the oracle itself (so that the properties above can fail only for the crate).

#[test]
fn oracle_roots_solve_their_factor() {
    for &(a, b, tau) in &[
        (0.5, -1.0, 1.0),
        (-1.0, 2.0, 0.25),
        (2.0, -2.0, 0.5),
        (0.0, -1.0, PI / 2.0),
    ] {
        let roots = scalar_roots(Complex64::new(a, 0.0), b, tau, 30.0);
        assert!(!roots.is_empty());
        for o in &roots {
            let f = o.s - a - b * (-o.s * tau).exp();
            assert!(
                f.norm() <= 1e-9 * (1.0 + o.s.norm()),
                "{a} {b} {tau}: {}",
                o.s
            );
        }
        // Roots come in conjugate pairs.
        for o in &roots {
            assert!(roots
                .iter()
                .any(|p| (p.s - o.s.conj()).norm() <= 1e-9 + o.u + p.u));
        }
    }
    // s + e^{-s pi / 2}: +- i exactly; tau rounding is below 1e-16.
    let d = tau_rounding(1.0, PI / 2.0);
    assert!(d != 0.0 && d.abs() < 1e-15);
    // 2 x 2 cyclic cluster: det = d^2 - eps^2.
    let p = ClusterParams {
        tau: 1.0,
        a: -1.0,
        b: 0.5,
        m: 2,
        eps_exponent: Some(4.0),
        region: (-2.0, 1.0, 1.0, 1.0),
    };
    let case = cluster_case(&p).unwrap();
    let sys = case.problem.system().unwrap();
    for o in &case.roots {
        let det = sys.characteristic_determinant(o.s);
        let scale = (o.s.norm() + 2.0).powi(2);
        assert!(det.norm() <= 1e-12 * scale, "{}: det {det}", o.s);
    }
}

// ---------------------------------------------------------------------------------------------
// Regressions: failures found by the properties above, with their exact inputs.

/// `s - a - b e^{-s tau}` products: `polish_all` may return more roots than starts (a start
/// that separates into close roots), and `starts.len() - polished.len()` overflows
/// (`spectral.rs`, `newton.rs`): a panic with overflow checks on.
#[test]
fn regression_spectral_more_roots_than_starts() {
    let p = ProductParams {
        tau: 0.578125,
        factors: vec![
            (-1.921875, -1.953125),
            (-2.65625, -1.78125),
            (0.078125, 0.0),
        ],
        region: (
            -1.0921583999027216,
            2.7077937567331034,
            19.724749054337444,
            8.199000933403214,
        ),
    };
    let case = product_case(&p).unwrap();
    eprintln!("{:?}\n{:?}", case.problem.quasi_polynomial(), case.regions);
    let counters = Counters::new();
    for name in finder_names() {
        eprintln!("{name}");
        check_finder(&case, name, &case.regions[0], &counters).unwrap();
    }
}

/// A fivefold exact cluster `(s + 1.5 e^{-1.0625 s})^5` as a diagonal system: the rightmost
/// search with QPmR candidates took 18.9 s in the test profile.
#[test]
fn regression_fivefold_cluster_rightmost_time() {
    let p = ClusterParams {
        tau: 1.0625,
        a: 0.0,
        b: -1.5,
        m: 5,
        eps_exponent: None,
        region: (-0.3, 0.3, 0.5, 0.5),
    };
    let case = cluster_case(&p).unwrap();
    regress_time(&case);
}

/// `(s + 1 - e^{-s} / 4) (1 + 0.90625 e^{-s})^2`: every root has `Re s <= ln 0.90625 < 0` (the
/// chains of the squared factor lie on that line, the retarded factor's roots left of it), so
/// the problem is exponentially stable; but the chain bound of `1 + 1.8125 E + 0.8212890625 E^2`
/// is `0.78` on the torus (the strong abscissa: not stable under perturbations of the delays
/// `1, 2`), while the exact (commensurate) chain bound is `ln 0.90625`: the verdict must not be
/// "unstable".
#[test]
fn regression_neutral_commensurate_verdict() {
    let p = NeutralParams {
        tau: 1.0,
        factors: vec![(-1.0, 0.25)],
        chain: vec![58, 58],
        region: (-2.0, 1.0, 5.0, 5.0),
        high: 50.0,
    };
    let case = neutral_case(&p).unwrap();
    eprintln!(
        "abscissa {} strong {} chain bound {:?}",
        case.abscissa,
        case.strong_abscissa,
        case.problem.chain_bound()
    );
    assert!(case.abscissa < 0.0 && case.strong_abscissa > 0.0);
    let counters = Counters::new();
    for source in [CandidateSource::Collocation, CandidateSource::Qpmr] {
        let r = rightmost_with_guesses(
            &case.problem,
            &[],
            &RightmostOptions {
                source,
                ..Default::default()
            },
        )
        .unwrap();
        eprintln!(
            "{source:?}: {:?} {} {} +- {}",
            r.stable, r.verdict, r.abscissa, r.abscissa_error
        );
        check_rightmost(&case, source, &counters).unwrap();
    }
}

/// Runs every property on `case` and asserts that no call took longer than [`SLOW`].
fn regress_time(case: &Case) {
    let counters = Counters::new();
    check_case(case, &counters).unwrap();
    assert_eq!(
        counters.slow.load(Ordering::Relaxed),
        0,
        "a call took longer than {SLOW:?}"
    );
}

/// A 4 x 4 block-triangular system under a rotation: the rightmost search with QPmR
/// candidates took 20.7 s (release, shared machine).
#[test]
fn regression_system_rightmost_qpmr_time() {
    let p = SystemParams {
        tau: 0.25,
        blocks: vec![
            (-2.484375, 1.109375),
            (-1.546875, 1.671875),
            (-1.53125, 1.65625),
            (-2.03125, 2.09375),
        ],
        coupling: vec![(3, 43), (-22, 64), (33, 25), (51, 49), (14, -59), (19, -1)],
        shears: vec![(0, 2, 0)],
        rotation: Some(2.713764181314464),
        region: (
            -3.20090512446847,
            2.023920146826606,
            6.235501807792641,
            19.938039587106847,
        ),
    };
    regress_time(&system_case(&p).unwrap());
}

/// A neutral problem with one delayed leading term (`c = -63/64`, chains on
/// `Re s = ln(63/64) / 1.171875`): the rightmost search with collocation candidates (which
/// falls back to QPmR) took 23.0 s (release, shared machine).
#[test]
fn regression_neutral_rightmost_time() {
    let p = NeutralParams {
        tau: 1.171875,
        factors: vec![(-1.796875, -2.765625), (-2.375, -2.484375)],
        chain: vec![-63],
        region: (
            -1.9274124705752194,
            0.5584044103558975,
            18.569622349017553,
            7.663060120046954,
        ),
        high: 285.6877792341986,
    };
    regress_time(&neutral_case(&p).unwrap());
}

/// A sixfold cluster split by `eps = 1.13e-11`: QPmR on the region took 34.3 s (release).
#[test]
fn regression_sixfold_cluster_qpmr_time() {
    let p = ClusterParams {
        tau: 1.0625,
        a: -2.109375,
        b: -2.390625,
        m: 6,
        eps_exponent: Some(10.946981505131344),
        region: (
            -1.9663650402229789,
            1.5543187605927762,
            19.252277142633506,
            1.5778638870720836,
        ),
    };
    regress_time(&cluster_case(&p).unwrap());
}

/// A neutral problem whose second region lies far up the chains (`Im ~ 210`): QPmR certified
/// two simple roots 5e-5 apart whose error bounds (1.3e-10) missed the oracle's root by 5e-10,
/// because the rounding floor left out the phase error of `e^{-s tau}` (`eps |s| tau`).
#[test]
fn regression_neutral_far_up_the_chain_error_bound() {
    let p = NeutralParams {
        tau: 2.890625,
        factors: vec![(1.03125, 2.796875), (1.0625, 2.796875)],
        chain: vec![8, -28],
        region: (
            -0.8967054526664798,
            3.827808080005109,
            3.214524690998453,
            11.765924220500095,
        ),
        high: 205.32631210635392,
    };
    regress_time(&neutral_case(&p).unwrap());
}
