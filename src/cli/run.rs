//! `adaptune run`: load a scenario, check the flags and the outputs, run each algorithm
//! (a fault stops only its own column), stop cleanly on Ctrl-C or SIGTERM, report, and
//! say what was written.

use super::outputs::{Kind, Plan};
use super::progress::Progress;
use super::{AlgoChoice, PlantChoice, RunArgs};
use crate::backend::Pacing;
use crate::config::{
    ConfigError, DURATION_RANGE_S, RATE_RANGE_HZ, ScenarioFile, load_scenario_file,
};
use crate::control::Algorithm;
use crate::numfmt::num;
use crate::record::{CsvWriter, RecordOptions};
use crate::run::{Interrupt, OutputError, RunEnd, RunError, RunOutcome, run_sim_until};
use crate::sample::Sample;
use crate::scenario::Scenario;
use anyhow::Context;
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

/// Above this much estimated wall time, a run prints a warning first.
const LONG_RUN_WARNING_S: f64 = 3600.0;

/// About how long one control period takes on this kind of machine (2 cores, loaded), as
/// `adaptune-bench core` and `record` measured it: the direct engine alone; a CSV row
/// adds about 1 µs; a Rerun recording (through the backend thread) about 3 µs.
const PERIOD_SECS_DIRECT: f64 = 0.25e-6;
const PERIOD_SECS_CSV: f64 = 1.0e-6;
const PERIOD_SECS_RRD: f64 = 3.0e-6;

/// The estimated wall time of one algorithm's run (s).
fn estimated_wall_s(args: &RunArgs, s: &Scenario<2>) -> f64 {
    if args.plant == PlantChoice::Can || args.real_time {
        return s.duration_s;
    }
    let mut per = PERIOD_SECS_DIRECT;
    if args.csv.is_some() {
        per += PERIOD_SECS_CSV;
    }
    if args.rrd.is_some() || args.rerun_connect.is_some() {
        per += PERIOD_SECS_RRD;
    }
    s.sample_count() as f64 * per
}

fn duration_text(secs: f64) -> String {
    if secs >= 3600.0 {
        format!("{} h", num(secs / 3600.0))
    } else if secs >= 60.0 {
        format!("{} min", num(secs / 60.0))
    } else {
        format!("{} s", num(secs))
    }
}

/// Checks an override against the same range as the file's field, naming the flag.
fn check_override(
    flag: &str,
    field: &str,
    v: f64,
    range: (f64, f64),
    unit: &str,
) -> anyhow::Result<()> {
    if !v.is_finite() || v <= range.0 || v > range.1 {
        anyhow::bail!(
            "{flag} {v}: out of range; {field} takes ({}, {}] {unit}",
            num(range.0),
            num(range.1)
        );
    }
    Ok(())
}

/// Loads the scenario named on the command line with its overrides applied (each checked
/// and named by its flag).
pub fn scenario_for(args: &RunArgs) -> anyhow::Result<Scenario<2>> {
    let (file, origin) = load_scenario_file(&args.scenario)?;
    scenario_from(args, file, &origin)
}

fn scenario_from(
    args: &RunArgs,
    mut file: ScenarioFile,
    origin: &str,
) -> anyhow::Result<Scenario<2>> {
    if let Some(rate_hz) = args.rate_hz {
        check_override("--rate-hz", "rate_hz", rate_hz, RATE_RANGE_HZ, "Hz")?;
        file.rate_hz = rate_hz;
    }
    if let Some(duration) = args.duration {
        check_override("--duration", "duration_s", duration, DURATION_RANGE_S, "s")?;
        file.duration_s = duration;
    }
    if let Some(seed) = args.seed {
        file.seed = seed;
    }
    let mut scenario = file.validate(origin).map_err(|e| name_the_flag(args, e))?;
    if let Some(arm) = &args.arm {
        crate::config::arm_file::apply_arm_file(&mut scenario, arm)
            .map_err(|e| anyhow::anyhow!("--arm {}: {e}", arm.display()))?;
    }
    Ok(scenario)
}

/// A file error about a field an override set names the flag too.
fn name_the_flag(args: &RunArgs, e: ConfigError) -> anyhow::Error {
    let flag = match e.field() {
        Some("duration_s") if args.duration.is_some() => Some("--duration"),
        Some("rate_hz") if args.rate_hz.is_some() => Some("--rate-hz"),
        _ => None,
    };
    match flag {
        Some(flag) => anyhow::anyhow!("{flag}: {e}"),
        None => e.into(),
    }
}

