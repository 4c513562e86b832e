//! The GUI's plant selector with the CAN arm (issue 6), driven like a user would
//! (egui_kittest, no display): Connect with the real SocketCAN opener fails clearly on a
//! host without CAN and the simulation carries on; with an injected in-memory bus and a
//! threaded virtual bench, Connect brings the drives up without enabling them, Start
//! enables them and telemetry flows, the E-STOP quick-stops both, and "Back to
//! simulation" shuts the CAN backend down.

mod gui_support;

use adaptune::backend::{EndAction, Pacing, RunState};
use adaptune::gui::AdaptuneApp;
use adaptune::gui::plant_panel::{
    BACK_TO_SIM_LABEL, BusOpener, CAN_LABEL, CONNECT_LABEL, CanLink, PlantChoice, mentions_node,
};
use adaptune::gui::run_panel::ESTOP_LABEL;
use adaptune::plant::SimArm;
use adaptune::plant::can::memory_bus::MemoryBus;
use adaptune::plant::can::settings::{CanFile, example_bert2};
use adaptune::plant::can::virtual_bench::BenchThread;
use adaptune::plant::can::{CanBus, DriveFaults, VirtualBench, VirtualDrive, spawn_bench};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use gui_support::{SYNC, frames_until, harness, table2};
use std::cell::{Cell, RefCell};
use std::rc::Rc;
use std::time::{Duration, Instant};

/// The window's app on a stepped, idle simulation (restored as such, too).
fn app() -> AdaptuneApp {
    let mut app = gui_support::app(true);
    app.plant.sim_pacing = Pacing::Stepped;
    app
}

/// The bench's settings with lenient timing: this host is shared and not real-time (see
/// tests/can_threaded.rs).
fn lenient(iface: &str) -> CanFile {
    let mut file = example_bert2(iface);
    file.bus.tpdo_deadline_ms = 1.0;
    file.bus.watchdog_cycles = 100;
    file.bus.heartbeat_timeout_ms = 300;
    file
}

fn select_can(h: &mut Harness<'static, AdaptuneApp>) {
    h.get_by_label(CAN_LABEL).click();
    h.run_steps(2);
    assert_eq!(h.state().plant.choice, PlantChoice::Can);
}

#[test]
fn connect_with_socketcan_shows_the_open_error_and_the_simulation_carries_on() {
    let mut h = harness(app());
    select_can(&mut h);
    // The shipped preset has no [can] section: the example BERT II drives on can0.
    assert_eq!(h.state().plant.can.bus.interface, "can0");
    let _ = h.get_by_label_contains("example_bert2 defaults");
    h.get_by_label(CONNECT_LABEL).click();
    h.run_steps(2);
    let error = h
        .state()
        .plant
        .connect_error
        .clone()
        .expect("an open error");
    assert!(
        error.starts_with("cannot open CAN interface can0: "),
        "{error}"
    );
    // Shown twice: under the Connect button and in the status bar (issue 11 §9).
    assert_eq!(
        h.get_all_by_label_contains("cannot open CAN interface can0")
            .count(),
        2,
        "the plant panel and the status bar"
    );
    let status = h.state().session.last_error.clone().unwrap_or_default();
    assert!(
        status.starts_with("Connect: cannot open CAN interface can0: "),
        "the status bar: {status}"
    );
    assert_eq!(h.state().plant.link, CanLink::Off);
    assert_eq!(
        h.state().plant.session_swaps,
        0,
        "the simulation was not touched"
    );

    // Nothing was torn down: the simulation still answers, and can be selected again.
    h.state_mut()
        .session
        .sync(SYNC)
        .expect("the simulation answers");
    h.get_by_label(BACK_TO_SIM_LABEL).click();
    h.run_steps(2);
    assert_eq!(h.state().plant.choice, PlantChoice::Sim);
    let session = &mut h.state_mut().session;
    session.sync(SYNC).expect("the simulation answers");
    assert!(
        session.plant_description.contains("simulated"),
        "{}",
        session.plant_description
    );
    session.command(adaptune::backend::Command::Start, "start");
    session.step_backend(50).expect("steps");
    assert_eq!(session.state, RunState::Running);
}

