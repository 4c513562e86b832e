//! Divergence is a fault, not a number (issue 14 §3): diverging estimates fault before an
//! absurd value reaches the CSV, the estimate range and κ and kFF are checked, and the
//! library's discrete-stability check agrees with what the engine really does.

mod cli_support;
mod reliability_support;
use cli_support::{adaptune, assert_fails_naming, s, stderr, temp_dir};
use reliability_support::{TABLE2, preset_with};

use adaptune::control::{Algorithm, Gain, GainId, LS_P_MAX_FACTOR};
use adaptune::engine::{Outcome, run_direct};
use adaptune::scenario::Scenario;
use std::ops::ControlFlow;

// ---- 3. Divergence is a fault, not a number ----

#[test]
fn diverging_estimates_fault_before_an_absurd_value_reaches_the_csv() {
    let dir = temp_dir("diverge");
    for (key, value, algo) in [
        ("omega2", "1e4", "novel"),
        ("w0_k", "1e3", "novel"),
        ("ls_p0", "1e6", "ls"),
    ] {
        let scenario = preset_with(&dir, &format!("{key}.toml"), &[(key, value)]);
        let csv = dir.join(format!("{key}.csv"));
        let out = adaptune(&[
            "run",
            "--scenario",
            s(&scenario),
            "--algo",
            algo,
            "--duration",
            "30",
            "--csv",
            s(&csv),
        ]);
        assert_fails_naming(&out, &["faulted at sample", "estimate diverged: m̂"]);
        let table = String::from_utf8_lossy(&out.stdout);
        let longest_number = table
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(
            longest_number <= 12,
            "{key} = {value}: a huge number in the table:\n{table}"
        );
        if csv.exists() {
            let text = std::fs::read_to_string(&csv).unwrap();
            let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
            let m_hat: Vec<usize> = (0..header.len())
                .filter(|&i| header[i].starts_with("m_hat"))
                .collect();
            for line in text.lines().skip(1) {
                let cells: Vec<&str> = line.split(',').collect();
                for &i in &m_hat {
                    let v: f64 = cells[i].parse().expect("a number");
                    assert!(
                        v.abs() <= 30.0,
                        "{key} = {value}: m̂ = {v} kg reached the CSV: {line}"
                    );
                }
            }
        }
    }
}

#[test]
fn the_estimate_range_is_limits_theta_hat_kg_and_is_checked() {
    let dir = temp_dir("theta-range");
    let base = preset_with(&dir, "base.toml", &[("omega2", "20")]);
    let tight = dir.join("tight.toml");
    let text = std::fs::read_to_string(&base).unwrap() + "\n"; // the preset has a [limits] table: add the field there
    let text = text.replacen("[limits]\n", "[limits]\ntheta_hat_kg = [5.0, 6.0]\n", 1);
    assert!(
        text.contains("theta_hat_kg = [5.0, 6.0]"),
        "the preset has [limits]"
    );
    std::fs::write(&tight, &text).unwrap();
    let out = adaptune(&["run", "--scenario", s(&tight), "--duration", "30"]);
    assert_fails_naming(&out, &["estimate diverged", "limits.theta_hat_kg"]);
    let err = stderr(&out);
    assert!(err.contains("±5 kg") || err.contains("±6 kg"), "{err}");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        text.replace("theta_hat_kg = [5.0, 6.0]", "theta_hat_kg = [2.0, 6.0]"),
    )
    .unwrap();
    let out = adaptune(&["run", "--scenario", s(&bad), "--duration", "1"]);
    assert_fails_naming(
        &out,
        &["limits.theta_hat_kg[0]", "does not cover the arm's mass"],
    );
}

#[test]
fn kappa_at_or_just_above_dt_over_2_is_refused_with_the_margin() {
    let dir = temp_dir("kappa");
    for kappa in ["5e-4", "6e-4", "9e-4"] {
        let scenario = preset_with(&dir, "k.toml", &[("kappa_s", kappa)]);
        let out = adaptune(&[
            "run",
            "--scenario",
            s(&scenario),
            "--rate-hz",
            "1000",
            "--duration",
            "1",
        ]);
        assert_fails_naming(
            &out,
            &["gains.kappa_s", "too small", "dt/κ ≤ 1", "κ ≥ 0.001 s"],
        );
    }
    let scenario = preset_with(&dir, "k.toml", &[("kappa_s", "1e-3")]);
    let out = adaptune(&[
        "run",
        "--scenario",
        s(&scenario),
        "--rate-hz",
        "1000",
        "--duration",
        "1",
    ]);
    assert!(out.status.success(), "κ = dt is accepted: {}", stderr(&out));
}

#[test]
fn a_too_large_kff_is_called_too_large() {
    let dir = temp_dir("kff");
    let scenario = preset_with(&dir, "kff.toml", &[("k_ff", "100")]);
    let out = adaptune(&["run", "--scenario", s(&scenario), "--rate-hz", "100"]);
    assert_fails_naming(
        &out,
        &["kFF = 100 1/s is too large for the 100 Hz controller"],
    );
}

// ---- 3. The discrete-stability check against the engine ----

fn bench_scenario(changes: &[(GainId, f64)], algorithm: Algorithm) -> Scenario<2> {
    let mut s = adaptune::config::scenario_from_str(TABLE2, "table2.toml").expect("preset");
    s.duration_s = 30.0;
    s.rate_hz = 1000.0;
    s.algorithm = algorithm;
    for &(id, v) in changes {
        s.gains.set(id, v).expect("in range");
    }
    s
}

