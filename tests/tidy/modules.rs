//! The file-level module graph of a crate, and its cycles.
//!
//! An edge `a → b` means that file `a` names an item of file `b`: through a
//! `use` of a `crate::`, `super::`, `self::` or child-module path, or an inline
//! `crate::…`/`super::…` path in its code. Re-exports are followed to the file
//! that defines the item (`use crate::Segment`, re-exported by lib.rs from
//! `problem`, is an edge to `problem.rs`), so a cycle cannot hide behind the
//! crate root. `mod` declarations and re-exports (`pub use`, `pub(crate) use`)
//! are not edges: they say where items are seen, not what a file uses.
//! `#[cfg(test)]` inline modules are left out; test files are not.

use std::collections::{BTreeMap, BTreeSet};

/// A module inside a crate: `[]` is the crate root, `["priority", "sipp"]`
/// is `src/priority/sipp.rs` (or `src/priority/sipp/mod.rs`).
pub(crate) type ModPath = Vec<String>;

/// The module a file under `src/` holds: `lib.rs` and `main.rs` are the root,
/// `a/mod.rs` is `a`, `a/b.rs` is `a::b`.
pub(crate) fn module_of(rel: &str) -> ModPath {
    let stem = rel.strip_suffix(".rs").unwrap_or(rel);
    let mut parts: Vec<String> = stem.split('/').map(str::to_string).collect();
    if parts
        .last()
        .is_some_and(|l| l == "mod" || l == "lib" || l == "main")
    {
        parts.pop();
    }
    parts
}

/// One `use` statement's leaves: the path and, for `as`, the alias (`*` for a glob).
type Leaf = (Vec<String>, Option<String>);

/// A `use` statement: whether it re-exports (`pub`, `pub(crate)`, …), its leaves.
struct UseStmt {
    public: bool,
    leaves: Vec<Leaf>,
}

fn is_ident(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

/// The tokens of a use tree: identifiers, `::`, `{`, `}`, `,`, `*`.
fn tokens(tree: &str) -> Vec<String> {
    let chars: Vec<char> = tree.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if is_ident(c) {
            let start = i;
            while i < chars.len() && is_ident(chars[i]) {
                i += 1;
            }
            out.push(chars[start..i].iter().collect());
        } else if c == ':' && chars.get(i + 1) == Some(&':') {
            out.push("::".to_string());
            i += 2;
        } else if "{},*".contains(c) {
            out.push(c.to_string());
            i += 1;
        } else {
            i += 1;
        }
    }
    out
}

/// Expands the use tree at `toks[*i..]` under `prefix` into its leaves.
fn expand(toks: &[String], i: &mut usize, prefix: Vec<String>, out: &mut Vec<Leaf>) {
    let mut path = prefix;
    while let Some(t) = toks.get(*i) {
        match t.as_str() {
            "::" => *i += 1,
            "{" => {
                *i += 1;
                while let Some(t) = toks.get(*i) {
                    match t.as_str() {
                        "}" => {
                            *i += 1;
                            break;
                        }
                        "," => *i += 1,
                        _ => expand(toks, i, path.clone(), out),
                    }
                }
                return;
            }
            "*" => {
                *i += 1;
                out.push((path, Some("*".to_string())));
                return;
            }
            "," | "}" => return,
            ident => {
                *i += 1;
                if ident != "self" || path.is_empty() {
                    path.push(ident.to_string());
                }
                match toks.get(*i).map(String::as_str) {
                    Some("::") => *i += 1,
                    Some("as") => {
                        let alias = toks.get(*i + 1).cloned();
                        *i += 2;
                        out.push((path, alias));
                        return;
                    }
                    _ => {
                        out.push((path, None));
                        return;
                    }
                }
            }
        }
    }
}

