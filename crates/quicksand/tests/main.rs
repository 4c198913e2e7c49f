//! The integration tests of this crate, one module per file of `tests/`, built as one
//! binary (`[[test]] integration` in Cargo.toml, `autotests = false`): each file used
//! to be a binary of its own, linked and monomorphised again, and the clean build of
//! the tests took most of CI's time. A new file of `tests/` is declared below;
//! [`every_test_file_is_declared`] (here, for every crate of the workspace) fails if
//! one is not.

mod cli_bad_input;
mod cli_run_exit_codes;
mod study_cli;

/// In every crate of the workspace, every `tests/*.rs` file but `main.rs` (and every
/// directory of shared code) is a module of the crate's one test binary: a file left
/// out of its `tests/main.rs` would silently not run.
#[test]
fn every_test_file_is_declared() {
    let crates = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut missing = Vec::new();
    let mut binaries = 0;
    for krate in std::fs::read_dir(&crates).expect("the crates directory") {
        let tests = krate.expect("a directory entry").path().join("tests");
        let Ok(main) = std::fs::read_to_string(tests.join("main.rs")) else {
            continue;
        };
        binaries += 1;
        for entry in std::fs::read_dir(&tests).expect("a tests directory") {
            let path = entry.expect("a directory entry").path();
            let name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or_default();
            let module = path.is_dir() || path.extension().is_some_and(|e| e == "rs");
            if module && name != "main" && !main.contains(&format!("\nmod {name};\n")) {
                missing.push(path.display().to_string());
            }
        }
    }
    // The five crates with integration tests: lbm, dem, coupling, scenario and this one.
    assert_eq!(binaries, 5, "crates with a tests/main.rs");
    assert!(
        missing.is_empty(),
        "not declared in their tests/main.rs: {missing:?}"
    );
}
