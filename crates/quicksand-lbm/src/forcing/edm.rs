//! Exact difference method (Kupershtokh, Medvedev & Karpov 2009, Comput. Math. Appl. 58,
//! 965, doi:10.1016/j.camwa.2009.02.024): equilibrium at u = Σ f e/ρ, plus the unrelaxed
//! source ΔS_i = f_i^eq(ρ, u + F/ρ) − f_i^eq(ρ, u). Its coexistence densities do not
//! depend on τ.

use crate::real::Real;

/// Even part of ΔS_i for one direction: w ρ [9/2 ((e·v)² − (e·u)²) − 3/2 (v² − u²)].
#[inline(always)]
pub(crate) fn source_even<T: Real>(w_rho: T, eu: T, ev: T, du2: T) -> T {
    w_rho * (T::from_f64(4.5) * (ev * ev - eu * eu) - T::from_f64(1.5) * du2)
}

/// Odd part: 3 w ρ e·Δu.
#[inline(always)]
pub(crate) fn source_odd<T: Real>(w_rho: T, edu: T) -> T {
    T::from_f64(3.0) * w_rho * edu
}
