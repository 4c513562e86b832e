//! A recording cut short (a crash, a full disk, a copy interrupted) at any byte: an empty
//! file says it is empty, a file cut before its first whole sample says exactly that, and
//! one with whole samples replays up to the cut and says "truncated". Never "not an
//! adaptune session" for a file that is one.

mod cli_support;
use cli_support::{adaptune, assert_fails_naming, temp_dir};

#[test]
fn a_recording_cut_at_any_point_gets_the_truth() {
    let d = temp_dir("cut-rrd");
    let whole = d.join("two.rrd");
    let out = adaptune(&[
        "run",
        "--scenario",
        "table4",
        "--duration",
        "2",
        "--rate-hz",
        "1000",
        "--rrd",
        whole.to_str().expect("utf-8"),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&whole).expect("read");
    let mut seen_whole_samples = false;
    for percent in [0, 1, 5, 10, 30, 50, 70, 90, 99] {
        let cut = d.join(format!("cut{percent}.rrd"));
        std::fs::write(&cut, &bytes[..bytes.len() * percent / 100]).expect("write");
        let out = adaptune(&["replay", cut.to_str().expect("utf-8")]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(
            !stderr.contains("not an adaptune session"),
            "{percent}%: {stderr}"
        );
        if percent == 0 {
            assert_fails_naming(&out, &["cut0.rrd", "is empty"]);
        } else if out.status.success() {
            seen_whole_samples = true;
            assert!(stdout.contains("truncated"), "{percent}%: {stdout}");
        } else {
            assert_fails_naming(&out, &["truncated before its first whole sample"]);
        }
    }
    assert!(seen_whole_samples, "a late cut still holds whole samples");
    // The whole file is not called truncated.
    let out = adaptune(&["replay", whole.to_str().expect("utf-8")]);
    assert!(out.status.success());
    assert!(!String::from_utf8_lossy(&out.stdout).contains("truncated"));
}
