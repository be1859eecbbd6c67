//! The library's top-level modules depend on one another one way (base → model → law → driver
//! → experiment → analyses → report): no module reaches, through others, back to itself.
//!
//! A dependency is every `crate::X` a source file of module `M` names outside comments: its
//! `use crate::…` lines (grouped ones, `use crate::{a, b}`, count each module) and the
//! `crate::X::…` paths written in code. Lines in `#[cfg(test)]` modules are left out: a unit
//! test may check its module against a layer above it (a table against the study that fills
//! it), which the library itself never calls. Comments are left out because a doc link to a
//! module above explains, it does not depend.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Module → the modules it names.
type Graph = BTreeMap<String, BTreeSet<String>>;

/// The top-level module a file under `src/` belongs to (`None` for the crate root).
fn module_of(relative: &Path) -> Option<String> {
    let first = relative.components().next()?.as_os_str().to_str()?;
    match first {
        "lib.rs" => None,
        file => Some(file.trim_end_matches(".rs").to_string()),
    }
}

/// The lines of `text` that are code: comments cut off and `#[cfg(test)]` modules left out
/// (the module's lines counted by their braces).
fn code_lines(text: &str) -> Vec<&str> {
    let mut code = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let trimmed = line.trim_start();
        if trimmed.starts_with("#[cfg(test)]")
            && lines
                .peek()
                .is_some_and(|next| next.trim_start().starts_with("mod "))
        {
            let mut depth = 0i64;
            let mut opened = false;
            for inner in lines.by_ref() {
                let code_part = inner.split("//").next().unwrap_or("");
                depth += code_part.matches('{').count() as i64;
                depth -= code_part.matches('}').count() as i64;
                opened |= code_part.contains('{');
                if opened && depth <= 0 {
                    break;
                }
            }
            continue;
        }
        if trimmed.starts_with("//") {
            continue;
        }
        code.push(line.split("//").next().unwrap_or(""));
    }
    code
}

/// The modules a line names after `crate::`: one for a path, each of a group.
fn named_modules(line: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut found = Vec::new();
    for (at, _) in line.match_indices("crate::") {
        let rest = &line[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let inside = group.split('}').next().unwrap_or("");
            found.extend(inside.split(',').map(|item| ident(item.trim())));
        } else {
            found.push(ident(rest));
        }
    }
    found.retain(|m| !m.is_empty());
    found
}

/// The graph of `sources` (each a module and the text of one of its files), keeping only
/// edges to modules among them (`crate::VERSION` is not a module).
fn graph_of(sources: &[(String, String)]) -> Graph {
    let modules: BTreeSet<&String> = sources.iter().map(|(m, _)| m).collect();
    let mut graph = Graph::new();
    for (module, text) in sources {
        let edges = graph.entry(module.clone()).or_default();
        for line in code_lines(text) {
            for target in named_modules(line) {
                if target != *module && modules.contains(&target) {
                    edges.insert(target);
                }
            }
        }
    }
    graph
}

/// A cycle of `graph`, as the modules along it with the first repeated at the end, or `None`.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        Open,
        Done,
    }
    fn visit(
        node: &str,
        graph: &Graph,
        marks: &mut BTreeMap<String, Mark>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        match marks.get(node) {
            Some(Mark::Done) => return None,
            Some(Mark::Open) => {
                let start = path.iter().position(|m| m == node)?;
                let mut cycle = path[start..].to_vec();
                cycle.push(node.to_string());
                return Some(cycle);
            }
            None => {}
        }
        marks.insert(node.to_string(), Mark::Open);
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(cycle) = visit(next, graph, marks, path) {
                return Some(cycle);
            }
        }
        path.pop();
        marks.insert(node.to_string(), Mark::Done);
        None
    }
    let mut marks = BTreeMap::new();
    for node in graph.keys() {
        if let Some(cycle) = visit(node, graph, &mut marks, &mut Vec::new()) {
            return Some(cycle);
        }
    }
    None
}

/// Every `.rs` file under `dir`, with its path relative to `root`.
fn sources_under(root: &Path, dir: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .expect("the source folder is readable")
        .map(|e| e.expect("a readable entry").path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            sources_under(root, &path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let relative = path.strip_prefix(root).expect("under the root");
            if let Some(module) = module_of(relative) {
                let text = std::fs::read_to_string(&path).expect("a readable source file");
                out.push((module, text));
            }
        }
    }
}

fn sources(parts: &[(&str, &str)]) -> Vec<(String, String)> {
    parts
        .iter()
        .map(|(m, t)| (m.to_string(), t.to_string()))
        .collect()
}

#[test]
fn the_library_modules_have_no_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut found = Vec::new();
    sources_under(&root, &root, &mut found);
    let graph = graph_of(&found);
    assert!(
        graph.len() > 10 && graph["report"].contains("experiment"),
        "the graph was read: {graph:?}"
    );
    if let Some(cycle) = find_cycle(&graph) {
        panic!(
            "the modules depend on one another in a cycle: {}",
            cycle.join(" → ")
        );
    }
}

#[test]
fn a_planted_cycle_is_found_and_named() {
    let planted = sources(&[
        ("base", "pub fn f() {}\n"),
        ("plant", "use crate::base::f;\n"),
        ("report", "use crate::{plant, base};\n"),
        ("study", "fn g() -> u8 { crate::report::h() }\n"),
        ("plant", "pub fn k() { let _ = crate::study::S; }\n"),
    ]);
    let cycle = find_cycle(&graph_of(&planted)).expect("plant → study → report → plant");
    assert_eq!(cycle.first(), cycle.last());
    let members: BTreeSet<&str> = cycle.iter().map(String::as_str).collect();
    assert_eq!(members, BTreeSet::from(["plant", "report", "study"]));
}

#[test]
fn comments_tests_and_items_that_are_not_modules_make_no_edge() {
    let planted = sources(&[
        (
            "base",
            "//! see [`crate::report`]\n\
             pub const V: &str = crate::VERSION; // crate::report::x\n\
             #[cfg(test)]\n\
             mod tests {\n    use crate::report::table;\n    fn t() { if true { } }\n}\n\
             pub fn after() {}\n",
        ),
        ("report", "use crate::base::V;\n"),
    ]);
    let graph = graph_of(&planted);
    assert!(graph["base"].is_empty(), "{graph:?}");
    assert_eq!(find_cycle(&graph), None);
    // the same edge in code after the test module counts
    let planted = sources(&[
        (
            "base",
            "#[cfg(test)]\nmod tests {\n}\nfn f() { crate::report::g() }\n",
        ),
        ("report", "use crate::base::V;\n"),
    ]);
    assert!(find_cycle(&graph_of(&planted)).is_some());
}
