//! The GUI driven like a user would (egui_kittest, no display) against a real backend in
//! stepped pacing: gains reach the backend exactly and are confirmed by its events, bad
//! values are refused visibly, the e-stop faults from any state, run controls do what they
//! say, presets round-trip, and the plots survive 10 minutes of 1 kHz history.

mod gui_support;

use adaptune::backend::{Command, EndAction, FaultCause, ManualClock, Pacing, RunState};
use adaptune::config::scenario_from_str;
use adaptune::control::{Algorithm, Gain, GainId, Gains};
use adaptune::gui::gain_history::revert_label;
use adaptune::gui::gains_panel::field_name;
use adaptune::gui::run_panel::ESTOP_LABEL;
use adaptune::gui::{AdaptuneApp, Session};
use adaptune::model::VecN;
use adaptune::plant::SimPlant;
use adaptune::sample::Sample;
use adaptune::scenario::{DemandSpec, Scenario};
use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, another_value, app, harness, numeric_gains};
use std::sync::Arc;
use std::time::Duration;

/// Lets the GUI send what the last input produced, then waits for the backend's answer.
fn settle(h: &mut Harness<'static, AdaptuneApp>) {
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
}

fn assert_one_change_confirmed(h: &Harness<'static, AdaptuneApp>, id: GainId, log_before: usize) {
    let session = &h.state().session;
    assert_eq!(
        session.gain_log.len(),
        log_before + 1,
        "{}: exactly one GainsApplied; log: {:?}",
        id.key(),
        session
            .gain_log
            .iter()
            .map(|e| e.summary())
            .collect::<Vec<_>>()
    );
    let entry = session.gain_log.back().expect("an entry");
    assert_eq!(
        entry.changes.len(),
        1,
        "{}: only that gain was sent: {}",
        id.key(),
        entry.summary()
    );
    assert_eq!(entry.changes[0].id, id);
    assert_eq!(session.confirmed.get(id), Some(entry.changes[0].new));
    assert!(!session.is_pending(id), "{}: shown as confirmed", id.key());
}

#[test]
fn moving_each_gain_slider_sends_exactly_that_gain() {
    let mut h = harness(app(false));
    for id in numeric_gains() {
        let before = h.state().session.confirmed.get(id).expect("gain");
        let target = another_value(id, before);
        let log_before = h.state().session.gain_log.len();
        h.get_by_role_and_label(Role::Slider, &id.symbol())
            .set_value_accesskit(target);
        settle(&mut h);
        assert_one_change_confirmed(&h, id, log_before);
        let new = h.state().session.confirmed.get(id).expect("gain");
        assert!(
            (new - target).abs() <= 1e-6 * target.abs().max(1.0),
            "{}: slider {target}, backend {new}",
            id.key()
        );
        assert_eq!(
            h.state().session.gain_log.back().expect("entry").changes[0].old,
            before
        );
    }
}

fn type_into(h: &mut Harness<'static, AdaptuneApp>, name: &str, text: &str) {
    h.get_by_role_and_label(Role::TextInput, name).focus();
    h.run_steps(1);
    h.get_by_role_and_label(Role::TextInput, name)
        .set_text_value_accesskit(text);
    h.run_steps(1);
    h.key_press(egui::Key::Enter);
}

#[test]
fn typing_into_each_gain_field_sends_exactly_that_gain() {
    let mut h = harness(app(false));
    for id in numeric_gains() {
        let before = h.state().session.confirmed.get(id).expect("gain");
        let target = if before == 0.0 { 0.25 } else { before * 1.5 };
        let log_before = h.state().session.gain_log.len();
        type_into(&mut h, &field_name(id), &target.to_string());
        settle(&mut h);
        assert_one_change_confirmed(&h, id, log_before);
        assert_eq!(
            h.state().session.confirmed.get(id),
            Some(target),
            "{}",
            id.key()
        );
    }
}

