//! `adaptune sweep` with what it shares with the tuner (issue 24 §2): `--require` and the
//! feasible-first ranking with `--best-preset` writing only a feasible point, `--rank
//! worst|mean` over seeds, `--points FILE.csv [--top N]`, `--around PRESET --span
//! --points-per-axis`, `--pareto` axes; and the bad input of each flag.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, s, temp_dir};

use serde_json::Value;
use std::process::Output;

const BENCH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "expected success; stderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `adaptune sweep --scenario BENCH --duration 2 EXTRA… --json`, parsed.
fn sweep_json(extra: &[&str]) -> Value {
    let mut args = vec!["sweep", "--scenario", BENCH, "--duration", "2", "--json"];
    args.extend_from_slice(extra);
    serde_json::from_str(&ok(&adaptune(&args))).expect("the JSON parses")
}

fn points(doc: &Value) -> &Vec<Value> {
    doc["points"].as_array().expect("points")
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number: {v}"))
}

/// The rows of one point (by its values), from the JSON's rows.
fn rows_of<'a>(doc: &'a Value, values: &Value) -> Vec<&'a Value> {
    let rows = doc["rows"].as_array().expect("rows");
    rows.iter().filter(|r| r["values"] == *values).collect()
}

const GRID: [&str; 4] = ["--vary", "kr1=2,10,20", "--vary", "omega1=4,40"];

#[test]
fn requirements_rank_feasible_points_first_and_best_preset_writes_only_a_feasible_one() {
    let plain = sweep_json(&[&GRID[..], &["--seeds", "1,2"]].concat());
    let mut chatter: Vec<f64> = points(&plain)
        .iter()
        .map(|p| num(&p["mean"]["chatter1_nm_s"]))
        .collect();
    chatter.sort_by(f64::total_cmp);
    // A bound that half the points meet.
    let bound = (chatter[2] + chatter[3]) / 2.0;
    let req = format!("chatter1_nm_s <= {bound}");
    let dir = temp_dir("select-require");
    let preset = dir.join("best.toml");
    let doc = sweep_json(
        &[
            &GRID[..],
            &[
                "--seeds",
                "1,2",
                "--require",
                &req,
                "--best-preset",
                s(&preset),
            ],
        ]
        .concat(),
    );
    let pts = points(&doc);
    assert_eq!(doc["requirements"][0], req.as_str());
    let feasible: Vec<bool> = pts.iter().map(|p| p["feasible"] == true).collect();
    assert_eq!(
        feasible,
        vec![true, true, true, false, false, false],
        "{doc}"
    );
    for w in pts[..3].windows(2) {
        assert!(
            num(&w[0]["objective"]) <= num(&w[1]["objective"]),
            "by objective"
        );
    }
    for w in pts[3..].windows(2) {
        assert!(
            num(&w[0]["violation"]) <= num(&w[1]["violation"]),
            "by violation"
        );
    }
    for p in pts {
        let c = num(&p["mean"]["chatter1_nm_s"]);
        let miss = num(&p["requirements"][0]["violation"]);
        assert_eq!(miss, ((c - bound) / bound).max(0.0), "relative miss");
        assert_eq!(p["feasible"] == true, c <= bound);
    }
    // The plain sweep's best may well be infeasible; the preset is the best feasible one.
    let text = std::fs::read_to_string(&preset).expect("the preset was written");
    let kr1 = num(&pts[0]["values"]["kr1"]);
    let omega1 = num(&pts[0]["values"]["omega1"]);
    assert!(
        text.contains(&format!("kr1 = {kr1}, omega1 = {omega1}")),
        "{text}"
    );
    assert!(text.contains(&format!("meeting {req}")), "{text}");

    // None feasible: no preset, the least violating point's miss, a failing exit.
    let none = dir.join("none.toml");
    let out = adaptune(
        &[
            &["sweep", "--scenario", BENCH, "--duration", "2"][..],
            &GRID[..],
            &[
                "--require",
                "iae_m1_kg <= 1e-9",
                "--require",
                &req,
                "--best-preset",
                s(&none),
            ],
        ]
        .concat(),
    );
    assert_fails_naming(
        &out,
        &[
            "--best-preset",
            "no point meets every --require",
            "`iae_m1_kg <= 0.000000001`: its mean is",
            "off by",
        ],
    );
    assert!(!none.exists(), "nothing written");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("0 of 6 points meet them all"), "{stdout}");
}

