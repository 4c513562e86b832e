//! The backend thread driven through its public handle (SPEC §7 stepping, issue 3):
//! stepped and fast runs, gain changes mid-run, bad gains, e-stop, pause/resume/reset,
//! failing plants, slow consumers, shutdown, and real-time pacing.

mod common;

use adaptune::backend::{
    Backend, BackendConfig, BackendError, BackendHandle, Command, Event, FaultCause, ManualClock,
    RunState, SubscribeOptions, TelemetryBlock,
};
use adaptune::control::{Gain, GainId};
use adaptune::plant::SimPlant;
use common::*;
use crossbeam_channel::Receiver;
use std::sync::Arc;
use std::time::Duration;

#[test]
fn stepped_run_is_complete_ordered_and_matches_the_core_simulation() {
    let s = scenario_1khz();
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(1234)).unwrap();
    backend.send(Command::Stop).unwrap();
    let events = sync(&backend, 1);
    assert!(events.iter().any(|e| matches!(
        e,
        Event::StateChanged {
            to: RunState::Stopped,
            ..
        }
    )));
    let got = drain(&rx);
    assert_eq!(got.len(), 1234, "every period arrives once");
    for (i, s) in got.iter().enumerate() {
        assert_eq!(s.k, i as u64, "in order, none missing");
    }
    let want = direct(&s, 1234);
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g.q_rad, w.q_rad, "sample {}", g.k);
        assert_eq!(g.tau_nm, w.tau_nm, "sample {}", g.k);
        assert_eq!(g.theta_hat_kg, w.theta_hat_kg, "sample {}", g.k);
        assert_eq!(g.cond_w, w.cond_w, "sample {}", g.k);
    }
}

#[test]
fn stepped_and_fast_runs_give_bit_identical_telemetry() {
    let mut s = scenario_1khz();
    s.duration_s = 3.0;
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(3000)).unwrap();
    sync(&backend, 1);
    let stepped_samples = drain(&rx);
    let mut fast = Vec::new();
    adaptune::run::run_scenario(&s, |x| {
        fast.push(*x);
        Ok(())
    })
    .unwrap();
    assert_eq!(stepped_samples.len(), 3000);
    assert_eq!(stepped_samples, fast);
}

#[test]
fn a_gain_change_takes_effect_at_the_reported_sample_bumplessly() {
    let s = scenario_1khz();
    let reference = direct(&s, 800);
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(500)).unwrap();
    backend
        .send(Command::SetGains(vec![(GainId::from(Gain::Kr2), 8.0)]))
        .unwrap();
    backend.send(Command::Step(300)).unwrap();
    let events = sync(&backend, 1);
    let applied = events.iter().find_map(|e| match e {
        Event::GainsApplied { k, changes, .. } => Some((*k, changes.clone())),
        _ => None,
    });
    let (k, changes) = applied.expect("a GainsApplied event");
    assert_eq!(k, 500, "the change takes effect at the next period");
    assert_eq!(changes.len(), 1);
    assert_eq!(
        (changes[0].id, changes[0].old, changes[0].new),
        (GainId::from(Gain::Kr2), 5.0, 8.0)
    );
    let got = drain(&rx);
    assert_eq!(got.len(), 800);
    for i in 0..500 {
        assert_eq!(
            got[i].tau_nm, reference[i].tau_nm,
            "before the change, sample {i}"
        );
    }
    assert_ne!(
        got[500].tau_nm, reference[500].tau_nm,
        "the torque differs from sample k on"
    );
    // The estimate used at sample k was integrated before the change: no jump.
    assert_eq!(got[500].theta_hat_kg, reference[500].theta_hat_kg);
    let typical_step = (got[499].theta_hat_kg - got[498].theta_hat_kg).norm();
    let step_at_change = (got[501].theta_hat_kg - got[500].theta_hat_kg).norm();
    assert!(
        step_at_change <= 3.0 * typical_step + 1e-9,
        "Θ̂ moved {step_at_change} across the change, {typical_step} per step before"
    );
}

