//! Outputs never destroy inputs (issue 14 §1), as a user meets it: the `adaptune` binary
//! with an output on its scenario, colliding outputs, a file that is no earlier output, a
//! directory output, and a failed run that removes what it created.

mod cli_support;
mod reliability_support;
use cli_support::{adaptune, assert_fails_naming, s, stderr, temp_dir};
use reliability_support::{TABLE2, preset_with};

// ---- 1. Outputs never destroy inputs ----

#[test]
fn an_output_on_the_scenario_file_is_refused_and_the_scenario_survives() {
    let dir = temp_dir("collide-input");
    let scenario = preset_with(&dir, "my.toml", &[]);
    for flag in ["--csv", "--rrd"] {
        let out = adaptune(&[
            "run",
            "--scenario",
            s(&scenario),
            "--duration",
            "0.1",
            flag,
            s(&scenario),
        ]);
        assert_fails_naming(&out, &[flag, "is the scenario file this run reads"]);
        assert_eq!(
            std::fs::read_to_string(&scenario).expect("still there"),
            TABLE2,
            "{flag} on the scenario changed it"
        );
    }
    // Through a symlink too.
    let link = dir.join("link.csv");
    std::os::unix::fs::symlink(&scenario, &link).expect("symlink");
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&scenario),
        "--duration",
        "0.1",
        "--csv",
        s(&link),
    ]);
    assert_fails_naming(&out, &["is the scenario file this run reads"]);
    assert_eq!(std::fs::read_to_string(&scenario).unwrap(), TABLE2);
}

#[test]
fn csv_and_rrd_on_one_path_and_a_file_that_is_not_an_output_are_refused() {
    let dir = temp_dir("collide-outputs");
    let both = dir.join("x.out");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.1",
        "--csv",
        s(&both),
        "--rrd",
        s(&both),
    ]);
    assert_fails_naming(&out, &["are the same file", "--csv", "--rrd"]);
    assert!(!both.exists(), "a refused run created {}", both.display());

    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "my lab notes\n").unwrap();
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.1",
        "--csv",
        s(&notes),
    ]);
    assert_fails_naming(&out, &["already exists and is not an adaptune CSV"]);
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "my lab notes\n");

    // A previous CSV of adaptune's is replaced, as a re-run expects.
    let csv = dir.join("run.csv");
    for _ in 0..2 {
        let out = adaptune(&[
            "run",
            "--scenario",
            "table4",
            "--duration",
            "0.01",
            "--csv",
            s(&csv),
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
    }
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count();
    assert_eq!(rows, 1 + 100, "header and 100 rows at 10 kHz for 0.01 s");
}

#[test]
fn a_directory_output_gets_a_file_named_after_the_scenario_inside_it() {
    let dir = temp_dir("dir-output");
    let sub = dir.join("sub");
    std::fs::create_dir(&sub).unwrap();
    for arg in [format!("{}/", s(&sub)), s(&sub).to_string()] {
        let out = adaptune(&[
            "run",
            "--scenario",
            "table4",
            "--duration",
            "0.01",
            "--csv",
            &arg,
        ]);
        assert!(out.status.success(), "{}", stderr(&out));
        let made = sub.join("table4-novel.csv");
        assert!(made.is_file(), "no {} after --csv {arg}", made.display());
        std::fs::remove_file(&made).unwrap();
    }
    let stray: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n != "sub")
        .collect();
    assert!(stray.is_empty(), "files beside the directory: {stray:?}");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.01",
        "--csv",
        &format!("{}/missing/", s(&dir)),
    ]);
    assert_fails_naming(&out, &["no such directory"]);
}

#[test]
fn a_run_that_fails_removes_the_outputs_it_created() {
    let dir = temp_dir("failed-run");
    let csv = dir.join("ok.csv");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.1",
        "--csv",
        s(&csv),
        "--rrd",
        "/proc/x.rrd",
    ]);
    assert_fails_naming(&out, &["cannot create the Rerun recording /proc/x.rrd"]);
    assert!(!csv.exists(), "the failed run left {}", csv.display());
    // A run that faults at its first sample leaves no header-only CSV either.
    let diverging = preset_with(&dir, "p0.toml", &[("ls_p0", "1e6")]);
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&diverging),
        "--algo",
        "ls",
        "--rate-hz",
        "1000",
        "--csv",
        s(&csv),
    ]);
    let err = stderr(&out);
    assert!(!out.status.success(), "{err}");
    if csv.exists() {
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(
            text.lines().count() > 1,
            "a header-only CSV was left: {err}"
        );
    }
}
