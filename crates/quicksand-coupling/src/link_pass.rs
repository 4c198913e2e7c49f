//! The fluid–grain forces of a step, summed over the fluid's boundary links for every
//! grain at once: the momentum exchange of [`crate::momentum_exchange`] (force, torque,
//! Ladd drag) and the Shan–Chen pair force of [`crate::shan_chen_solid`].
//!
//! The per-grain formulation visits each grain's shell and gathers its boundary nodes'
//! populations from all over the grid. Here the nodes next to a solid are visited in
//! memory order, plane by plane in parallel, each link's contributions going to the grain
//! that owns its solid node. The momentum exchange rides in the fluid's first staging of
//! the step ([`ExchangeHook`], run on each row just after the row is staged, when its
//! populations and densities are in cache); the Shan–Chen force, which needs the ψ that
//! pass produces, takes a second, lighter pass ([`shan_chen`]). Each plane sums into its
//! own small accumulators (one per grain it touches, nodes in index order, links
//! ascending); the planes' accumulators are then added grain by grain in plane order
//! ([`reduce`]). So the result does not depend on the thread count; it differs from the
//! per-grain sums only by the association of the additions (round-off;
//! `tests/link_pass_reference.rs`).

use rayon::prelude::*;

use quicksand_lbm::boundary::bounce_back::{LinkAt, LinkHook, PsiRow};
use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::{Grid, Lattice, Real};

use crate::momentum_exchange::{
    cross, lever, link_midpoint, link_terms_at, Exchange, MomentumRule,
};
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

/// What the passes need to know about the grains and the rules.
#[derive(Clone, Copy)]
pub(crate) struct LinkParams {
    /// Owner ids of the grains: first..first + count.
    pub first: u32,
    pub count: usize,
    pub rule: MomentumRule,
    pub rho_ref: f64,
    pub psi_ref: f64,
}

/// The fluid's state the Shan–Chen pass reads (as of [`quicksand_lbm::Fluid::prepare`]).
pub(crate) struct ShanChenInput<'a> {
    pub grid: Grid,
    pub owner: &'a [u32],
    /// `Fluid::node_links`: set only at fluid nodes next to a solid.
    pub links: &'a [u32],
    pub bodies: &'a [BodyMotion],
    pub psi: &'a [f64],
    /// Shan–Chen G.
    pub g: f64,
}

/// One plane's accumulators, in the order the grains are first met.
#[derive(Debug, Default)]
pub(crate) struct PlaneAcc {
    pub accs: Vec<(u32, Acc)>,
}

/// The accumulator of grain `p` in `plane` (`slot` maps a grain to its accumulator).
#[inline(always)]
fn acc_of<'a>(plane: &'a mut PlaneAcc, slot: &mut [u32], p: usize) -> &'a mut Acc {
    if slot[p] == u32::MAX {
        slot[p] = plane.accs.len() as u32;
        plane.accs.push((p as u32, Acc::default()));
    }
    &mut plane.accs[slot[p] as usize].1
}

/// The grain (index from `first`) owning solid node `s`, if it is one of ours.
#[inline(always)]
fn grain_of(owner: &[u32], s: usize, lp: &LinkParams) -> Option<usize> {
    let b = owner[s];
    (b >= lp.first && ((b - lp.first) as usize) < lp.count).then(|| (b - lp.first) as usize)
}

/// The momentum exchange (force, torque, Ladd drag) of every grain, summed by the fluid's
/// first staging of the step while it has each row's populations at hand
/// ([`quicksand_lbm::Fluid::prepare_with`]): nodes in index order, links ascending,
/// planes added in plane order ([`reduce`]).
pub(crate) struct ExchangeHook {
    pub params: LinkParams,
    /// Shan–Chen G when the solid force is summed here too, row by row once the row's ψ
    /// is known ([`LinkHook::row_psi`]: solids at the constant ψ(ρ_w)); None when it
    /// takes its own pass ([`shan_chen`]) or there is no Shan–Chen.
    pub shan_chen_g: Option<f64>,
}

impl<L: Lattice, T: Real> LinkHook<L, T> for ExchangeHook {
    type Scratch = Vec<u32>;
    type Plane = PlaneAcc;

    fn scratch(&self) -> Vec<u32> {
        vec![u32::MAX; self.params.count]
    }

    fn plane(&self) -> PlaneAcc {
        PlaneAcc::default()
    }

    #[inline(always)]
    fn link(&self, slot: &mut Vec<u32>, plane: &mut PlaneAcc, l: &LinkAt) {
        let lp = &self.params;
        let b = l.body;
        if b < lp.first || (b - lp.first) as usize >= lp.count {
            return;
        }
        let acc = acc_of(plane, slot, (b - lp.first) as usize);
        // The link towards the solid: direction i = dir̄, the population f*_i(x) = f_out.
        let i = L::OPP[l.dir];
        let (dp, dr) = link_terms_at::<L>(
            l.wall_velocity,
            l.moving,
            l.lever,
            l.rho,
            l.f_out,
            i,
            lp.rule,
            lp.rho_ref,
        );
        let t = cross(l.lever, dp);
        for c in 0..3 {
            acc.force[c] += dp[c];
            acc.torque[c] += t[c];
        }
        acc.drag[0] += dr[0];
        acc.drag[1] += dr[1];
    }

