//! The README lists the stabilization tests by hand; the list must be the test rows' list, so a
//! new row that the README does not name fails here.

use naive_control::experiment::suite::TestId;

/// The backticked words of the README's paragraph that starts with `opening`, up to `end`.
fn listed(readme: &str, opening: &str, end: &str) -> Vec<String> {
    let start = readme
        .find(opening)
        .unwrap_or_else(|| panic!("the README has no paragraph starting {opening:?}"));
    let rest = &readme[start + opening.len()..];
    let list = &rest[..rest
        .find(end)
        .unwrap_or_else(|| panic!("the README's list of tests has no {end:?} after it"))];
    list.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

#[test]
fn the_readmes_stabilization_tests_are_the_test_rows() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md"))
        .expect("the README is readable");
    let rows: Vec<String> = TestId::ALL.iter().map(|t| t.as_str().to_string()).collect();
    assert_eq!(
        listed(
            &readme,
            "Stabilization tests (`sweep`):",
            "with the grids of"
        ),
        rows
    );
}
