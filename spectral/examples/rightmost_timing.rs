//! Times the certified rightmost root of the paper's coupled system (classical DR, branch 2, and
//! extended DR, alpha = 1) and reports its accuracy against a QPmR reference.
//!
//! `cargo run --release -p dde-spectral --example rightmost_timing`
use std::time::Instant;

use nalgebra::DMatrix;
use spectral::roots::{rightmost, rightmost_with_guesses, Qpmr, RightmostOptions};
use spectral::{Complex64, DelayedTerm, LinearDelaySystem, Problem, Region, RootFinder};

fn coupled(wbar: f64, extended: bool) -> LinearDelaySystem {
    let (ka, ba, ja, k1, b1, j1) = (320.0, 0.01, 0.009, 6420.0, 90.0, 0.045);
    let w = wbar * f64::sqrt(ka / ja);
    let two_pi = 2.0 * std::f64::consts::PI;
    let (gp, gv, tau) = if extended {
        (ka - ja * w * w, ba, two_pi / w)
    } else {
        let gv = ((ba * w) * (ba * w) + (ka - ja * w * w) * (ka - ja * w * w)).sqrt() / w;
        (0.0, gv, (f64::atan2(ka - ja * w * w, ba * w) + two_pi) / w)
    };
    let a0 = DMatrix::from_row_slice(
        4,
        4,
        &[
            0.0,
            1.0,
            0.0,
            0.0,
            -(ka - gp) / ja,
            -ba / ja,
            ka / ja,
            ba / ja,
            0.0,
            0.0,
            0.0,
            1.0,
            (ka - gp) / j1,
            ba / j1,
            -(ka + k1) / j1,
            -(ba + b1) / j1,
        ],
    );
    let mut a1 = DMatrix::zeros(4, 4);
    a1[(1, 1)] = gv / ja;
    a1[(3, 1)] = -gv / j1;
    LinearDelaySystem::new(a0, vec![DelayedTerm { tau, matrix: a1 }]).unwrap()
}

fn main() {
    let reps = 200;
    println!("| wbar | variant | abscissa | |error| vs QPmR | cold (ms) | warm, from previous roots (ms) |");
    println!("|---|---|---|---|---|---|");
    for &wbar in &[0.5, 0.8, 1.0, 1.5, 2.67] {
        for extended in [false, true] {
            let problem = Problem::from_system(coupled(wbar, extended));
            let opts = RightmostOptions {
                nodes: std::env::var("NODES")
                    .map(|v| v.parse().unwrap())
                    .unwrap_or(RightmostOptions::default().nodes),
                ..Default::default()
            };
            let rm = rightmost(&problem, &opts).unwrap();
            assert!(rm.certified);
            let t = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(rightmost(&problem, &opts).unwrap());
            }
            let cold = t.elapsed().as_secs_f64() / reps as f64 * 1e3;
            let guesses: Vec<Complex64> = rm.located.iter().map(|r| r.value).collect();
            let t = Instant::now();
            for _ in 0..reps {
                std::hint::black_box(rightmost_with_guesses(&problem, &guesses, &opts).unwrap());
            }
            let warm = t.elapsed().as_secs_f64() / reps as f64 * 1e3;
            let region = Region::new(rm.abscissa - 50.0, rm.abscissa + 50.0, 0.0, 3000.0).unwrap();
            let reference = Qpmr::default().find(&problem, &region).unwrap();
            let err =
                (reference.roots[0].value - rm.rightmost.expect("rightmost root").value).norm();
            println!(
                "| {wbar} | {} | {:.12} | {err:.1e} | {cold:.3} | {warm:.3} |",
                if extended { "extended" } else { "classical" },
                rm.abscissa
            );
        }
    }
}
