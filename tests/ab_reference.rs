//! The A/B reference in the window (egui_kittest on a stepped backend): pin an epoch or a
//! recording, see its ghost lines aligned at the live epoch's start, its figures beside
//! the live ones at equal run time with Δ, and the gains that differ.

mod gui_support;

use adaptune::backend::Command;
use adaptune::control::{Gain, GainId};
use adaptune::gui::history::Series;
use adaptune::gui::reference::panel::{self, Verdict};
use adaptune::record::RecordOptions;
use egui_kittest::kittest::Queryable as _;
use std::path::PathBuf;

type H = egui_kittest::Harness<'static, adaptune::gui::AdaptuneApp>;

fn step(h: &mut H, periods: u64) {
    h.state_mut().session.step_backend(periods).expect("steps");
    h.run_steps(2);
}

fn pin_from_menu(h: &mut H, item: &str) {
    h.get_by_label(panel::MENU).click();
    h.run_steps(2);
    h.get_by_label_contains(item).click();
    h.run_steps(2);
}

/// `seconds` of the window's default scenario recorded headless to `name` in a fresh
/// directory.
fn record_table2(dir: &str, name: &str, seconds: f64) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(dir);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let rrd = dir.join(name);
    let mut s = gui_support::table2();
    s.duration_s = seconds;
    let (_, rec) =
        adaptune::run::run_scenario_recorded(&s, Some(RecordOptions::to_file(&rrd)), |_| Ok(()))
            .expect("runs");
    rec.expect("recorded").expect("finalized");
    rrd
}

/// The verdicts of the live comparison, with the common run time.
fn verdicts(h: &H) -> (f64, Vec<(String, Verdict)>) {
    let s = &h.state().session;
    let r = s.reference.as_ref().expect("pinned");
    let live = s.epoch_log.get(s.epoch).expect("live epoch logged");
    let (t_s, a, b) = r.compare(live).expect("comparable");
    let rows = panel::rows(&a, &b)
        .into_iter()
        .map(|row| (row.label.clone(), row.verdict()))
        .collect();
    (t_s, rows)
}

#[test]
fn a_pinned_epoch_is_a_ghost_at_the_next_epochs_start_and_is_compared_at_equal_time() {
    let mut h = gui_support::harness(gui_support::app(false));
    step(&mut h, 2800); // 3 s of epoch 1
    let first = h.state().session.epoch;
    pin_from_menu(&mut h, "Pin this epoch");
    {
        let s = &h.state().session;
        let r = s.reference.as_ref().expect("pinned");
        assert_eq!(r.label, format!("epoch {first}"));
        let newest = s.latest.expect("samples").t_s;
        assert!(newest > 2.5, "{newest}");
        assert_eq!(r.checkpoints.end_s, newest, "pinned as it is now");
    }
    let _ = h.get_by_label_contains("pale lines: epoch");
    let _ = h.get_by_label_contains(&format!("A/B: epoch {first} against this epoch"));
    // Compared with itself: every figure the same, Δ 0.
    let (_, rows) = verdicts(&h);
    assert!(
        rows.iter()
            .all(|(_, v)| matches!(v, Verdict::Same | Verdict::Unknown)),
        "{rows:?}"
    );
    let _ = h.get_by_label("same gains, law and rate as the reference");

    // Other estimator gains, a reset, 2 s of the new epoch.
    let omega1 = GainId::from(Gain::Omega1);
    h.state_mut().session.request_gains(vec![(omega1, 4.0)]);
    h.state_mut().session.command(Command::Reset, "reset");
    h.state_mut().session.command(Command::Start, "start");
    step(&mut h, 2000);
    let s = &h.state().session;
    assert_ne!(s.epoch, first, "a new epoch");
    assert_eq!(s.confirmed.omega1, 4.0);

    // The ghost starts where the new epoch starts, not where the reference ran.
    let offset = s
        .history
        .epochs()
        .find(|m| m.epoch == s.epoch)
        .expect("epoch mark")
        .offset_s;
    assert!(offset > 2.5, "after the first epoch: {offset}");
    let ghost = h.state().plots.ghost_points(Series::M2Kg);
    assert!(!ghost.is_empty(), "the m̂2 ghost is drawn");
    assert!(h.state().plots.last_ghost_points > ghost.len());
    let x0 = ghost.first().expect("point").x;
    assert!(
        x0 >= offset - 1e-9 && x0 < offset + 0.05,
        "{x0} vs epoch start {offset}"
    );
    let x1 = ghost.last().expect("point").x;
    assert!(x1 > offset + 1.9, "drawn over the live epoch: {x1}");

    // At equal run time (2 s, where the live epoch is), and the estimates differ.
    let (t_s, rows) = verdicts(&h);
    assert!(
        (t_s - 1.9).abs() < 0.11,
        "both at the live epoch's time: {t_s}"
    );
    let m2 = rows
        .iter()
        .find(|(l, _)| l == "E_IAE M2 (kg)")
        .expect("row");
    assert!(matches!(m2.1, Verdict::Better | Verdict::Worse), "{m2:?}");
    let _ = h.get_by_label_contains("differs (reference → now): ω1 40 → 4");
    let _ = h.get_by_label_contains(&format!("both at t = {t_s:.1} s"));

    // Unpin: no ghost, no comparison.
    pin_from_menu(&mut h, "Unpin");
    assert!(h.state().session.reference.is_none());
    h.run_steps(2);
    assert_eq!(h.state().plots.last_ghost_points, 0);
    assert!(h.query_by_label_contains("A/B: epoch").is_none());
}