#[test]
fn connect_refuses_a_scenario_rate_other_than_the_sync_rate() {
    let mut h = harness(app());
    select_can(&mut h);
    let opened = Rc::new(Cell::new(0));
    let o = Rc::clone(&opened);
    h.state_mut().plant.open_bus = Box::new(move |_| {
        o.set(o.get() + 1);
        Err("not opened in this test".into())
    });
    h.state_mut().plant.can.bus.sync_period_ms = 2.0;
    h.run_steps(1);
    h.get_by_label(CONNECT_LABEL).click();
    h.run_steps(2);
    let error = h.state().plant.connect_error.clone().expect("a rate error");
    assert!(
        error.contains("the controller rate 1000 Hz does not match the CAN SYNC rate 500 Hz"),
        "{error}"
    );
    assert_eq!(
        h.get_all_by_label_contains("does not match the CAN SYNC rate 500 Hz")
            .count(),
        2,
        "the plant panel and the status bar"
    );
    assert_eq!(opened.get(), 0, "the bus is not opened for a wrong rate");
    assert_eq!(h.state().plant.link, CanLink::Off);
}

type Bench = Rc<RefCell<Option<(MemoryBus, BenchThread<2>)>>>;

/// An opener that starts a threaded virtual bench with drives on the `present` joints on
/// a fresh in-memory bus and hands out the master's endpoint.
fn bench_opener(file: &CanFile, present: &[usize]) -> (Bench, BusOpener) {
    let settings = file.validate::<2>().expect("valid test settings");
    let present = present.to_vec();
    let bench: Bench = Rc::new(RefCell::new(None));
    let b = Rc::clone(&bench);
    let arm_scenario = table2();
    let opener: BusOpener = Box::new(move |iface| {
        assert_eq!(iface, "mem");
        let period = settings.bus.sync_period_secs;
        let drives = present
            .iter()
            .map(|&j| {
                let drive =
                    VirtualDrive::new(settings.joints[j], period, DriveFaults::default(), 1);
                (j, drive)
            })
            .collect();
        let bench = VirtualBench::new(SimArm::from_scenario(&arm_scenario), drives, period);
        let bus = MemoryBus::new(256);
        let thread =
            spawn_bench(bench, Box::new(bus.endpoint("bench")), 0.0).map_err(|e| e.to_string())?;
        let master: Box<dyn CanBus> = Box::new(bus.endpoint("master"));
        *b.borrow_mut() = Some((bus, thread));
        Ok(master)
    });
    (bench, opener)
}

/// Per joint: whether its drive (if the bench has one) is enabled.
fn drives_enabled(bench: &Bench) -> [bool; 2] {
    let held = bench.borrow();
    let (_, thread) = held.as_ref().expect("the bench runs");
    let b = thread.bench().lock().expect("the bench lock");
    [0, 1].map(|j| b.drive(j).is_some_and(|d| d.enabled()))
}

