//! The gain history inside the right panel (issue 19 §5): the mouse wheel over it scrolls
//! the panel, not the list inside it, and the newest entry stays in view when a change
//! arrives.

mod gui_support;

use adaptune::control::{Gain, GainId};
use adaptune::gui::AdaptuneApp;
use adaptune::gui::gain_history::revert_label;
use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, app, harness_sized};

fn change_kr2(h: &mut Harness<'static, AdaptuneApp>, value: f64) {
    h.state_mut()
        .session
        .request_gains(vec![(GainId::from(Gain::Kr2), value)]);
    h.run_steps(1);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
}

/// Where the newest entry sits below the history's heading (points).
fn newest_below_heading(h: &Harness<'static, AdaptuneApp>) -> f32 {
    let n = h.state().session.gain_log.len();
    let heading = h
        .get_by_label(&format!("Gain history ({n} changes)"))
        .rect();
    h.get_by_label(&revert_label(n - 1)).rect().top() - heading.top()
}

fn wheel_down(h: &mut Harness<'static, AdaptuneApp>, at: egui::Pos2) {
    h.hover_at(at);
    h.run_steps(1);
    h.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, -120.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Unknown,
        modifiers: egui::Modifiers::NONE,
    });
    h.run_steps(3);
}

#[test]
fn the_wheel_over_the_gain_history_scrolls_the_panel_and_the_newest_entry_stays_in_view() {
    let mut h = harness_sized(app(false), [1600.0, 1000.0]);
    for i in 0..30 {
        change_kr2(&mut h, 6.0 + f64::from(i));
    }
    let before = newest_below_heading(&h);
    let over_list = h.get_by_label(&revert_label(29)).rect().center();
    wheel_down(&mut h, over_list);
    assert_eq!(
        newest_below_heading(&h),
        before,
        "the list inside did not scroll"
    );
    // Scrolled down to the oldest entry (as its scroll bar would), then a new change
    // brings the newest back to the top.
    h.get_by_label(&revert_label(0)).scroll_to_me();
    h.run_steps(3);
    let scrolled = newest_below_heading(&h);
    assert!(
        scrolled < before - 20.0,
        "scrolled to the oldest: {scrolled} vs {before}"
    );
    change_kr2(&mut h, 100.0);
    h.run_steps(2);
    assert_eq!(
        newest_below_heading(&h),
        before,
        "a new entry shows at the top of the list"
    );
}
