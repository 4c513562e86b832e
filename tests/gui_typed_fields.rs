//! The gains' typed fields at the bench (issue 19 §1, §3, §5): only Enter or Tab sends a
//! typed value; Escape is the E-STOP and discards the edit, so the key that stops the arm
//! never arms a gain; a click elsewhere keeps the edit unsent (amber) until Enter or
//! Escape; a field holds at most a number's characters; "-0" is stored as 0.
//!
//! Every numeric gain's field is tried. egui_kittest's key events need not match a real
//! window's: `tests/gui/typed-fields-xdotool.sh` repeats the E-STOP case in the window.

mod gui_support;

use adaptune::backend::{Command, FaultCause, RunState};
use adaptune::control::{Gain, GainId, Gains};
use adaptune::gui::AdaptuneApp;
use adaptune::gui::gains_panel::{FIELD_CHAR_LIMIT, UNSENT_EDIT, field_name};
use adaptune::gui::session::fmt_num;
use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, another_value, app, harness, numeric_gains};

fn settle(h: &mut Harness<'static, AdaptuneApp>) {
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
}

/// Clicks into a gain's field and types `text` there, without Enter.
fn type_without_enter(h: &mut Harness<'static, AdaptuneApp>, id: GainId, text: &str) {
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .focus();
    h.run_steps(1);
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .set_text_value_accesskit(text);
    h.run_steps(1);
}

fn field_text(h: &Harness<'static, AdaptuneApp>, id: GainId) -> String {
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .value()
        .unwrap_or_default()
}

/// Clicks a label that takes no input, as a user clicks beside a field.
fn click_elsewhere(h: &mut Harness<'static, AdaptuneApp>) {
    h.get_by_label("Backend events").click();
    h.run_steps(1);
}

fn assert_nothing_sent(h: &Harness<'static, AdaptuneApp>, id: GainId, log_before: usize) {
    let session = &h.state().session;
    assert_eq!(
        session.gain_log.len(),
        log_before,
        "{}: nothing was sent; log: {:?}",
        id.key(),
        session
            .gain_log
            .iter()
            .map(|e| e.summary())
            .collect::<Vec<_>>()
    );
    assert_eq!(
        session.desired,
        session.confirmed,
        "{}: nothing waits to be sent",
        id.key()
    );
}

/// Exactly one change, of `id` alone, to `typed`, was applied.
fn assert_sent_once(h: &Harness<'static, AdaptuneApp>, id: GainId, log_before: usize, typed: f64) {
    let session = &h.state().session;
    assert_eq!(
        session.gain_log.len(),
        log_before + 1,
        "{}: sent once",
        id.key()
    );
    let entry = session.gain_log.back().expect("entry");
    assert_eq!(entry.changes.len(), 1, "{}", entry.summary());
    assert_eq!(entry.changes[0].id, id);
    assert_eq!(session.confirmed.get(id), Some(typed), "{}", id.key());
}

#[test]
fn escape_in_every_gain_field_estops_and_sends_nothing_typed() {
    let mut h = harness(app(false));
    for id in numeric_gains() {
        let before = h.state().session.confirmed;
        let log_before = h.state().session.gain_log.len();
        let old = before.get(id).expect("gain");
        let typed = another_value(id, old);
        type_without_enter(&mut h, id, &typed.to_string());
        h.key_press(egui::Key::Escape);
        settle(&mut h);
        let session = &h.state().session;
        assert_eq!(session.state, RunState::Faulted, "{}: E-STOP", id.key());
        assert_eq!(session.fault, Some(FaultCause::EStop), "{}", id.key());
        assert_nothing_sent(&h, id, log_before);
        assert_eq!(h.state().session.confirmed, before, "{}", id.key());
        assert_eq!(h.state().gains.unsent_edit(id), None, "{}", id.key());
        assert_eq!(
            field_text(&h, id),
            fmt_num(old),
            "{}: shows the value in force",
            id.key()
        );
        // Clear fault, then Start: the new epoch runs with the gains in force before.
        h.get_by_label("Clear fault").click();
        settle(&mut h);
        h.state_mut().session.command(Command::Start, "start");
        settle(&mut h);
        h.state_mut().session.step_backend(20).expect("steps");
        settle(&mut h);
        assert_eq!(h.state().session.state, RunState::Running, "{}", id.key());
        assert_eq!(h.state().session.confirmed, before, "{}", id.key());
        assert_nothing_sent(&h, id, log_before);
    }
}

