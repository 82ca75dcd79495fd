//! Every variant of every error enum a subcommand meets, one constructed value each, against the
//! rule of docs/cli.md ("Exit statuses"), written here as numbers: 2 for an error decided by the
//! input alone (malformed files, invalid values, a parameter not in the file, NaN, a negative
//! inertia, an empty region, a step longer than a delay, an unknown method, a size over a limit
//! known before computing), 1 for a numerical failure (no convergence, a budget exhausted by
//! the computation, a singular system).

use std::path::PathBuf;

use super::*;
use crate::cli::CliError;

/// `e`'s status is `expected`, and so is that of the `CliError` made from it (with the message
/// as the error prints, and with a context in front).
fn check(e: &impl ExitStatus, expected: u8) {
    assert_eq!(e.exit_status(), expected, "{e}");
    let c = CliError::from_error(e);
    assert_eq!((c.status, c.message), (expected, e.to_string()));
    let c = CliError::in_context("ctx", e);
    assert_eq!((c.status, c.message), (expected, format!("ctx: {e}")));
}

fn file() -> PathBuf {
    PathBuf::from("p.toml")
}

fn s(text: &str) -> String {
    text.to_string()
}

fn model_errors() -> Vec<(ModelError, u8)> {
    vec![
        (
            ModelError::NonFinite {
                field: s("j_a"),
                value: f64::NAN,
            },
            2,
        ),
        (
            ModelError::NotPositive {
                field: s("j_a"),
                value: -1.0,
                strictly: true,
            },
            2,
        ),
        (
            ModelError::Overflow {
                field: s("b_1"),
                value: 1e308,
                quantity: s("b_1 / j_1"),
            },
            2,
        ),
        (ModelError::BranchZero(0), 2),
        (
            ModelError::NegativeDelayBranch {
                branch: 1,
                omega: 1.0,
                tau: -0.1,
            },
            2,
        ),
        (ModelError::FrequencyChoice, 2),
        (
            ModelError::InvalidRange {
                field: s("wbar"),
                min: 2.0,
                max: 1.0,
            },
            2,
        ),
        (
            ModelError::PointCount {
                field: s("wbar"),
                found: 1,
                max: 10,
            },
            2,
        ),
    ]
}

