//! Estimates that no arm can have (issue #22 §5): a sound run of every shipped scenario
//! and law stays quiet; a mis-set arm (a torque scale of 0.5 on the shoulder) is named with
//! the joint and the likely causes; `limits.theta_hat_implausible_faults` makes it a fault;
//! and the settings are checked by field and range.

use adaptune::config::scenario_from_str;
use adaptune::engine::{FaultCause, Outcome, run_direct};
use adaptune::metrics::{Metrics, MetricsAccumulator};
use adaptune::scenario::{Scenario, paper};
use std::ops::ControlFlow;

/// `base` (a built-in name or a file) with `top` keys before its tables, `limits` keys in
/// its `[limits]` table and `tables` after it.
fn text(base: &str, top: &str, limits: &str, tables: &str) -> String {
    let text = match paper::builtin(base) {
        Some(t) => t.to_string(),
        None => std::fs::read_to_string(base).expect("scenario file"),
    };
    // The top keys replace the file's own.
    let keys: Vec<&str> = top
        .lines()
        .filter_map(|l| l.split('=').next())
        .map(str::trim)
        .collect();
    let text: String = text
        .lines()
        .filter(|l| {
            !keys
                .iter()
                .any(|k| l.split('=').next().map(str::trim) == Some(k))
        })
        .map(|l| format!("{l}\n"))
        .collect();
    let body = if text.contains("\n[limits]\n") {
        text.replacen("\n[limits]\n", &format!("\n[limits]\n{limits}\n"), 1)
    } else {
        format!("{text}\n[limits]\n{limits}\n")
    };
    format!("{top}\n{body}\n{tables}\n")
}

fn scenario(base: &str, top: &str, limits: &str, tables: &str) -> Scenario<2> {
    scenario_from_str(&text(base, top, limits, tables), base).expect("valid")
}

fn run(s: &Scenario<2>) -> (Outcome, Metrics) {
    let mut acc = MetricsAccumulator::for_scenario(s);
    let run = run_direct(s, |x| {
        acc.push(x);
        ControlFlow::Continue(())
    })
    .expect("runs");
    (run.outcome, acc.finish())
}

#[test]
fn sound_runs_of_every_shipped_scenario_and_law_warn_of_nothing() {
    let preset = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");
    for base in ["table3", "table4", "table5", preset] {
        for algo in ["novel", "gradient", "ls"] {
            let s = scenario(base, &format!("algorithm = \"{algo}\""), "", "");
            let (outcome, m) = run(&s);
            assert_eq!(outcome, Outcome::Complete, "{base} {algo}");
            assert!(
                m.implausible_estimates.is_empty(),
                "{base} {algo}: {:?}",
                m.implausible_estimates
            );
        }
    }
}

/// Table 3's conditions at 1 kHz with the shoulder's drive delivering half its command.
fn half_torque(limits: &str) -> Scenario<2> {
    scenario(
        "table3",
        "rate_hz = 1000.0",
        limits,
        "[arm_effects]\ntorque_scale = [0.5, 1.0]",
    )
}

#[test]
fn a_torque_scale_of_a_half_is_named_with_the_joint_and_the_causes() {
    let (outcome, m) = run(&half_torque(""));
    assert_eq!(outcome, Outcome::Complete, "a warning, not a fault");
    let found = &m.implausible_estimates;
    assert!(!found.is_empty(), "final m̂ {:?}", m.final_theta_hat_kg);
    let first = found[0];
    assert_eq!(first.joint, 0, "{found:?}");
    assert!(first.value_kg > 3.0 * 2.35, "{first:?}");
    let text = first.to_string();
    for part in [
        "m̂1",
        "above 7.05 kg",
        "torque scale and sign",
        "friction",
        "arm preset",
    ] {
        assert!(text.contains(part), "{part} in {text}");
    }
}

#[test]
fn the_hold_and_multiple_are_settable_and_a_setting_makes_it_a_fault() {
    // A long hold: the same arm stays quiet for the run.
    let quiet = half_torque("theta_hat_implausible_s = 3600");
    assert!(run(&quiet).1.implausible_estimates.is_empty());
    // As a fault: the run stops where the warning would have been, naming the setting.
    let faults = half_torque("theta_hat_implausible_faults = true");
    let (outcome, m) = run(&faults);
    let Outcome::Fault { k, cause } = outcome else {
        panic!("expected a fault, got {outcome:?}");
    };
    let FaultCause::Diverged(text) = &cause else {
        panic!("expected a divergence, got {cause:?}");
    };
    assert!(
        text.contains("m̂1") && text.contains("theta_hat_implausible_faults"),
        "{text}"
    );
    let warned = run(&half_torque("")).1.implausible_estimates[0];
    assert!(
        (k as f64 / 1000.0 - warned.t_s).abs() <= 2e-3,
        "fault at sample {k}, warning at {} s",
        warned.t_s
    );
    assert!(m.samples > 0);
}

#[test]
fn bad_settings_name_the_field_and_the_range() {
    for (extra, field, range) in [
        (
            "theta_hat_plausible_multiple = 1.0",
            "limits.theta_hat_plausible_multiple",
            "above 1 and at most 10",
        ),
        (
            "theta_hat_plausible_multiple = nan",
            "limits.theta_hat_plausible_multiple",
            "above 1",
        ),
        (
            "theta_hat_implausible_s = -1",
            "limits.theta_hat_implausible_s",
            "[0, 3600]",
        ),
        (
            "theta_hat_implausible_faults = 1",
            "theta_hat_implausible_faults",
            "bool",
        ),
    ] {
        let err = scenario_from_str(&text("table3", "", extra, ""), "t")
            .expect_err(extra)
            .to_string();
        assert!(err.contains(field) && err.contains(range), "{extra}: {err}");
    }
}
