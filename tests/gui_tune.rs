//! The Tune window (issue 24 §3), driven by egui_kittest against a real backend: it opens
//! from the toolbar with the gain table's ranges and the live run's figures, runs a small
//! tune to the end with its convergence plot and result table, Apply sends exactly one
//! SetGains with one "from tune" history entry, Cancel stops a long tune and keeps the
//! best so far, bad fields say why beside them and disable Run, and on the CAN arm Apply
//! asks first.

mod gui_support;

use adaptune::backend::{Command, EndAction, Pacing};
use adaptune::gui::tune_panel::{
    APPLY_LABEL, CANCEL_LABEL, CONFIRM_HEADING, CONFIRM_LABEL, RUN_LABEL, TUNE_BUTTON, TUNE_SOURCE,
    TUNE_TITLE, TunePanel,
};
use adaptune::gui::tune_plots::{RESULT_HEADING, TuneResult};
use adaptune::gui::tune_setup::TuneSetup;
use adaptune::gui::{AdaptuneApp, Session};
use adaptune::numfmt::num;
use adaptune::sweep::row::{METRICS, metric_values};
use adaptune::tune::default_axes;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use gui_support::{SYNC, app, harness, table2};
use std::time::Duration;

/// How long a test waits for a small tune on a loaded machine.
const TUNE_WAIT: Duration = Duration::from_secs(180);

/// Only ω1 and Kr1 (6 candidates a generation), two generations of 2 s runs, one
/// requirement that every point meets (so the objective alone ranks them).
fn small(setup: &mut TuneSetup) {
    for g in &mut setup.gains {
        g.on = g.name == "omega1" || g.name == "kr1";
    }
    setup.requirements.truncate(1);
    setup.requirements[0].value_text = "1e6".into();
    setup.budget_text = "13".into();
    setup.duration_s = 2.0;
}

fn the_result(panel: &TunePanel) -> &TuneResult {
    panel.result.as_ref().expect("the tune has a result")
}

fn setup_of(h: &Harness<'static, AdaptuneApp>) -> TuneSetup {
    h.state()
        .tune
        .setup
        .clone()
        .expect("the window made its set-up")
}

#[test]
fn the_window_runs_a_small_tune_shows_the_result_and_apply_makes_one_entry_from_tune() {
    let mut h = harness(app(false));
    h.run_steps(2);
    h.get_by_label(TUNE_BUTTON).click();
    h.run_steps(2);
    assert!(h.state().tune.open, "the toolbar button opens the window");
    h.get_by_label(TUNE_TITLE);
    // Prefilled: the gain table's ranges and the live run's figures.
    let setup = setup_of(&h);
    let axes = default_axes(h.state().session.scenario.algorithm);
    assert_eq!(setup.gains.len(), axes.len());
    for (row, axis) in setup.gains.iter().zip(&axes) {
        assert_eq!(
            (row.lo_text.as_str(), row.hi_text.as_str(), row.log),
            (num(axis.lo).as_str(), num(axis.hi).as_str(), axis.log),
            "{}",
            axis.name
        );
        assert!(
            row.on && row.axis().is_ok(),
            "{}: {:?}",
            axis.name,
            row.axis()
        );
    }
    let live = metric_values(&h.state().session.metrics.finish());
    assert!(!setup.requirements.is_empty(), "rows from the live run");
    for r in &setup.requirements {
        let v = live[r.metric].expect("a live figure");
        assert_eq!(r.value_text, num(v), "{} prefilled", METRICS[r.metric]);
    }
    small(h.state_mut().tune.setup.as_mut().expect("set-up"));
    h.run_steps(2);
    h.get_by_label(RUN_LABEL).click();
    h.run_steps(2);
    assert!(h.state().tune.job.is_some(), "Run started a job");
    h.get_by_label(CANCEL_LABEL);
    assert!(h.state_mut().tune.wait(TUNE_WAIT), "the tune ends");
    h.run_steps(3);
    let r = the_result(&h.state().tune);
    assert_eq!(r.outcome.evaluations.len(), 13, "the whole budget ran");
    assert!(!r.outcome.stopped);
    assert_eq!(r.problem.axes.len(), 2);
    h.get_by_label_contains("convergence: 13 of 13 evaluations");
    h.get_by_label(RESULT_HEADING);
    let expected = {
        let s = h.state();
        the_result(&s.tune).changes_from(&s.session.confirmed)
    };
    assert!(
        !expected.is_empty(),
        "the best point differs from the live gains"
    );
    let before = h.state().session.gain_log.len();
    h.get_by_label(APPLY_LABEL).click();
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
    let session = &h.state().session;
    assert_eq!(
        session.gain_log.len(),
        before + 1,
        "one SetGains, one entry"
    );
    let entry = session.gain_log.back().expect("entry");
    assert_eq!(entry.source.as_deref(), Some(TUNE_SOURCE));
    assert!(
        entry.summary().starts_with("from tune: "),
        "{}",
        entry.summary()
    );
    let applied: Vec<_> = entry.changes.iter().map(|c| (c.id, c.new)).collect();
    assert_eq!(
        applied, expected,
        "exactly the best point's gains, in one change"
    );
    let best = the_result(&h.state().tune)
        .best_gains()
        .expect("best gains");
    assert_eq!(
        session.confirmed, best,
        "the live run has the best point's gains"
    );
}

