//! `adaptune identify`: sessions recorded by `adaptune run` on a simulated arm whose
//! parameters differ from the nominal ones (masses +20%, friction, reflected inertia, a
//! torque scale of 0.8 on joint 2, a delay of one period) are identified back; the arm
//! file it writes makes `run --arm` reproduce a fresh session of that arm; bad sessions
//! get clear errors.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, s, temp_dir};

use adaptune::identify::{IdentifyOptions, Origin, Param, identify};
use adaptune::recorded::{CsvScenario, read_session};
use std::path::{Path, PathBuf};

/// The true arm: masses 20% above BERT II's, friction, inertia, torque scale 0.8 on
/// joint 2, a delay of one period.
const TRUE_EFFECTS: &str = "
[arm_effects]
viscous_nm_s_per_rad = [0.5, 0.3]
coulomb_nm = [0.4, 0.3]
rotor_inertia_kg_m2 = [0.05, 0.03]
torque_scale = [1.0, 0.8]
delay_periods = 1
";

const TRUTH: [(Param, f64); 10] = [
    (Param::Mass(0), 2.82),
    (Param::Mass(1), 3.6),
    (Param::TorqueScale(0), 1.0),
    (Param::TorqueScale(1), 0.8),
    (Param::Inertia(0), 0.05),
    (Param::Inertia(1), 0.03),
    (Param::Viscous(0), 0.5),
    (Param::Viscous(1), 0.3),
    (Param::Coulomb(0), 0.4),
    (Param::Coulomb(1), 0.3),
];

/// The bench preset (Table 2 gains, SR demand, 1 kHz) with `edit` applied to its text.
fn scenario_text(edit: impl Fn(String) -> String) -> String {
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/presets/table2.toml"),
    )
    .expect("the preset");
    edit(base)
}

fn true_arm(disturbance: bool) -> String {
    scenario_text(|t| {
        let t = t.replace("masses_kg = [2.35, 3.0]", "masses_kg = [2.82, 3.6]");
        let t = if disturbance {
            t
        } else {
            t.replace("enabled = true", "enabled = false")
        };
        t + TRUE_EFFECTS
    })
}

/// Runs `scenario` with `extra` flags, recording to `out` (.csv or .rrd).
fn record(dir: &Path, name: &str, scenario: &str, extra: &[&str], out: &str) -> PathBuf {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, scenario).expect("scenario");
    let path = dir.join(out);
    let flag = if out.ends_with(".rrd") {
        "--rrd"
    } else {
        "--csv"
    };
    let mut args = vec!["run", "--scenario", s(&file), flag, s(&path)];
    args.extend_from_slice(extra);
    let o = adaptune(&args);
    assert!(
        o.status.success(),
        "run: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    path
}

fn identified(path: &Path) -> adaptune::identify::Identified {
    let rec = read_session(path, CsvScenario::Beside).expect("session");
    identify(&rec, &IdentifyOptions::default()).expect("identified")
}

#[test]
fn without_the_disturbance_every_parameter_is_found_within_its_tolerance_and_interval() {
    let dir = temp_dir("identify-clean");
    for seed in 1..=4u64 {
        let seed_text = seed.to_string();
        let path = record(
            &dir,
            "true",
            &true_arm(false),
            &["--seed", &seed_text],
            &format!("s{seed}.csv"),
        );
        let id = identified(&path);
        assert_eq!(id.delay.periods, 1, "seed {seed}: the delay");
        for (p, truth) in TRUTH {
            let e = id.estimates[p.index()];
            if p == Param::TorqueScale(0) {
                assert_eq!(e.origin, Origin::Anchor, "seed {seed}: the anchor");
                continue;
            }
            let tol = match p {
                Param::Mass(_) | Param::TorqueScale(_) => 0.03,
                _ => 0.10,
            };
            let rel = (e.value - truth).abs() / truth;
            assert!(
                rel <= tol,
                "seed {seed}: {} = {} against {truth} ({rel})",
                p.name(),
                e.value
            );
            // Without noise the residual is the discretisation's (deterministic) error,
            // which an interval from it cannot promise to cover: 0.2% of the value is
            // allowed beside ±2σ, and named here.
            let sigma = e.sigma.expect("fitted");
            assert!(
                (e.value - truth).abs() <= 2.0 * sigma + 2e-3 * truth,
                "seed {seed}: {} = {} ± {} (2σ) misses {truth}",
                p.name(),
                e.value,
                2.0 * sigma
            );
        }
        let v = id.validation.as_ref().expect("validated");
        for i in 0..2 {
            assert!(
                v.identified_rms_deg[i] * 10.0 < v.nominal_rms_deg[i],
                "{v:?}"
            );
        }
    }
}

/// With the paper's disturbance (σ 2.2 N·m held 20 ms) on, 42 s of fit do not give the
/// precision above (see docs/identify.md); what holds for seeds 1–4 is asserted: the
/// delay is exact and the identified arm predicts the held-out part better than the
/// nominal one.
#[test]
fn with_the_disturbance_the_delay_is_exact_and_the_identified_arm_predicts_better() {
    let dir = temp_dir("identify-disturbed");
    for seed in 1..=4u64 {
        let seed_text = seed.to_string();
        let path = record(
            &dir,
            "true",
            &true_arm(true),
            &["--seed", &seed_text],
            &format!("d{seed}.csv"),
        );
        let id = identified(&path);
        assert_eq!(id.delay.periods, 1, "seed {seed}: the delay");
        let v = id.validation.as_ref().expect("validated");
        for i in 0..2 {
            assert!(
                v.identified_rms_deg[i] * 3.0 < v.nominal_rms_deg[i],
                "seed {seed}: {v:?}"
            );
        }
    }
}

