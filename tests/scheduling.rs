//! `--rt-priority`: SCHED_FIFO for the control thread, asked for on the command line, and
//! refused where it would do nothing.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming};

use adaptune::backend::{ThreadTuning, set_default_fifo_priority};

#[test]
fn the_flag_sets_the_priority_every_later_control_thread_asks_for() {
    assert_eq!(ThreadTuning::default().fifo_priority, None);
    set_default_fifo_priority(Some(50));
    assert_eq!(ThreadTuning::default().fifo_priority, Some(50));
    assert_eq!(ThreadTuning::default().timer_slack_ns, Some(1_000));
    set_default_fifo_priority(None);
    assert_eq!(ThreadTuning::default().fifo_priority, None);
}

#[test]
fn rt_priority_on_a_run_as_fast_as_possible_is_an_error() {
    let out = adaptune(&["run", "--scenario", "table3", "--rt-priority", "50"]);
    assert_fails_naming(&out, &["--rt-priority applies only to a run in real time"]);
}

#[test]
fn rt_priority_out_of_range_names_the_flag_and_the_range() {
    for bad in ["0", "100", "-3", "high"] {
        let out = adaptune(&["run", "--real-time", &format!("--rt-priority={bad}")]);
        assert_fails_naming(&out, &["--rt-priority", bad]);
    }
    let out = adaptune(&["run", "--real-time", "--rt-priority", "100"]);
    assert_fails_naming(&out, &["1..=99"]);
}

#[test]
fn rt_priority_before_a_command_says_where_it_belongs() {
    let out = adaptune(&["--rt-priority", "50", "run"]);
    assert_fails_naming(&out, &["is for the window", "after `run`"]);
}

#[test]
fn a_real_time_run_with_rt_priority_completes_granted_or_not() {
    let out = adaptune(&[
        "run",
        "--scenario",
        "table3",
        "--real-time",
        "--duration",
        "0.05",
        "--rt-priority",
        "10",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    // Refused (no rtprio limit): a warning, and the run went on.
    for line in stderr.lines().filter(|l| l.contains("SCHED_FIFO")) {
        assert!(
            line.starts_with("warning: SCHED_FIFO priority 10 refused")
                && line.ends_with("running with normal priority"),
            "{line}"
        );
    }
}
