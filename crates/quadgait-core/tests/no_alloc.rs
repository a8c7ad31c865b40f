//! Stepping never touches the heap: a counting global allocator over thousands of steps,
//! through every switch of a ramp and the bound's flight phases.
//!
//! Only allocations of the stepping thread count: the test harness's own threads may
//! allocate at any time (they do under cargo-mutants).

use quadgait_core::{step, Data, Event, Model, Params};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    /// Allocations made by this thread (const-initialised: reading it never allocates).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|n| n.set(n.get() + 1));
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn stepping_does_not_allocate() {
    let model = Model::new(Params::default()).unwrap();
    let mut d = Data::new(&model, 0, 0.5).unwrap();
    let mut switches = [0usize; 1];
    let mut flight_steps = 0usize;
    let before = allocations();
    for k in 0..60_000 {
        let t = k as f64 * 1e-3;
        let v = if t < 30.0 {
            0.5 + 11.5 * t / 30.0
        } else {
            12.0 - 11.5 * (t - 30.0) / 30.0
        };
        let r = step(&model, &mut d, v).unwrap();
        for e in &r.events {
            if matches!(e, Event::Switch(_)) {
                switches[0] += 1;
            }
        }
        if r.diagnostics.legs.iter().all(|l| !l.contact) {
            flight_steps += 1;
        }
    }
    let after = allocations();
    // The counter sees this thread's allocations (else the test could not fail).
    let probe = allocations();
    std::hint::black_box(Vec::<u8>::with_capacity(16));
    let seen = allocations() - probe;
    // Counted before asserting: the assertion messages may allocate.
    assert_eq!(
        after - before,
        0,
        "{} heap allocations while stepping",
        after - before
    );
    assert!(seen >= 1, "the counting allocator missed an allocation");
    assert_eq!(switches[0], 4);
    assert!(
        flight_steps > 1000,
        "the run should include the bound's flight ({flight_steps} steps)"
    );
}