#[test]
fn an_out_of_range_value_is_refused_with_a_visible_message_and_not_sent() {
    let mut h = harness(app(false));
    let cases = [
        (GainId::from(Gain::Kr2), "-3", "out of range"),
        (
            GainId::from(Gain::Kappa),
            "0.0001",
            "too small for the 1000 Hz",
        ),
        (GainId::new(Gain::Gamma, 1), "twelve", "not a number"),
    ];
    for (id, text, message) in cases {
        let before = h.state().session.confirmed;
        let log_before = h.state().session.gain_log.len();
        type_into(&mut h, &field_name(id), text);
        settle(&mut h);
        let _ = h.get_by_label_contains(message);
        assert!(
            h.state()
                .gains
                .error(id)
                .is_some_and(|e| e.contains(&id.symbol())),
            "the message names the gain: {:?}",
            h.state().gains.error(id)
        );
        assert_eq!(
            h.state().session.confirmed,
            before,
            "{text}: nothing changed"
        );
        assert_eq!(
            h.state().session.gain_log.len(),
            log_before,
            "{text}: nothing sent"
        );
    }
    // The range itself is named.
    assert!(
        h.query_all_by_label_contains("[0, 10000]").next().is_some(),
        "the range is named"
    );
}

#[test]
fn the_papers_kappa_warning_is_shown_beside_the_field() {
    let mut h = harness(app(false));
    assert!(h.query_by_label_contains("not well below 1/kFF").is_none());
    type_into(&mut h, &field_name(GainId::from(Gain::Kappa)), "2");
    settle(&mut h);
    assert_eq!(h.state().session.confirmed.kappa_s, 2.0, "valid, so sent");
    let _ = h.get_by_label_contains("not well below 1/kFF");
}

#[test]
fn the_link_toggle_moves_both_elements_together() {
    let mut h = harness(app(false));
    h.get_by_label("link γ1 = γ2").click();
    h.run_steps(1);
    h.get_by_role_and_label(Role::Slider, "γ1")
        .set_value_accesskit(40.0);
    settle(&mut h);
    let session = &h.state().session;
    let entry = session.gain_log.back().expect("applied");
    let ids: Vec<GainId> = entry.changes.iter().map(|c| c.id).collect();
    assert_eq!(
        ids,
        [GainId::new(Gain::Gamma, 0), GainId::new(Gain::Gamma, 1)]
    );
    assert_eq!(session.confirmed.gamma, [40.0, 40.0]);
}

#[test]
fn reset_buttons_and_history_revert_send_earlier_sets() {
    let mut h = harness(app(false));
    h.get_by_role_and_label(Role::Slider, "Kr2")
        .set_value_accesskit(20.0);
    settle(&mut h);
    h.get_by_role_and_label(Role::Slider, "Kr2")
        .set_value_accesskit(30.0);
    settle(&mut h);
    assert_eq!(h.state().session.confirmed.kr2, 30.0);
    h.get_by_label(&revert_label(0)).click();
    settle(&mut h);
    assert_eq!(
        h.state().session.confirmed.kr2,
        20.0,
        "back to the set after change #0"
    );
    h.get_by_label("Reset all to Table 2").click();
    settle(&mut h);
    assert_eq!(h.state().session.confirmed, Gains::default());
}

fn assert_faulted_by_estop(h: &Harness<'static, AdaptuneApp>) {
    let session = &h.state().session;
    assert_eq!(session.state, RunState::Faulted);
    assert_eq!(session.fault, Some(FaultCause::EStop));
}

#[test]
fn the_estop_button_faults_the_backend_from_running_and_idle() {
    for idle in [false, true] {
        let mut h = harness(app(idle));
        h.get_by_label(ESTOP_LABEL).click();
        settle(&mut h);
        assert_faulted_by_estop(&h);
        let _ = h.get_by_label("FAULT: e-stop");
        let _ = h.get_by_label("fault: e-stop pressed");
        // Start is refused until the deliberate clear.
        h.state_mut().session.command(Command::Start, "start");
        settle(&mut h);
        assert_eq!(h.state().session.state, RunState::Faulted);
        h.get_by_label("Clear fault").click();
        settle(&mut h);
        assert_eq!(h.state().session.state, RunState::Stopped);
    }
}

#[test]
fn the_escape_key_is_the_estop_even_while_paused() {
    let mut h = harness(app(false));
    h.get_by_label("Pause").click();
    settle(&mut h);
    assert_eq!(h.state().session.state, RunState::Paused);
    h.key_press(egui::Key::Escape);
    settle(&mut h);
    assert_faulted_by_estop(&h);
}

