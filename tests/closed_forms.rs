//! Parameter studies against closed forms (to 1e-8): the Hayes equation's stability region and
//! the delayed-feedback oscillator's stability windows in the delay.

use std::f64::consts::PI;

use num_complex::Complex64;
use spectral::roots::Problem;
use spectral::QuasiPolynomial;
use torsional_dr::study::boundary::{CurveKind, TraceOptions};
use torsional_dr::study::chart::{chart, Axis};
use torsional_dr::study::sweep::{sweep, SweepOptions};
use torsional_dr::Error;

/// Hayes: `x' = a x + b x(t - 1)`, `h(s) = s - a - b e^{-s}`.
fn hayes(a: f64, b: f64) -> Result<Option<Problem>, Error> {
    let q = QuasiPolynomial::new(vec![0.0, 1.0], vec![vec![-a, 1.0], vec![-b]])?;
    Ok(Some(Problem::from_quasi_polynomial(q)))
}

const ZETA: f64 = 0.05;

/// `x'' + 2 zeta x' + x = -k x(t - tau)`: `h(s) = s^2 + 2 zeta s + 1 + k e^{-s tau}`.
fn oscillator(tau: f64, k: f64) -> Result<Option<Problem>, Error> {
    let q = QuasiPolynomial::new(vec![0.0, tau], vec![vec![1.0, 2.0 * ZETA, 1.0], vec![k]])?;
    Ok(Some(Problem::from_quasi_polynomial(q)))
}

/// The crossing frequencies `omega_+ > omega_-` of the oscillator at gain `k`:
/// `|1 - omega^2 + 2 i zeta omega| = k`.
fn crossing_frequencies(k: f64) -> (f64, f64) {
    let c = 1.0 - 2.0 * ZETA * ZETA;
    let d = (c * c - (1.0 - k * k)).sqrt();
    ((c + d).sqrt(), (c - d).sqrt())
}

/// The phase `omega tau mod 2 pi` at a crossing: `k e^{-i omega tau} = -(1 - omega^2 + 2 i zeta omega)`.
fn crossing_phase(omega: f64) -> f64 {
    let z = -Complex64::new(1.0 - omega * omega, 2.0 * ZETA * omega);
    (-z.arg()).rem_euclid(2.0 * PI)
}

#[test]
fn oscillator_stability_windows_in_tau_match_the_crossing_frequencies() {
    let k = 0.5;
    let (wp, wm) = crossing_frequencies(k);
    let family = |tau: f64| oscillator(tau, k);
    let s = sweep(&family, 0.01, 40.0, 400, &SweepOptions::default()).unwrap();
    // Closed form: the delays of each family, tau_n = (theta + 2 pi n) / omega.
    let taus = |w: f64| -> Vec<f64> {
        (0..40)
            .map(|n| (crossing_phase(w) + 2.0 * PI * n as f64) / w)
            .filter(|&t| t < 40.0)
            .collect()
    };
    let (tp, tm) = (taus(wp), taus(wm));
    // Stable windows: [0, tp0), (tm0, tp1), ... while tm_n < tp_{n+1}.
    let mut expected = vec![(0.01, tp[0])];
    for n in 0..tm.len() {
        if n + 1 < tp.len() && tm[n] < tp[n + 1] {
            expected.push((tm[n], tp[n + 1]));
        }
    }
    assert!(expected.len() >= 2, "{expected:?}");
    let got: Vec<[f64; 2]> = s.stable_intervals.iter().map(|i| i.bounds()).collect();
    assert_eq!(got.len(), expected.len(), "{got:?} vs {expected:?}");
    for (g, e) in got.iter().zip(&expected) {
        assert!((g[0] - e.0).abs() < 1e-8, "{g:?} vs {e:?}");
        assert!((g[1] - e.1).abs() < 1e-8, "{g:?} vs {e:?}");
    }
    // The crossings: omega_+ destabilising, omega_- stabilising.
    assert_eq!(s.crossings.len(), 2 * expected.len() - 1);
    for c in &s.crossings {
        assert!(c.confirmed, "{c:?}");
        let (w, dir) = if (c.omega - wp).abs() < 1e-8 {
            (wp, 1)
        } else {
            assert!(
                (c.omega - wm).abs() < 1e-8,
                "{c:?}: omega+ {wp}, omega- {wm}"
            );
            (wm, -1)
        };
        assert_eq!(c.direction, dir, "{c:?}");
        assert!(c.speed.unwrap() * f64::from(dir) > 0.0);
        let n = ((c.value * w - crossing_phase(w)) / (2.0 * PI)).round();
        assert!((c.value - (crossing_phase(w) + 2.0 * PI * n) / w).abs() < 1e-8);
    }
}

