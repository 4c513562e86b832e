//! Issue 21 §2: every file a command reads goes through the one reader. FIFOs, devices,
//! directories and oversized files are refused at once, naming the path; a session CSV's
//! damaged contents (non-finite cells, duplicated or out-of-order rows, times off the
//! rate's grid, a sidecar with another rate) are refused naming the line and column.

mod cli_support;
use cli_support::{
    adaptune, adaptune_within, assert_fails_naming, s, session_csv, stderr, temp_dir,
};

use std::path::{Path, PathBuf};

fn mkfifo(path: &Path) {
    assert!(
        std::process::Command::new("mkfifo")
            .arg(path)
            .status()
            .expect("mkfifo")
            .success()
    );
}

#[test]
fn fifos_devices_and_directories_are_refused_at_once_by_every_reader() {
    let dir = temp_dir("in-odd");
    let good = session_csv(&dir, "good.csv", "0.05");
    let (fifo_csv, fifo_rrd) = (dir.join("f.csv"), dir.join("f.rrd"));
    mkfifo(&fifo_csv);
    mkfifo(&fifo_rrd);
    let sub = dir.join("d.csv");
    std::fs::create_dir(&sub).expect("mkdir");
    let cases: Vec<(Vec<&str>, &str, &str)> = vec![
        (
            vec!["replay", s(&fifo_csv)],
            "f.csv",
            "is not a regular file",
        ),
        (
            vec!["replay", s(&fifo_rrd)],
            "f.rrd",
            "is not a regular file",
        ),
        (
            vec!["compare", s(&good), s(&fifo_csv)],
            "f.csv",
            "is not a regular file",
        ),
        (
            vec!["compare", s(&fifo_rrd), s(&good)],
            "f.rrd",
            "is not a regular file",
        ),
        (vec!["replay", s(&sub)], "d.csv", "is a directory"),
        (
            vec!["sweep", "--merge", s(&fifo_csv)],
            "f.csv",
            "is not a regular file",
        ),
        (
            vec!["sweep", "--merge", "/dev/zero"],
            "/dev/zero",
            "is not a regular file",
        ),
        (vec!["sweep", "--merge", s(&sub)], "d.csv", "is a directory"),
    ];
    for (args, path, words) in cases {
        let out = adaptune_within(&args, 10.0);
        assert_fails_naming(&out, &[path, words]);
    }
}

/// The session's CSV lines, with line `n` (1-based, the header is 1) changed by `edit`.
fn edited(dir: &Path, name: &str, edit: impl Fn(&mut Vec<String>)) -> PathBuf {
    let src = session_csv(dir, name, "0.05");
    let mut lines: Vec<String> = std::fs::read_to_string(&src)
        .expect("reads")
        .lines()
        .map(String::from)
        .collect();
    edit(&mut lines);
    std::fs::write(&src, lines.join("\n") + "\n").expect("writes");
    src
}

fn set_cell(lines: &mut [String], line: usize, column: &str, value: &str) {
    let header: Vec<String> = lines[0].split(',').map(String::from).collect();
    let c = header.iter().position(|h| h == column).expect("column");
    let mut cells: Vec<String> = lines[line - 1].split(',').map(String::from).collect();
    cells[c] = value.into();
    lines[line - 1] = cells.join(",");
}

#[test]
fn non_finite_cells_are_refused_naming_line_and_column() {
    let dir = temp_dir("in-nan");
    for (value, line) in [("NaN", 10), ("inf", 20), ("-inf", 30)] {
        let csv = edited(&dir, &format!("{line}.csv"), |l| {
            set_cell(l, line, "m_hat2_kg", value)
        });
        for args in [vec!["replay", s(&csv)], vec!["compare", s(&csv), s(&csv)]] {
            let out = adaptune(&args);
            let col = format!("line {line}, column ");
            assert_fails_naming(&out, &[&col, "(m_hat2_kg)", value, "not a finite number"]);
            assert!(!stderr(&out).contains("NaN%"));
        }
    }
}

#[test]
fn duplicated_out_of_order_and_off_grid_rows_are_refused() {
    let dir = temp_dir("in-time");
    let dup = edited(&dir, "dup.csv", |l| {
        let row = l[10].clone();
        l.insert(11, row);
    });
    let out = adaptune(&["replay", s(&dup)]);
    assert_fails_naming(&out, &["line 12, column 1 (t_s)", "duplicates line 11"]);

    let swapped = edited(&dir, "swap.csv", |l| l.swap(10, 11));
    let out = adaptune(&["replay", s(&swapped)]);
    assert_fails_naming(&out, &["line 12, column 1 (t_s)", "out of time order"]);

    // Half way between its neighbours: in order, but off the grid.
    let off = edited(&dir, "off.csv", |l| {
        let t = |n: usize| -> f64 { l[n - 1].split(',').next().expect("t").parse().expect("t") };
        let half = format!("{:?}", (t(14) + t(15)) / 2.0);
        set_cell(l, 15, "t_s", &half);
    });
    let out = adaptune(&["compare", s(&off), s(&off)]);
    assert_fails_naming(
        &out,
        &["line 15, column 1 (t_s)", "is not on the", "Hz grid"],
    );
}

#[test]
fn a_sidecar_with_another_rate_is_named_not_reported_as_missing_samples() {
    let dir = temp_dir("in-rate");
    let csv = session_csv(&dir, "a.csv", "0.05");
    let sidecar = dir.join("a.csv.toml");
    let text = std::fs::read_to_string(&sidecar).expect("sidecar");
    let line = text
        .lines()
        .find(|l| l.starts_with("rate_hz = "))
        .expect("a rate line")
        .to_string();
    let rate_hz: f64 = line["rate_hz = ".len()..].trim().parse().expect("a number");
    // A tenth, and ten times, the rate the rows were recorded at.
    for factor in [0.1, 10.0] {
        let wrong = format!("rate_hz = {:?}", rate_hz * factor);
        std::fs::write(&sidecar, text.replace(&line, &wrong)).expect("writes");
        let out = adaptune(&["replay", s(&csv)]);
        assert_fails_naming(&out, &["a.csv.toml", "another rate"]);
        assert!(
            !stderr(&out).contains("samples are missing"),
            "{}",
            stderr(&out)
        );
    }
}

#[test]
fn a_byte_order_mark_is_not_part_of_the_first_column() {
    let dir = temp_dir("in-bom");
    let csv = session_csv(&dir, "a.csv", "0.05");
    let text = std::fs::read_to_string(&csv).expect("reads");
    std::fs::write(&csv, format!("\u{feff}{text}")).expect("writes");
    let out = adaptune(&["replay", s(&csv)]);
    assert!(out.status.success(), "{}", stderr(&out));
}
