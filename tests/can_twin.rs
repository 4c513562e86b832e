//! The virtual CAN arm and the sim twin beside it, end to end through the backend (as
//! `adaptune run --plant virtual-can` runs them, as fast as the in-process drives answer):
//! matched drives give a small twin error; a mis-set torque constant or a flipped direction
//! on the drive side makes the twin part from the arm on that joint, and the check names
//! it; the estimates over the virtual CAN arm follow the simulated plant's to within the
//! encoder and current quantisation; the drives' live state reaches the event stream.

mod can_common;

use adaptune::backend::{
    Backend, BackendConfig, Command, EndAction, Event, Pacing, SubscribeOptions,
};
use adaptune::control::Algorithm;
use adaptune::engine::run_direct;
use adaptune::metrics::Metrics;
use adaptune::plant::can::pdo::Cia402State;
use adaptune::plant::can::settings::example_bert2;
use adaptune::plant::can::{CanSettings, DriveMismatch, DriveReport, VirtualCanArm};
use adaptune::run::run_with_config;
use adaptune::sample::{Sample, flags};
use adaptune::scenario::Scenario;
use adaptune::twin::{TwinSettings, check};
use std::ops::ControlFlow;
use std::time::Duration;

/// The CAN rig's scenario: Table 4's SR demand at 1 kHz for 10 s, no disturbance, the
/// paper's law and Table 2 gains.
fn scenario() -> Scenario<2> {
    can_common::scenario()
}

fn mismatch(joint: usize, scale: f64, flipped: bool) -> [DriveMismatch; 2] {
    let mut m = [DriveMismatch::default(); 2];
    m[joint].torque_scale = scale;
    m[joint].direction_flipped = flipped;
    m
}

/// Runs the scenario on the virtual CAN arm through the backend with the twin beside it
/// (1 s horizon, nominal masses), and returns its metrics and samples.
fn virtual_run(
    s: &Scenario<2>,
    settings: CanSettings<2>,
    mismatch: [DriveMismatch; 2],
) -> (Metrics, Vec<Sample<2>>) {
    let plant = VirtualCanArm::new(s, settings, mismatch);
    let mut config = BackendConfig::new(s.clone())
        .with_pacing(Pacing::AsFastAsPossible)
        .with_end_action(EndAction::Stop);
    config.twin = Some(TwinSettings::default());
    let mut samples = Vec::with_capacity(s.sample_count() as usize);
    let (outcome, _) = run_with_config(config, plant, None, |sample| {
        samples.push(*sample);
        Ok(())
    })
    .expect("the virtual CAN run completes");
    (outcome.metrics, samples)
}

fn settings() -> CanSettings<2> {
    can_common::settings()
}

fn twin_rms(m: &Metrics) -> [f64; 2] {
    let t = m
        .twin_rms_rad
        .as_ref()
        .expect("a twin ran beside the CAN plant");
    [t[0], t[1]]
}

fn named(m: &Metrics) -> Vec<usize> {
    check::findings::<2>(m, None)
        .iter()
        .map(|f| f.joint)
        .collect()
}

#[test]
fn matched_drives_give_a_small_twin_error_on_both_joints() {
    let s = scenario();
    let (m, samples) = virtual_run(&s, settings(), [DriveMismatch::default(); 2]);
    assert_eq!(samples.len() as u64, s.sample_count(), "every sample ran");
    assert!(
        samples.iter().all(|x| x.flags & flags::TWIN != 0),
        "every sample carries the twin's prediction"
    );
    // Each horizon starts on the measured state (fitted to the last 32 samples' positions):
    // within 0.03° at k = 1000, 2000, … and exactly as measured at k = 0.
    assert_eq!(
        samples[0].q_twin_rad, samples[0].q_rad,
        "the first horizon: as measured"
    );
    for x in samples.iter().filter(|x| x.k % 1000 == 0) {
        let gap = (x.q_twin_rad - x.q_rad).abs().max();
        assert!(
            gap < 5e-4,
            "horizon start at k = {}: q_twin − q = {gap:.2e} rad",
            x.k
        );
    }
    let twin = twin_rms(&m);
    eprintln!(
        "matched: twin RMS {:?} deg, tracking RMS {:?} deg",
        twin.map(f64::to_degrees),
        m.tracking_rms_rad
            .iter()
            .map(|x| x.to_degrees())
            .collect::<Vec<_>>()
    );
    for (j, t) in twin.iter().enumerate() {
        assert!(
            *t < 0.05f64.to_radians(),
            "joint {}: twin RMS {:.4}° with matched drives, expected < 0.05°",
            j + 1,
            t.to_degrees()
        );
    }
    assert_eq!(
        named(&m),
        Vec::<usize>::new(),
        "no joint is named: {:?}",
        check::findings::<2>(&m, None)
    );
}

