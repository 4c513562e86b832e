//! The numeric core is pure: nothing under `src/model`, `src/control` or `src/scenario`
//! imports the file format, the plants, the engine, the backend thread, the GUI, the
//! recorder or the CLI, so it can be reused by every run and tested on its own.

use std::path::Path;

const CORE: [&str; 3] = ["src/model", "src/control", "src/scenario"];
const OUTER: [&str; 7] = [
    "config", "plant", "engine", "backend", "gui", "record", "cli",
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("a source directory") {
        let path = entry.expect("an entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

#[test]
fn the_core_imports_nothing_outside_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in CORE {
        rust_files(&root.join(dir), &mut files);
    }
    assert!(files.len() >= 10, "found the core's files: {files:?}");
    let mut offences = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("readable");
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for module in OUTER {
                if code.contains(&format!("crate::{module}")) {
                    offences.push(format!("{}:{}: {}", file.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        offences.is_empty(),
        "the core imports outside it:\n{}",
        offences.join("\n")
    );
}
