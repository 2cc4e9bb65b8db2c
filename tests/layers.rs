//! The crate's layers: every `crate::…` path in the library's code (comments left out) is an
//! edge from the module that names it to the module it names. Each folder of src/ is a floor;
//! no edge may go up a floor, and no modules may import each other in a circle (within a folder
//! either). A new folder must be given a floor in [`FLOORS`].

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Floor of each folder of src/, lowest first: a module may name modules on its own floor or
/// below.
const FLOORS: &[(&str, u32)] = &[
    // labels, errors, the world's geometry and constants, the clock, threads
    ("base", 1),
    // a creature's components and its file
    ("body", 2),
    // stages 1–3: the body pass, oscillation, friction, integration, stability
    ("dynamics", 3),
    // stages 4–7 and their rules: grids, sensing, capture, reproduction, contests, mutation
    ("evolution", 4),
    // files: scenarios, creature files, checkpoints, run folders
    ("io", 5),
    // a world that runs: the plugin group, the headless runner, resume, whole runs
    ("sim", 6),
    // pictures (the `pictures` feature)
    ("pictures", 7),
    // experiments: accuracy, batches, the replication, the reference kernel
    ("experiments", 8),
    // the live window (the `viewer` feature)
    ("viewer", 9),
];

fn floor(module: &str) -> u32 {
    let top = module.split("::").next().unwrap_or(module);
    FLOORS
        .iter()
        .find(|(m, _)| *m == top)
        .map(|(_, f)| *f)
        .unwrap_or_else(|| {
            panic!("folder `{top}` has no floor: add it to FLOORS in tests/layers.rs (modules live in folders)")
        })
}

