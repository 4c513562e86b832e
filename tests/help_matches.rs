//! What the help and the docs promise is what the commands do (issue 21 §5): replay's
//! `--algo` lists only the laws it replays, `--scenario` never silently overrides a
//! recording's own scenario, and a scenario without `seed` runs with seed 1 as the docs'
//! schema says.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, temp_dir};

fn s(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8 path")
}

fn stdout(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn replay_offers_only_the_laws_it_replays() {
    let help = stdout(&adaptune(&["replay", "--help"]));
    let algo = help
        .split("--algo")
        .nth(1)
        .and_then(|r| r.split("--scenario").next())
        .expect("--algo in the help");
    assert!(algo.contains("gradient") && !algo.contains("all"), "{algo}");
    let d = temp_dir("help-algo");
    let csv = d.join("run.csv");
    let run = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.2",
        "--csv",
        s(&csv),
    ]);
    assert!(run.status.success());
    let out = adaptune(&["replay", s(&csv), "--algo", "all"]);
    assert_fails_naming(&out, &["--algo", "novel, gradient, ls"]);
}

#[test]
fn replay_scenario_never_overrides_a_recordings_own() {
    let d = temp_dir("help-scenario");
    let (csv, rrd) = (d.join("run.csv"), d.join("run.rrd"));
    let run = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "0.2",
        "--csv",
        s(&csv),
        "--rrd",
        s(&rrd),
    ]);
    assert!(run.status.success());
    let out = adaptune(&["replay", s(&rrd), "--scenario", "table5"]);
    assert_fails_naming(&out, &["--scenario", "carries its own scenario"]);
    let out = adaptune(&["replay", s(&csv), "--scenario", "table5"]);
    assert_fails_naming(&out, &["--scenario", "run.csv.toml"]);
    // Without its sidecar, --scenario is what the CSV needs.
    std::fs::remove_file(d.join("run.csv.toml")).expect("remove the sidecar");
    let out = adaptune(&["replay", s(&csv), "--scenario", "table4"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_scenario_without_a_seed_runs_with_seed_1() {
    let d = temp_dir("help-seed");
    let file = d.join("noseed.toml");
    std::fs::write(&file, "duration_s = 0.2\n").expect("write");
    let out = adaptune(&["run", "--scenario", s(&file)]);
    assert!(out.status.success());
    assert!(stdout(&out).contains("seed 1,"), "{}", stdout(&out));
}
