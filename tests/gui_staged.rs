//! Staged gain changes and the CAN arm's drag stop (issue 19 §5): with "apply together"
//! on, drags and typed values are staged (amber dots, nothing sent) and Apply sends them
//! as one SetGains with one history entry; the E-STOP sends nothing staged; a sent gain's
//! dot is amber until the backend's confirmation arrives; on a CAN arm a drag that
//! crosses the stability warning stops at the line until "Allow", and a typed value past
//! it waits for "Send anyway"; on the simulated arm nothing stops.

mod gui_support;

use adaptune::backend::{FaultCause, Pacing, RunState};
use adaptune::control::{Gain, GainId, Gains};
use adaptune::gui::AdaptuneApp;
use adaptune::gui::gains_panel::{
    ALLOW_LABEL, APPLY_TOGETHER_LABEL, CONFIRM_CANCEL, allow_question, applied_dot_label,
    apply_label, field_name, pending_dot_label, staged_dot_label,
};
use adaptune::gui::plant_panel::{CONNECT_LABEL, CanLink, VIRTUAL_CAN_LABEL};
use adaptune::gui::session::fmt_num;
use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, app, frames_until};
use std::time::Duration;

/// Frames 1/120 s apart, as a fast window draws them.
const FRAME_S: f32 = 1.0 / 120.0;

fn kr2() -> GainId {
    GainId::from(Gain::Kr2)
}

fn harness(app: AdaptuneApp) -> Harness<'static, AdaptuneApp> {
    let mut h = Harness::builder()
        .with_size([1800.0, 2600.0])
        .with_step_dt(FRAME_S)
        .with_context_setup(adaptune::gui::style::install)
        .build_ui_state(|ui, app: &mut AdaptuneApp| app.show(ui), app);
    h.run_steps(2);
    h
}

fn settle(h: &mut Harness<'static, AdaptuneApp>) {
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
}

fn press(pos: egui::Pos2, pressed: bool) -> egui::Event {
    egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    }
}

/// Drags a gain's slider `dx_px` to the right in `frames` frames, and lets go.
fn drag(h: &mut Harness<'static, AdaptuneApp>, id: GainId, dx_px: f32, frames: usize) {
    let rect = h.get_by_role_and_label(Role::Slider, &id.symbol()).rect();
    let start = egui::pos2(rect.left() + 0.1 * rect.width(), rect.center().y);
    h.event(egui::Event::PointerMoved(start));
    h.event(press(start, true));
    h.run_steps(1);
    for f in 1..=frames {
        let x = dx_px * f as f32 / frames as f32;
        h.event(egui::Event::PointerMoved(start + egui::vec2(x, 0.0)));
        h.run_steps(1);
    }
    h.event(press(start + egui::vec2(dx_px, 0.0), false));
    h.run_steps(2);
}

/// Types `text` into a gain's field, then presses `key` (Enter or Tab).
fn type_and(h: &mut Harness<'static, AdaptuneApp>, id: GainId, text: &str, key: egui::Key) {
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .focus();
    h.run_steps(1);
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .set_text_value_accesskit(text);
    h.run_steps(1);
    h.key_press(key);
    h.run_steps(1);
}

fn field_text(h: &Harness<'static, AdaptuneApp>, id: GainId) -> String {
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .value()
        .unwrap_or_default()
}

/// The three changes of the staged tests: Kr2 by a drag, ω2 typed with Enter, Kr1 typed
/// with Tab.
fn stage_three(h: &mut Harness<'static, AdaptuneApp>) -> [(GainId, f64); 3] {
    let (omega2, kr1) = (GainId::from(Gain::Omega2), GainId::from(Gain::Kr1));
    drag(h, kr2(), 40.0, 20);
    type_and(h, omega2, "2", egui::Key::Enter);
    type_and(h, kr1, "12", egui::Key::Tab);
    let staged = h.state().gains.staging.value(kr2()).expect("Kr2 staged");
    assert!(staged > 5.0, "the drag staged Kr2 = {staged}");
    [(kr2(), staged), (omega2, 2.0), (kr1, 12.0)]
}

