//! The fluid–grain forces of a step in one pass over the fluid's boundary links: the
//! momentum exchange of [`crate::momentum_exchange`] (force, torque, Ladd drag) and the
//! Shan–Chen pair force of [`crate::shan_chen_solid`], for every grain at once.
//!
//! The per-grain formulation visits each grain's shell and gathers its boundary nodes'
//! populations from all over the grid. Here the nodes next to a solid are visited in
//! memory order, plane by plane in parallel, each link's contributions going to the grain
//! that owns its solid node. Each plane sums into its own small accumulators (one per
//! grain it touches, nodes in index order, links ascending); the planes' accumulators are
//! then added grain by grain in plane order. So the result does not depend on the thread
//! count; it differs from the per-grain sums only by the association of the additions
//! (round-off; `tests/link_pass_reference.rs`).

use rayon::prelude::*;

use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::{Grid, Lattice, Real};

use crate::momentum_exchange::{cross, lever, link_midpoint, link_terms, Exchange, MomentumRule};
use crate::shan_chen_solid;

/// What one grain receives from the links of one plane.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct Acc {
    pub force: [f64; 3],
    pub torque: [f64; 3],
    /// Σ c_i |e_i|² and Σ c_i |r × e_i|² (the isotropic drag before the division by 3).
    pub drag: [f64; 2],
    pub sc_force: [f64; 3],
    pub sc_torque: [f64; 3],
}

impl Acc {
    fn add(&mut self, o: &Acc) {
        for c in 0..3 {
            self.force[c] += o.force[c];
            self.torque[c] += o.torque[c];
            self.sc_force[c] += o.sc_force[c];
            self.sc_torque[c] += o.sc_torque[c];
        }
        self.drag[0] += o.drag[0];
        self.drag[1] += o.drag[1];
    }

    /// The momentum-exchange part.
    pub fn exchange(&self) -> Exchange {
        Exchange {
            force: self.force,
            torque: self.torque,
            drag: self.drag.map(|d| d / 3.0),
        }
    }
}

/// The fluid's state the pass reads (all as of [`quicksand_lbm::Fluid::prepare`]).
pub(crate) struct LinkInput<'a, T> {
    pub grid: Grid,
    pub f: &'a [T],
    pub owner: &'a [u32],
    /// `Fluid::node_links`: set only at fluid nodes next to a solid.
    pub links: &'a [u32],
    pub near_rho: &'a [f64],
    pub bodies: &'a [BodyMotion],
    /// ψ with its Shan–Chen G, or None without Shan–Chen.
    pub psi: Option<(&'a [f64], f64)>,
    /// Owner ids of the grains: first..first + count.
    pub first: u32,
    pub count: usize,
    pub rule: MomentumRule,
    pub rho_ref: f64,
    pub psi_ref: f64,
}

/// The forces on every grain, `out[p]` for body first + p.
pub(crate) fn run<L: Lattice, T: Real>(inp: &LinkInput<'_, T>, out: &mut [Acc]) {
    assert_eq!(out.len(), inp.count);
    let g = inp.grid;
    let planes: Vec<Vec<(u32, Acc)>> = (0..g.nz)
        .into_par_iter()
        .map_init(
            || vec![u32::MAX; inp.count],
            |slot, z| plane::<L, T>(inp, z, slot),
        )
        .collect();
    out.fill(Acc::default());
    for plane in &planes {
        for (p, a) in plane {
            out[*p as usize].add(a);
        }
    }
}

/// The accumulators of plane z, in the order the grains are first met. `slot` maps a
/// grain to its accumulator (all u32::MAX on entry and on return).
fn plane<L: Lattice, T: Real>(
    inp: &LinkInput<'_, T>,
    z: usize,
    slot: &mut [u32],
) -> Vec<(u32, Acc)> {
    let g = inp.grid;
    let n = g.n();
    let dims = [g.nx as f64, g.ny as f64, g.nz as f64];
    let mut accs: Vec<(u32, Acc)> = Vec::new();
    for y in 0..g.ny {
        let base = g.idx(0, y, z);
        for x in 0..g.nx {
            let id = base + x;
            let mut m = inp.links[id];
            if m == 0 {
                continue;
            }
            let rho = inp.near_rho[id];
            let psi_x = inp.psi.map(|(psi, _)| psi[id] - inp.psi_ref);
            while m != 0 {
                let j = m.trailing_zeros() as usize;
                m &= m - 1;
                // The link towards the solid: direction i = j̄, s = x + e_i.
                let i = L::OPP[j];
                let e = L::E[i];
                let s = g.neighbor(x, y, z, e);
                let b = inp.owner[s];
                if b < inp.first || (b - inp.first) as usize >= inp.count {
                    continue;
                }
                let p = (b - inp.first) as usize;
                if slot[p] == u32::MAX {
                    slot[p] = accs.len() as u32;
                    accs.push((p as u32, Acc::default()));
                }
                let acc = &mut accs[slot[p] as usize].1;
                let body = &inp.bodies[b as usize];
                let r = lever(link_midpoint::<L>([x, y, z], i), body.center, dims);
                let fi = inp.f[i * n + id].to_f64();
                let (dp, dr) = link_terms::<L>(body, r, rho, fi, i, inp.rule, inp.rho_ref);
                let t = cross(r, dp);
                for c in 0..3 {
                    acc.force[c] += dp[c];
                    acc.torque[c] += t[c];
                }
                acc.drag[0] += dr[0];
                acc.drag[1] += dr[1];
                if let (Some((psi, g_sc)), Some(px)) = (inp.psi, psi_x) {
                    let fl = shan_chen_solid::link_force::<L>(g_sc, px, psi[s], i);
                    let t = cross(r, fl);
                    for c in 0..3 {
                        acc.sc_force[c] += fl[c];
                        acc.sc_torque[c] += t[c];
                    }
                }
            }
        }
    }
    for (p, _) in &accs {
        slot[*p as usize] = u32::MAX;
    }
    accs
}
