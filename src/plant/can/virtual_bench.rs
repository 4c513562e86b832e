//! The virtual bench: the simulated arm (`SimArm`, the same model the pure simulation
//! uses) with one virtual EPOS drive per driven joint, answering the bus as the real
//! bench would.
//!
//! At each SYNC the bench first integrates the period that just ended (one RK4 step,
//! holding the torque each drive acted on during it), then each drive takes the command
//! received since the last SYNC (a synchronous RPDO) and answers with its TPDO of the new
//! encoder count. So SYNC k reports q_k, and the torque τ_k sent after it acts over
//! [t_k+1, t_k+2]: the pure simulation's scheme (SPEC §7) with one period of transport
//! delay, as on a real CANopen bus, and encoders in between. With every drive disabled
//! the arm is held still (brakes).
//!
//! The arm's own effects come from the scenario's `[arm_effects]`: its joints' friction
//! and reflected inertia are the [`SimArm`]'s, and the drive side (torque scale, current
//! loop lag, a delay beyond the bus's one period) is a [`SimDrive`] between the drives'
//! torques and the arm ([`VirtualBench::with_drive_effects`]). The drives round the torque
//! to their own unit and count the encoder as their `[can]` settings say, so the
//! scenario's `torque_quantum_nm` and `counts_per_rev` are not applied twice.
//!
//! It is a synchronous [`Responder`] on the in-memory bus (deterministic tests), and
//! [`spawn_bench`] runs it on its own named thread over any [`CanBus`] (a `vcan0`
//! socket for `adaptune virtual-drive`), with real-time TPDO delays and heartbeats.

use super::bus::{BusError, CanBus};
use super::frame::{COB_SYNC, CanFrame};
use super::memory_bus::Responder;
use super::virtual_drive::VirtualDrive;
use crate::model::VecN;
use crate::plant::{SimArm, SimDrive};
use crate::scenario::DriveEffects;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// How the bench keeps time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BenchClock {
    /// Time advances one period per SYNC; delayed TPDOs go out with the next frame.
    SyncCounted,
    /// Wall-clock time from a runner thread (heartbeats and delays in real time).
    WallClock,
}

/// The arm and its drives. `drives[i]` drives joint `joint_of[i]`.
pub struct VirtualBench<const N: usize> {
    arm: SimArm<N>,
    drives: Vec<(usize, VirtualDrive)>,
    /// The drive-side effects between the drives' torques and the arm.
    drive_effects: SimDrive<N>,
    period_secs: f64,
    clock: BenchClock,
    syncs: u64,
    /// Non-finite arm state met (the arm is then held).
    pub diverged: bool,
    /// The torque applied over the last integrated period (N·m).
    pub last_tau_nm: VecN<N>,
    /// The largest |τ| applied per joint over the run (N·m).
    pub peak_tau_nm: [f64; N],
}

impl<const N: usize> VirtualBench<N> {
    /// A bench with the arm at its initial state and `drives` as (joint index, drive).
    pub fn new(arm: SimArm<N>, drives: Vec<(usize, VirtualDrive)>, period_secs: f64) -> Self {
        Self {
            arm,
            drives,
            drive_effects: SimDrive::new(DriveEffects::IDEAL, period_secs),
            period_secs,
            clock: BenchClock::SyncCounted,
            syncs: 0,
            diverged: false,
            last_tau_nm: VecN::<N>::zeros(),
            peak_tau_nm: [0.0; N],
        }
    }

    /// The bench with a scenario's drive effects (`[arm_effects]`) between the drives and
    /// the arm: the torque scale and current-loop lag as given, and the delay beyond the
    /// one period the synchronous RPDO already gives. The torque unit is the drives' own.
    pub fn with_drive_effects(mut self, effects: DriveEffects<N>) -> Self {
        self.drive_effects = SimDrive::new(bus_drive_effects(effects), self.period_secs);
        self
    }

    /// The drive effects the bench applies (after [`bus_drive_effects`]).
    pub fn drive_effects(&self) -> &DriveEffects<N> {
        self.drive_effects.effects()
    }

