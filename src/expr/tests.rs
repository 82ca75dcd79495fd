//! Unit tests of the expression language against hand-computed values.

use super::*;

fn val(text: &str) -> f64 {
    parse(text).unwrap().eval(&Bindings::new()).unwrap()
}

fn column(text: &str) -> usize {
    match parse(text) {
        Err(ExprError::Parse { column, .. }) => column,
        other => panic!("{text}: expected a parse error, got {other:?}"),
    }
}

#[test]
fn precedence_and_associativity() {
    assert_eq!(val("1 + 2 * 3 ^ 2"), 19.0);
    assert_eq!(val("2^3^2"), 512.0);
    assert_eq!(val("-2^2"), -4.0);
    assert_eq!(val("(-2)^2"), 4.0);
    assert_eq!(val("2^-1"), 0.5);
    assert_eq!(val("10 - 4 - 3"), 3.0);
    assert_eq!(val("16 / 4 / 2"), 2.0);
    assert_eq!(val("-3 - -2"), -1.0);
    assert_eq!(val("+3 * (1 + 1)"), 6.0);
    assert_eq!(val("1.5e2 + .5 + 2E-1"), 150.7);
    assert_eq!(val("2 * pi"), 2.0 * std::f64::consts::PI);
}

#[test]
fn functions() {
    assert_eq!(
        val("sqrt(16) + exp(0) + ln(1) + sin(0) + cos(0) + tan(0) + abs(-3)"),
        9.0
    );
    assert!((val("sin(pi / 6)") - 0.5).abs() < 1e-15);
    assert!((val("ln(exp(2.5))") - 2.5).abs() < 1e-15);
    assert!((val("tan(pi / 4)") - 1.0).abs() < 1e-15);
}

#[test]
fn parse_errors_give_the_column() {
    assert_eq!(column("1 + * 2"), 5);
    assert_eq!(column("(1 + 2"), 7);
    assert_eq!(column("2 $ 3"), 3);
    assert_eq!(column("sin 2"), 1);
    assert_eq!(column("t + 1"), 1);
    assert_eq!(column("1 2"), 3);
    assert_eq!(column(""), 1);
    // A state argument that is not t - DELAY: column of the argument.
    assert_eq!(column("x(2 * t)"), 3);
    assert_eq!(column("3 + x(t + t)"), 7);
    assert_eq!(column("x(tau)"), 3);
    // Limits that keep the recursion over the tree bounded.
    let deep = format!("{}1{}", "(".repeat(100), ")".repeat(100));
    assert_eq!(column(&deep), MAX_NESTING + 1);
    let long = vec!["1"; 3000].join("+");
    assert_eq!(column(&long), MAX_LENGTH + 1);
    let ok = format!("{}x{}", "(".repeat(60), ")".repeat(60));
    assert!(parse(&ok).is_ok());
}

#[test]
fn state_values_and_delays() {
    assert_eq!(parse("x(t)").unwrap(), Expr::Current("x".into()));
    assert_eq!(
        parse("x(t - tau - 1)").unwrap(),
        parse("x(t - (tau + 1))").unwrap()
    );
    assert_eq!(
        parse("x(t - 2)").unwrap(),
        Expr::Delayed {
            state: "x".into(),
            delay: Box::new(Expr::Number(2.0))
        }
    );
    let u = parse("beta * x(t - tau) / (1 + x(t - tau)^p) - gamma * x + y(t) * y(t - 2 * tau)")
        .unwrap()
        .usage();
    assert_eq!(
        u.names.iter().map(String::as_str).collect::<Vec<_>>(),
        ["beta", "gamma", "p", "x"]
    );
    assert_eq!(
        u.current.iter().map(String::as_str).collect::<Vec<_>>(),
        ["y"]
    );
    assert_eq!(u.delayed.len(), 2);
    assert_eq!(u.delayed[0].0, "x");
    assert_eq!(u.delayed[1].0, "y");
    assert_eq!(u.delays().len(), 2);
    assert_eq!(
        u.delay_names()
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
        ["tau"]
    );
    // t - 1 + 3 is t - (-2): a negative delay, left for the caller to reject.
    let e = parse("x(t - 1 + 3)").unwrap();
    let Expr::Delayed { delay, .. } = e else {
        panic!("not delayed")
    };
    assert_eq!(delay.eval(&Bindings::new()).unwrap(), -2.0);
}

