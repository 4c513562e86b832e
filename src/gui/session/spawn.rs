//! Starting a session: a backend on the simulated arm (or any plant) subscribed for the
//! window's telemetry and events, and the bench default the window opens on.

use super::*;

impl Session {
    /// Starts a backend on the simulated arm of `scenario` and subscribes to it.
    /// `on_telemetry` is called after each block (the window uses it to repaint).
    pub fn spawn(
        scenario: Scenario<2>,
        pacing: Pacing,
        end_action: EndAction,
        on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
    ) -> Result<Self, BackendError> {
        let plant = SimPlant::from_scenario(&scenario);
        Self::spawn_with_plant(scenario, pacing, end_action, on_telemetry, plant)
    }

    /// [`Self::spawn`] on any plant (the CAN arm). The backend configures the plant at
    /// spawn and does not start it.
    pub fn spawn_with_plant<P: crate::plant::Plant<2> + 'static>(
        scenario: Scenario<2>,
        pacing: Pacing,
        end_action: EndAction,
        on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
        plant: P,
    ) -> Result<Self, BackendError> {
        let clock = Arc::new(SystemClock::default());
        Self::spawn_with_clock(scenario, pacing, end_action, on_telemetry, plant, clock)
    }

    /// [`Self::spawn_with_plant`] on an injected clock: the backend paces on it and the
    /// session times its events and the drag merge tail with it.
    pub fn spawn_with_clock<P: crate::plant::Plant<2> + 'static>(
        scenario: Scenario<2>,
        pacing: Pacing,
        end_action: EndAction,
        on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
        plant: P,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, BackendError> {
        let config = BackendConfig::new(scenario)
            .with_pacing(pacing)
            .with_end_action(end_action)
            .with_clock(clock);
        Self::spawn_configured(config, on_telemetry, plant)
    }

    /// [`Self::spawn_with_plant`] with a backend configuration of the caller's (a CAN arm
    /// with its sim twin); the session times its events with the configuration's clock.
    pub fn spawn_configured<P: crate::plant::Plant<2> + 'static>(
        mut config: BackendConfig<2>,
        on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
        plant: P,
    ) -> Result<Self, BackendError> {
        let (scenario, end_action) = (config.scenario.clone(), config.end_action);
        let twin_settings = config.twin;
        let clock = config.clock.clone();
        config.on_telemetry = on_telemetry;
        let real_arm = plant.deadlines_matter();
        let handle = Backend::spawn(config, plant)?;
        let telemetry = handle.subscribe(SubscribeOptions {
            name: "gui".into(),
            capacity_blocks: TELEMETRY_CAPACITY_BLOCKS,
            lossless: false,
        })?;
        let metrics = MetricsAccumulator::for_scenario(&scenario);
        let events = handle.events().clone();
        Ok(Self {
            events,
            events_forwarded: false,
            handle,
            telemetry,
            clock,
            confirmed: scenario.gains,
            desired: scenario.gains,
            algorithm_desired: scenario.algorithm,
            end_action,
            scenario,
            state: RunState::Idle,
            fault: None,
            plant_description: String::new(),
            real_arm,
            last_rejection: None,
            last_error: None,
            pending_scenario: None,
            history: History::default(),
            metrics,
            metrics_epoch: None,
            latest: None,
            epoch: 0,
            loop_stats: LoopStats::default(),
            dropped_samples_total: 0,
            telemetry_drop_reports: 0,
            blocks_received: 0,
            gain_log: VecDeque::new(),
            fault_log: VecDeque::new(),
            event_log: VecDeque::new(),
            next_ping: 1,
            merge_until_s: None,
            pending_source: None,
            drives: None,
            epoch_log: EpochLog::default(),
            reference: None,
            twin_settings,
            arm_override: None,
        })
    }

    /// The bench default: the Table 2 preset in real time, running until told otherwise.
    pub fn bench_default(
        on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
    ) -> Result<Self, String> {
        Self::bench_default_with_clock(on_telemetry, Arc::new(SystemClock::default()))
    }

    /// [`Self::bench_default`] paced on an injected clock (tests use a `ManualClock`).
    pub fn bench_default_with_clock(
        on_telemetry: Option<Arc<dyn Fn() + Send + Sync>>,
        clock: Arc<dyn Clock>,
    ) -> Result<Self, String> {
        let scenario =
            crate::config::scenario_from_str(TABLE2_PRESET, "assets/presets/table2.toml")
                .map_err(|e| e.to_string())?;
        let plant = SimPlant::from_scenario(&scenario);
        let mut session = Self::spawn_with_clock(
            scenario,
            Pacing::RealTime,
            EndAction::Continue,
            on_telemetry,
            plant,
            clock,
        )
        .map_err(|e| e.to_string())?;
        session.command(Command::Start, "start");
        Ok(session)
    }
}