    pub fn with_clock(mut self, clock: BenchClock) -> Self {
        self.clock = clock;
        self
    }

    pub fn arm(&self) -> &SimArm<N> {
        &self.arm
    }

    pub fn arm_mut(&mut self) -> &mut SimArm<N> {
        &mut self.arm
    }

    pub fn drive_mut(&mut self, joint: usize) -> Option<&mut VirtualDrive> {
        self.drives
            .iter_mut()
            .find(|(j, _)| *j == joint)
            .map(|(_, d)| d)
    }

    pub fn drive(&self, joint: usize) -> Option<&VirtualDrive> {
        self.drives
            .iter()
            .find(|(j, _)| *j == joint)
            .map(|(_, d)| d)
    }

    pub fn syncs(&self) -> u64 {
        self.syncs
    }

    /// Every drive's boot-up message, as at power-on.
    pub fn power_on(&mut self, out: &mut Vec<CanFrame>) {
        for (_, d) in &mut self.drives {
            d.power_on(out);
        }
    }

    /// Sets the drives' clock (wall-clock runners).
    pub fn set_now_ms(&mut self, now_ms: f64) {
        for (_, d) in &mut self.drives {
            d.set_now_ms(now_ms);
        }
    }

    /// Heartbeats and consumer checks at the current clock.
    pub fn poll(&mut self, out: &mut Vec<CanFrame>) {
        for (_, d) in &mut self.drives {
            d.poll(out);
        }
    }

    /// TPDOs held back by the delay fault (wall-clock runners send them late).
    pub fn take_held_tpdos(&mut self, out: &mut Vec<CanFrame>) {
        for (_, d) in &mut self.drives {
            out.extend(d.take_held_tpdo());
        }
    }

    fn on_sync(&mut self, out: &mut Vec<CanFrame>) {
        if self.syncs > 0 && !self.diverged {
            let mut tau = VecN::<N>::zeros();
            let mut any_enabled = false;
            for (j, d) in &self.drives {
                if let Some(t) = tau.get_mut(*j) {
                    *t = d.tau_nm();
                }
                any_enabled |= d.enabled();
            }
            if any_enabled {
                tau = self.drive_effects.torque_nm(&tau);
                let t_s = (self.syncs - 1) as f64 * self.period_secs;
                match self.arm.advance(&tau, t_s, self.period_secs) {
                    Ok(_) => {}
                    Err(_) => self.diverged = true,
                }
            } else {
                // Brakes on: nothing in flight, the current loops at rest.
                self.drive_effects.reset();
            }
            self.last_tau_nm = tau;
            for (p, t) in self.peak_tau_nm.iter_mut().zip(tau.iter()) {
                *p = p.max(t.abs());
            }
        }
        self.syncs += 1;
        if self.clock == BenchClock::SyncCounted {
            let now_ms = self.syncs as f64 * self.period_secs * 1e3;
            self.set_now_ms(now_ms);
        }
        let q = self.arm.state().q_rad;
        for (j, d) in &mut self.drives {
            d.on_sync(q.get(*j).copied().unwrap_or(0.0), out);
        }
        self.poll(out);
    }
}

/// A scenario's drive effects as the virtual bench applies them behind its drives: no
/// torque unit (each drive rounds to its own, from its `[can]` settings) and one period
/// less delay (the synchronous RPDO is the first).
pub fn bus_drive_effects<const N: usize>(effects: DriveEffects<N>) -> DriveEffects<N> {
    DriveEffects {
        torque_quantum_nm: [0.0; N],
        delay_periods: effects.delay_periods.saturating_sub(1),
        ..effects
    }
}

impl<const N: usize> Responder for VirtualBench<N> {
    fn on_frame(&mut self, frame: &CanFrame, out: &mut Vec<CanFrame>) {
        if frame.id == COB_SYNC {
            self.on_sync(out);
            return;
        }
        let release = self.clock == BenchClock::SyncCounted;
        for (_, d) in &mut self.drives {
            d.handle(frame, release, out);
        }
    }
}

