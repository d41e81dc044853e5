//! Data flows one way: no import cycle between the library's top-level
//! modules (`src/<name>.rs` or `src/<name>/`, as `src/lib.rs` declares
//! them). Each file's `crate::<module>` paths (`use crate::{a, b::c}`
//! groups included) are its module's dependencies; `super::` stays inside a
//! top-level module, so it never adds one. The binary (`src/main.rs`,
//! `src/cli/`) sits on top and is left out.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

type Graph = BTreeMap<String, BTreeSet<String>>;

/// The top-level modules `src/lib.rs` declares.
fn top_level_modules(lib: &str) -> BTreeSet<String> {
    lib.lines()
        .filter_map(|line| {
            let line = line.trim();
            let rest = line
                .strip_prefix("pub mod ")
                .or(line.strip_prefix("mod "))?;
            Some(rest.strip_suffix(';')?.trim().to_string())
        })
        .collect()
}

/// The text without comments (`//` to the end of a line, doc comments
/// included): a path in prose is no dependency.
fn without_comments(text: &str) -> String {
    text.lines()
        .map(|line| match line.find("//") {
            Some(start) => &line[..start],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first identifier of `text`.
fn identifier(text: &str) -> &str {
    let end = text
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// The names at the top of a `{…}` group that starts `text` (after `{`).
fn group_heads(text: &str) -> Vec<String> {
    let mut heads = Vec::new();
    let mut depth = 0;
    let mut at_item_start = true;
    for (index, c) in text.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => break,
            '}' => depth -= 1,
            ',' if depth == 0 => at_item_start = true,
            c if at_item_start && depth == 0 && !c.is_whitespace() => {
                heads.push(identifier(&text[index..]).to_string());
                at_item_start = false;
            }
            _ => {}
        }
    }
    heads
}

/// The modules a source file names through `crate::`.
fn crate_references(text: &str) -> BTreeSet<String> {
    let text = without_comments(text);
    let mut names = BTreeSet::new();
    for (start, _) in text.match_indices("crate::") {
        let preceded = text[..start]
            .chars()
            .next_back()
            .is_some_and(|c| c.is_alphanumeric() || c == '_' || c == '$');
        if preceded {
            continue;
        }
        let rest = &text[start + "crate::".len()..];
        match rest.strip_prefix('{') {
            Some(group) => names.extend(group_heads(group)),
            None => {
                names.insert(identifier(rest).to_string());
            }
        }
    }
    names
}

/// Every `.rs` file under `folder`.
fn rust_files(folder: &Path, files: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(folder).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, files);
        } else if path.extension().is_some_and(|extension| extension == "rs") {
            files.push(path);
        }
    }
}

/// Each top-level module and the others it uses, from `(path under src/,
/// text)` pairs.
fn module_graph(modules: &BTreeSet<String>, files: &[(String, String)]) -> Graph {
    let mut graph: Graph = modules
        .iter()
        .map(|m| (m.clone(), BTreeSet::new()))
        .collect();
    for (path, text) in files {
        let first = path.split('/').next().unwrap_or_default();
        let module = first.strip_suffix(".rs").unwrap_or(first);
        let Some(uses) = graph.get_mut(module) else {
            continue;
        };
        for name in crate_references(text) {
            if name != module && modules.contains(&name) {
                uses.insert(name);
            }
        }
    }
    graph
}

/// A cycle of the graph, as the modules along it (the first again at the
/// end), if there is one.
fn find_cycle(graph: &Graph) -> Option<Vec<String>> {
    fn visit(
        graph: &Graph,
        module: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|m| m == module) {
            let mut cycle = path[start..].to_vec();
            cycle.push(module.to_string());
            return Some(cycle);
        }
        if done.contains(module) {
            return None;
        }
        path.push(module.to_string());
        for next in &graph[module] {
            if let Some(cycle) = visit(graph, next, path, done) {
                return Some(cycle);
            }
        }
        path.pop();
        done.insert(module.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|module| visit(graph, module, &mut Vec::new(), &mut done))
}

/// Which files of `from` name `to`, for the message.
fn naming_files(files: &[(String, String)], from: &str, to: &str) -> Vec<String> {
    files
        .iter()
        .filter(|(path, text)| {
            (path.starts_with(&format!("{from}/")) || path == &format!("{from}.rs"))
                && crate_references(text).contains(to)
        })
        .map(|(path, _)| format!("src/{path}"))
        .collect()
}

#[test]
fn no_import_cycle_between_top_level_modules() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let modules = top_level_modules(&std::fs::read_to_string(src.join("lib.rs")).unwrap());
    assert!(modules.len() > 10, "{modules:?}");
    let mut paths = Vec::new();
    rust_files(&src, &mut paths);
    let files: Vec<(String, String)> = paths
        .iter()
        .map(|path| {
            let relative = path.strip_prefix(&src).unwrap();
            let relative = relative.to_string_lossy().replace('\\', "/");
            (relative, std::fs::read_to_string(path).unwrap())
        })
        .filter(|(path, _)| path != "main.rs" && path != "lib.rs" && !path.starts_with("cli/"))
        .collect();
    let graph = module_graph(&modules, &files);
    if let Some(cycle) = find_cycle(&graph) {
        let edges: Vec<String> = cycle
            .windows(2)
            .map(|pair| {
                let named = naming_files(&files, &pair[0], &pair[1]);
                format!("{} → {} ({})", pair[0], pair[1], named.join(", "))
            })
            .collect();
        panic!(
            "import cycle between top-level modules: {}\n  {}",
            cycle.join(" → "),
            edges.join("\n  ")
        );
    }
}

#[test]
fn the_check_finds_a_cycle_through_use_groups_and_ignores_comments() {
    let modules: BTreeSet<String> = ["a", "b", "c"].map(String::from).into();
    let file = |path: &str, text: &str| (path.to_string(), text.to_string());
    let acyclic = [
        file("a.rs", "use crate::b::Thing;\n/// see [`crate::c`]\n"),
        file("b/mod.rs", "mod inner;\nuse super::x;\n"),
        file("b/inner.rs", "fn f() -> crate::c::T { todo!() }\n"),
        file(
            "c.rs",
            "// crate::a would close a cycle, but this is a comment\n",
        ),
    ];
    let graph = module_graph(&modules, &acyclic);
    assert_eq!(graph["a"], ["b".to_string()].into());
    assert_eq!(graph["b"], ["c".to_string()].into());
    assert_eq!(find_cycle(&graph), None);
    let mut cyclic = acyclic.to_vec();
    cyclic.push(file(
        "c.rs",
        "use crate::{\n    FRAMES,\n    a::{x, y},\n};\n",
    ));
    let cycle = find_cycle(&module_graph(&modules, &cyclic)).expect("a cycle");
    assert_eq!(cycle, ["a", "b", "c", "a"].map(String::from));
}
