//! Moving solid walls (Ladd 1994, J. Fluid Mech. 271, 285): a population bounced back
//! from a wall moving with velocity u_b at the link midpoint gains
//! 2 w_i ρ (e_i·u_b)/c_s², e_i the direction of the population after the bounce
//! (from the wall into the fluid). ρ is the density of the fluid node.

use crate::lattice::{Lattice, CS2, Q_MAX};

/// The moving-wall correction for the population arriving along e_i.
#[inline(always)]
pub(crate) fn ladd_term<L: Lattice>(i: usize, rho: f64, ub: [f64; 3]) -> f64 {
    let k = const { ladd_factors::<L>() };
    k[i] * rho * dot_dynamic(L::EF[i], ub)
}

/// 2 w_i / c_s² per direction (a multiplication in the staging's per-link work instead
/// of a division).
const fn ladd_factors<L: Lattice>() -> [f64; Q_MAX] {
    let mut k = [0.0; Q_MAX];
    let mut i = 0;
    while i < L::Q {
        k[i] = 2.0 * L::W[i] / CS2;
        i += 1;
    }
    k
}

/// [`crate::equilibrium::dot`] for a direction known only at run time, without its
/// branches and with the same bits: ±v_c added for components ±1, −0.0 (which leaves
/// any sum unchanged) for the zero ones.
#[inline(always)]
fn dot_dynamic(e: [f64; 3], v: [f64; 3]) -> f64 {
    let mut s = -0.0;
    for c in 0..3 {
        s += if e[c] == 0.0 { -0.0 } else { e[c] * v[c] };
    }
    s
}