/// The library's modules: path under src/ → module path (`a::b`).
fn modules(src: &Path) -> BTreeMap<String, std::path::PathBuf> {
    fn walk(dir: &Path, prefix: &str, out: &mut BTreeMap<String, std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).expect("src folder") {
            let p = e.expect("entry").path();
            let name = p.file_stem().expect("name").to_string_lossy().into_owned();
            if p.is_dir() {
                walk(&p, &format!("{prefix}{name}::"), out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let module = match name.as_str() {
                    "mod" => prefix.trim_end_matches("::").to_string(),
                    _ => format!("{prefix}{name}"),
                };
                out.insert(module, p);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(src, "", &mut out);
    // The library's root and the binary are not layers.
    out.remove("lib");
    out.remove("main");
    out.retain(|m, _| !m.starts_with("cli"));
    out
}

/// `text` without comments (line comments, doc comments, block comments); string literals are
/// kept as they are, which is harmless here.
fn code(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("//") {
            rest = after.find('\n').map_or("", |i| &after[i..]);
        } else if let Some(after) = rest.strip_prefix("/*") {
            rest = after.find("*/").map_or("", |i| &after[i + 2..]);
        } else if let Some(after) = rest.strip_prefix('"') {
            // A string literal: skip it whole, so that "//" inside one is not a comment.
            let mut end = 0;
            let mut escaped = false;
            for (i, c) in after.char_indices() {
                if escaped {
                    escaped = false;
                } else if c == '\\' {
                    escaped = true;
                } else if c == '"' {
                    end = i + 1;
                    break;
                }
            }
            out.push_str("\"\"");
            rest = &after[end..];
        } else {
            let c = rest.chars().next().expect("not empty");
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

/// Every module path named as `crate::a::b…` or inside `crate::{…}` groups.
fn named_paths(code: &str) -> Vec<String> {
    fn ident_path(s: &str) -> String {
        let mut path = String::new();
        let mut rest = s;
        loop {
            let len = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            if len == 0 {
                break;
            }
            if !path.is_empty() {
                path.push_str("::");
            }
            path.push_str(&rest[..len]);
            match rest[len..].strip_prefix("::") {
                Some(r) if r.starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_') => {
                    rest = r
                }
                _ => break,
            }
        }
        path
    }
    /// The items of a `{…}` group at its top level.
    fn group(s: &str) -> Vec<String> {
        let mut items = Vec::new();
        let mut depth = 0;
        let mut start = 0;
        for (i, c) in s.char_indices() {
            match c {
                '{' => depth += 1,
                '}' if depth == 0 => {
                    items.push(s[start..i].trim().to_string());
                    return items;
                }
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    items.push(s[start..i].trim().to_string());
                    start = i + 1;
                }
                _ => {}
            }
        }
        items
    }
    let mut out = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let after = &code[i + "crate::".len()..];
        if let Some(inner) = after.strip_prefix('{') {
            out.extend(group(inner).iter().map(|item| ident_path(item)));
        } else {
            out.push(ident_path(after));
        }
    }
    out.retain(|p| !p.is_empty());
    out
}

/// The module a path names: its longest prefix that is a module.
fn resolve(path: &str, modules: &BTreeMap<String, std::path::PathBuf>) -> Option<String> {
    let parts: Vec<&str> = path.split("::").collect();
    (1..=parts.len())
        .rev()
        .map(|n| parts[..n].join("::"))
        .find(|m| modules.contains_key(m))
}

fn edges() -> BTreeSet<(String, String)> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let modules = modules(&src);
    let mut edges = BTreeSet::new();
    for (module, file) in &modules {
        let text = std::fs::read_to_string(file).expect("source");
        for path in named_paths(&code(&text)) {
            if let Some(to) = resolve(&path, &modules)
                && to != *module
                && !module.starts_with(&format!("{to}::"))
            {
                edges.insert((module.clone(), to));
            }
        }
    }
    edges
}

/// The strongly connected components of more than one module (Tarjan).
fn cycles(edges: &BTreeSet<(String, String)>) -> Vec<Vec<String>> {
    let nodes: BTreeSet<&String> = edges.iter().flat_map(|(a, b)| [a, b]).collect();
    let nodes: Vec<&String> = nodes.into_iter().collect();
    let index_of: BTreeMap<&String, usize> =
        nodes.iter().enumerate().map(|(i, n)| (*n, i)).collect();
    let mut next: Vec<Vec<usize>> = vec![Vec::new(); nodes.len()];
    for (a, b) in edges {
        next[index_of[a]].push(index_of[b]);
    }
    struct State {
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        counter: usize,
        out: Vec<Vec<usize>>,
    }
    fn visit(v: usize, next: &[Vec<usize>], s: &mut State) {
        s.index[v] = Some(s.counter);
        s.low[v] = s.counter;
        s.counter += 1;
        s.stack.push(v);
        s.on_stack[v] = true;
        for &w in &next[v] {
            match s.index[w] {
                None => {
                    visit(w, next, s);
                    s.low[v] = s.low[v].min(s.low[w]);
                }
                Some(i) if s.on_stack[w] => s.low[v] = s.low[v].min(i),
                Some(_) => {}
            }
        }
        if Some(s.low[v]) == s.index[v] {
            let mut component = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack[w] = false;
                component.push(w);
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                s.out.push(component);
            }
        }
    }
    let n = nodes.len();
    let mut s = State {
        index: vec![None; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::new(),
        counter: 0,
        out: Vec::new(),
    };
    for v in 0..n {
        if s.index[v].is_none() {
            visit(v, &next, &mut s);
        }
    }
    s.out
        .into_iter()
        .map(|c| {
            let mut names: Vec<String> = c.into_iter().map(|i| nodes[i].clone()).collect();
            names.sort();
            names
        })
        .collect()
}

#[test]
fn no_module_names_one_above_its_floor() {
    let edges = edges();
    assert!(
        edges.len() > 100,
        "the checker found the crate's imports ({})",
        edges.len()
    );
    let upward: BTreeSet<(String, String)> = edges
        .iter()
        .filter(|(a, b)| floor(b) > floor(a))
        .cloned()
        .collect();
    assert!(
        upward.is_empty(),
        "imports that go up a floor (tests/layers.rs, FLOORS): {upward:?}"
    );
    let cycles = cycles(&edges);
    assert!(
        cycles.is_empty(),
        "modules that import each other in a circle: {cycles:?}"
    );
    println!("{} import edges, no cycle", edges.len());
}

#[test]
fn the_checker_reads_paths_and_skips_comments() {
    let text = "use crate::{a::B, c::{D, e::F}};\n// crate::nope\nlet x = crate::g::h(\"// crate::s\");\n/* crate::k */";
    let mut paths = named_paths(&code(text));
    paths.sort();
    assert_eq!(paths, ["a::B", "c", "g::h"]);
}
