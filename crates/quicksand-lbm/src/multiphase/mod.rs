//! Shan–Chen single-component multiphase: pseudopotentials, equations of state and the
//! mean-field coexistence they imply.

pub mod coexistence;
pub mod eos;
pub mod expm1;
