//! The module layering of docs/architecture.md ("Module dependencies"), kept by a test
//! (issue #20 §5): every `crate::<module>` path in a top-level module's non-test code must
//! be one the page's table allows, or one of the page's open violations. The page is the
//! one source: a new import either fits the table or the table (and its reasoning) changes.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Module → the modules it may import.
type Table = BTreeMap<String, BTreeSet<String>>;
/// The open violations: (importer, imported).
type Open = BTreeSet<(String, String)>;

/// The table's rows: module → the modules it may import. `cli` and `gui` may import every
/// module above them (all but each other).
fn allowed() -> (Table, Open) {
    let page = std::fs::read_to_string(Path::new(ROOT).join("docs/architecture.md"))
        .expect("docs/architecture.md");
    let section = page
        .split("## Module dependencies")
        .nth(1)
        .expect("a 'Module dependencies' section");
    let mut table = BTreeMap::new();
    let mut open = BTreeSet::new();
    for line in section.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        if cells.len() < 4 {
            continue;
        }
        let module = cells[1].trim_matches('`');
        if module.chars().all(|c| c.is_ascii_lowercase() || c == '_') && !module.is_empty() {
            let deps = cells[2]
                .split(',')
                .map(|d| d.trim().trim_matches('`').to_string())
                .filter(|d| d.chars().all(|c| c.is_ascii_lowercase() || c == '_') && !d.is_empty())
                .collect();
            table.insert(module.to_string(), deps);
        } else if cells[1].contains('→') && cells.get(3).is_some_and(|s| s.contains("**open**")) {
            // "`plant → twin` (with …)" and "`files → config`, `files → record` (…)".
            for pair in cells[1].split('`').filter(|p| p.contains('→')) {
                let mut it = pair.split('→').map(str::trim);
                if let (Some(a), Some(b)) = (it.next(), it.next()) {
                    open.insert((a.to_string(), b.to_string()));
                }
            }
        }
    }
    (table, open)
}

/// Non-test code: everything before a `#[cfg(test)]`, with line comments removed.
fn code_of(text: &str) -> String {
    let body = text.split("#[cfg(test)]").next().unwrap_or("");
    body.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The crate's top-level modules each file of `module` names (`crate::x`, `crate::{x, y}`).
fn imports_of(module: &str) -> BTreeMap<String, Vec<String>> {
    let mut found: BTreeMap<String, Vec<String>> = BTreeMap::new();
    let src = Path::new(ROOT).join("src");
    let mut files = Vec::new();
    let dir = src.join(module);
    if dir.is_dir() {
        walk(&dir, &mut files);
    }
    let single = src.join(format!("{module}.rs"));
    if single.is_file() {
        files.push(single);
    }
    for file in files {
        let name = file.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if name == "tests.rs" || name.ends_with("_tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(&file).expect("source");
        let code = code_of(&text);
        let mut rest = code.as_str();
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let names: Vec<String> = if let Some(group) = rest.strip_prefix('{') {
                let end = group.find('}').unwrap_or(group.len());
                group[..end]
                    .split(',')
                    .map(|p| p.trim().split("::").next().unwrap_or("").to_string())
                    .collect()
            } else {
                vec![
                    rest.chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect(),
                ]
            };
            for n in names.into_iter().filter(|n| !n.is_empty() && n != module) {
                found.entry(n).or_default().push(
                    file.strip_prefix(ROOT)
                        .unwrap_or(&file)
                        .display()
                        .to_string(),
                );
            }
        }
    }
    found
}

fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("dir").flatten() {
        let p = entry.path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// The top-level modules `src/lib.rs` declares.
fn modules() -> Vec<String> {
    let lib = std::fs::read_to_string(Path::new(ROOT).join("src/lib.rs")).expect("lib.rs");
    lib.lines()
        .filter_map(|l| l.trim().strip_prefix("pub mod "))
        .map(|m| m.trim_end_matches(';').to_string())
        .collect()
}

#[test]
fn every_import_between_top_level_modules_is_one_the_architecture_table_allows() {
    let (table, open) = allowed();
    let all = modules();
    assert!(all.len() > 15, "lib.rs declares the modules: {all:?}");
    let mut wrong = Vec::new();
    for module in &all {
        let may: BTreeSet<String> = match module.as_str() {
            "cli" => all.iter().filter(|m| *m != "gui").cloned().collect(),
            "gui" => all.iter().filter(|m| *m != "cli").cloned().collect(),
            m => match table.get(m) {
                Some(deps) => deps.clone(),
                None => {
                    wrong.push(format!("{m}: no row in docs/architecture.md's table"));
                    continue;
                }
            },
        };
        for (dep, files) in imports_of(module) {
            if !all.contains(&dep) {
                continue; // not a module of the crate (a macro path, a type at the root)
            }
            if !may.contains(&dep) && !open.contains(&(module.clone(), dep.clone())) {
                wrong.push(format!("{module} → {dep} (in {})", files[0]));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "imports the table does not allow:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_table_is_read_and_a_module_importing_cli_would_be_caught() {
    let (table, open) = allowed();
    assert!(
        table.get("model").is_some_and(|d| d.is_empty()),
        "{table:?}"
    );
    assert!(
        table.get("engine").is_some_and(|d| d.contains("plant")),
        "{table:?}"
    );
    assert!(
        !table.values().any(|d| d.contains("cli")),
        "nothing but main imports cli"
    );
    assert!(
        open.contains(&("files".into(), "config".into())),
        "{open:?}"
    );
    assert!(
        !open.contains(&("plant".into(), "twin".into())),
        "plant → twin is fixed, not open: {open:?}"
    );
    assert!(imports_of("engine").contains_key("plant"));
}
