//! The workspace's shape: plugins never depend on the app, no import circles, Reflect.
//!
//! Each rule is checked on the real tree, and each checker is shown to catch a breach on
//! a small made-up case, so a checker that silently found nothing would fail here too.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The plugin crates' folders.
fn plugin_crates() -> Vec<PathBuf> {
    let mut crates: Vec<PathBuf> = std::fs::read_dir(root().join("plugins"))
        .expect("plugins/")
        .map(|entry| entry.expect("an entry").path())
        .filter(|path| path.join("Cargo.toml").is_file())
        .collect();
    crates.sort();
    crates
}

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("a source folder") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The names of the dependencies of every kind in a manifest.
fn dependencies(manifest: &str) -> BTreeSet<String> {
    let value: toml::Table = manifest.parse().expect("a manifest that parses");
    ["dependencies", "dev-dependencies", "build-dependencies"]
        .iter()
        .filter_map(|kind| value.get(*kind).and_then(|v| v.as_table()))
        .flat_map(|table| table.keys().cloned())
        .collect()
}

#[test]
fn no_plugin_crate_depends_on_the_app() {
    let crates = plugin_crates();
    assert!(crates.len() >= 10, "found only {crates:?}");
    for dir in crates {
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).expect("a manifest");
        let deps = dependencies(&manifest);
        assert!(
            !deps.contains("adof"),
            "{} depends on the application crate `adof`",
            dir.display()
        );
    }
    // The checker sees such a dependency.
    assert!(dependencies("[dependencies]\nadof = { path = \"../..\" }\n").contains("adof"));
}

/// The top-level module a file belongs to (`None` for the crate root).
fn top_module(src: &Path, file: &Path) -> Option<String> {
    let relative = file.strip_prefix(src).expect("a file under src");
    let first = relative.components().next()?.as_os_str().to_string_lossy();
    let name = first.trim_end_matches(".rs").to_string();
    (!matches!(name.as_str(), "lib" | "main")).then_some(name)
}