#[test]
fn connect_brings_the_drives_up_start_enables_estop_stops_and_back_to_sim_disconnects() {
    let mut h = harness(app());
    select_can(&mut h);
    let file = lenient("mem");
    let (bench, opener) = bench_opener(&file, &[0, 1]);
    h.state_mut().plant.open_bus = opener;
    h.state_mut().plant.can = file;
    h.run_steps(1);

    h.get_by_label(CONNECT_LABEL).click();
    let up = frames_until(&mut h, Duration::from_secs(15), |app| {
        !matches!(app.plant.link, CanLink::Off | CanLink::BringingUp)
    });
    assert!(up, "bring-up finished: {:?}", h.state().plant.link);
    assert_eq!(
        h.state().plant.link,
        CanLink::Connected("node 1 epos2, node 2 epos4".into()),
        "events: {:?}",
        h.state().session.event_log
    );
    let _ = h.get_by_label("connected: node 1 epos2, node 2 epos4 — press Start to enable");
    let described = &h.state().session.plant_description;
    assert!(
        described.starts_with("CANopen arm on in-memory bus endpoint master"),
        "{described}"
    );
    assert_eq!(h.state().session.end_action, EndAction::Stop);

    // Idle for longer than the heartbeat timeout: nothing enabled, nothing faulted.
    frames_until(&mut h, Duration::from_millis(800), |_| false);
    assert_eq!(
        h.state().session.state,
        RunState::Idle,
        "a real arm never starts by itself"
    );
    assert_eq!(
        drives_enabled(&bench),
        [false, false],
        "nothing enabled before Start"
    );
    assert_eq!(h.get_all_by_label("configured, not enabled").count(), 2);

    h.get_by_label("Start").click();
    let running = frames_until(&mut h, SYNC, |app| {
        app.session.state == RunState::Running && app.session.blocks_received > 10
    });
    assert!(
        running,
        "running with telemetry: {:?}",
        h.state().session.event_log
    );
    assert_eq!(
        drives_enabled(&bench),
        [true, true],
        "Start enabled both drives"
    );
    assert_eq!(h.get_all_by_label("enabled").count(), 2);
    assert!(h.state().session.latest.is_some_and(|s| s.k > 0));

    h.get_by_label(ESTOP_LABEL).click();
    let stopped = frames_until(&mut h, SYNC, |_| drives_enabled(&bench) == [false, false]);
    assert!(stopped, "the e-stop quick-stopped both drives");
    frames_until(&mut h, SYNC, |app| app.session.state == RunState::Faulted);
    assert_eq!(h.state().session.state, RunState::Faulted);
    assert_eq!(h.get_all_by_label("quick stop sent").count(), 2);

    h.get_by_label(BACK_TO_SIM_LABEL).click();
    h.run_steps(2);
    assert_eq!(h.state().plant.link, CanLink::Off);
    assert_eq!(h.state().plant.choice, PlantChoice::Sim);
    assert_eq!(h.state().plant.session_swaps, 2, "to CAN and back");
    assert_eq!(drives_enabled(&bench), [false, false], "drives disabled");
    // The CAN backend is gone: its bus endpoint is dropped, so it can send no more SYNC.
    let master_open = || {
        let held = bench.borrow();
        let (bus, _) = held.as_ref().expect("the bench runs");
        bus.open_endpoints().contains(&"master".to_string())
    };
    assert!(
        frames_until(&mut h, SYNC, |_| !master_open()),
        "the CAN backend let go of the bus"
    );
    let session = &mut h.state_mut().session;
    session.sync(SYNC).expect("the simulation answers");
    assert!(
        session.plant_description.contains("simulated"),
        "{}",
        session.plant_description
    );
    assert_eq!(
        session.state,
        RunState::Running,
        "the simulation runs again"
    );
    assert_eq!(session.end_action, EndAction::Continue);

    let (_, thread) = bench.borrow_mut().take().expect("the bench ran");
    thread.stop().expect("the bench stops cleanly");
}

#[test]
fn a_missing_drive_fails_the_bring_up_naming_its_node_and_nothing_starts() {
    let mut h = harness(app());
    select_can(&mut h);
    let mut file = lenient("mem");
    file.bus.boot_timeout_ms = 300.0;
    let (bench, opener) = bench_opener(&file, &[0]);
    h.state_mut().plant.open_bus = opener;
    h.state_mut().plant.can = file;
    h.run_steps(1);
    h.get_by_label(CONNECT_LABEL).click();
    let done = frames_until(&mut h, Duration::from_secs(15), |app| {
        !matches!(app.plant.link, CanLink::Off | CanLink::BringingUp)
    });
    assert!(done, "bring-up finished: {:?}", h.state().plant.link);
    let CanLink::BringUpFailed(text) = h.state().plant.link.clone() else {
        panic!("bring-up should fail: {:?}", h.state().plant.link);
    };
    assert!(
        text.starts_with("node 2: no boot-up message"),
        "the error names the missing node: {text}"
    );
    h.run_steps(2);
    // In the plant panel and in the status bar (issue 11 §9).
    assert_eq!(
        h.get_all_by_label_contains("bring-up failed: node 2: no boot-up message")
            .count(),
        2,
        "the plant panel and the status bar"
    );
    let status = h.state().session.last_error.clone().unwrap_or_default();
    assert!(
        status.starts_with("CAN bring-up failed: node 2: no boot-up message"),
        "the status bar: {status}"
    );
    let _ = h.get_by_label("bring-up failed");
    let _ = h.get_by_label("not brought up");
    assert_eq!(h.state().session.state, RunState::Faulted);
    assert_eq!(drives_enabled(&bench), [false, false]);

    h.get_by_label(BACK_TO_SIM_LABEL).click();
    h.run_steps(2);
    assert_eq!(h.state().plant.link, CanLink::Off);
    let session = &mut h.state_mut().session;
    session.sync(SYNC).expect("the simulation answers");
    assert!(
        session.plant_description.contains("simulated"),
        "{}",
        session.plant_description
    );
    let (_, thread) = bench.borrow_mut().take().expect("the bench ran");
    thread.stop().expect("the bench stops cleanly");
}

#[test]
fn a_fault_names_its_node_only() {
    assert!(mentions_node("node 2: no boot-up message", 2));
    assert!(!mentions_node("node 12: no boot-up message", 1));
    assert!(!mentions_node("node 12: no boot-up message", 2));
    assert!(mentions_node("TPDO of node 1 missing", 1));
}

