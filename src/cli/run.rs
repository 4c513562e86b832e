//! `adaptune run`: load a scenario, apply overrides, run each algorithm, report.

use super::progress::Progress;
use super::{AlgoChoice, PlantChoice, RunArgs};
use crate::backend::{
    Backend, BackendConfig, Command, EndAction, Event, Pacing, SubscribeOptions, TelemetryBlock,
};
use crate::config::{ConfigError, load_scenario_file};
use crate::control::{Algorithm, GainWarning};
use crate::engine::{Outcome, run_direct};
use crate::metrics::{Metrics, MetricsAccumulator};
use crate::plant::{Plant, SimPlant};
use crate::record::{
    CsvWriter, LiveState, RecordError, RecordOptions, RecordSummary, RecorderHandle, SessionInfo,
};
use crate::sample::Sample;
use crate::scenario::Scenario;
use anyhow::Context;
use serde::Serialize;
use std::fs::File;
use std::io::BufWriter;
use std::ops::ControlFlow;
use std::path::{Path, PathBuf};

/// One algorithm's run of a scenario.
#[derive(Debug, Clone, Serialize)]
pub struct RunOutcome {
    pub algorithm: Algorithm,
    pub metrics: Metrics,
    #[serde(serialize_with = "warnings_as_text")]
    pub warnings: Vec<GainWarning>,
}

fn warnings_as_text<S: serde::Serializer>(w: &[GainWarning], s: S) -> Result<S::Ok, S::Error> {
    s.collect_seq(w.iter().map(|w| w.to_string()))
}

/// Runs a scenario to its end on the simulated arm with the direct engine (in this
/// thread, as fast as possible), handing every sample to `sink`, and returns its metrics.
/// The samples are bit for bit the backend's.
pub fn run_scenario<const N: usize>(
    scenario: &Scenario<N>,
    mut sink: impl FnMut(&Sample<N>) -> anyhow::Result<()>,
) -> anyhow::Result<RunOutcome> {
    let mut acc = MetricsAccumulator::new(scenario.dt_secs(), scenario.arm.masses_kg);
    let mut failed = None;
    let run = run_direct(scenario, |sample| {
        acc.push(sample);
        match sink(sample) {
            Ok(()) => ControlFlow::Continue(()),
            Err(e) => {
                failed = Some(e);
                ControlFlow::Break(())
            }
        }
    })?;
    if let Some(e) = failed {
        return Err(e);
    }
    if let Outcome::Fault { k, cause } = run.outcome {
        anyhow::bail!("{} run faulted at sample {k}: {cause}", scenario.algorithm);
    }
    Ok(RunOutcome {
        algorithm: scenario.algorithm,
        metrics: acc.finish(),
        warnings: run.warnings,
    })
}

/// [`run_scenario`], also recorded to Rerun when `record` is given (then through the
/// backend thread, which the recorder listens to). The recording is finalized before this
/// returns, whether the run ended, faulted or failed; its outcome is the second value (a
/// failed recording does not fail the run).
pub fn run_scenario_recorded<const N: usize>(
    scenario: &Scenario<N>,
    record: Option<RecordOptions>,
    sink: impl FnMut(&Sample<N>) -> anyhow::Result<()>,
) -> anyhow::Result<(RunOutcome, Option<Result<RecordSummary, RecordError>>)> {
    match record {
        None => run_scenario(scenario, sink).map(|outcome| (outcome, None)),
        Some(record) => {
            let plant = SimPlant::from_scenario(scenario);
            run_on_plant(
                scenario,
                plant,
                Pacing::AsFastAsPossible,
                Some(record),
                sink,
            )
        }
    }
}

/// Runs a scenario to its end on any plant through the backend thread, with the given
/// pacing (real time for a real arm), recorded when `record` is given.
pub fn run_on_plant<P: Plant<N> + 'static, const N: usize>(
    scenario: &Scenario<N>,
    plant: P,
    pacing: Pacing,
    record: Option<RecordOptions>,
    sink: impl FnMut(&Sample<N>) -> anyhow::Result<()>,
) -> anyhow::Result<(RunOutcome, Option<Result<RecordSummary, RecordError>>)> {
    let config = BackendConfig::new(scenario.clone())
        .with_pacing(pacing)
        .with_end_action(EndAction::Stop);
    run_with_config(config, plant, record, sink)
}