/// Flags that do nothing for the chosen plant are errors, not silently ignored.
fn check_flags(
    args: &RunArgs,
    file: &ScenarioFile,
    origin: &str,
    several: bool,
) -> anyhow::Result<()> {
    let real_time = args.real_time || args.plant == PlantChoice::Can;
    if args.rt_priority.is_some() && !real_time {
        anyhow::bail!(
            "--rt-priority applies only to a run in real time (--real-time, or --plant can); as fast as possible there are no deadlines to keep"
        );
    }
    if args.plant == PlantChoice::Sim {
        if args.iface.is_some() {
            anyhow::bail!(
                "--iface applies only to the real arm (--plant can); the simulated arm has no CAN interface"
            );
        }
        if args.overrun_storm_per_s.is_some() {
            anyhow::bail!(
                "--overrun-storm-per-s applies only to the real arm (--plant can); on the simulated arm a missed deadline is never a fault"
            );
        }
        // A [can] section is part of the file: a bad one is an error even on the sim.
        if let Some(can) = &file.can {
            can.validate::<2>().map_err(|e| {
                anyhow::anyhow!(
                    "{origin}: {e} (the [can] section is checked on the simulated arm too; fix it or remove it)"
                )
            })?;
        }
    } else {
        if several {
            anyhow::bail!(
                "--algo all runs one algorithm after another: on the real arm, run one at a time with --algo novel, gradient or ls"
            );
        }
        if args.real_time && args.plant == PlantChoice::Can {
            anyhow::bail!(
                "--real-time is how the real arm always runs; remove it with --plant can"
            );
        }
    }
    Ok(())
}

/// The input files of the run (the scenario, unless it is a built-in one).
fn inputs(args: &RunArgs) -> Vec<super::outputs::PlannedInput> {
    let mut inputs = Vec::new();
    if crate::scenario::paper::builtin(&args.scenario).is_none() {
        inputs.push(super::outputs::PlannedInput {
            path: PathBuf::from(&args.scenario),
            role: "the scenario file this run reads".into(),
        });
    }
    if let Some(arm) = &args.arm {
        inputs.push(super::outputs::PlannedInput {
            path: arm.clone(),
            role: "the arm file this run reads (--arm)".into(),
        });
    }
    inputs
}

/// The whole `adaptune run` command.
pub fn run_command(args: &RunArgs) -> anyhow::Result<()> {
    let (file, origin) = load_scenario_file(&args.scenario)?;
    let scenario = scenario_from(args, file.clone(), &origin)?;
    super::can_run::check_flags(args)?;
    let algorithms: Vec<Algorithm> = match args.algo {
        None => vec![scenario.algorithm],
        Some(AlgoChoice::Novel) => vec![Algorithm::Novel],
        Some(AlgoChoice::Gradient) => vec![Algorithm::Gradient],
        Some(AlgoChoice::Ls) => vec![Algorithm::Ls],
        Some(AlgoChoice::All) => Algorithm::ALL.to_vec(),
    };
    check_flags(args, &file, &origin, algorithms.len() > 1)?;
    crate::backend::set_default_fifo_priority(args.rt_priority);
    let wall = estimated_wall_s(args, &scenario) * algorithms.len() as f64;
    if wall > LONG_RUN_WARNING_S {
        eprintln!(
            "warning: {} at {} Hz is {} control periods per algorithm; that is about {} of wall time{} (Ctrl-C stops it cleanly and keeps what was written)",
            duration_text(scenario.duration_s),
            num(scenario.rate_hz),
            num(scenario.sample_count() as f64),
            duration_text(wall),
            if args.plant == PlantChoice::Can || args.real_time {
                " in real time"
            } else {
                " on this kind of machine"
            },
        );
    }
    let mut plan = Plan::new(
        args.csv.as_deref(),
        args.rrd.as_deref(),
        &algorithms,
        &args.scenario,
        &inputs(args),
    )?;
    let interrupt = Interrupt::install().context("cannot install the Ctrl-C handler")?;
    let result = run_all(args, &scenario, &algorithms, &mut plan, &interrupt);
    for note in plan.remove_unwritten() {
        eprintln!("{note}");
    }
    let (outcomes, recording_errors, csv_errors) = result?;
    if args.json {
        let json = super::table::report_json(&scenario, &outcomes);
        let json = super::can_run::json_with_plant(args, &scenario, &outcomes, json);
        println!("{json}");
    } else {
        print!("{}", super::format_report(&scenario, &outcomes));
        print!(
            "{}",
            super::can_run::plant_report(args, &scenario, &outcomes)
        );
    }
    // Past the first, each CSV failure is printed here; the first is the command's error.
    for e in csv_errors.iter().skip(1) {
        eprintln!("error: {e}");
    }
    if let Some(RunEnd::Interrupted { .. }) = outcomes.last().map(|o| &o.end) {
        if let Some(first) = csv_errors.first() {
            eprintln!("error: {first}");
        }
        let cause = interrupt.cause();
        let skipped: Vec<&str> = algorithms[outcomes.len()..]
            .iter()
            .map(|a| a.name())
            .collect();
        if !skipped.is_empty() {
            eprintln!("not run: {}", skipped.join(", "));
        }
        return Err(RunError::Interrupted(cause).into());
    }
    let faults: Vec<String> = outcomes.iter().filter_map(RunOutcome::fault_text).collect();
    if let Some(first) = faults.first() {
        let more = faults.len() - 1;
        if more > 0 {
            anyhow::bail!("{first} (and {more} more faulted; see the table)");
        }
        anyhow::bail!("{first}");
    }
    if let Some(first) = csv_errors.first() {
        anyhow::bail!("{first}");
    }
    match recording_errors.first() {
        None => Ok(()),
        Some(first) => Err(anyhow::anyhow!("{first}")),
    }
}

