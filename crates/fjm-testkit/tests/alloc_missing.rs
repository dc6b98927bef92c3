//! Without `counting_allocator!()` a measurement refuses to answer instead of reporting 0.

#[test]
#[should_panic(expected = "counting allocator is not installed")]
fn a_binary_without_the_allocator_fails() {
    fjm_testkit::alloc::allocations(|| {});
}
