//! Shan–Chen interaction between fluid nodes and a grain's solid nodes (SPEC §2.3):
//! solid nodes carry the wall pseudopotential ψ(ρ_w), which sets the wettability, and the
//! fluid kernel applies F(x) ∋ −G ψ(x) w_i ψ(ρ_w) e_i on each fluid node x next to a solid
//! node x + e_i. By Newton's third law the grain receives the opposite,
//! F_p = Σ_links G ψ(x) w_i ψ_s e_i, torque Σ (x_b − X) × F (the pair force acts along the
//! link, so any point on it gives the same torque). Lattice units; ψ is read from the
//! fluid's last step, so this is exactly the force that step applied.

use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::lattice::Q_MAX;
use quicksand_lbm::{Grid, Lattice};

use crate::momentum_exchange::{cross, lever, BoundaryNode};

/// Force and torque on one grain from the Shan–Chen interaction with the fluid, summed
/// over the links of its boundary nodes.
pub fn force_torque<L: Lattice>(
    grid: &Grid,
    psi: &[f64],
    g: f64,
    body: &BodyMotion,
    nodes: &[BoundaryNode],
    psi_ref: f64,
    constant_wall: bool,
) -> ([f64; 3], [f64; 3]) {
    let dims = [grid.nx as f64, grid.ny as f64, grid.nz as f64];
    let mut force = [0.0; 3];
    let mut torque = [0.0; 3];
    let mut offset = [0isize; Q_MAX];
    for (i, o) in offset.iter_mut().enumerate().take(L::Q) {
        let e = L::E[i];
        *o = e[0] as isize + grid.nx as isize * (e[1] as isize + grid.ny as isize * e[2] as isize);
    }
    let n = [grid.nx, grid.ny, grid.nz];
    for &b in nodes {
        let psi_x = psi[b.fluid as usize];
        let [x, y, z] = b.pos.map(|c| c as usize);
        // Neighbours by a fixed offset away from the periodic seams.
        let interior = (0..3).all(|a| b.pos[a] >= 1 && (b.pos[a] as usize) + 1 < n[a]);
        for i in b.links() {
            let e = L::E[i];
            let s = if interior {
                (b.fluid as isize + offset[i]) as usize
            } else {
                grid.neighbor(x, y, z, e)
            };
            // The excess over a uniform fluid at ψ_ref (CouplingParams::reference_density).
            let fl = link_force::<L>(g, pair_excess(psi_x, psi[s], psi_ref, constant_wall), i);
            let t = cross(lever(b.midpoint::<L>(i), body.center, dims), fl);
            for a in 0..3 {
                force[a] += fl[a];
                torque[a] += t[a];
            }
        }
    }
    (force, torque)
}

/// A link's ψ product ψ_x ψ_s less the uniform reference fluid's, whose part sums to zero
/// over a closed surface: (ψ_x − ψ_ref) ψ_s when every solid carries the one ψ_w (a
/// constant wall), ψ_x ψ_s − ψ_ref² when the solids take their fluid neighbours' ψ
/// (neutral wetting; there the solids' ψ varies, and subtracting ψ_ref ψ_s would leave
/// G ψ_ref Σ ψ_s w_i e_i on the grain, a force the fluid never feels).
#[inline]
pub(crate) fn pair_excess(psi_x: f64, psi_s: f64, psi_ref: f64, constant_wall: bool) -> f64 {
    if constant_wall {
        (psi_x - psi_ref) * psi_s
    } else {
        psi_x * psi_s - psi_ref * psi_ref
    }
}

/// The Shan–Chen pair force the grain receives from link i: G w_i e_i times the link's
/// [`pair_excess`].
#[inline]
pub(crate) fn link_force<L: Lattice>(g: f64, pair: f64, i: usize) -> [f64; 3] {
    let m = g * pair * L::W[i];
    let e = L::EF[i];
    [0, 1, 2].map(|a| m * e[a])
}