/// The virtual CAN arm from the plant selector (issue 10 §3, issue 11 §9): the real CAN
/// plant against in-process drives, no bus to open; a mismatch set in the panel is shown
/// as a rehearsal; after Start the CAN panel shows each node's live CiA 402 state from the
/// backend, and the metrics panel the sim twin's check.
#[test]
fn the_virtual_can_arm_shows_live_drive_state_the_mismatch_and_the_twin() {
    use adaptune::gui::plant_panel::VIRTUAL_CAN_LABEL;
    use adaptune::gui::virtual_can_panel::flip_label;
    let twin_legend = |series| adaptune::gui::plots::legend_name(series).expect("a plotted series");
    use adaptune::gui::history::Series;
    let mut h = harness(app());
    h.state_mut().plant.open_bus = Box::new(|iface| {
        panic!("the virtual CAN arm opened a bus ({iface})");
    });
    h.run_steps(2);
    assert!(
        h.query_by_label(&twin_legend(Series::QTwin1Deg)).is_none(),
        "no twin traces beside the simulation"
    );
    h.get_by_label(VIRTUAL_CAN_LABEL).click();
    h.run_steps(2);
    assert_eq!(h.state().plant.choice, PlantChoice::VirtualCan);
    h.get_by_label(&flip_label(0)).click();
    h.run_steps(2);
    assert!(
        h.state().plant.mismatch[0].direction_flipped,
        "the checkbox flips the shoulder drive"
    );
    let _ = h.get_by_label_contains("the run is a rehearsal of a mistake");
    h.get_by_label(CONNECT_LABEL).click();
    let up = frames_until(&mut h, Duration::from_secs(15), |app| {
        !matches!(app.plant.link, CanLink::Off | CanLink::BringingUp)
    });
    assert!(up, "bring-up finished: {:?}", h.state().plant.link);
    assert_eq!(
        h.state().plant.link,
        CanLink::Connected("node 1 epos2, node 2 epos4".into()),
        "events: {:?}",
        h.state().session.event_log
    );
    let _ =
        h.get_by_label("connected: node 1 epos2, node 2 epos4 (virtual) — press Start to enable");
    assert!(
        h.get_all_by_label_contains("REHEARSAL MISMATCH, not a clean run: joint 1 (shoulder)")
            .count()
            >= 2,
        "the red warning, and the plant's description in the panel and the event log"
    );
    // The drives' state after bring-up: reported, and nothing enabled before Start.
    let reported = frames_until(&mut h, Duration::from_secs(5), |app| {
        app.session.drives.is_some()
    });
    assert!(reported, "the backend reported the drives after bring-up");
    h.run_steps(2);
    let _ = h.get_by_label("Live drive state (from the backend)");
    let report = h.state().session.drives.expect("reported");
    assert!(
        report
            .drives
            .iter()
            .all(|d| d.state() != Some(adaptune::plant::can::pdo::Cia402State::OperationEnabled)),
        "nothing enabled before Start: {report:?}"
    );
    assert_eq!(h.query_all_by_label_contains("OperationEnabled").count(), 0);

    h.get_by_label("Start").click();
    let enabled = frames_until(&mut h, Duration::from_secs(10), |app| {
        app.session.state == RunState::Running
            && app.session.blocks_received > 20
            && app.session.drives.is_some_and(|r| {
                r.drives.iter().all(|d| {
                    d.state() == Some(adaptune::plant::can::pdo::Cia402State::OperationEnabled)
                })
            })
    });
    assert!(
        enabled,
        "both drives enabled and telemetry flows: {:?} {:?}",
        h.state().session.drives,
        h.state().session.event_log
    );
    h.run_steps(2);
    // The CiA 402 column of the drives grid and the live grid: one per node each.
    assert!(
        h.get_all_by_label_contains("OperationEnabled (0x").count() >= 4,
        "each node's state in both grids"
    );
    let _ = h.get_by_label_contains("SYNC cycles");
    let latest = h.state().session.latest.expect("samples");
    assert!(
        latest.flags & adaptune::sample::flags::TWIN != 0,
        "the samples carry the twin"
    );
    let _ = h.get_by_label("Sim twin: model against the arm");
    // The twin's dashed traces on the joint plot, in its legend.
    let _ = h.get_by_label(&twin_legend(Series::QTwin1Deg));
    let _ = h.get_by_label(&twin_legend(Series::QTwin2Deg));
    let _ = h.get_by_label_contains("joint 1 (shoulder): twin ");
    h.get_by_label(BACK_TO_SIM_LABEL).click();
    h.run_steps(2);
    assert_eq!(h.state().plant.link, CanLink::Off);
    assert_eq!(h.state().plant.choice, PlantChoice::Sim);
}

