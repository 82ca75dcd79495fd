//! No import cycle inside any crate (docs/architecture.md).
//!
//! Each source file is a module; a module depends on another when its code names a path into
//! it (`use crate::a::b`, `super::x`, or an inline `crate::a::b::f`), resolved to the longest
//! module prefix. Re-exports (`pub use`) and module declarations are not dependencies: a
//! parent that only declares and re-exports its children does not depend on them. Test
//! modules (`#[cfg(test)]` to the end of a file) are left out. The graph of each crate must be
//! acyclic; a cycle is printed module by module.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The library crates of the workspace: (name, source directory).
const CRATES: [(&str, &str); 4] = [
    ("torsional_dr", "src"),
    ("spectral", "spectral/src"),
    ("integrators", "integrators/src"),
    ("figures", "figures/src"),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("source directory") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            if path.file_name().is_some_and(|n| n != "bin") {
                rust_files(&path, out);
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a file: `a/b.rs` and `a/b/mod.rs` are `["a", "b"]`, `lib.rs` is `[]`;
/// `None` for `main.rs` (a binary crate of its own).
fn module_of(root: &Path, file: &Path) -> Option<Vec<String>> {
    let rel = file.strip_prefix(root).ok()?;
    let mut parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    let last = parts.pop()?;
    match last.as_str() {
        "lib.rs" if parts.is_empty() => {}
        "main.rs" if parts.is_empty() => return None,
        "mod.rs" => {}
        name => parts.push(name.trim_end_matches(".rs").to_string()),
    }
    Some(parts)
}

/// The code of a file that counts: no comments, no re-export statements, no test module.
fn dependency_text(source: &str) -> String {
    let mut out = String::new();
    let mut in_reexport = false;
    for line in source.lines() {
        let t = line.trim_start();
        if t.starts_with("#[cfg(test)]") {
            break;
        }
        if in_reexport {
            in_reexport = !t.contains(';');
            continue;
        }
        if t.starts_with("pub use ") || t.starts_with("pub(crate) use ") {
            in_reexport = !t.contains(';');
            continue;
        }
        if t.starts_with("//") {
            continue;
        }
        let code = match t.find("//") {
            Some(i) if !t[..i].contains('"') => &t[..i],
            _ => t,
        };
        out.push_str(code);
        out.push('\n');
    }
    out
}

/// Expands a path expression (`a::{b, c::d}`, braces nested) into paths of segments.
fn expand(expr: &str) -> Vec<Vec<String>> {
    let expr = expr.trim();
    match expr.find('{') {
        None => vec![expr
            .split("::")
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty())
            .collect()],
        Some(open) => {
            let prefix: Vec<String> = expr[..open]
                .split("::")
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            let close = expr.rfind('}').unwrap_or(expr.len());
            let inner = &expr[open + 1..close.max(open + 1)];
            let mut items = Vec::new();
            let (mut depth, mut start) = (0, 0);
            for (i, c) in inner.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => {
                        items.push(&inner[start..i]);
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            items.push(&inner[start..]);
            items
                .into_iter()
                .filter(|i| !i.trim().is_empty())
                .flat_map(expand)
                .map(|tail| prefix.iter().cloned().chain(tail).collect())
                .collect()
        }
    }
}

/// Every path that follows `crate::` or a run of `super::` in `text`, as absolute segments
/// (relative to the crate root) for a file whose module is `me`.
fn referenced_paths(text: &str, me: &[String]) -> Vec<Vec<String>> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < text.len() {
        let rest = &text[i..];
        let preceded_by_ident = i > 0 && {
            let c = bytes[i - 1] as char;
            c.is_alphanumeric() || c == '_' || c == ':'
        };
        let (base, len): (Vec<String>, usize) = if rest.starts_with("crate::") && !preceded_by_ident
        {
            (Vec::new(), "crate::".len())
        } else if rest.starts_with("super::") && !preceded_by_ident {
            // The parent of module `a::b` (file `a/b.rs` or `a/b/mod.rs`) is `a`.
            let mut len = 0;
            let mut up = 0;
            while text[i + len..].starts_with("super::") {
                len += "super::".len();
                up += 1;
            }
            let keep = me.len().saturating_sub(up);
            (me[..keep].to_vec(), len)
        } else {
            i += rest.chars().next().map_or(1, char::len_utf8);
            continue;
        };
        // The path expression: identifiers, `::`, and balanced braces with commas.
        let mut j = i + len;
        let mut depth = 0i32;
        while j < text.len() {
            let c = bytes[j] as char;
            if c == '{' {
                depth += 1;
            } else if c == '}' {
                if depth == 0 {
                    break;
                }
                depth -= 1;
            } else if !(c.is_alphanumeric()
                || c == '_'
                || c == ':'
                || (depth > 0 && (c == ',' || c.is_whitespace())))
            {
                break;
            }
            j += 1;
        }
        for tail in expand(&text[i + len..j]) {
            out.push(base.iter().cloned().chain(tail).collect());
        }
        i = j.max(i + 1);
    }
    out
}

fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(node.to_string(), 1);
        stack.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            match state.get(next.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = stack.iter().position(|n| n == next).unwrap_or(0);
                    let mut cycle = stack[start..].to_vec();
                    cycle.push(next.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(next, graph, state, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        state.insert(node.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for node in graph.keys() {
        if state.get(node.as_str()).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = visit(node, graph, &mut state, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

/// The dependency graph of one crate's modules.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let modules: BTreeMap<Vec<String>, PathBuf> = files
        .iter()
        .filter_map(|f| module_of(src, f).map(|m| (m, f.clone())))
        .collect();
    let name = |m: &[String]| {
        if m.is_empty() {
            "crate".to_string()
        } else {
            m.join("::")
        }
    };
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, file) in &modules {
        let text = dependency_text(&std::fs::read_to_string(file).expect("readable"));
        let deps = graph.entry(name(module)).or_default();
        for path in referenced_paths(&text, module) {
            // The longest prefix of the path that is a module.
            let target = (0..=path.len())
                .rev()
                .map(|k| path[..k].to_vec())
                .find(|p| modules.contains_key(p));
            if let Some(t) = target {
                if &t != module {
                    deps.insert(name(&t));
                }
            }
        }
    }
    graph
}

#[test]
fn no_crate_has_an_import_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut report = Vec::new();
    for (krate, dir) in CRATES {
        let graph = module_graph(&root.join(dir));
        assert!(graph.len() > 3, "{krate}: {} modules found", graph.len());
        if let Some(cycle) = find_cycle(&graph) {
            report.push(format!("{krate}: {}", cycle.join(" -> ")));
        }
    }
    assert!(report.is_empty(), "import cycles:\n{}", report.join("\n"));
}

/// The checker sees a cycle when there is one, and none in an acyclic pair.
#[test]
fn the_checker_finds_a_planted_cycle() {
    let me = vec!["roots".to_string(), "qpmr".to_string()];
    let paths = referenced_paths(
        "use super::{assemble, newton::NewtonFinder};\nlet x = crate::roots::verify::f();",
        &me,
    );
    assert!(paths.contains(&vec!["roots".into(), "assemble".into()]));
    assert!(paths.contains(&vec![
        "roots".into(),
        "newton".into(),
        "NewtonFinder".into()
    ]));
    assert!(paths.contains(&vec!["roots".into(), "verify".into(), "f".into()]));
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("a".into()).or_default().insert("b".into());
    g.entry("b".into()).or_default().insert("c".into());
    assert!(find_cycle(&g).is_none());
    g.entry("c".into()).or_default().insert("a".into());
    assert_eq!(find_cycle(&g).unwrap(), vec!["a", "b", "c", "a"]);
}