#[test]
fn apply_together_stages_three_changes_and_sends_them_as_one() {
    let mut h = harness(app(false));
    let before = h.state().session.confirmed;
    let log_before = h.state().session.gain_log.len();
    let applied_before = applied_lines(&h);
    h.get_by_label(APPLY_TOGETHER_LABEL).click();
    h.run_steps(1);
    let staged = stage_three(&mut h);
    // Nothing reached the backend, even after it ran on.
    settle(&mut h);
    h.state_mut().session.step_backend(20).expect("steps");
    h.run_steps(1);
    let s = &h.state().session;
    assert_eq!(s.confirmed, before, "nothing staged was sent");
    assert_eq!(s.desired, before, "nothing staged is even asked for");
    assert_eq!(s.gain_log.len(), log_before);
    for (id, v) in staged {
        let _ = h.get_by_label(&staged_dot_label(id));
        assert_eq!(
            field_text(&h, id),
            fmt_num(v),
            "{} shows its staged value",
            id
        );
    }
    assert_eq!(
        h.query_all_by_label_contains("staged, not sent: Apply sends it")
            .count(),
        3,
        "an amber dot for each staged gain, and no other"
    );
    h.get_by_label(&apply_label(3)).click();
    settle(&mut h);
    let s = &h.state().session;
    assert_eq!(s.gain_log.len(), log_before + 1, "one history entry");
    let entry = s.gain_log.back().expect("entry");
    assert_eq!(entry.changes.len(), 3, "{}", entry.summary());
    for (id, v) in staged {
        assert!(
            entry.changes.iter().any(|c| c.id == id && c.new == v),
            "{id} in {}",
            entry.summary()
        );
        assert_eq!(s.confirmed.get(id), Some(v), "{id} applied");
    }
    assert_eq!(
        applied_lines(&h),
        applied_before + 1,
        "one SetGains applied"
    );
    assert!(h.state().gains.staging.is_empty());
    assert_eq!(
        h.query_all_by_label_contains("staged, not sent: Apply sends it")
            .count(),
        0
    );
}

fn applied_lines(h: &Harness<'static, AdaptuneApp>) -> usize {
    let log = &h.state().session.event_log;
    log.iter()
        .filter(|(_, t)| t.starts_with("applied: "))
        .count()
}

#[test]
fn escape_or_the_switch_off_discards_the_staged_changes_and_sends_nothing() {
    let mut h = harness(app(false));
    let before = h.state().session.confirmed;
    let log_before = h.state().session.gain_log.len();
    h.get_by_label(APPLY_TOGETHER_LABEL).click();
    h.run_steps(1);
    stage_three(&mut h);
    h.key_press(egui::Key::Escape);
    settle(&mut h);
    let s = &h.state().session;
    assert_eq!(s.state, RunState::Faulted);
    assert_eq!(s.fault, Some(FaultCause::EStop));
    assert_eq!(s.confirmed, before, "the E-STOP sent nothing staged");
    assert_eq!(s.gain_log.len(), log_before);
    assert!(h.state().gains.staging.is_empty(), "the staged set is gone");
    assert!(h.query_by_label(&apply_label(3)).is_none());
    // Clear fault, Start: the new epoch runs the gains in force before.
    h.get_by_label("Clear fault").click();
    settle(&mut h);
    h.get_by_label("Start").click();
    settle(&mut h);
    h.state_mut().session.step_backend(20).expect("steps");
    h.run_steps(1);
    assert_eq!(h.state().session.state, RunState::Running);
    assert_eq!(h.state().session.confirmed, before);

    // Staged again, then the switch turned off: dropped, nothing sent.
    stage_three(&mut h);
    h.get_by_label(APPLY_TOGETHER_LABEL).click();
    settle(&mut h);
    assert!(h.state().gains.staging.is_empty());
    assert_eq!(h.state().session.confirmed, before);
    assert_eq!(h.state().session.gain_log.len(), log_before);
}