#[test]
fn a_mis_set_torque_constant_on_the_elbow_is_named() {
    let s = scenario();
    let (clean, _) = virtual_run(&s, settings(), [DriveMismatch::default(); 2]);
    let (scaled, _) = virtual_run(&s, settings(), mismatch(1, 1.3, false));
    let (c, x) = (twin_rms(&clean), twin_rms(&scaled));
    eprintln!(
        "elbow torque × 1.3: twin RMS {:?} deg (matched {:?} deg)",
        x.map(f64::to_degrees),
        c.map(f64::to_degrees)
    );
    assert!(
        x[1] >= 5.0 * c[1],
        "joint 2's twin error {:.4}° is not ≥ 5 × the matched {:.4}°",
        x[1].to_degrees(),
        c[1].to_degrees()
    );
    let findings = check::findings::<2>(&scaled, None);
    assert_eq!(
        findings.first().map(|f| f.joint),
        Some(1),
        "joint 2 is named first: {findings:?}"
    );
    let text = &findings[0].message;
    assert!(
        text.starts_with("joint 2 (elbow): the model predicts the arm")
            && text.contains("° RMS off")
            && text.contains("check its torque constant, gear ratio and sign"),
        "{text}"
    );
}

#[test]
fn a_flipped_direction_is_named() {
    let s = scenario();
    for joint in [0, 1] {
        let (m, samples) = virtual_run(&s, settings(), mismatch(joint, 1.0, true));
        let findings = check::findings::<2>(&m, None);
        eprintln!(
            "joint {} flipped: twin RMS {:?} deg, tracking RMS {:?} deg, findings {:?}",
            joint + 1,
            twin_rms(&m).map(f64::to_degrees),
            m.tracking_rms_rad
                .iter()
                .map(|x| x.to_degrees())
                .collect::<Vec<_>>(),
            findings.iter().map(|f| &f.message).collect::<Vec<_>>()
        );
        // The controller still tracks (the master reads the flipped joint where it
        // expects it), so nothing but the twin shows the mistake.
        assert_eq!(samples.len() as u64, s.sample_count(), "the run completed");
        assert!(
            findings.iter().any(|f| f.joint == joint),
            "joint {} is named: {findings:?}",
            joint + 1
        );
    }
    // Which joint is flipped cannot be told apart: the arm is mirror-symmetric about the
    // vertical (q → −q with τ → −τ maps its dynamics onto themselves), so the shoulder
    // flipped is the elbow flipped seen in a mirror, and the twin sees the same figures.
    let (a, _) = virtual_run(&s, settings(), mismatch(0, 1.0, true));
    let (b, _) = virtual_run(&s, settings(), mismatch(1, 1.0, true));
    for j in 0..2 {
        let (x, y) = (twin_rms(&a)[j], twin_rms(&b)[j]);
        assert!((x - y).abs() <= 0.01 * x, "joint {}: {x} vs {y} rad", j + 1);
    }
    assert!(check::coupling_note(&check::findings::<2>(&a, None)).is_some());
}

/// The gradient law without the Kr1 term is smooth (no unit-vector switching), so its
/// traces can be compared sample by sample (SPEC §7); the CAN run differs from the pure
/// simulation only by what the CAN path quantises: encoder counts, the filtered-difference
/// velocity, and whole mA / per mille commands.
fn max_estimate_gap_kg(counts_per_rev: u32, velocity_cutoff_hz: f64) -> f64 {
    let mut s = scenario();
    s.algorithm = Algorithm::Gradient;
    // The pure run has the bus's one period of delay, so that only the quantisations
    // part the two.
    let mut delayed = s.clone();
    delayed.effects.drive.delay_periods = 1;
    let mut pure = Vec::new();
    run_direct(&delayed, |x| {
        pure.push(x.theta_hat_kg);
        ControlFlow::Continue(())
    })
    .expect("the simulated run");
    let mut file = example_bert2("mem");
    file.bus.velocity_cutoff_hz = velocity_cutoff_hz;
    for j in &mut file.joints {
        j.counts_per_rev = counts_per_rev;
    }
    let settings = file.validate::<2>().expect("settings");
    let (_, can) = virtual_run(&s, settings, [DriveMismatch::default(); 2]);
    assert_eq!(can.len(), pure.len());
    can.iter()
        .zip(&pure)
        .map(|(c, p)| (c.theta_hat_kg - p).abs().max())
        .fold(0.0, f64::max)
}

