//! The docs cannot drift from the command line: every `adaptune …` command line in a code
//! block of README.md or docs/*.md parses with the current CLI (`adaptune::cli::Cli`).
//!
//! A command line is a line inside a fenced code block that starts with `adaptune ` once a
//! leading `$ ` prompt is stripped; a line ending in `\` continues on the next. In a block
//! fenced as `text` (printed output, diagrams) only lines with the `$ ` prompt count.
//! It is split as a shell would split a simple line (single and double quotes, backslash
//! escapes, a `#` comment at the start of a word) and handed to clap. Only `adaptune`
//! lines are checked: `cargo run -- …`, `rerun`, `sudo ip link …` and shell scripts'
//! other lines are not. Synopsis lines with placeholders are skipped (see `PLACEHOLDERS`).

use adaptune::cli::Cli;
use clap::Parser;
use clap::error::ErrorKind;
use std::path::{Path, PathBuf};

/// A command containing any of these is a synopsis or template, not a runnable line:
/// `<FILE>`-style and `[--optional]` placeholders, alternatives `a|b`, ellipses, and shell
/// variables (`"${SLURM_ARRAY_TASK_ID}"`). Keep this list short: every entry hides lines.
const PLACEHOLDERS: [&str; 7] = ["<", ">", "[", "|", "…", "...", "${"];

/// Fewer commands than this means the extraction broke (or the docs lost their examples),
/// so the test cannot pass by checking nothing.
const MIN_COMMANDS: usize = 20;

/// One command line found in a file.
struct Found {
    /// 1-based line number of the command's first line.
    line: usize,
    text: String,
}

/// README.md and every docs/*.md, in a stable order.
fn doc_files(root: &Path) -> Vec<PathBuf> {
    let mut files = vec![root.join("README.md")];
    let docs = root.join("docs");
    let entries =
        std::fs::read_dir(&docs).unwrap_or_else(|e| panic!("cannot read {}: {e}", docs.display()));
    let mut in_docs = Vec::new();
    for entry in entries {
        let path = entry
            .unwrap_or_else(|e| panic!("cannot list {}: {e}", docs.display()))
            .path();
        if path.extension().is_some_and(|x| x == "md") {
            in_docs.push(path);
        }
    }
    in_docs.sort();
    files.extend(in_docs);
    files
}

/// Every `adaptune ` command line in the fenced code blocks of `text`.
fn commands_in(text: &str) -> Vec<Found> {
    let mut found = Vec::new();
    let mut in_code = false;
    // In a ```text block (printed output, diagrams) only `$ `-prompted lines are commands.
    let mut prompted_only = false;
    // A command being continued with `\`: its first line and the text so far.
    let mut pending: Option<(usize, String)> = None;
    for (index, raw) in text.lines().enumerate() {
        let number = index + 1;
        let trimmed = raw.trim();
        if let Some(fence_tail) = trimmed.strip_prefix("```") {
            in_code = !in_code;
            prompted_only = in_code && fence_tail.trim() == "text";
            if let Some((line, text)) = pending.take() {
                push_command(&mut found, line, text);
            }
            continue;
        }
        if !in_code {
            continue;
        }
        let (continues, body) = match trimmed.strip_suffix('\\') {
            Some(rest) => (true, rest.trim_end()),
            None => (false, trimmed),
        };
        let (line, text) = match pending.take() {
            Some((line, mut so_far)) => {
                so_far.push(' ');
                so_far.push_str(body);
                (line, so_far)
            }
            None => match body.strip_prefix("$ ") {
                Some(command) => (number, command.to_string()),
                None if prompted_only => continue,
                None => (number, body.to_string()),
            },
        };
        if continues {
            pending = Some((line, text));
        } else {
            push_command(&mut found, line, text);
        }
    }
    if let Some((line, text)) = pending.take() {
        push_command(&mut found, line, text);
    }
    found
}

fn push_command(found: &mut Vec<Found>, line: usize, text: String) {
    if text.starts_with("adaptune ") || text == "adaptune" {
        found.push(Found { line, text });
    }
}

