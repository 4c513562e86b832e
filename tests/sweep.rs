//! `adaptune sweep` as a user runs it, and the sweep panel of the GUI: every point is
//! exactly an `adaptune run`, the grid, the Latin hypercube, seeds, shards merged equal to
//! the whole sweep, ranking and the Pareto flag, rejected and faulted rows, Ctrl-C, the
//! best preset, and (egui_kittest) a 2×2 sweep in the window applied to the live run.

mod cli_support;
use cli_support::adaptune;

mod gui_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const BENCH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/presets/table2.toml");

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "expected success; stderr:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("adaptune-sweep-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("utf-8 path")
}

/// A sweep CSV as a header and rows of cells (the files here hold no quoted commas),
/// after its `#` provenance line.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

/// One CSV line's fields: a quoted field may hold commas, and "" is a quote in it.
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    out.push(field);
    out
}

impl Csv {
    fn read(path: &Path) -> Csv {
        let text = std::fs::read_to_string(path).expect("the CSV was written");
        // The first line is the sweep's provenance (tests/sweep_provenance.rs checks it).
        let mut lines = text.lines().skip_while(|l| l.starts_with('#'));
        let header = lines
            .next()
            .expect("a header")
            .split(',')
            .map(String::from)
            .collect();
        let rows = lines.map(fields).collect();
        Csv { header, rows }
    }

    fn col(&self, name: &str) -> usize {
        self.header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header))
    }

    fn get<'a>(&self, row: &'a [String], name: &str) -> &'a str {
        &row[self.col(name)]
    }

    fn num(&self, row: &[String], name: &str) -> f64 {
        self.get(row, name)
            .parse()
            .unwrap_or_else(|_| panic!("{name} = {:?} is not a number", self.get(row, name)))
    }
}

