//! The integration tests of this crate, one module per file of `tests/`, built as one
//! binary (`[[test]] integration` in Cargo.toml, `autotests = false`): each file used
//! to be a binary of its own, linked and monomorphised again, and the clean build of
//! the tests took most of CI's time. A new file of `tests/` is declared below;
//! `every_test_file_is_declared` (crates/quicksand/tests/main.rs) fails if one is not.

mod common;

mod at2_integration;
mod bubbles_against_the_box;
mod checkpoint_corrupted_refused;
mod checkpoint_header_never_panics;
mod checkpoint_latest_valid;
mod config_load;
mod config_never_panics;
mod figures;
mod gas_bubbles;
mod initial_profile;
mod mass_drift;
mod measure_projection;
mod motion_bad_input;
mod motion_metrics;
mod multisine_motion;
mod peer_parse;
mod ramped_sine;
mod record_motion;
mod resume_bit_identical;
mod resume_damaged_payload_never_panics;
mod resume_refused;
mod run_determinism;
mod run_dir_lock;
mod run_unstable_stops;
mod series_csv;
mod stop_during_setup;
mod study_end_to_end;
mod study_file;
mod study_findings;
mod study_summary_report;
mod thread_count_determinism;
mod transfer_f0;
mod vtk_roundtrip;