#[test]
fn invalid_gains_are_rejected_by_name_and_the_run_goes_on_unchanged() {
    let s = scenario_1khz();
    let reference = direct(&s, 400);
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(200)).unwrap();
    backend
        .send(Command::SetGains(vec![(GainId::from(Gain::Kr2), f64::NAN)]))
        .unwrap();
    backend
        .send(Command::SetGains(vec![
            (GainId::from(Gain::Kr2), 9.0),
            (GainId::from(Gain::Kappa), -0.5),
        ]))
        .unwrap();
    backend.send(Command::Step(200)).unwrap();
    let events = sync(&backend, 1);
    let rejected: Vec<GainId> = events
        .iter()
        .filter_map(|e| match e {
            Event::GainsRejected { id, .. } => Some(*id),
            _ => None,
        })
        .collect();
    assert_eq!(rejected, [Gain::Kr2.into(), Gain::Kappa.into()]);
    assert!(
        !events
            .iter()
            .any(|e| matches!(e, Event::GainsApplied { .. })),
        "nothing applied, not even Kr2 = 9"
    );
    assert_eq!(drain(&rx), reference, "the old gains stayed in force");
}

#[test]
fn estop_gives_zero_torque_and_a_fault_within_one_period_then_clears_and_restarts() {
    let s = scenario_1khz();
    let probe = ProbePlant::new(&s);
    let log = probe.log.clone();
    let (backend, rx) = stepped(&s, probe);
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(100)).unwrap();
    backend.send(Command::EStop).unwrap();
    backend.send(Command::Step(50)).unwrap();
    let events = sync(&backend, 1);
    assert!(
        events.iter().any(|e| matches!(
            e,
            Event::Fault {
                k: 100,
                cause: FaultCause::EStop
            }
        )),
        "{events:?}"
    );
    assert!(events.iter().any(|e| matches!(
        e,
        Event::StateChanged {
            to: RunState::Faulted,
            ..
        }
    )));
    {
        let log = log.lock().unwrap();
        assert!(log.halts >= 1, "zero torque was commanded");
        assert_eq!(log.writes.len(), 100, "no torque written after the e-stop");
        assert_eq!(log.writes_at_last_halt, 100);
    }
    assert_eq!(drain(&rx).len(), 100);
    backend.send(Command::Start).unwrap();
    let events = sync(&backend, 2);
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::Refused { command, .. } if command == "start"))
    );
    backend.send(Command::ClearFault).unwrap();
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(10)).unwrap();
    let events = sync(&backend, 3);
    assert!(events.iter().any(|e| matches!(e, Event::FaultCleared)));
    let again = drain(&rx);
    assert_eq!(again.len(), 10, "running again after the clear");
    assert_eq!(again[0].k, 0, "a fresh run after a stop");
}

#[test]
fn pause_and_resume_keep_every_state_and_reset_restores_the_initial_estimates() {
    let s = scenario_1khz();
    let reference = direct(&s, 300);
    let (backend, rx) = stepped(&s, SimPlant::from_scenario(&s));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(120)).unwrap();
    backend.send(Command::Pause).unwrap();
    backend.send(Command::Step(40)).unwrap();
    backend.send(Command::Resume).unwrap();
    backend.send(Command::Step(180)).unwrap();
    sync(&backend, 1);
    assert_eq!(drain(&rx), reference, "a pause changes nothing in the run");
    backend.send(Command::Reset).unwrap();
    backend.send(Command::Step(5)).unwrap();
    let events = sync(&backend, 2);
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::Reset { epoch: 1, .. }))
    );
    let after = drain(&rx);
    assert_eq!(after[0].k, 0);
    assert_eq!(after[0].theta_hat_kg, s.initial.theta_hat_kg);
    assert_eq!(
        after,
        reference[..5].to_vec(),
        "the run restarts from its initial state"
    );
}

