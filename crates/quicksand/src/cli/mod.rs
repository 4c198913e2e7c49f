//! Flag sets and dispatch, one file per solver family.

pub mod coupling;
pub mod dem;
pub mod fluid;
pub mod motion;
pub mod plot;
pub mod run;
pub mod scenario;
pub mod study;
