//! The crosshair readout across the linked plots (issue 19 §5, PlotJuggler's tracker):
//! hovering any plot reads every drawn trace of every plot at the stored sample nearest
//! the hovered time, the sample itself (not the envelope's mean); a hidden trace leaves
//! the readout; leaving the plots clears it; the View menu turns it off.

mod gui_support;

use adaptune::gui::AdaptuneApp;
use adaptune::gui::history::Series;
use adaptune::gui::plots::defs::PLOTS;
use adaptune::gui::plots::{VIEW_MENU_LABEL, legend_name};
use eframe::egui;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{app, harness_sized};

/// The window at the bench's size, `seconds` into a Table 2 run.
fn running_for(seconds: u64) -> Harness<'static, AdaptuneApp> {
    let mut h = harness_sized(app(false), [1600.0, 1000.0]);
    // A second at a time with a frame between, as the window drains its telemetry.
    for _ in 0..seconds {
        h.state_mut().session.step_backend(1000).expect("steps");
        h.run_steps(1);
    }
    h.run_steps(3);
    assert_eq!(h.state().session.dropped_samples_total, 0);
    h
}

/// The frame of plot `index` (in the order of [`PLOTS`]) in the last frame.
fn frame(h: &Harness<'static, AdaptuneApp>, index: usize) -> egui::Rect {
    h.state().plots.last_labels[index].0
}

/// Hovers `share` of the way across plot `index`; returns the time under the pointer.
fn hover(h: &mut Harness<'static, AdaptuneApp>, index: usize, share: f32) -> f64 {
    let f = frame(h, index);
    let (x0, x1) = h.state().plots.view_s();
    h.hover_at(egui::pos2(f.left() + share * f.width(), f.center().y));
    h.run_steps(2);
    x0 + f64::from(share) * (x1 - x0)
}

/// 25 s in: the follow window (20 s) is full of data.
fn running() -> Harness<'static, AdaptuneApp> {
    running_for(25)
}

fn index_of(id: &str) -> usize {
    PLOTS.iter().position(|p| p.id == id).expect("a plot")
}

#[test]
fn hovering_one_plot_reads_every_trace_of_every_plot_at_one_sample() {
    let mut h = running();
    let t_hover = hover(&mut h, index_of("torque"), 0.6);
    let readout = h.state().plots.last_readout.clone().expect("a readout");
    // Within half a sample (1 kHz) of the hovered time, and float rounding.
    assert!(
        (readout.t_s - t_hover).abs() <= 0.6e-3,
        "read at {} s, hovered at {t_hover} s",
        readout.t_s
    );
    // The sample read, found apart from the readout: the stored row nearest in time.
    let history = &h.state().session.history;
    let row = history
        .rows((t_hover - 0.05, t_hover + 0.05), None)
        .min_by(|a, b| {
            (a.t_session_s - readout.t_s)
                .abs()
                .total_cmp(&(b.t_session_s - readout.t_s).abs())
        })
        .expect("rows there");
    assert_eq!(row.t_session_s, readout.t_s, "a stored sample's own time");
    assert_eq!(readout.plots.len(), PLOTS.len(), "every plot reads");
    let mut traces = 0;
    for (def, plot) in PLOTS.iter().zip(&readout.plots) {
        assert_eq!(plot.plot_id, def.id);
        let drawn: Vec<_> = def
            .traces
            .iter()
            .filter(|t| !t.name.contains("twin"))
            .collect();
        assert_eq!(
            plot.values.iter().map(|v| v.name).collect::<Vec<_>>(),
            drawn.iter().map(|t| t.name).collect::<Vec<_>>(),
            "{}: each drawn trace once (no twin beside the simulated arm)",
            def.id
        );
        for (v, t) in plot.values.iter().zip(&drawn) {
            let stored = f64::from(row.values[t.series as usize]);
            let want = if def.is_log() {
                10f64.powf(stored)
            } else {
                stored
            };
            assert!(
                (v.value - want).abs() <= 1e-9 * want.abs().max(1.0),
                "{} {}: read {}, the sample holds {want}",
                def.id,
                t.name,
                v.value
            );
            assert!(v.text.starts_with(&format!("{} = ", t.name)), "{}", v.text);
            traces += 1;
        }
    }
    assert_eq!(traces, 16, "q, qd, e, m̂, τ, cond, λmin, R, WΘ − N");
    // The torque chatters: the readout is the sample, not the moving mean of its band.
    let tau1 = f64::from(row.values[Series::Tau1Nm as usize]);
    let around: Vec<f64> = history
        .rows((readout.t_s - 0.05, readout.t_s + 0.05), None)
        .map(|r| f64::from(r.values[Series::Tau1Nm as usize]))
        .collect();
    let mean = around.iter().sum::<f64>() / around.len() as f64;
    assert!(
        (tau1 - mean).abs() > 1e-3,
        "τ1 chatters here ({tau1} against a mean of {mean})"
    );
}

#[test]
fn hovering_another_plot_reads_at_its_own_time_on_every_plot() {
    let mut h = running();
    let early = hover(&mut h, index_of("tracking"), 0.2);
    let a = h.state().plots.last_readout.clone().expect("a readout");
    let late = hover(&mut h, index_of("w_err"), 0.9);
    let b = h.state().plots.last_readout.clone().expect("a readout");
    assert!(early < late);
    assert!(a.t_s < b.t_s, "{} then {}", a.t_s, b.t_s);
    assert!((b.t_s - late).abs() < 0.05, "{} against {late}", b.t_s);
}

#[test]
fn a_hidden_trace_leaves_the_readout_and_leaving_the_plots_clears_it() {
    let mut h = running();
    let tau1 = legend_name(Series::Tau1Nm).expect("τ1 has a legend entry");
    h.get_by_label(&tau1).click();
    h.run_steps(2);
    hover(&mut h, index_of("torque"), 0.5);
    let readout = h.state().plots.last_readout.clone().expect("a readout");
    let torque = &readout.plots[index_of("torque")];
    assert_eq!(
        torque.values.iter().map(|v| v.name).collect::<Vec<_>>(),
        ["τ2"],
        "τ1 is hidden"
    );
    // Off the plots, over the controls on the left.
    h.hover_at(egui::pos2(20.0, 500.0));
    h.run_steps(2);
    assert!(h.state().plots.last_readout.is_none(), "no plot hovered");
}

#[test]
fn no_readout_where_the_plots_show_no_data() {
    // 3 s in, the 20 s follow window is mostly empty on the right.
    let mut h = running_for(3);
    let newest = h.state().session.history.latest_t_s();
    let t = hover(&mut h, index_of("masses"), 0.5);
    assert!(
        t > newest + 1.0,
        "hovering past the data: {t} s > {newest} s"
    );
    assert!(h.state().plots.last_readout.is_none());
    hover(&mut h, index_of("masses"), 0.05);
    assert!(h.state().plots.last_readout.is_some(), "over the data");
}

#[test]
fn the_view_menu_turns_the_readout_off() {
    let mut h = running();
    h.get_by_label(VIEW_MENU_LABEL).click();
    h.run_steps(2);
    h.get_by_label("crosshair readout").click();
    h.run_steps(2);
    assert!(!h.state().plots.tracker);
    // Close the menu by clicking the plots (not Escape: that is the E-STOP).
    let f = frame(&h, 0);
    h.hover_at(f.center());
    h.run_steps(2);
    assert!(
        h.state().plots.last_readout.is_none(),
        "the tracker is off: egui_plot's own hover label instead"
    );
}