#[test]
fn evaluation_with_states() {
    let e = parse("beta * x(t - tau) / (1 + x(t - tau)^p) - x").unwrap();
    let env = Bindings::new()
        .with("beta", 2.0)
        .with("p", 3.0)
        .with("tau", 1.5)
        .with_current("x", 0.25)
        .with_delayed("x", 1.5, 0.5);
    // 2 * 0.5 / (1 + 0.125) - 0.25 = 1/1.125 - 0.25
    assert!((e.eval(&env).unwrap() - (1.0 / 1.125 - 0.25)).abs() < 1e-15);
    assert!(matches!(
        parse("x(t - 1)").unwrap().eval(&Bindings::new()),
        Err(ExprError::NotAState { .. })
    ));
    assert_eq!(
        parse("k + 1").unwrap().eval(&Bindings::new()),
        Err(ExprError::UnknownName { name: "k".into() })
    );
    assert!(matches!(
        parse("1 / (a - a)")
            .unwrap()
            .eval(&Bindings::new().with("a", 3.0)),
        Err(ExprError::DivisionByZero { .. })
    ));
    assert!(matches!(
        parse("ln(0)").unwrap().eval(&Bindings::new()),
        Err(ExprError::NonFinite { .. })
    ));
    assert!(matches!(
        parse("sqrt(-1)").unwrap().eval(&Bindings::new()),
        Err(ExprError::NonFinite { .. })
    ));
}

#[test]
fn display_parses_back_to_the_same_tree() {
    for text in [
        "a - (b - c)",
        "a - b - c",
        "a / (b * c)",
        "(a + b) * c",
        "-(a + b)^2",
        "(-a)^b",
        "a^b^c",
        "(a^b)^c",
        "a + -2",
        "x(t - (tau + 1)) * y(t)",
        "sin(x)^2 + cos(-x)",
        "a * (b / c)",
    ] {
        let e = parse(text).unwrap();
        assert_eq!(parse(&e.to_string()).unwrap(), e, "{text} printed {e}");
    }
}

fn delayed(state: &str, delay: &str) -> Variable {
    Variable::Delayed {
        state: state.into(),
        delay: parse(delay).unwrap(),
    }
}

#[test]
fn mackey_glass_derivatives() {
    let f = parse("beta * x(t - tau) / (1 + x(t - tau)^p) - gamma * x").unwrap();
    let dy = f.derivative(&delayed("x", "tau"));
    let dx = f.derivative(&Variable::Current("x".into()));
    let (beta, gamma, p, tau) = (2.0, 1.0, 9.65, 2.0);
    for (x, y) in [(0.3, 0.7), (1.1, 1.2), (0.9, 0.05)] {
        let env = Bindings::new()
            .with("beta", beta)
            .with("gamma", gamma)
            .with("p", p)
            .with("tau", tau)
            .with_current("x", x)
            .with_delayed("x", tau, y);
        // d/dy [beta y / (1 + y^p)] = beta (1 + (1 - p) y^p) / (1 + y^p)^2
        let yp = f64::powf(y, p);
        let exact = beta * (1.0 + (1.0 - p) * yp) / ((1.0 + yp) * (1.0 + yp));
        let got = dy.eval(&env).unwrap();
        assert!(
            (got - exact).abs() <= 1e-14 * exact.abs().max(1.0),
            "{got} vs {exact}"
        );
        assert_eq!(dx.eval(&env).unwrap(), -gamma);
    }
    // The derivative with respect to another delay, or another state, is exactly zero.
    assert_eq!(f.derivative(&delayed("x", "2 * tau")), Expr::Number(0.0));
    assert_eq!(
        f.derivative(&Variable::Current("y".into())),
        Expr::Number(0.0)
    );
    assert_eq!(
        dx,
        Expr::Neg(Box::new(Expr::Name("gamma".into()))),
        "trivial terms are simplified away"
    );
}

