//! No allocation inside the iteration loop: a counting global allocator
//! sees the same number of allocations for 10 and for 500 iterations, and
//! none between two observer calls.

// A `GlobalAlloc` is necessarily `unsafe impl`; it forwards to `System`.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use pso::functions::Rosenbrock;
use pso::{Control, Init, PsoParams, Topology};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Counts this thread's allocations, then defers to the system allocator.
struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: every call is forwarded unchanged to `System`, which upholds the
// `GlobalAlloc` contract; the counter is a const-initialised thread-local
// `Cell` that never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System.alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.with(|a| a.set(a.get() + 1));
        // SAFETY: same contract as ours.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

#[test]
fn the_iteration_loop_does_not_allocate() {
    for topology in [Topology::Global, Topology::Ring { k: 2 }] {
        let count = |iterations: usize| {
            let pso = PsoParams::default()
                .particles(20)
                .iterations(iterations)
                .topology(topology)
                .build()
                .unwrap();
            let mut rng = Pcg64Mcg::seed_from_u64(1);
            let mut inside = Vec::with_capacity(iterations);
            let before = allocations();
            pso.minimize_with_observer(
                &mut Rosenbrock { dim: 26 },
                Init::Uniform,
                &mut rng,
                |_| {
                    inside.push(allocations());
                    Control::Continue
                },
            )
            .unwrap();
            let total = allocations() - before;
            assert!(inside.windows(2).all(|w| w[0] == w[1]), "allocated mid-run");
            total
        };
        let short = count(10);
        assert!(short > 0, "the counter counts");
        assert_eq!(short, count(500));
    }
}
