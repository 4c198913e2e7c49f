//! quicksand-lbm: the lattice Boltzmann fluid (SPEC §2.1–2.4). It knows nothing of grains.
//!
//! - [`lattice`]: D3Q15 (the paper's Table 1 order), D3Q19, D3Q27 as const tables;
//! - [`collision`]: BGK and TRT; [`forcing`]: Guo, velocity shift, exact difference;
//! - [`multiphase`]: Shan–Chen pseudopotentials, EOS, mean-field coexistence;
//! - [`boundary`]: halfway bounce-back, moving walls (Ladd), constant-pressure face;
//! - [`fluid::Fluid`]: state and the step; [`units::Units`]: lattice ↔ SI conversions.
//!
//! Populations are stored structure-of-arrays, `f[i * n + node]`, generic over f32/f64.

pub mod aa;
pub mod bench;
pub mod binary;
pub mod boundary;
mod clock;
pub mod collision;
pub mod equilibrium;
pub mod error;
pub mod fluid;
pub mod forcing;
pub mod grid;
pub mod lattice;
mod memory;
pub mod multiphase;
pub mod prefetch;
pub mod real;
mod stream_collide;
pub mod units;
pub mod verify;

/// Lets the step use the vector kernels where the CPU has them (the default: AVX-512,
/// else AVX2), or forces the portable kernels (`false`). All give the same bits for every
/// non-zero value (`tests/vector_kernels.rs`); the switch exists for comparisons and
/// benchmarks, and is process-wide.
pub fn set_vector_kernels(on: bool) {
    collision::vector::ENABLED.store(on, std::sync::atomic::Ordering::Relaxed);
}

/// Streaming (non-temporal) stores in the f64 two-grid pull on AVX-512: `None` (the
/// default) where the two population grids exceed twice the last-level cache, `Some(true)`
/// wherever the kernel can (grids whose node count is a multiple of 8), `Some(false)`
/// never. The same bits either way (`tests/vector_kernels.rs`); process-wide, for tests
/// and comparisons.
pub fn set_streaming_stores(mode: Option<bool>) {
    let v = match mode {
        None => 0,
        Some(true) => 1,
        Some(false) => 2,
    };
    collision::vector::STREAMING.store(v, std::sync::atomic::Ordering::Relaxed);
}

/// Whether steps use vector kernels now (enabled and supported by this CPU).
pub fn vector_kernels() -> bool {
    collision::vector::isa() != collision::vector::Isa::Portable
}

/// The kernels steps use now: "avx512", "avx2" or "portable".
pub fn kernels_name() -> &'static str {
    collision::vector::isa().name()
}

pub use collision::Collision;
pub use error::LbmError;
pub use fluid::{Fluid, FluidParams, ShanChen};
pub use forcing::Forcing;
pub use grid::Grid;
pub use lattice::{Lattice, LatticeKind, D3Q15, D3Q19, D3Q27};
pub use real::{Precision, Real};
