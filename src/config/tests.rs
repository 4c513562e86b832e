use super::*;
use crate::control::Algorithm;

#[test]
fn shipped_scenarios_load_with_the_spec_values() {
    for (name, _) in paper::BUILTIN_SCENARIOS {
        let s = load_scenario(name).expect(name);
        assert_eq!(s.rate_hz, 10_000.0, "{name}");
        assert_eq!(s.duration_s, 60.0, "{name}");
        assert_eq!(s.gains, crate::control::Gains::<2>::default(), "{name}");
        assert_eq!(s.algorithm, Algorithm::Novel);
    }
    assert!(!load_scenario("table3").expect("t3").disturbance.enabled);
    assert!(load_scenario("table4").expect("t4").disturbance.enabled);
}

#[test]
fn an_empty_file_is_the_table2_defaults_at_1khz() {
    let s = scenario_from_str("", "empty").expect("defaults");
    assert_eq!(s.rate_hz, 1000.0);
    assert_eq!(s.gains, crate::control::Gains::<2>::default());
    assert_eq!(s.demand_spec, crate::scenario::DemandSpec::Sr);
    assert_eq!(s.seed, 1, "the seed the docs' schema gives");
}

#[test]
fn unknown_field_names_its_path_and_line() {
    let text = "rate_hz = 1000.0\n[gains]\nk_ff = 0.1\nkapa_s = 0.02\n";
    let err = scenario_from_str(text, "bad.toml").unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("kapa_s"), "{msg}");
    assert!(msg.contains("bad.toml:4"), "{msg}");
    assert!(msg.contains("gains"), "{msg}");
}

#[test]
fn wrong_type_names_the_field() {
    let err = scenario_from_str("[gains]\nkr2 = \"five\"\n", "t").unwrap_err();
    assert_eq!(err.field(), Some("gains.kr2"), "{err}");
}

#[test]
fn out_of_range_values_name_field_and_range() {
    let cases = [
        ("[gains]\nkappa_s = 0.0\n", "gains.kappa_s", "(0, 10]"),
        ("[gains]\nkappa_s = -1.0\n", "gains.kappa_s", "(0, 10]"),
        ("[gains]\nkr2 = nan\n", "gains.kr2", "not a finite number"),
        (
            "[gains]\ngamma = [15.0, -1.0]\n",
            "gains.gamma[1]",
            "(0, 10000]",
        ),
        ("[gains]\ngamma = [15.0]\n", "gains.gamma", "2 joints"),
        ("rate_hz = 0.0\n", "rate_hz", "(0, 1e6]"),
        ("rate_hz = -5.0\n", "rate_hz", "out of range"),
        ("duration_s = inf\n", "duration_s", "not a finite"),
        (
            "[demand]\ntype = \"hold\"\nq_deg = [1.0]\n",
            "demand.q_deg",
            "2 joints",
        ),
        (
            "[disturbance]\nsample_time_s = 0.0\n",
            "disturbance.sample_time_s",
            "(0, 60]",
        ),
        ("[arm]\npreset = \"puma\"\n", "arm.preset", "bert2"),
    ];
    for (text, field, needle) in cases {
        let err = scenario_from_str(text, "t").unwrap_err();
        assert_eq!(err.field(), Some(field), "{text:?} -> {err}");
        assert!(err.to_string().contains(needle), "{text:?} -> {err}");
    }
}

#[test]
fn unknown_demand_type_is_an_error() {
    let err = scenario_from_str("[demand]\ntype = \"chirp\"\n", "t").unwrap_err();
    assert!(err.to_string().contains("chirp"), "{err}");
}

#[test]
fn missing_file_and_unknown_name_are_clear() {
    let err = load_scenario("/nonexistent/x.toml").unwrap_err();
    assert!(matches!(err, ConfigError::Io { .. }), "{err}");
    assert!(err.to_string().contains("/nonexistent/x.toml"), "{err}");
    let err = load_scenario("table9").unwrap_err();
    assert!(err.to_string().contains("table3, table4, table5"), "{err}");
}

#[test]
fn save_then_load_round_trips_every_field() {
    let mut s = load_scenario("table5").expect("t5");
    s.gains.kr2 = 7.5;
    s.gains.gamma = [3.0, 4.0];
    s.gains.eps_w = 0.2;
    s.gains.baseline_kr1 = true;
    s.seed = 99;
    s.algorithm = Algorithm::Ls;
    s.initial.theta_hat_kg = crate::model::VecN::<2>::new(1.0, 2.0);
    let text = scenario_to_toml(&s);
    let back = scenario_from_str(&text, "saved").expect(&text);
    assert_eq!(back, s);
}