#[test]
fn start_pause_resume_stop_and_reset_do_what_they_say() {
    let mut h = harness(app(true));
    assert_eq!(h.state().session.state, RunState::Idle);
    h.get_by_label("Start").click();
    settle(&mut h);
    assert_eq!(h.state().session.state, RunState::Running);
    h.state_mut().session.step_backend(100).expect("step");
    assert_eq!(h.state().session.latest.map(|s| s.k), Some(99));

    h.get_by_label("Pause").click();
    settle(&mut h);
    assert_eq!(h.state().session.state, RunState::Paused);
    h.state_mut().session.step_backend(50).expect("step");
    assert_eq!(
        h.state().session.latest.map(|s| s.k),
        Some(99),
        "paused: no periods"
    );

    h.get_by_label("Resume").click();
    settle(&mut h);
    h.state_mut().session.step_backend(50).expect("step");
    assert_eq!(
        h.state().session.latest.map(|s| s.k),
        Some(149),
        "resumed where it was"
    );

    h.get_by_label("Reset").click();
    settle(&mut h);
    h.state_mut().session.step_backend(10).expect("step");
    let session = &h.state().session;
    assert_eq!(
        session.latest.map(|s| s.k),
        Some(9),
        "a new epoch from k = 0"
    );
    assert_eq!(session.epoch, 1);
    assert_eq!(
        session.history.epochs().count(),
        2,
        "the epochs are kept apart"
    );
    assert!(
        session.metrics.finish().duration_s < 0.011,
        "metrics restart per epoch"
    );

    h.get_by_label("Stop").click();
    settle(&mut h);
    assert_eq!(h.state().session.state, RunState::Stopped);
}

/// Compares two scenarios field by field (not through the TOML writer, which would hide a
/// field it drops). The pattern names every field: a new one must be added here.
fn assert_same_scenario(got: &Scenario<2>, want: &Scenario<2>, what: &str) {
    let Scenario {
        name,
        paper_table,
        arm_preset,
        arm,
        algorithm,
        gains,
        demand_spec,
        demand,
        disturbance,
        rate_hz,
        duration_s,
        seed,
        initial,
        limits,
        effects,
        compensation,
    } = want;
    assert_eq!(&got.name, name, "{what}: name");
    assert_eq!(&got.paper_table, paper_table, "{what}: paper_table");
    assert_eq!(&got.arm_preset, arm_preset, "{what}: arm_preset");
    assert_eq!(&got.arm, arm, "{what}: arm");
    assert_eq!(&got.algorithm, algorithm, "{what}: algorithm");
    assert_eq!(&got.gains, gains, "{what}: gains");
    assert_eq!(&got.demand_spec, demand_spec, "{what}: demand_spec");
    assert_eq!(&got.demand, demand, "{what}: demand");
    assert_eq!(&got.disturbance, disturbance, "{what}: disturbance");
    assert_eq!(&got.rate_hz, rate_hz, "{what}: rate_hz");
    assert_eq!(&got.duration_s, duration_s, "{what}: duration_s");
    assert_eq!(&got.seed, seed, "{what}: seed");
    assert_eq!(&got.initial, initial, "{what}: initial");
    assert_eq!(&got.limits, limits, "{what}: limits");
    assert_eq!(&got.effects, effects, "{what}: effects");
    assert_eq!(&got.compensation, compensation, "{what}: compensation");
}

