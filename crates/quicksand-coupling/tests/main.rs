//! The integration tests of this crate, one module per file of `tests/`, built as one
//! binary (`[[test]] integration` in Cargo.toml, `autotests = false`): each file used
//! to be a binary of its own, linked and monomorphised again, and the clean build of
//! the tests took most of CI's time. A new file of `tests/` is declared below;
//! `every_test_file_is_declared` (crates/quicksand/tests/main.rs) fails if one is not.

mod checkpoint_resume_bit_identical;
mod light_grain_stability;
mod link_pass_reference;
mod momentum_conservation;
mod periodic_seam;
mod pocket_stability;
mod thread_count_determinism;
mod verify_cases_small;
mod virtual_mass;