#[test]
fn a_plant_returning_nan_faults_with_the_cause_and_zero_torque() {
    let s = scenario_1khz();
    let probe = ProbePlant::new(&s).failing(50, Failure::NanRead);
    let log = probe.log.clone();
    let (backend, rx) = stepped(&s, probe);
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(100)).unwrap();
    let events = sync(&backend, 1);
    let cause = events.iter().find_map(|e| match e {
        Event::Fault { k, cause } => Some((*k, cause.clone())),
        _ => None,
    });
    assert!(
        matches!(cause, Some((50, FaultCause::NonFinite(_)))),
        "{cause:?}"
    );
    let got = drain(&rx);
    assert_eq!(got.len(), 50);
    assert!(
        got.iter().all(|x| x.tau_nm.iter().all(|t| t.is_finite())),
        "no NaN reached the telemetry"
    );
    let log = log.lock().unwrap();
    assert_eq!(log.writes.len(), 50);
    assert!(log.halts >= 1);
}

#[test]
fn a_plant_error_faults_with_its_message() {
    let s = scenario_1khz();
    let (backend, _rx) = stepped(&s, ProbePlant::new(&s).failing(10, Failure::ReadError));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(20)).unwrap();
    let events = sync(&backend, 1);
    assert!(
        events.iter().any(|e| matches!(e, Event::Fault { k: 10, cause: FaultCause::Plant(m) } if m.contains("bus silent"))),
        "{events:?}"
    );
}

#[test]
fn a_joint_beyond_its_limit_faults_naming_the_joint() {
    let mut s = scenario_1khz();
    s.limits.q_max_rad[0] = 0.02; // the SR demand starts at 2.55 degrees on joint 0
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(5)).unwrap();
    let events = sync(&backend, 1);
    let fault = events.iter().find_map(|e| match e {
        Event::Fault {
            cause: FaultCause::LimitHit(m),
            ..
        } => Some(m.clone()),
        _ => None,
    });
    let fault = fault.expect("a limit fault");
    assert!(fault.contains("joint 1 position"), "{fault}");
}

#[test]
fn a_panic_in_the_thread_is_caught_and_reported_at_the_handle() {
    let s = scenario_1khz();
    let (mut backend, _rx) = stepped(&s, ProbePlant::new(&s).failing(3, Failure::Panic));
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(10)).unwrap();
    let crashed = backend.events().iter().find_map(|e| match e {
        Event::Crashed { message } => Some(message),
        _ => None,
    });
    assert!(crashed.is_some_and(|m| m.contains("on purpose")));
    assert!(
        matches!(backend.shutdown(), Err(BackendError::Panicked(m)) if m.contains("on purpose"))
    );
}

/// A started real-time backend on a manual clock where every 1 ms period takes 2.5 ms,
/// on a plant whose deadlines matter (a real arm's) or not (a simulated arm's).
fn slow_backend(deadlines_matter: bool) -> (BackendHandle<2>, Receiver<TelemetryBlock<2>>) {
    let s = scenario_1khz();
    let clock = Arc::new(ManualClock::default());
    let mut probe = ProbePlant::new(&s).failing(0, Failure::SlowWrite(Duration::from_micros(2500)));
    probe.clock = Some(clock.clone());
    probe.deadlines_matter = deadlines_matter;
    let config = BackendConfig::new(s).with_clock(clock);
    let backend = Backend::spawn(config, probe).expect("spawn");
    let rx = backend
        .subscribe(SubscribeOptions {
            name: "t".into(),
            capacity_blocks: 10_000,
            lossless: false,
        })
        .expect("subscribe");
    backend.send(Command::Start).expect("start");
    (backend, rx)
}