#[test]
fn a_recording_opened_for_replay_is_pinned_and_the_same_run_live_has_zero_deltas() {
    let rrd = record_table2("ab-recording", "bench.rrd", 3.0);

    // The same scenario live, 2 s in.
    let mut h = gui_support::harness(gui_support::app(false));
    step(&mut h, 1800);
    h.get_by_label("Replay…").click();
    h.run_steps(3);
    h.state_mut().replay.path = rrd.display().to_string();
    h.get_by_label("Open").click();
    for _ in 0..400 {
        h.run_steps(1);
        if h.state().replay.loaded.is_some() && !h.state().replay.busy() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    h.run_steps(2);
    // Opening a recording pins nothing by itself (issue 19 §4): only the button does.
    assert!(
        h.state().session.reference.is_none(),
        "nothing pinned on load"
    );
    h.get_by_label("Pin as A/B reference").click();
    h.run_steps(2);
    let r = h
        .state()
        .session
        .reference
        .as_ref()
        .expect("pinned when asked");
    assert!(r.label.starts_with("bench.rrd (epoch"), "{}", r.label);
    let _ = h.get_by_label("Pinned as A/B reference");
    h.run_steps(2);
    assert!(!h.state().plots.ghost_points(Series::Q1Deg).is_empty());

    // The recording is the live run's own motion: every figure equal at equal time.
    let (t_s, rows) = verdicts(&h);
    assert!((t_s - 1.9).abs() < 0.11, "{t_s}");
    let s = &h.state().session;
    let live = s.epoch_log.get(s.epoch).expect("live");
    let (_, a, b) = s
        .reference
        .as_ref()
        .expect("pinned")
        .compare(live)
        .expect("ok");
    assert_eq!(a.iae_mass_kg, b.iae_mass_kg, "E_IAE at {t_s} s");
    assert_eq!(a.chattering_nm_per_s, b.chattering_nm_per_s);
    assert!(
        rows.iter()
            .all(|(_, v)| matches!(v, Verdict::Same | Verdict::Unknown)),
        "{rows:?}"
    );
    let _ = h.get_by_label_contains("A/B: bench.rrd");
}

#[test]
fn a_recording_started_mid_run_is_compared_from_its_first_sample() {
    use adaptune::gui::reference::Reference;
    use adaptune::recorded::{CsvScenario, read_session};
    let s = gui_support::table2();
    let rrd = record_table2("ab-mid-run", "run.rrd", 2.0);
    let mut rec = read_session(&rrd, CsvScenario::Beside).expect("reads");
    // As if the recording had started 1.5 s into its run.
    rec.samples.drain(..1500);
    let r = Reference::from_recording(&rec, s.algorithm).expect("a reference");
    assert!(r.label.ends_with("from 1.5 s into its run)"), "{}", r.label);
    assert!(
        (r.checkpoints.end_s - 0.499).abs() < 1e-9,
        "{}",
        r.checkpoints.end_s
    );
    assert_eq!(
        r.checkpoints.at.len(),
        5,
        "0, 0.1, …, 0.4 s from its first sample"
    );
    assert!(r.ghost.end_s() < 0.5);
}

/// Issue 19 §4: Kr1 changed partway through the pinned epoch shows in "differs", with
/// its time, although the reference's end agrees with the live run.
#[test]
fn a_gain_changed_partway_through_the_reference_is_named_with_its_time() {
    let mut h = gui_support::harness(gui_support::app(false));
    step(&mut h, 800); // 1 s of epoch 1 with Kr1 = 10
    let kr1 = GainId::from(Gain::Kr1);
    h.state_mut().session.request_gains(vec![(kr1, 20.0)]);
    step(&mut h, 1000);
    h.state_mut().session.request_gains(vec![(kr1, 10.0)]);
    step(&mut h, 1200);
    pin_from_menu(&mut h, "Pin this epoch");
    let omega1 = GainId::from(Gain::Omega1);
    h.state_mut().session.request_gains(vec![(omega1, 4.0)]);
    h.state_mut().session.command(Command::Reset, "reset");
    h.state_mut().session.command(Command::Start, "start");
    step(&mut h, 2500);
    assert_eq!(
        h.state().session.confirmed.kr1,
        10.0,
        "the live run has Kr1 = 10"
    );
    let _ = h.get_by_label_contains("differs (reference → now): ω1 40 → 4, ");
    let _ = h.get_by_label_contains("Kr1 10, 20 from 1.0 s, 10 from 2.0 s → 10");
}

/// Issue 19 §4: the replay view offers the recording just saved, unless a path was typed.
#[test]
fn the_replay_view_offers_the_recording_just_saved() {
    let mut view = adaptune::gui::replay_view::ReplayView::default();
    let first = PathBuf::from("/tmp/adaptune-1.rrd");
    view.offer(Some(&first));
    assert_eq!(view.path, "/tmp/adaptune-1.rrd");
    let second = PathBuf::from("/tmp/adaptune-2.rrd");
    view.offer(Some(&second));
    assert_eq!(view.path, "/tmp/adaptune-2.rrd", "follows the newest saved");
    view.path = "mine.rrd".into();
    view.offer(Some(&PathBuf::from("/tmp/adaptune-3.rrd")));
    assert_eq!(view.path, "mine.rrd", "a typed path is kept");
}
