//! Measures the accuracy of every method against independent oracles (docs/accuracy.md).
//!
//! `cargo run --release -p dde-spectral --example accuracy`
use nalgebra::DMatrix;
use spectral::lambert_w::lambert_w;
use spectral::roots::newton::newton;
use spectral::roots::{rightmost, NewtonFinder, NewtonOptions, Qpmr, SpectralFinder};
use spectral::{
    Complex64, DelayedTerm, LinearDelaySystem, Problem, QuasiPolynomial, Region, RootFinder,
};

fn coupled(wbar: f64, extended: bool) -> LinearDelaySystem {
    let (ka, ba, ja, k1, b1, j1) = (320.0, 0.01, 0.009, 6420.0, 90.0, 0.045);
    let w = wbar * f64::sqrt(ka / ja);
    let two_pi = 2.0 * std::f64::consts::PI;
    let (gp, gv, tau) = if extended {
        (ka - ja * w * w, ba, two_pi / w)
    } else {
        let gv = ((ba * w).powi(2) + (ka - ja * w * w).powi(2)).sqrt() / w;
        (0.0, gv, (f64::atan2(ka - ja * w * w, ba * w) + two_pi) / w)
    };
    #[rustfmt::skip]
    let a0 = DMatrix::from_row_slice(4, 4, &[
        0.0, 1.0, 0.0, 0.0,
        -(ka - gp) / ja, -ba / ja, ka / ja, ba / ja,
        0.0, 0.0, 0.0, 1.0,
        (ka - gp) / j1, ba / j1, -(ka + k1) / j1, -(ba + b1) / j1,
    ]);
    let mut a1 = DMatrix::zeros(4, 4);
    a1[(1, 1)] = gv / ja;
    a1[(3, 1)] = -gv / j1;
    LinearDelaySystem::new(a0, vec![DelayedTerm { tau, matrix: a1 }]).unwrap()
}

fn main() {
    // 1. Scalar x' = a x + b x(t - tau) against Lambert W.
    let cases = [
        (0.0, -1.0, 1.0),
        (-1.0, 0.5, 2.0),
        (0.5, -2.0, 0.7),
        (-2.0, -3.0, 0.3),
        (1.0, 1.0, 1.0),
        (0.0, -0.2, 5.0),
        (-0.5, 2.0, 1.5),
    ];
    let region = Region::new(-6.0, 3.0, 0.0, 40.0).unwrap();
    let names = ["qpmr", "spectral", "newton"];
    let mut worst = [0.0f64; 3];
    let mut total_roots = 0;
    for &(a, b, tau) in &cases {
        let q = QuasiPolynomial::new(vec![0.0, tau], vec![vec![-a, 1.0], vec![-b]]).unwrap();
        let p = Problem::from_quasi_polynomial(q);
        let z = Complex64::new(b * tau * (-a * tau).exp(), 0.0);
        let exact: Vec<Complex64> = (-40..=40).map(|k| a + lambert_w(k, z) / tau).collect();
        let finders: [Box<dyn RootFinder>; 3] = [
            Box::new(Qpmr::default()),
            Box::new(SpectralFinder::default()),
            Box::new(NewtonFinder::default()),
        ];
        for (i, f) in finders.iter().enumerate() {
            let r = f.find(&p, &region).unwrap();
            assert!(r.certified);
            if i == 0 {
                total_roots += r.roots.len();
            }
            for root in &r.roots {
                let e = exact
                    .iter()
                    .map(|x| (x - root.value).norm() / (1.0 + x.norm()))
                    .fold(f64::INFINITY, f64::min);
                worst[i] = worst[i].max(e);
            }
        }
    }
    println!(
        "## Scalar DDE vs Lambert W ({} cases, {total_roots} roots)",
        cases.len()
    );
    for (n, w) in names.iter().zip(worst) {
        println!("- {n}: max |s - s_exact| / (1 + |s_exact|) = {w:.1e}");
    }

    // 2. Double root of lambda - 1 + e^{-lambda} at 0.
    let q = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![-1.0, 1.0], vec![1.0]]).unwrap();
    let p = Problem::from_quasi_polynomial(q.clone());
    let r = Region::new(-3.0, 1.0, -1.0, 20.0).unwrap();
    println!("## Double root at 0 of lambda - 1 + e^(-lambda)");
    for name in ["qpmr", "spectral", "newton"] {
        let res = spectral::finder_by_name(name)
            .unwrap()
            .find(&p, &r)
            .unwrap();
        let z = res.roots.iter().find(|x| x.value.norm() < 1e-3).unwrap();
        println!(
            "- {name}: |s| = {:.1e}, multiplicity {}",
            z.value.norm(),
            z.multiplicity
        );
    }

    // 3. Coupled system: QPmR vs spectral + Newton, and the rightmost root.
    println!("## Coupled system, region [-200, 20] x [0, 3000]");
    let region = Region::new(-200.0, 20.0, 0.0, 3000.0).unwrap();
    for &wbar in &[0.5, 1.0, 2.67] {
        for extended in [false, true] {
            let problem = Problem::from_system(coupled(wbar, extended));
            let a = Qpmr::default().find(&problem, &region).unwrap();
            let b = NewtonFinder::refining(Box::new(SpectralFinder::default()))
                .find(&problem, &region)
                .unwrap();
            let diff = a
                .roots
                .iter()
                .zip(&b.roots)
                .map(|(x, y)| (x.value - y.value).norm() / (1.0 + x.value.norm()))
                .fold(0.0, f64::max);
            let res = a.roots.iter().map(|x| x.residual).fold(0.0, f64::max);
            let rm = rightmost(&problem, &Default::default()).unwrap();
            let around = Region::new(rm.abscissa - 50.0, rm.abscissa + 50.0, 0.0, 3000.0).unwrap();
            let reference = Qpmr::default().find(&problem, &around).unwrap();
            let rm_err =
                (rm.rightmost.expect("rightmost root").value - reference.roots[0].value).norm();
            println!(
                "- wbar {wbar} {}: {} roots, both certified {}, max rel. difference {diff:.1e}, \
                 max residual {res:.1e}; rightmost {:.6} (certified {}) differs from QPmR's (on [a-50, a+50] x [0, 3000]) by {rm_err:.1e}",
                if extended { "extended" } else { "classical" },
                a.roots.len(),
                a.certified && b.certified,
                rm.rightmost.expect("rightmost root").value,
                rm.certified
            );
        }
    }

    // 4. Spectral convergence of the collocation in N (rightmost root, extended, wbar = 1).
    println!("## Collocation error of the rightmost root in N (extended, wbar = 1)");
    let sys = coupled(1.0, true);
    let q = sys.characteristic_quasi_polynomial();
    let fine = spectral::collocation::generator_eigenvalues(&sys, 40).unwrap();
    let s0 = fine
        .iter()
        .copied()
        .filter(|e| e.im > 0.0)
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .unwrap();
    let reference = newton(&q, s0, &NewtonOptions::default())
        .root()
        .unwrap()
        .value;
    for n in [2usize, 4, 6, 8, 10, 12, 16, 20] {
        let e = spectral::collocation::generator_eigenvalues(&sys, n)
            .unwrap()
            .iter()
            .map(|e| (e - reference).norm())
            .fold(f64::INFINITY, f64::min);
        println!("- N = {n:2}: |lambda_N - lambda| = {e:.2e}");
    }
}
