//! The control period never allocates: a counting global allocator watches one thread
//! while it runs the engine's periods (controller, clamp, simulated arm) of every
//! algorithm.

use adaptune::config::load_scenario;
use adaptune::control::Algorithm;
use adaptune::engine::sim_engine;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|c| c.set(c.get() + 1));
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn simulation_steps_do_not_allocate() {
    for name in ["table4", "table5"] {
        for algorithm in Algorithm::ALL {
            let mut s = load_scenario(name).expect(name);
            s.algorithm = algorithm;
            let (mut sim, _) = sim_engine(&s).expect("valid");
            sim.period().expect("warm-up");
            let before = allocations();
            for _ in 0..20_000 {
                sim.period().expect("finite");
            }
            let during = allocations() - before;
            assert_eq!(
                during, 0,
                "{name}/{algorithm}: {during} allocations in 20,000 steps"
            );
        }
    }
}

/// The sim twin's post-period work (a step per sample, a fitted reset per horizon) does not
/// allocate either: it runs on the control thread after each period.
#[test]
fn the_sim_twin_does_not_allocate() {
    use adaptune::twin::{Twin, TwinMasses, TwinSettings};
    let s = load_scenario("table4").expect("table4");
    let (mut sim, _) = sim_engine(&s).expect("valid");
    for masses in [TwinMasses::Nominal, TwinMasses::Estimates] {
        let settings = TwinSettings {
            horizon_s: 0.05,
            masses,
        };
        let mut twin = Twin::for_scenario(&s, settings);
        let mut sample = sim.period().expect("warm-up");
        twin.observe(&mut sample);
        let before = allocations();
        for _ in 0..20_000 {
            let mut sample = sim.period().expect("finite");
            twin.observe(&mut sample);
        }
        let during = allocations() - before;
        assert_eq!(
            during, 0,
            "{masses:?}: {during} allocations in 20,000 twin steps (40 resets)"
        );
    }
}

/// Every joint, drive and sensor effect on (`[arm_effects]`): the delay line, the lag, the
/// encoder, the velocity filter and the noise are fixed-size state, so still none.
#[test]
fn a_period_with_every_arm_effect_on_does_not_allocate() {
    let text = format!(
        "{}\n[arm_effects]
viscous_nm_s_per_rad = [0.1, 0.05]
coulomb_nm = [0.2, 0.1]
stribeck_breakaway_nm = [0.3, 0.15]
stribeck_velocity_rad_s = [0.1, 0.1]
rotor_inertia_kg_m2 = [0.02, 0.01]
torque_scale = [0.9, 1.1]
torque_quantum_nm = [0.001, 0.001]
current_lag_s = [0.0005, 0.0005]
delay_periods = 2
counts_per_rev = [65536, 65536]
velocity_cutoff_hz = 200.0
noise_q_rad = [1e-5, 1e-5]
noise_qdot_rad_s = [1e-3, 1e-3]
",
        adaptune::scenario::paper::builtin("table4").expect("table4")
    );
    let s = adaptune::config::scenario_from_str(&text, "effects").expect("valid");
    let (mut sim, _) = sim_engine(&s).expect("valid");
    sim.period().expect("warm-up");
    let before = allocations();
    for _ in 0..20_000 {
        sim.period().expect("finite");
    }
    let during = allocations() - before;
    assert_eq!(
        during, 0,
        "{during} allocations in 20,000 steps with every effect on"
    );
}