#[test]
fn an_overrun_storm_on_an_injected_clock_faults_and_is_counted() {
    let (backend, rx) = slow_backend(true);
    let fault = backend.events().iter().find_map(|e| match e {
        Event::Fault {
            cause: FaultCause::OverrunStorm { overruns_in_last_s },
            ..
        } => Some(overruns_in_last_s),
        _ => None,
    });
    let overruns = fault.expect("an overrun-storm fault");
    // Every 1 ms period took 2.5 ms: each one overran, and a second holds about 400.
    assert!(
        (300..=500).contains(&overruns),
        "{overruns} overruns in the window"
    );
    let blocks: Vec<_> = rx.try_iter().collect();
    let stats = blocks.last().expect("telemetry").loop_stats;
    // The last block left up to one block (10 periods) before the window closed.
    assert!(
        stats.overruns_total + 10 >= overruns,
        "{} overruns in telemetry, {overruns} in the window",
        stats.overruns_total
    );
}

#[test]
fn fast_pacing_with_a_lossless_stream_loses_nothing() {
    let mut s = scenario_1khz();
    s.duration_s = 20.0;
    let mut n = 0u64;
    let out = adaptune::run::run_scenario(&s, |x| {
        assert_eq!(x.k, n);
        n += 1;
        Ok(())
    })
    .unwrap();
    assert_eq!(n, 20_000);
    assert_eq!(out.metrics.samples, 20_000);
}

#[test]
fn an_extra_event_stream_sees_the_same_events() {
    let s = scenario_1khz();
    let (backend, _rx) = stepped(&s, SimPlant::from_scenario(&s));
    let extra = backend.subscribe_events(64).unwrap();
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(10)).unwrap();
    backend
        .send(Command::SetGains(vec![(GainId::from(Gain::Omega1), 50.0)]))
        .unwrap();
    let main = sync(&backend, 1);
    let extra: Vec<Event<2>> = extra
        .try_iter()
        .take_while(|e| !matches!(e, Event::Pong(_)))
        .collect();
    // The extra stream starts at its subscription, after the Ready event.
    assert!(matches!(main[0], Event::Ready { .. }));
    assert_eq!(extra, main[1..].to_vec());
    assert!(
        extra
            .iter()
            .any(|e| matches!(e, Event::GainsApplied { k: 10, .. }))
    );
}

#[test]
fn no_torque_beyond_the_limit_is_ever_commanded_and_clamping_is_flagged() {
    let mut s = scenario_1khz();
    s.limits.tau_max_nm = [6.0, 3.0];
    let probe = ProbePlant::new(&s);
    let log = probe.log.clone();
    let (backend, rx) = stepped(&s, probe);
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(2000)).unwrap();
    sync(&backend, 1);
    let got = drain(&rx);
    assert!(!got.is_empty());
    for x in &got {
        assert!(
            x.tau_nm[0].abs() <= 6.0 && x.tau_nm[1].abs() <= 3.0,
            "sample {}: {}",
            x.k,
            x.tau_nm
        );
    }
    let saturated = got
        .iter()
        .filter(|x| x.flags & adaptune::sample::flags::SATURATED != 0)
        .count();
    assert!(saturated > 0, "the clamp was hit and flagged");
    let log = log.lock().unwrap();
    assert!(
        log.writes
            .iter()
            .all(|t| t[0].abs() <= 6.0 && t[1].abs() <= 3.0),
        "the plant never saw more"
    );
}

/// Runs the probe in real-time pacing on a manual clock until it has seen `writes` writes;
/// returns the clock time of each write (the start of its period) and the events.
fn run_on_manual_clock(
    probe: ProbePlant,
    clock: Arc<ManualClock>,
    writes: usize,
) -> (Vec<Duration>, Vec<Event<2>>) {
    let s = scenario_1khz();
    let log = probe.log.clone();
    let config = BackendConfig::new(s).with_clock(clock);
    let mut backend = Backend::spawn(config, probe).expect("spawn");
    backend.send(Command::Start).expect("start");
    let started = std::time::Instant::now();
    while log.lock().expect("log").writes.len() < writes {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the loop stopped"
        );
        std::thread::yield_now();
    }
    backend.send(Command::Stop).expect("stop");
    let events = sync(&backend, 1);
    backend.shutdown().expect("shutdown");
    let times = log.lock().expect("log").write_times.clone();
    (times, events)
}