#[test]
fn the_estimates_over_the_virtual_can_arm_follow_the_simulated_plant() {
    let bench = max_estimate_gap_kg(2048, 100.0);
    let fine_encoder = max_estimate_gap_kg(1 << 20, 100.0);
    let fast_velocity = max_estimate_gap_kg(2048, 499.0);
    eprintln!(
        "max |m̂ CAN − m̂ sim| over 10 s: {bench:.5} kg (bench settings), {fine_encoder:.5} kg (2^20 counts/rev), {fast_velocity:.5} kg (q̇ filter at 499 Hz)"
    );
    // The bound (README, "Replay and the twin"): the gradient law's estimates over the
    // virtual CAN arm stay within 0.01 kg of the simulated plant's over the whole run
    // (measured 0.0071 kg).
    assert!(bench < 0.01, "the estimates part by {bench:.4} kg");
    // What parts them is not the quantisation: 512 times finer encoder counts change the
    // gap by under 10% (whole-mA commands are 4.8e-3 N·m at the joint, and finer ones
    // changed it by under 1% in the same experiment) ...
    assert!(
        (fine_encoder - bench).abs() < 0.1 * bench,
        "the encoder's quantisation moves the gap: {fine_encoder:.5} vs {bench:.5} kg"
    );
    // ... but the velocity estimate: the 100 Hz filtered backward difference lags the true
    // q̇ by about 2 ms; at 499 Hz the gap is less than 60% of it.
    assert!(
        fast_velocity < 0.6 * bench,
        "a faster q̇ filter does not narrow the gap: {fast_velocity:.5} vs {bench:.5} kg"
    );
}

/// Collects `Drives` events until the answer to `Ping(id)`.
fn drain(
    backend: &adaptune::backend::BackendHandle<2>,
    id: u64,
    reports: &mut Vec<DriveReport<2>>,
) {
    backend.send(Command::Ping(id)).expect("ping");
    loop {
        match backend.events().recv_timeout(Duration::from_secs(10)) {
            Ok(Event::Drives(r)) => reports.push(r),
            Ok(Event::Pong(p)) if p == id => break,
            Ok(_) => {}
            Err(e) => panic!("no event from the backend: {e}"),
        }
    }
}

#[test]
fn the_drives_live_state_comes_through_the_event_stream() {
    let s = scenario();
    let plant = VirtualCanArm::new(&s, settings(), [DriveMismatch::default(); 2]);
    let config = BackendConfig::new(s.clone())
        .with_pacing(Pacing::Stepped)
        .with_end_action(EndAction::Stop);
    let backend = Backend::spawn(config, plant).expect("backend");
    let _telemetry = backend
        .subscribe(SubscribeOptions {
            name: "test".into(),
            capacity_blocks: 64,
            lossless: false,
        })
        .expect("subscribe");
    let mut reports = Vec::new();
    drain(&backend, 1, &mut reports);
    let after_bring_up = *reports.last().expect("a report after bring-up");
    assert!(
        after_bring_up.drives.iter().all(|d| d.statusword.is_none()),
        "no TPDO before the first SYNC: {after_bring_up:?}"
    );
    backend.send(Command::Start).expect("start");
    backend.send(Command::Step(600)).expect("step");
    drain(&backend, 2, &mut reports);
    let last = reports.last().expect("reports while running");
    for d in &last.drives {
        assert_eq!(
            d.state(),
            Some(Cia402State::OperationEnabled),
            "node {}: {d:?}",
            d.node
        );
        assert_eq!(d.tpdo_missed_total, 0, "{d:?}");
        assert!(d.heartbeats >= 10, "heartbeats every 50 ms: {d:?}");
    }
    // The counters go out every 0.25 s (250 periods), so the last is at most that old.
    assert!(last.counters.cycles >= 350, "{:?}", last.counters);
    // Bounded: the first report, the change to enabled, and the counters every 0.25 s of
    // 0.6 s; not one per period.
    assert!(
        (3..=8).contains(&reports.len()),
        "{} reports for 600 periods",
        reports.len()
    );
}