/// The bench preset with some `[gains]` lines replaced, as a user would edit it.
fn preset_with(dir: &Path, name: &str, gains: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(BENCH).expect("the bench preset");
    for (key, value) in gains {
        let start = text
            .find(&format!("\n{key} = "))
            .unwrap_or_else(|| panic!("{key} in the preset"))
            + 1;
        let end = start + text[start..].find('\n').expect("line end");
        text.replace_range(start..end, &format!("{key} = {value}"));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write preset");
    path
}

/// The numbers of `"key": [a, b]` or `"key": x` in `adaptune run --json`'s text, parsed
/// exactly (the text is the shortest round-trip form, so the bits are recovered).
fn json_numbers(json: &str, key: &str) -> Vec<f64> {
    let at = json
        .find(&format!("\"{key}\":"))
        .unwrap_or_else(|| panic!("{key} in {json}"))
        + key.len()
        + 3;
    let rest = json[at..].trim_start();
    let text = if let Some(list) = rest.strip_prefix('[') {
        &list[..list.find(']').expect("list end")]
    } else {
        &rest[..rest.find([',', '\n', '}']).expect("value end")]
    };
    text.split(',')
        .map(|x| x.trim().parse().unwrap_or_else(|_| panic!("{key}: {x:?}")))
        .collect()
}

#[test]
fn every_point_gives_exactly_what_adaptune_run_gives_for_the_same_file() {
    let dir = temp_dir("equal");
    let csv = dir.join("sweep.csv");
    let best = dir.join("best.toml");
    ok(&adaptune(&[
        "sweep",
        "--scenario",
        BENCH,
        "--vary",
        "omega1=4,40",
        "--vary",
        "gamma=10,15",
        "--duration",
        "6",
        "--csv",
        path_str(&csv),
        "--best-preset",
        path_str(&best),
    ]));
    let sweep = Csv::read(&csv);
    assert_eq!(sweep.rows.len(), 4, "2 × 2 points, one seed");
    let pairs = [
        ("iae_mass_kg", ["iae_m1_kg", "iae_m2_kg"]),
        ("iae_q_rad", ["iae_q1_rad", "iae_q2_rad"]),
        ("chattering_nm_per_s", ["chatter1_nm_s", "chatter2_nm_s"]),
        ("peak_tau_nm", ["peak_tau1_nm", "peak_tau2_nm"]),
    ];
    for row in &sweep.rows {
        let (omega1, gamma) = (sweep.get(row, "omega1"), sweep.get(row, "gamma"));
        let file = preset_with(
            &dir,
            &format!("p-{omega1}-{gamma}.toml"),
            &[
                ("omega1", omega1),
                ("gamma", &format!("[{gamma}, {gamma}]")),
                ("duration_s", "6"),
            ],
        );
        let run = ok(&adaptune(&["run", "--scenario", path_str(&file), "--json"]));
        for (json_key, columns) in pairs {
            let expected = json_numbers(&run, json_key);
            for (i, col) in columns.iter().enumerate() {
                let got = sweep.num(row, col);
                assert_eq!(
                    got.to_bits(),
                    expected[i].to_bits(),
                    "omega1 = {omega1}, gamma = {gamma}: sweep {col} = {got}, adaptune run {json_key}[{i}] = {}",
                    expected[i]
                );
            }
        }
        let cond = json_numbers(&run, "max_cond_w_after_5s")[0];
        assert_eq!(sweep.num(row, "max_cond_w").to_bits(), cond.to_bits());
    }
    // The best preset is the rank-1 point, and `adaptune run` reproduces its row.
    let first = &sweep.rows[0];
    assert_eq!(sweep.get(first, "rank"), "1");
    let run = ok(&adaptune(&["run", "--scenario", path_str(&best), "--json"]));
    let m = json_numbers(&run, "iae_mass_kg");
    assert_eq!(m[0].to_bits(), sweep.num(first, "iae_m1_kg").to_bits());
    assert_eq!(m[1].to_bits(), sweep.num(first, "iae_m2_kg").to_bits());
}

#[test]
fn the_csv_has_the_issues_columns_and_one_row_per_point_and_seed() {
    let dir = temp_dir("columns");
    let csv = dir.join("s.csv");
    let out = ok(&adaptune(&[
        "sweep",
        "--scenario",
        BENCH,
        "--vary",
        "kr1=2,10",
        "--vary",
        "eps_w=0..5:3",
        "--seeds",
        "1,2",
        "--duration",
        "2",
        "--csv",
        path_str(&csv),
    ]));
    let sweep = Csv::read(&csv);
    let expected: Vec<&str> = "kr1,eps_w,seed,status,message,iae_m1_kg,iae_m2_kg,iae_q1_rad,iae_q2_rad,chatter1_nm_s,chatter2_nm_s,peak_tau1_nm,peak_tau2_nm,t2pct_m1_s,t2pct_m2_s,max_cond_w,objective,pareto,rank"
        .split(',')
        .collect();
    assert_eq!(sweep.header, expected);
    assert_eq!(sweep.rows.len(), 2 * 3 * 2, "2 × 3 points × 2 seeds");
    let mut points: Vec<(String, String, String)> = sweep
        .rows
        .iter()
        .map(|r| {
            (
                sweep.get(r, "kr1").to_string(),
                sweep.get(r, "eps_w").to_string(),
                sweep.get(r, "seed").to_string(),
            )
        })
        .collect();
    points.sort();
    let mut grid = Vec::new();
    for kr1 in ["10", "2"] {
        for eps in ["0", "2.5", "5"] {
            for seed in ["1", "2"] {
                grid.push((kr1.to_string(), eps.to_string(), seed.to_string()));
            }
        }
    }
    assert_eq!(points, grid, "the Cartesian product, every seed");
    // A 2 s run has no cond(W) after 5 s: the cell is empty, not 0 or NaN.
    assert!(
        sweep
            .rows
            .iter()
            .all(|r| sweep.get(r, "max_cond_w").is_empty())
    );
    assert!(out.contains("Pareto front"), "{out}");
    assert!(out.contains("own gains"), "{out}");
}

/// Groups a CSV's rows by point (all columns before `seed`).
fn by_point(csv: &Csv) -> Vec<(Vec<String>, Vec<&Vec<String>>)> {
    let seed = csv.col("seed");
    let mut groups: Vec<(Vec<String>, Vec<&Vec<String>>)> = Vec::new();
    for r in &csv.rows {
        let key = r[..seed].to_vec();
        match groups.iter_mut().find(|(k, _)| *k == key) {
            Some((_, rows)) => rows.push(r),
            None => groups.push((key, vec![r])),
        }
    }
    groups
}

#[test]
fn ranking_uses_the_mean_over_seeds_and_the_pareto_flag_is_the_non_dominated_set() {
    let dir = temp_dir("rank");
    let csv = dir.join("s.csv");
    ok(&adaptune(&[
        "sweep",
        "--scenario",
        BENCH,
        "--vary",
        "omega1=4,10,40",
        "--vary",
        "kr1=2,10",
        "--seeds",
        "1..3",
        "--duration",
        "3",
        "--objective",
        "iae_m1_kg + iae_m2_kg + 1e-5*chatter2_nm_s",
        "--csv",
        path_str(&csv),
    ]));
    let sweep = Csv::read(&csv);
    let points = by_point(&sweep);
    assert_eq!(points.len(), 6);
    let mean = |rows: &[&Vec<String>], f: &dyn Fn(&Vec<String>) -> f64| {
        rows.iter().map(|r| f(r)).sum::<f64>() / rows.len() as f64
    };
    let mut objectives = Vec::new();
    for (key, rows) in &points {
        assert_eq!(rows.len(), 3, "{key:?}: three seeds");
        for r in rows {
            let expected = sweep.num(r, "iae_m1_kg")
                + sweep.num(r, "iae_m2_kg")
                + 1e-5 * sweep.num(r, "chatter2_nm_s");
            assert_eq!(
                sweep.num(r, "objective"),
                expected,
                "{key:?}: the row's objective"
            );
        }
        let rank: usize = sweep.get(rows[0], "rank").parse().expect("rank");
        assert!(
            rows.iter()
                .all(|r| sweep.get(r, "rank") == rank.to_string())
        );
        objectives.push((rank, mean(rows, &|r| sweep.num(r, "objective"))));
    }
    objectives.sort_by_key(|(rank, _)| *rank);
    let ranks: Vec<usize> = objectives.iter().map(|(r, _)| *r).collect();
    assert_eq!(ranks, (1..=6).collect::<Vec<_>>());
    for w in objectives.windows(2) {
        assert!(
            w[0].1 <= w[1].1,
            "rank {} has mean objective {} but rank {} has {}",
            w[0].0,
            w[0].1,
            w[1].0,
            w[1].1
        );
    }
    // The Pareto flag, recomputed by brute force on the mean summed E_IAE and chattering.
    let axes: Vec<(f64, f64)> = points
        .iter()
        .map(|(_, rows)| {
            (
                mean(rows, &|r| {
                    sweep.num(r, "iae_m1_kg") + sweep.num(r, "iae_m2_kg")
                }),
                mean(rows, &|r| {
                    sweep.num(r, "chatter1_nm_s") + sweep.num(r, "chatter2_nm_s")
                }),
            )
        })
        .collect();
    let mut on_front = 0;
    for (i, (key, rows)) in points.iter().enumerate() {
        let (e, c) = axes[i];
        let dominated = axes
            .iter()
            .enumerate()
            .any(|(j, &(e2, c2))| j != i && e2 <= e && c2 <= c && (e2 < e || c2 < c));
        let flag = sweep.get(rows[0], "pareto") == "true";
        assert_eq!(flag, !dominated, "{key:?}: E = {e}, chatter = {c}");
        on_front += usize::from(flag);
    }
    assert!(
        on_front >= 2,
        "ω1 and Kr1 trade E_IAE against chattering here"
    );
}

#[test]
fn rejected_and_faulted_points_become_rows_and_rank_last() {
    let dir = temp_dir("bad-points");
    let csv = dir.join("s.csv");
    let out = adaptune(&[
        "sweep",
        "--scenario",
        BENCH,
        "--vary",
        "kappa_s=0.0001,0.02",
        "--vary",
        "gamma=15,10000",
        "--duration",
        "3",
        "--csv",
        path_str(&csv),
    ]);
    let stdout = ok(&out);
    let sweep = Csv::read(&csv);
    assert_eq!(sweep.rows.len(), 4, "no point aborted the sweep");
    let row = |kappa: &str, gamma: &str| {
        sweep
            .rows
            .iter()
            .find(|r| sweep.get(r, "kappa_s") == kappa && sweep.get(r, "gamma") == gamma)
            .unwrap_or_else(|| panic!("row {kappa} {gamma}"))
    };
    let good = row("0.02", "15");
    assert_eq!(sweep.get(good, "status"), "ok");
    assert_eq!(sweep.get(good, "rank"), "1");
    for gamma in ["15", "10000"] {
        let r = row("0.0001", gamma);
        assert_eq!(sweep.get(r, "status"), "rejected");
        let message = sweep.get(r, "message");
        assert!(
            message.contains("gains.kappa_s") && message.contains("too small for the 1000 Hz"),
            "{message}"
        );
        assert!(sweep.get(r, "objective").is_empty());
        assert!(sweep.get(r, "iae_m1_kg").is_empty());
        assert_ne!(sweep.get(r, "rank"), "1");
    }
    let faulted = row("0.02", "10000");
    assert_eq!(sweep.get(faulted, "status"), "fault");
    assert!(
        sweep.get(faulted, "message").contains("faulted at sample"),
        "{}",
        sweep.get(faulted, "message")
    );
    assert_eq!(sweep.get(faulted, "pareto"), "false");
    assert!(stdout.contains("1 ok, 1 fault, 2 rejected"), "{stdout}");
}

/// Runs a sweep with extra arguments and returns its CSV's text.
fn sweep_csv(dir: &Path, name: &str, extra: &[&str]) -> String {
    let csv = dir.join(name);
    let mut args = vec![
        "sweep",
        "--scenario",
        BENCH,
        "--duration",
        "2",
        "--seeds",
        "1,2",
        "--csv",
        path_str(&csv),
    ];
    args.extend_from_slice(extra);
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let refs: Vec<&str> = args.iter().map(String::as_str).collect();
    ok(&adaptune(&refs));
    std::fs::read_to_string(&csv).expect("csv")
}

#[test]
fn shards_merged_give_the_same_file_and_ranking_as_the_whole_sweep() {
    let dir = temp_dir("shards");
    for (label, axes) in [
        (
            "grid",
            vec!["--vary", "omega1=2..40:5:log", "--vary", "kr1=2,10"],
        ),
        (
            "lhs",
            vec![
                "--vary",
                "omega1=2..40:log",
                "--vary",
                "kr1=1..10",
                "--samples",
                "7",
            ],
        ),
    ] {
        let whole = sweep_csv(&dir, &format!("{label}-whole.csv"), &axes);
        let mut shard_files = Vec::new();
        for k in 0..3 {
            let shard = format!("{k}/3");
            let mut extra = axes.clone();
            extra.extend(["--shard", &shard]);
            let name = format!("{label}-shard{k}.csv");
            sweep_csv(&dir, &name, &extra);
            shard_files.push(dir.join(name));
        }
        let merged = dir.join(format!("{label}-merged.csv"));
        let mut args = vec!["sweep".to_string(), "--merge".into()];
        args.extend(shard_files.iter().map(|p| path_str(p).to_string()));
        args.extend(["--csv".into(), path_str(&merged).to_string()]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = ok(&adaptune(&refs));
        assert!(out.contains("Pareto front"), "{out}");
        let merged = std::fs::read_to_string(&merged).expect("merged csv");
        let first_difference = merged.lines().zip(whole.lines()).position(|(m, w)| m != w);
        assert!(
            first_difference.is_none() && merged.lines().count() == whole.lines().count(),
            "{label}: the merged shards must equal the unsharded sweep row for row; line {:?} differs:\nmerged: {:?}\nwhole:  {:?}",
            first_difference.map(|i| i + 1),
            first_difference.and_then(|i| merged.lines().nth(i)),
            first_difference.and_then(|i| whole.lines().nth(i)),
        );
        // A shard given twice is refused, naming both files.
        let mut twice = vec!["sweep".to_string(), "--merge".into()];
        twice.extend([
            path_str(&shard_files[0]).to_string(),
            path_str(&shard_files[0]).to_string(),
        ]);
        let refs: Vec<&str> = twice.iter().map(String::as_str).collect();
        let out = adaptune(&refs);
        assert!(!out.status.success());
        assert!(
            String::from_utf8_lossy(&out.stderr).contains("give each shard once"),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn latin_hypercube_points_lie_inside_the_ranges_one_per_stratum_and_repeat_with_the_seed() {
    let dir = temp_dir("lhs");
    let axes = [
        "--vary",
        "omega1=1..80:log",
        "--vary",
        "eps_w=0..5",
        "--samples",
        "8",
    ];
    let a = sweep_csv(&dir, "a.csv", &axes);
    let b = sweep_csv(&dir, "b.csv", &axes);
    assert_eq!(a, b, "the same sample seed draws the same points");
    let sweep = Csv::read(&dir.join("a.csv"));
    let points = by_point(&sweep);
    assert_eq!(points.len(), 8);
    let mut strata: Vec<usize> = points
        .iter()
        .map(|(key, _)| {
            let omega: f64 = key[0].parse().expect("omega1");
            let eps: f64 = key[1].parse().expect("eps_w");
            assert!((1.0..=80.0).contains(&omega), "omega1 = {omega}");
            assert!((0.0..=5.0).contains(&eps), "eps_w = {eps}");
            (eps / 5.0 * 8.0) as usize
        })
        .collect();
    strata.sort();
    assert_eq!(
        strata,
        (0..8).collect::<Vec<_>>(),
        "one point per ε stratum"
    );
    let mut other = axes.to_vec();
    other.extend(["--sample-seed", "2"]);
    assert_ne!(
        sweep_csv(&dir, "c.csv", &other),
        a,
        "another seed, other points"
    );
}

#[test]
fn bad_arguments_are_refused_naming_the_flag_and_what_is_allowed() {
    for (args, needles) in [
        (
            vec![
                "--vary",
                "kr1=1,2",
                "--objective",
                "iae_m1_kg + chatter_nm_s",
            ],
            vec![
                "unknown metric `chatter_nm_s`",
                "chatter1_nm_s",
                "max_cond_w",
            ],
        ),
        (
            vec!["--vary", "omega3=1,2"],
            vec!["unknown gain `omega3`", "omega1", "gamma2"],
        ),
        (
            vec!["--vary", "kr1=1..2"],
            vec!["needs a point count", "--samples"],
        ),
        (
            vec!["--vary", "kr1=1,2", "--shard", "4/4"],
            vec!["0 <= K < N"],
        ),
        (
            vec!["--vary", "kr1=1,2", "--seeds", "2..1"],
            vec!["--seeds 2..1"],
        ),
        (vec!["--vary", "kr1=1,2", "--jobs", "0"], vec!["--jobs 0"]),
        (
            vec!["--vary", "kr1=1,2", "--csv", "/nonexistent-dir/x.csv"],
            vec!["--csv", "does not exist"],
        ),
    ] {
        let mut full = vec!["sweep", "--scenario", BENCH];
        full.extend(&args);
        let out = adaptune(&full);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} should fail");
        for n in needles {
            assert!(stderr.contains(n), "{args:?}: stderr lacks {n:?}: {stderr}");
        }
    }
}

#[test]
fn ctrl_c_stops_the_sweep_writes_the_finished_rows_and_says_how_many_are_missing() {
    use std::io::{BufRead, BufReader};
    let dir = temp_dir("ctrl-c");
    let csv = dir.join("partial.csv");
    let mut child = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args([
            "sweep",
            "--scenario",
            BENCH,
            "--vary",
            "omega1=1..80:40",
            "--vary",
            "kr1=1..20:40",
            "--csv",
            path_str(&csv),
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let stderr = child.stderr.take().expect("stderr");
    let mut lines = BufReader::new(stderr).lines();
    let mut seen = Vec::new();
    // Wait until some runs have finished (the first progress line), then press Ctrl-C.
    for line in lines.by_ref() {
        let line = line.expect("stderr line");
        seen.push(line.clone());
        if line.contains("% (") {
            break;
        }
    }
    // SAFETY: signalling our own child process.
    unsafe {
        libc::kill(child.id() as libc::pid_t, libc::SIGINT);
    }
    seen.extend(lines.map_while(Result::ok));
    let status = child.wait().expect("exit");
    let text = seen.join("\n");
    assert!(
        !status.success(),
        "an interrupted sweep exits non-zero: {text}"
    );
    let total = 1600;
    let line = seen
        .iter()
        .find(|l| l.contains("stopped by Ctrl-C"))
        .unwrap_or_else(|| panic!("no stop message in {text}"));
    let missing: usize = line
        .split("stopped by Ctrl-C: ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the count of missing runs in {line}"));
    assert!(
        line.contains(&format!("of {total} runs are missing")),
        "{line}"
    );
    let rows = Csv::read(&csv).rows.len();
    assert!(rows > 0, "the finished rows are kept: {text}");
    assert!(missing > 0, "the sweep was stopped before its end: {text}");
    assert_eq!(rows + missing, total, "{text}");
}

mod gui {
    use super::gui_support::{SYNC, app, harness, table2};
    use adaptune::backend::{Command, EndAction, Pacing};
    use adaptune::gui::Session;
    use adaptune::gui::sweep_panel::{
        APPLY_LABEL, AxisSetup, CANCEL_LABEL, CONFIRM_LABEL, RUN_LABEL, SWEEP_BUTTON, SWEEP_SOURCE,
        SweepPanel,
    };
    use adaptune::gui::{AdaptuneApp, sweep_result::SweepResult};
    use adaptune::sweep::Status;
    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable as _;
    use std::time::Duration;

    /// How long a test waits for a small sweep (4 points of 3 s on a loaded machine).
    const SWEEP_WAIT: Duration = Duration::from_secs(120);

    fn axis(name: &str, lo: f64, hi: f64) -> AxisSetup {
        AxisSetup {
            name: name.into(),
            lo,
            hi,
            count: 2,
            log: false,
        }
    }

    /// The panel set to a 2 × 2 sweep of ω1 × Kr1, 3 s per point.
    fn small(panel: &mut SweepPanel) {
        panel.axes = [axis("omega1", 4.0, 40.0), axis("kr1", 2.0, 10.0)];
        panel.two_gains = true;
        panel.duration_s = 3.0;
    }

    fn the_result(panel: &SweepPanel) -> &SweepResult {
        panel.result.as_ref().expect("the sweep has a result")
    }

    /// The best point whose gains differ from the live ones.
    fn pick_other_than_live(result: &SweepResult) -> usize {
        result
            .points
            .iter()
            .position(|p| p.values != result.live_values)
            .expect("a point other than the live gains")
    }

    #[test]
    fn a_2x2_sweep_shows_the_heat_map_and_apply_makes_one_history_entry_from_sweep() {
        let mut app: AdaptuneApp = app(false);
        small(&mut app.sweep);
        let mut h = harness(app);
        h.run_steps(2);
        h.get_by_label(SWEEP_BUTTON).click();
        h.run_steps(2);
        h.get_by_label(RUN_LABEL).click();
        h.run_steps(2);
        assert!(h.state().sweep.job.is_some(), "Run started a job");
        h.get_by_label(CANCEL_LABEL);
        assert!(h.state_mut().sweep.wait(SWEEP_WAIT), "the sweep ends");
        h.run_steps(3);
        let result = the_result(&h.state().sweep);
        assert_eq!(result.points.len(), 4, "2 × 2 points");
        assert!(result.points.iter().all(|p| p.status == Status::Ok));
        assert!(result.baseline.is_some(), "the live gains ran too");
        h.get_by_label_contains("heat map: objective");
        h.get_by_label_contains("Pareto front");
        let i = pick_other_than_live(the_result(&h.state().sweep));
        let (rank_text, expected) = {
            let s = &h.state();
            let r = the_result(&s.sweep);
            let p = &r.points[i];
            (
                format!("#{}  {}", p.rank, r.setting(&p.values)),
                r.changes_from(p, &s.session.confirmed),
            )
        };
        assert!(
            !expected.is_empty(),
            "the point differs from the live gains"
        );
        h.get_by_label_contains(&rank_text).click();
        h.run_steps(2);
        assert_eq!(h.state().sweep.selected, Some(i));
        let before = h.state().session.gain_log.len();
        h.get_by_label(APPLY_LABEL).click();
        h.run_steps(2);
        h.state_mut().session.sync(SYNC).expect("backend answers");
        h.run_steps(1);
        let session = &h.state().session;
        assert_eq!(
            session.gain_log.len(),
            before + 1,
            "one GainsApplied, one entry: {:?}",
            session
                .gain_log
                .iter()
                .map(|e| e.summary())
                .collect::<Vec<_>>()
        );
        let entry = session.gain_log.back().expect("entry");
        assert_eq!(
            entry.source.as_deref(),
            Some(SWEEP_SOURCE),
            "the entry is labelled"
        );
        assert!(
            entry.summary().starts_with("from sweep: "),
            "{}",
            entry.summary()
        );
        let applied: Vec<_> = entry.changes.iter().map(|c| (c.id, c.new)).collect();
        assert_eq!(
            applied, expected,
            "exactly the point's gains, in one change"
        );
        for (id, v) in expected {
            assert_eq!(session.confirmed.get(id), Some(v), "{} confirmed", id.key());
        }
        let r = the_result(&h.state().sweep);
        let (col, row) = r.cell_of(&r.points[i]).expect("a grid point");
        assert_eq!(
            r.live_cell(&r.values_in(&session.confirmed)),
            Some((col as f64 + 0.5, row as f64 + 0.5)),
            "the heat map's live-gains mark moves onto the applied point"
        );
    }

    /// The panel alone around a session, as the window shows it on the CAN arm.
    struct CanWindow {
        session: Session,
        panel: SweepPanel,
        styled: bool,
    }

    #[test]
    fn on_the_can_arm_apply_asks_for_confirmation_first() {
        let mut session =
            Session::spawn(table2(), Pacing::Stepped, EndAction::Continue, None).expect("spawn");
        session.command(Command::Start, "start");
        session.step_backend(100).expect("steps");
        let mut panel = SweepPanel::default();
        panel.open = true;
        small(&mut panel);
        panel.start(&session, None).expect("starts");
        assert!(panel.wait(SWEEP_WAIT), "the sweep ends");
        panel.selected = Some(pick_other_than_live(the_result(&panel)));
        let mut h = Harness::builder()
            .with_size([1400.0, 1800.0])
            .build_ui_state(
                |ui, w: &mut CanWindow| {
                    if !w.styled {
                        // The window's fonts (the → of the change text), as the app installs them.
                        adaptune::gui::style::install(ui.ctx());
                        w.styled = true;
                    }
                    w.panel.window(ui.ctx(), &mut w.session, true)
                },
                CanWindow {
                    session,
                    panel,
                    styled: false,
                },
            );
        h.run_steps(2);
        let before = h.state().session.gain_log.len();
        h.get_by_label(APPLY_LABEL).click();
        h.run_steps(2);
        h.state_mut().session.sync(SYNC).expect("backend answers");
        assert_eq!(
            h.state().session.gain_log.len(),
            before,
            "nothing is sent to the arm before the confirmation"
        );
        h.get_by_label_contains("Send these gains to the real arm?");
        h.get_by_label(CONFIRM_LABEL).click();
        h.run_steps(2);
        h.state_mut().session.sync(SYNC).expect("backend answers");
        h.run_steps(1);
        let log = &h.state().session.gain_log;
        assert_eq!(log.len(), before + 1, "sent once confirmed");
        assert_eq!(
            log.back().and_then(|e| e.source.as_deref()),
            Some(SWEEP_SOURCE)
        );
    }

    #[test]
    fn cancel_stops_the_sweep_and_keeps_what_finished() {
        let session =
            Session::spawn(table2(), Pacing::Stepped, EndAction::Continue, None).expect("spawn");
        let mut panel = SweepPanel::default();
        panel.axes = [axis("omega1", 1.0, 80.0), axis("kr1", 1.0, 20.0)];
        panel.axes[0].count = 30;
        panel.axes[1].count = 30;
        panel.start(&session, None).expect("starts");
        panel.job.as_ref().expect("a job").cancel();
        assert!(panel.wait(SWEEP_WAIT), "a cancelled sweep ends");
        let r = the_result(&panel);
        assert!(r.missing > 0, "900 runs cannot all have finished");
        assert_eq!(r.points.len() + r.missing, 900);
    }
}
