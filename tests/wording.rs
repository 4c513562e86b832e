//! Issue 21 §5's wording list: messages say what was given and what is allowed, once,
//! without nested brackets, wrong plurals or a value shown as something else.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, s, stderr, temp_dir};

const TABLE2: &str = include_str!("../assets/presets/table2.toml");

#[test]
fn a_switch_out_of_range_shows_its_number_not_on() {
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "baseline_kr1=2",
        "--duration",
        "0.05",
    ]);
    let err = stderr(&out) + &String::from_utf8_lossy(&out.stdout);
    assert!(!err.contains("= on is out of range"), "{err}");
    assert!(err.contains("baseline Kr1 = 2 is out of range"), "{err}");
}

#[test]
fn an_override_just_past_its_range_is_shown_as_given() {
    let out = adaptune(&["run", "--duration", "86400.0001"]);
    assert_fails_naming(&out, &["--duration 86400.0001: out of range", "(0, 86400]"]);
}

#[test]
fn a_reversed_or_over_long_seed_range_says_which() {
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--seeds",
        "8..1",
    ]);
    assert_fails_naming(&out, &["--seeds 8..1", "runs backwards", "1..8"]);
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--seeds",
        "1..20000",
    ]);
    assert_fails_naming(
        &out,
        &["--seeds 1..20000", "holds 20000 seeds", "at most 10000"],
    );
}

#[test]
fn a_table_given_twice_is_named_as_a_table() {
    let dir = temp_dir("word-table");
    let path = dir.join("twice.toml");
    std::fs::write(&path, format!("{TABLE2}\n[gains]\nkr1 = 5.0\n")).expect("writes");
    let out = adaptune(&["run", "--scenario", s(&path), "--duration", "0.05"]);
    assert_fails_naming(&out, &["the table [gains] appears twice"]);
    assert!(!stderr(&out).contains("in []"), "{}", stderr(&out));
}

#[test]
fn a_one_point_sweep_says_point_not_points() {
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--duration",
        "0.05",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("1 point:"), "{text}");
    assert!(!text.contains("1 points"), "{text}");
}

#[test]
fn an_empty_factor_is_quoted() {
    let out = adaptune(&[
        "run",
        "--plant",
        "virtual-can",
        "--virtual-torque-scale",
        "2=",
        "--duration",
        "0.01",
    ]);
    assert_fails_naming(&out, &["the factor `` is not a number"]);
}

#[test]
fn the_sidecar_is_named_without_nested_brackets() {
    let dir = temp_dir("word-sidecar");
    let csv = dir.join("a.csv");
    std::fs::write(dir.join("a.csv.toml"), "# my own notes\n").expect("writes");
    let out = adaptune(&["run", "--duration", "0.05", "--csv", s(&csv)]);
    assert_fails_naming(
        &out,
        &["the scenario beside --csv", "a.csv.toml", "already exists"],
    );
    assert!(
        !stderr(&out).contains("(its scenario beside it)"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_huge_limit_is_printed_short() {
    let dir = temp_dir("word-huge");
    let path = dir.join("huge.toml");
    let line = TABLE2
        .lines()
        .find(|l| l.starts_with("tau_max_nm = "))
        .expect("a tau_max_nm line");
    std::fs::write(&path, TABLE2.replace(line, "tau_max_nm = [1e308, 1e308]")).expect("writes");
    let out = adaptune(&["run", "--scenario", s(&path), "--duration", "0.05"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("|tau| <= 1e308, 1e308 N·m"), "{text}");
    assert!(!text.contains("0000000000"), "{text}");
}
