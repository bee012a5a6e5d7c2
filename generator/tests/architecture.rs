//! The crate's layering (ARCHITECTURE.md): `lib.rs` lists the top-level modules in data-flow
//! order, and each may use only those listed before it; no two source files use each other,
//! directly or through others. Read from the source text: every `crate::a::b` path outside
//! comments and unit-test modules is an arrow to the longest module prefix it names, and
//! `super::x` an arrow to the sibling `x`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Module path (`campaign::run`) of every source file under `src`, with the file.
fn modules(src: &Path) -> BTreeMap<String, PathBuf> {
    fn walk(dir: &Path, src: &Path, out: &mut BTreeMap<String, PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, src, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                let rel = p.strip_prefix(src).unwrap().with_extension("");
                let mut parts: Vec<String> = rel
                    .iter()
                    .map(|c| c.to_string_lossy().into_owned())
                    .collect();
                if parts.last().is_some_and(|l| l == "mod") {
                    parts.pop();
                }
                if parts == ["lib"] || parts == ["main"] {
                    continue;
                }
                out.insert(parts.join("::"), p);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(src, src, &mut out);
    out
}

/// The source without comment lines and without the unit-test module at its end.
fn code(text: &str) -> String {
    let body = text.split("#[cfg(test)]").next().unwrap_or("");
    body.lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Paths written after `prefix` (`crate::`, `super::`), brace groups expanded one level.
fn paths_after(code: &str, prefix: &str) -> Vec<String> {
    let mut out = Vec::new();
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_' || c == ':';
    for (i, _) in code.match_indices(prefix) {
        let before = code[..i].chars().next_back();
        if before.is_some_and(|c| c.is_ascii_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        let rest = &code[i + prefix.len()..];
        let end = rest.find(|c: char| !ident(c)).unwrap_or(rest.len());
        let base = rest[..end].trim_end_matches(':').to_string();
        out.push(base.clone());
        if rest[end..].starts_with('{') && rest[..end].ends_with("::") {
            let group = &rest[end + 1..rest[end..].find('}').map_or(rest.len(), |j| end + j)];
            for item in group.split(',') {
                let item = item.trim().split([' ', ':']).next().unwrap_or("");
                if !item.is_empty() && item != "self" {
                    out.push(format!("{base}::{item}"));
                }
            }
        }
    }
    out
}

/// The longest prefix of `path` that is a module.
fn resolve(path: &str, mods: &BTreeMap<String, PathBuf>) -> Option<String> {
    let segs: Vec<&str> = path.split("::").collect();
    (1..=segs.len())
        .rev()
        .map(|k| segs[..k].join("::"))
        .find(|c| mods.contains_key(c))
}

/// File-level arrows `from -> to` (a module's own submodules and ancestors excluded).
fn arrows(mods: &BTreeMap<String, PathBuf>) -> BTreeMap<String, BTreeSet<String>> {
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, file) in mods {
        let c = code(&std::fs::read_to_string(file).unwrap());
        let parent = m.rsplit_once("::").map(|(p, _)| p.to_string());
        let mut targets: Vec<String> = paths_after(&c, "crate::");
        for s in paths_after(&c, "super::") {
            if let Some(p) = &parent {
                targets.push(format!("{p}::{s}"));
            }
        }
        for t in targets {
            if let Some(r) = resolve(&t, mods) {
                let own = r == *m || m.starts_with(&format!("{r}::"));
                if !own {
                    edges.entry(m.clone()).or_default().insert(r);
                }
            }
        }
    }
    edges
}

/// The top-level modules in the order `lib.rs` declares them.
fn layer_order(lib: &str) -> Vec<String> {
    lib.lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|l| l.trim_end_matches(';').trim().to_string())
        .collect()
}

/// Every cycle (strongly connected component of more than one node) of the graph.
fn cycles(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    // Tarjan's algorithm, iterative over a small graph.
    struct S<'a> {
        edges: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<String, usize>,
        low: BTreeMap<String, usize>,
        stack: Vec<String>,
        on: BTreeSet<String>,
        next: usize,
        out: Vec<Vec<String>>,
    }
    fn visit(s: &mut S, v: &str) {
        s.index.insert(v.into(), s.next);
        s.low.insert(v.into(), s.next);
        s.next += 1;
        s.stack.push(v.into());
        s.on.insert(v.into());
        let succ: Vec<String> = s
            .edges
            .get(v)
            .map(|e| e.iter().cloned().collect())
            .unwrap_or_default();
        for w in succ {
            if !s.index.contains_key(&w) {
                visit(s, &w);
                let lw = s.low[&w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(lw);
            } else if s.on.contains(&w) {
                let iw = s.index[&w];
                let lv = s.low.get_mut(v).unwrap();
                *lv = (*lv).min(iw);
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            loop {
                let w = s.stack.pop().unwrap();
                s.on.remove(&w);
                let done = w == v;
                comp.push(w);
                if done {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                s.out.push(comp);
            }
        }
    }
    let mut s = S {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        next: 0,
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

#[test]
fn each_stage_uses_only_the_stages_before_it() {
    let src = src_dir();
    let mods = modules(&src);
    let order = layer_order(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    assert!(order.len() >= 10, "lib.rs lists {order:?}");
    let top = |m: &str| m.split("::").next().unwrap().to_string();
    for m in mods.keys() {
        assert!(
            order.contains(&top(m)),
            "{m} is not under a module lib.rs declares"
        );
    }
    let rank = |m: &str| order.iter().position(|o| *o == top(m)).unwrap();
    let mut up = Vec::new();
    for (from, tos) in arrows(&mods) {
        for to in tos {
            if top(&from) != top(&to) && rank(&to) > rank(&from) {
                up.push(format!("{from} -> {to}"));
            }
        }
    }
    assert!(up.is_empty(), "arrows to a later stage: {up:#?}");
}

#[test]
fn no_two_files_use_each_other() {
    let mods = modules(&src_dir());
    let found = cycles(&arrows(&mods));
    assert!(found.is_empty(), "import cycles: {found:?}");
}

#[test]
fn the_checks_see_an_arrow_back_and_a_cycle() {
    // The parser and the cycle finder on hand-made input: a `use` group, a `super::` sibling,
    // comment lines and a test module that must be ignored.
    let text = "//! see crate::cli\nuse crate::a::{self, b::X, c};\nfn f() { super::d::g(); }\n\
                #[cfg(test)]\nmod tests { use crate::e; }";
    let c = code(text);
    let mut p = paths_after(&c, "crate::");
    p.sort();
    assert_eq!(p, ["a", "a::b", "a::c"]);
    assert_eq!(paths_after(&c, "super::"), ["d::g"]);
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    g.entry("x".into()).or_default().insert("y".into());
    g.entry("y".into()).or_default().insert("z".into());
    assert!(cycles(&g).is_empty());
    g.entry("z".into()).or_default().insert("x".into());
    assert_eq!(cycles(&g), [vec!["x".to_string(), "y".into(), "z".into()]]);
}
