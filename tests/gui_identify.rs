//! "Identify…" in the replay view (issue 23 §2), driven like a user would (egui_kittest):
//! a session recorded on an arm that is not the nominal one (masses +20 %, friction,
//! reflected inertia, a torque scale of 0.8 on joint 2, a delay of one period) is loaded,
//! Identify… fits it off the window's thread and the table shows the true values; "Use
//! this arm" puts that arm into the simulated run (the next Start runs on it, as a
//! headless run of the identified arm does) and into the sweeps and tunes started after,
//! "use nominal" puts the preset's back; beside the virtual CAN arm it sets the sim twin's
//! arm instead and the twin's error before and after shows side by side; a hold gets the
//! "not enough excitation" error in the view, and a cut file is fitted up to the cut.

mod gui_support;

use adaptune::backend::{Command, EndAction, Pacing, RunState};
use adaptune::config::scenario_from_str;
use adaptune::gui::arm_override_view::USE_NOMINAL_LABEL;
use adaptune::gui::identify_view::{IDENTIFY_LABEL, IDENTIFY_TITLE, USE_ARM_LABEL};
use adaptune::gui::session::{ArmParts, ArmTarget, TABLE2_PRESET};
use adaptune::gui::{AdaptuneApp, Session};
use adaptune::identify::{Identified, Param};
use adaptune::numfmt::num;
use adaptune::record::RecordOptions;
use adaptune::run::{run_scenario, run_scenario_recorded};
use adaptune::scenario::Scenario;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, harness};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The true arm's effects (tests/identify.rs's).
const TRUE_EFFECTS: &str = "
[arm_effects]
viscous_nm_s_per_rad = [0.5, 0.3]
coulomb_nm = [0.4, 0.3]
rotor_inertia_kg_m2 = [0.05, 0.03]
torque_scale = [1.0, 0.8]
delay_periods = 1
";

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("gui-identify-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// The bench preset without the disturbance, `edit`ed, `seconds` long.
fn scenario(edit: impl Fn(String) -> String, seconds: f64) -> Scenario<2> {
    let text = edit(TABLE2_PRESET.replace("enabled = true", "enabled = false"));
    let mut s = scenario_from_str(&text, "true-arm").expect("the test scenario");
    s.duration_s = seconds;
    s
}

/// The preset's text with masses 20 % above BERT II's and [`TRUE_EFFECTS`].
fn true_text(t: String) -> String {
    t.replace("masses_kg = [2.35, 3.0]", "masses_kg = [2.82, 3.6]") + TRUE_EFFECTS
}

fn true_arm(seconds: f64) -> Scenario<2> {
    scenario(true_text, seconds)
}

/// Runs `s` headless, recording `name` (.rrd) in `d`.
fn record(d: &Path, name: &str, s: &Scenario<2>) -> PathBuf {
    let path = d.join(name);
    let (_, recording) =
        run_scenario_recorded(s, Some(RecordOptions::to_file(&path)), |_| Ok(())).expect("runs");
    recording.expect("recorded").expect("finalized");
    path
}

/// Frames until `done`, for at most two minutes (the fit runs at idle priority on a
/// loaded machine).
fn frames_until(h: &mut Harness<'static, AdaptuneApp>, mut done: impl FnMut(&AdaptuneApp) -> bool) {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        h.run_steps(1);
        if done(h.state()) {
            h.run_steps(1);
            return;
        }
        assert!(Instant::now() < deadline, "the view never finished");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// Opens `path` in the replay view and presses Identify…, then waits for the fit.
fn identify_in_view(h: &mut Harness<'static, AdaptuneApp>, path: &Path) {
    h.get_by_label("Replay…").click();
    h.run_steps(2);
    h.state_mut().replay.path = path.display().to_string();
    h.get_by_label("Open").click();
    frames_until(h, |app| !app.replay.busy());
    assert!(
        h.state().replay.loaded.is_some(),
        "{:?}",
        h.state().replay.message
    );
    h.get_by_label(IDENTIFY_LABEL).click();
    h.run_steps(1);
    assert!(
        h.state().replay.identify.busy(),
        "the fit runs behind the window"
    );
    frames_until(h, |app| !app.replay.identify.busy());
    let _ = h.get_by_label(IDENTIFY_TITLE);
}

fn identified(app: &AdaptuneApp) -> Identified {
    match &app.replay.identify.result {
        Some(Ok(f)) => f.outcome.ident.clone(),
        other => panic!(
            "not identified: {:?}",
            other.as_ref().map(|r| r.as_ref().err())
        ),
    }
}

fn near(what: &str, got: f64, truth: f64, tol: f64) {
    assert!(
        (got - truth).abs() <= tol * truth.abs(),
        "{what} = {got} against {truth} (±{}%)",
        tol * 100.0
    );
}

/// The scenario holds the identified arm: masses, friction, inertia, scale and delay.
fn holds(s: &Scenario<2>, id: &Identified) {
    for j in 0..2 {
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1.0);
        assert!(
            close(s.arm.masses_kg[j], id.value(Param::Mass(j))),
            "mass {j}"
        );
        let f = &s.effects.joints.friction[j];
        assert!(close(
            f.viscous_nm_s_per_rad,
            id.value(Param::Viscous(j)).max(0.0)
        ));
        assert!(close(f.coulomb_nm, id.value(Param::Coulomb(j)).max(0.0)));
        assert!(close(
            s.effects.joints.rotor_inertia_kg_m2[j],
            id.value(Param::Inertia(j)).max(0.0)
        ));
        assert!(close(
            s.effects.drive.torque_scale[j],
            id.value(Param::TorqueScale(j))
        ));
    }
    assert_eq!(s.effects.drive.delay_periods, id.delay.periods);
}

/// q at the last sample of a headless run of `s` cut to `samples` periods.
fn headless_q(s: &Scenario<2>, samples: u64) -> [f64; 2] {
    let mut s = s.clone();
    s.duration_s = samples as f64 / s.rate_hz;
    let mut last = None;
    run_scenario(&s, |x| {
        last = Some(*x);
        Ok(())
    })
    .expect("runs");
    let q = last.expect("samples").q_rad;
    [q[0], q[1]]
}

#[test]
fn identify_shows_the_true_arm_and_use_this_arm_puts_it_in_the_next_start_and_the_sweeps() {
    let d = dir("sim");
    let rrd = record(&d, "true.rrd", &true_arm(30.0));
    let mut h = harness(gui_support::app(true));
    let nominal = h.state().session.scenario.clone();
    identify_in_view(&mut h, &rrd);

    // The table: the true values, within the tolerances.
    let id = identified(h.state());
    for (p, truth, tol) in [
        (Param::Mass(0), 2.82, 0.03),
        (Param::Mass(1), 3.6, 0.03),
        (Param::TorqueScale(1), 0.8, 0.03),
        (Param::Viscous(0), 0.5, 0.10),
        (Param::Viscous(1), 0.3, 0.10),
        (Param::Coulomb(0), 0.4, 0.10),
        (Param::Coulomb(1), 0.3, 0.10),
    ] {
        near(&p.name(), id.value(p), truth, tol);
    }
    assert_eq!(id.delay.periods, 1, "the delay");
    for p in [Param::Mass(0), Param::Mass(1), Param::TorqueScale(1)] {
        let e = id.estimates[p.index()];
        let text = format!("{} ± {}", num(e.value), num(2.0 * e.sigma.expect("fitted")));
        let _ = h.get_by_label(&text);
    }
    let _ = h.get_by_label("anchor (held)");
    let _ = h.get_by_label_contains("condition number");
    let _ = h.get_by_label_contains("R² joint 1");
    let _ = h.get_by_label_contains("RMS error identified");

    // Use this arm: one new scenario, the identified arm in it, named in the window and
    // the event log once.
    h.get_by_label(USE_ARM_LABEL).click();
    h.run_steps(1);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(2);
    let s = h.state().session.scenario.clone();
    holds(&s, &id);
    let o = h.state().session.arm_override.clone().expect("in force");
    assert_eq!(
        (o.target, o.label.as_str()),
        (ArmTarget::Sim, "identified from true.rrd")
    );
    assert!(h.get_all_by_label("arm: identified from true.rrd").count() >= 1);
    let logged = h
        .state()
        .session
        .event_log
        .iter()
        .filter(|(_, t)| t.starts_with("arm: identified from true.rrd"))
        .count();
    assert_eq!(logged, 1, "{:?}", h.state().session.event_log);

    // The next Start runs on it: the run is the headless run of the identified arm.
    h.state_mut().session.command(Command::Start, "start");
    h.state_mut().session.step_backend(2000).expect("steps");
    assert_eq!(h.state().session.state, RunState::Running);
    let live = h.state().session.latest.expect("samples").q_rad;
    let (on_id, on_nominal) = (headless_q(&s, 2000), headless_q(&nominal, 2000));
    for j in 0..2 {
        assert!(
            (live[j] - on_id[j]).abs() < 1e-9,
            "joint {j}: {} live against {} headless on the identified arm",
            live[j],
            on_id[j]
        );
        assert!((on_id[j] - on_nominal[j]).abs() > 1e-4, "the arms differ");
    }

    // Sweeps and tunes started now simulate it.
    {
        let app = h.state_mut();
        app.sweep.start(&app.session, None).expect("sweep starts");
        assert_eq!(app.sweep.running_arm(), Some(&ArmParts::of(&s)));
        app.sweep.job.as_ref().expect("job").cancel();
        app.tune.start(&app.session, None).expect("tune starts");
        holds(&app.tune.running_problem().expect("tune").base, &id);
        app.tune.job.as_ref().expect("job").cancel();
    }

    // Use nominal: the preset's arm back, the override gone.
    h.get_all_by_label(USE_NOMINAL_LABEL)
        .next()
        .expect("shown")
        .click();
    h.run_steps(1);
    h.state_mut().session.sync(SYNC).expect("backend answers");
    h.run_steps(1);
    let back = &h.state().session;
    assert_eq!(ArmParts::of(&back.scenario), ArmParts::of(&nominal));
    assert!(back.arm_override.is_none());
    assert!(h.query_by_label("arm: identified from true.rrd").is_none());
}

#[test]
fn a_hold_shows_not_enough_excitation_and_a_cut_file_is_fitted_up_to_the_cut() {
    let d = dir("bad");
    let hold = scenario(
        |t| {
            true_text(t).replace(
                "[demand]\ntype = \"sr\"",
                "[demand]\ntype = \"hold\"\nq_deg = [30.0, 20.0]",
            )
        },
        20.0,
    );
    let hold = record(&d, "hold.rrd", &hold);
    let mut h = harness(gui_support::app(true));
    identify_in_view(&mut h, &hold);
    let e = match &h.state().replay.identify.result {
        Some(Err(e)) => e.clone(),
        _ => panic!("a hold identified"),
    };
    assert!(
        e.contains("not enough excitation") && e.contains("a hold") && e.contains("SR demand"),
        "{e}"
    );
    let _ = h.get_by_label_contains("cannot identify hold.rrd: not enough excitation");
    assert!(h.query_by_label(USE_ARM_LABEL).is_none(), "nothing to use");

    let whole = record(&d, "whole.rrd", &true_arm(40.0));
    let bytes = std::fs::read(&whole).expect("rrd");
    let cut = d.join("cut.rrd");
    std::fs::write(&cut, &bytes[..bytes.len() * 3 / 4]).expect("cut");
    h.state_mut().replay.open = false;
    h.run_steps(1);
    identify_in_view(&mut h, &cut);
    let id = identified(h.state());
    assert!(
        id.notes.iter().any(|n| n.contains("fitted up to the cut")),
        "{:?}",
        id.notes
    );
    let _ = h.get_by_label_contains("fitted up to the cut");
    near("mass2 of the cut file", id.value(Param::Mass(1)), 3.6, 0.03);
}

/// An app idle on `s` (stepped), ready to connect the virtual CAN arm.
fn app_on(s: Scenario<2>) -> AdaptuneApp {
    let session = Session::spawn(s, Pacing::Stepped, EndAction::Continue, None).expect("spawn");
    let mut app = AdaptuneApp::new(session);
    app.plant.sim_pacing = Pacing::Stepped;
    app
}

/// The twin comparison of the override in force.
fn compare(app: &AdaptuneApp) -> adaptune::gui::session::TwinCompare {
    let o = app.session.arm_override.as_ref().expect("in force");
    assert_eq!(o.target, ArmTarget::Twin);
    o.twin.clone().expect("compared")
}

#[test]
fn beside_the_virtual_can_arm_use_this_arm_sets_the_twin_and_shows_its_error_before_and_after() {
    use adaptune::config::arm_file::arm_file_doc;
    use adaptune::gui::plant_panel::{CONNECT_LABEL, CanLink, VIRTUAL_CAN_LABEL};
    use adaptune::model::JointModel;
    use adaptune::scenario::DriveEffects;
    let d = dir("can");
    let rrd = record(&d, "true.rrd", &true_arm(30.0));
    let preset = scenario(|t| t, 60.0);
    let mut h = harness(app_on(preset.clone()));
    // The arm over CAN has a mis-set torque constant on joint 2: it delivers 0.8.
    h.state_mut().plant.mismatch[1].torque_scale = 0.8;
    h.get_by_label(VIRTUAL_CAN_LABEL).click();
    h.run_steps(2);
    h.get_by_label(CONNECT_LABEL).click();
    frames_until(&mut h, |app| {
        !matches!(app.plant.link, CanLink::Off | CanLink::BringingUp)
    });
    assert!(matches!(h.state().plant.link, CanLink::Connected(_)));
    h.get_by_label("Start").click();
    frames_until(&mut h, |app| {
        app.session.state == RunState::Running && app.session.metrics.finish().samples >= 3000
    });

    // The arm with that drive: the twin's error on joint 2 falls tenfold, and the run goes
    // on with the scenario's arm untouched.
    let drive = DriveEffects {
        torque_scale: [1.0, 0.8],
        ..DriveEffects::IDEAL
    };
    let doc = arm_file_doc("bert2", &preset.arm, &JointModel::IDEAL, &drive);
    let before = h
        .state()
        .session
        .metrics
        .finish()
        .twin_rms_rad
        .expect("twin");
    h.state_mut()
        .session
        .use_arm(&doc, "the drive's torque constant", true)
        .expect("the twin takes it");
    frames_until(&mut h, |app| compare(app).after_samples() >= 3000);
    let c = compare(h.state());
    let (was, now) = (
        c.before_rms_rad.expect("before"),
        c.after_rms_rad().expect("after"),
    );
    assert!(
        (was[1] - before[1]).abs() <= 0.5 * before[1],
        "{was:?} against {before:?}"
    );
    eprintln!("twin RMS before {was:?} rad, after {now:?} rad");
    assert!(
        now[1] * 10.0 <= was[1],
        "joint 2's twin error falls tenfold: {now:?} rad after, {was:?} before"
    );
    assert_eq!(h.state().session.state, RunState::Running);
    assert_eq!(
        h.state().session.scenario.effects.drive.torque_scale,
        [1.0, 1.0]
    );
    let _ = h.get_by_label("twin arm: the drive's torque constant");
    let _ = h.get_by_label("before");
    let _ = h.get_by_label("after");

    // From the window: Identify… and Use this arm on the CAN arm set the twin's arm (not
    // the scenario's), and a sweep started then simulates it.
    identify_in_view(&mut h, &rrd);
    let id = identified(h.state());
    h.get_by_label(USE_ARM_LABEL).click();
    frames_until(&mut h, |app| {
        app.session
            .arm_override
            .as_ref()
            .is_some_and(|o| o.label == "identified from true.rrd")
            && compare(app).after_samples() > 0
    });
    assert!(
        h.get_all_by_label("twin arm: identified from true.rrd")
            .count()
            >= 1
    );
    assert_eq!(
        ArmParts::of(&h.state().session.scenario),
        ArmParts::of(&preset)
    );
    let model = h.state().session.model_scenario();
    holds(&model, &id);
    {
        let app = h.state_mut();
        app.sweep.start(&app.session, None).expect("sweep starts");
        assert_eq!(app.sweep.running_arm(), Some(&ArmParts::of(&model)));
        app.sweep.job.as_ref().expect("job").cancel();
    }
    h.get_by_label(adaptune::gui::run_panel::ESTOP_LABEL)
        .click();
    h.run_steps(2);
}