#[test]
fn a_stall_is_caught_up_on_a_real_arm_and_lets_a_simulated_arm_slip() {
    // Period 100 takes 3 ms instead of 1 ms. A real arm's drives keep their own clock, so
    // the loop catches up on the grid: period k starts at k ms again. A simulated arm has
    // no clock of its own: its time slips behind the wall clock instead of bursting.
    for (deadlines_matter, slip_ms) in [(true, 0), (false, 2)] {
        let s = scenario_1khz();
        let clock = Arc::new(ManualClock::default());
        let mut probe =
            ProbePlant::new(&s).failing(100, Failure::StallOnce(Duration::from_millis(3)));
        probe.clock = Some(clock.clone());
        probe.deadlines_matter = deadlines_matter;
        let (times, events) = run_on_manual_clock(probe, clock, 300);
        let start = times[0];
        for k in [50, 99] {
            assert_eq!(
                times[k] - start,
                Duration::from_millis(k as u64),
                "period {k}"
            );
        }
        for k in [150, 250] {
            assert_eq!(
                times[k] - start,
                Duration::from_millis(k as u64 + slip_ms),
                "deadlines matter: {deadlines_matter}; period {k}"
            );
        }
        assert!(
            !events.iter().any(|e| matches!(e, Event::Fault { .. })),
            "{events:?}"
        );
    }
}

#[test]
fn a_simulated_arm_slower_than_real_time_never_faults_and_reports_its_rate() {
    // Every 1 ms period takes 2.5 ms: on a real arm that is an overrun storm (the test
    // above), on a simulated one the run goes on at 400 Hz of wall time.
    let (mut backend, rx) = slow_backend(false);
    // 3000 samples: 3 s simulated, 7.5 s of the manual wall clock.
    let mut samples = 0;
    let mut stats = None;
    while samples < 3000 {
        let block = rx.recv_timeout(Duration::from_secs(30)).expect("telemetry");
        samples += block.len;
        stats = Some(block.loop_stats);
    }
    backend.send(Command::Stop).unwrap();
    let events = sync(&backend, 1);
    backend.shutdown().unwrap();
    assert!(
        !events.iter().any(|e| matches!(e, Event::Fault { .. })),
        "{events:?}"
    );
    let stats = stats.expect("loop statistics");
    assert!(
        (stats.rate_hz - 400.0).abs() < 10.0,
        "{} Hz of wall time, 40% of real time",
        stats.rate_hz
    );
    assert!(
        stats.overruns_total >= 2000,
        "{} overruns counted",
        stats.overruns_total
    );
}

#[test]
fn a_new_scenario_s_torque_limits_hold_from_its_first_period() {
    let s = scenario_1khz();
    let probe = ProbePlant::new(&s);
    let log = probe.log.clone();
    let (backend, rx) = stepped(&s, probe);
    backend.send(Command::Start).unwrap();
    backend.send(Command::Step(3000)).unwrap();
    sync(&backend, 1);
    let before = log.lock().unwrap().writes.len();
    let peak_before = log
        .lock()
        .unwrap()
        .writes
        .iter()
        .map(|t| t[0].abs())
        .fold(0.0, f64::max);
    assert!(
        peak_before > 6.0,
        "the old limits let {peak_before} N·m through"
    );
    let mut lower = s.clone();
    lower.limits.tau_max_nm = [6.0, 3.0];
    backend.send(Command::SetScenario(Box::new(lower))).unwrap();
    backend.send(Command::Step(3000)).unwrap();
    sync(&backend, 2);
    let log = log.lock().unwrap();
    let after = &log.writes[before..];
    assert_eq!(after.len(), 3000);
    for (i, t) in after.iter().enumerate() {
        assert!(
            t[0].abs() <= 6.0 && t[1].abs() <= 3.0,
            "write {i} after the change: {t}"
        );
    }
    let got = drain(&rx);
    let clamped = got[before..]
        .iter()
        .filter(|x| x.flags & adaptune::sample::flags::SATURATED != 0)
        .count();
    assert!(clamped > 0, "the new clamp acted and was flagged");
}