/// [`run_on_plant`] with a backend configuration of the caller's.
pub fn run_with_config<P: Plant<N> + 'static, const N: usize>(
    config: BackendConfig<N>,
    plant: P,
    record: Option<RecordOptions>,
    mut sink: impl FnMut(&Sample<N>) -> anyhow::Result<()>,
) -> anyhow::Result<(RunOutcome, Option<Result<RecordSummary, RecordError>>)> {
    let scenario = &config.scenario.clone();
    // Validate first, so bad gains are reported as such rather than as a refused spawn.
    let warnings = scenario.gains.validate(scenario.rate_hz)?;
    let plant_text = plant.describe();
    let mut backend = Backend::spawn(config, plant)?;
    let mut recorder = match record {
        Some(options) => {
            let session = SessionInfo::from_scenario(scenario, &plant_text);
            let handle = RecorderHandle::attach(&backend, scenario.arm.geometry, session, options)?;
            report_live(&handle);
            Some(handle)
        }
        None => None,
    };
    let telemetry = backend.subscribe(SubscribeOptions {
        name: "headless".into(),
        capacity_blocks: 64,
        lossless: true,
    })?;
    backend.send(Command::Start)?;
    let mut acc = MetricsAccumulator::new(scenario.dt_secs(), scenario.arm.masses_kg);
    let mut take = |block: &TelemetryBlock<N>| -> anyhow::Result<()> {
        for sample in block.samples() {
            acc.push(sample);
            sink(sample)?;
        }
        Ok(())
    };
    let ended = loop {
        crossbeam_channel::select! {
            recv(telemetry) -> block => match block {
                Ok(block) => take(&block)?,
                Err(_) => break Err(anyhow::anyhow!("the backend closed the telemetry stream")),
            },
            recv(backend.events()) -> event => match event {
                Ok(Event::RunComplete { .. }) => break Ok(()),
                Ok(Event::Fault { k, cause }) => {
                    break Err(anyhow::anyhow!("{} run faulted at sample {k}: {cause}", scenario.algorithm))
                }
                Ok(Event::Crashed { message }) => break Err(anyhow::anyhow!("the backend crashed: {message}")),
                Ok(Event::Refused { command, reason }) => {
                    break Err(anyhow::anyhow!("the backend refused {command}: {reason}"))
                }
                Ok(_) => {}
                Err(_) => break Err(anyhow::anyhow!("the backend stopped unexpectedly")),
            },
        }
    };
    // Every block was sent before the terminal event: drain what is left.
    while let Ok(block) = telemetry.try_recv() {
        take(&block)?;
    }
    let shutdown = backend.shutdown();
    // The backend is gone: the recorder has every sample and finalizes.
    let recording = recorder.as_mut().map(RecorderHandle::stop);
    if let Err(e) = ended {
        return Err(match &recording {
            Some(Ok(summary)) => match &summary.file {
                Some(path) => e.context(format!(
                    "the recording up to the end is in {}",
                    path.display()
                )),
                None => e,
            },
            _ => e,
        });
    }
    shutdown?;
    Ok((
        RunOutcome {
            algorithm: scenario.algorithm,
            metrics: acc.finish(),
            warnings,
        },
        recording,
    ))
}

/// Says on stderr how the live stream went.
fn report_live_end(live: &crate::record::LiveStatus) {
    match &live.state {
        LiveState::NoViewer { .. } => {}
        _ if live.was_connected => eprintln!(
            "streamed live to {} ({} messages dropped)",
            live.url, live.messages_dropped
        ),
        LiveState::Disconnected { message } => eprintln!("live stream to {}: {message}", live.url),
        _ => eprintln!("the viewer at {} never accepted the stream", live.url),
    }
}

/// Says on stderr when the live viewer is missing (the run and the file go on).
fn report_live(handle: &RecorderHandle) {
    let status = handle.status();
    if let Some(live) = &status.live
        && let LiveState::NoViewer { message } = &live.state
    {
        let rest = if status.file.is_some() {
            "recording to file continues"
        } else {
            "the run continues without a live view (start one with `rerun`)"
        };
        eprintln!("{message}; {rest}");
    }
}

/// Loads the scenario named on the command line with its overrides applied.
pub fn scenario_for(args: &RunArgs) -> Result<Scenario<2>, ConfigError> {
    let (mut file, origin) = load_scenario_file(&args.scenario)?;
    if let Some(seed) = args.seed {
        file.seed = seed;
    }
    if let Some(rate_hz) = args.rate_hz {
        file.rate_hz = rate_hz;
    }
    if let Some(duration) = args.duration {
        file.duration_s = duration;
    }
    file.validate(&origin)
}

