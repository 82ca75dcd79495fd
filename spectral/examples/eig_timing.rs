//! Times the collocation eigenvalue problem alone for small N (what `rightmost` pays cold).
//!
//! `cargo run --release -p dde-spectral --example eig_timing`
use std::time::Instant;

use nalgebra::DMatrix;
use spectral::{DelayedTerm, LinearDelaySystem};

fn main() {
    let mut a0 = DMatrix::<f64>::zeros(4, 4);
    for i in 0..3 {
        a0[(i, i + 1)] = 1.0;
    }
    a0[(3, 0)] = -5e9;
    a0[(3, 1)] = -7e7;
    a0[(3, 2)] = -2e5;
    a0[(3, 3)] = -2e3;
    let mut a1 = DMatrix::zeros(4, 4);
    a1[(3, 1)] = 1e7;
    let sys = LinearDelaySystem::new(
        a0,
        vec![DelayedTerm {
            tau: 0.07,
            matrix: a1,
        }],
    )
    .unwrap();
    if std::env::var("SEQ").is_ok() {
        faer::set_global_parallelism(faer::Par::Seq);
    }
    let sys = if std::env::var("BAL").is_ok() {
        spectral::roots::balanced_system(&sys)
    } else {
        sys
    };
    println!("{}", sys.a0());
    for n in [6, 8, 10, 12, 16, 24] {
        let reps = 300;
        let t = Instant::now();
        for _ in 0..reps {
            std::hint::black_box(spectral::collocation::generator_eigenvalues(&sys, n).unwrap());
        }
        println!(
            "N = {n:3} (size {:3}): {:.3} ms",
            4 * (n + 1),
            t.elapsed().as_secs_f64() / reps as f64 * 1e3
        );
    }
}