/// The outcomes, the recordings that failed, and the CSVs that could not be written whole.
type Runs = (
    Vec<RunOutcome>,
    Vec<crate::record::RecordError>,
    Vec<String>,
);

/// Runs each algorithm in turn; a fault ends only its own run, a stop request ends all.
fn run_all(
    args: &RunArgs,
    scenario: &Scenario<2>,
    algorithms: &[Algorithm],
    plan: &mut Plan,
    interrupt: &Interrupt,
) -> anyhow::Result<Runs> {
    let mut outcomes = Vec::new();
    let mut recording_errors = Vec::new();
    let mut csv_errors = Vec::new();
    for &algorithm in algorithms {
        let mut s = scenario.clone();
        s.algorithm = algorithm;
        let mut csv = match plan.path(Kind::Csv, algorithm) {
            Some(path) => {
                let file = crate::files::exclusive::create_locked(path)
                    .with_context(|| format!("cannot create the CSV file {}", path.display()))?;
                // A CSV holds no gains: its scenario goes beside it, for replay and compare,
                // before the first row, so a disk that fills during the run cannot leave
                // rows without it (removed again below if no row is written).
                let beside = beside_path(plan, algorithm, path);
                crate::files::atomic::write_atomic(
                    &beside,
                    super::outputs::beside_text(&s, path).as_bytes(),
                )
                .with_context(|| format!("cannot write {}", beside.display()))?;
                let twin = super::can_run::has_twin(args);
                let writer = CsvWriter::with_twin(BufWriter::new(file), s.arm.masses_kg, twin)
                    .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
                Some(CsvOut {
                    writer: Some(writer),
                    path: path.to_path_buf(),
                    rows: 0,
                    failed: None,
                })
            }
            None => None,
        };
        let record = record_options(args, plan, algorithm);
        let mut progress = Progress::new(algorithm.name(), s.duration_s);
        let mut last_t = 0.0;
        let sink = |sample: &Sample<2>| {
            if sample.k.is_multiple_of(1000) {
                progress.update(sample.t_s);
            }
            last_t = sample.t_s;
            // A CSV that cannot be written (a full disk) stops being written; the run goes
            // on, and what reached the file is kept below.
            if let Some(out) = csv.as_mut()
                && let Some(w) = out.writer.as_mut()
            {
                match w.write(sample) {
                    Ok(()) => out.rows += 1,
                    Err(e) => {
                        out.failed = Some(e);
                        out.writer = None;
                    }
                }
            }
            Ok::<(), OutputError>(())
        };
        let run = match args.plant {
            PlantChoice::Sim => {
                let pacing = if args.real_time {
                    Pacing::RealTime
                } else {
                    Pacing::AsFastAsPossible
                };
                run_sim_until(&s, pacing, record, interrupt, sink).map_err(anyhow::Error::from)
            }
            PlantChoice::Can | PlantChoice::VirtualCan => {
                super::can_run::run(args, &s, record, interrupt, sink)
            }
        };
        progress.finish();
        if let Ok((
            RunOutcome {
                end: RunEnd::Interrupted { cause },
                ..
            },
            _,
        )) = &run
        {
            let arm = if args.plant == PlantChoice::Sim {
                "the arm was stopped (zero torque)"
            } else {
                "the drives got a quick stop, then a disable"
            };
            eprintln!(
                "{algorithm}: stopped by {cause} at t = {} s, at a period boundary; {arm}",
                num(last_t)
            );
        }
        // Whatever happened, the CSV ends on a whole row and reaches the disk.
        if let Some(mut out) = csv {
            if let Some(w) = out.writer.take()
                && let Err(e) = w.finish()
            {
                out.failed = Some(e);
            }
            let path = out.path.clone();
            let mut rows = out.rows;
            if let Some(error) = out.failed.take() {
                // Cut back to the last whole row; those rows are the run's, and kept.
                let message = match crate::files::whole_rows::keep_whole_lines(&path) {
                    Ok(lines) => {
                        rows = lines.saturating_sub(1);
                        format!(
                            "kept the {rows} whole rows written before (t = 0 to {} s); the run went on, and its figures cover all of it",
                            num(rows.saturating_sub(1) as f64 * s.dt_secs())
                        )
                    }
                    Err(e) => {
                        rows = 0;
                        format!("and it could not be cut back to its last whole row: {e}")
                    }
                };
                csv_errors.push(format!(
                    "cannot write the CSV file {}: {error}; {message}",
                    path.display()
                ));
            }
            plan.wrote(Kind::Csv, algorithm, rows);
            if rows > 0 {
                let beside = beside_path(plan, algorithm, &path);
                plan.wrote(Kind::ScenarioBeside, algorithm, rows);
                eprintln!(
                    "wrote {} ({rows} rows, t = 0 to {} s) and its scenario {}",
                    path.display(),
                    num(rows.saturating_sub(1) as f64 * s.dt_secs()),
                    beside.display()
                );
            }
        }
        let (outcome, recording) = run?;
        match recording {
            Some(Ok(summary)) => {
                if let Some(path) = &summary.file {
                    plan.wrote(Kind::Rrd, algorithm, summary.samples_written);
                    if summary.samples_written > 0 {
                        eprintln!(
                            "wrote {} ({} samples, {} MB, finalized)",
                            path.display(),
                            summary.samples_written,
                            num(summary.file_bytes as f64 / 1e6)
                        );
                    }
                }
            }
            Some(Err(e)) => {
                // A recording that failed mid-run (a full disk) still holds what it wrote
                // before: it is kept, not removed as an empty output.
                let partial = plan
                    .path(Kind::Rrd, algorithm)
                    .and_then(|p| std::fs::metadata(p).ok())
                    .is_some_and(|m| m.len() > 0);
                if partial {
                    plan.wrote(Kind::Rrd, algorithm, 1);
                }
                recording_errors.push(e);
            }
            None => {}
        }
        // A fault is in the report and in the command's error at the end.
        let interrupted = matches!(outcome.end, RunEnd::Interrupted { .. });
        outcomes.push(outcome);
        if interrupted {
            break;
        }
    }
    Ok((outcomes, recording_errors, csv_errors))
}

/// Where the scenario beside a CSV goes.
fn beside_path(plan: &Plan, algorithm: Algorithm, csv: &std::path::Path) -> std::path::PathBuf {
    plan.path(Kind::ScenarioBeside, algorithm)
        .map(|p| p.to_path_buf())
        .unwrap_or_else(|| crate::recorded::scenario_beside(csv))
}

/// A run's CSV while it is written: `writer` is gone once a write failed (`failed`).
struct CsvOut {
    writer: Option<CsvWriter<BufWriter<File>, 2>>,
    path: std::path::PathBuf,
    rows: u64,
    failed: Option<std::io::Error>,
}

/// The recorder options of one algorithm's run, if `--rrd` or `--rerun-connect` asked.
fn record_options(args: &RunArgs, plan: &Plan, algorithm: Algorithm) -> Option<RecordOptions> {
    if args.rrd.is_none() && args.rerun_connect.is_none() {
        return None;
    }
    Some(RecordOptions {
        file: plan.path(Kind::Rrd, algorithm).map(|p| p.to_path_buf()),
        live_url: args.rerun_connect.clone(),
        ..RecordOptions::default()
    })
}