/// Whether a run of `s` stays stable: no fault, |e| ≤ 5° after 5 s, the torque clamped on
/// at most a fifth of the samples (the criteria of `adaptune-bench stability`).
fn runs_stably(s: &Scenario<2>) -> (bool, String) {
    let mut max_e_deg = 0.0f64;
    let mut clamped = 0u64;
    let mut n = 0u64;
    let run = run_direct(s, |sample| {
        n += 1;
        if sample.flags & adaptune::sample::flags::SATURATED != 0 {
            clamped += 1;
        }
        if sample.t_s >= 5.0 {
            max_e_deg = max_e_deg.max(sample.error_rad().abs().max().to_degrees());
        }
        ControlFlow::Continue(())
    })
    .expect("valid gains");
    let fault = matches!(run.outcome, Outcome::Fault { .. });
    let frac = clamped as f64 / n.max(1) as f64;
    let stable = !fault && max_e_deg <= 5.0 && frac <= 0.2;
    (
        stable,
        format!(
            "fault {fault:?}, max|e| {max_e_deg:.2}° after 5 s, clamped {:.1}%",
            100.0 * frac
        ),
    )
}

fn stability_warnings(s: &Scenario<2>) -> Vec<String> {
    s.stability_warnings(&s.gains, None)
        .into_iter()
        .map(|w| w.message)
        .collect()
}

#[test]
fn the_stability_check_is_quiet_where_runs_are_stable_and_warns_where_they_are_not() {
    let kr2 = GainId::from(Gain::Kr2);
    let omega2 = GainId::from(Gain::Omega2);
    let p0 = GainId::from(Gain::LsP0);
    // (change, algorithm, warns, the words of the warning). The sweeps of
    // `adaptune-bench stability` put the Kr2 limit between 32 and 34 at 1 kHz (figure 1.41
    // to 1.5), ω2's between 10 and 12 (1.46 to 1.75), P0's above 100.
    let cases: [(GainId, f64, Algorithm, bool, &str); 8] = [
        (kr2, 5.0, Algorithm::Novel, false, ""),
        (kr2, 20.0, Algorithm::Novel, false, ""),
        (
            kr2,
            34.0,
            Algorithm::Novel,
            true,
            "elbow loop is near its stability limit",
        ),
        (
            kr2,
            45.0,
            Algorithm::Novel,
            true,
            "Kr2 = 45 N·m·s/rad at 1 kHz: the elbow loop is past its stability limit",
        ),
        (omega2, 5.0, Algorithm::Novel, false, ""),
        (
            omega2,
            12.0,
            Algorithm::Novel,
            true,
            "the estimator is past its stability limit",
        ),
        (p0, 15.0, Algorithm::Ls, false, ""),
        (
            p0,
            1000.0,
            Algorithm::Ls,
            true,
            "the LS covariance step is past its stability limit",
        ),
    ];
    for (id, value, algorithm, warns, words) in cases {
        let s = bench_scenario(&[(id, value)], algorithm);
        let warnings = stability_warnings(&s);
        let (stable, how) = runs_stably(&s);
        if warns {
            assert!(
                warnings.iter().any(|w| w.contains(words)),
                "{id} = {value}: expected a warning with {words:?}, got {warnings:?}"
            );
            // LS at P0 = 15 tracks loosely on this demand (an LS property, not an Euler
            // one), so only the warned cases must really be unstable.
            assert!(
                !stable,
                "{id} = {value} was warned about but ran stably: {how}"
            );
        } else {
            assert!(
                warnings.is_empty(),
                "{id} = {value}: no warning expected, got {warnings:?}"
            );
            if algorithm == Algorithm::Novel {
                assert!(stable, "{id} = {value} is not warned about, yet: {how}");
            }
        }
    }
}

#[test]
fn the_ls_covariance_stays_bounded_during_a_long_rest() {
    // A hold at the hanging pose: φ = 0, so Ṗ = βP grows P by e per second without the
    // bound (it overflowed after about 700 s before).
    let mut s = bench_scenario(&[], Algorithm::Ls);
    s = adaptune::config::scenario_from_str(
        &TABLE2.replace(
            "[demand]\ntype = \"sr\"",
            "[demand]\ntype = \"hold\"\nq_deg = [0.0, 0.0]",
        ),
        "hold.toml",
    )
    .map(|mut h| {
        h.algorithm = Algorithm::Ls;
        h.rate_hz = 1000.0;
        h.duration_s = 1200.0;
        h.disturbance.enabled = false;
        h
    })
    .unwrap_or(s);
    assert!(
        format!("{:?}", s.demand_spec)
            .to_lowercase()
            .contains("hold"),
        "the hold demand was not taken: {:?}",
        s.demand_spec
    );
    let (mut engine, _) = adaptune::engine::sim_engine(&s).expect("engine");
    let bound = LS_P_MAX_FACTOR * s.gains.ls_p0;
    let mut worst = 0.0f64;
    while engine.k() < s.sample_count() {
        engine.period().expect("no fault during the rest");
        let p = engine.controller().state().p;
        worst = worst.max(adaptune::control::symmetric_extreme_eigenvalues(&p).1);
    }
    assert!(
        worst <= bound * 1.01,
        "λmax(P) reached {worst}, above the bound {bound}"
    );
    assert!(
        worst > 100.0 * s.gains.ls_p0,
        "P grew only to {worst}: was it excited?"
    );
}
