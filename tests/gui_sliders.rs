//! Gain sliders for hands at a bench (issue 19 §5): a fast drag sends at most about 20
//! values a second, and its last value when it ends.

mod gui_support;

use adaptune::gui::AdaptuneApp;
use adaptune::gui::gains_panel::DRAG_SEND_INTERVAL_S;
use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, app};

/// Frames 1/120 s apart, as a fast window draws them.
const FRAME_S: f32 = 1.0 / 120.0;

fn press(pos: egui::Pos2, pressed: bool) -> egui::Event {
    egui::Event::PointerButton {
        pos,
        button: egui::PointerButton::Primary,
        pressed,
        modifiers: egui::Modifiers::NONE,
    }
}

#[test]
fn a_fast_drag_sends_at_most_twenty_values_a_second_and_its_last_value() {
    let mut h: Harness<'static, AdaptuneApp> = Harness::builder()
        .with_size([1800.0, 2300.0])
        .with_step_dt(FRAME_S)
        .with_context_setup(adaptune::gui::style::install)
        .build_ui_state(|ui, app: &mut AdaptuneApp| app.show(ui), app(false));
    h.run_steps(2);
    let rect = h.get_by_role_and_label(Role::Slider, "Kr2").rect();
    let y = rect.center().y;
    let start = egui::pos2(rect.left() + 0.1 * rect.width(), y);
    h.event(egui::Event::PointerMoved(start));
    h.event(press(start, true));
    h.run_steps(1);
    // 0.5 s of drag, one pixel a frame.
    let frames = 60;
    let mut sent = 0;
    let mut last = h.state().session.desired.kr2;
    for f in 1..=frames {
        h.event(egui::Event::PointerMoved(start + egui::vec2(f as f32, 0.0)));
        h.run_steps(1);
        let now = h.state().session.desired.kr2;
        if now != last {
            sent += 1;
            last = now;
        }
    }
    let drag_s = f64::from(frames as f32 * FRAME_S);
    let most = (drag_s / DRAG_SEND_INTERVAL_S).ceil() as usize + 1;
    assert!(
        (2..=most).contains(&sent),
        "{sent} values sent in a {drag_s} s drag (at most {most})"
    );
    // The drag's last value goes when it ends, and is the one applied.
    let end = start + egui::vec2(frames as f32, 0.0);
    h.event(press(end, false));
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
    let want = adaptune::gui::gain_slider::dragged_value(
        adaptune::control::GainId::from(adaptune::control::Gain::Kr2),
        5.0,
        f64::from(frames as f32),
        false,
    );
    let s = &h.state().session;
    assert!(
        (s.confirmed.kr2 / want - 1.0).abs() < 0.02,
        "the last value of the drag is applied: {} (about {want})",
        s.confirmed.kr2
    );
    assert_eq!(s.gain_log.len(), 1, "one entry for the drag");
}

/// Every gain's slider rail is at least 120 px long at the bench sizes (at 1280×800 it
/// takes a line of its own), so a pixel is never a big step.
#[test]
fn every_slider_track_is_at_least_120_px_at_the_bench_sizes() {
    for size in [[1280.0, 800.0], [1600.0, 1000.0]] {
        let mut h = gui_support::harness_sized(app(false), size);
        h.run_steps(3);
        for id in adaptune::control::GainId::all::<2>()
            .into_iter()
            .filter(|id| id.def().shape != adaptune::control::Shape::Switch)
        {
            let rect = h.get_by_role_and_label(Role::Slider, &id.symbol()).rect();
            assert!(
                rect.width() >= adaptune::gui::gains_panel::MIN_RAIL_PX - 0.5,
                "{size:?}: the {} slider is {} px",
                id.key(),
                rect.width()
            );
        }
    }
}