#[test]
fn hayes_chart_boundaries_are_the_closed_form_curves() {
    let x = Axis {
        name: "a".into(),
        min: -2.0,
        max: 0.9,
        points: 30,
    };
    let y = Axis {
        name: "b".into(),
        min: -3.0,
        max: 1.5,
        points: 30,
    };
    let c = chart(
        &hayes,
        x,
        y,
        &SweepOptions::default(),
        &TraceOptions::default(),
        &|_| {},
    )
    .unwrap();
    // The grid verdict against the closed form (points near a boundary excepted).
    let mut real = 0;
    let mut hopf = 0;
    for b in &c.boundaries {
        assert!(!b.closed);
        assert!(b.confirmed.iter().all(|&ok| ok), "{b:?}");
        assert!(b.points.len() > 10);
        for p in &b.points {
            let (a, bb, w) = (p[0], p[1], p[2]);
            match b.kind {
                CurveKind::Real => assert!((a + bb).abs() < 1e-8, "{p:?}"),
                CurveKind::Hopf => {
                    assert!((a - w / w.tan()).abs() < 1e-8, "{p:?}");
                    assert!((bb + w / w.sin()).abs() < 1e-8, "{p:?}");
                }
            }
        }
        match b.kind {
            CurveKind::Real => real += 1,
            CurveKind::Hopf => hopf += 1,
        }
        // The curve runs edge to edge.
        for e in [b.points[0], *b.points.last().unwrap()] {
            let on_edge = [e[0] + 2.0, e[0] - 0.9, e[1] + 3.0, e[1] - 1.5]
                .iter()
                .any(|d| d.abs() < 1e-9);
            assert!(
                on_edge || (b.kind == CurveKind::Hopf && e[2] < 0.05),
                "{e:?}"
            );
        }
    }
    assert_eq!(
        (real, hopf),
        (1, 1),
        "{:?}",
        c.boundaries
            .iter()
            .map(|b| (b.kind, b.points.len()))
            .collect::<Vec<_>>()
    );
}

#[test]
fn oscillator_chart_boundaries_satisfy_the_crossing_condition() {
    let x = Axis {
        name: "tau".into(),
        min: 0.5,
        max: 12.0,
        points: 24,
    };
    let y = Axis {
        name: "k".into(),
        min: 0.05,
        max: 0.9,
        points: 24,
    };
    let c = chart(
        &oscillator,
        x,
        y,
        &SweepOptions::default(),
        &TraceOptions::default(),
        &|_| {},
    )
    .unwrap();
    assert!(!c.boundaries.is_empty());
    for b in &c.boundaries {
        assert_eq!(b.kind, CurveKind::Hopf);
        assert!(b.confirmed.iter().all(|&ok| ok));
        for p in &b.points {
            let (tau, k, w) = (p[0], p[1], p[2]);
            let m = Complex64::new(1.0 - w * w, 2.0 * ZETA * w).norm();
            assert!((k - m).abs() < 1e-8, "{p:?}");
            let n = ((w * tau - crossing_phase(w)) / (2.0 * PI)).round();
            assert!(
                (w * tau - crossing_phase(w) - 2.0 * PI * n).abs() < 1e-8,
                "{p:?}"
            );
        }
    }
}

/// `h(s) = s + x^2 + y^2 - 1.1 + 0.1 e^{-s}`: `h(0) = x^2 + y^2 - 1`, a real root crosses zero on
/// the unit circle (unstable inside, stable outside): a closed boundary.
fn circle(x: f64, y: f64) -> Result<Option<Problem>, Error> {
    let q = QuasiPolynomial::new(
        vec![0.0, 1.0],
        vec![vec![x * x + y * y - 1.1, 1.0], vec![0.1]],
    )?;
    Ok(Some(Problem::from_quasi_polynomial(q)))
}

#[test]
fn a_closed_boundary_is_traced_once_and_closed() {
    let x = Axis {
        name: "x".into(),
        min: -2.0,
        max: 2.0,
        points: 21,
    };
    let y = Axis {
        name: "y".into(),
        min: -2.0,
        max: 2.0,
        points: 21,
    };
    let c = chart(
        &circle,
        x,
        y,
        &SweepOptions::default(),
        &TraceOptions::default(),
        &|_| {},
    )
    .unwrap();
    assert_eq!(c.boundaries.len(), 1, "{:?}", c.boundaries);
    let b = &c.boundaries[0];
    assert_eq!(b.kind, CurveKind::Real);
    assert!(b.closed);
    assert!(b.confirmed.iter().all(|&ok| ok));
    assert_eq!(b.points.first(), b.points.last());
    // Around the whole circle: the polar angle covers [0, 2 pi).
    let mut angles: Vec<f64> = b.points.iter().map(|p| p[1].atan2(p[0])).collect();
    angles.sort_by(f64::total_cmp);
    let widest_gap = angles
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold(angles[0] + 2.0 * PI - angles[angles.len() - 1], f64::max);
    assert!(widest_gap < 0.2, "{widest_gap}");
    for p in &b.points {
        assert!((p[0] * p[0] + p[1] * p[1] - 1.0).abs() < 1e-8, "{p:?}");
    }
}
