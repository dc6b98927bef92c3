//! The counting allocator counts: calls, bytes, peak bytes, on this thread only.

use fjm_testkit::alloc::{allocations, assert_installed, measure};

fjm_testkit::counting_allocator!();

#[test]
fn counts_one_allocation_per_call() {
    assert_installed();
    assert_eq!(allocations(|| drop(std::hint::black_box(Vec::<u8>::with_capacity(1)))), 1);
    assert_eq!(allocations(|| drop(std::hint::black_box(Box::new([0.0f64; 4])))), 1);
    assert_eq!(allocations(|| drop(std::hint::black_box(vec![0u8; 16]))), 1, "alloc_zeroed counts");
    assert_eq!(allocations(|| {}), 0);
    let mut v: Vec<u8> = Vec::with_capacity(8);
    let grow = allocations(|| {
        v.reserve_exact(4096);
        std::hint::black_box(&v);
    });
    assert_eq!(grow, 1, "a realloc counts");
}

#[test]
fn counts_bytes_and_the_peak() {
    let m = measure(|| {
        let a = std::hint::black_box(vec![1u8; 1000]);
        let b = std::hint::black_box(vec![2u8; 500]);
        drop(a);
        drop(b);
        drop(std::hint::black_box(vec![3u8; 200]));
    });
    assert_eq!(m.count, 3);
    assert_eq!(m.bytes, 1700);
    assert_eq!(m.peak_bytes, 1500, "{m:?}");
}

#[test]
fn other_threads_are_not_counted() {
    let n = allocations(|| {
        let h = std::thread::spawn(|| (0..100).map(|k| vec![0u8; k + 1]).count());
        std::hint::black_box(h.join().unwrap());
    });
    // Spawning allocates on this thread (the handle, the thread's name and result slots), but
    // far fewer times than the 100 vectors of the other thread.
    assert!(n < 100, "{n}");
}
