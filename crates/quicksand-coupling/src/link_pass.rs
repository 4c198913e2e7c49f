//! The fluid–grain forces of a step, summed over the fluid's boundary links for every
//! grain at once: the momentum exchange of [`crate::momentum_exchange`] (force, torque,
//! Ladd drag) and the Shan–Chen pair force of [`crate::shan_chen_solid`].
//!
//! The per-grain formulation visits each grain's shell and gathers its boundary nodes'
//! populations from all over the grid. Here the nodes next to a solid are visited in
//! memory order, plane by plane in parallel, each link's contributions going to the grain
//! that owns its solid node. The momentum exchange rides in the fluid's first staging of
//! the step ([`ExchangeHook`], run on each row just after the row is staged, when its
//! populations and densities are in cache). The Shan–Chen force needs the ψ that pass
//! produces: when the solids sit at the constant ψ(ρ_w) the hook sums each link's
//! geometric part (w_i e_i and r × w_i e_i) per node and grain as it stages, and
//! multiplies by G (ψ_x − ψ_ref) ψ_w once the row's ψ is known ([`LinkHook::row_psi`]);
//! neutral wetting, whose solid ψ follows from the whole pass, takes a second, lighter
//! pass ([`shan_chen`]). Each plane sums into its
//! own small accumulators (one per grain it touches, nodes in index order, links
//! ascending); the planes' accumulators are then added grain by grain in plane order
//! ([`reduce`]). So the result does not depend on the thread count; it differs from the
//! per-grain sums only by the association of the additions (round-off;
//! `tests/link_pass_reference.rs`).

use rayon::prelude::*;

