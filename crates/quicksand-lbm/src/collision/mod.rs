//! Collision operators. Both are evaluated in the two-relaxation-time form
//! f_i' = f_i − ω⁺ (f_i⁺ − f_i^{eq+}) − ω⁻ (f_i⁻ − f_i^{eq−}); BGK is the case ω⁺ = ω⁻,
//! which reproduces f_i − ω (f_i − f_i^eq) exactly, so one kernel serves both.

mod bgk;
pub(crate) mod node;
mod trt;
pub(crate) mod vector;

pub use trt::MAGIC_DEFAULT;

use crate::error::LbmError;

/// A collision operator with its relaxation parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Collision {
    /// Single relaxation time τ (Bhatnagar, Gross & Krook 1954).
    Bgk { tau: f64 },
    /// Two relaxation times with the magic parameter Λ = (τ⁺ − ½)(τ⁻ − ½)
    /// (Ginzburg, Verhaeghe & d'Humières 2008).
    Trt { tau: f64, magic: f64 },
}

/// The rates the kernel uses: ω⁺ (even, sets the viscosity) and ω⁻ (odd).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rates {
    pub omega_plus: f64,
    pub omega_minus: f64,
}

impl Collision {
    /// The viscous relaxation time τ (= τ⁺): ν = c_s² (τ − ½).
    pub fn tau(&self) -> f64 {
        match *self {
            Collision::Bgk { tau } | Collision::Trt { tau, .. } => tau,
        }
    }

    /// Checks τ > ½ and Λ > 0.
    pub fn validate(&self) -> Result<(), LbmError> {
        let tau = self.tau();
        if !(tau.is_finite() && tau > 0.5) {
            return Err(LbmError::invalid(
                "tau",
                tau,
                "> 0.5 (the viscosity c_s²(τ − ½) must be positive)",
            ));
        }
        if let Collision::Trt { magic, .. } = *self {
            if !(magic.is_finite() && magic > 0.0) {
                return Err(LbmError::invalid(
                    "magic",
                    magic,
                    "> 0 (Λ = (τ⁺ − ½)(τ⁻ − ½))",
                ));
            }
        }
        Ok(())
    }

    /// Relaxation rates for the kernel.
    pub fn rates(&self) -> Rates {
        match *self {
            Collision::Bgk { tau } => bgk::rates(tau),
            Collision::Trt { tau, magic } => trt::rates(tau, magic),
        }
    }

    pub fn name(&self) -> &'static str {
        match self {
            Collision::Bgk { .. } => "bgk",
            Collision::Trt { .. } => "trt",
        }
    }
}