/// The RMS of q between two run CSVs (rad).
fn q_rms(a: &Path, b: &Path) -> f64 {
    let read = |p: &Path| -> Vec<[f64; 2]> {
        let text = std::fs::read_to_string(p).expect("csv");
        text.lines()
            .skip(1)
            .map(|l| {
                let c: Vec<f64> = l
                    .split(',')
                    .take(3)
                    .map(|x| x.parse().expect("num"))
                    .collect();
                [c[1], c[2]]
            })
            .collect()
    };
    let (x, y) = (read(a), read(b));
    assert_eq!(x.len(), y.len());
    let ss: f64 = x
        .iter()
        .zip(&y)
        .map(|(p, q)| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2))
        .sum();
    (ss / x.len() as f64).sqrt()
}

#[test]
fn the_arm_file_makes_a_run_reproduce_a_fresh_session_ten_times_better_than_the_nominal_arm() {
    let dir = temp_dir("identify-arm-file");
    let session = record(&dir, "true", &true_arm(false), &[], "session.rrd");
    let arm = dir.join("arm.toml");
    let o = adaptune(&["identify", s(&session), "--out", s(&arm)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&arm).expect("arm file");
    assert!(
        text.starts_with("# An arm identified by adaptune identify"),
        "{text}"
    );
    assert!(
        text.contains(&format!("from the session {}", session.display())),
        "{text}"
    );
    // A fresh session of the true arm, with another seed and length; the nominal
    // scenario run with and without the identified arm.
    let fresh_args = ["--seed", "9", "--duration", "30"];
    let fresh = record(&dir, "true", &true_arm(false), &fresh_args, "fresh.csv");
    let nominal = scenario_text(|t| t.replace("enabled = true", "enabled = false"));
    let with_arm = [&fresh_args[..], &["--arm", s(&arm)]].concat();
    let identified = record(&dir, "nominal", &nominal, &with_arm, "identified.csv");
    let plain = record(&dir, "nominal", &nominal, &fresh_args, "plain.csv");
    let (rms_id, rms_nom) = (q_rms(&fresh, &identified), q_rms(&fresh, &plain));
    assert!(
        rms_id * 10.0 <= rms_nom,
        "identified arm {rms_id} rad against nominal {rms_nom} rad"
    );
    // A bad arm file is refused naming the key, and the run does not start.
    let bad = dir.join("bad-arm.toml");
    std::fs::write(
        &bad,
        text.replace("preset = \"bert2\"", "preset = \"bert2\"\nmass = 3"),
    )
    .expect("bad");
    let o = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--arm",
        s(&bad),
        "--duration",
        "1",
    ]);
    assert_fails_naming(&o, &["--arm", "bad-arm.toml", "mass"]);
}

#[test]
fn bad_sessions_get_clear_errors() {
    let dir = temp_dir("identify-bad");
    let clean = true_arm(false);
    // Too short.
    let short = record(&dir, "short", &clean, &["--duration", "5"], "short.csv");
    assert_fails_naming(
        &adaptune(&["identify", s(&short)]),
        &["too short", "at least 10 s"],
    );
    // No motion: a hold.
    let hold = clean.replace(
        "[demand]\ntype = \"sr\"",
        "[demand]\ntype = \"hold\"\nq_deg = [30.0, 20.0]",
    );
    let hold = record(&dir, "hold", &hold, &["--duration", "20"], "hold.csv");
    assert_fails_naming(
        &adaptune(&["identify", s(&hold)]),
        &["not enough excitation", "a hold", "SR demand"],
    );
    // Mostly saturated.
    let sat = clean.replace("tau_max_nm = [40.0, 30.0]", "tau_max_nm = [5.0, 3.0]");
    let sat = record(&dir, "sat", &sat, &["--duration", "20"], "sat.csv");
    assert_fails_naming(
        &adaptune(&["identify", s(&sat)]),
        &["saturated on", "the clamp hides the input"],
    );
    // Truncated: fitted up to the cut, and said.
    let whole = record(&dir, "whole", &clean, &["--duration", "30"], "whole.csv");
    let bytes = std::fs::read(&whole).expect("csv");
    let cut = dir.join("cut.csv");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4 + 7]).expect("cut");
    std::fs::copy(
        adaptune::recorded::scenario_beside(&whole),
        adaptune::recorded::scenario_beside(&cut),
    )
    .expect("sidecar");
    let o = adaptune(&["identify", s(&cut)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("cut short") && out.contains("fitted up to the cut"),
        "{out}"
    );
    // A CSV without its sidecar.
    let lone = dir.join("lone.csv");
    std::fs::copy(&whole, &lone).expect("copy");
    assert_fails_naming(
        &adaptune(&["identify", s(&lone)]),
        &["no scenario beside it", "lone.csv.toml"],
    );
    // Bad options name the flag and the allowed values.
    assert_fails_naming(
        &adaptune(&["identify", s(&whole), "--validate-split", "1.5"]),
        &["--validate-split", "(0, 1]"],
    );
    assert_fails_naming(
        &adaptune(&["identify", s(&whole), "--fit", "mass"]),
        &["--fit", "masses"],
    );
    assert_fails_naming(
        &adaptune(&["identify", s(&whole), "--joints", "3"]),
        &["--joints", "1 to 2"],
    );
}