#[test]
fn derivative_rules() {
    let x = Variable::Current("x".into());
    let at = |text: &str, v: f64| {
        parse(text)
            .unwrap()
            .derivative(&x)
            .eval(&Bindings::new().with_current("x", v).with("a", 3.0))
            .unwrap()
    };
    let v: f64 = 0.7;
    let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-14 * b.abs().max(1.0), "{a} vs {b}");
    close(at("sin(x) * exp(x)", v), (v.cos() + v.sin()) * v.exp());
    close(at("x^x", v), v.powf(v) * (v.ln() + 1.0));
    close(at("a^x", v), 3f64.powf(v) * 3f64.ln());
    close(at("sqrt(x)", v), 0.5 / v.sqrt());
    close(at("ln(x)", v), 1.0 / v);
    close(at("tan(x)", v), 1.0 / (v.cos() * v.cos()));
    close(at("cos(x^2)", v), -(v * v).sin() * 2.0 * v);
    close(at("abs(x - 1)", v), -1.0);
    close(at("1 / (1 + x^2)", v), -2.0 * v / (1.0 + v * v).powi(2));
    close(at("x / a - a / x", v), 1.0 / 3.0 + 3.0 / (v * v));
    close(at("-x^3", v), -3.0 * v * v);
    close(at("tanh(2 * x)", v), 2.0 * (1.0 - (2.0 * v).tanh().powi(2)));
    close(at("sinh(x) + cosh(x)", v), v.cosh() + v.sinh());
    // Linear in x: the derivative is the coefficient, nothing more.
    assert_eq!(
        parse("a * x + b").unwrap().derivative(&x),
        Expr::Name("a".into())
    );
    assert_eq!(parse("x(t)").unwrap().derivative(&x), Expr::Number(1.0));
}

#[test]
fn parameters_in_any_order() {
    let table: toml::Table =
        toml::from_str("beta = \"2 * gamma\"\ngamma = 1.5\ntau = \"pi / beta\"\nn = 3\n").unwrap();
    let p = Parameters::from_toml(&table).unwrap();
    assert_eq!(p.get("gamma"), Some(1.5));
    assert_eq!(p.get("beta"), Some(3.0));
    assert_eq!(p.get("tau"), Some(std::f64::consts::PI / 3.0));
    assert_eq!(p.get("n"), Some(3.0));
    assert_eq!(p.len(), 4);
    // Setting gamma re-evaluates beta and tau.
    let q = p.with_value("gamma", 0.5).unwrap();
    assert_eq!(q.get("beta"), Some(1.0));
    assert_eq!(q.get("tau"), Some(std::f64::consts::PI));
    assert_eq!(
        p.with_value("zeta", 1.0),
        Err(ExprError::UnknownName {
            name: "zeta".into()
        })
    );
}

fn params_error(text: &str) -> String {
    let table: toml::Table = toml::from_str(text).unwrap();
    Parameters::from_toml(&table).unwrap_err().to_string()
}

#[test]
fn parameter_errors_name_the_field() {
    assert_eq!(
        params_error("a = \"b + 1\"\nb = \"2 * a\"\n"),
        "parameters.a: parameters depend on each other in a cycle: a -> b -> a"
    );
    assert_eq!(
        params_error("a = \"kk + 1\"\n"),
        "parameters.a: unknown name \"kk\""
    );
    assert_eq!(
        params_error("a = 1\nb = \"1 / (a - 1)\"\n"),
        "parameters.b: division by zero in \"1 / (a - 1)\""
    );
    assert_eq!(
        params_error("pi = 3\n"),
        "parameters.pi: \"pi\" is reserved and cannot name a parameter or a state"
    );
    assert_eq!(
        params_error("a = true\n"),
        "parameters.a: expected a number or an expression string, found boolean"
    );
    assert!(
        params_error("a = \"1 +\"\n").starts_with("parameters.a: cannot parse \"1 +\" at column 4")
    );
    assert!(params_error("a = \"x(t - 1)\"\n").starts_with("parameters.a: \"x\" is not a state"));
    assert!(params_error("a = nan\n").starts_with("parameters.a: \"NaN\" is not finite"));
    // Setting a value that makes a dependent divide by zero fails and leaves the table unchanged.
    let table: toml::Table = toml::from_str("a = 2\nb = \"1 / (a - 1)\"\n").unwrap();
    let mut p = Parameters::from_toml(&table).unwrap();
    assert!(p.set("a", 1.0).is_err());
    assert_eq!(p.get("b"), Some(1.0));
}

