//! `adaptune-bench identify [--file PATH]`: reading a recorded session, identifying its
//! arm and drawing its `--plot` PNG, timed apart, then the whole `adaptune identify`
//! process. Without a file it first records a 10-minute, 1 kHz session of the bench
//! preset (SR demand, the disturbance on) on an arm whose parameters differ from the
//! nominal ones.

use super::median;
use adaptune::identify::{IdentifyOptions, identify};
use adaptune::recorded::{CsvScenario, Needs, read_session_for};
use std::hint::black_box;
use std::time::Instant;

fn record_ten_minutes(path: &std::path::Path) -> anyhow::Result<()> {
    let mut s = adaptune::config::load_scenario(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/presets/table2.toml"
    ))?;
    s.duration_s = 600.0;
    s.arm.masses_kg = adaptune::model::VecN::<2>::new(2.82, 3.6);
    let j = &mut s.effects.joints;
    for (i, (b, fc, jr)) in [(0.5, 0.4, 0.05), (0.3, 0.3, 0.03)].into_iter().enumerate() {
        j.friction[i].viscous_nm_s_per_rad = b;
        j.friction[i].coulomb_nm = fc;
        j.rotor_inertia_kg_m2[i] = jr;
    }
    s.effects.drive.torque_scale = [1.0, 0.8];
    s.effects.drive.delay_periods = 1;
    super::replay_bench::record_scenario(&s, path)
}

pub fn bench_identify(args: &[String]) -> anyhow::Result<()> {
    let path = super::replay_bench::session_file(
        args,
        "identify",
        "adaptune-bench-identify-10min.rrd",
        record_ten_minutes,
    )?;
    let bytes = std::fs::metadata(&path)?.len();
    let (mut read_s, mut identify_s, mut plot_s) = (Vec::new(), Vec::new(), Vec::new());
    let mut samples = 0;
    for _ in 0..3 {
        let start = Instant::now();
        let rec = read_session_for(&path, CsvScenario::Beside, Needs::Motion)?;
        read_s.push(start.elapsed().as_secs_f64());
        samples = rec.samples.len();
        let start = Instant::now();
        let ident = black_box(identify(&rec, &IdentifyOptions::default())?);
        identify_s.push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        black_box(adaptune::plot::identify_png::identify_png(&path, &ident)?);
        plot_s.push(start.elapsed().as_secs_f64());
    }
    println!(
        "{} ({:.0} MB, {samples} samples): read median {:.3} s, identify (fit, delay search over 0–3 periods, validation) median {:.3} s",
        path.display(),
        bytes as f64 / 1e6,
        median(read_s),
        median(identify_s),
    );
    println!(
        "the --plot PNG (envelopes, drawing, PNG encoding, in memory): median {:.3} s",
        median(plot_s)
    );
    let args = ["identify".as_ref(), path.as_os_str()];
    let whole_s = super::median_process_s(&args, 3)?;
    println!("whole `adaptune identify` process on it: median {whole_s:.3} s (target ≤ 2 s)");
    Ok(())
}
