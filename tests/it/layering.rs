//! No import cycles among the modules of `src/fit/` (issue 16): every path a module names
//! through `super::` or `crate::fit::` (outside its `#[cfg(test)]` part and its comments) leads
//! to a sibling module, never to an item of `fit/mod.rs` (the parent, which declares them all),
//! and these imports never go round in a circle. A directory module is read by its `mod.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The first segments of the paths after each `prefix` in `code`: `super::{a, b::{c}}` → a, b.
fn first_segments(code: &str, prefix: &str, out: &mut BTreeSet<String>) {
    for (at, _) in code.match_indices(prefix) {
        let (mut depth, mut take, mut name) = (0, true, String::new());
        for c in code[at + prefix.len()..].chars() {
            if c.is_alphanumeric() || c == '_' {
                name.extend(take.then_some(c));
                continue;
            }
            if !name.is_empty() {
                out.insert(std::mem::take(&mut name));
            }
            match c {
                c if c.is_whitespace() => continue,
                '{' => depth += 1,
                '}' => depth -= 1,
                _ => {}
            }
            take = depth == 1 && (c == '{' || c == ',');
            if depth == 0 {
                break;
            }
        }
    }
}

#[test]
fn the_modules_of_fit_import_each_other_without_cycles() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/fit");
    let mut files = BTreeMap::new();
    for p in std::fs::read_dir(&dir)
        .expect("src/fit")
        .map(|e| e.expect("entry").path())
    {
        let name = p.file_stem().expect("name").to_string_lossy().into_owned();
        match p.extension() {
            Some(x) if x == "rs" && name != "mod" => files.insert(name, p),
            None if p.join("mod.rs").is_file() => files.insert(name, p.join("mod.rs")),
            _ => None,
        };
    }
    let mut graph = BTreeMap::new();
    for (m, file) in &files {
        let src = std::fs::read_to_string(file).expect("source");
        let code = src.split("#[cfg(test)]").next().unwrap_or("");
        let code: Vec<&str> = code
            .lines()
            .map(|l| l.split("//").next().unwrap_or(""))
            .collect();
        let mut used = BTreeSet::new();
        for prefix in ["super::", "crate::fit::"] {
            first_segments(&code.join("\n"), prefix, &mut used);
        }
        for n in &used {
            assert!(
                files.contains_key(n),
                "fit/{m} reaches up into fit/mod.rs for `{n}`"
            );
        }
        used.remove(m);
        graph.insert(m.clone(), used);
    }
    assert!(graph.len() > 10, "read {} modules of src/fit", graph.len());
    // Peel off the modules whose imports are all peeled off: what is left has a cycle.
    let mut left = graph;
    while let Some(m) = left
        .iter()
        .find(|(_, used)| used.iter().all(|n| !left.contains_key(n)))
        .map(|(m, _)| m.clone())
    {
        left.remove(&m);
    }
    assert!(
        left.is_empty(),
        "import cycles in src/fit: each module left is on one or imports one: {left:?}"
    );
}