#[test]
fn cancel_stops_the_tune_and_keeps_the_best_so_far() {
    let mut app = app(true);
    app.tune.open = true;
    let mut h = harness(app);
    h.run_steps(2);
    h.state_mut()
        .tune
        .setup
        .as_mut()
        .expect("set-up")
        .budget_text = "100000".into();
    h.run_steps(1);
    h.get_by_label(RUN_LABEL).click();
    h.run_steps(2);
    // Until the start point (and so a best) is in.
    let started = std::time::Instant::now();
    while h
        .state()
        .tune
        .job
        .as_ref()
        .is_some_and(|j| j.progress() == 0)
    {
        assert!(
            started.elapsed() < TUNE_WAIT,
            "the start point never finished"
        );
        std::thread::sleep(Duration::from_millis(20));
        h.run_steps(1);
    }
    h.get_by_label(CANCEL_LABEL).click();
    h.run_steps(2);
    assert!(h.state_mut().tune.wait(TUNE_WAIT), "a cancelled tune ends");
    h.run_steps(2);
    let r = the_result(&h.state().tune);
    assert!(r.outcome.stopped, "the outcome says it was stopped");
    assert!(r.outcome.evaluations.len() < 100000);
    assert!(r.best().is_some(), "the best so far is kept");
    h.get_by_label_contains("cancelled: the best so far");
    h.get_by_label(RESULT_HEADING);
}

/// The Run button's state and whether `needle` shows, after `break_it` on a fresh set-up.
fn check_refused(what: &str, needle: &str, break_it: impl FnOnce(&mut TuneSetup)) {
    let mut app = app(true);
    app.tune.open = true;
    let mut h = harness(app);
    h.run_steps(2);
    assert!(
        !h.get_by_label(RUN_LABEL).accesskit_node().is_disabled(),
        "{what}: Run is enabled before"
    );
    break_it(h.state_mut().tune.setup.as_mut().expect("set-up"));
    h.run_steps(2);
    h.get_by_label_contains(needle);
    let run = h.get_by_label(RUN_LABEL);
    assert!(
        run.accesskit_node().is_disabled(),
        "{what}: Run is disabled"
    );
    run.click();
    h.run_steps(2);
    assert!(h.state().tune.job.is_none(), "{what}: no tune started");
}

#[test]
fn bad_input_is_shown_beside_its_field_and_disables_run() {
    check_refused("LO >= HI", "LO 50 must be below HI 5", |s| {
        s.gains[3].lo_text = "50".into();
        s.gains[3].hi_text = "5".into();
    });
    check_refused("log with LO <= 0", "log: LO 0 must be above 0", |s| {
        let g = s.gains.iter_mut().find(|g| !g.log).expect("a linear gain");
        g.lo_text = "0".into();
        g.log = true;
    });
    check_refused("budget", "below one generation; give at least 12", |s| {
        s.budget_text = "11".into();
    });
    check_refused("no gain", "no gain selected", |s| {
        s.gains.iter_mut().for_each(|g| g.on = false);
    });
    check_refused("non-finite LO", "LO: `inf` is not a finite number", |s| {
        s.gains[0].lo_text = "inf".into();
    });
    check_refused(
        "non-finite value",
        "value: `NaN` is not a finite number",
        |s| {
            s.requirements[0].value_text = "NaN".into();
        },
    );
    check_refused("objective", "iae_m9_kg", |s| {
        s.objective_text = "iae_m9_kg".into()
    });
}

/// The panel alone around a session, as the window shows it on the CAN arm.
struct CanWindow {
    session: Session,
    panel: TunePanel,
    styled: bool,
}

#[test]
fn on_the_can_arm_apply_asks_for_confirmation_first() {
    let mut session =
        Session::spawn(table2(), Pacing::Stepped, EndAction::Continue, None).expect("spawn");
    session.command(Command::Start, "start");
    session.step_backend(100).expect("steps");
    let mut panel = TunePanel::default();
    panel.open = true;
    panel.ensure_setup(&session);
    small(panel.setup.as_mut().expect("set-up"));
    panel.start(&session, None).expect("starts");
    assert!(panel.wait(TUNE_WAIT), "the tune ends");
    let mut h = Harness::builder()
        .with_size([1400.0, 1800.0])
        .build_ui_state(
            |ui, w: &mut CanWindow| {
                if !w.styled {
                    // The window's fonts (the → of the change text), as the app installs them.
                    adaptune::gui::style::install(ui.ctx());
                    w.styled = true;
                }
                w.panel.window(ui.ctx(), &mut w.session, true)
            },
            CanWindow {
                session,
                panel,
                styled: false,
            },
        );
    h.run_steps(2);
    let before = h.state().session.gain_log.len();
    h.get_by_label(APPLY_LABEL).click();
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    assert_eq!(
        h.state().session.gain_log.len(),
        before,
        "nothing is sent to the arm before the confirmation"
    );
    h.get_by_label(CONFIRM_HEADING);
    h.get_by_label_contains("simulated them on the model arm (bert2");
    h.get_by_label(CONFIRM_LABEL).click();
    h.run_steps(2);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
    let log = &h.state().session.gain_log;
    assert_eq!(log.len(), before + 1, "sent once confirmed");
    assert_eq!(
        log.back().and_then(|e| e.source.as_deref()),
        Some(TUNE_SOURCE)
    );
}
