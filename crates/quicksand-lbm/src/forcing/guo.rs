//! Guo, Zheng & Shi (2002), "Discrete lattice effects on the forcing term in the lattice
//! Boltzmann method", Phys. Rev. E 65, 046308, doi:10.1103/PhysRevE.65.046308.
//!
//! Equilibrium at u = (Σ f e + F/2)/ρ and the source
//! S_i = w_i [3 (e_i − u) + 9 (e_i·u) e_i]·F, added with the factor (1 − ω/2); in TRT
//! its even part takes (1 − ω⁺/2) and its odd part (1 − ω⁻/2). Second-order accurate;
//! the Shan–Chen coexistence densities then depend somewhat on τ.

use crate::real::Real;

/// Even part of S_i (without the relaxation factor): w_i [9 (e·u)(e·F) − 3 u·F].
#[inline(always)]
pub(crate) fn source_even<T: Real>(w: T, eu: T, ef: T, uf: T) -> T {
    w * (T::from_f64(9.0) * eu * ef - T::from_f64(3.0) * uf)
}

/// Odd part of S_i: 3 w_i e·F.
#[inline(always)]
pub(crate) fn source_odd<T: Real>(w: T, ef: T) -> T {
    T::from_f64(3.0) * w * ef
}
