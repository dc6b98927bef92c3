//! A counting global allocator for "this call does not allocate" tests (Pinocchio's
//! `set_is_malloc_allowed(false)`, RigidBodyDynamics.jl's `@allocated == 0`).
//!
//! A test binary declares it once, at the top level of the test file:
//!
//! ```ignore
//! fjm_testkit::counting_allocator!();
//!
//! #[test]
//! fn step_does_not_allocate() {
//!     let n = fjm_testkit::alloc::allocations(|| { /* the hot call */ });
//!     assert_eq!(n, 0);
//! }
//! ```
//!
//! Only allocations made on the calling thread while a measurement is running are counted, so
//! the test harness's other threads cannot disturb a result. Every measurement first checks
//! that the counter sees a known allocation: a test binary that forgot
//! [`counting_allocator!`] fails instead of reporting a vacuous 0.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// What a closure allocated on the calling thread.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Allocations {
    /// Calls of `alloc`, `alloc_zeroed` and `realloc`.
    pub count: usize,
    /// Bytes requested by those calls (a `realloc` counts its new size).
    pub bytes: usize,
    /// Largest number of bytes live at once, counted from the start of the measurement
    /// (memory freed during the measurement but allocated before it does not go below 0).
    pub peak_bytes: usize,
}

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
    static BYTES: Cell<usize> = const { Cell::new(0) };
    static LIVE: Cell<isize> = const { Cell::new(0) };
    static PEAK: Cell<isize> = const { Cell::new(0) };
}

/// Adds `delta` live bytes (and one call with `requested` bytes when `counted`).
fn note(counted: bool, requested: usize, delta: isize) {
    // `try_with`: the thread-locals may already be gone while a thread shuts down, and the
    // allocator must never panic.
    let _ = ARMED.try_with(|armed| {
        if !armed.get() {
            return;
        }
        if counted {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
            let _ = BYTES.try_with(|b| b.set(b.get().saturating_add(requested)));
        }
        let _ = LIVE.try_with(|l| {
            let live = l.get().saturating_add(delta).max(0);
            l.set(live);
            let _ = PEAK.try_with(|p| p.set(p.get().max(live)));
        });
    });
}

fn signed(n: usize) -> isize {
    isize::try_from(n).unwrap_or(isize::MAX)
}

/// The counting allocator: forwards every call to [`System`] and counts, per thread, while a
/// measurement runs. Install it with [`counting_allocator!`].
pub struct Counting;

#[allow(unsafe_code)]
// SAFETY: every call is forwarded unchanged to `System`, so `System`'s guarantees hold; the
// bookkeeping touches only const-initialised thread-locals through `try_with` (no allocation,
// no re-entrance, no panic).
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note(true, layout.size(), signed(layout.size()));
        // SAFETY: the caller's contract is `System.alloc`'s.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note(true, layout.size(), signed(layout.size()));
        // SAFETY: the caller's contract is `System.alloc_zeroed`'s.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note(true, new_size, signed(new_size) - signed(layout.size()));
        // SAFETY: the caller's contract is `System.realloc`'s.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        note(false, 0, -signed(layout.size()));
        // SAFETY: the caller's contract is `System.dealloc`'s.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// Declares [`Counting`] as the `#[global_allocator]` of the test binary it is invoked in
/// (once per binary, at the top level of the test file).
#[macro_export]
macro_rules! counting_allocator {
    () => {
        #[global_allocator]
        static FJM_TESTKIT_COUNTING_ALLOCATOR: $crate::alloc::Counting = $crate::alloc::Counting;
    };
}

fn run_armed(f: impl FnOnce()) -> Allocations {
    COUNT.with(|c| c.set(0));
    BYTES.with(|b| b.set(0));
    LIVE.with(|l| l.set(0));
    PEAK.with(|p| p.set(0));
    ARMED.with(|a| a.set(true));
    f();
    ARMED.with(|a| a.set(false));
    Allocations {
        count: COUNT.with(Cell::get),
        bytes: BYTES.with(Cell::get),
        peak_bytes: usize::try_from(PEAK.with(Cell::get)).unwrap_or(0),
    }
}

/// Panics unless [`Counting`] is this binary's global allocator (it must see exactly one
/// allocation of 64 bytes for one `Box<[u8; 64]>`).
pub fn assert_installed() {
    let seen = run_armed(|| drop(std::hint::black_box(Box::new([0u8; 64]))));
    assert!(
        seen.count == 1 && seen.bytes == 64,
        "the counting allocator is not installed in this test binary (saw {seen:?} for one 64-byte box): \
         invoke `fjm_testkit::counting_allocator!();` at the top level of the test file"
    );
}

/// What `f` allocates on the calling thread (after checking that the counter counts).
pub fn measure(f: impl FnOnce()) -> Allocations {
    assert_installed();
    run_armed(f)
}

/// The number of allocations `f` makes on the calling thread (after checking that the
/// counter counts).
pub fn allocations(f: impl FnOnce()) -> usize {
    measure(f).count
}