/// Splits a simple shell line into words: whitespace separates; '…' is literal; "…" takes
/// `\"` and `\\` escapes; an unquoted backslash escapes the next character; an unquoted
/// `#` at the start of a word begins a comment.
fn shell_words(line: &str) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    let mut word = String::new();
    let mut in_word = false;
    let mut chars = line.chars();
    while let Some(c) = chars.next() {
        match c {
            c if c.is_whitespace() => {
                if in_word {
                    words.push(std::mem::take(&mut word));
                    in_word = false;
                }
            }
            '#' if !in_word => break,
            '\'' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('\'') => break,
                        Some(c) => word.push(c),
                        None => return Err("unterminated single quote".to_string()),
                    }
                }
            }
            '"' => {
                in_word = true;
                loop {
                    match chars.next() {
                        Some('"') => break,
                        Some('\\') => match chars.next() {
                            Some(c @ ('"' | '\\' | '$' | '`')) => word.push(c),
                            Some(c) => {
                                word.push('\\');
                                word.push(c);
                            }
                            None => return Err("unterminated double quote".to_string()),
                        },
                        Some(c) => word.push(c),
                        None => return Err("unterminated double quote".to_string()),
                    }
                }
            }
            '\\' => {
                in_word = true;
                match chars.next() {
                    Some(c) => word.push(c),
                    None => return Err("a trailing backslash".to_string()),
                }
            }
            c => {
                in_word = true;
                word.push(c);
            }
        }
    }
    if in_word {
        words.push(word);
    }
    Ok(words)
}

#[test]
fn shell_words_split_like_a_shell() {
    assert_eq!(
        shell_words(r#"adaptune run --scenario 'my file.toml' --csv "a b.csv" x\ y # note"#),
        Ok(vec![
            "adaptune".to_string(),
            "run".to_string(),
            "--scenario".to_string(),
            "my file.toml".to_string(),
            "--csv".to_string(),
            "a b.csv".to_string(),
            "x y".to_string(),
        ])
    );
    assert_eq!(
        shell_words("adaptune sweep --objective 'a#b'"),
        Ok(vec![
            "adaptune".to_string(),
            "sweep".to_string(),
            "--objective".to_string(),
            "a#b".to_string(),
        ])
    );
    assert!(shell_words("adaptune run --csv 'open").is_err());
}

#[test]
fn commands_are_found_in_code_blocks_only_and_joined_across_backslashes() {
    let text = "adaptune run --not-in-a-block\n\
                ```sh\n\
                $ adaptune run --scenario table4 \\\n\
                \x20   --algo novel\n\
                cargo run --release\n\
                adaptune replay s.rrd --set omega1=4\n\
                ```\n\
                ```text\n\
                adaptune run (sim) --> engine\n\
                $ adaptune compare a.rrd b.csv\n\
                ```\n";
    let found = commands_in(text);
    let lines: Vec<(usize, &str)> = found.iter().map(|f| (f.line, f.text.as_str())).collect();
    assert_eq!(
        lines,
        vec![
            (3, "adaptune run --scenario table4 --algo novel"),
            (6, "adaptune replay s.rrd --set omega1=4"),
            (10, "adaptune compare a.rrd b.csv"),
        ]
    );
}

#[test]
fn every_adaptune_command_in_the_docs_parses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut checked = 0usize;
    let mut skipped = Vec::new();
    let mut failures = Vec::new();
    for file in doc_files(root) {
        let text = std::fs::read_to_string(&file)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", file.display()));
        let shown = file
            .strip_prefix(root)
            .unwrap_or(file.as_path())
            .display()
            .to_string();
        for command in commands_in(&text) {
            if PLACEHOLDERS.iter().any(|p| command.text.contains(p)) {
                skipped.push(format!("{shown}:{}: {}", command.line, command.text));
                continue;
            }
            checked += 1;
            let words = match shell_words(&command.text) {
                Ok(words) => words,
                Err(e) => {
                    failures.push(format!(
                        "{shown}:{}: cannot split `{}`: {e}",
                        command.line, command.text
                    ));
                    continue;
                }
            };
            if let Err(e) = Cli::try_parse_from(words) {
                // `adaptune --help` and `--version` "fail" by printing; they are fine.
                if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
                    continue;
                }
                failures.push(format!(
                    "{shown}:{}: `{}` does not parse:\n{e}",
                    command.line, command.text
                ));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {checked} documented commands do not parse with the current CLI:\n\n{}",
        failures.len(),
        failures.join("\n\n")
    );
    assert!(
        checked >= MIN_COMMANDS,
        "only {checked} `adaptune` commands found in README.md and docs/*.md (at least \
         {MIN_COMMANDS} expected); skipped as placeholders:\n{}",
        skipped.join("\n")
    );
}
