//! `adaptune tune` as a user runs it and as the library runs it: feasibility-first
//! ranking, the same result whatever --jobs, --resume continuing a history to the same
//! result, bad input refused naming the flag, Ctrl-C keeping the best so far and the
//! history, a scenario whose own gains fault, the best preset, and a tune of the bench
//! requirements on filtered steps with the disturbance at 1 kHz finding a feasible point.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, temp_dir};

use adaptune::cli::{Cli, Command as Sub, tune_plan};
use adaptune::sweep::row::{METRICS, Status};
use adaptune::tune::{Evaluation, Known, MetricStat, tune};
use clap::Parser;
use std::process::{Command, Output, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};

const BENCH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");

/// The bench's requirements of issue 24.
const REQUIRE: [&str; 6] = [
    "iae_m1_kg <= 0.49",
    "iae_m2_kg <= 0.082",
    "chatter1_nm_s <= 825",
    "chatter2_nm_s <= 1715",
    "iae_q1_rad <= 0.01",
    "iae_q2_rad <= 0.01",
];

/// The ten gains of the benchmark, over the gain table's slider ranges.
const VARY: [&str; 10] = [
    "gamma=0.1..10000:log",
    "k_ff=0.001..100:log",
    "kappa_s=0.0001..10:log",
    "omega1=0..200",
    "omega2=0..20",
    "kr1=0..100",
    "kr2=0.1..1000:log",
    "lambda=0.01..1000:log",
    "eps_r=0..1",
    "eps_w=0..10",
];

