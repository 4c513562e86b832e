//! One algorithm's run of a scenario, to its end, a fault or a stop request (a signal): on
//! the direct engine (the simulated arm, nothing recorded) or through the backend thread
//! (recorded, or a real arm), with its metrics and how it ended.
//!
//! A stop request ends the run at a period boundary: the direct engine simply stops; the
//! backend gets `Stop`, which sends its last block, halts the plant (a CAN arm's drives
//! get a quick stop) and deactivates it (the drives are disabled), and the recorder then
//! finalizes its file with the footer.

use super::error::{OutputError, RunError};
use super::interrupt::Interrupt;
use super::outcome::{RunEnd, RunOutcome};
use crate::backend::{
    Backend, BackendConfig, Command, EndAction, Event, Pacing, RunState, SubscribeOptions,
    TelemetryBlock,
};
use crate::engine::{Outcome, run_direct};
use crate::metrics::MetricsAccumulator;
use crate::plant::{Plant, SimPlant};
use crate::record::{
    LiveState, RecordError, RecordOptions, RecordSummary, RecorderHandle, SessionInfo,
};
use crate::sample::Sample;
use crate::scenario::Scenario;
use std::ops::ControlFlow;
use std::time::Duration;

/// What a run hands each sample to: a CSV writer, a buffer, a cancel check. An error ends
/// the run with [`RunError::Output`].
pub type SinkResult = Result<(), OutputError>;

/// The recording's outcome beside a run's: `None` when nothing was recorded; a failed
/// recording does not fail the run.
pub type Recording = Option<Result<RecordSummary, RecordError>>;

/// Runs a scenario to its end on the simulated arm with the direct engine (in this
/// thread, as fast as possible), handing every sample to `sink`, and returns its metrics.
/// The samples are bit for bit the backend's. A fault is an error.
pub fn run_scenario<const N: usize>(
    scenario: &Scenario<N>,
    sink: impl FnMut(&Sample<N>) -> SinkResult,
) -> Result<RunOutcome, RunError> {
    run_scenario_until(scenario, &Interrupt::never(), sink)?.fault_as_error(None)
}

/// [`run_scenario`] that ends early, at a period boundary, once `stop` is requested; a
/// fault is returned as [`RunEnd::Fault`] with the metrics of the samples before it.
pub fn run_scenario_until<const N: usize>(
    scenario: &Scenario<N>,
    stop: &Interrupt,
    mut sink: impl FnMut(&Sample<N>) -> SinkResult,
) -> Result<RunOutcome, RunError> {
    let mut acc = MetricsAccumulator::for_scenario(scenario);
    let mut failed = None;
    let run = run_direct(scenario, |sample| {
        acc.push(sample);
        if let Err(e) = sink(sample) {
            failed = Some(e);
            return ControlFlow::Break(());
        }
        if stop.requested() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    })?;
    if let Some(e) = failed {
        return Err(e.into());
    }
    let end = match run.outcome {
        Outcome::Complete => RunEnd::Complete,
        Outcome::Stopped => RunEnd::Interrupted {
            cause: stop.cause(),
        },
        Outcome::Fault { k, cause } => RunEnd::Fault {
            k,
            t_s: k as f64 / scenario.rate_hz,
            cause,
        },
    };
    Ok(RunOutcome {
        algorithm: scenario.algorithm,
        metrics: acc.finish(),
        warnings: run.warnings,
        end,
    })
}

/// [`run_scenario`], also recorded to Rerun when `record` is given (then through the
/// backend thread, which the recorder listens to). The recording is finalized before this
/// returns, whether the run ended, faulted or failed; its outcome is the second value (a
/// failed recording does not fail the run).
pub fn run_scenario_recorded<const N: usize>(
    scenario: &Scenario<N>,
    record: Option<RecordOptions>,
    sink: impl FnMut(&Sample<N>) -> SinkResult,
) -> Result<(RunOutcome, Recording), RunError> {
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

/// A scenario on the simulated arm with `pacing`, recorded when `record` is given, until
/// its end, a fault or `stop`: the direct engine when nothing is recorded as fast as
/// possible (the samples are bit for bit the backend's), else the backend thread.
pub fn run_sim_until<const N: usize>(
    scenario: &Scenario<N>,
    pacing: Pacing,
    record: Option<RecordOptions>,
    stop: &Interrupt,
    sink: impl FnMut(&Sample<N>) -> SinkResult,
) -> Result<(RunOutcome, Recording), RunError> {
    if record.is_none() && pacing == Pacing::AsFastAsPossible {
        return run_scenario_until(scenario, stop, sink).map(|o| (o, None));
    }
    let config = BackendConfig::new(scenario.clone())
        .with_pacing(pacing)
        .with_end_action(EndAction::Stop);
    let plant = SimPlant::from_scenario(scenario);
    run_with_config_until(config, plant, record, stop, sink)
}

/// Runs a scenario to its end on any plant through the backend thread, with the given
/// pacing (real time for a real arm), recorded when `record` is given.
pub fn run_on_plant<P: Plant<N> + 'static, const N: usize>(
    scenario: &Scenario<N>,
    plant: P,
    pacing: Pacing,
    record: Option<RecordOptions>,
    sink: impl FnMut(&Sample<N>) -> SinkResult,
) -> Result<(RunOutcome, Recording), RunError> {
    let config = BackendConfig::new(scenario.clone())
        .with_pacing(pacing)
        .with_end_action(EndAction::Stop);
    run_with_config(config, plant, record, sink)
}

