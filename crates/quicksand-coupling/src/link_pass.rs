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
//! ([`reduce`]). So the result does not depend on the thread count.
//!
//! The staging hands over each fluid node's links towards one grain as a group
//! ([`LinkGroup`]), with the lever r_x from the grain's centre to the node. A link's
//! lever to its midpoint is r_x + e_j/2 (j the direction towards the solid), and every
//! term that acts along e_j has no torque about the node (e_j × e_j = 0): the Ladd
//! exchange's torque is r_x × (the group's force), the Shan–Chen geometry's torque
//! r_x × Σ w_j e_j, and |r × e_j|² = |r_x × e_j|² in the drag — one cross product per
//! group, not per link. The result differs from the per-grain sums (lever per link
//! midpoint) only in round-off (`tests/link_pass_reference.rs`).

use rayon::prelude::*;

use quicksand_lbm::boundary::bounce_back::{LinkGroup, LinkHook, LinkPlane, PsiRow};
use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::lattice::CS2;
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
use quicksand_lbm::lattice::Q_MAX;
use quicksand_lbm::{Grid, Lattice, Real};

use crate::momentum_exchange::{cross, lever, link_midpoint, Exchange, MomentumRule};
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
/// links (r: lever to the link midpoint; the sum is r_x × Σ w_i e_i), waiting for the node's ψ: the force of the
/// links is G (ψ_x − ψ_ref) ψ_w times the first, its torque the same factor times the
/// second ([`ExchangeHook`] with the solid force fused).
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScPending {
    x: usize,
    grain: u32,
    /// Σ w_i e_i (0..3) and Σ r × w_i e_i (3..6) over the links of one group.
    sums: [f64; 6],
}

/// [`ExchangeHook`]'s per-thread scratch.
pub(crate) struct ExchangeScratch {
    /// Grain → its accumulator in the current plane.
    slot: Vec<u32>,
    /// The current row's Shan–Chen sums, one per group of links (node and grain), in
    /// staging order.
    sc: Vec<ScPending>,
}

/// One group's sums over its links ([`ExchangeHook::group`]): the exchange along the
/// links Σ e_j (f_out + f_back − 2 w_j ρ_ref) and, for the Galilean-invariant rule, its
/// part across them and that part's torque; the Shan–Chen geometry Σ w_j e_j; and the
/// drag's Σ w_j |e_j|² and Σ w_j |r_x × e_j|².
struct LinkSums {
    along: [f64; 3],
    across: [f64; 3],
    across_torque: [f64; 3],
    we: [f64; 3],
    w_ee: f64,
    w_re: f64,
}

/// [`LinkSums`] link by link, in link order.
#[inline(always)]
fn link_sums<L: Lattice, const GALILEAN: bool>(g: &LinkGroup<'_>, rho_ref: f64) -> LinkSums {
    let r = g.lever;
    // Per link j (towards the solid, j = dir̄; f*_j(x) = f_out, f_back the value that
    // comes back) the exchange ΔP_j = e_j (f_out + f_back − 2 w_j ρ_ref)
    // [− u_b (f_out − f_back), Wen et al.]: the part along e_j summed over the group
    // (its torque about the centre is r_x × that sum, since the lever to the link's
    // midpoint is r_x + e_j/2 and e_j × e_j = 0), the Galilean part with its own
    // lever and midpoint velocity u_x + ½ ω × e_j.
    let mut along = [0.0; 3];
    let mut across = [0.0; 3];
    let mut across_torque = [0.0; 3];
    // Σ w_j e_j (the Shan–Chen force's geometry), Σ w_j |e_j|², Σ w_j |r_x × e_j|².
    let mut we = [0.0; 3];
    let mut w_ee = 0.0;
    let mut w_re = 0.0;
    for (l, &f_back) in g.links.iter().zip(g.bounced) {
        let j = L::OPP[l.dir()];
        let e = L::EF[j];
        let w = L::W[j];
        let f_out = l.f_out();
        let s = f_out + f_back - 2.0 * w * rho_ref;
        for c in 0..3 {
            along[c] += e[c] * s;
            we[c] += w * e[c];
        }
        if GALILEAN {
            let oe = cross(g.omega, e);
            let k = f_out - f_back;
            let dp = [0, 1, 2].map(|c| -(g.wall_velocity[c] + 0.5 * oe[c]) * k);
            let t = cross([0, 1, 2].map(|c| r[c] + 0.5 * e[c]), dp);
            for c in 0..3 {
                across[c] += dp[c];
                across_torque[c] += t[c];
            }
        }
        let re = cross(r, e);
        w_ee += w * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        w_re += w * (re[0] * re[0] + re[1] * re[1] + re[2] * re[2]);
    }
    LinkSums {
        along,
        across,
        across_torque,
        we,
        w_ee,
        w_re,
    }
}

