//! Tune the extended delayed resonator at 15 Hz (the paper's Table 2 row), then certify the
//! coupled system's stability by its rightmost characteristic root, with both root-finding
//! methods: their candidates are independent, so agreement is a check.
//!
//! `cargo run --example tune_and_certify`

use std::f64::consts::PI;

use spectral::roots::Problem;
use torsional_dr::coupled::CoupledSystem;
use torsional_dr::stability::{abscissa, AbscissaMethod};
use torsional_dr::tuning::{tune, Variant};
use torsional_dr::Parameters;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let p = Parameters::TABLE_1;
    let t = tune(&p, Variant::Extended, 2.0 * PI * 15.0, 1.0, 2)?;
    println!(
        "extended DR at 15 Hz: g_p = {:.3} N m/rad, g_v = {} N m s/rad, tau = {:.6} s",
        t.g_p, t.g_v, t.tau
    );
    let problem = Problem::from_system(CoupledSystem::new(p, t).linear_system());
    for method in [AbscissaMethod::Spectral, AbscissaMethod::Qpmr] {
        let a = abscissa(&problem, method)?;
        println!(
            "{method:?}: abscissa {:.12} +- {:.1e}, certified {}, stable {:?}",
            a.abscissa, a.abscissa_error, a.certified, a.stable
        );
        // README, "A worked example": -1.123366035449838.
        assert!((a.abscissa + 1.123366035449838).abs() < 1e-9);
    }
    Ok(())
}
