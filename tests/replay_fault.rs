//! A replay runs on the one engine period (issue 20 §2): an estimator that diverges under
//! replayed gains faults and is named exactly as `adaptune run` names it (the estimate,
//! its value and the time), and the replayed samples before the fault are kept, in the
//! library's answer and in `replay --csv`.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming};

use adaptune::control::GainId;
use adaptune::engine::FaultCause;
use adaptune::recorded::{CsvScenario, read_session};
use adaptune::replay::{ReplayOptions, replay};
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("replay-fault-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A 10 s run of Table 4 at 1 kHz, as `adaptune run --csv` writes it (with its scenario).
fn recorded_run(d: &Path) -> PathBuf {
    let csv = d.join("run.csv");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--rate-hz",
        "1000",
        "--duration",
        "10",
        "--csv",
        s(&csv),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    csv
}

#[test]
fn a_replay_whose_estimate_diverges_names_it_like_run_and_keeps_its_rows() {
    let d = dir("omega2");
    let csv = recorded_run(&d);
    let rec = read_session(&csv, CsvScenario::Beside).expect("reads");
    let omega2 = GainId::parse::<2>("omega2").expect("omega2");
    let options = ReplayOptions {
        overrides: vec![(omega2, 1e4)],
        algorithm: None,
    };
    let replayed = replay(&rec, &options).expect("replays up to the fault");
    let fault = replayed.fault.as_ref().expect("ω2 = 1e4 diverges");
    assert!(
        matches!(&fault.cause, FaultCause::Diverged(text) if text.starts_with("estimate diverged: m̂2 = ")),
        "{:?}",
        fault.cause
    );
    assert_eq!(
        replayed.samples.len() as u64,
        fault.k,
        "every sample before it kept"
    );
    assert!(
        fault.k > 0 && (fault.k as usize) < rec.samples.len(),
        "{fault}"
    );
    let at = format!("at t = {} s", adaptune::numfmt::num(fault.t_s));
    assert!(fault.to_string().contains(&at), "{fault}");

    let out_csv = d.join("replayed.csv");
    let out = adaptune(&[
        "replay",
        s(&csv),
        "--set",
        "omega2=1e4",
        "--csv",
        s(&out_csv),
    ]);
    assert_fails_naming(
        &out,
        &[
            &format!("replay faulted at sample {} (t = ", fault.k),
            "estimate diverged: m̂2 = ",
            &at,
            "beyond the plausible range",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("non-finite"), "{stderr}");
    let text = std::fs::read_to_string(&out_csv).expect("the replayed rows are kept");
    assert_eq!(
        text.lines().count() as u64,
        1 + fault.k,
        "header and one row a sample"
    );
}