/// Per direction j the constants of [`link_sums`]: e_j in the lanes (x, y, z, 0) and
/// rotated to (z, x, y, 0) and (y, z, x, 0) (for r × e_j), 2 w_j and w_j |e_j|², each
/// formed with the operations of the link-by-link sums (the same bits).
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
struct DirLanes {
    e: [[f64; 4]; Q_MAX],
    e_zxy: [[f64; 4]; Q_MAX],
    e_yzx: [[f64; 4]; Q_MAX],
    two_w: [f64; Q_MAX],
    w_ee: [f64; Q_MAX],
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
const fn dir_lanes<L: Lattice>() -> DirLanes {
    let mut d = DirLanes {
        e: [[0.0; 4]; Q_MAX],
        e_zxy: [[0.0; 4]; Q_MAX],
        e_yzx: [[0.0; 4]; Q_MAX],
        two_w: [0.0; Q_MAX],
        w_ee: [0.0; Q_MAX],
    };
    let mut j = 0;
    while j < L::Q {
        let e = L::EF[j];
        let w = L::W[j];
        d.e[j] = [e[0], e[1], e[2], 0.0];
        d.e_zxy[j] = [e[2], e[0], e[1], 0.0];
        d.e_yzx[j] = [e[1], e[2], e[0], 0.0];
        d.two_w[j] = 2.0 * w;
        d.w_ee[j] = w * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
        j += 1;
    }
    d
}

/// [`link_sums`] for Ladd's rule (nothing across the links), each link's three
/// components in the lanes of one AVX vector: the same operations lane by lane, in the
/// same order, so the same bits, in about half the operations (19 a link against 38).
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
#[inline(always)]
fn ladd_sums<L: Lattice>(g: &LinkGroup<'_>, rho_ref: f64) -> LinkSums {
    use std::arch::x86_64::*;
    let k = const { &dir_lanes::<L>() };
    let r = g.lever;
    // SAFETY: AVX is enabled at compile time (the cfg above); every load reads four
    // f64 of a `[f64; 4]`.
    unsafe {
        let r_yzx = _mm256_setr_pd(r[1], r[2], r[0], 0.0);
        let r_zxy = _mm256_setr_pd(r[2], r[0], r[1], 0.0);
        let mut along = _mm256_setzero_pd();
        let mut we = _mm256_setzero_pd();
        let mut w_ee = 0.0;
        let mut w_re = 0.0;
        for (l, &f_back) in g.links.iter().zip(g.bounced) {
            let j = L::OPP[l.dir()];
            let e = _mm256_loadu_pd(k.e[j].as_ptr());
            let w = L::W[j];
            let s = l.f_out() + f_back - k.two_w[j] * rho_ref;
            along = _mm256_add_pd(along, _mm256_mul_pd(e, _mm256_set1_pd(s)));
            we = _mm256_add_pd(we, _mm256_mul_pd(_mm256_set1_pd(w), e));
            // r × e_j = (r_y e_z − r_z e_y, r_z e_x − r_x e_z, r_x e_y − r_y e_x).
            let re = _mm256_sub_pd(
                _mm256_mul_pd(r_yzx, _mm256_loadu_pd(k.e_zxy[j].as_ptr())),
                _mm256_mul_pd(r_zxy, _mm256_loadu_pd(k.e_yzx[j].as_ptr())),
            );
            let q = _mm256_mul_pd(re, re);
            let lo = _mm256_castpd256_pd128(q);
            let q01 = _mm_add_sd(lo, _mm_unpackhi_pd(lo, lo));
            let q012 = _mm_add_sd(q01, _mm256_extractf128_pd(q, 1));
            w_ee += k.w_ee[j];
            w_re += w * _mm_cvtsd_f64(q012);
        }
        let mut a = [0.0; 4];
        let mut b = [0.0; 4];
        _mm256_storeu_pd(a.as_mut_ptr(), along);
        _mm256_storeu_pd(b.as_mut_ptr(), we);
        LinkSums {
            along: [a[0], a[1], a[2]],
            across: [0.0; 3],
            across_torque: [0.0; 3],
            we: [b[0], b[1], b[2]],
            w_ee,
            w_re,
        }
    }
}

/// [`link_sums`] for Ladd's rule, where AVX is not enabled.
#[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
#[inline(always)]
fn ladd_sums<L: Lattice>(g: &LinkGroup<'_>, rho_ref: f64) -> LinkSums {
    link_sums::<L, false>(g, rho_ref)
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
    fn group(&self, scratch: &mut ExchangeScratch, plane: &mut PlaneAcc, g: &LinkGroup<'_>) {
        let lp = &self.params;
        let Some(p) = lp.grain(g.body) else {
            return;
        };
        // The reference fluid is liquid water without gas: the gas's links take none.
        let rho_ref = if g.gas { 0.0 } else { lp.rho_ref };
        let galilean = lp.rule == MomentumRule::GalileanInvariant;
        let r = g.lever;
        // The exchange of the links ([`link_sums`]).
        let s = if galilean {
            link_sums::<L, true>(g, rho_ref)
        } else {
            ladd_sums::<L>(g, rho_ref)
        };
        let t = cross(r, s.along);
        let acc = acc_of(plane, &mut scratch.slot, p);
        for c in 0..3 {
            acc.force[c] += s.along[c] + s.across[c];
            acc.torque[c] += t[c] + s.across_torque[c];
        }
        // The isotropic drag's c_j = 2 w_j ρ / c_s².
        let k = 2.0 * g.rho / CS2;
        acc.drag[0] += k * s.w_ee;
        acc.drag[1] += k * s.w_re;
        if self.shan_chen_g.is_some() {
            // The Shan–Chen force G ψ_x w_j ψ_w e_j of the links (shan_chen_solid::
            // link_force), with ψ_x to come: its geometric part, Σ w_j e_j and its torque
            // r_x × Σ w_j e_j (the same e_j × e_j = 0).
            let we = s.we;
            let tw = cross(r, we);
            scratch.sc.push(ScPending {
                x: g.node[0],
                grain: p as u32,
                sums: [we[0], we[1], we[2], tw[0], tw[1], tw[2]],
            });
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
                for (grp, links) in rec.groups() {
                    let Some(p) = lp.grain(grp.body()) else {
                        continue;
                    };
                    let [x, y, z] = grp.node();
                    let acc = acc_of(&mut plane, slot, p);
                    let body = &inp.bodies[lp.first as usize + p];
                    // The node's own fields, once for its links.
                    let id = g.idx(x, y, z);
                    let px = inp.psi[id];
                    let gx = inp.gas.map_or(0.0, |(rho_g, _)| rho_g[id]);
                    for l in links {
                        // The link towards the solid: i = dir̄.
                        let i = L::OPP[l.dir()];
                        let r = lever(link_midpoint::<L>([x, y, z], i), body.center, dims);
                        let ps = inp.psi[l.solid(n)];
                        let pair = shan_chen_solid::pair_excess(px, ps, lp.psi_ref, false);
                        let mut fl = shan_chen_solid::link_force::<L>(inp.g, pair, i);
                        if let Some((rho_g, g_wg)) = inp.gas {
                            let cross_pair = px * rho_g[l.solid(n)] + gx * ps;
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

#[cfg(test)]
mod tests {
    use super::{ladd_sums, link_sums, LinkSums};
    use quicksand_lbm::boundary::bounce_back::{LinkGroup, Relink};
    use quicksand_lbm::{Lattice, D3Q15, D3Q19, D3Q27};

    fn bits(s: &LinkSums) -> Vec<u64> {
        let mut v: Vec<f64> = Vec::new();
        for a in [s.along, s.across, s.across_torque, s.we] {
            v.extend(a);
        }
        v.extend([s.w_ee, s.w_re]);
        v.into_iter().map(f64::to_bits).collect()
    }

    /// The AVX form of Ladd's per-link sums performs the link-by-link operations lane by
    /// lane in the same order, so it must give the same bits (exact equality, no
    /// tolerance): random groups of every size, directions ascending as staged, random
    /// populations, levers and reference densities.
    fn same_bits_as_link_by_link<L: Lattice>() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let mut links = Vec::new();
            let mut bounced = Vec::new();
            for i in 1..L::Q {
                if next() < 0.35 {
                    links.push(Relink::new(i as u32, i, 0.2 * next()));
                    bounced.push(0.2 * next() - 0.01);
                }
            }
            let lever = [0, 1, 2].map(|_| 12.0 * next() - 6.0);
            let g = LinkGroup {
                node: [3, 4, 5],
                body: 0,
                rho: 1.0 + next(),
                lever,
                wall_velocity: [0.0; 3],
                omega: [0.0; 3],
                links: &links,
                bounced: &bounced,
                gas: false,
            };
            let rho_ref = if next() < 0.5 { 0.0 } else { 2.0 * next() };
            assert_eq!(
                bits(&ladd_sums::<L>(&g, rho_ref)),
                bits(&link_sums::<L, false>(&g, rho_ref)),
                "{} links {:?}",
                L::NAME,
                links.iter().map(|l| l.dir()).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn ladd_sums_equal_the_link_by_link_sums() {
        same_bits_as_link_by_link::<D3Q15>();
        same_bits_as_link_by_link::<D3Q19>();
        same_bits_as_link_by_link::<D3Q27>();
    }
}
