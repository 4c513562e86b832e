//! Two processes writing one output path (issue 21 §1): the second is refused at once,
//! naming the path, and the first one's CSV and recording stay whole.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, temp_dir};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn s(p: &std::path::Path) -> &str {
    p.to_str().expect("utf-8 path")
}

#[test]
fn a_second_run_onto_a_file_being_written_is_refused_and_the_first_stays_whole() {
    let dir = temp_dir("two-writers");
    let (csv, rrd) = (dir.join("shared.csv"), dir.join("shared.rrd"));
    let first = Command::new(env!("CARGO_BIN_EXE_adaptune"))
        .args(["run", "--scenario", "table4", "--rate-hz", "1000"])
        .args(["--duration", "600", "--real-time"])
        .args(["--csv", s(&csv), "--rrd", s(&rrd)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    let start = Instant::now();
    while std::fs::metadata(&csv).map_or(0, |m| m.len()) < 20_000 {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "the first never wrote"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    for (flag, path) in [("--csv", &csv), ("--rrd", &rrd)] {
        let out = adaptune(&[
            "run",
            "--scenario",
            "table4",
            "--duration",
            "1",
            flag,
            s(path),
        ]);
        assert_fails_naming(&out, &[s(path), "being written by another process"]);
    }
    let status = Command::new("kill")
        .args(["-TERM", &first.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let out = first.wait_with_output().expect("wait");
    assert_eq!(
        out.status.code(),
        Some(143),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let columns = lines.next().expect("header").split(',').count();
    let rows = lines
        .inspect(|l| assert_eq!(l.split(',').count(), columns, "a mixed row: {l}"))
        .count();
    assert!(rows > 10 && text.ends_with('\n'), "{rows} rows");
    let recorded = adaptune::recorded::read_rrd(&rrd).expect("the recording reads");
    assert!(recorded.truncated.is_none(), "{:?}", recorded.truncated);
    assert_eq!(recorded.samples.len(), rows, "one writer's samples in both");
}
