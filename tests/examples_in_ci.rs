//! Every Rust example under examples/ is run by CI (.ci/run), where it checks its own result.

#[test]
fn every_example_is_run_by_ci() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let ci = std::fs::read_to_string(root.join(".ci/run")).unwrap();
    let line = ci.lines().find(|l| l.starts_with("for example in ")).expect("the examples loop of .ci/run");
    let listed: Vec<&str> = line.trim_start_matches("for example in ").trim_end_matches("; do").split_whitespace().collect();
    let mut examples: Vec<String> = std::fs::read_dir(root.join("examples"))
        .unwrap()
        .filter_map(|e| e.ok()?.file_name().into_string().ok()?.strip_suffix(".rs").map(str::to_string))
        .collect();
    examples.sort();
    let mut sorted = listed.clone();
    sorted.sort();
    assert_eq!(sorted, examples, ".ci/run runs {listed:?}, examples/ holds {examples:?}");
}
