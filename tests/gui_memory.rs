//! Issue 19 §3: no file or window costs memory that is not given back when it closes.
//! The replay view, closed by its window's close button, holds nothing of the recording it
//! read (the whole session's samples, its curves, its replay and its A/B reference), and
//! an identified arm keeps no copy of the session it was fitted to.

mod gui_support;

use adaptune::config::scenario_from_str;
use adaptune::gui::AdaptuneApp;
use adaptune::gui::identify_view::{IDENTIFY_LABEL, USE_ARM_LABEL};
use adaptune::gui::replay_view::REPLAY_TITLE;
use adaptune::gui::session::TABLE2_PRESET;
use adaptune::record::RecordOptions;
use adaptune::run::run_scenario_recorded;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// A 3 s Table 2 session recorded headless, as `adaptune run --rrd` does.
fn recording(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("gui-memory-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    let rrd = d.join("session.rrd");
    let mut s = gui_support::table2();
    s.duration_s = 3.0;
    let (_, rec) =
        run_scenario_recorded(&s, Some(RecordOptions::to_file(&rrd)), |_| Ok(())).expect("runs");
    rec.expect("recorded").expect("finalized");
    rrd
}

/// Frames until the replay view has nothing running (the read and the replay threads).
fn settle(h: &mut Harness<'static, AdaptuneApp>) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while h.state().replay.busy() {
        assert!(Instant::now() < deadline, "the replay view never finished");
        h.run_steps(1);
        std::thread::sleep(Duration::from_millis(10));
    }
    h.run_steps(1);
}

#[test]
fn the_replay_view_closed_by_its_button_holds_nothing_of_the_recording() {
    let rrd = recording("close");
    let mut h = gui_support::harness(gui_support::app(false));
    h.get_by_label("Replay…").click();
    h.run_steps(2);
    h.state_mut().replay.path = rrd.display().to_string();
    h.get_by_label("Open").click();
    h.run_steps(1);
    settle(&mut h);
    let held = {
        let loaded = h
            .state()
            .replay
            .loaded
            .as_ref()
            .expect("the recording loaded");
        assert_eq!(loaded.rec.samples.len(), 3000);
        Arc::downgrade(&loaded.rec)
    };
    assert!(held.upgrade().is_some());

    h.get_by_label("Close window").click();
    h.run_steps(2);
    assert!(h.query_by_label(REPLAY_TITLE).is_none(), "the view closed");
    assert!(
        h.state().replay.loaded.is_none(),
        "a closed view keeps no loaded recording"
    );
    assert_eq!(held.strong_count(), 0, "nothing else holds the samples");

    // Opened again, it offers the same path and reads the file afresh.
    h.get_by_label("Replay…").click();
    h.run_steps(2);
    assert_eq!(h.state().replay.path, rrd.display().to_string());
    h.get_by_label("Open").click();
    h.run_steps(1);
    settle(&mut h);
    let loaded = h.state().replay.loaded.as_ref().expect("loaded again");
    assert_eq!(loaded.rec.samples.len(), 3000);
}

#[test]
fn closing_the_replay_view_while_it_reads_keeps_nothing_either() {
    let rrd = recording("close-while-reading");
    let mut h = gui_support::harness(gui_support::app(false));
    h.get_by_label("Replay…").click();
    h.run_steps(2);
    h.state_mut().replay.path = rrd.display().to_string();
    h.get_by_label("Open").click();
    h.run_steps(1);
    h.get_by_label("Close window").click();
    h.run_steps(2);
    // The read in flight is let go: whatever it finishes is dropped, never shown.
    assert!(
        !h.state().replay.is_loading(),
        "no read held for a closed view"
    );
    assert!(
        h.state().replay.loaded.is_none(),
        "nothing loaded while closed"
    );
    h.run_steps(3);
    assert!(
        h.state().replay.loaded.is_none(),
        "nothing loaded while closed"
    );
}

/// The effects of an arm to identify (tests/gui_identify.rs's true arm).
const EFFECTS: &str = "
[arm_effects]
viscous_nm_s_per_rad = [0.5, 0.3]
coulomb_nm = [0.4, 0.3]
rotor_inertia_kg_m2 = [0.05, 0.03]
torque_scale = [1.0, 0.8]
delay_periods = 1
";

/// A 30 s session of the bench preset with [`EFFECTS`], without the disturbance (enough
/// to identify).
fn identifiable(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("gui-memory-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    let rrd = d.join("session.rrd");
    let text = TABLE2_PRESET.replace("enabled = true", "enabled = false") + EFFECTS;
    let mut s = scenario_from_str(&text, "quiet").expect("the test scenario");
    s.duration_s = 30.0;
    let (_, rec) =
        run_scenario_recorded(&s, Some(RecordOptions::to_file(&rrd)), |_| Ok(())).expect("runs");
    rec.expect("recorded").expect("finalized");
    rrd
}

#[test]
fn an_identified_arm_does_not_keep_the_closed_replay_views_recording() {
    let rrd = identifiable("identify");
    let mut h = gui_support::harness(gui_support::app(false));
    h.get_by_label("Replay…").click();
    h.run_steps(2);
    h.state_mut().replay.path = rrd.display().to_string();
    h.get_by_label("Open").click();
    h.run_steps(1);
    settle(&mut h);
    let held = Arc::downgrade(&h.state().replay.loaded.as_ref().expect("loaded").rec);
    h.get_by_label(IDENTIFY_LABEL).click();
    h.run_steps(1);
    assert!(h.state().replay.identify.busy(), "the fit started");
    let deadline = Instant::now() + Duration::from_secs(120);
    while h.state().replay.identify.busy() {
        assert!(Instant::now() < deadline, "the fit never ended");
        h.run_steps(1);
        std::thread::sleep(Duration::from_millis(10));
    }
    h.run_steps(1);
    assert!(
        matches!(h.state().replay.identify.result, Some(Ok(_))),
        "identified: {:?}",
        h.state()
            .replay
            .identify
            .result
            .as_ref()
            .map(|r| r.as_ref().err())
    );

    // The replay view closes (its window's flag, as its close button sets it); the
    // Identify window stays, with the identified arm still there to use.
    h.state_mut().replay.open = false;
    h.run_steps(2);
    assert!(matches!(h.state().replay.identify.result, Some(Ok(_))));
    let _ = h.get_by_label(USE_ARM_LABEL);
    assert_eq!(
        held.strong_count(),
        0,
        "the identified arm keeps no copy of the session"
    );
}
