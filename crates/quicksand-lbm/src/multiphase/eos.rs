//! Shan–Chen pseudopotentials ψ(ρ) and the equations of state they imply (lattice units).
//!
//! The single-component Shan–Chen force F(x) = −G ψ(x) Σ_{i≠0} w_i ψ(x + e_i) e_i gives, to
//! second order, the non-ideal bulk pressure (Shan & Chen 1993, Phys. Rev. E 47, 1815,
//! doi:10.1103/PhysRevE.47.1815; 1994, Phys. Rev. E 49, 2941, doi:10.1103/PhysRevE.49.2941)
//!
//! ```text
//! p(ρ) = c_s² ρ + (G c_s² / 2) ψ(ρ)²,        c_s² = 1/3.
//! ```
//!
//! Two families of ψ are provided:
//!
//! * **Exponential** ψ = ψ0 (1 − exp(−ρ/ρ0)) (Shan & Chen 1993; the paper's Eq. 11 with
//!   ψ0 = ρ0 = 1). A phase transition needs G < G_c = −4 ρ0/ψ0²; the critical density is
//!   ρ0 ln 2.
//! * **EOS-based** ψ = sqrt(2 (p_EOS(ρ) − c_s² ρ) / (G c_s²)) (Yuan & Schaefer 2006, Phys.
//!   Fluids 18, 042101, doi:10.1063/1.2187070), so that the Shan–Chen pressure *is* p_EOS:
//!   van der Waals, Carnahan–Starling and Peng–Robinson, with R = 1 and the paper's lattice
//!   parameters. G only rescales ψ (ψ ∝ |G|^{-1/2}); the force and p do not depend on it.
//!   G must be negative, and ψ is real only where p_EOS(ρ) < c_s² ρ.
//!
//! Temperatures are absolute lattice temperatures `t`; the constructors take T/T_c and
//! compute T_c from the EOS (see [`Potential::critical_temperature`]).
//!
//! Everything here is allocation-free and branch-light: these functions run per node per step.

use serde::{Deserialize, Serialize};

use super::expm1::exp_m1;
use crate::units::CS2;

/// A parameter of a [`Potential`] (or the coupling strength G) outside its allowed range, or a
/// density where an EOS-based ψ is not real.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EosError {
    /// A parameter is outside its allowed range.
    #[error("{potential}: {name} = {value} is not allowed; it must be {allowed}")]
    InvalidParameter {
        /// Potential name, as [`Potential::name`].
        potential: &'static str,
        /// Parameter name (`G`, `T/T_c`, `a`, …).
        name: &'static str,
        /// The offending value.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// ψ² = 2 (p_EOS − c_s² ρ)/(G c_s²) is negative (or not finite) at this density.
    #[error(
        "{potential}: ψ is not real at ρ = {rho} with G = {g} (ψ² = {psi_squared}); \
         EOS-based ψ needs p_EOS(ρ) < c_s² ρ and G < 0, and ρ inside the EOS's domain"
    )]
    PsiNotReal {
        /// Potential name.
        potential: &'static str,
        /// Density (lattice units).
        rho: f64,
        /// Coupling strength.
        g: f64,
        /// The value of ψ² found.
        psi_squared: f64,
    },
}

/// A Shan–Chen pseudopotential ψ(ρ), lattice units (δx = δt = 1, R = 1).
///
/// `t` is the absolute lattice temperature (use the constructors, which take T/T_c).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Potential {
    /// ψ = ψ0 (1 − exp(−ρ/ρ0)) (Shan & Chen 1993).
    Exponential {
        /// Amplitude ψ0 > 0.
        psi0: f64,
        /// Density scale ρ0 > 0.
        rho0: f64,
    },
    /// van der Waals, p = ρ T/(1 − bρ) − a ρ².  T_c = 8a/(27b), ρ_c = 1/(3b).
    VanDerWaals {
        /// Attraction a > 0.
        a: f64,
        /// Co-volume b > 0.
        b: f64,
        /// Temperature (lattice units).
        t: f64,
    },
    /// Carnahan–Starling, p = ρ T (1 + η + η² − η³)/(1 − η)³ − a ρ², η = bρ/4.
    /// T_c ≈ 0.3773 a/b, ρ_c ≈ 0.5218/b.
    CarnahanStarling {
        /// Attraction a > 0.
        a: f64,
        /// Co-volume b > 0.
        b: f64,
        /// Temperature (lattice units).
        t: f64,
    },
    /// Peng–Robinson, p = ρ T/(1 − bρ) − a α(T) ρ²/(1 + 2bρ − b²ρ²),
    /// α = [1 + κ(1 − sqrt(T/T_c))]², κ = 0.37464 + 1.54226 ω − 0.26992 ω².
    /// T_c ≈ 0.1701 a/b, ρ_c ≈ 0.2531/b.
    PengRobinson {
        /// Attraction a > 0.
        a: f64,
        /// Co-volume b > 0.
        b: f64,
        /// Temperature (lattice units).
        t: f64,
        /// Acentric factor ω (0.344 for water).
        omega: f64,
    },
}