/// [`run_on_plant`] with a backend configuration of the caller's. A fault is an error,
/// which names the recording that holds the run up to it.
pub fn run_with_config<P: Plant<N> + 'static, const N: usize>(
    config: BackendConfig<N>,
    plant: P,
    record: Option<RecordOptions>,
    sink: impl FnMut(&Sample<N>) -> SinkResult,
) -> Result<(RunOutcome, Recording), RunError> {
    let (outcome, recording) =
        run_with_config_until(config, plant, record, &Interrupt::never(), sink)?;
    let file = match &recording {
        Some(Ok(RecordSummary {
            file: Some(path), ..
        })) => Some(path.clone()),
        _ => None,
    };
    Ok((outcome.fault_as_error(file)?, recording))
}

/// How often the loop below looks at the stop request while no telemetry arrives.
const STOP_POLL: Duration = Duration::from_millis(20);

/// [`run_with_config`] that stops cleanly once `stop` is requested (see the module doc);
/// a fault is returned as [`RunEnd::Fault`].
pub fn run_with_config_until<P: Plant<N> + 'static, const N: usize>(
    config: BackendConfig<N>,
    plant: P,
    record: Option<RecordOptions>,
    stop: &Interrupt,
    mut sink: impl FnMut(&Sample<N>) -> SinkResult,
) -> Result<(RunOutcome, Recording), RunError> {
    let scenario = &config.scenario.clone();
    let real_time = config.pacing == Pacing::RealTime;
    // Validate first, so bad gains are reported as such rather than as a refused spawn.
    let (_, warnings) = scenario.controller()?;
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
    if real_time {
        // Said as the run starts (t = 0 is now), so a long real-time run is not silent.
        eprintln!(
            "{}: running in real time for {} s; Ctrl-C or SIGTERM stops it at a period boundary",
            scenario.algorithm,
            crate::numfmt::num(scenario.duration_s)
        );
    }
    backend.send(Command::Start)?;
    let mut acc = MetricsAccumulator::for_scenario(scenario);
    let mut take = |block: &TelemetryBlock<N>| -> SinkResult {
        for sample in block.samples() {
            acc.push(sample);
            sink(sample)?;
        }
        Ok(())
    };
    let mut stopping = false;
    let ended: Result<RunEnd, RunError> = loop {
        if stop.requested() && !stopping {
            // Stop at the next period boundary: the backend sends its last block, halts
            // and deactivates the plant, and reports the state change.
            stopping = true;
            backend.send(Command::Stop)?;
        }
        crossbeam_channel::select! {
            recv(telemetry) -> block => match block {
                Ok(block) => take(&block)?,
                Err(_) => break Err(RunError::Disconnected("closed the telemetry stream")),
            },
            recv(backend.events()) -> event => match event {
                Ok(Event::RunComplete { .. }) => break Ok(RunEnd::Complete),
                Ok(Event::Fault { k, cause }) => break Ok(RunEnd::Fault {
                    k,
                    t_s: k as f64 / scenario.rate_hz,
                    cause,
                }),
                Ok(Event::StateChanged { to: RunState::Stopped, .. }) if stopping => {
                    break Ok(RunEnd::Interrupted { cause: stop.cause() })
                }
                Ok(Event::Crashed { message }) => break Err(RunError::Crashed { message }),
                // A stop that arrives as the run ends is refused; the end event follows.
                Ok(Event::Refused { command, .. }) if stopping && command == "stop" => {}
                // The scheduling tweaks are best effort: the run goes on without them.
                Ok(Event::Refused { command, reason }) if command == crate::backend::THREAD_TUNING => {
                    eprintln!("warning: {reason}");
                }
                Ok(Event::Refused { command, reason }) => {
                    break Err(RunError::Refused { command, reason })
                }
                Ok(_) => {}
                Err(_) => break Err(RunError::Disconnected("stopped unexpectedly")),
            },
            default(STOP_POLL) => {}
        }
    };
    // Every block was sent before the terminal event: drain what is left.
    while let Ok(block) = telemetry.try_recv() {
        take(&block)?;
    }
    let shutdown = backend.shutdown();
    // The backend is gone: the recorder has every sample and finalizes.
    let recording = recorder.as_mut().map(RecorderHandle::stop);
    if let Some(Ok(summary)) = &recording
        && let Some(live) = &summary.live
    {
        report_live_end(live);
    }
    let end = ended?;
    shutdown?;
    Ok((
        RunOutcome {
            algorithm: scenario.algorithm,
            metrics: acc.finish(),
            warnings,
            end,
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
