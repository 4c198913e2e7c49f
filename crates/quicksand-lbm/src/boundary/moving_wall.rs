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

/// e·v for a direction known only at run time: (e_x v_x + e_y v_y) + e_z v_z, the
/// products and sums of [`crate::equilibrium::dot`] in its order. Where `dot` skips a
/// zero component this adds its product, ±0, which leaves a non-zero sum unchanged and
/// can change only the sign of a zero one; the staging adds the term to f*_ī ≠ 0, so
/// the value bounced back has the same bits. Without the selects that matched `dot`'s
/// zeros (session 28), a link's term is five multiplications and three additions.
#[inline(always)]
fn dot_dynamic(e: [f64; 3], v: [f64; 3]) -> f64 {
    (e[0] * v[0] + e[1] * v[1]) + e[2] * v[2]
}
