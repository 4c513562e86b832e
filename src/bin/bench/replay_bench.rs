//! `adaptune-bench replay [--file PATH]`: reading a recorded session back and replaying its
//! estimator, timed apart. Without a file it first records a 10-minute, 1 kHz Table 4 run.

use super::median;
use adaptune::recorded::{CsvScenario, read_session};
use adaptune::replay::{ReplayOptions, replay};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Records `s` to `path` as `adaptune run --rrd` does.
pub(super) fn record_scenario(
    s: &adaptune::scenario::Scenario<2>,
    path: &Path,
) -> anyhow::Result<()> {
    let options = adaptune::record::RecordOptions::to_file(path);
    let (_, rec) = adaptune::run::run_scenario_recorded(s, Some(options), |_| Ok(()))?;
    rec.ok_or_else(|| anyhow::anyhow!("not recorded"))??;
    Ok(())
}

/// The session a benchmark reads: `--file PATH`, or else `cache_name` in the temporary
/// directory, recorded by `record` the first time.
pub(super) fn session_file(
    args: &[String],
    command: &str,
    cache_name: &str,
    record: impl Fn(&Path) -> anyhow::Result<()>,
) -> anyhow::Result<PathBuf> {
    match args {
        [flag, path] if flag == "--file" => Ok(PathBuf::from(path)),
        [] => {
            let path = std::env::temp_dir().join(cache_name);
            if !path.is_file() {
                println!("recording 10 minutes at 1 kHz to {} ...", path.display());
                record(&path)?;
            }
            Ok(path)
        }
        _ => anyhow::bail!("usage: adaptune-bench {command} [--file PATH]"),
    }
}

pub(super) fn record_ten_minutes(path: &Path) -> anyhow::Result<()> {
    let mut s = adaptune::config::load_scenario("table4")?;
    s.rate_hz = 1000.0;
    s.duration_s = 600.0;
    record_scenario(&s, path)
}

pub fn bench_replay(args: &[String]) -> anyhow::Result<()> {
    let path = session_file(
        args,
        "replay",
        "adaptune-bench-10min.rrd",
        record_ten_minutes,
    )?;
    let bytes = std::fs::metadata(&path)?.len();
    let (mut read_s, mut replay_s) = (Vec::new(), Vec::new());
    let omega1 = ReplayOptions {
        overrides: vec![(adaptune::control::Gain::Omega1.into(), 4.0)],
        algorithm: None,
    };
    let mut samples = 0;
    for _ in 0..3 {
        let start = Instant::now();
        let rec = read_session(&path, CsvScenario::Beside)?;
        read_s.push(start.elapsed().as_secs_f64());
        samples = rec.samples.len();
        let start = Instant::now();
        black_box(replay(&rec, &omega1)?);
        replay_s.push(start.elapsed().as_secs_f64());
    }
    println!(
        "{} ({:.0} MB, {samples} samples): read median {:.3} s, replay with ω1 = 4 median {:.3} s ({:.0} ns per sample)",
        path.display(),
        bytes as f64 / 1e6,
        median(read_s),
        median(replay_s.clone()),
        median(replay_s) * 1e9 / samples.max(1) as f64
    );
    let args = [
        "replay".as_ref(),
        path.as_os_str(),
        "--set".as_ref(),
        "omega1=4".as_ref(),
    ];
    let whole_s = super::median_process_s(&args, 3)?;
    println!("whole `adaptune replay --set omega1=4` process on it: median {whole_s:.3} s");
    Ok(())
}
