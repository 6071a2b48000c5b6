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
    &["serve"],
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

/// The items of a `{a::b, c}` group (the text after its `{`), each trimmed of the spaces and
/// commas before it.
fn group_items(group: &str) -> Vec<String> {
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
    items
        .into_iter()
        .map(|it| {
            it.trim_start_matches(|c: char| c.is_whitespace() || c == ',')
                .to_string()
        })
        .collect()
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
            for it in group_items(group) {
                let word = ident(&it);
                if !word.is_empty() {
                    out.push(word.to_string());
                }
            }
        } else {
            let word = ident(rest);
            if !word.is_empty() {
                out.push(word.to_string());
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

/// The rooms of the modules that have sub-folders by concern, lowest first. A room imports only
/// the rooms before it (and the module's own root, `mod.rs`); a new sub-folder gets a row here.
const ROOMS: &[(&str, &[&str])] = &[
    ("rl", &["env", "net", "train", "dispatch"]),
    ("sched", &["model", "exec", "output", "search"]),
    (
        "cli",
        &[
            "output", "device", "tools", "site", "plans", "studies", "whole", "on_site",
        ],
    ),
];

/// The module path of a file under `src/` (`rl/train/ppo.rs` → `rl::train::ppo`,
/// `rl/train/mod.rs` → `rl::train`).
fn module_path(rel: &Path) -> Vec<String> {
    let mut segs: Vec<String> = rel
        .iter()
        .map(|s| s.to_string_lossy().into_owned())
        .collect();
    let last = segs.pop().unwrap();
    let stem = last.trim_end_matches(".rs");
    if stem != "mod" {
        segs.push(stem.to_string());
    }
    segs
}

/// The words of an identifier starting at `s`.
fn ident(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// Every `crate::…` and `super::…` path of `code`, resolved against the file's module path
/// `module` into absolute paths (`super::x` in `rl/train/ppo.rs` → `rl::train::x`); a group
/// `{a::b, c}` gives one path per item, each with its item's first segment.
fn imports(code: &str, module: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let bytes = code.as_bytes();
    let mut i = 0;
    while i < code.len() {
        let rest = &code[i..];
        let starts = rest.starts_with("crate::") || rest.starts_with("super::");
        let before_ok = i == 0 || {
            let b = bytes[i - 1] as char;
            !(b.is_alphanumeric() || b == '_' || b == ':')
        };
        if !(starts && before_ok) {
            i += rest.chars().next().map_or(1, char::len_utf8);
            continue;
        }
        let mut base: Vec<String>;
        let mut r = rest;
        if let Some(x) = r.strip_prefix("crate::") {
            base = Vec::new();
            r = x;
        } else {
            base = module[..module.len() - 1].to_vec();
            r = &r["super::".len()..];
            while let Some(x) = r.strip_prefix("super::") {
                base.pop();
                r = x;
            }
        }
        loop {
            if let Some(group) = r.strip_prefix('{') {
                for it in group_items(group) {
                    let w = ident(&it);
                    if !w.is_empty() && w != "self" {
                        let mut path = base.clone();
                        path.push(w.to_string());
                        out.push(path);
                    }
                }
                break;
            }
            let w = ident(r);
            if w.is_empty() {
                out.push(base.clone());
                break;
            }
            base.push(w.to_string());
            r = &r[w.len()..];
            match r.strip_prefix("::") {
                Some(x) => r = x,
                None => {
                    out.push(base.clone());
                    break;
                }
            }
        }
        i += (rest.len() - r.len()).max(1);
    }
    out
}

/// Every folder under `src/` with the import graph between its children (files and
/// sub-folders): child → the other children its files (at any depth) import.
fn child_graphs() -> BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> {
    let mut graphs: BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    let mut dirs = vec![src()];
    while let Some(d) = dirs.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                let rel = path.strip_prefix(src()).unwrap();
                let key: Vec<String> = rel
                    .iter()
                    .map(|s| s.to_string_lossy().into_owned())
                    .collect();
                if key.len() == 1 && key[0] == "bin" {
                    continue;
                }
                let children: BTreeMap<String, BTreeSet<String>> = std::fs::read_dir(&path)
                    .unwrap()
                    .filter_map(|e| {
                        let p = e.unwrap().path();
                        let stem = p.file_stem()?.to_string_lossy().into_owned();
                        let keep = (p.is_dir()
                            && p.read_dir()
                                .unwrap()
                                .any(|f| f.unwrap().path().extension().is_some_and(|x| x == "rs")))
                            || (p.extension().is_some_and(|x| x == "rs")
                                && stem != "mod"
                                && !is_test_file(&stem));
                        keep.then(|| (stem, BTreeSet::new()))
                    })
                    .collect();
                graphs.insert(key, children);
                dirs.push(path);
            }
        }
    }
    for (file, code) in sources(&src()) {
        let module = module_path(Path::new(&file));
        for (dir, graph) in graphs.iter_mut() {
            if module.len() <= dir.len() || module[..dir.len()] != dir[..] {
                continue;
            }
            let own = module[dir.len()].clone();
            for path in imports(&code, &module) {
                if path.len() > dir.len() && path[..dir.len()] == dir[..] {
                    let to = &path[dir.len()];
                    if *to != own && graph.contains_key(to) {
                        graph.get_mut(&own).unwrap().insert(to.clone());
                    }
                }
            }
        }
    }
    graphs
}