use quicksand_lbm::boundary::bounce_back::{LinkAt, LinkHook, LinkPlane, PsiRow};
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
    /// `Fluid::staged_links`: the links of the prepare's staging, plane by plane.
    pub staged: &'a [LinkPlane],
    pub bodies: &'a [BodyMotion],
    pub psi: &'a [f64],
    /// Shan–Chen G.
    pub g: f64,
    /// With gas: ρ_g of every node (solids their neutral value) and the cross repulsion
    /// G_wg.
    pub gas: Option<(&'a [f64], f64)>,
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

impl LinkParams {
    /// The grain (index from `first`) that is body `b`, if it is one of ours.
    #[inline(always)]
    fn grain(&self, b: u32) -> Option<usize> {
        (b >= self.first && ((b - self.first) as usize) < self.count)
            .then(|| (b - self.first) as usize)
    }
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

/// A fluid node's Shan–Chen sums towards one grain, Σ w_i e_i and Σ r × w_i e_i over its
/// links (r: lever to the link midpoint), waiting for the node's ψ: the force of the
/// links is G (ψ_x − ψ_ref) ψ_w times the first, its torque the same factor times the
/// second ([`ExchangeHook`] with the solid force fused).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScPending {
    x: usize,
    grain: u32,
    /// Σ w_i e_i (0..3) and Σ r × w_i e_i (3..6), in one array so that each link's update
    /// is one load and one store of the same width (the two halves updated apart made the
    /// next link's load wait on a store it could not forward).
    sums: [f64; 6],
}

/// [`ExchangeHook`]'s per-thread scratch.
pub(crate) struct ExchangeScratch {
    /// Grain → its accumulator in the current plane.
    slot: Vec<u32>,
    /// The current row's Shan–Chen sums, one per (node, grain) in link order; the last
    /// one still open.
    sc: Vec<ScPending>,
}

impl<L: Lattice, T: Real> LinkHook<L, T> for ExchangeHook {
    type Scratch = ExchangeScratch;
    type Plane = PlaneAcc;

    fn scratch(&self) -> ExchangeScratch {
        ExchangeScratch {
            slot: vec![u32::MAX; self.params.count],
            sc: Vec::new(),
        }
    }

    fn plane(&self) -> PlaneAcc {
        PlaneAcc::default()
    }

    #[inline(always)]
    fn link(&self, scratch: &mut ExchangeScratch, plane: &mut PlaneAcc, l: &LinkAt) {
        let lp = &self.params;
        let Some(p) = lp.grain(l.body) else {
            return;
        };
        let acc = acc_of(plane, &mut scratch.slot, p);
        // The link towards the solid: direction i = dir̄, the population f*_i(x) = f_out.
        let i = L::OPP[l.dir];
        // The reference fluid is liquid water without gas: the gas's links take none.
        let rho_ref = if l.gas { 0.0 } else { lp.rho_ref };
        let (dp, dr) = link_terms_at::<L>(
            l.wall_velocity,
            l.bounced,
            l.lever,
            l.rho,
            l.f_out,
            i,
            lp.rule,
            rho_ref,
        );
        let t = cross(l.lever, dp);
        for c in 0..3 {
            acc.force[c] += dp[c];
            acc.torque[c] += t[c];
        }
        acc.drag[0] += dr[0];
        acc.drag[1] += dr[1];
        if self.shan_chen_g.is_some() {
            // The Shan–Chen force G ψ_x w_i ψ_w e_i of this link (shan_chen_solid::
            // link_force), with ψ_x to come: its geometric part, summed per node and grain.
            let x = l.node[0];
            let open = scratch
                .sc
                .last()
                .is_some_and(|e| e.x == x && e.grain == p as u32);
            if !open {
                scratch.sc.push(ScPending {
                    x,
                    grain: p as u32,
                    sums: [0.0; 6],
                });
            }
            let e = scratch.sc.last_mut().expect("just pushed");
            let we = L::EF[i].map(|c| L::W[i] * c);
            let tw = cross(l.lever, we);
            let add = [we[0], we[1], we[2], tw[0], tw[1], tw[2]];
            for (s, a) in e.sums.iter_mut().zip(add) {
                *s += a;
            }
        }
    }

    fn row_psi(&self, scratch: &mut ExchangeScratch, plane: &mut PlaneAcc, row: &PsiRow<'_>) {
        let Some(g_sc) = self.shan_chen_g else {
            return;
        };
        let k0 = g_sc * row.psi_wall;
        for e in scratch.sc.drain(..) {
            let k = k0 * (row.psi[e.x] - self.params.psi_ref);
            let acc = acc_of(plane, &mut scratch.slot, e.grain as usize);
            for c in 0..3 {
                acc.sc_force[c] += k * e.sums[c];
                acc.sc_torque[c] += k * e.sums[3 + c];
            }
        }
    }

    fn end_plane(&self, scratch: &mut ExchangeScratch, plane: &mut PlaneAcc) {
        debug_assert!(scratch.sc.is_empty(), "row_psi takes every row's sums");
        scratch.sc.clear();
        for (p, _) in &plane.accs {
            scratch.slot[*p as usize] = u32::MAX;
        }
    }
}

/// The Shan–Chen pair force between the fluid and every grain's solid nodes for neutral
/// wetting, in one pass over the links the prepare's staging recorded (it needs ψ, which
/// that staging precedes), plane by plane in parallel. Each link gives
/// G (ψ_x ψ_s − ψ_ref²) w_i e_i ([`shan_chen_solid::pair_excess`]): the pair force the
/// fluid node receives, reversed, less the uniform reference fluid's part. With gas the
/// cross pairs add G_wg (ψ_x ρ_g,s + ρ_g,x ψ_s) w_i e_i (the water at x against the
/// solid's virtual gas, the gas at x against its virtual water: `quicksand_lbm::binary`'s
/// forces, reversed); the reference liquid holds no gas.
pub(crate) fn shan_chen<L: Lattice>(inp: &ShanChenInput<'_>, lp: &LinkParams) -> Vec<PlaneAcc> {
    let g = inp.grid;
    let n = g.n();
    let dims = [g.nx as f64, g.ny as f64, g.nz as f64];
    inp.staged
        .par_iter()
        .map_init(
            || vec![u32::MAX; lp.count],
            |slot, rec| {
                let mut plane = PlaneAcc::default();
                for l in rec.links() {
                    let Some(p) = lp.grain(l.body()) else {
                        continue;
                    };
                    // The link towards the solid: i = dir̄.
                    let i = L::OPP[l.dir()];
                    let [x, y, z] = l.node();
                    let acc = acc_of(&mut plane, slot, p);
                    let body = &inp.bodies[lp.first as usize + p];
                    let r = lever(link_midpoint::<L>([x, y, z], i), body.center, dims);
                    let px = inp.psi[g.idx(x, y, z)];
                    let ps = inp.psi[l.solid(n)];
                    let pair = shan_chen_solid::pair_excess(px, ps, lp.psi_ref, false);
                    let mut fl = shan_chen_solid::link_force::<L>(inp.g, pair, i);
                    if let Some((rho_g, g_wg)) = inp.gas {
                        let cross_pair = px * rho_g[l.solid(n)] + rho_g[g.idx(x, y, z)] * ps;
                        let fc = shan_chen_solid::link_force::<L>(g_wg, cross_pair, i);
                        for c in 0..3 {
                            fl[c] += fc[c];
                        }
                    }
                    let t = cross(r, fl);
                    for c in 0..3 {
                        acc.sc_force[c] += fl[c];
                        acc.sc_torque[c] += t[c];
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
