//! Shared fixtures of the GUI tests: the shipped Table 2 preset, the app on a stepped
//! backend, and the kittest harness around it.

#![allow(dead_code)]

use adaptune::backend::{Command, EndAction, Pacing};
use adaptune::config::scenario_from_str;
use adaptune::control::{GainId, Scale, Shape};
use adaptune::gui::gains_panel::slider_range;
use adaptune::gui::session::TABLE2_PRESET;
use adaptune::gui::{AdaptuneApp, Session};
use egui_kittest::Harness;
use std::time::{Duration, Instant};

/// How long a test waits for the backend to answer.
pub const SYNC: Duration = Duration::from_secs(20);

pub fn table2() -> adaptune::scenario::Scenario<2> {
    scenario_from_str(TABLE2_PRESET, "table2").expect("the shipped preset parses")
}

/// The window's app on a stepped backend; started and 200 periods in unless `idle`.
pub fn app(idle: bool) -> AdaptuneApp {
    let mut session =
        Session::spawn(table2(), Pacing::Stepped, EndAction::Continue, None).expect("spawn");
    if !idle {
        session.command(Command::Start, "start");
        session.step_backend(200).expect("steps");
    }
    AdaptuneApp::new(session)
}

/// A tall window, so every panel is laid out without scrolling.
pub fn harness(app: AdaptuneApp) -> Harness<'static, AdaptuneApp> {
    harness_sized(app, [1800.0, 2300.0])
}

/// The window at a given size, with the GUI's fonts and text sizes.
pub fn harness_sized(app: AdaptuneApp, size: [f32; 2]) -> Harness<'static, AdaptuneApp> {
    Harness::builder()
        .with_size(size)
        .with_context_setup(adaptune::gui::style::install)
        .build_ui_state(|ui, app: &mut AdaptuneApp| app.show(ui), app)
}

/// Every gain entry with a slider and a typed field (switches are checkboxes).
pub fn numeric_gains() -> Vec<GainId> {
    GainId::all::<2>()
        .into_iter()
        .filter(|id| id.def().shape != Shape::Switch)
        .collect()
}

/// A value inside the slider's span, different from `current`.
pub fn another_value(id: GainId, current: f64) -> f64 {
    let (lo, hi) = slider_range(id);
    if id.def().shape == Shape::Switch {
        1.0 - current
    } else if id.def().scale == Scale::Log {
        (current * 2.0).min(hi)
    } else if current + 1.0 <= hi {
        current + 1.0
    } else {
        (lo + hi) / 2.0
    }
}

/// Frames (with the backend's events drained in each) until `done` or `wait` has passed,
/// for a backend in real time (the CAN arm).
pub fn frames_until(
    h: &mut Harness<'static, AdaptuneApp>,
    wait: Duration,
    mut done: impl FnMut(&AdaptuneApp) -> bool,
) -> bool {
    let end = Instant::now() + wait;
    loop {
        h.run_steps(1);
        if done(h.state()) {
            return true;
        }
        if Instant::now() > end {
            return false;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}