fn problem_errors() -> Vec<(ProblemError, u8)> {
    vec![
        (
            ProblemError::Io {
                file: file(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            },
            2,
        ),
        (
            ProblemError::Syntax {
                file: file(),
                message: s("unknown field `a00`"),
            },
            2,
        ),
        (
            ProblemError::Invalid {
                file: file(),
                field: s("linear_system.a0"),
                message: s("not square"),
            },
            2,
        ),
        (
            ProblemError::NoDelayBranch {
                file: file(),
                message: s("branch 1 gives tau < 0"),
            },
            2,
        ),
        (
            ProblemError::UnknownParameter {
                file: file(),
                name: s("kk"),
                known: s("k"),
            },
            2,
        ),
        (
            ProblemError::TooLargeForDense {
                file: file(),
                what: s("`dde roots`"),
                dim: 4098,
                limit: 200,
            },
            2,
        ),
        (
            ProblemError::Sections {
                file: file(),
                found: s("none"),
            },
            2,
        ),
    ]
}

fn count_errors() -> Vec<(CountError, u8)> {
    vec![
        (CountError::EdgeOnRoot(s("left")), 1),
        (CountError::SampleBudget(1000), 1),
        (CountError::NotInteger(0.5), 1),
    ]
}

fn spectral_errors() -> Vec<(SpectralError, u8)> {
    let mut v = vec![
        (
            SpectralError::NonFinite {
                what: s("a0[0][0]"),
                value: f64::NAN,
            },
            2,
        ),
        (
            SpectralError::NegativeDelay {
                index: 0,
                value: -1.0,
            },
            2,
        ),
        (
            SpectralError::DimensionMismatch {
                what: s("A_1"),
                expected: 2,
                found: 3,
            },
            2,
        ),
        (SpectralError::ZeroQuasiPolynomial, 2),
        (
            SpectralError::NotSquare {
                what: s("A0"),
                rows: 2,
                cols: 3,
            },
            2,
        ),
        (
            SpectralError::InvalidRegion {
                re_min: 1.0,
                re_max: 0.0,
                im_min: 0.0,
                im_max: 1.0,
                reason: s("empty"),
            },
            2,
        ),
        (
            SpectralError::NotApplicable {
                method: s("spectral"),
                reason: s("the system is neutral"),
            },
            2,
        ),
        // A size over a limit, known from the request before anything is allocated.
        (
            SpectralError::MemoryBudget {
                what: s("the collocation matrix"),
                needed: 1 << 40,
                budget: 1 << 30,
            },
            2,
        ),
        // The method gave up on the work the request needs: a budget exhausted.
        (
            SpectralError::Budget {
                method: s("spectral"),
                what: s("the eigenproblem size"),
                needed: 1e6,
                budget: 1e4,
                reason: s("a tall region"),
            },
            1,
        ),
        (
            SpectralError::ExpansionTooLarge {
                dim: 40,
                delays: 3,
                products: 1e20,
                terms: 1e12,
            },
            2,
        ),
        (
            SpectralError::ExpansionOverflow {
                power: 0,
                delay: 0.0,
                value: f64::INFINITY,
            },
            2,
        ),
        (
            SpectralError::IndexOutOfRange {
                what: s("a0.entries[3]"),
                row: 9,
                col: 0,
                rows: 2,
                cols: 2,
            },
            2,
        ),
        // Structurally singular: a singular system.
        (
            SpectralError::SparseLu {
                what: s("M(s)"),
                reason: s("structurally singular"),
            },
            1,
        ),
        (SpectralError::UnknownMethod(s("bogus")), 2),
        (
            SpectralError::EigenSolver {
                what: s("the collocation matrix"),
                size: 10,
            },
            1,
        ),
        (
            SpectralError::InvalidOption {
                name: s("tol"),
                reason: s("negative"),
            },
            2,
        ),
    ];
    v.extend(
        count_errors()
            .into_iter()
            .map(|(e, st)| (SpectralError::Count(e), st)),
    );
    v
}

fn integrator_errors() -> Vec<(IntegratorError, u8)> {
    vec![
        (IntegratorError::ZeroDimension, 2),
        (
            IntegratorError::InvalidStep {
                what: "dt",
                value: -1.0,
            },
            2,
        ),
        (
            IntegratorError::InvalidInterval {
                t0: 0.0,
                t_end: -1.0,
            },
            2,
        ),
        (
            IntegratorError::HistoryDimension {
                expected: 2,
                found: 3,
            },
            2,
        ),
        (
            IntegratorError::HistoryTooShort {
                start: -0.5,
                end: 0.0,
                needed_start: -1.0,
                needed_end: 0.0,
            },
            2,
        ),
        (
            IntegratorError::InvalidDelay {
                index: 0,
                value: 0.0,
            },
            2,
        ),
        // A step longer than a delay.
        (
            IntegratorError::DelayShorterThanStep {
                index: 0,
                tau: 0.01,
                dt: 0.1,
            },
            2,
        ),
        (
            IntegratorError::InvalidTolerance {
                what: "rtol",
                value: 0.0,
            },
            2,
        ),
        (
            IntegratorError::InvalidOutput {
                reason: s("every = 0"),
            },
            2,
        ),
        (IntegratorError::NonFiniteState { t: 1.0 }, 1),
        (IntegratorError::StepSizeTooSmall { t: 1.0, h: 1e-300 }, 1),
        // More steps than max_steps at the step given: the horizon over the step, an input.
        (
            IntegratorError::TooManySteps {
                max_steps: 10,
                t: 0.0,
            },
            2,
        ),
        (
            IntegratorError::IterationDidNotConverge {
                t: 1.0,
                iterations: 50,
            },
            1,
        ),
        (
            IntegratorError::OutOfRange {
                t: 5.0,
                start: 0.0,
                end: 1.0,
            },
            2,
        ),
        (
            IntegratorError::InvalidSamples {
                reason: s("times not increasing"),
            },
            2,
        ),
        (
            IntegratorError::HistoryTooLarge {
                tau_max: 1e9,
                dt: 1e-9,
                bytes: 1e20,
                budget: 1 << 30,
            },
            2,
        ),
        (
            IntegratorError::TooManyBreakpoints {
                order: 3,
                delays: 10,
                budget: 1000,
            },
            2,
        ),
        // The output could not be written: status 1, as `CliError::output`.
        (
            IntegratorError::OutputStopped {
                reason: s("disk full"),
            },
            1,
        ),
        (
            IntegratorError::InvalidSystem {
                reason: s("NaN entry"),
            },
            2,
        ),
        (
            IntegratorError::UnknownIntegrator {
                name: s("euler"),
                known: s("rk4"),
            },
            2,
        ),
    ]
}

fn expr_errors() -> Vec<(ExprError, u8)> {
    vec![
        (
            ExprError::Parse {
                input: s("1 +"),
                column: 4,
                message: s("expected a term"),
            },
            2,
        ),
        (ExprError::UnknownName { name: s("kk") }, 2),
        (ExprError::NotAState { name: s("k") }, 2),
        (ExprError::DivisionByZero { expr: s("1 / 0") }, 2),
        (
            ExprError::NonFinite {
                expr: s("ln(0)"),
                value: f64::NEG_INFINITY,
            },
            2,
        ),
        (
            ExprError::Cycle {
                cycle: vec![s("a"), s("b"), s("a")],
            },
            2,
        ),
        (ExprError::Reserved { name: s("pi") }, 2),
        (ExprError::WrongType { found: s("array") }, 2),
        (
            ExprError::InField {
                field: s("parameters.a"),
                source: Box::new(ExprError::UnknownName { name: s("kk") }),
            },
            2,
        ),
    ]
}

fn nonlinear_errors() -> Vec<(NonlinearError, u8)> {
    let mut v: Vec<(NonlinearError, u8)> = expr_errors()
        .into_iter()
        .map(|(e, st)| (NonlinearError::Expr(e), st))
        .collect();
    v.extend([
        (
            NonlinearError::Invalid {
                field: s("nonlinear_system.equations"),
                message: s("2 equations for 3 states"),
            },
            2,
        ),
        (
            NonlinearError::Newton {
                guess: vec![0.0],
                iterations: 50,
                residual: 1.0,
                reason: s("singular Jacobian"),
            },
            1,
        ),
        (
            NonlinearError::Linearisation {
                state: vec![1.0],
                message: s("a Jacobian entry is NaN"),
            },
            1,
        ),
    ]);
    v
}

#[test]
fn library_and_model_errors_follow_the_rule() {
    for (e, st) in model_errors() {
        check(&e, st);
        check(&Error::Model(e), st);
    }
    for (e, st) in problem_errors() {
        check(&e, st);
        check(&Error::Problem(e), st);
    }
    for (e, st) in spectral_errors() {
        check(&e, st);
        assert_eq!(e.is_bad_input(), st == 2, "{e}");
        check(&Error::Spectral(e), st);
    }
    check(
        &Error::Solver {
            context: s("the crossing frequency"),
            message: s("did not converge"),
        },
        1,
    );
    for (e, st) in count_errors() {
        check(&e, st);
    }
}

#[test]
fn simulation_errors_follow_the_rule() {
    check(
        &SimulationError::ForcingDimension {
            expected: 4,
            found: 3,
        },
        2,
    );
    check(
        &SimulationError::NonFiniteForcing {
            what: "amplitude",
            value: f64::NAN,
        },
        2,
    );
    for (e, st) in integrator_errors() {
        check(&e, st);
        check(&SimulationError::Integrator(e), st);
    }
}

#[test]
fn nonlinear_bifurcation_and_orbit_errors_follow_the_rule() {
    for (e, st) in expr_errors() {
        check(&e, st);
    }
    for (e, st) in nonlinear_errors() {
        check(&e, st);
        assert_eq!(e.is_input_error(), st == 2, "{e}");
        let b = BifurcationError::Nonlinear(e.clone());
        check(&b, st);
        assert_eq!(b.is_input_error(), st == 2, "{b}");
        let o = OrbitError::System(e);
        check(&o, st);
        assert_eq!(o.is_input_error(), st == 2, "{o}");
    }
    let bifurcation = [
        (
            BifurcationError::Invalid {
                field: s("--vary"),
                message: s("empty range"),
            },
            2,
        ),
        (
            BifurcationError::Numerical(s("singular defining system at the Hopf point")),
            1,
        ),
    ];
    for (e, st) in bifurcation {
        check(&e, st);
        assert_eq!(e.is_input_error(), st == 2, "{e}");
    }
    let orbit = [
        (
            OrbitError::Invalid {
                field: s("degree"),
                message: s("must be 3 to 5"),
            },
            2,
        ),
        (
            OrbitError::TooLarge {
                what: s("the collocation Jacobian"),
                size: 1 << 20,
                limit: 1 << 12,
            },
            2,
        ),
        (
            OrbitError::Newton {
                iterations: 20,
                residual: 1e-2,
                reason: s("no convergence"),
            },
            1,
        ),
        (
            OrbitError::Collapsed {
                amplitude: 1e-9,
                threshold: 1e-6,
            },
            1,
        ),
        (
            OrbitError::Floquet {
                message: s("QR did not converge"),
            },
            1,
        ),
    ];
    for (e, st) in orbit {
        check(&e, st);
        assert_eq!(e.is_input_error(), st == 2, "{e}");
    }
}

#[test]
fn shard_errors_are_bad_input() {
    check(&ShardError::Syntax(s("0/4")), 2);
    check(
        &ShardError::NotAPart {
            file: s("part.json"),
            message: s("not JSON"),
        },
        2,
    );
    check(&ShardError::Mismatch(s("part 2 is missing")), 2);
}

#[test]
fn question_mark_keeps_the_status() {
    fn fails(e: NonlinearError) -> Result<(), CliError> {
        Err(e)?
    }
    let newton = NonlinearError::Newton {
        guess: vec![],
        iterations: 1,
        residual: 1.0,
        reason: s("x"),
    };
    assert_eq!(fails(newton).unwrap_err().status, FAILURE);
    let invalid = NonlinearError::Invalid {
        field: s("f"),
        message: s("m"),
    };
    assert_eq!(fails(invalid).unwrap_err().status, INPUT);
    assert_eq!((INPUT, FAILURE), (2, 1));
}

#[test]
fn margin_errors_follow_the_rule() {
    use crate::study::margin::MarginError;
    check(&MarginError::Range { min: 1.0, max: 0.0 }, 2);
    check(
        &MarginError::ValueOutside {
            value: 3.0,
            min: 0.0,
            max: 1.0,
        },
        2,
    );
    check(
        &MarginError::Study(Error::Solver {
            context: s("Brent on the abscissa"),
            message: s("no convergence"),
        }),
        1,
    );
    check(
        &MarginError::Study(Error::Model(ModelError::FrequencyChoice)),
        2,
    );
}
