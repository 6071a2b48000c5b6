//! The import structure of `src/`: data flows down the layers of ARCHITECTURE.md and no module
//! of a layer imports one of its own or a higher layer; inside a module, files import each other
//! without a cycle. Read from the source text (`crate::x`, `super::x`, grouped `{a, b}`), test
//! code left out, so a wrong import fails here with the file that made it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The top-level modules by layer, lowest first. An import must go to a strictly lower layer.
const LAYERS: &[&[&str]] = &[
    &["domain", "artifacts", "progress", "elide"],
    &["svtnn", "ingest", "video", "synth"],
    &["sched", "report", "durations"],
    &["rl"],
    &["config"],
    &["pipeline"],
    &["cli"],
];

fn layer(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// The source without its test code and comments.
fn production_code(text: &str) -> String {
    let cut = text.find("#[cfg(test)]\nmod tests").unwrap_or(text.len());
    text[..cut]
        .lines()
        .filter(|l| !l.trim_start().starts_with("#[cfg(test)]"))
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first path segment after each `prefix` (`prefix{a::b, c}` gives `a` and `c`).
fn heads(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find(prefix) {
        let before = rest[..i].chars().last();
        rest = &rest[i + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let mut item = String::new();
            let mut items = Vec::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 1 => items.push(std::mem::take(&mut item)),
                    _ => {}
                }
                if depth == 0 {
                    break;
                }
                item.push(c);
            }
            items.push(item);
            for it in items {
                let word: String = it
                    .trim_start_matches(|c: char| c.is_whitespace() || c == ',')
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                if !word.is_empty() {
                    out.push(word);
                }
            }
        } else {
            let word: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if !word.is_empty() {
                out.push(word);
            }
        }
    }
    out
}

fn is_test_file(name: &str) -> bool {
    matches!(name, "tests" | "testutil" | "proptests")
}

/// Every `.rs` file under `dir`, as (path, production code).
fn sources(dir: &Path) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
                if is_test_file(&stem) {
                    continue;
                }
                let text = std::fs::read_to_string(&path).unwrap();
                out.push((
                    path.strip_prefix(dir).unwrap().display().to_string(),
                    production_code(&text),
                ));
            }
        }
    }
    out.sort();
    out
}

fn src() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn every_import_goes_down_a_layer() {
    let mut wrong = Vec::new();
    let mut seen = BTreeSet::new();
    for (file, code) in sources(&src()) {
        let top = file.split('/').next().unwrap().trim_end_matches(".rs");
        if matches!(top, "lib" | "main" | "bin") {
            continue;
        }
        let Some(own) = layer(top) else {
            wrong.push(format!("{file}: module `{top}` is in no layer of LAYERS"));
            continue;
        };
        for used in heads(&code, "crate::") {
            if used == top {
                continue;
            }
            seen.insert((top.to_string(), used.clone()));
            match layer(&used) {
                Some(l) if l < own => {}
                _ => wrong.push(format!("{file}: `{top}` imports `crate::{used}`")),
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports against the layers:\n{}",
        wrong.join("\n")
    );
    // The scan sees the imports it should: guards against a parser that finds nothing.
    assert!(
        seen.contains(&("pipeline".into(), "sched".into())),
        "{seen:?}"
    );
    assert!(seen.contains(&("rl".into(), "sched".into())), "{seen:?}");
}

#[test]
fn the_files_of_a_module_import_each_other_without_a_cycle() {
    let mut cycles = Vec::new();
    let mut edges_seen = 0;
    for entry in std::fs::read_dir(src()).unwrap() {
        let dir = entry.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let module = dir.file_name().unwrap().to_string_lossy().into_owned();
        let files: BTreeSet<String> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| {
                let p = e.unwrap().path();
                let stem = p.file_stem()?.to_string_lossy().into_owned();
                (p.extension().is_some_and(|x| x == "rs") && stem != "mod" && !is_test_file(&stem))
                    .then_some(stem)
            })
            .collect();
        let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for f in &files {
            let code =
                production_code(&std::fs::read_to_string(dir.join(format!("{f}.rs"))).unwrap());
            let mut used = heads(&code, "super::");
            used.extend(heads(&code, &format!("crate::{module}::")));
            let targets: BTreeSet<String> = used
                .into_iter()
                .filter(|u| u != f && files.contains(u))
                .collect();
            edges_seen += targets.len();
            graph.insert(f.clone(), targets);
        }
        if let Some(cycle) = find_cycle(&graph) {
            cycles.push(format!("src/{module}: {}", cycle.join(" → ")));
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
    assert!(
        edges_seen > 50,
        "only {edges_seen} file-to-file imports found"
    );
}

/// A cycle of `graph`, as the files along it with the first repeated at the end.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        v: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(v.to_string(), 1);
        path.push(v.to_string());
        for w in graph.get(v).into_iter().flatten() {
            match state.get(w.as_str()) {
                Some(1) => {
                    let from = path.iter().position(|p| p == w).unwrap();
                    let mut cycle = path[from..].to_vec();
                    cycle.push(w.clone());
                    return Some(cycle);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(w, graph, state, path) {
                        return Some(c);
                    }
                }
            }
        }
        path.pop();
        state.insert(v.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in graph.keys() {
        if !state.contains_key(v.as_str()) {
            if let Some(c) = visit(v, graph, &mut state, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

#[test]
fn the_scan_finds_a_cycle_and_a_wrong_import() {
    let graph: BTreeMap<String, BTreeSet<String>> =
        [("a", vec!["b"]), ("b", vec!["c"]), ("c", vec!["a"])]
            .into_iter()
            .map(|(k, v)| (k.into(), v.into_iter().map(String::from).collect()))
            .collect();
    assert_eq!(find_cycle(&graph).unwrap(), ["a", "b", "c", "a"]);
    let code = production_code(
        "use crate::sched::{plan::Plan, problem};\nuse super::{x, y::Z};\n// crate::cli\n#[cfg(test)]\nmod tests { use crate::pipeline; }",
    );
    assert_eq!(heads(&code, "crate::"), ["sched"]);
    assert_eq!(heads(&code, "crate::sched::"), ["plan", "problem"]);
    assert_eq!(heads(&code, "super::"), ["x", "y"]);
}
