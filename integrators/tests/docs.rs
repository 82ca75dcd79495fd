//! The integrators' table in `docs/adding-a-solver.md` is the registry.

use integrators::registry;

#[test]
fn the_docs_table_lists_the_registry() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/adding-a-solver.md");
    let text = std::fs::read_to_string(path).expect("docs/adding-a-solver.md");
    let section = &text[text
        .find("# Adding an integrator")
        .expect("integrator section")..];
    let rows: Vec<(String, String)> = section
        .lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.trim().strip_prefix("| `")?.splitn(2, "` | ").collect();
            let about = cells.get(1)?.strip_suffix(" |")?;
            Some((cells[0].to_string(), about.to_string()))
        })
        .collect();
    let expected: Vec<(String, String)> = registry()
        .iter()
        .map(|e| (e.name.to_string(), e.about.to_string()))
        .collect();
    assert_eq!(rows, expected);
}