/// The code without `#[cfg(test)]` inline modules (`#[cfg(test)] mod x { … }`).
fn without_test_modules(code: &str) -> String {
    let mut out = code.to_string();
    while let Some(at) = out.find("#[cfg(test)]") {
        let rest = &out[at..];
        let head_end = rest.find(['{', ';']).unwrap_or(rest.len());
        let is_inline_mod = rest[..head_end].contains("mod ") && rest[head_end..].starts_with('{');
        if !is_inline_mod {
            // Blank the attribute only, keep looking.
            out.replace_range(at..at + "#[cfg(test)]".len(), &" ".repeat(12));
            continue;
        }
        let open = at + head_end;
        let mut depth = 0usize;
        let mut end = out.len();
        for (k, c) in out[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k + 1;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.replace_range(at..end, "");
    }
    out
}

/// The file's `use` statements, and its code with them blanked out.
fn use_statements(code: &str) -> (Vec<UseStmt>, String) {
    let mut stmts = Vec::new();
    let mut rest = code.to_string();
    let mut from = 0;
    while let Some(k) = rest[from..].find("use ") {
        let at = from + k;
        from = at + 4;
        if rest[..at].chars().last().is_some_and(is_ident) {
            continue;
        }
        let Some(end) = rest[at..].find(';').map(|e| at + e) else {
            break;
        };
        // The statement's own head: back to the previous item's end (attributes included).
        let head = &rest[rest[..at].rfind([';', '{', '}']).map_or(0, |i| i + 1)..at];
        let public = head
            .split_whitespace()
            .any(|w| w == "pub" || w.starts_with("pub("));
        let toks = tokens(&rest[at + 4..end]);
        let mut leaves = Vec::new();
        let mut i = 0;
        expand(&toks, &mut i, Vec::new(), &mut leaves);
        stmts.push(UseStmt { public, leaves });
        rest.replace_range(at..end, &" ".repeat(end - at));
        from = end;
    }
    (stmts, rest)
}

/// Inline `crate::a::b` and `super::a` paths in code (use statements removed).
fn inline_paths(code: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for root in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(k) = code[from..].find(root) {
            let at = from + k;
            from = at + root.len();
            if code[..at]
                .chars()
                .last()
                .is_some_and(|c| is_ident(c) || c == ':')
            {
                continue;
            }
            let mut path = vec![root.trim_end_matches(':').to_string()];
            let mut rest = &code[at + root.len()..];
            loop {
                let ident: String = rest.chars().take_while(|c| is_ident(*c)).collect();
                if ident.is_empty() {
                    break;
                }
                rest = &rest[ident.len()..];
                path.push(ident);
                match rest.strip_prefix("::") {
                    Some(r) => rest = r,
                    None => break,
                }
            }
            out.push(path);
        }
    }
    out
}

/// A crate's module graph: for each module, the modules it uses, each with
/// one path that shows it.
pub(crate) struct Graph {
    pub(crate) edges: BTreeMap<ModPath, BTreeMap<ModPath, String>>,
}

struct Module {
    uses: Vec<UseStmt>,
    inline: Vec<Vec<String>>,
}

/// Builds the graph of one crate from its files: (module, code only).
pub(crate) fn graph(files: &[(ModPath, String)]) -> Graph {
    let mods: BTreeMap<ModPath, Module> = files
        .iter()
        .map(|(m, code)| {
            let (uses, rest) = use_statements(&without_test_modules(code));
            let inline = inline_paths(&rest);
            (m.clone(), Module { uses, inline })
        })
        .collect();
    let mut edges: BTreeMap<ModPath, BTreeMap<ModPath, String>> = BTreeMap::new();
    for (m, module) in &mods {
        let mut targets: BTreeMap<ModPath, String> = BTreeMap::new();
        let paths = module
            .uses
            .iter()
            .filter(|u| !u.public)
            .flat_map(|u| u.leaves.iter().map(|(p, _)| p.clone()))
            .chain(module.inline.iter().cloned());
        for path in paths {
            if let Some(to) = resolve(&mods, m, &path, 0)
                && &to != m
            {
                targets.entry(to).or_insert_with(|| path.join("::"));
            }
        }
        edges.insert(m.clone(), targets);
    }
    Graph { edges }
}

/// The module that defines what `path` (as written in module `m`) names, or
/// `None` for a path outside the crate (std, other crates).
fn resolve(
    mods: &BTreeMap<ModPath, Module>,
    m: &ModPath,
    path: &[String],
    depth: usize,
) -> Option<ModPath> {
    if depth > 8 {
        return None;
    }
    let (mut cur, rest): (ModPath, &[String]) = match path.first().map(String::as_str) {
        Some("crate") => (Vec::new(), &path[1..]),
        Some("self") => (m.clone(), &path[1..]),
        Some("super") => {
            let mut base = m.clone();
            let mut k = 0;
            while path.get(k).is_some_and(|s| s == "super") {
                base.pop();
                k += 1;
            }
            (base, &path[k..])
        }
        Some(first) => {
            // A relative path names a child module of `m` (else it is another crate).
            let mut child = m.clone();
            child.push(first.to_string());
            if !mods.contains_key(&child) {
                return None;
            }
            (m.clone(), path)
        }
        None => return None,
    };
    for seg in rest {
        let mut next = cur.clone();
        next.push(seg.clone());
        if mods.contains_key(&next) {
            cur = next;
            continue;
        }
        // An item of `cur`: defined there, or re-exported by it.
        if let Some(target) = reexport(mods, &cur, seg) {
            return resolve(mods, &cur, &target, depth + 1);
        }
        break;
    }
    Some(cur)
}

/// The path a module re-exports `name` from (`pub use a::b::Name;`).
fn reexport(mods: &BTreeMap<ModPath, Module>, m: &ModPath, name: &str) -> Option<Vec<String>> {
    let module = mods.get(m)?;
    module
        .uses
        .iter()
        .filter(|u| u.public)
        .flat_map(|u| u.leaves.iter())
        .find(|(p, alias)| match alias.as_deref() {
            Some("*") => false,
            Some(a) => a == name,
            None => p.last().is_some_and(|l| l == name),
        })
        .map(|(p, _)| p.clone())
}