#[test]
fn rank_worst_takes_each_metrics_worst_seed_and_mean_stays_the_default() {
    let grid = [&GRID[..], &["--seeds", "1..3"]].concat();
    let worst = sweep_json(
        &[
            &grid[..],
            &["--rank", "worst", "--require", "peak_tau1_nm >= 1"],
        ]
        .concat(),
    );
    assert_eq!(worst["rank_by"], "worst");
    let mut last = f64::NEG_INFINITY;
    for p in points(&worst) {
        let rows = rows_of(&worst, &p["values"]);
        assert_eq!(rows.len(), 3);
        let max = |key: &str| {
            rows.iter()
                .map(|r| num(&r["metrics"][key]))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let min = |key: &str| {
            rows.iter()
                .map(|r| num(&r["metrics"][key]))
                .fold(f64::INFINITY, f64::min)
        };
        assert_eq!(num(&p["worst"]["iae_m2_kg"]), max("iae_m2_kg"));
        assert_eq!(
            num(&p["worst"]["peak_tau1_nm"]),
            min("peak_tau1_nm"),
            ">=: the smallest is the worst"
        );
        let objective = rows
            .iter()
            .map(|r| num(&r["objective"]))
            .fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(
            num(&p["objective"]),
            objective,
            "the worst seed's objective"
        );
        assert!(objective >= last, "ranked by the worst");
        last = objective;
    }
    let mean = sweep_json(&grid);
    let explicit = sweep_json(&[&grid[..], &["--rank", "mean"]].concat());
    assert_eq!(mean, explicit, "mean is the default");
    for p in points(&mean) {
        let rows = rows_of(&mean, &p["values"]);
        let sum: f64 = rows.iter().map(|r| num(&r["objective"])).sum();
        let mean = num(&p["objective"]);
        assert!(
            (mean - sum / 3.0).abs() <= 1e-12 * mean.abs(),
            "the mean: {mean}"
        );
    }
}

#[test]
fn points_reruns_the_best_points_of_an_earlier_csv_or_history_with_more_seeds() {
    let dir = temp_dir("select-points");
    let first = dir.join("first.csv");
    ok(&adaptune(
        &[
            &[
                "sweep",
                "--scenario",
                BENCH,
                "--duration",
                "2",
                "--csv",
                s(&first),
            ][..],
            &GRID[..],
        ]
        .concat(),
    ));
    let again = sweep_json(&["--points", s(&first), "--top", "2", "--seeds", "1,2"]);
    let before = sweep_json(&GRID);
    let best: Vec<&Value> = points(&before)
        .iter()
        .take(2)
        .map(|p| &p["values"])
        .collect();
    let mut rerun: Vec<&Value> = points(&again).iter().map(|p| &p["values"]).collect();
    assert_eq!(rerun.len(), 2, "--top 2");
    let mut best_sorted = best.clone();
    best_sorted.sort_by_key(|v| v.to_string());
    rerun.sort_by_key(|v| v.to_string());
    assert_eq!(rerun, best_sorted, "the file's two best points");
    for v in best {
        let old = rows_of(&before, v);
        let new = rows_of(&again, v);
        assert_eq!(new.len(), 2, "two seeds now");
        let seed1 = new.iter().find(|r| r["seed"] == 1).expect("seed 1");
        assert_eq!(
            seed1["metrics"], old[0]["metrics"],
            "seed 1 again, bit for bit"
        );
    }

    let history = dir.join("tune.csv");
    std::fs::write(
        &history,
        "# adaptune tune history\n# settings: x\nevaluation,generation,kr1,status,feasible,objective,violation\n\
         0,0,10,ok,false,0.2,0.5\n1,1,3,ok,true,0.4,0\n2,1,7,ok,true,0.3,0\n3,1,9,fault,false,inf,inf\n",
    )
    .expect("history");
    let doc = sweep_json(&["--points", s(&history), "--top", "2"]);
    let kr1: Vec<f64> = points(&doc)
        .iter()
        .map(|p| num(&p["values"]["kr1"]))
        .collect();
    let mut sorted = kr1.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(sorted, vec![3.0, 7.0], "the two feasible evaluations");

    let not_gains = dir.join("not-gains.csv");
    let text = std::fs::read_to_string(&first).expect("csv");
    std::fs::write(&not_gains, text.replacen("kr1,", "mass1_kg,", 1)).expect("write");
    for (args, needles) in [
        (
            vec!["--points", s(&not_gains)],
            vec!["--points", "the column `mass1_kg` is not a gain"],
        ),
        (
            vec!["--points", "/nonexistent/x.csv"],
            vec!["--points /nonexistent/x.csv", "cannot read"],
        ),
        (vec!["--points", s(&first), "--top", "0"], vec!["--top 0"]),
        (
            vec!["--vary", "kr1=1,2", "--top", "2"],
            vec!["--top needs --points"],
        ),
        (
            vec!["--vary", "kr1=1,2", "--samples", "2", "--span", "2x"],
            vec!["--span"],
        ),
        (
            vec!["--points", s(&first), "--vary", "kr1=1,2"],
            vec!["--points", "--vary"],
        ),
        (vec!["--points", BENCH], vec!["not a sweep CSV"]),
    ] {
        let full = [&["sweep", "--scenario", BENCH][..], &args[..]].concat();
        assert_fails_naming(&adaptune(&full), &needles);
    }
}

#[test]
fn around_builds_a_local_log_grid_rounded_and_clipped_to_the_gains_range() {
    let doc = sweep_json(&[
        "--around",
        BENCH,
        "--vary",
        "kr1",
        "--vary",
        "omega1=4,40",
        "--points-per-axis",
        "3",
    ]);
    let mut kr1: Vec<f64> = points(&doc)
        .iter()
        .map(|p| num(&p["values"]["kr1"]))
        .collect();
    kr1.sort_by(f64::total_cmp);
    kr1.dedup();
    assert_eq!(
        kr1,
        vec![3.33, 10.0, 30.0],
        "10/3 .. 10·3, 3 significant digits, the centre the preset's"
    );
    assert_eq!(points(&doc).len(), 6, "× the listed omega1");
    let out = adaptune(&[
        "sweep",
        "--around",
        BENCH,
        "--vary",
        "kr1",
        "--span",
        "200x",
        "--points-per-axis",
        "2",
        "--duration",
        "1",
        "--json",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("clipped to 0.05..1000"), "{stderr}");
    let doc: Value = serde_json::from_str(&ok(&out)).expect("json");
    let mut kr1: Vec<f64> = points(&doc)
        .iter()
        .map(|p| num(&p["values"]["kr1"]))
        .collect();
    kr1.sort_by(f64::total_cmp);
    assert_eq!(kr1, vec![0.05, 1000.0]);
    for (args, needles) in [
        (vec!["--span", "1x"], vec!["--span 1x", "above 1"]),
        (vec!["--span", "wide"], vec!["--span wide", "3x"]),
        (
            vec!["--points-per-axis", "1"],
            vec!["--points-per-axis 1", "2 to"],
        ),
        (
            vec!["--vary", "omega3"],
            vec!["--vary omega3", "unknown gain"],
        ),
        (
            vec!["--vary", "omega1=1,2"],
            vec!["--around", "bare --vary NAME"],
        ),
        (vec!["--vary", "eps_r"], vec!["--vary eps_r"]),
    ] {
        let mut full = vec!["sweep", "--around", BENCH];
        if !args.contains(&"--vary") {
            full.extend(["--vary", "kr1"]);
        }
        full.extend(&args);
        assert_fails_naming(&adaptune(&full), &needles);
    }
    assert_fails_naming(
        &adaptune(&[
            "sweep",
            "--scenario",
            BENCH,
            "--vary",
            "kr1",
            "--span",
            "3x",
        ]),
        &["--around"],
    );
    assert_fails_naming(
        &adaptune(&["sweep", "--scenario", BENCH, "--vary", "kr1"]),
        &["--vary kr1", "expected NAME=VALUES", "--around"],
    );
    assert_fails_naming(
        &adaptune(&["sweep", "--around", "/nonexistent.toml", "--vary", "kr1"]),
        &["/nonexistent.toml"],
    );
}

#[test]
fn pareto_takes_the_chosen_axes_tracking_included() {
    let axes = "iae_q1_rad+iae_q2_rad,chatter1_nm_s+chatter2_nm_s";
    let doc = sweep_json(&[&GRID[..], &["--pareto", axes]].concat());
    assert_eq!(
        doc["pareto_axes"],
        serde_json::json!(["iae_q1_rad+iae_q2_rad", "chatter1_nm_s+chatter2_nm_s"])
    );
    let pts = points(&doc);
    let at = |p: &Value| {
        let m = &p["mean"];
        [
            num(&m["iae_q1_rad"]) + num(&m["iae_q2_rad"]),
            num(&m["chatter1_nm_s"]) + num(&m["chatter2_nm_s"]),
        ]
    };
    for p in pts {
        let a = at(p);
        let dominated = pts.iter().any(|q| {
            let b = at(q);
            b[0] <= a[0] && b[1] <= a[1] && (b[0] < a[0] || b[1] < a[1])
        });
        assert_eq!(p["pareto"] == true, !dominated, "{p}");
    }
    let default = sweep_json(&GRID);
    let flags =
        |d: &Value| -> Vec<Value> { points(d).iter().map(|p| p["pareto"].clone()).collect() };
    assert_ne!(
        flags(&doc),
        flags(&default),
        "the tracking front is another set on this grid"
    );
    let out = adaptune(&[
        "sweep",
        "--scenario",
        BENCH,
        "--duration",
        "2",
        "--vary",
        "kr1=2,20",
        "--pareto",
        "iae_q1_rad,iae_q2_rad,chatter2_nm_s",
    ]);
    assert!(ok(&out).contains("Pareto front: iae_q1_rad against iae_q2_rad against chatter2_nm_s"));
    for (bad, needles) in [
        (
            "iae_q1_rad,iae_q3_rad",
            vec!["--pareto", "unknown metric `iae_q3_rad`", "max_cond_w"],
        ),
        ("iae_q1_rad", vec!["--pareto", "give 2 or 3"]),
    ] {
        assert_fails_naming(
            &adaptune(&[
                "sweep",
                "--scenario",
                BENCH,
                "--vary",
                "kr1=1,2",
                "--pareto",
                bad,
            ]),
            &needles,
        );
    }
    assert_fails_naming(
        &adaptune(&[
            "sweep",
            "--scenario",
            BENCH,
            "--vary",
            "kr1=1,2",
            "--require",
            "iae_q3_rad <= 1",
        ]),
        &["--require", "unknown metric `iae_q3_rad`", "chatter1_nm_s"],
    );
    assert_fails_naming(
        &adaptune(&[
            "sweep",
            "--scenario",
            BENCH,
            "--vary",
            "kr1=1,2",
            "--rank",
            "best",
        ]),
        &["--rank", "worst", "mean"],
    );
}
