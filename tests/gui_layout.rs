//! The window's layout at the bench's sizes (egui_kittest, no display): at 1280×800 and
//! 1600×1000 the plots stay whole, beside the panels and inside the window, nothing is
//! cut at the window's edge, the E-STOP never moves whatever the run state, the gain rows
//! line up in columns, no text is smaller than 11 px, the plots' toolbar is one row and
//! no plot title is cut.

mod gui_support;

use adaptune::backend::{Command, RunState};
use adaptune::gui::AdaptuneApp;
use adaptune::gui::run_panel::ESTOP_LABEL;
use eframe::egui;
use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{Queryable as _, by};
use gui_support::{SYNC, app, harness_sized};

const SIZES: [[f32; 2]; 2] = [[1280.0, 800.0], [1600.0, 1000.0]];

fn settle(h: &mut Harness<'static, AdaptuneApp>) {
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(2);
}

#[test]
fn the_plots_stay_whole_beside_the_panels_at_the_bench_sizes() {
    for size in SIZES {
        let mut h = harness_sized(app(false), size);
        h.run_steps(3);
        let window = egui::Rect::from_min_size(egui::Pos2::ZERO, size.into());
        let state = h.state();
        let frames: Vec<egui::Rect> = state.plots.last_labels.iter().map(|(f, _)| *f).collect();
        assert_eq!(frames.len(), 8, "{size:?}: every plot drawn");
        let panels = [state.panel_rects.controls, state.panel_rects.details];
        for f in &frames {
            assert!(
                f.width() > 150.0 && f.height() > 60.0,
                "{size:?}: a usable plot {f:?}"
            );
            assert!(
                window.contains_rect(*f),
                "{size:?}: plot {f:?} inside the window"
            );
            for p in panels.iter().flatten() {
                assert!(
                    !p.intersects(*f),
                    "{size:?}: plot {f:?} under a panel {p:?}"
                );
            }
        }
        for (i, a) in frames.iter().enumerate() {
            for b in &frames[i + 1..] {
                assert!(!a.intersects(*b), "{size:?}: plots overlap: {a:?} {b:?}");
            }
        }
        // Nothing sticks out of the window (a label cut at the right edge, a panel
        // widened by its content). The text inside a field scrolls within it: skip runs.
        for node in
            h.query_all(by().predicate(|n| n.bounding_box().is_some() && n.role() != Role::TextRun))
        {
            let r = node.rect();
            assert!(
                r.max.x <= size[0] + 0.5 && r.min.x >= -0.5,
                "{size:?}: {node:?} at {r:?} is cut at the window's edge"
            );
        }
    }
}

#[test]
fn the_estop_stays_where_it_is_in_every_run_state() {
    let mut h = harness_sized(app(true), [1280.0, 800.0]);
    let mut seen = Vec::new();
    let mut record = |h: &Harness<'static, AdaptuneApp>| {
        let state = h.state().session.state;
        let rect = h.get_by_label(ESTOP_LABEL).rect();
        seen.push((state, rect));
    };
    record(&h);
    for command in [
        Command::Start,
        Command::Pause,
        Command::Stop,
        Command::EStop,
    ] {
        h.state_mut().session.command(command, "test");
        settle(&mut h);
        record(&h);
    }
    let states: Vec<RunState> = seen.iter().map(|(s, _)| *s).collect();
    assert_eq!(
        states,
        [
            RunState::Idle,
            RunState::Running,
            RunState::Paused,
            RunState::Stopped,
            RunState::Faulted
        ]
    );
    for (state, rect) in &seen {
        assert_eq!(*rect, seen[0].1, "the E-STOP moved when {state:?}");
    }
}

#[test]
fn the_gain_rows_line_up_in_columns() {
    for size in SIZES {
        let mut h = harness_sized(app(false), size);
        h.run_steps(2);
        let lefts = |h: &Harness<'static, AdaptuneApp>, role: Role, f: &dyn Fn(&str) -> bool| {
            h.query_all(
                by().role(role)
                    .predicate(|n| f(n.label().as_deref().unwrap_or(""))),
            )
            .map(|n| n.rect().min.x)
            .collect::<Vec<f32>>()
        };
        let defs = lefts(&h, Role::Button, &|l| l == "def");
        assert!(
            defs.len() >= 15,
            "{size:?}: a def button per gain: {defs:?}"
        );
        assert!(
            defs.iter().all(|x| (x - defs[0]).abs() < 0.5),
            "{size:?}: def buttons in one column: {defs:?}"
        );
        let fields = lefts(&h, Role::TextInput, &|l| l.ends_with(" value"));
        assert!(fields.len() >= 15, "{size:?}: {fields:?}");
        assert!(
            fields.iter().all(|x| (x - fields[0]).abs() < 0.5),
            "{size:?}: typed fields in one column: {fields:?}"
        );
    }
}

#[test]
fn no_text_is_smaller_than_eleven_pixels() {
    let mut h = harness_sized(app(false), [1280.0, 800.0]);
    h.run_steps(2);
    let style = h.ctx.global_style();
    for (text_style, font) in &style.text_styles {
        assert!(font.size >= 11.0, "{text_style:?} is {} px", font.size);
    }
    const { assert!(adaptune::gui::plots::markers::LABEL_SIZE >= 11.0) };
}

#[test]
fn the_plot_toolbar_is_one_row_and_no_plot_title_is_cut() {
    for size in SIZES {
        let mut h = harness_sized(app(false), size);
        settle(&mut h);
        let labels = [
            "follow",
            "freeze view",
            "show all",
            adaptune::gui::plots::VIEW_MENU_LABEL,
            "Export",
            "Replay…",
        ];
        let rows: Vec<(&str, f32)> = labels
            .iter()
            .map(|l| (*l, h.get_by_label(l).rect().center().y))
            .collect();
        for (label, y) in &rows {
            assert!(
                (y - rows[0].1).abs() < 4.0,
                "{size:?}: {label} is on another row than follow: {rows:?}"
            );
        }
        assert_eq!(
            h.state().plots.last_titles_cut,
            Vec::<&str>::new(),
            "{size:?}: plot titles cut"
        );
    }
}
