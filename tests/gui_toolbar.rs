//! The toolbar stays in reach (issue 19 §5): at 1280×800 and 1600×1000, with the Help,
//! Sweep, Tune and Replay windows all open (even dragged up onto it), no window covers the
//! E-STOP, Pause, Stop or Reset, and a click on the E-STOP reaches it.

mod gui_support;

use adaptune::backend::{FaultCause, RunState};
use adaptune::gui::AdaptuneApp;
use adaptune::gui::help::HELP_TITLE;
use adaptune::gui::replay_view::REPLAY_TITLE;
use adaptune::gui::run_panel::ESTOP_LABEL;
use adaptune::gui::tune_panel::TUNE_TITLE;
use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, app, harness_sized};

const SIZES: [[f32; 2]; 2] = [[1280.0, 800.0], [1600.0, 1000.0]];
const TOOLBAR_BUTTONS: [&str; 4] = [ESTOP_LABEL, "Pause", "Stop", "Reset"];

fn open_every_window(h: &mut Harness<'static, AdaptuneApp>) {
    let state = h.state_mut();
    state.help.open = true;
    state.sweep.open = true;
    state.tune.open = true;
    state.replay.open = true;
    h.run_steps(4);
}

/// The layer on top at each toolbar button's centre is not a floating window.
fn assert_toolbar_uncovered(h: &Harness<'static, AdaptuneApp>, what: &str) {
    for label in TOOLBAR_BUTTONS {
        let centre = h.get_by_label(label).rect().center();
        let layer = h.ctx.layer_id_at(centre).expect("a layer");
        assert_eq!(
            layer.order,
            egui::Order::Background,
            "{what}: {label} at {centre:?} is under {layer:?}"
        );
    }
}

#[test]
fn no_window_covers_the_toolbar_at_the_bench_sizes() {
    for size in SIZES {
        let mut h = harness_sized(app(false), size);
        h.run_steps(2);
        open_every_window(&mut h);
        assert_toolbar_uncovered(&h, &format!("{size:?}, windows where they open"));
        // Each window dragged by its title bar to the top-left corner stays below.
        for title in [HELP_TITLE, "Sweep", TUNE_TITLE, REPLAY_TITLE] {
            drag_up(&mut h, title, size);
        }
        assert_toolbar_uncovered(&h, &format!("{size:?}, windows dragged up"));
        h.get_by_label(ESTOP_LABEL).click();
        h.run_steps(2);
        h.state_mut().session.sync(SYNC).expect("backend answers");
        h.run_steps(1);
        let session = &h.state().session;
        assert_eq!(
            session.state,
            RunState::Faulted,
            "{size:?}: the click reached E-STOP"
        );
        assert_eq!(session.fault, Some(FaultCause::EStop));
    }
}

/// Drags a window by its title bar towards the top-left corner.
fn drag_up(h: &mut Harness<'static, AdaptuneApp>, title: &str, size: [f32; 2]) {
    let from = h
        .query_all_by_label(title)
        .next()
        .unwrap_or_else(|| panic!("{size:?}: the {title} window is open"))
        .rect()
        .center();
    h.drag_at(from);
    h.run_steps(1);
    for step in 1..=4 {
        let to = from.lerp(egui::pos2(5.0, 5.0), step as f32 / 4.0);
        h.hover_at(to);
        h.run_steps(1);
    }
    h.drop_at(egui::pos2(5.0, 5.0));
    h.run_steps(2);
}

/// Each window alone (so no other is on top of its title bar), dragged up, stays below.
#[test]
fn each_window_dragged_up_alone_stays_below_the_toolbar() {
    let size = SIZES[0];
    for title in [HELP_TITLE, "Sweep", TUNE_TITLE, REPLAY_TITLE] {
        let mut h = harness_sized(app(false), size);
        h.run_steps(2);
        let state = h.state_mut();
        match title {
            HELP_TITLE => state.help.open = true,
            "Sweep" => state.sweep.open = true,
            TUNE_TITLE => state.tune.open = true,
            _ => state.replay.open = true,
        }
        h.run_steps(4);
        drag_up(&mut h, title, size);
        assert_toolbar_uncovered(&h, &format!("{title} alone, dragged up"));
    }
}