#[test]
fn the_files_of_a_module_import_each_other_without_a_cycle() {
    let mut cycles = Vec::new();
    let mut edges_seen = 0;
    for (dir, graph) in child_graphs() {
        edges_seen += graph.values().map(BTreeSet::len).sum::<usize>();
        if let Some(cycle) = find_cycle(&graph) {
            cycles.push(format!("src/{}: {}", dir.join("/"), cycle.join(" → ")));
        }
    }
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
    assert!(
        edges_seen > 50,
        "only {edges_seen} file-to-file imports found"
    );
}

#[test]
fn the_rooms_of_a_module_import_only_the_rooms_below() {
    let graphs = child_graphs();
    let mut wrong = Vec::new();
    let mut few = Vec::new();
    for (module, rooms) in ROOMS {
        let graph = &graphs[&vec![module.to_string()]];
        let mut edges = 0;
        for child in graph.keys() {
            if !rooms.contains(&child.as_str()) {
                wrong.push(format!(
                    "src/{module}/{child}: in no room of ROOMS; give it a place in the order"
                ));
            }
        }
        for (from, tos) in graph {
            let Some(a) = rooms.iter().position(|r| r == from) else {
                continue;
            };
            for to in tos {
                edges += 1;
                match rooms.iter().position(|r| r == to) {
                    Some(b) if b < a => {}
                    _ => wrong.push(format!("src/{module}/{from} imports the room `{to}`")),
                }
            }
        }
        // Every room but the lowest imports one below it at least: a module whose scan finds
        // fewer imports than that is a scan that finds nothing.
        if edges < rooms.len() - 1 {
            few.push(format!(
                "src/{module}: only {edges} imports between its rooms"
            ));
        }
    }
    assert!(
        wrong.is_empty(),
        "rooms out of order:\n{}",
        wrong.join("\n")
    );
    assert!(few.is_empty(), "{}", few.join("\n"));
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
    let module: Vec<String> = ["rl", "train", "ppo"].map(String::from).to_vec();
    let paths = imports(
        "use super::{adam::Moments, config};\nuse super::super::net::host;\nuse crate::rl::env::realize::points;",
        &module,
    );
    let joined: Vec<String> = paths.iter().map(|p| p.join("::")).collect();
    assert_eq!(
        joined,
        [
            "rl::train::adam",
            "rl::train::config",
            "rl::net::host",
            "rl::env::realize::points"
        ]
    );
}