/// A short tune of the bench preset: 3 s runs, a few gains, lax requirements.
fn short_args(extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = [
        "tune",
        "--scenario",
        BENCH,
        "--duration",
        "3",
        "--vary",
        "kr1=0..100",
        "--vary",
        "kr2=0.1..1000:log",
        "--vary",
        "eps_r=0..1",
        "--require",
        "chatter1_nm_s <= 3000",
        "--require",
        "iae_q1_rad <= 0.03",
        "--budget",
        "25",
    ]
    .map(String::from)
    .to_vec();
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn run(args: &[String]) -> Output {
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    adaptune(&refs)
}

fn json(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "expected success; stderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn plan(args: &[String]) -> (adaptune::tune::Problem, adaptune::tune::TuneOptions) {
    let cli = Cli::parse_from(std::iter::once("adaptune".to_string()).chain(args.iter().cloned()));
    let Some(Sub::Tune(t)) = cli.command else {
        panic!("a tune command line")
    };
    tune_plan(&t).expect("a valid tune")
}

fn evaluation(index: usize, status: Status, objective: f64, violation: f64) -> Evaluation {
    Evaluation {
        index,
        generation: 1,
        values: vec![index as f64],
        status,
        message: String::new(),
        runs: 1,
        failed_runs: usize::from(status != Status::Ok),
        objective,
        figures: Vec::new(),
        violation,
        stats: vec![MetricStat::default(); METRICS.len()],
    }
}

#[test]
fn feasible_points_rank_first_by_objective_then_the_rest_by_violation_then_failures() {
    let feasible_poor = evaluation(0, Status::Ok, 9.0, 0.0);
    let feasible_good = evaluation(1, Status::Ok, 1.0, 0.0);
    let near = evaluation(2, Status::Ok, 0.1, 0.01);
    let far = evaluation(3, Status::Ok, 0.01, 5.0);
    let fault = evaluation(4, Status::Fault, f64::INFINITY, f64::INFINITY);
    let mut all = [&fault, &far, &near, &feasible_poor, &feasible_good];
    all.sort_by(|a, b| a.cmp_rank(b));
    let order: Vec<usize> = all.iter().map(|e| e.index).collect();
    assert_eq!(
        order,
        vec![1, 0, 2, 3, 4],
        "a feasible point beats any infeasible one, whatever its objective"
    );
    let twin = evaluation(5, Status::Ok, 1.0, 0.0);
    assert!(
        feasible_good.cmp_rank(&twin).is_lt(),
        "ties go to the earlier evaluation"
    );
}

#[test]
fn the_same_rng_seed_gives_the_same_tune_with_any_number_of_threads() {
    let outcome = |jobs: &str, seed: &str| {
        let (problem, options) = plan(&short_args(&["--jobs", jobs, "--rng-seed", seed]));
        tune(
            &problem,
            &options,
            &Known::new(),
            &AtomicBool::new(false),
            &mut |_, _| {},
        )
        .expect("tune")
    };
    let one = outcome("1", "7");
    let two = outcome("2", "7");
    assert_eq!(one.threads, 1);
    assert_eq!(two.threads, 2);
    assert_eq!(one.evaluations.len(), 25);
    let bits = |o: &adaptune::tune::TuneOutcome| -> Vec<(Vec<u64>, u64, u64)> {
        o.evaluations
            .iter()
            .map(|e| {
                (
                    e.values.iter().map(|v| v.to_bits()).collect(),
                    e.objective.to_bits(),
                    e.violation.to_bits(),
                )
            })
            .collect()
    };
    assert_eq!(bits(&one), bits(&two), "--jobs changes nothing");
    assert_eq!(one.best, two.best);
    let other = outcome("2", "8");
    assert_ne!(
        bits(&one),
        bits(&other),
        "another --rng-seed, another search"
    );
}

#[test]
fn resume_reads_the_history_back_and_ends_where_an_uninterrupted_tune_ends() {
    let dir = temp_dir("tune-resume");
    let h = dir.join("h.csv");
    let whole = dir.join("whole.csv");
    let hs = h.to_str().expect("utf-8");
    let first = json(&run(&short_args(&["--history", hs, "--json"])));
    assert_eq!(first["evaluations"], 25);
    let mut longer = short_args(&["--resume", hs, "--json"]);
    let at = longer.iter().position(|a| a == "25").expect("budget");
    longer[at] = "40".into();
    let resumed = json(&run(&longer));
    assert_eq!(
        resumed["replayed"], 25,
        "the history's 25 are read back, not run"
    );
    assert_eq!(resumed["evaluations"], 40);
    let mut fresh = longer.clone();
    let r = fresh.iter().position(|a| a == "--resume").expect("resume");
    fresh[r] = "--history".into();
    fresh[r + 1] = whole.to_str().expect("utf-8").into();
    let straight = json(&run(&fresh));
    assert_eq!(straight["replayed"], 0);
    assert_eq!(
        resumed["best"], straight["best"],
        "same best point and figures"
    );
    let a = std::fs::read_to_string(&h).expect("resumed history");
    let b = std::fs::read_to_string(&whole).expect("whole history");
    assert_eq!(
        a, b,
        "the resumed history is the uninterrupted one, row for row"
    );
    // A history of other settings is refused, naming the flag and what differs.
    let other = short_args(&["--resume", hs, "--rng-seed", "9"]);
    assert_fails_naming(&run(&other), &["--resume", "other settings", "rng_seed=1"]);
}

#[test]
fn bad_input_is_refused_naming_the_flag() {
    let cases: [(&[&str], &[&str]); 9] = [
        (
            &["--require", "iae_m9_kg <= 1"],
            &["--require", "unknown metric `iae_m9_kg`", "iae_m1_kg"],
        ),
        (
            &["--vary", "omega1=50..10"],
            &["--vary omega1=50..10", "is empty"],
        ),
        (
            &["--vary", "omega1=0..10:log"],
            &["--vary", "log range must start above 0"],
        ),
        (
            &["--vary", "gamma2=1..10"],
            &["--vary", "gamma2 is already varied"],
        ),
        (
            &["--vary", "kr1=1..10"],
            &["--vary", "kr1 is already varied"],
        ),
        (
            &["--uncertain", "mass3_kg=1..2"],
            &["--uncertain", "no parameter `mass3_kg`", "2 joints"],
        ),
        (
            &["--uncertain", "stiffness=1..2"],
            &["--uncertain", "no parameter `stiffness`"],
        ),
        (&["--minimize", "iae_m1_kg * 2 +"], &["--minimize"]),
        (
            &["--uncertain-samples", "3"],
            &["--uncertain-samples", "--uncertain"],
        ),
    ];
    for (extra, needles) in cases {
        let mut a = short_args(extra);
        if extra[0] == "--vary" && extra[1].starts_with("gamma2") {
            a.extend(["--vary", "gamma=1..100:log"].map(String::from));
        }
        assert_fails_naming(&run(&a), needles);
    }
    let mut small = short_args(&[]);
    let at = small.iter().position(|a| a == "25").expect("budget");
    small[at] = "5".into();
    // Three gains: 4 + ⌊3 ln 3⌋ = 7 candidates a generation, plus the start point.
    assert_fails_naming(
        &run(&small),
        &["--budget 5", "below one generation", "at least 8"],
    );
}

/// A tune stopped after its first generations keeps the best so far, and its history.
#[test]
fn a_stop_keeps_the_best_so_far_and_the_history() {
    // In the library: the stop arrives after the second generation.
    let (problem, options) = plan(&short_args(&["--jobs", "2"]));
    let cancel = AtomicBool::new(false);
    let mut generations = 0;
    let outcome = tune(
        &problem,
        &options,
        &Known::new(),
        &cancel,
        &mut |evals, best| {
            generations += 1;
            assert!(best.is_some() || evals.is_empty());
            if generations == 3 {
                cancel.store(true, Ordering::SeqCst);
            }
        },
    )
    .expect("tune");
    assert!(outcome.stopped);
    assert_eq!(
        outcome.evaluations.len(),
        15,
        "the start and two generations of 7"
    );
    assert!(outcome.best().is_some(), "the best so far is kept");

    // As a user: Ctrl-C during a long tune exits 130 with the report and the history.
    let dir = temp_dir("tune-stop");
    let h = dir.join("h.csv");
    let mut long = short_args(&["--history", h.to_str().expect("utf-8"), "--jobs", "1"]);
    let at = long.iter().position(|a| a == "25").expect("budget");
    long[at] = "100000".into();
    let d = long.iter().position(|a| a == "3").expect("duration");
    long[d] = "20".into();
    let child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(&long)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let started = std::time::Instant::now();
    // Wait until a generation or two is in the history.
    loop {
        let rows = std::fs::read_to_string(&h).map_or(0, |t| t.lines().count());
        if rows >= 3 + 8 {
            break;
        }
        assert!(started.elapsed().as_secs() < 120, "the history never grew");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    // SAFETY: signalling our own child process.
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let out = child.wait_with_output().expect("wait");
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stdout.contains("gains:"),
        "the best so far is reported: {stdout}"
    );
    assert!(stderr.contains("stopped by Ctrl-C"), "{stderr}");
    let text = std::fs::read_to_string(&h).expect("history");
    let rows = text.lines().count() - 3;
    assert!(rows >= 8, "the history holds what ran: {rows} rows");
    let evaluations: usize = stdout
        .lines()
        .next()
        .and_then(|l| l.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .expect("the count of evaluations");
    assert_eq!(
        rows, evaluations,
        "every finished evaluation is in the history"
    );
}

#[test]
fn a_scenario_whose_own_gains_fault_tunes_from_the_centre_and_says_so() {
    let dir = temp_dir("tune-fault");
    let scenario = dir.join("fault.toml");
    let text = std::fs::read_to_string(BENCH).expect("bench preset");
    let text = text.replace("gamma = [15.0, 15.0]", "gamma = [10000.0, 10000.0]");
    std::fs::write(&scenario, text).expect("write");
    let mut a = short_args(&["--vary", "gamma=0.1..10000:log", "--json"]);
    a[2] = scenario.to_str().expect("utf-8").into();
    let out = run(&a);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("tuning from the centre of the ranges"),
        "{stderr}"
    );
    let v = json(&out);
    assert_eq!(v["best"]["feasible"], true, "{v}");
}

#[test]
fn the_best_preset_holds_the_command_and_reruns_to_the_reported_figures() {
    let dir = temp_dir("tune-preset");
    let preset = dir.join("best.toml");
    let ps = preset.to_str().expect("utf-8");
    let v = json(&run(&short_args(&["--best-preset", ps, "--json"])));
    let text = std::fs::read_to_string(&preset).expect("preset written");
    assert!(text.starts_with("# Written by adaptune tune"), "{text}");
    assert!(
        text.contains("# Found by: adaptune tune --scenario"),
        "{text}"
    );
    assert!(
        text.contains("'chatter1_nm_s <= 3000'"),
        "quoted for a shell: {text}"
    );
    let rerun = adaptune(&["run", "--scenario", ps, "--json"]);
    let r: serde_json::Value = serde_json::from_slice(&rerun.stdout).expect("run JSON");
    let m = &r["runs"][0]["metrics"];
    assert_eq!(
        m["chattering_nm_per_s"][0], v["best"]["metrics"]["chatter1_nm_s"]["worst"],
        "the preset runs to the tune's figure, bit for bit"
    );
    // A tune that meets nothing writes no preset and fails, naming each miss.
    std::fs::remove_file(&preset).expect("rm");
    let out = run(&short_args(&[
        "--require",
        "iae_m1_kg <= 0.000001",
        "--best-preset",
        ps,
    ]));
    assert_fails_naming(&out, &["no point met every requirement", "not written"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("iae_m1_kg <= 0.000001") && stdout.contains("MISSED by"),
        "{stdout}"
    );
    assert!(!preset.exists());
}

#[test]
fn uncertain_parameters_make_worst_case_figures_over_the_samples() {
    let v = json(&run(&short_args(&[
        "--uncertain",
        "masses_scale=0.8..1.2",
        "--uncertain",
        "torque_scale=0.9..1.1",
        "--uncertain-samples",
        "3",
        "--json",
    ])));
    assert_eq!(v["plant_samples"], 3);
    let m = &v["best"]["metrics"]["iae_m1_kg"];
    let (worst, mean) = (
        m["worst"].as_f64().expect("worst"),
        m["mean"].as_f64().expect("mean"),
    );
    assert!(
        worst > mean,
        "one seed, three plants: worst {worst} above mean {mean}"
    );
    let label = m["worst_run"]["label"].as_str().expect("label");
    assert!(
        label.contains("sample") && label.contains("masses_scale"),
        "{label}"
    );
    let obj = v["best"]["objective"].as_f64().expect("objective");
    let sum_worst = worst
        + v["best"]["metrics"]["iae_m2_kg"]["worst"]
            .as_f64()
            .expect("m2");
    assert!(
        obj <= sum_worst + 1e-12,
        "the worst run's sum is at most the sum of worsts"
    );
}

#[test]
fn the_bench_requirements_are_met_on_filtered_steps_with_the_disturbance_at_1_khz() {
    let mut a: Vec<String> = [
        "tune",
        "--scenario",
        "table5",
        "--rate-hz",
        "1000",
        "--budget",
        "300",
        "--jobs",
        "2",
        "--json",
    ]
    .map(String::from)
    .to_vec();
    for v in VARY {
        a.extend(["--vary".to_string(), v.to_string()]);
    }
    for r in REQUIRE {
        a.extend(["--require".to_string(), r.to_string()]);
    }
    let v = json(&run(&a));
    assert_eq!(v["best"]["feasible"], true, "{v}");
    for r in v["best"]["requirements"].as_array().expect("requirements") {
        assert_eq!(r["met"], true, "{r}");
    }
}

#[test]
fn the_shipped_bench_tuned_preset_meets_the_requirements_on_the_worst_of_seeds_1_to_4() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/presets/bench-tuned.toml"
    );
    let text = std::fs::read_to_string(path).expect("preset");
    assert!(
        text.contains("# Found by: adaptune tune "),
        "its command is in the header"
    );
    assert!(
        adaptune::gui::presets::SHIPPED
            .iter()
            .any(|s| s.text == text),
        "the GUI's preset list holds it"
    );
    let reqs: Vec<adaptune::tune::Requirement> = REQUIRE
        .iter()
        .map(|r| adaptune::tune::Requirement::parse(r).expect("requirement"))
        .collect();
    for seed in ["1", "2", "3", "4"] {
        let out = adaptune(&["run", "--scenario", path, "--seed", seed, "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("run JSON");
        let m = &v["runs"][0]["metrics"];
        let figures = [
            &m["iae_mass_kg"][0],
            &m["iae_mass_kg"][1],
            &m["chattering_nm_per_s"][0],
            &m["chattering_nm_per_s"][1],
            &m["iae_q_rad"][0],
            &m["iae_q_rad"][1],
        ];
        for (r, x) in reqs.iter().zip(figures) {
            let x = x.as_f64().expect("a figure");
            assert_eq!(r.violation(Some(x)), 0.0, "seed {seed}: {r} but {x}");
        }
    }
}