/// A bench running on its own thread; stop it with [`BenchThread::stop`].
pub struct BenchThread<const N: usize> {
    stop: Arc<AtomicBool>,
    handle: Option<std::thread::JoinHandle<Result<(), BusError>>>,
    bench: Arc<Mutex<VirtualBench<N>>>,
}

impl<const N: usize> BenchThread<N> {
    /// The shared bench (lock briefly: the thread needs it for every frame).
    pub fn bench(&self) -> &Arc<Mutex<VirtualBench<N>>> {
        &self.bench
    }

    /// Whether the thread has ended (on a bus error, or after [`Self::stop`]).
    pub fn is_finished(&self) -> bool {
        self.handle.as_ref().is_none_or(|h| h.is_finished())
    }

    /// Asks the thread to stop and waits for it; returns its bus error, if any.
    pub fn stop(mut self) -> Result<(), BusError> {
        self.stop.store(true, Ordering::Relaxed);
        match self.handle.take().map(|h| h.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => Err(BusError::Closed {
                name: "virtual bench thread panicked".into(),
            }),
            None => Ok(()),
        }
    }
}

impl<const N: usize> Drop for BenchThread<N> {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        // Dropped without `stop`: nobody asked for the thread's result, and its bus error
        // (if any) ended the bench already; a panic there is reported by the test harness.
        if let Some(h) = self.handle.take()
            && h.join().is_err()
        {
            eprintln!("the virtual bench thread panicked");
        }
    }
}

/// Runs `bench` on a thread named `virtual-bench` over `bus`, with a wall clock: powers
/// the drives on (boot-up), then answers every frame, sends heartbeats on time and
/// delayed TPDOs when due. `delay_ms` is the TPDO delay the drives' faults ask for.
pub fn spawn_bench<const N: usize>(
    bench: VirtualBench<N>,
    mut bus: Box<dyn CanBus>,
    delay_ms: f64,
) -> std::io::Result<BenchThread<N>> {
    let stop = Arc::new(AtomicBool::new(false));
    let bench = Arc::new(Mutex::new(bench.with_clock(BenchClock::WallClock)));
    let (stop2, bench2) = (Arc::clone(&stop), Arc::clone(&bench));
    let handle = std::thread::Builder::new()
        .name("virtual-bench".into())
        .spawn(move || {
            let start = Instant::now();
            let delay = Duration::from_secs_f64(delay_ms.max(0.0) * 1e-3);
            let mut out = Vec::new();
            let mut delayed: Vec<(Instant, CanFrame)> = Vec::new();
            fn lock<const N: usize>(
                b: &Mutex<VirtualBench<N>>,
                start: Instant,
            ) -> std::sync::MutexGuard<'_, VirtualBench<N>> {
                let mut g = b.lock().unwrap_or_else(PoisonError::into_inner);
                g.set_now_ms(start.elapsed().as_secs_f64() * 1e3);
                g
            }
            lock(&bench2, start).power_on(&mut out);
            while !stop2.load(Ordering::Relaxed) {
                for f in out.drain(..) {
                    bus.send(&f)?;
                }
                let now = Instant::now();
                let mut i = 0;
                while i < delayed.len() {
                    if delayed[i].0 <= now {
                        let (_, f) = delayed.swap_remove(i);
                        bus.send(&f)?;
                    } else {
                        i += 1;
                    }
                }
                let wait = delayed
                    .iter()
                    .map(|(due, _)| due.saturating_duration_since(now))
                    .min()
                    .unwrap_or(Duration::from_millis(1))
                    .min(Duration::from_millis(1));
                let got = bus.recv_timeout(wait)?;
                let mut b = lock(&bench2, start);
                if let Some(f) = got {
                    b.on_frame(&f, &mut out);
                }
                let mut held = Vec::new();
                b.take_held_tpdos(&mut held);
                b.poll(&mut out);
                drop(b);
                let due = Instant::now() + delay;
                delayed.extend(held.into_iter().map(|f| (due, f)));
            }
            Ok(())
        })?;
    Ok(BenchThread {
        stop,
        handle: Some(handle),
        bench,
    })
}
