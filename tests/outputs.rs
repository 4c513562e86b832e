//! Issue 21 §1: every file a command writes goes through the one output plan. `sweep`'s
//! `--csv` and `--best-preset` and `--merge`'s outputs may not destroy the scenario, a
//! shard, each other or a file that is not an earlier adaptune output; sidecars that a
//! killed run left empty are errors that name them.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, s, session_csv, stderr, temp_dir};

use std::path::{Path, PathBuf};

const TABLE2: &str = include_str!("../assets/presets/table2.toml");

fn scenario(dir: &Path) -> PathBuf {
    let path = dir.join("bench.toml");
    std::fs::write(&path, TABLE2).expect("writes the scenario");
    path
}

/// A one-point sweep of `scenario` of 0.05 s, with `extra` arguments.
fn sweep(scenario: &str, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "sweep",
        "--scenario",
        scenario,
        "--vary",
        "kr1=5",
        "--duration",
        "0.05",
    ];
    args.extend_from_slice(extra);
    adaptune(&args)
}

fn unchanged(path: &Path, text: &str) {
    assert_eq!(
        std::fs::read_to_string(path).expect("still there"),
        text,
        "{} was overwritten",
        path.display()
    );
}

#[test]
fn sweep_outputs_onto_the_scenario_are_refused_and_it_survives() {
    let dir = temp_dir("out-scenario");
    let sc = scenario(&dir);
    let link = dir.join("link.toml");
    std::os::unix::fs::symlink(&sc, &link).expect("symlink");
    for (flag, target) in [
        ("--best-preset", &sc),
        ("--best-preset", &link),
        ("--csv", &sc),
        ("--csv", &link),
    ] {
        let out = sweep(s(&sc), &[flag, s(target)]);
        assert_fails_naming(&out, &[flag, "the scenario file this sweep reads"]);
        unchanged(&sc, TABLE2);
    }
}

#[test]
fn best_preset_and_csv_on_one_path_are_refused() {
    let dir = temp_dir("out-same");
    let sc = scenario(&dir);
    let x = dir.join("x");
    let out = sweep(s(&sc), &["--best-preset", s(&x), "--csv", s(&x)]);
    assert_fails_naming(&out, &["--csv", "--best-preset", "are the same file"]);
    assert!(!x.exists(), "nothing is written when the plan is refused");
}

#[test]
fn a_merge_may_not_write_over_its_shards() {
    let dir = temp_dir("out-merge");
    let sc = scenario(&dir);
    let (a, b) = (dir.join("a.csv"), dir.join("b.csv"));
    for (shard, path) in [("0/2", &a), ("1/2", &b)] {
        let out = adaptune(&[
            "sweep",
            "--scenario",
            s(&sc),
            "--vary",
            "kr1=5,6",
            "--duration",
            "0.05",
            "--shard",
            shard,
            "--csv",
            s(path),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let shard_a = std::fs::read_to_string(&a).expect("shard");
    for flag in ["--csv", "--best-preset"] {
        let out = adaptune(&[
            "sweep",
            "--scenario",
            s(&sc),
            "--merge",
            s(&a),
            s(&b),
            flag,
            s(&a),
        ]);
        assert_fails_naming(&out, &[flag, "a shard this merge reads"]);
        unchanged(&a, &shard_a);
    }
    // The merge itself still writes a new file, and may replace its own earlier output.
    let merged = dir.join("merged.csv");
    for _ in 0..2 {
        let out = adaptune(&["sweep", "--merge", s(&a), s(&b), "--csv", s(&merged)]);
        assert!(out.status.success(), "{}", stderr(&out));
    }
}

#[test]
fn a_users_file_is_not_replaced_by_a_sweep_csv_or_preset() {
    let dir = temp_dir("out-notes");
    let sc = scenario(&dir);
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "my bench notes\n").expect("writes");
    for flag in ["--csv", "--best-preset"] {
        let out = sweep(s(&sc), &[flag, s(&notes)]);
        assert_fails_naming(&out, &[flag, "notes.txt", "already exists and is not"]);
        unchanged(&notes, "my bench notes\n");
    }
    // A sweep's own earlier outputs are replaced, as before.
    let (csv, preset) = (dir.join("s.csv"), dir.join("best.toml"));
    for _ in 0..2 {
        let out = sweep(s(&sc), &["--csv", s(&csv), "--best-preset", s(&preset)]);
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let fifo = dir.join("fifo.csv");
    assert!(
        std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .expect("mkfifo")
            .success()
    );
    let out = sweep(s(&sc), &["--csv", s(&fifo)]);
    assert_fails_naming(&out, &["--csv", "is not a regular file"]);
}

#[test]
fn an_empty_sidecar_is_an_error_that_names_it() {
    let dir = temp_dir("out-sidecar");
    let csv = session_csv(&dir, "a.csv", "0.05");
    let sidecar = dir.join("a.csv.toml");
    assert!(
        sidecar.is_file(),
        "the run writes its scenario beside the CSV"
    );
    // What a run killed with SIGKILL between creating and writing it leaves.
    std::fs::write(&sidecar, "").expect("empties it");
    for args in [vec!["replay", s(&csv)], vec!["compare", s(&csv), s(&csv)]] {
        let out = adaptune(&args);
        assert_fails_naming(&out, &["a.csv.toml", "is empty"]);
    }
    // Unreadable (a directory in its place) is named too.
    std::fs::remove_file(&sidecar).expect("removes");
    std::fs::create_dir(&sidecar).expect("mkdir");
    let out = adaptune(&["replay", s(&csv)]);
    assert_fails_naming(&out, &["a.csv.toml", "is a directory"]);
}

#[test]
fn sidecars_and_presets_leave_no_temporary_files() {
    let dir = temp_dir("out-atomic");
    let sc = scenario(&dir);
    session_csv(&dir, "a.csv", "0.05");
    let out = sweep(s(&sc), &["--best-preset", s(&dir.join("best.toml"))]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("lists")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["a.csv", "a.csv.toml", "bench.toml", "best.toml"]);
}