#[test]
fn a_click_elsewhere_keeps_every_field_unsent_until_enter() {
    let mut h = harness(app(false));
    for id in numeric_gains() {
        let old = h.state().session.confirmed.get(id).expect("gain");
        let typed = another_value(id, old);
        let log_before = h.state().session.gain_log.len();
        type_without_enter(&mut h, id, &typed.to_string());
        click_elsewhere(&mut h);
        settle(&mut h);
        assert_nothing_sent(&h, id, log_before);
        assert_eq!(
            h.state().gains.unsent_edit(id),
            Some(typed.to_string().as_str()),
            "{}: the edit stays, unsent",
            id.key()
        );
        let _ = h.get_by_label(UNSENT_EDIT);
        // Back into the field, and Enter sends exactly that gain.
        h.get_by_role_and_label(Role::TextInput, &field_name(id))
            .focus();
        h.run_steps(1);
        h.key_press(egui::Key::Enter);
        settle(&mut h);
        assert_sent_once(&h, id, log_before, typed);
        assert_eq!(h.state().gains.unsent_edit(id), None, "{}", id.key());
        assert!(h.query_by_label(UNSENT_EDIT).is_none(), "{}", id.key());
    }
}

#[test]
fn tab_sends_the_typed_value_of_every_field() {
    let mut h = harness(app(false));
    for id in numeric_gains() {
        let old = h.state().session.confirmed.get(id).expect("gain");
        let typed = another_value(id, old);
        let log_before = h.state().session.gain_log.len();
        type_without_enter(&mut h, id, &typed.to_string());
        h.key_press(egui::Key::Tab);
        settle(&mut h);
        assert_sent_once(&h, id, log_before, typed);
    }
}

#[test]
fn escape_also_discards_an_edit_left_unsent_by_a_click_elsewhere() {
    let mut h = harness(app(false));
    let id = GainId::new(Gain::Omega2, 0);
    let log_before = h.state().session.gain_log.len();
    let before = h.state().session.confirmed;
    type_without_enter(&mut h, id, "12");
    click_elsewhere(&mut h);
    assert_eq!(h.state().gains.unsent_edit(id), Some("12"));
    h.key_press(egui::Key::Escape);
    settle(&mut h);
    assert_eq!(h.state().session.fault, Some(FaultCause::EStop));
    assert_eq!(h.state().gains.unsent_edit(id), None);
    // Enter in the field afterwards has nothing to send.
    h.get_by_role_and_label(Role::TextInput, &field_name(id))
        .focus();
    h.run_steps(1);
    h.key_press(egui::Key::Enter);
    settle(&mut h);
    assert_nothing_sent(&h, id, log_before);
    assert_eq!(h.state().session.confirmed, before);
}

#[test]
fn a_gain_field_holds_at_most_a_numbers_characters() {
    let mut h = harness(app(false));
    let id = GainId::from(Gain::Kr2);
    let huge = "7".repeat(5000);
    type_without_enter(&mut h, id, &huge);
    let text = field_text(&h, id);
    assert!(
        text.chars().count() <= FIELD_CHAR_LIMIT,
        "the field holds {} characters",
        text.chars().count()
    );
    assert!(FIELD_CHAR_LIMIT >= "-1.2345678901234567e-300".len());
}

#[test]
fn minus_zero_is_stored_and_logged_as_zero() {
    let mut h = harness(app(false));
    let id = GainId::from(Gain::Kr1);
    assert_ne!(Gains::<2>::default().get(id), Some(0.0));
    let log_before = h.state().session.gain_log.len();
    type_without_enter(&mut h, id, "-0");
    h.key_press(egui::Key::Enter);
    settle(&mut h);
    let session = &h.state().session;
    assert_eq!(session.gain_log.len(), log_before + 1);
    let value = session.confirmed.get(id).expect("gain");
    assert!(value == 0.0 && value.is_sign_positive(), "{value:?}");
    let summary = session.gain_log.back().expect("entry").summary();
    assert!(!summary.contains("-0"), "{summary}");
}
