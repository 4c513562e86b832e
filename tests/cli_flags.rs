//! Issue 21 §4 and §5: negative numbers reach the flag's own check (which names the flag
//! and the range) instead of clap's "unexpected argument '-1' found", and `--jobs` is
//! capped at the sweep's runs and a small multiple of the cores, saying so.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, stderr};

fn not_clap_unexpected(out: &std::process::Output) {
    assert!(
        !stderr(out).contains("unexpected argument"),
        "the value never reached its flag: {}",
        stderr(out)
    );
}

#[test]
fn a_negative_seed_names_the_flag_and_the_range() {
    let out = adaptune(&["run", "--seed", "-1", "--duration", "0.05"]);
    not_clap_unexpected(&out);
    assert_fails_naming(&out, &["--seed", "-1 is negative", "whole number from 0"]);
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--seeds",
        "-1",
    ]);
    not_clap_unexpected(&out);
    assert_fails_naming(&out, &["--seeds -1", "`-1`"]);
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--sample-seed",
        "-3",
    ]);
    not_clap_unexpected(&out);
    assert_fails_naming(&out, &["--sample-seed", "-3 is negative"]);
}

#[test]
fn a_negative_shard_or_job_count_names_the_flag() {
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--shard",
        "-1/2",
    ]);
    not_clap_unexpected(&out);
    assert_fails_naming(&out, &["--shard -1/2", "0 <= K < N"]);
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--jobs",
        "-2",
    ]);
    not_clap_unexpected(&out);
    assert_fails_naming(&out, &["--jobs", "-2 is negative"]);
}

#[test]
fn a_negative_tpdo_delay_reaches_its_own_check() {
    let out = adaptune(&[
        "virtual-drive",
        "--delay-tpdo-ms",
        "-1",
        "--duration-s",
        "0.1",
    ]);
    not_clap_unexpected(&out);
    assert_fails_naming(&out, &["--delay-tpdo-ms -1 must be 0 or more"]);
    let out = adaptune(&["virtual-drive", "--duration-s", "-5"]);
    not_clap_unexpected(&out);
    assert_fails_naming(&out, &["--duration-s -5 must be 0 or more"]);
}

#[test]
fn an_objective_that_starts_with_a_minus_is_parsed_as_one() {
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5",
        "--duration",
        "0.05",
        "--objective",
        "-1*iae_m1_kg",
    ]);
    not_clap_unexpected(&out);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn jobs_are_capped_at_the_runs_and_the_cores_and_it_says_so() {
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=5,6",
        "--duration",
        "0.05",
        "--jobs",
        "100000",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("--jobs 100000: using 2 threads (one per run: this sweep has 2)"),
        "{err}"
    );
    assert!(err.contains("on 2 threads"), "{err}");
    let out = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--vary",
        "kr1=1..100:100",
        "--duration",
        "0.01",
        "--jobs",
        "100000",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cap = (cores * 4).min(100);
    assert!(
        stderr(&out).contains(&format!("using {cap} threads")),
        "{}",
        stderr(&out)
    );
}