#[test]
fn a_preset_save_then_load_round_trips_every_field_and_a_bad_file_changes_nothing() {
    let dir = std::env::temp_dir().join(format!("adaptune-gui-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("preset.toml");
    let mut h = harness(app(false));
    // Every field a preset holds away from the Table 2 preset: first those the scenario
    // carries (name, seed, run length, rate, true masses, disturbance, initial state,
    // limits), then through the panels the gains, algorithm, disturbance switch, demand.
    {
        let s = &mut h.state_mut().session;
        let mut other = s.scenario.clone();
        other.name = "every field changed".into();
        other.seed = 4242;
        other.duration_s = 42.5;
        other.rate_hz = 2000.0;
        other.arm.masses_kg = VecN::<2>::new(2.5, 2.75);
        other.disturbance.power = 0.05;
        other.disturbance.sample_time_s = 0.01;
        other.initial.q_rad = Some(VecN::<2>::new(0.25, 0.5));
        other.initial.qdot_rad_s = VecN::<2>::new(0.125, -0.25);
        other.initial.theta_hat_kg = VecN::<2>::new(1.0, 1.5);
        other.limits.tau_max_nm = [35.0, 25.0];
        other.limits.qdot_max_rad_s = [5.0, 4.0];
        s.request_scenario(other).expect("a valid scenario");
    }
    settle(&mut h);
    {
        let s = &mut h.state_mut().session;
        let changes: Vec<(GainId, f64)> = GainId::all::<2>()
            .into_iter()
            .map(|id| (id, another_value(id, s.confirmed.get(id).expect("gain"))))
            .collect();
        s.request_gains(changes);
        s.request_algorithm(Algorithm::Gradient);
        s.request_disturbance(false);
        s.request_demand(DemandSpec::Hold {
            q_deg: vec![10.0, 30.0],
        })
        .expect("valid demand");
    }
    settle(&mut h);
    let expected = {
        let s = &h.state().session;
        assert_eq!(s.scenario.algorithm, Algorithm::Gradient);
        assert!(!s.scenario.disturbance.enabled);
        assert!(s.confirmed.baseline_kr1);
        assert_eq!(
            (s.scenario.seed, s.scenario.rate_hz, s.scenario.duration_s),
            (4242, 2000.0, 42.5),
            "the scenario change took"
        );
        let mut e = s.scenario.clone();
        e.gains = s.confirmed;
        e
    };
    h.get_by_role_and_label(Role::TextInput, "Preset path")
        .set_text_value_accesskit(path.to_str().expect("utf-8 path"));
    h.run_steps(1);
    h.get_by_label("Save").click();
    h.run_steps(2);
    let text = std::fs::read_to_string(&path).expect("saved");
    let saved = scenario_from_str(&text, "saved").expect("parses");
    assert_same_scenario(&saved, &expected, "the saved file");

    // Change everything back, then load.
    h.state_mut()
        .session
        .request_scenario(gui_support::table2())
        .expect("Table 2");
    settle(&mut h);
    h.get_by_label("Reset all to Table 2").click();
    h.state_mut().session.request_algorithm(Algorithm::Novel);
    settle(&mut h);
    assert_eq!(h.state().session.confirmed, Gains::default());
    assert_same_scenario(&h.state().session.scenario, &gui_support::table2(), "reset");
    h.get_by_label("Load").click();
    settle(&mut h);
    let s = &h.state().session;
    assert!(!s.scenario_pending(), "the backend confirmed the scenario");
    assert_eq!(s.confirmed, expected.gains, "every gain, bit for bit");
    assert_same_scenario(&s.scenario, &expected, "the loaded scenario");

    // A bad file shows the parser's message and changes nothing.
    std::fs::write(&path, "rate_hz = 1000.0\n[gains]\nkappa_s = -1.0\n").expect("write");
    let before = h.state().session.scenario.clone();
    let events_before = h.state().session.event_log.len();
    h.get_by_label("Load").click();
    settle(&mut h);
    let message = h.state().presets.message.clone();
    assert!(
        matches!(&message, Some(Err(m)) if m.contains("gains.kappa_s")),
        "{message:?}"
    );
    let _ = h.get_by_label_contains("gains.kappa_s");
    assert_same_scenario(&h.state().session.scenario, &before, "after a bad file");
    assert_eq!(
        h.state().session.event_log.len(),
        events_before,
        "nothing sent"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn synthetic(k: u64) -> Sample<2> {
    let t = k as f64 * 1e-3;
    let v = |a: f64, w: f64| VecN::<2>::new(a * (w * t).sin(), a * (w * t).cos());
    Sample {
        k,
        t_s: t,
        q_rad: v(0.3, 0.2),
        qd_rad: v(0.31, 0.2),
        qd_dot_rad_s: v(0.06, 0.2),
        qd_ddot_rad_s2: v(0.0, 0.0),
        qdot_rad_s: v(0.06, 0.2),
        tau_nm: v(10.0, 30.0),
        td_nm: v(2.0, 50.0),
        theta_hat_kg: VecN::<2>::new(2.35, 3.0) + v(0.1, 1.0),
        cond_w: 50.0 + 40.0 * (t * 0.1).sin(),
        lambda_min_w: 0.01 + 0.005 * (t * 0.1).cos(),
        big_r: v(40.0, 300.0),
        w_err: v(0.5, 0.05),
        r: v(0.01, 3.0),
        q_twin_rad: VecN::<2>::zeros(),
        flags: 1,
    }
}

#[test]
fn the_plots_draw_ten_minutes_of_1khz_history_in_bounded_points() {
    let mut app = app(true);
    for k in 0..600_000 {
        assert!(app.session.history.push(0, 1e-3, &synthetic(k)));
    }
    assert!(app.session.history.latest_t_s() - app.session.history.oldest_t_s() >= 599.9);
    let mut h = harness(app);
    h.run_steps(2);
    let follow_points = h.state().plots.last_points_drawn;
    assert!(
        follow_points > 1000,
        "the follow window is drawn: {follow_points}"
    );
    h.get_by_label("show all").click();
    h.run_steps(3);
    let state = h.state();
    assert!(!state.plots.follow);
    let all_points = state.plots.last_points_drawn;
    // 16 series, at most ~2 points per column of a plot less than 1000 px wide.
    assert!(
        all_points > 1000 && all_points < 16 * 2 * 1000,
        "10 minutes decimated to {all_points} points"
    );
}

#[test]
fn the_first_screen_is_the_simulated_arm_alive_at_1khz_with_table2() {
    // The bench default paced on a manual clock: the loop statistics then show the rate
    // the pacing keeps, whatever else runs on this machine.
    let clock = Arc::new(ManualClock::default());
    let session = Session::bench_default_with_clock(None, clock).expect("the bench default starts");
    let mut h = harness(AdaptuneApp::new(session));
    let deadline = std::time::Instant::now() + SYNC;
    // The first statistics window closes after 1 s of the loop's clock.
    while h.state().session.loop_stats.rate_hz == 0.0 {
        assert!(
            std::time::Instant::now() < deadline,
            "no loop statistics within {SYNC:?}"
        );
        std::thread::sleep(Duration::from_millis(5));
        h.run_steps(1);
    }
    let s = &h.state().session;
    assert_eq!(s.state, RunState::Running, "alive at once");
    let stats = s.loop_stats;
    // A window counts the periods started in it, both ends included: 1000 or 1001 a second.
    assert!(
        (stats.rate_hz - 1000.0).abs() <= 1.0,
        "the loop's own rate: {stats:?}"
    );
    assert_eq!(
        (
            stats.period_p50_us,
            stats.period_max_us,
            stats.overruns_total
        ),
        (1000.0, 1000.0, 0),
        "periods of 1 ms, none missed: {stats:?}"
    );
    assert!(
        s.latest.is_some_and(|x| x.k >= 1000),
        "the plots have the samples: {:?}",
        s.latest.map(|x| x.k)
    );
    assert_eq!(s.scenario.rate_hz, 1000.0);
    assert_eq!(s.confirmed, Gains::default(), "Table 2");
    assert_eq!(s.scenario.demand_spec, DemandSpec::Sr);
    assert!(s.scenario.disturbance.enabled);
    assert_eq!(s.end_action, EndAction::Continue);
    let _ = h.get_by_label(adaptune::gui::plant_panel::CAN_LABEL);
}

#[test]
fn algorithm_end_action_disturbance_demand_and_rate_controls_reach_the_backend() {
    let mut h = harness(app(false));
    h.get_by_label("gradient").click();
    h.get_by_label("loop").click();
    h.get_by_label("band-limited white noise Td").click();
    settle(&mut h);
    {
        let s = &h.state().session;
        assert_eq!(
            s.scenario.algorithm,
            Algorithm::Gradient,
            "AlgorithmChanged"
        );
        assert_eq!(s.end_action, EndAction::Loop);
        assert!(!s.scenario.disturbance.enabled, "DisturbanceChanged");
    }
    h.get_by_label("hold").click();
    h.run_steps(1);
    h.get_by_role_and_label(Role::SpinButton, "q1 (deg)")
        .set_value_accesskit(30.0);
    h.run_steps(1);
    h.get_by_label("Apply demand").click();
    settle(&mut h);
    assert_eq!(
        h.state().session.scenario.demand_spec,
        DemandSpec::Hold {
            q_deg: vec![30.0, 24.0]
        },
        "DemandChanged"
    );
    h.state_mut().session.step_backend(10).expect("step");
    let q1_deg = h.state().session.latest.expect("sample").qd_rad[0].to_degrees();
    assert!(
        (q1_deg - 30.0).abs() < 1e-9,
        "the loop now demands the hold: {q1_deg}"
    );

    h.get_by_role_and_label(Role::SpinButton, "controller rate (Hz)")
        .set_value_accesskit(2000.0);
    h.run_steps(1);
    h.get_by_label("Apply power and rate (resets the run)")
        .click();
    settle(&mut h);
    let s = &h.state().session;
    assert!(!s.scenario_pending());
    assert_eq!(
        s.scenario.rate_hz, 2000.0,
        "ScenarioChanged at the new rate"
    );
    assert_eq!(
        s.scenario.algorithm,
        Algorithm::Gradient,
        "the rest is kept"
    );
}

#[test]
fn freeze_view_stops_the_plots_while_the_history_grows() {
    let mut app = app(true);
    for k in 0..30_000 {
        app.session.history.push(0, 1e-3, &synthetic(k));
    }
    let mut h = harness(app);
    h.run_steps(2);
    let (_, end_before) = h.state().plots.view_s();
    assert!(
        (end_before - 29.999).abs() < 0.01,
        "following: {end_before}"
    );
    h.get_by_label("freeze view").click();
    h.run_steps(1);
    for k in 30_000..40_000 {
        h.state_mut().session.history.push(0, 1e-3, &synthetic(k));
    }
    h.run_steps(2);
    let (_, end_frozen) = h.state().plots.view_s();
    assert!(
        (end_frozen - end_before).abs() < 0.01,
        "frozen at {end_before}: {end_frozen}"
    );
    h.get_by_label("freeze view").click();
    h.run_steps(2);
    let (_, end_after) = h.state().plots.view_s();
    assert!(
        (end_after - 39.999).abs() < 0.01,
        "following again: {end_after}"
    );
}

#[test]
fn the_steps_of_one_slider_drag_make_one_gain_history_entry() {
    // The session's clock is a manual one: the 0.5 s merge tail is exact, load or not.
    let clock = Arc::new(ManualClock::default());
    let scenario = gui_support::table2();
    let plant = SimPlant::from_scenario(&scenario);
    let mut session = Session::spawn_with_clock(
        scenario,
        Pacing::Stepped,
        EndAction::Continue,
        None,
        plant,
        clock.clone(),
    )
    .expect("spawn");
    session.command(Command::Start, "start");
    session.step_backend(200).expect("steps");
    let s = &mut session;
    s.gain_drag_active();
    for kr2 in [6.0, 7.0, 8.0] {
        s.request_gains(vec![(GainId::from(Gain::Kr2), kr2)]);
        s.sync(SYNC).expect("sync");
    }
    s.gain_drag_ended();
    // Within the tail, a confirmation still joins the drag's entry.
    let tail = Duration::from_secs_f64(adaptune::gui::session::DRAG_MERGE_TAIL_S);
    clock.advance(tail.mul_f64(0.8));
    s.request_gains(vec![(GainId::from(Gain::Kr2), 9.0)]);
    s.sync(SYNC).expect("sync");
    assert_eq!(s.gain_log.len(), 1, "one entry for the drag");
    let entry = &s.gain_log[0];
    assert_eq!((entry.changes[0].old, entry.changes[0].new), (5.0, 9.0));
    assert_eq!(entry.gains_after.kr2, 9.0);
    // Once the tail has passed, a new change is a new entry.
    clock.advance(tail.mul_f64(0.4));
    s.request_gains(vec![(GainId::from(Gain::Kr2), 10.0)]);
    s.sync(SYNC).expect("sync");
    assert_eq!(s.gain_log.len(), 2);
    assert_eq!(s.gain_log[1].changes[0].old, 9.0);
    // Without a drag, every change is its own entry.
    s.request_gains(vec![(GainId::from(Gain::Kr2), 11.0)]);
    s.sync(SYNC).expect("sync");
    assert_eq!(s.gain_log.len(), 3);
}

#[test]
fn dragging_a_slider_is_live_and_logs_one_entry() {
    let mut h = harness(app(false));
    let rect = h.get_by_role_and_label(Role::Slider, "Kr2").rect();
    let y = rect.center().y;
    let press = |pos: egui::Pos2, pressed: bool| egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    };
    let start = egui::pos2(rect.left() + 0.10 * rect.width(), y);
    h.event(egui::Event::PointerMoved(start));
    h.event(press(start, true));
    h.run_steps(2);
    let mut sent_while_dragging = 0;
    for f in [0.15, 0.2, 0.25, 0.3] {
        h.event(egui::Event::PointerMoved(egui::pos2(
            rect.left() + f * rect.width(),
            y,
        )));
        h.run_steps(1);
        h.state_mut().session.sync(SYNC).expect("sync");
        if h.state().session.confirmed.kr2 != 5.0 {
            sent_while_dragging += 1;
        }
    }
    let end = egui::pos2(rect.left() + 0.3 * rect.width(), y);
    h.event(press(end, false));
    settle(&mut h);
    assert!(
        sent_while_dragging >= 3,
        "live during the drag: {sent_while_dragging}"
    );
    let s = &h.state().session;
    // Relative to where the drag started, a decade per 100 px on the log slider (issue 11
    // §6): the press itself does not jump the value.
    let dx_px = f64::from(0.2 * rect.width());
    let want = 5.0 * 10f64.powf(dx_px / adaptune::gui::gain_slider::PX_PER_DECADE);
    assert!(
        (s.confirmed.kr2 / want - 1.0).abs() < 0.1,
        "dragged {dx_px:.0} px right from Kr2 = 5: {} (expected about {want:.1})",
        s.confirmed.kr2
    );
    assert_eq!(s.gain_log.len(), 1, "one entry for the whole drag");
    assert_eq!(s.gain_log[0].changes[0].old, 5.0);
    assert_eq!(s.gain_log[0].changes[0].new, s.confirmed.kr2);
}

/// Issue 11 §6: a gain change that the discrete-stability check warns about shows the
/// warning before it is sent, and on a real arm waits for "Send anyway".
#[test]
fn a_change_near_a_stability_limit_warns_and_on_a_real_arm_waits_for_confirmation() {
    let kr2 = GainId::from(Gain::Kr2);
    let mut app = gui_support::app(true);
    let before = app.session.desired.kr2;
    // The check, as the panel runs it on the gains a change would make.
    let mut candidate = app.session.desired;
    candidate.set(kr2, 45.0).unwrap();
    let warnings = app.gains.stability_warnings(&app.session, &candidate);
    assert!(
        warnings
            .iter()
            .any(|w| w.message.contains("Kr2 = 45") && w.message.contains("elbow loop")),
        "{warnings:?}"
    );
    // A real arm: held back, with the warning, until confirmed.
    app.session.real_arm = true;
    app.gains.propose(&mut app.session, vec![(kr2, 45.0)]);
    let pending = app.gains.confirm.clone().expect("held for confirmation");
    assert!(pending.warnings.iter().any(|w| w.contains("elbow loop")));
    assert_eq!(app.session.desired.kr2, before, "sent without confirmation");
    // A change that brings no new warning goes straight through.
    app.gains.propose(&mut app.session, vec![(kr2, 6.0)]);
    assert!(app.gains.confirm.is_none());
    assert_eq!(app.session.desired.kr2, 6.0);
    // The simulated arm: sent at once (the warning shows under the gain).
    app.session.real_arm = false;
    app.gains.propose(&mut app.session, vec![(kr2, 45.0)]);
    assert!(app.gains.confirm.is_none());
    assert_eq!(app.session.desired.kr2, 45.0);
}