/// Code without comments (`//` to the line's end; doc comments included).
fn code_of(text: &str) -> String {
    text.lines()
        .map(|line| match line.find("//") {
            Some(i) => &line[..i],
            None => line,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules named by `crate::` paths in `code`, an item re-exported at the root
/// (`crate::Item`) counted for the module it comes from.
fn referenced_modules(
    code: &str,
    modules: &BTreeSet<String>,
    exported: &BTreeMap<String, String>,
) -> BTreeSet<String> {
    let mut found = BTreeSet::new();
    let mut add = |name: &str| {
        if modules.contains(name) {
            found.insert(name.to_string());
        } else if let Some(module) = exported.get(name) {
            found.insert(module.clone());
        }
    };
    for (at, _) in code.match_indices("crate::") {
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for part in group[..end].split(',') {
                let name = part.trim().split("::").next().unwrap_or("").trim();
                add(name);
            }
        } else {
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            add(&rest[..end]);
        }
    }
    found
}

/// Items the crate root re-exports from a module: `pub use module::{A, B}` or
/// `pub use module::A`.
fn root_exports(root_code: &str, modules: &BTreeSet<String>) -> BTreeMap<String, String> {
    let mut exported = BTreeMap::new();
    for statement in root_code.split(';') {
        let Some(at) = statement.find("pub use ") else {
            continue;
        };
        let path = statement[at + "pub use ".len()..].trim();
        let Some((module, items)) = path.split_once("::") else {
            continue;
        };
        let module = module.trim_start_matches("crate::").trim();
        if !modules.contains(module) {
            continue;
        }
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            let name = item.trim().rsplit("::").next().unwrap_or("").trim();
            if !name.is_empty() {
                exported.insert(name.to_string(), module.to_string());
            }
        }
    }
    exported
}

/// The first circle among the modules' imports, if any (as the modules along it).
fn find_circle(edges: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        node: &str,
        edges: &BTreeMap<String, BTreeSet<String>>,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(start) = path.iter().position(|n| n == node) {
            let mut circle = path[start..].to_vec();
            circle.push(node.to_string());
            return Some(circle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in edges.get(node).into_iter().flatten() {
            if let Some(circle) = visit(next, edges, path, done) {
                return Some(circle);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    edges
        .keys()
        .find_map(|node| visit(node, edges, &mut Vec::new(), &mut done))
}

/// The import graph between the top-level modules of the crate whose sources are `src`.
fn import_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let files = rust_files(src);
    let modules: BTreeSet<String> = files.iter().filter_map(|f| top_module(src, f)).collect();
    let root = ["lib.rs", "main.rs"]
        .iter()
        .map(|name| src.join(name))
        .find(|path| path.is_file())
        .expect("a crate root");
    let exported = root_exports(
        &code_of(&std::fs::read_to_string(root).expect("the root")),
        &modules,
    );
    let mut edges: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for file in &files {
        let Some(module) = top_module(src, file) else {
            continue;
        };
        let code = code_of(&std::fs::read_to_string(file).expect("a source file"));
        let mut targets = referenced_modules(&code, &modules, &exported);
        targets.remove(&module);
        edges.entry(module).or_default().extend(targets);
    }
    edges
}

#[test]
fn no_crate_has_an_import_circle_between_its_modules() {
    let mut sources: Vec<PathBuf> = plugin_crates().iter().map(|c| c.join("src")).collect();
    sources.push(root().join("src"));
    for src in sources {
        let graph = import_graph(&src);
        assert!(
            find_circle(&graph).is_none(),
            "{}: modules import each other in a circle: {:?}",
            src.display(),
            find_circle(&graph)
        );
    }
    // The checker finds the circle the simulated users once had: the route field used the
    // preview's constants, the preview the route field.
    let modules: BTreeSet<String> = ["field", "preview"].map(String::from).into();
    let exported = BTreeMap::from([("RouteField".to_string(), "field".to_string())]);
    let field = referenced_modules(
        "use crate::preview::{Goal, PUSHING_PX};",
        &modules,
        &exported,
    );
    let preview = referenced_modules("use crate::RouteField;", &modules, &exported);
    let graph = BTreeMap::from([
        ("field".to_string(), field),
        ("preview".to_string(), preview),
    ]);
    assert_eq!(
        find_circle(&graph),
        Some(vec!["field".into(), "preview".into(), "field".into()])
    );
}

/// The end of the attribute that opens at `text[0]` (`#[...]`, brackets balanced).
fn attribute_end(text: &str) -> usize {
    let mut depth = 0;
    for (i, c) in text.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
    }
    text.len()
}

/// Public components and resources in `code` whose derive lacks `Reflect`, by name.
fn unreflected(code: &str) -> Vec<String> {
    let code = code_of(code);
    let mut missing = Vec::new();
    for (at, _) in code.match_indices("#[derive(") {
        let end = at + attribute_end(&code[at..]);
        let derives: Vec<&str> = code[at + "#[derive(".len()..end - 2]
            .split(',')
            .map(str::trim)
            .collect();
        if !derives
            .iter()
            .any(|d| *d == "Component" || *d == "Resource")
        {
            continue;
        }
        // The item the derive belongs to: what follows the attributes.
        let mut rest = code[end..].trim_start();
        while rest.starts_with("#[") {
            rest = rest[attribute_end(rest)..].trim_start();
        }
        let public = rest.starts_with("pub struct") || rest.starts_with("pub enum");
        if public && !derives.contains(&"Reflect") {
            let name = rest
                .split_whitespace()
                .nth(2)
                .unwrap_or("")
                .split(['(', '<', '{', ';'])
                .next()
                .unwrap_or("");
            missing.push(name.to_string());
        }
    }
    missing
}

#[test]
fn every_public_component_and_resource_of_the_plugins_reflects() {
    let mut checked = 0;
    for dir in plugin_crates() {
        for file in rust_files(&dir.join("src")) {
            let code = std::fs::read_to_string(&file).expect("a source file");
            checked += code.matches("derive(").count();
            let missing = unreflected(&code);
            assert!(
                missing.is_empty(),
                "{}: public components or resources without Reflect: {missing:?}",
                file.display()
            );
        }
    }
    assert!(checked > 50, "only {checked} derives looked at");
    // The checker finds one, and passes one that reflects or is private.
    let code = "#[derive(Component, Debug)]\n#[require(\n    A,\n)]\npub struct Bare(u8);\n\
                #[derive(\n    Resource,\n    Debug,\n)]\npub enum Split { A }\n\
                #[derive(Resource, Reflect)]\n#[reflect(Resource)]\npub struct Fine;\n\
                #[derive(Component)]\nstruct Private;\n";
    assert_eq!(unreflected(code), ["Bare", "Split"]);
}

#[test]
fn the_readme_snippet_is_the_minimal_example() {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let start = readme
        .find("```rust,no_run\n")
        .expect("a Rust block in the README")
        + "```rust,no_run\n".len();
    let snippet = &readme[start..start + readme[start..].find("```").expect("its end")];
    let example =
        std::fs::read_to_string(root().join("examples/minimal.rs")).expect("examples/minimal.rs");
    let code: String = example
        .lines()
        .skip_while(|line| line.starts_with("//!") || line.is_empty())
        .map(|line| format!("{line}\n"))
        .collect();
    assert_eq!(
        snippet, code,
        "README.md's snippet and examples/minimal.rs differ"
    );
}