/// The graph's cycles: its strongly connected components of more than one
/// module (Tarjan's algorithm), each sorted.
pub(crate) fn cycles(g: &Graph) -> Vec<Vec<ModPath>> {
    struct State<'a> {
        g: &'a Graph,
        index: BTreeMap<&'a ModPath, usize>,
        low: BTreeMap<&'a ModPath, usize>,
        stack: Vec<&'a ModPath>,
        on_stack: BTreeSet<&'a ModPath>,
        out: Vec<Vec<ModPath>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a ModPath) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on_stack.insert(v);
        for w in s.g.edges.get(v).into_iter().flat_map(|e| e.keys()) {
            if !s.index.contains_key(w) {
                visit(s, w);
                let lw = s.low[w];
                let lv = s.low[v];
                s.low.insert(v, lv.min(lw));
            } else if s.on_stack.contains(w) {
                let iw = s.index[w];
                let lv = s.low[v];
                s.low.insert(v, lv.min(iw));
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on_stack.remove(w);
                comp.push(w.clone());
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                s.out.push(comp);
            }
        }
    }
    let mut s = State {
        g,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on_stack: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in g.edges.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out.sort();
    s.out
}

/// A module as a reader finds it: `crate` for the root, else `a::b`.
pub(crate) fn name(m: &ModPath) -> String {
    if m.is_empty() {
        "crate".to_string()
    } else {
        m.join("::")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn files(list: &[(&str, &str)]) -> Vec<(ModPath, String)> {
        list.iter()
            .map(|(f, code)| (module_of(f), code.to_string()))
            .collect()
    }

    fn names(g: &Graph) -> Vec<Vec<String>> {
        cycles(g)
            .iter()
            .map(|c| c.iter().map(name).collect())
            .collect()
    }

    #[test]
    fn a_cycle_through_grouped_imports_and_a_root_reexport_is_found() {
        let g = graph(&files(&[
            ("lib.rs", "mod a; mod b; mod c; mod d; pub use a::Alpha;"),
            (
                "a.rs",
                "use crate::{b::Beta, c::f as g};\npub struct Alpha;",
            ),
            ("b.rs", "use crate::Alpha;\npub struct Beta;"),
            ("c.rs", "pub fn f() {}"),
            ("d.rs", "pub fn h() { super::a::Alpha; }"),
        ]));
        assert_eq!(names(&g), vec![vec!["a", "b"]]);
        assert_eq!(
            g.edges[&module_of("a.rs")][&module_of("b.rs")],
            "crate::b::Beta"
        );
        assert!(g.edges[&module_of("d.rs")].contains_key(&module_of("a.rs")));
        assert!(g.edges[&module_of("a.rs")].contains_key(&module_of("c.rs")));
    }

    #[test]
    fn a_chain_is_no_cycle_and_test_modules_do_not_count() {
        let g = graph(&files(&[
            ("lib.rs", "mod a; mod b; mod c;"),
            ("a.rs", "use crate::b::x;"),
            (
                "b/mod.rs",
                "use super::c::y;\n#[cfg(test)]\nmod tests { use crate::a::z; }",
            ),
            ("c.rs", "pub fn y() {}"),
        ]));
        assert!(cycles(&g).is_empty(), "{:?}", names(&g));
        assert_eq!(g.edges[&module_of("b/mod.rs")].len(), 1);
    }

    #[test]
    fn a_reexport_behind_an_attribute_is_followed_and_a_plain_use_after_pub_code_is_an_edge() {
        let g = graph(&files(&[
            (
                "lib.rs",
                "mod a; mod b; mod c;\n#[doc(hidden)]\npub(crate) use a::Alpha;",
            ),
            ("a.rs", "pub(crate) fn f(x: u8) {}\npub struct Alpha;"),
            ("b.rs", "pub(crate) fn g(y: u8) {}\nuse crate::Alpha;"),
            ("c.rs", "use crate::b::g;"),
        ]));
        assert_eq!(
            g.edges[&module_of("b.rs")].keys().collect::<Vec<_>>(),
            [&module_of("a.rs")]
        );
        assert_eq!(
            g.edges[&module_of("c.rs")].keys().collect::<Vec<_>>(),
            [&module_of("b.rs")]
        );
        assert!(
            g.edges[&module_of("lib.rs")].is_empty(),
            "a re-export is no edge"
        );
    }

    #[test]
    fn a_parent_and_its_child_that_use_each_other_are_a_cycle() {
        let g = graph(&files(&[
            ("lib.rs", "mod p;"),
            ("p/mod.rs", "mod k;\nuse k::run;\npub(crate) struct Shared;"),
            ("p/k.rs", "use super::Shared as S;\npub fn run() {}"),
        ]));
        assert_eq!(names(&g), vec![vec!["p", "p::k"]]);
    }
}
