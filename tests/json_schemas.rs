//! Real `dde ... --json` outputs against the JSON Schemas in `docs/schemas/`.
//!
//! The schemas use a small subset of JSON Schema (2020-12): `type` (one or a list), `const`,
//! `enum`, `properties`, `required`, `additionalProperties` (false or a schema), `items`,
//! `minItems`, `maxItems`, `minimum` and `oneOf`. This file checks exactly that subset with a
//! structural validator of its own (no dependency); `validator_rejects_what_it_should` shows
//! that it can fail.

use std::path::Path;
use std::process::Command;

use serde_json::Value;

fn dde_json(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_dde"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(args)
        .output()
        .expect("dde runs");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

fn schema(command: &str) -> Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("docs/schemas")
        .join(format!("{command}.schema.json"));
    let text = std::fs::read_to_string(&path).expect("schema file");
    serde_json::from_str(&text).expect("schema is JSON")
}

fn type_matches(t: &str, v: &Value) -> bool {
    match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        "number" => v.is_number(),
        "integer" => v.is_u64() || v.is_i64(),
        other => panic!("schema uses an unsupported type `{other}`"),
    }
}

/// Every violation of `schema` by `v`, with its JSON path.
fn violations(schema: &Value, v: &Value, path: &str, out: &mut Vec<String>) {
    const KNOWN: [&str; 16] = [
        "$schema",
        "title",
        "description",
        "type",
        "const",
        "enum",
        "properties",
        "required",
        "additionalProperties",
        "items",
        "minItems",
        "maxItems",
        "minimum",
        "oneOf",
        "$comment",
        "default",
    ];
    let s = schema.as_object().expect("a schema is an object");
    for k in s.keys() {
        assert!(KNOWN.contains(&k.as_str()), "unsupported keyword `{k}`");
    }
    if let Some(t) = s.get("type") {
        let ok = match t {
            Value::String(t) => type_matches(t, v),
            Value::Array(ts) => ts.iter().any(|t| type_matches(t.as_str().unwrap(), v)),
            _ => panic!("bad `type`"),
        };
        if !ok {
            out.push(format!("{path}: {v} is not of type {t}"));
            return;
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            out.push(format!("{path}: {v} is not {c}"));
        }
    }
    if let Some(Value::Array(e)) = s.get("enum") {
        if !e.contains(v) {
            out.push(format!("{path}: {v} is not one of {e:?}"));
        }
    }
    if let (Some(m), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < m {
            out.push(format!("{path}: {x} < minimum {m}"));
        }
    }
    if let Some(Value::Array(alternatives)) = s.get("oneOf") {
        let matching = alternatives
            .iter()
            .filter(|a| {
                let mut e = Vec::new();
                violations(a, v, path, &mut e);
                e.is_empty()
            })
            .count();
        if matching != 1 {
            out.push(format!(
                "{path}: {v} matches {matching} of the oneOf alternatives"
            ));
        }
    }
    if let Value::Object(map) = v {
        let props = s.get("properties").and_then(Value::as_object);
        if let Some(Value::Array(req)) = s.get("required") {
            for r in req {
                let r = r.as_str().unwrap();
                if !map.contains_key(r) {
                    out.push(format!("{path}: required field `{r}` missing"));
                }
            }
        }
        for (k, x) in map {
            let sub = format!("{path}.{k}");
            match (props.and_then(|p| p.get(k)), s.get("additionalProperties")) {
                (Some(ps), _) => violations(ps, x, &sub, out),
                (None, Some(Value::Bool(false))) => {
                    out.push(format!("{path}: field `{k}` is not in the schema"))
                }
                (None, Some(extra @ Value::Object(_))) => violations(extra, x, &sub, out),
                (None, _) => {}
            }
        }
    }
    if let Value::Array(items) = v {
        if let Some(n) = s.get("minItems").and_then(Value::as_u64) {
            if (items.len() as u64) < n {
                out.push(format!("{path}: fewer than {n} items"));
            }
        }
        if let Some(n) = s.get("maxItems").and_then(Value::as_u64) {
            if (items.len() as u64) > n {
                out.push(format!("{path}: more than {n} items"));
            }
        }
        if let Some(item) = s.get("items") {
            for (i, x) in items.iter().enumerate() {
                violations(item, x, &format!("{path}[{i}]"), out);
            }
        }
    }
}

