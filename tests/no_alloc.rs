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
        let mut twin = Twin::new(s.arm, settings, s.rate_hz);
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