#[test]
fn values_from_toml() {
    let table: toml::Table = toml::from_str("k = 0.5\ntau = 5\n").unwrap();
    let p = Parameters::from_toml(&table).unwrap();
    let v = |s: &str| -> toml::Value {
        toml::from_str::<toml::Table>(&format!("v = {s}")).unwrap()["v"].clone()
    };
    assert_eq!(value_from_toml(&v("2"), "f", &p), Ok(2.0));
    assert_eq!(value_from_toml(&v("\"k * tau\""), "f", &p), Ok(2.5));
    assert_eq!(
        value_from_toml(&v("\"kk\""), "linear_system.a0[1][0]", &p)
            .unwrap_err()
            .to_string(),
        "linear_system.a0[1][0]: unknown name \"kk\""
    );
    assert_eq!(
        value_from_toml(&v("\"k / (tau - 5)\""), "quasi_polynomial.delays[1]", &p)
            .unwrap_err()
            .to_string(),
        "quasi_polynomial.delays[1]: division by zero in \"k / (tau - 5)\""
    );
    let e = value_from_toml(&v("[1]"), "f", &p).unwrap_err();
    assert_eq!(e.field(), Some("f"));
    assert_eq!(
        e.cause(),
        &ExprError::WrongType {
            found: "array".into()
        }
    );
    #[derive(serde::Deserialize)]
    struct Row {
        a: Vec<NumberOrExpr>,
    }
    let row: Row = toml::from_str("a = [1, 2.5, \"k + 1\"]").unwrap();
    let values: Vec<f64> = row
        .a
        .iter()
        .enumerate()
        .map(|(i, x)| x.evaluate(&format!("a[{i}]"), &p).unwrap())
        .collect();
    assert_eq!(values, [1.0, 2.5, 1.5]);
}

/// Random token strings: the parser never panics; what parses prints back to the same tree, and
/// its derivatives agree with central differences (an independent check) where it is smooth.
#[test]
fn random_expressions_parse_print_and_differentiate_consistently() {
    const TOKENS: [&str; 24] = [
        "x", "y", "a", "t", "1", "2.5", "pi", "+", "-", "*", "/", "^", "(", ")", "sin(", "exp(",
        "sqrt(", "x(t - a)", "x(t)", " ", "(t", "1e3", ".", "ln(",
    ];
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let (mut parsed, mut checked) = (0, 0);
    let wrt = [
        Variable::Current("x".into()),
        Variable::Delayed {
            state: "x".into(),
            delay: Expr::Name("a".into()),
        },
    ];
    let env = |x: f64, lag: f64| {
        Bindings::new()
            .with("a", 0.7)
            .with("y", 1.3)
            .with_current("x", x)
            .with_delayed("x", 0.7, lag)
    };
    for _ in 0..60_000 {
        let n = 1 + (next() % 16) as usize;
        let text: String = (0..n)
            .map(|_| TOKENS[(next() % TOKENS.len() as u64) as usize])
            .collect();
        let Ok(e) = parse(&text) else { continue };
        parsed += 1;
        assert_eq!(parse(&e.to_string()).as_ref(), Ok(&e), "{text} printed {e}");
        let (x, lag) = (0.4, 0.9);
        let Ok(f) = e.eval(&env(x, lag)) else {
            continue;
        };
        if f.abs() > 1e6 {
            continue;
        }
        for (k, v) in wrt.iter().enumerate() {
            let h = 1e-6;
            let (plus, minus) = if k == 0 {
                (e.eval(&env(x + h, lag)), e.eval(&env(x - h, lag)))
            } else {
                (e.eval(&env(x, lag + h)), e.eval(&env(x, lag - h)))
            };
            let (Ok(p), Ok(m)) = (plus, minus) else {
                continue;
            };
            let Ok(d) = e.derivative(v).eval(&env(x, lag)) else {
                continue;
            };
            let fd = (p - m) / (2.0 * h);
            assert!(
                (d - fd).abs() <= 1e-4 * (1.0 + d.abs()),
                "{text}: d/d{v:?} = {d}, central difference {fd}"
            );
            checked += 1;
        }
    }
    // The generator must exercise the parser and the derivative, not only its errors.
    assert!(
        parsed > 1_500 && checked > 3_000,
        "{parsed} parsed, {checked} checked"
    );
}