#[test]
fn the_can_panel_sets_the_overrun_storm_limit_the_can_backend_gets() {
    use adaptune::gui::virtual_can_panel::STORM_LABEL;
    use eframe::egui;
    let mut h = harness(app());
    select_can(&mut h);
    // The default: 10% of the rate (100 at 1 kHz).
    let config = |h: &Harness<'static, AdaptuneApp>| {
        h.state().plant.backend_config(table2()).overrun_storm_per_s
    };
    assert_eq!(h.state().plant.overrun_storm_per_s, None);
    assert_eq!(config(&h), Some(100));
    // Typed 0: the check is off for the CAN backend.
    h.get_by_label(STORM_LABEL).focus();
    h.run_steps(1);
    h.key_press(egui::Key::Backspace);
    h.key_press(egui::Key::Backspace);
    h.key_press(egui::Key::Backspace);
    h.event(egui::Event::Text("0".into()));
    h.run_steps(1);
    h.key_press(egui::Key::Enter);
    h.run_steps(2);
    assert_eq!(h.state().plant.overrun_storm_per_s, Some(0));
    assert_eq!(config(&h), None, "0 turns the check off");
    let _ = h.get_by_label("(off)");
    // Back to the default.
    h.get_by_label(adaptune::gui::virtual_can_panel::STORM_DEFAULT_LABEL)
        .click();
    h.run_steps(2);
    assert_eq!(h.state().plant.overrun_storm_per_s, None);
    assert_eq!(config(&h), Some(100));
}

/// With the disturbance switched on beside the virtual CAN arm, the twin's figures are
/// judged against the disturbance's allowance, as `adaptune run` judges them (#22 §5):
/// the allowance is shown, and a clean run names no joint.
#[test]
fn the_twin_beside_the_virtual_can_arm_allows_for_the_disturbance() {
    use adaptune::gui::plant_panel::VIRTUAL_CAN_LABEL;
    let mut h = harness(app());
    // A short scenario keeps the calibration's 16 simulated runs quick.
    h.state_mut().session.scenario.duration_s = 6.0;
    h.run_steps(2);
    h.get_by_label(VIRTUAL_CAN_LABEL).click();
    h.run_steps(2);
    h.get_by_label(CONNECT_LABEL).click();
    let up = frames_until(&mut h, Duration::from_secs(15), |app| {
        matches!(app.plant.link, CanLink::Connected(_))
    });
    assert!(up, "bring-up: {:?}", h.state().plant.link);
    h.state_mut().session.request_disturbance(true);
    let on = frames_until(&mut h, Duration::from_secs(5), |app| {
        app.session.scenario.disturbance.enabled
    });
    assert!(on, "the disturbance switched on");
    h.get_by_label("Start").click();
    let running = frames_until(&mut h, Duration::from_secs(10), |app| {
        app.session.state == RunState::Running && app.session.blocks_received > 20
    });
    assert!(running, "{:?}", h.state().session.event_log);
    // Calibrating, no joint is named ("calibrating what it alone accounts for"); with the
    // short scenario that may be over by the first frame, so only the end is asserted.
    let named = "the model predicts the arm ";
    // Four seconds of the arm with the disturbance (a twin error of degrees, which
    // names both joints when nothing allows for it).
    let long_enough = frames_until(&mut h, Duration::from_secs(60), |app| {
        app.session.latest.is_some_and(|x| x.t_s >= 4.0)
    });
    assert!(long_enough, "{:?}", h.state().session.event_log);
    let end = Instant::now() + Duration::from_secs(180);
    while h
        .query_by_label_contains("the disturbance alone accounts for")
        .is_none()
    {
        assert!(
            Instant::now() < end,
            "the allowance is shown once calibrated"
        );
        h.run_steps(1);
        std::thread::sleep(Duration::from_millis(20));
    }
    assert_eq!(
        h.query_all_by_label_contains(named).count(),
        0,
        "a clean run with the disturbance names no joint: {:?}",
        h.state().session.metrics.finish().twin_rms_rad
    );
    h.state_mut().session.request_disturbance(false);
    h.run_steps(2);
}
