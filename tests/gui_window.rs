//! The window as a user meets it (egui_kittest, no display, a real backend in stepped
//! pacing): the title names the plant and the state; the window repaints for data and
//! events and otherwise waits for input; F1 and "?" open the help; one clock labels the
//! gain history, the events and the status bar; numbers are rounded and arrows are "→";
//! after a drag the status bar shows the final value.

mod gui_support;

use adaptune::backend::{Command, FaultCause, RunState};
use adaptune::control::{Gain, GainId};
use adaptune::gui::AdaptuneApp;
use adaptune::gui::help::HELP_TITLE;
use eframe::egui;
use egui::{ViewportCommand, ViewportId};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, app, harness};
use std::time::{Duration, Instant};

fn settle(h: &mut Harness<'static, AdaptuneApp>) {
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(2);
}

fn titles_sent(h: &Harness<'static, AdaptuneApp>) -> Vec<String> {
    h.output()
        .viewport_output
        .get(&ViewportId::ROOT)
        .map(|v| {
            v.commands
                .iter()
                .filter_map(|c| match c {
                    ViewportCommand::Title(t) => Some(t.clone()),
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default()
}

fn repaint_delay(h: &Harness<'static, AdaptuneApp>) -> Duration {
    h.output()
        .viewport_output
        .get(&ViewportId::ROOT)
        .map_or(Duration::MAX, |v| v.repaint_delay)
}

#[test]
fn the_title_names_the_plant_and_the_run_state() {
    let mut h = harness(app(true));
    assert_eq!(h.state().title(), "adaptune — simulated arm — Idle");
    assert_eq!(
        h.state().window.title.as_deref(),
        Some("adaptune — simulated arm — Idle"),
        "the first frame sent it"
    );
    h.state_mut().session.command(Command::Start, "start");
    h.state_mut().session.sync(SYNC).expect("sync");
    // Every title the next frames send: the new state once, then nothing.
    let mut sent = Vec::new();
    for _ in 0..4 {
        h.run_steps(1);
        sent.extend(titles_sent(&h));
    }
    assert_eq!(
        sent,
        ["adaptune — simulated arm — Running"],
        "sent to the window once, when it changed"
    );
    h.state_mut().session.estop();
    settle(&mut h);
    assert_eq!(h.state().session.fault, Some(FaultCause::EStop));
    assert_eq!(
        h.state().window.title.as_deref(),
        Some("adaptune — simulated arm — FAULT: e-stop")
    );
}

#[test]
fn paused_the_window_waits_for_input_and_running_it_repaints_at_the_set_rate() {
    let mut h = harness(app(false));
    h.state_mut().session.command(Command::Pause, "pause");
    settle(&mut h);
    h.run_steps(3);
    assert_eq!(h.state().session.state, RunState::Paused);
    assert_eq!(
        repaint_delay(&h),
        Duration::MAX,
        "paused, no frame is scheduled: only input repaints; asked by {:?}",
        h.ctx.repaint_causes()
    );

    h.state_mut().session.command(Command::Start, "resume");
    settle(&mut h);
    adaptune::gui::repaint::set_max_hz(10);
    // Telemetry arrives with no event beside it (a stepped backend's periods, not
    // synced): the frame that draws it schedules the next one interval on.
    let k0 = h.state().session.latest.map_or(0, |x| x.k);
    h.state_mut().session.command(Command::Step(50), "step");
    let deadline = Instant::now() + SYNC;
    let (delay, causes) = loop {
        h.run_steps(1);
        if h.state().session.latest.map_or(0, |x| x.k) >= k0 + 49 {
            break (repaint_delay(&h), h.ctx.repaint_causes());
        }
        assert!(Instant::now() < deadline, "the steps' telemetry never came");
        std::thread::sleep(Duration::from_millis(5));
    };
    adaptune::gui::repaint::set_max_hz(adaptune::gui::repaint::DEFAULT_MAX_HZ);
    assert!(
        (Duration::from_millis(90)..=Duration::from_millis(100)).contains(&delay),
        "with data arriving, the next frame one interval (1/10 s) on: {delay:?}, asked by {causes:?}"
    );
}

#[test]
fn a_backend_event_asks_for_a_frame_by_itself() {
    let mut h = harness(app(false));
    settle(&mut h);
    // Quiet: frames stop asking for more once the start's events are drawn.
    let mut frames = 0;
    while h.ctx.has_requested_repaint() {
        h.step();
        frames += 1;
        assert!(frames < 20, "an idle window keeps asking for frames");
    }
    // A command from outside the UI (no input event): only the backend's answer can
    // wake the window.
    h.state_mut().session.command(Command::Pause, "pause");
    let deadline = Instant::now() + Duration::from_secs(10);
    while !h.ctx.has_requested_repaint() {
        assert!(Instant::now() < deadline, "the event never woke the window");
        std::thread::sleep(Duration::from_millis(5));
    }
    h.step();
    assert_eq!(
        h.state().session.state,
        RunState::Paused,
        "the next frame shows it"
    );
    let _ = h.get_by_label("Paused");
}

#[test]
fn f1_and_question_mark_open_the_help_but_not_while_typing() {
    let mut h = harness(app(true));
    assert!(h.query_by_label(HELP_TITLE).is_none());
    h.key_press(egui::Key::F1);
    h.run_steps(2);
    assert!(h.state().help.open);
    let _ = h.get_by_label(HELP_TITLE);
    let _ = h.get_by_label_contains("Must be well below 1/kFF");
    h.key_press(egui::Key::F1);
    h.run_steps(2);
    assert!(!h.state().help.open, "F1 again closes it");

    h.event(egui::Event::Text("?".into()));
    h.run_steps(2);
    assert!(h.state().help.open, "? opens it");
    h.state_mut().help.open = false;
    h.run_steps(1);
    h.get_by_label(" ? ").click();
    h.run_steps(2);
    assert!(h.state().help.open, "the toolbar's ? opens it");
    h.state_mut().help.open = false;
    h.run_steps(1);

    // Typing "?" into a field types it.
    let name = adaptune::gui::gains_panel::field_name(GainId::from(Gain::Kr2));
    h.get_by_label(&name).focus();
    h.run_steps(1);
    h.event(egui::Event::Text("?".into()));
    h.run_steps(2);
    assert!(!h.state().help.open, "a ? typed into a field is text");
}

#[test]
fn the_gain_history_events_and_status_bar_use_one_labelled_clock() {
    let mut h = harness(app(false));
    h.state_mut()
        .session
        .request_gains(vec![(GainId::from(Gain::Kr2), 8.0)]);
    settle(&mut h);
    let entry = h.state().session.gain_log.back().expect("an entry").clone();
    let clock = entry.at().to_string();
    assert_eq!(clock, "t = 0.2 s (epoch 0)", "200 periods at 1 kHz");
    let _ = h.get_by_label(&format!("#0 {clock}:"));
    let _ = h.get_by_label("Kr2 5 → 8");
    let logged = format!("{clock}: applied: Kr2 5 → 8");
    let _ = h.get_by_label(&logged);
    assert!(
        h.query_all_by_label_contains("->").next().is_none(),
        "one arrow style"
    );
}

#[test]
fn numbers_are_rounded_where_they_are_shown() {
    let mut h = harness(app(false));
    // κ = 0.02 s against 1/kFF = 1/60 s: the paper's warning, with 1/kFF rounded.
    h.state_mut()
        .session
        .request_gains(vec![(GainId::from(Gain::KFf), 60.0)]);
    settle(&mut h);
    let _ = h.get_by_label_contains("1/kFF = 0.01667 s");
    assert!(h.query_all_by_label_contains("0.016666").next().is_none());
    // Past 5 s, max cond(W) with four significant digits at most.
    // In chunks the GUI's telemetry queue holds, as a window draining it would.
    for _ in 0..26 {
        h.state_mut().session.step_backend(200).expect("steps");
        h.run_steps(1);
    }
    let label = h
        .get_by_label_contains("max cond(W) after 5 s: ")
        .value()
        .unwrap_or_default();
    let number = label.rsplit(": ").next().unwrap_or_default().to_string();
    let digits = number.chars().filter(char::is_ascii_digit).count();
    assert!(digits <= 4, "{label}");
}

#[test]
fn after_a_drag_the_status_bar_shows_the_final_value() {
    let mut h = harness(app(false));
    {
        let s = &mut h.state_mut().session;
        s.gain_drag_active();
        for kr2 in [11.0, 20.0, 45.0] {
            s.request_gains(vec![(GainId::from(Gain::Kr2), kr2)]);
            s.sync(SYNC).expect("sync");
        }
        s.gain_drag_ended();
    }
    h.run_steps(2);
    let (_, text) = h.state().session.event_log.back().expect("logged").clone();
    assert_eq!(text, "applied: Kr2 5 → 45");
    assert!(
        h.query_all_by_label_contains("applied: Kr2 5 → 45")
            .next()
            .is_some(),
        "the status bar and the log show the final value"
    );
    assert!(h.query_all_by_label_contains("Kr2 5 → 11").next().is_none());
}

#[test]
fn a_simulation_behind_the_wall_clock_says_so_in_the_toolbar_and_keeps_running() {
    let mut h = harness(app(false));
    settle(&mut h);
    assert!(
        h.query_by_label_contains("slower than real time").is_none(),
        "at its rate, nothing is said"
    );
    // The loop statistics of a machine that keeps up with 93 % of the 1 kHz.
    h.state_mut().session.loop_stats.rate_hz = 930.0;
    h.run_steps(1);
    let _ = h.get_by_label("slower than real time: 93%");
    assert_eq!(h.state().session.state, RunState::Running, "and no fault");
    assert_eq!(
        adaptune::gui::run_panel::slower_than_real_time(true, RunState::Running, 930.0, 1000.0),
        None,
        "the CAN arm does not slip: it faults on an overrun storm instead"
    );
}

#[test]
fn the_smooth_lines_switch_turns_the_feathering_on_and_off() {
    use adaptune::gui::renderer::{set_smooth_lines, smooth_lines};
    let mut h = harness(app(false));
    // As the window starts on a software renderer.
    set_smooth_lines(&h.ctx, false);
    h.run_steps(1);
    // It lives in the plots' View menu.
    let view = adaptune::gui::plots::VIEW_MENU_LABEL;
    h.get_by_label(view).click();
    h.run_steps(2);
    h.get_by_label("smooth lines").click();
    h.run_steps(2);
    assert!(smooth_lines(&h.ctx), "on after a click");
    if h.query_by_label("smooth lines").is_none() {
        h.get_by_label(view).click();
        h.run_steps(2);
    }
    h.get_by_label("smooth lines").click();
    h.run_steps(2);
    assert!(!smooth_lines(&h.ctx), "off after another");
}
