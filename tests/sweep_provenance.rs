//! Sweeps and merges that cannot mix (issue 21 §3): every sweep CSV records its
//! provenance (scenario and a content hash, rate, law, duration, seeds, objective) in its
//! first line; `--merge` refuses shards of different sweeps, naming the difference, and
//! refuses a shard without that line; `--merge` without `--objective` ranks with the
//! shards' objective.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, s, temp_dir};
use std::path::{Path, PathBuf};

/// Runs shard `k`/2 of a two-point sweep of `scenario` with `extra` flags into `name`.
fn shard(dir: &Path, name: &str, scenario: &str, k: usize, extra: &[&str]) -> PathBuf {
    let csv = dir.join(name);
    let shard = format!("{k}/2");
    let mut args = vec![
        "sweep",
        "--scenario",
        scenario,
        "--vary",
        "kr1=4,10",
        "--shard",
        &shard,
        "--csv",
        s(&csv),
    ];
    args.extend_from_slice(extra);
    if !extra.contains(&"--duration") {
        args.extend(["--duration", "0.05"]);
    }
    let o = adaptune(&args);
    assert!(
        o.status.success(),
        "sweep: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    csv
}

fn merge(files: &[&Path], extra: &[&str]) -> std::process::Output {
    let mut args = vec!["sweep", "--merge"];
    args.extend(files.iter().map(|p| s(p)));
    args.extend_from_slice(extra);
    adaptune(&args)
}

#[test]
fn shards_of_different_sweeps_are_refused_naming_the_difference() {
    let dir = temp_dir("sweep-provenance-mix");
    let a = shard(&dir, "a.csv", "table4", 0, &[]);
    let cases: [(&str, &str, &[&str], &[&str]); 5] = [
        ("scenario.csv", "table5", &[], &["table4 vs table5"]),
        (
            "dur.csv",
            "table4",
            &["--duration", "0.03"],
            &["0.05 s vs 0.03 s"],
        ),
        ("seeds.csv", "table4", &["--seeds", "2"], &["seeds", "vs 2"]),
        (
            "law.csv",
            "table4",
            &["--algo", "gradient"],
            &["novel vs gradient"],
        ),
        (
            "rate.csv",
            "table4",
            &["--rate-hz", "2000"],
            &["10000 Hz vs 2000 Hz"],
        ),
    ];
    for (name, scenario, extra, needles) in cases {
        let b = shard(&dir, name, scenario, 1, extra);
        let o = merge(&[&a, &b], &[]);
        let mut all = vec!["different sweeps"];
        all.extend_from_slice(needles);
        assert_fails_naming(&o, &all);
    }
    // Two shards of one sweep merge.
    let b = shard(&dir, "b.csv", "table4", 1, &[]);
    let o = merge(&[&a, &b], &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).expect("cleans up");
}

#[test]
fn a_merge_without_objective_ranks_with_the_shards_objective() {
    let dir = temp_dir("sweep-provenance-objective");
    let flags = ["--objective", "iae_m2_kg"];
    let a = shard(&dir, "a.csv", "table4", 0, &flags);
    let b = shard(&dir, "b.csv", "table4", 1, &flags);
    let out = dir.join("merged.csv");
    let o = merge(&[&a, &b], &["--csv", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).expect("the merged CSV");
    let first = text.lines().next().unwrap_or("");
    assert!(first.contains("objective=iae_m2_kg"), "{first}");
    // Given explicitly, --objective re-ranks the merge.
    let o = merge(&[&a, &b], &["--objective", "iae_m1_kg", "--csv", s(&out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&out).expect("the merged CSV");
    assert!(
        text.lines()
            .next()
            .unwrap_or("")
            .contains("objective=iae_m1_kg")
    );
    std::fs::remove_dir_all(&dir).expect("cleans up");
}

#[test]
fn a_shard_without_its_provenance_line_is_refused_by_merge_but_read_by_points() {
    let dir = temp_dir("sweep-provenance-old");
    let a = shard(&dir, "a.csv", "table4", 0, &[]);
    let b = shard(&dir, "b.csv", "table4", 1, &[]);
    // An older file: the same rows without the first line.
    let text = std::fs::read_to_string(&b).expect("b");
    let old = dir.join("old.csv");
    std::fs::write(&old, text.split_once('\n').expect("two lines").1).expect("old");
    assert_fails_naming(&merge(&[&a, &old], &[]), &["old.csv", "provenance"]);
    // --points still reads it.
    let o = adaptune(&[
        "sweep",
        "--scenario",
        "table4",
        "--points",
        s(&old),
        "--duration",
        "0.05",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).expect("cleans up");
}
