//! The library's top-level modules form a layered, acyclic graph (scene → sim → stages →
//! data): a module that imports one which imports it back is a seam that the parallel
//! backends cannot cut along. This reads every `crate::` path in `src/` (comments left out)
//! and fails on any cycle, naming a line of each edge in it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Where each top-level module imports each other one: module → imported → first `file:line`.
type Graph = BTreeMap<String, BTreeMap<String, String>>;

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a line without its `//` comment (doc links name modules without importing
/// them). String literals holding `//` do not occur in front of a `crate::` path here.
fn code(line: &str) -> &str {
    line.split("//").next().unwrap_or("")
}

/// The modules every `crate::NAME` on the line names.
fn imported(line: &str) -> impl Iterator<Item = &str> {
    code(line).match_indices("crate::").filter_map(move |(at, _)| {
        let before = code(line)[..at].chars().next_back();
        // `polydem_crate::` or `my_crate::` are not this crate
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            return None;
        }
        let rest = &code(line)[at + "crate::".len()..];
        let end = rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(rest.len());
        Some(&rest[..end]).filter(|m| !m.is_empty())
    })
}

fn graph(src: &Path) -> Graph {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    files.sort();
    let mut g = Graph::new();
    for file in files {
        let rel = file.strip_prefix(src).unwrap();
        let top = rel.iter().next().unwrap().to_string_lossy().trim_end_matches(".rs").to_string();
        if top == "main" || top == "lib" {
            continue; // the binary and the crate root sit above every module
        }
        let text = std::fs::read_to_string(&file).unwrap();
        for (n, line) in text.lines().enumerate() {
            for m in imported(line) {
                if m != top {
                    let at = format!("src/{}:{}", rel.display(), n + 1);
                    g.entry(top.clone()).or_default().entry(m.to_string()).or_insert(at);
                }
            }
        }
    }
    g
}

/// Strongly connected components with more than one module (Tarjan).
fn cycles(g: &Graph) -> Vec<Vec<String>> {
    struct Tarjan<'a> {
        g: &'a Graph,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on_stack: BTreeSet<&'a str>,
        found: Vec<Vec<String>>,
    }
    impl<'a> Tarjan<'a> {
        fn visit(&mut self, v: &'a str) {
            let i = self.index.len();
            self.index.insert(v, i);
            self.low.insert(v, i);
            self.stack.push(v);
            self.on_stack.insert(v);
            for w in self.g.get(v).into_iter().flat_map(|e| e.keys()) {
                if !self.index.contains_key(w.as_str()) {
                    self.visit(w);
                    let lw = self.low[w.as_str()];
                    self.low.insert(v, self.low[v].min(lw));
                } else if self.on_stack.contains(w.as_str()) {
                    let iw = self.index[w.as_str()];
                    self.low.insert(v, self.low[v].min(iw));
                }
            }
            if self.low[v] == self.index[v] {
                let mut comp = Vec::new();
                loop {
                    let w = self.stack.pop().unwrap();
                    self.on_stack.remove(w);
                    comp.push(w.to_string());
                    if w == v {
                        break;
                    }
                }
                if comp.len() > 1 {
                    comp.sort();
                    self.found.push(comp);
                }
            }
        }
    }
    let mut t = Tarjan {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        found: Vec::new(),
    };
    for v in g.keys() {
        if !t.index.contains_key(v.as_str()) {
            t.visit(v);
        }
    }
    t.found
}

#[test]
fn top_level_modules_import_no_module_that_imports_them_back() {
    let g = graph(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    assert!(g.len() > 10, "the graph was read ({} modules)", g.len());
    let mut report = String::new();
    for comp in cycles(&g) {
        report += &format!("cycle among {comp:?}:\n");
        for a in &comp {
            for (b, at) in g.get(a).into_iter().flatten().filter(|(b, _)| comp.contains(b)) {
                report += &format!("  {a} -> {b} at {at}\n");
            }
        }
    }
    assert!(report.is_empty(), "{report}");
}

/// The stages and the data below them never name the step loop or anything above it, so that
/// a backend can run a stage without a `Simulation`.
#[test]
fn stages_and_data_never_import_the_layers_above_them() {
    let g = graph(&Path::new(env!("CARGO_MANIFEST_DIR")).join("src"));
    let above = [
        "sim",
        "scene",
        "run",
        "bench",
        "calibrate",
        "accuracy",
        "checkpoint",
        "io",
        "probe",
        "progress",
        "replicates",
    ];
    let below = [
        "atomic_file",
        "bucket",
        "chunks",
        "codec",
        "config",
        "contact",
        "controller",
        "csv",
        "domain",
        "error",
        "gas",
        "guard",
        "hash",
        "integrate",
        "material",
        "neighbor",
        "particles",
        "prescribed",
        "stats",
        "team",
        "timers",
        "timestep",
        "wall",
    ];
    let unplaced: Vec<&String> =
        g.keys().filter(|m| !above.contains(&m.as_str()) && !below.contains(&m.as_str())).collect();
    assert!(unplaced.is_empty(), "modules in no layer (place each in `above` or `below` here): {unplaced:?}");
    let mut wrong = Vec::new();
    for m in below {
        for (b, at) in g.get(m).into_iter().flatten() {
            if above.contains(&b.as_str()) {
                wrong.push(format!("{m} -> {b} at {at}"));
            }
        }
    }
    assert!(wrong.is_empty(), "a lower layer imports a higher one:\n{}", wrong.join("\n"));
}

/// The checker sees a cycle when there is one (so a green run means something).
#[test]
fn a_planted_cycle_is_found() {
    let mut g = Graph::new();
    for (a, b) in [("sim", "guard"), ("guard", "contact"), ("contact", "sim"), ("sim", "particles")] {
        g.entry(a.into()).or_default().insert(b.into(), "planted".into());
    }
    assert_eq!(cycles(&g), vec![vec!["contact".to_string(), "guard".into(), "sim".into()]]);
    assert_eq!(imported("use crate::a::b; // crate::c").collect::<Vec<_>>(), ["a"]);
    assert_eq!(imported("polydem_crate::x + crate::y::z").collect::<Vec<_>>(), ["y"]);
}