    fn row_psi(&self, slot: &mut Vec<u32>, plane: &mut PlaneAcc, row: &PsiRow<'_>) {
        let Some(g_sc) = self.shan_chen_g else {
            return;
        };
        let lp = &self.params;
        let g = row.grid;
        let dims = [g.nx as f64, g.ny as f64, g.nz as f64];
        let (y, z) = (row.y, row.z);
        for x in 0..g.nx {
            let id = g.idx(x, y, z);
            let mut m = row.links[id];
            if m == 0 {
                continue;
            }
            let px = row.psi[x] - lp.psi_ref;
            while m != 0 {
                let j = m.trailing_zeros() as usize;
                m &= m - 1;
                let i = L::OPP[j];
                let s = g.neighbor(x, y, z, L::E[i]);
                let Some(p) = grain_of(row.owner, s, lp) else {
                    continue;
                };
                let acc = acc_of(plane, slot, p);
                let body = &row.bodies[lp.first as usize + p];
                let r = lever(link_midpoint::<L>([x, y, z], i), body.center, dims);
                let fl = shan_chen_solid::link_force::<L>(g_sc, px, row.psi_wall, i);
                let t = cross(r, fl);
                for c in 0..3 {
                    acc.sc_force[c] += fl[c];
                    acc.sc_torque[c] += t[c];
                }
            }
        }
    }

    fn end_plane(&self, slot: &mut Vec<u32>, plane: &mut PlaneAcc) {
        for (p, _) in &plane.accs {
            slot[*p as usize] = u32::MAX;
        }
    }
}

/// The Shan–Chen pair force between the fluid and every grain's solid nodes, in one
/// pass over the near nodes in memory order (it needs ψ, which the staging precedes).
pub(crate) fn shan_chen<L: Lattice>(inp: &ShanChenInput<'_>, lp: &LinkParams) -> Vec<PlaneAcc> {
    let g = inp.grid;
    (0..g.nz)
        .into_par_iter()
        .map_init(
            || vec![u32::MAX; lp.count],
            |slot, z| {
                let mut plane = PlaneAcc::default();
                let dims = [g.nx as f64, g.ny as f64, g.nz as f64];
                for y in 0..g.ny {
                    if y + 1 < g.ny {
                        prefetch_row::<L>(inp, y + 1, z);
                    }
                    for x in 0..g.nx {
                        let id = g.idx(x, y, z);
                        let mut m = inp.links[id];
                        if m == 0 {
                            continue;
                        }
                        let px = inp.psi[id] - lp.psi_ref;
                        while m != 0 {
                            let j = m.trailing_zeros() as usize;
                            m &= m - 1;
                            let i = L::OPP[j];
                            let s = g.neighbor(x, y, z, L::E[i]);
                            let Some(p) = grain_of(inp.owner, s, lp) else {
                                continue;
                            };
                            let acc = acc_of(&mut plane, slot, p);
                            let body = &inp.bodies[lp.first as usize + p];
                            let r = lever(link_midpoint::<L>([x, y, z], i), body.center, dims);
                            let fl = shan_chen_solid::link_force::<L>(inp.g, px, inp.psi[s], i);
                            let t = cross(r, fl);
                            for c in 0..3 {
                                acc.sc_force[c] += fl[c];
                                acc.sc_torque[c] += t[c];
                            }
                        }
                    }
                }
                for (p, _) in &plane.accs {
                    slot[*p as usize] = u32::MAX;
                }
                plane
            },
        )
        .collect()
}

/// Adds the planes' accumulators grain by grain in plane order into `out` (not cleared).
pub(crate) fn reduce(planes: &[PlaneAcc], out: &mut [Acc]) {
    for plane in planes {
        for (p, a) in &plane.accs {
            out[*p as usize].add(a);
        }
    }
}

/// Prefetches what row (y, z) of the Shan–Chen pass reads: its nodes' links and ψ, and
/// the owners and ψ of the rows its links point into. Without it every row's first touch
/// of these short streams waits on memory.
#[inline(always)]
fn prefetch_row<L: Lattice>(inp: &ShanChenInput<'_>, y: usize, z: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        fn lines<V>(v: &[V], start: usize, len: usize) {
            let step = (64 / std::mem::size_of::<V>()).max(1);
            let mut k = 0;
            while k < len {
                // SAFETY: a prefetch does not access memory; the address is in bounds.
                unsafe { _mm_prefetch::<_MM_HINT_T0>(v.as_ptr().add(start + k).cast::<i8>()) };
                k += step;
            }
        }
        let g = inp.grid;
        lines(inp.links, g.idx(0, y, z), g.nx);
        for i in 0..L::Q {
            let e = L::E[i];
            let row = g.idx(0, Grid::wrap(y, e[1], g.ny), Grid::wrap(z, e[2], g.nz));
            lines(inp.owner, row, g.nx);
            lines(inp.psi, row, g.nx);
        }
    }
}