fn assert_valid(command: &str, v: &Value) {
    let mut errors = Vec::new();
    violations(&schema(command), v, "$", &mut errors);
    assert!(errors.is_empty(), "{command}: {errors:#?}\n{v}");
}

/// `dde show --json` of sparse files: 3 states (expanded, with `sparse`) and 300 states (above
/// the dense limit: `sparse` without `quasi_polynomial`).
#[test]
fn show_of_sparse_systems_matches_its_schema() {
    let dir = std::env::temp_dir().join(format!("dde-schemas-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for n in [3usize, 300] {
        // A tridiagonal A0 and one delayed entry, as triplets.
        let mut entries = Vec::new();
        for i in 0..n {
            entries.push(format!("[{i}, {i}, -2.0]"));
            if i + 1 < n {
                entries.push(format!("[{i}, {}, 1.0]", i + 1));
                entries.push(format!("[{}, {i}, 1.0]", i + 1));
            }
        }
        let text = format!(
            "[linear_system]\na0 = {{ rows = {n}, cols = {n}, entries = [{}] }}\n\
             [[linear_system.delayed]]\ntau = 0.5\na = {{ rows = {n}, cols = {n}, entries = [[0, {}, 0.1]] }}\n",
            entries.join(", "),
            n - 1
        );
        let path = dir.join(format!("sparse{n}.toml"));
        std::fs::write(&path, text).unwrap();
        let v = dde_json(&["show", path.to_str().unwrap(), "--json"]);
        assert_valid("show", &v);
        assert!(v["sparse"].is_object(), "{v}");
        assert_eq!(v["quasi_polynomial"].is_null(), n > 200, "{v}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_subcommand_output_matches_its_schema() {
    let cases: &[(&str, &[&str])] = &[
        (
            "tune",
            &["tune", "--variant", "extended", "--freq-hz", "80", "--json"],
        ),
        (
            "tune",
            &["tune", "--variant", "classical", "--wbar", "1", "--json"],
        ),
        ("show", &["show", "docs/examples/resonator.toml", "--json"]),
        ("show", &["show", "docs/examples/neutral.toml", "--json"]),
        ("show", &["show", "docs/examples/oscillator.toml", "--json"]),
        (
            "show",
            &["show", "docs/examples/mackey_glass.toml", "--json"],
        ),
        (
            "sweep",
            &[
                "sweep",
                "docs/examples/hayes.toml",
                "--vary",
                "b=-2,0.5,6",
                "--json",
            ],
        ),
        (
            "chart",
            &[
                "chart",
                "docs/examples/hayes.toml",
                "--x",
                "a=-2,0.9,5",
                "--y",
                "b=-2,1,5",
                "--json",
            ],
        ),
        (
            "equilibrium",
            &["equilibrium", "docs/examples/mackey_glass.toml", "--json"],
        ),
        (
            "continue",
            &[
                "continue",
                "docs/examples/neuron.toml",
                "--vary",
                "a21=0.5,1.2",
                "--json",
            ],
        ),
        (
            "continue",
            &[
                "continue",
                "docs/examples/neuron.toml",
                "--vary",
                "a21=0.5,1.2",
                "--follow",
                "tau_s=1,2",
                "--json",
            ],
        ),
        (
            "margin",
            &[
                "margin",
                "docs/examples/hayes.toml",
                "--vary",
                "b=-3,3",
                "--json",
            ],
        ),
        (
            "orbits",
            &[
                "orbits",
                "docs/examples/wright.toml",
                "--vary",
                "alpha=1,2",
                "--at",
                "1.8",
                "--json",
            ],
        ),
        (
            "roots",
            &[
                "roots",
                "docs/examples/retarded_scalar.toml",
                "--region",
                "-3,1,0,30",
                "--json",
            ],
        ),
        (
            "roots",
            &[
                "roots",
                "docs/examples/neutral.toml",
                "--region",
                "-3,1,0,20",
                "--method",
                "qpmr",
                "--json",
            ],
        ),
        (
            "roots",
            &[
                "roots",
                "tests/data/cluster5.toml",
                "--region",
                "-3,1,-1,1",
                "--json",
            ],
        ),
        (
            "abscissa",
            &["abscissa", "docs/examples/resonator.toml", "--json"],
        ),
        (
            "abscissa",
            &["abscissa", "docs/examples/neutral.toml", "--json"],
        ),
        (
            "abscissa",
            &[
                "abscissa",
                "docs/examples/delayed_feedback.toml",
                "--sensitivity",
                "--json",
            ],
        ),
        (
            "roots",
            &[
                "roots",
                "docs/examples/hayes.toml",
                "--region",
                "-3,1,0,20",
                "--sensitivity",
                "--json",
            ],
        ),
        (
            "roots",
            &[
                "roots",
                "tests/data/cluster5.toml",
                "--region",
                "-3,1,-1,1",
                "--sensitivity",
                "--json",
            ],
        ),
        (
            "simulate",
            &[
                "simulate",
                "docs/examples/resonator.toml",
                "--t-end",
                "0.2",
                "--json",
            ],
        ),
        (
            "simulate",
            &[
                "simulate",
                "docs/examples/oscillator.toml",
                "--t-end",
                "1",
                "--method",
                "method-of-steps",
                "--json",
            ],
        ),
        (
            "sweep",
            &[
                "sweep",
                "--variant",
                "classical",
                "--wbar",
                "0.7,0.9,5",
                "--json",
            ],
        ),
    ];
    let mut seen = std::collections::BTreeSet::new();
    for (command, args) in cases {
        let v = dde_json(args);
        assert_valid(command, &v);
        seen.insert(command.to_string());
    }
    // Every schema in docs/schemas/ is exercised.
    for entry in
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/schemas")).unwrap()
    {
        let name = entry.unwrap().file_name().into_string().unwrap();
        let command = name.strip_suffix(".schema.json").expect("NAME.schema.json");
        assert!(seen.contains(command), "{name} is checked by no case");
    }
}

#[test]
fn validator_rejects_what_it_should() {
    let good = dde_json(&["tune", "--variant", "extended", "--freq-hz", "80", "--json"]);
    assert_valid("tune", &good);
    let s = schema("tune");
    let broken = |edit: &dyn Fn(&mut Value)| {
        let mut v = good.clone();
        edit(&mut v);
        let mut e = Vec::new();
        violations(&s, &v, "$", &mut e);
        e
    };
    assert!(!broken(&|v| {
        v.as_object_mut().unwrap().remove("tau");
    })
    .is_empty());
    assert!(!broken(&|v| v["tau"] = Value::from("0.0125")).is_empty());
    assert!(!broken(&|v| v["variant"] = Value::from("bogus")).is_empty());
    assert!(!broken(&|v| v["schema_version"] = Value::from(2)).is_empty());
    assert!(!broken(&|v| v["extra"] = Value::from(1)).is_empty());
    assert!(!broken(&|v| v["stats"] = serde_json::json!({})).is_empty());
}

/// The fields with units name them in `units`, and `wall_time_s` sits in `stats`.
#[test]
fn units_and_stats_are_where_the_schema_says() {
    let v = dde_json(&["tune", "--variant", "extended", "--freq-hz", "80", "--json"]);
    assert_eq!(v["units"]["tau"], "s");
    assert_eq!(v["units"]["g_p"], "N m/rad");
    // The paper's Table 2: tau = 0.0125 s for the extended DR at 80 Hz.
    assert!((v["tau"].as_f64().unwrap() - 0.0125).abs() < 1e-12);
    let r = dde_json(&[
        "roots",
        "docs/examples/retarded_scalar.toml",
        "--region",
        "-1,0,0,2",
        "--json",
    ]);
    assert_eq!(r["region"]["re_min"].as_f64(), Some(-1.0));
    assert_eq!(r["region"]["im_max"].as_f64(), Some(2.0));
    assert!(r["stats"]["wall_time_s"].as_f64().unwrap() >= 0.0);
}