impl Default for Potential {
    /// The paper's ψ = 1 − exp(−ρ) (Eq. 11).
    fn default() -> Self {
        Self::exponential()
    }
}

/// Root in (0, 1) of 3x³ + 3x² + 3x − 1 = 0: the Peng–Robinson critical packing x_c = b ρ_c,
/// by Cardano (one real root): x_c = (−1 + ∛(8 + 6√2) + ∛(8 − 6√2))/3 ≈ 0.253077.
fn peng_robinson_xc() -> f64 {
    let s = 6.0 * std::f64::consts::SQRT_2;
    (-1.0 + (8.0 + s).cbrt() + (8.0 - s).cbrt()) / 3.0
}

/// T_c b / a for Peng–Robinson (R = 1): from dp/dρ = d²p/dρ² = 0 with α = 1,
/// T_c = (a/b) (1 − x)² 2x(1 + x)/(1 + 2x − x²)² at x = x_c (≈ 0.170144).
fn peng_robinson_tc_ratio() -> f64 {
    let x = peng_robinson_xc();
    let d = 1.0 + 2.0 * x - x * x;
    (1.0 - x) * (1.0 - x) * 2.0 * x * (1.0 + x) / (d * d)
}

/// Root in (0, 1/2) of η⁵ − 5η⁴ + 4η³ + 20η² + 5η − 1 = 0, the Carnahan–Starling critical
/// packing fraction η_c ≈ 0.130444 (from dp/dρ = d²p/dρ² = 0), by bisection (not hot).
fn carnahan_starling_eta_c() -> f64 {
    let f = |x: f64| ((((x - 5.0) * x + 4.0) * x + 20.0) * x + 5.0) * x - 1.0;
    let (mut lo, mut hi) = (0.0_f64, 0.5_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// T_c b / a for Carnahan–Starling (R = 1): RT_c = 8 a η_c /(b d(ηZ)/dη|η_c) (≈ 0.377315).
fn carnahan_starling_tc_ratio() -> f64 {
    let eta = carnahan_starling_eta_c();
    8.0 * eta / cs_compressibility(eta)
}

/// d(ηZ)/dη for Carnahan–Starling: (1 + 4η + 4η² − 4η³ + η⁴)/(1 − η)⁴.
#[inline]
fn cs_compressibility(eta: f64) -> f64 {
    let om = 1.0 - eta;
    let om2 = om * om;
    (1.0 + eta * (4.0 + eta * (4.0 + eta * (-4.0 + eta)))) / (om2 * om2)
}

#[inline]
fn pr_kappa(omega: f64) -> f64 {
    0.37464 + 1.54226 * omega - 0.26992 * omega * omega
}

#[inline]
fn pr_alpha(a: f64, b: f64, t: f64, omega: f64) -> f64 {
    let tc = peng_robinson_tc_ratio() * a / b;
    let s = 1.0 + pr_kappa(omega) * (1.0 - (t / tc).sqrt());
    s * s
}

impl Potential {
    /// ψ = 1 − exp(−ρ): ψ0 = ρ0 = 1 (the paper's Eq. 11; the default).
    pub const fn exponential() -> Self {
        Self::Exponential {
            psi0: 1.0,
            rho0: 1.0,
        }
    }

    /// ψ = ψ0 (1 − exp(−ρ/ρ0)).
    pub const fn exponential_with(psi0: f64, rho0: f64) -> Self {
        Self::Exponential { psi0, rho0 }
    }

    /// van der Waals with Yuan & Schaefer's a = 9/49, b = 2/21 (T_c = 4/7, ρ_c = 3.5),
    /// at T = `t_over_tc` · T_c.
    pub fn van_der_waals(t_over_tc: f64) -> Self {
        let (a, b) = (9.0 / 49.0, 2.0 / 21.0);
        Self::VanDerWaals {
            a,
            b,
            t: t_over_tc * 8.0 * a / (27.0 * b),
        }
    }

    /// Carnahan–Starling with Yuan & Schaefer's a = 1, b = 4, R = 1 (T_c ≈ 0.094329,
    /// ρ_c ≈ 0.130444), at T = `t_over_tc` · T_c.
    pub fn carnahan_starling(t_over_tc: f64) -> Self {
        let (a, b) = (1.0, 4.0);
        Self::CarnahanStarling {
            a,
            b,
            t: t_over_tc * carnahan_starling_tc_ratio() * a / b,
        }
    }

    /// Peng–Robinson with Yuan & Schaefer's a = 2/49, b = 2/21, ω = 0.344 (water)
    /// (T_c ≈ 0.072919, ρ_c ≈ 2.6573), at T = `t_over_tc` · T_c.
    pub fn peng_robinson(t_over_tc: f64) -> Self {
        let (a, b, omega) = (2.0 / 49.0, 2.0 / 21.0, 0.344);
        Self::PengRobinson {
            a,
            b,
            t: t_over_tc * peng_robinson_tc_ratio() * a / b,
            omega,
        }
    }

    /// Short name, for messages and outputs.
    pub const fn name(&self) -> &'static str {
        match self {
            Self::Exponential { .. } => "exponential",
            Self::VanDerWaals { .. } => "van der Waals",
            Self::CarnahanStarling { .. } => "Carnahan-Starling",
            Self::PengRobinson { .. } => "Peng-Robinson",
        }
    }

    /// Whether ψ is derived from an equation of state (Yuan & Schaefer 2006).
    pub const fn is_eos_based(&self) -> bool {
        !matches!(self, Self::Exponential { .. })
    }

    /// Critical temperature T_c of an EOS (lattice units, R = 1), computed from
    /// dp/dρ = d²p/dρ² = 0; `None` for the exponential ψ (which has a critical G instead).
    pub fn critical_temperature(&self) -> Option<f64> {
        match *self {
            Self::Exponential { .. } => None,
            Self::VanDerWaals { a, b, .. } => Some(8.0 * a / (27.0 * b)),
            Self::CarnahanStarling { a, b, .. } => Some(carnahan_starling_tc_ratio() * a / b),
            Self::PengRobinson { a, b, .. } => Some(peng_robinson_tc_ratio() * a / b),
        }
    }

    /// Critical density ρ_c (lattice units): ρ0 ln 2 for the exponential ψ (at G = G_c),
    /// 1/(3b) (vdW), 4η_c/b (CS), x_c/b (PR).
    pub fn critical_density(&self) -> f64 {
        match *self {
            Self::Exponential { rho0, .. } => rho0 * std::f64::consts::LN_2,
            Self::VanDerWaals { b, .. } => 1.0 / (3.0 * b),
            Self::CarnahanStarling { b, .. } => 4.0 * carnahan_starling_eta_c() / b,
            Self::PengRobinson { b, .. } => peng_robinson_xc() / b,
        }
    }

    /// Critical coupling G_c = −4 ρ0/ψ0² of the exponential ψ (the maximum of ψψ' is
    /// ψ0²/(4ρ0), at ρ = ρ0 ln 2); `None` for EOS-based ψ, where G is only a scale.
    pub fn critical_g(&self) -> Option<f64> {
        match *self {
            Self::Exponential { psi0, rho0 } => Some(-4.0 * rho0 / (psi0 * psi0)),
            _ => None,
        }
    }

    /// T/T_c for an EOS-based ψ, `None` for the exponential ψ.
    pub fn t_over_tc(&self) -> Option<f64> {
        let t = match *self {
            Self::Exponential { .. } => return None,
            Self::VanDerWaals { t, .. }
            | Self::CarnahanStarling { t, .. }
            | Self::PengRobinson { t, .. } => t,
        };
        self.critical_temperature().map(|tc| t / tc)
    }

    /// Upper end of the density domain: 1/b (vdW, PR), 4/b (CS), +∞ (exponential).
    pub fn max_density(&self) -> f64 {
        match *self {
            Self::Exponential { .. } => f64::INFINITY,
            Self::VanDerWaals { b, .. } | Self::PengRobinson { b, .. } => 1.0 / b,
            Self::CarnahanStarling { b, .. } => 4.0 / b,
        }
    }

    /// Checks the parameters and G once, before a run: G < 0 (attraction; needed for a
    /// phase transition and, for EOS-based ψ, for ψ to be real), ψ0, ρ0 > 0, a, b > 0,
    /// 0 < T/T_c < 1 (two-phase coexistence), ω finite.
    ///
    /// It does not require G < G_c for the exponential ψ (a supercritical, single-phase
    /// non-ideal fluid is legitimate); [`crate::multiphase::coexistence`] reports that case.
    pub fn validate(&self, g: f64) -> Result<(), EosError> {
        let potential = self.name();
        let check = |ok: bool, name, value, allowed| {
            if ok {
                Ok(())
            } else {
                Err(EosError::InvalidParameter {
                    potential,
                    name,
                    value,
                    allowed,
                })
            }
        };
        check(
            g.is_finite() && g < 0.0,
            "G",
            g,
            "finite and negative (attractive) for a phase transition",
        )?;
        match *self {
            Self::Exponential { psi0, rho0 } => {
                check(
                    psi0.is_finite() && psi0 > 0.0,
                    "psi0",
                    psi0,
                    "finite and > 0",
                )?;
                check(
                    rho0.is_finite() && rho0 > 0.0,
                    "rho0",
                    rho0,
                    "finite and > 0",
                )?;
            }
            Self::VanDerWaals { a, b, .. }
            | Self::CarnahanStarling { a, b, .. }
            | Self::PengRobinson { a, b, .. } => {
                check(a.is_finite() && a > 0.0, "a", a, "finite and > 0")?;
                check(b.is_finite() && b > 0.0, "b", b, "finite and > 0")?;
                if let Self::PengRobinson { omega, .. } = *self {
                    check(omega.is_finite(), "omega", omega, "finite")?;
                }
                let tr = self.t_over_tc().unwrap_or(f64::NAN);
                check(
                    tr.is_finite() && tr > 0.0 && tr < 1.0,
                    "T/T_c",
                    tr,
                    "in (0, 1) for two-phase coexistence",
                )?;
            }
        }
        Ok(())
    }

    /// The equation of state p_EOS(ρ) of an EOS-based ψ (lattice units, R = 1); for the
    /// exponential ψ this is the Shan–Chen pressure itself (see [`Potential::pressure`]).
    #[inline]
    fn p_eos(&self, rho: f64) -> f64 {
        match *self {
            Self::Exponential { .. } => unreachable_exponential(),
            Self::VanDerWaals { a, b, t } => rho * t / (1.0 - b * rho) - a * rho * rho,
            Self::CarnahanStarling { a, b, t } => {
                let eta = 0.25 * b * rho;
                let om = 1.0 - eta;
                rho * t * (1.0 + eta * (1.0 + eta * (1.0 - eta))) / (om * om * om) - a * rho * rho
            }
            Self::PengRobinson { a, b, t, omega } => {
                let br = b * rho;
                rho * t / (1.0 - br)
                    - pr_alpha(a, b, t, omega) * a * rho * rho / (1.0 + br * (2.0 - br))
            }
        }
    }

    /// dp_EOS/dρ at fixed temperature.
    #[inline]
    fn dp_eos(&self, rho: f64) -> f64 {
        match *self {
            Self::Exponential { .. } => unreachable_exponential(),
            Self::VanDerWaals { a, b, t } => {
                let om = 1.0 - b * rho;
                t / (om * om) - 2.0 * a * rho
            }
            Self::CarnahanStarling { a, b, t } => {
                t * cs_compressibility(0.25 * b * rho) - 2.0 * a * rho
            }
            Self::PengRobinson { a, b, t, omega } => {
                let br = b * rho;
                let om = 1.0 - br;
                let d = 1.0 + br * (2.0 - br);
                t / (om * om) - pr_alpha(a, b, t, omega) * a * 2.0 * rho * (1.0 + br) / (d * d)
            }
        }
    }

    /// ψ² (well defined everywhere in the domain, of either sign): ψ0²(1 − e^{−ρ/ρ0})² or
    /// 2 (p_EOS − c_s² ρ)/(G c_s²). ψ is real where this is ≥ 0.
    #[inline]
    pub fn psi_squared(&self, rho: f64, g: f64) -> f64 {
        match *self {
            Self::Exponential { psi0, rho0 } => {
                let s = psi0 * (-exp_m1(-rho / rho0));
                s * s
            }
            _ => 2.0 * (self.p_eos(rho) - CS2 * rho) / (g * CS2),
        }
    }

    /// ψ(ρ) for kernels: assumes the state is valid (see [`Potential::try_psi`]).
    ///
    /// For an EOS-based ψ at a density where p_EOS(ρ) > c_s² ρ (or with G ≥ 0) the result is
    /// NaN (the square root of a negative number), so that an invalid state shows up in the
    /// solver's NaN checks rather than as silently wrong forces.
    #[inline]
    pub fn psi(&self, rho: f64, g: f64) -> f64 {
        match *self {
            Self::Exponential { psi0, rho0 } => -psi0 * exp_m1(-rho / rho0),
            _ => self.psi_squared(rho, g).sqrt(),
        }
    }

    /// [`Potential::psi`] of every density of `rho` into `out` (of the same length): the
    /// same bits node for node, the exponential form a block of densities at a time
    /// ([`super::expm1::psi_exponential_row`]).
    #[inline]
    pub fn psi_row(&self, rho: &[f64], out: &mut [f64], g: f64) {
        assert_eq!(rho.len(), out.len());
        match *self {
            Self::Exponential { psi0, rho0 } => {
                super::expm1::psi_exponential_row(rho, out, psi0, rho0)
            }
            _ => {
                for (o, &r) in out.iter_mut().zip(rho) {
                    *o = self.psi(r, g);
                }
            }
        }
    }

    /// ψ(ρ), or an error where it is not real (EOS-based ψ with p_EOS(ρ) ≥ c_s² ρ, G ≥ 0, or
    /// ρ outside the EOS's domain (0, ρ_max)).
    pub fn try_psi(&self, rho: f64, g: f64) -> Result<f64, EosError> {
        let s2 = self.psi_squared(rho, g);
        let in_domain = rho >= 0.0 && rho < self.max_density();
        if s2.is_finite() && s2 >= 0.0 && in_domain {
            Ok(s2.sqrt())
        } else {
            Err(EosError::PsiNotReal {
                potential: self.name(),
                rho,
                g,
                psi_squared: s2,
            })
        }
    }

    /// dψ/dρ: (ψ0/ρ0) e^{−ρ/ρ0}, or (dp_EOS/dρ − c_s²)/(G c_s² ψ) for EOS-based ψ (infinite
    /// where ψ = 0, NaN where ψ is not real).
    #[inline]
    pub fn dpsi_drho(&self, rho: f64, g: f64) -> f64 {
        match *self {
            Self::Exponential { psi0, rho0 } => psi0 / rho0 * (-rho / rho0).exp(),
            _ => (self.dp_eos(rho) - CS2) / (g * CS2 * self.psi(rho, g)),
        }
    }

    /// Bulk pressure p = c_s² ρ + (G c_s²/2) ψ² (lattice units). For EOS-based ψ this equals
    /// p_EOS(ρ), which is what is returned (exact, and defined even where ψ is not real).
    #[inline]
    pub fn pressure(&self, rho: f64, g: f64) -> f64 {
        match *self {
            Self::Exponential { .. } => CS2 * rho + 0.5 * g * CS2 * self.psi_squared(rho, g),
            _ => self.p_eos(rho),
        }
    }

    /// dp/dρ = c_s² + G c_s² ψ ψ' (= dp_EOS/dρ for EOS-based ψ). Its value in the liquid sets
    /// the lattice fluid's bulk modulus K = ρ dp/dρ (SPEC §9).
    #[inline]
    pub fn dp_drho(&self, rho: f64, g: f64) -> f64 {
        match *self {
            Self::Exponential { .. } => CS2 + g * CS2 * self.psi(rho, g) * self.dpsi_drho(rho, g),
            _ => self.dp_eos(rho),
        }
    }
}

/// `p_eos`/`dp_eos` are only called for EOS-based variants; the exponential ψ has no
/// separate EOS. Kept out of line so the hot match stays small.
#[cold]
#[inline(never)]
fn unreachable_exponential() -> f64 {
    f64::NAN
}
