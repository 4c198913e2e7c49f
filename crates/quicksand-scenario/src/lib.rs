//! quicksand-scenario: what a liquefaction run is made of above the solvers —
//! configuration and built-ins, base motions, deposit, bubbles, probes, outputs, the
//! run of one scenario and the study of several.

pub mod checkpoint;
pub mod config;
pub mod motion;
pub mod output;
pub mod run;
pub mod study;
