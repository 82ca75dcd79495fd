//! `dde show`: validate a problem file and describe it.

use std::path::PathBuf;

use clap::Args;
use serde_json::{json, Value};
use spectral::sparse::Bandwidths;
use spectral::SparseDelaySystem;

use super::{fmt_num, json, CliError};
use crate::problem::{Problem, ProblemKind, MAX_DENSE_FROM_SPARSE};

/// Arguments of `dde show`.
#[derive(Debug, Args)]
pub struct ShowArgs {
    /// The problem file (TOML).
    file: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub(crate) fn run(args: &ShowArgs) -> Result<String, CliError> {
    let start = std::time::Instant::now();
    let problem = Problem::from_file(&args.file)?;
    // A sparse system above the dense limit: its structure, never an n x n array.
    if let ProblemKind::SparseSystem(sys) = &problem.kind {
        if sys.dim() > MAX_DENSE_FROM_SPARSE {
            return Ok(large_sparse(args, &problem, sys, start));
        }
    }
    // A nonlinear system without an equilibrium is a numerical failure (exit 1).
    if let ProblemKind::Nonlinear(nl) = &problem.kind {
        nl.linearise()
            .map_err(|e| CliError::in_context(problem.path.display(), &e))?;
    }
    let qp = problem.quasi_polynomial()?;
    let delays: Vec<f64> = match &problem.kind {
        ProblemKind::QuasiPolynomial(q) => {
            q.delays().iter().copied().filter(|&t| t > 0.0).collect()
        }
        _ => problem
            .linear_system()
            .map(|s| s.delays())
            .unwrap_or_default(),
    };
    let delay_type = qp.delay_type();
    let tuning = match &problem.kind {
        ProblemKind::Resonator(cs) => Some(cs.tuning),
        _ => None,
    };
    if args.json {
        let mut v = json!({
            "file": problem.path.display().to_string(),
            "kind": problem.kind_name(),
            "dim": problem.dim(),
            "delays": delays,
            "neutral": qp.is_neutral(),
            "delay_type": delay_type.to_string(),
            "degree": qp.degree(),
            "quasi_polynomial": {
                "delays": qp.delays(),
                "coefficients": qp.coefficients(),
            },
        });
        if let Some(t) = tuning {
            v["tuning"] = serde_json::to_value(t).map_err(CliError::failure)?;
        }
        if let ProblemKind::Nonlinear(nl) = &problem.kind {
            let eq = nl.equilibrium()?;
            v["states"] = json!(nl.system.states());
            v["equilibrium"] = json!(eq.state);
        }
        if let ProblemKind::SparseSystem(sys) = &problem.kind {
            v["sparse"] = Structure::of(sys).json();
        }
        v["stats"] = json::stats(start.elapsed().as_secs_f64(), json!({}));
        return Ok(json::document("show", json::SHOW_UNITS, v).to_string());
    }
    let mut out = vec![
        format!("file      {}", problem.path.display()),
        format!("kind      {}", problem.kind_name()),
        format!("dim       {}", problem.dim()),
        format!(
            "delays    [{}]",
            delays
                .iter()
                .map(|d| fmt_num(*d))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        format!("type      {delay_type}"),
    ];
    if let Some(t) = tuning {
        out.push(format!(
            "tuning    {} DR at {} Hz: g_p = {}, g_v = {}, tau = {} s, branch {}",
            t.variant,
            fmt_num(t.freq_hz()),
            fmt_num(t.g_p),
            fmt_num(t.g_v),
            fmt_num(t.tau),
            t.branch
        ));
    }
    if let ProblemKind::SparseSystem(sys) = &problem.kind {
        out.extend(Structure::of(sys).lines());
    }
    if let ProblemKind::Nonlinear(nl) = &problem.kind {
        let eq = nl.equilibrium()?;
        out.push(format!("states    [{}]", nl.system.states().join(", ")));
        out.push(format!(
            "x*        [{}] (Newton; the spectrum below is the linearisation's there)",
            eq.state
                .iter()
                .map(|v| format!("{v:.10e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    out.push("characteristic quasi-polynomial h(s) = sum_j p_j(s) e^{-s tau_j}:".into());
    out.push(format!(
        "  {:>12}  coefficients of p_j, ascending powers of s",
        "tau_j"
    ));
    for (tau, row) in qp.delays().iter().zip(qp.coefficients()) {
        out.push(format!(
            "  {:>12}  [{}]",
            fmt_num(*tau),
            row.iter()
                .map(|c| format!("{c:.10e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(out.join("\n"))
}

/// The structure of a sparse system, from its compressed columns alone: `O(nnz)` memory.
struct Structure {
    /// Stored entries of `A0`.
    a0: usize,
    /// Stored entries of each `A_k`, with its delay.
    delayed: Vec<(f64, usize)>,
    /// Entries of the pattern of `M(s) = s I - A0 - sum_k A_k e^{-s tau_k}` (the union of the
    /// matrices' patterns and the diagonal).
    pattern: usize,
    /// The band of that pattern as the states are numbered.
    band: Bandwidths,
    /// The band after reverse Cuthill-McKee, the order of the sparse path's banded LU.
    band_rcm: Bandwidths,
}

impl Structure {
    fn of(sys: &SparseDelaySystem) -> Self {
        let pattern = sys.pattern();
        Self {
            a0: sys.a0().nnz(),
            delayed: sys
                .delayed()
                .iter()
                .map(|t| (t.tau, t.matrix.nnz()))
                .collect(),
            pattern: pattern.nnz(),
            band: pattern.bandwidths(),
            band_rcm: pattern.reordered_bandwidths(),
        }
    }

    fn total(&self) -> usize {
        self.a0 + self.delayed.iter().map(|d| d.1).sum::<usize>()
    }

    fn json(&self) -> Value {
        let band = |b: &Bandwidths| json!({"lower": b.lower, "upper": b.upper});
        json!({
            "nonzeros": {
                "a0": self.a0,
                "delayed": self.delayed.iter().map(|d| d.1).collect::<Vec<_>>(),
                "total": self.total(),
            },
            "pattern": {
                "nonzeros": self.pattern,
                "bandwidth": band(&self.band),
                "bandwidth_rcm": band(&self.band_rcm),
            },
        })
    }

    fn lines(&self) -> Vec<String> {
        let mut counts = vec![format!("A0 {}", self.a0)];
        for (k, (tau, nnz)) in self.delayed.iter().enumerate() {
            counts.push(format!("A{} {nnz} (tau = {})", k + 1, fmt_num(*tau)));
        }
        let band = |b: &Bandwidths| format!("{} below, {} above the diagonal", b.lower, b.upper);
        vec![
            format!("nonzeros  {}; total {}", counts.join(", "), self.total()),
            format!(
                "M(s)      pattern of {} entries (the matrices' and the diagonal)",
                self.pattern
            ),
            format!("band      {} as numbered", band(&self.band)),
            format!(
                "          {} after reverse Cuthill-McKee",
                band(&self.band_rcm)
            ),
        ]
    }
}

/// `dde show` of a sparse system above [`MAX_DENSE_FROM_SPARSE`] states: the states, the
/// delays, the stored entries and the band of `M(s)` before and after reordering, and the
/// type. `x' = A0 x + sum_k A_k x(t - tau_k)` has no delayed derivative: `det M(s)` is
/// `s^n` plus terms of lower degree in `s`, so the system is retarded of degree `n`, known
/// without expanding it (which this size forbids).
fn large_sparse(
    args: &ShowArgs,
    problem: &Problem,
    sys: &SparseDelaySystem,
    start: std::time::Instant,
) -> String {
    let structure = Structure::of(sys);
    let delays = sys.delays();
    let expansion = format!(
        "not expanded: {} states, above the dense limit of {MAX_DENSE_FROM_SPARSE} (`dde abscissa` and `dde simulate` take the system sparse)",
        sys.dim()
    );
    if args.json {
        let mut v = json!({
            "file": problem.path.display().to_string(),
            "kind": problem.kind_name(),
            "dim": sys.dim(),
            "delays": delays,
            "neutral": false,
            "delay_type": "retarded",
            "degree": sys.dim(),
            "sparse": structure.json(),
        });
        v["stats"] = json::stats(start.elapsed().as_secs_f64(), json!({}));
        return json::document("show", json::SHOW_UNITS, v).to_string();
    }
    let mut out = vec![
        format!("file      {}", problem.path.display()),
        format!("kind      {} (sparse)", problem.kind_name()),
        format!("dim       {}", sys.dim()),
        format!(
            "delays    [{}]",
            delays
                .iter()
                .map(|d| fmt_num(*d))
                .collect::<Vec<_>>()
                .join(", ")
        ),
        "type      retarded (no delayed derivative: det M(s) = s^n + lower powers)".to_string(),
    ];
    out.extend(structure.lines());
    out.push(format!("det M(s)  {expansion}"));
    out.join("\n")
}
