//! Constant-pressure (density) face at the top of the box, z = nz − 1, by
//! non-equilibrium extrapolation (Guo, Zheng & Shi 2002, Chinese Physics 11, 366,
//! doi:10.1088/1009-1963/11/4/310): every population of a boundary node is set to
//! f_i = f_i^eq(ρ_b, u_b) + (f_i(nb) − f_i^eq(ρ_nb, u_nb)), nb the node below.
//! It needs no knowledge of which populations are unknown, so it works on every lattice.
//! Applied to post-collision populations after each step.
//!
//! The boundary velocity u_b is u_nb's tangential part with a zero normal component: the
//! face is a reservoir at rest vertically (fluid still enters and leaves it, driven by the
//! density difference) that moves sideways with the fluid below it, so a shaken column
//! slides freely under it. Guo et al. extrapolate the whole velocity, u_b = u_nb; with the
//! Shan–Chen liquid that version is unstable — in an 8 × 8 × 40 D3Q15 column of the
//! paper's liquid (G = −5.2, ρ_l = 2.088) a 10⁻⁴ density perturbation grows to |u| ≈ 0.5
//! within 1000 steps at every τ tried (0.6, 1, 1.5; BGK and TRT; with the layer-mean
//! instead of each column's velocity after 4500 steps), while with u_b,z = 0 it decays
//! (|u| < 10⁻¹² after 6000 steps; test `pressure_boundary.rs`). The D3Q19 column grows
//! too, 10⁻¹⁰ → 4·10⁻⁹ in 1500 steps.

use super::FLUID;
use crate::equilibrium::feq_i;
use crate::grid::Grid;
use crate::lattice::{Lattice, Q_MAX};
use crate::real::Real;
use crate::stream_collide::Pops;

use rayon::prelude::*;

/// Overwrites the top layer of `f` (SoA post-collision populations) for density `rho_b`,
/// rows y in parallel (each node's values depend on its own column alone, so the result
/// does not depend on the thread count; serial, this pass was 2.4 % of a `bench coupled`
/// step's instructions, run on one core while the other waited).
pub(crate) fn apply_top<L: Lattice, T: Real>(grid: &Grid, f: &mut [T], owner: &[u32], rho_b: f64) {
    let n = grid.n();
    assert!(f.len() == L::Q * n && owner.len() == n && grid.nz >= 2);
    let zt = grid.nz - 1;
    let zb = grid.nz - 2;
    let pops = Pops::new(f);
    (0..grid.ny).into_par_iter().for_each(|y| {
        for x in 0..grid.nx {
            let top = grid.idx(x, y, zt);
            let nb = grid.idx(x, y, zb);
            if owner[top] != FLUID || owner[nb] != FLUID {
                continue;
            }
            // The node below's populations, read once for its moments and its
            // non-equilibrium parts.
            let mut below = [0.0f64; Q_MAX];
            for (i, b) in below.iter_mut().enumerate().take(L::Q) {
                // SAFETY: row y's slots of planes zb (read) and zt (written) are this
                // task's alone; no task writes plane zb.
                *b = unsafe { pops.get(i * n + nb) }.to_f64();
            }
            let mut rho = 0.0;
            let mut j = [0.0; 3];
            for (i, &v) in below.iter().enumerate().take(L::Q) {
                rho += v;
                for c in 0..3 {
                    j[c] += L::E[i][c] as f64 * v;
                }
            }
            let u = [j[0] / rho, j[1] / rho, j[2] / rho];
            let u_b = [u[0], u[1], 0.0];
            for i in 0..L::Q {
                let neq = below[i] - feq_i::<L>(i, rho, u);
                let v = T::from_f64(feq_i::<L>(i, rho_b, u_b) + neq);
                // SAFETY: as above (plane zt of row y).
                unsafe { pops.write(i * n + top, v) };
            }
        }
    });
}
