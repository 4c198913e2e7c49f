//! The integration tests of this crate, one module per file of `tests/`, built as one
//! binary (`[[test]] integration` in Cargo.toml, `autotests = false`): each file used
//! to be a binary of its own, linked and monomorphised again, and the clean build of
//! the tests took most of CI's time. A new file of `tests/` is declared below;
//! `every_test_file_is_declared` (crates/quicksand/tests/main.rs) fails if one is not.

mod aa_pattern;
mod bad_input;
mod binary_gas;
mod checkpoint_refuses_other_configuration;
mod checkpoint_resume_bit_identical;
mod chunked_bounce_back;
mod coexistence_case;
mod conservation;
mod eos_coexistence;
mod fluid_gas;
mod laplace_case;
mod lattice_moments;
mod link_record_reuse;
mod moving_wall;
mod neutral_wetting;
mod poiseuille_case;
mod pressure_boundary;
mod restage_bit_identical;
mod taylor_green_case;
mod thread_count_determinism;
mod units_roundtrip;
mod vector_kernels;
