//! quicksand-coupling: fluid–grain coupling by momentum exchange (SPEC §2.5). The only crate
//! that knows both the fluid (quicksand-lbm) and the grains (quicksand-dem).
//!
//! One coupled step, in the order of the paper's §2.3 ([`step::CoupledSystem::step`]):
//! 1. **map grains** ([`mapping`]): node ownership by bounding boxes, periodic; covered and
//!    uncovered nodes with their momentum ([`refill`]);
//! 2. **stream/collide with bounce-back**: the fluid kernel (moving halfway bounce-back with
//!    Ladd's term); the momentum it exchanges is counted from the same populations
//!    ([`momentum_exchange`]);
//! 3. **fluid forces and torques**: momentum exchange + the Shan–Chen force between fluid and
//!    solid nodes ([`shan_chen_solid`]), converted to model units by [`quicksand_lbm::units::Units`];
//! 4. **N_sub DEM sub-steps** with those forces held constant ([`subcycle`]).
//!
//! Lattice units inside [`coupling::FluidGrainCoupling`]; model SI units in the DEM.

// Component loops `for c in 0..3` over [f64; 3] read more clearly than iterator chains here.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod checkpoint;
pub mod coupling;
pub mod error;
pub mod frame;
mod link_pass;
pub mod mapping;
pub mod momentum_exchange;
pub mod refill;
pub mod shan_chen_solid;
pub mod step;
pub mod subcycle;
pub mod timing;
pub mod verify;

pub use coupling::{CouplingParams, FluidGrainCoupling, GrainForce, GrainLu};
pub use error::CouplingError;
pub use frame::LatticeFrame;
pub use momentum_exchange::MomentumRule;
pub use step::{CoupledSystem, FluidGravity};
pub use timing::StageTimes;
