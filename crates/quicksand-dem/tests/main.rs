//! The integration tests of this crate, one module per file of `tests/`, built as one
//! binary (`[[test]] integration` in Cargo.toml, `autotests = false`): each file used
//! to be a binary of its own, linked and monomorphised again, and the clean build of
//! the tests took most of CI's time. A new file of `tests/` is declared below;
//! `every_test_file_is_declared` (crates/quicksand/tests/main.rs) fails if one is not.

mod bad_parameters;
mod bench_smoke;
mod checkpoint_resume_bit_identical;
mod contact_forces;
mod energy_conservation;
mod external_force;
mod history_across_rebuilds;
mod history_reset_on_separation;
mod incline;
mod measurements;
mod moving_base_wall;
mod packing;
mod periodic_seam;
mod restitution;
mod step_fusion;
mod thread_count_determinism;