#[test]
fn a_sent_gain_is_amber_until_its_confirmation_arrives() {
    let mut h = harness(app(false));
    let id = kr2();
    let _ = h.get_by_label(&applied_dot_label(id));
    // The frame that sends it: the backend's answer cannot have been read yet.
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .focus();
    h.run_steps(1);
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .set_text_value_accesskit("7");
    h.run_steps(1);
    // Enter pressed, one frame (`key_press` would run a second frame for its release,
    // which reads the backend's answer).
    h.event(egui::Event::Key {
        key: egui::Key::Enter,
        physical_key: None,
        pressed: true,
        repeat: false,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(1);
    for _ in 0..3 {
        if h.state().session.desired.kr2 == 7.0 {
            break;
        }
        h.run_steps(1);
    }
    assert_eq!(h.state().session.desired.kr2, 7.0, "sent");
    assert_ne!(h.state().session.confirmed.kr2, 7.0, "not confirmed yet");
    let _ = h.get_by_label(&pending_dot_label(id));
    assert!(h.query_by_label(&applied_dot_label(id)).is_none());
    let _ = h.get_by_label("pending");
    // Later frames: amber exactly as long as the confirmation has not been read.
    for _ in 0..3 {
        h.run_steps(1);
        let confirmed = h.state().session.confirmed.kr2 == 7.0;
        assert_eq!(
            h.query_by_label(&pending_dot_label(id)).is_some(),
            !confirmed
        );
    }
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
    assert_eq!(h.state().session.confirmed.kr2, 7.0);
    assert!(h.query_by_label(&pending_dot_label(id)).is_none());
    let _ = h.get_by_label(&applied_dot_label(id));
    let _ = h.get_by_label("confirmed");
}

/// Whether these gains have a stability warning on Kr2, as the panel checks them.
fn kr2_warned(h: &mut Harness<'static, AdaptuneApp>, kr2_value: f64) -> bool {
    let app = h.state_mut();
    let mut gains: Gains<2> = app.session.confirmed;
    gains.kr2 = kr2_value;
    let warnings = app.gains.stability_warnings(&app.session, &gains);
    warnings.iter().any(|w| w.id == kr2())
}

#[test]
fn on_the_virtual_can_arm_a_drag_stops_at_the_warning_line_until_allowed() {
    let mut sim = app(true);
    sim.plant.sim_pacing = Pacing::Stepped;
    let mut h = harness(sim);
    h.get_by_label(VIRTUAL_CAN_LABEL).click();
    h.run_steps(2);
    h.get_by_label(CONNECT_LABEL).click();
    let up = frames_until(&mut h, Duration::from_secs(15), |app| {
        matches!(app.plant.link, CanLink::Connected(_))
    });
    assert!(up, "bring-up: {:?}", h.state().plant.link);
    h.run_steps(2);
    assert!(!kr2_warned(&mut h, 5.0), "Table 2's Kr2 has no warning");
    // A typed value past the line waits for confirmation before it is sent.
    assert!(kr2_warned(&mut h, 500.0));
    type_and(&mut h, kr2(), "500", egui::Key::Enter);
    settle(&mut h);
    assert_eq!(h.state().session.confirmed.kr2, 5.0, "held back");
    let held = h
        .state()
        .gains
        .confirm
        .clone()
        .expect("held for confirmation");
    assert_eq!(held.changes, vec![(kr2(), 500.0)]);
    let _ = h.get_by_label("Not sent yet: the CAN arm is connected");
    h.get_by_label(CONFIRM_CANCEL).click();
    settle(&mut h);
    assert_eq!(h.state().session.confirmed.kr2, 5.0);
    assert!(h.state().gains.confirm.is_none());
    // Three decades to the right: far past the warning.
    drag(&mut h, kr2(), 300.0, 30);
    settle(&mut h);
    let line = h.state().session.confirmed.kr2;
    assert!(line > 5.0, "the drag moved Kr2: {line}");
    assert!(
        !kr2_warned(&mut h, line),
        "stopped before the warning: {line}"
    );
    assert!(
        kr2_warned(&mut h, line * 1.01),
        "stopped at the warning line: {line}"
    );
    let stop = h.state().gains.stop.clone().expect("the stop asks");
    assert_eq!(stop.id, kr2());
    assert!(
        stop.asked > line * 10.0,
        "the drag asked for {}",
        stop.asked
    );
    let _ = h.get_by_label(&allow_question(kr2(), stop.asked));
    assert_eq!(
        h.state().session.gain_log.len(),
        1,
        "one entry for the drag"
    );

    // Allowed: it goes past, to what the drag asked for.
    h.get_by_label(ALLOW_LABEL).click();
    settle(&mut h);
    assert_eq!(h.state().session.confirmed.kr2, stop.asked);
    assert!(h.state().gains.stop.is_none());
}

#[test]
fn on_the_simulated_arm_a_drag_does_not_stop_at_the_warning() {
    let mut h = harness(app(true));
    drag(&mut h, kr2(), 300.0, 30);
    settle(&mut h);
    let kr2_now = h.state().session.confirmed.kr2;
    assert!(kr2_warned(&mut h, kr2_now), "past the warning: {kr2_now}");
    assert!(h.state().gains.stop.is_none());
    assert!(h.query_by_label(ALLOW_LABEL).is_none());
}