/// The output file for one algorithm: `base` itself, or `<stem>-<algo>.<ext>` when several
/// algorithms run.
fn per_algorithm_path(base: &Path, algo: Algorithm, several: bool, ext: &str) -> PathBuf {
    if !several {
        return base.to_path_buf();
    }
    let stem = base
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    base.with_file_name(format!("{stem}-{algo}.{ext}"))
}

/// The whole `adaptune run` command.
pub fn run_command(args: &RunArgs) -> anyhow::Result<()> {
    let scenario = scenario_for(args)?;
    super::can_run::check_flags(args)?;
    let algorithms: Vec<Algorithm> = match args.algo {
        None => vec![scenario.algorithm],
        Some(AlgoChoice::Novel) => vec![Algorithm::Novel],
        Some(AlgoChoice::Gradient) => vec![Algorithm::Gradient],
        Some(AlgoChoice::Ls) => vec![Algorithm::Ls],
        Some(AlgoChoice::All) => Algorithm::ALL.to_vec(),
    };
    if args.plant == PlantChoice::Can && algorithms.len() > 1 {
        anyhow::bail!(
            "--algo all runs one algorithm after another: on the real arm, run one at a time with --algo novel, gradient or ls"
        );
    }
    let mut outcomes = Vec::new();
    let mut recording_errors = Vec::new();
    for &algorithm in &algorithms {
        let mut s = scenario.clone();
        s.algorithm = algorithm;
        let mut csv = match &args.csv {
            Some(base) => {
                let path = per_algorithm_path(base, algorithm, algorithms.len() > 1, "csv");
                let file = File::create(&path)
                    .with_context(|| format!("cannot create the CSV file {}", path.display()))?;
                let twin = super::can_run::has_twin(args);
                let writer = CsvWriter::with_twin(BufWriter::new(file), s.arm.masses_kg, twin)?;
                Some((writer, path))
            }
            None => None,
        };
        let record = record_options(args, algorithm, algorithms.len() > 1);
        let mut progress = Progress::new(algorithm.name(), s.duration_s);
        let sink = |sample: &Sample<2>| {
            if sample.k.is_multiple_of(1000) {
                progress.update(sample.t_s);
            }
            if let Some((w, path)) = csv.as_mut() {
                w.write(sample)
                    .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
            }
            Ok(())
        };
        let outcome = match args.plant {
            PlantChoice::Sim => run_scenario_recorded(&s, record, sink),
            PlantChoice::Can | PlantChoice::VirtualCan => {
                super::can_run::run(args, &s, record, sink)
            }
        };
        progress.finish();
        let (outcome, recording) = outcome?;
        match recording {
            Some(Ok(summary)) => {
                if let Some(live) = &summary.live {
                    report_live_end(live);
                }
                if let Some(path) = &summary.file {
                    eprintln!(
                        "wrote {} ({} samples, {:.1} MB)",
                        path.display(),
                        summary.samples_written,
                        summary.file_bytes as f64 / 1e6
                    );
                }
            }
            Some(Err(e)) => recording_errors.push(e),
            None => {}
        }
        if let Some((w, path)) = csv {
            w.finish()
                .with_context(|| format!("cannot write the CSV file {}", path.display()))?;
            // A CSV holds no gains: its scenario goes beside it, for replay and compare.
            let beside = crate::recorded::scenario_beside(&path);
            std::fs::write(&beside, crate::config::scenario_to_toml(&s))
                .with_context(|| format!("cannot write {}", beside.display()))?;
            eprintln!(
                "wrote {} and its scenario {}",
                path.display(),
                beside.display()
            );
        }
        outcomes.push(outcome);
    }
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
    match recording_errors.first() {
        None => Ok(()),
        Some(first) => Err(anyhow::anyhow!("{first}")),
    }
}

/// The recorder options of one algorithm's run, if `--rrd` or `--rerun-connect` asked.
fn record_options(args: &RunArgs, algorithm: Algorithm, several: bool) -> Option<RecordOptions> {
    if args.rrd.is_none() && args.rerun_connect.is_none() {
        return None;
    }
    Some(RecordOptions {
        file: args
            .rrd
            .as_deref()
            .map(|base| per_algorithm_path(base, algorithm, several, "rrd")),
        live_url: args.rerun_connect.clone(),
        ..RecordOptions::default()
    })
}
