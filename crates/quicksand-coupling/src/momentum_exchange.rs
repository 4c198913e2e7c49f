//! Momentum-exchange force and torque on a grain (Ladd 1994, J. Fluid Mech. 271, 285,
//! doi:10.1017/S0022112094001771; paper Eqs. 13–15; SPEC §2.5), lattice units.
//!
//! For every boundary link — fluid node x, direction i with x + e_i a solid node of the
//! grain, midpoint x_b = x + e_i/2 — moving halfway bounce-back returns
//! f_ī(x, t+1) = f*_i(x) − 2 w_i ρ(x) (e_i·u_b)/c_s², u_b = v + ω × (x_b − X), and the
//! grain receives ΔP = e_i [f*_i(x) + f_ī(x, t+1)]. F = Σ ΔP, T = Σ (x_b − X) × ΔP
//! (minimum image). Computed from the fluid's current post-collision populations and the
//! body motions that the next fluid step's bounce-back uses, this is exactly the momentum
//! that step transfers, so fluid + grains conserve momentum to round-off.
//!
//! [`MomentumRule::GalileanInvariant`] is Wen et al. 2014 (Phys. Rev. E 89, 041301,
//! doi:10.1103/PhysRevE.89.041301): ΔP = (e_i − u_b) f*_i − (e_ī − u_b) f_ī, which removes
//! the spurious force a moving grain feels in a uniform flow; it no longer equals the
//! bounce-back's transfer exactly (the difference is −u_b (f*_i − f_ī)).
//!
//! # The drag of the Ladd term
//!
//! The exchange is linear in the body motion: ΔP_i = e_i (2 f*_i − 2 w_i ρ_ref) − c_i e_i
//! (e_i·u_b), c_i = 2 w_i ρ(x)/c_s². Summed over the links it is F = F₀ − ζ_tt v − ζ_tr ω,
//! T = T₀ − ζ_rt v − ζ_rr ω with the 6×6 positive semi-definite matrix Σ c_i a_i a_iᵀ,
//! a_i = (e_i, r × e_i). [`force_torque`] also returns its isotropic parts ζ_t = tr ζ_tt/3
//! and ζ_r = tr ζ_rr/3, which the coupling hands to the DEM to apply implicitly (Ladd &
//! Verberg 2001, J. Stat. Phys. 104, 1191, doi:10.1023/A:1010414013942, §4.3: with the
//! explicit update a grain whose ζ δt/m is of order one — light grains a few nodes across —
//! oscillates with growing amplitude).

use quicksand_lbm::boundary::{BodyMotion, FLUID};
use quicksand_lbm::lattice::{CS2, Q_MAX};
use quicksand_lbm::{Grid, Lattice, Real};

use crate::coupling::GrainLu;

/// Which momentum-exchange formula.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MomentumRule {
    /// Ladd 1994 (paper Eq. 13).
    #[default]
    Ladd,
    /// Wen et al. 2014, Galilean-invariant.
    GalileanInvariant,
}

impl MomentumRule {
    pub fn name(self) -> &'static str {
        match self {
            MomentumRule::Ladd => "ladd",
            MomentumRule::GalileanInvariant => "wen2014",
        }
    }
}

/// A fluid node next to a grain: bit i of `dirs` is set when x + e_i is a solid node of
/// the grain (a boundary link, direction i). `pos` is the node's (wrapped) coordinates, so
/// the stages need no division to find the link midpoints.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoundaryNode {
    pub fluid: u32,
    pub dirs: u32,
    pub pos: [u32; 3],
}

impl BoundaryNode {
    /// The directions of the node's links, ascending.
    #[inline]
    pub fn links(self) -> impl Iterator<Item = usize> {
        let mut m = self.dirs;
        std::iter::from_fn(move || {
            (m != 0).then(|| {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                i
            })
        })
    }

    /// Midpoint x + e_i/2 of link `i`.
    #[inline]
    pub fn midpoint<L: Lattice>(self, i: usize) -> [f64; 3] {
        link_midpoint::<L>(self.pos.map(|c| c as usize), i)
    }
}

/// Midpoint x + e_i/2 of the link from node `pos` (coordinates) along direction i.
#[inline]
pub fn link_midpoint<L: Lattice>(pos: [usize; 3], i: usize) -> [f64; 3] {
    let e = L::EF[i];
    [0, 1, 2].map(|a| pos[a] as f64 + 0.5 * e[a])
}

/// Largest |e_i| of a velocity set.
fn reach_of<L: Lattice>() -> f64 {
    (1..L::Q)
        .map(|i| {
            let e = L::E[i];
            ((e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) as f64).sqrt()
        })
        .fold(0.0, f64::max)
}

/// Collects the boundary nodes of `body` (the grain `g`, whose solid nodes are `solid`)
/// into `out`. Only the shell r ≤ |x − X| < r + max|e_i| around the grain is visited,
/// from the fluid side, in the fixed order z, y, x of unwrapped coordinates — which is
/// ascending node index unless the shell crosses a periodic seam — and the directions of
/// each node ascending; no sorting. When the shell is wider than the box in some
/// direction (a node would be visited twice) the links are found from `solid` instead.
#[allow(clippy::too_many_arguments)]
pub fn collect_boundary<L: Lattice>(
    grid: &Grid,
    owner: &[u32],
    links: &[u32],
    body: u32,
    g: &GrainLu,
    solid: &[usize],
    out: &mut Vec<BoundaryNode>,
) {
    out.clear();
    // A solid neighbour x + e_i of the grain lies strictly inside it, so
    // |x − X| < r + |e_i|; the small margin only adds candidates that have no link.
    let reach = g.radius + reach_of::<L>() + 1e-6;
    let reach2 = reach * reach;
    let r2 = g.radius * g.radius;
    let dims = [grid.nx, grid.ny, grid.nz];
    let lo = [0, 1, 2].map(|c| (g.center[c] - reach).floor() as i64);
    let hi = [0, 1, 2].map(|c| (g.center[c] + reach).ceil() as i64);
    if (0..3).any(|c| (hi[c] - lo[c] + 1) as usize > dims[c]) {
        collect_boundary_from_solid::<L>(grid, owner, body, solid, out);
        return;
    }
    // Neighbours by a fixed offset when the shell and its neighbours need no wrapping.
    let interior = (0..3).all(|c| lo[c] >= 1 && hi[c] + 1 < dims[c] as i64);
    let mut offset = [0isize; Q_MAX];
    for (i, o) in offset.iter_mut().enumerate().take(L::Q) {
        let e = L::E[i];
        *o = e[0] as isize + grid.nx as isize * (e[1] as isize + grid.ny as isize * e[2] as isize);
    }
    let wrap = |c: i64, n: usize| c.rem_euclid(n as i64) as usize;
    for k in lo[2]..=hi[2] {
        let dz = k as f64 - g.center[2];
        let z = wrap(k, grid.nz);
        for j in lo[1]..=hi[1] {
            let dy = j as f64 - g.center[1];
            let rho2 = dy * dy + dz * dz;
            if rho2 >= reach2 {
                continue;
            }
            let y = wrap(j, grid.ny);
            // Candidates: the row's part of the shell, a superset (the margins only add
            // nodes without links). Nodes at least 1e-6 inside the sphere are not fluid
            // (the mapping gave them to this grain or kept them with another), so the
            // inner segment is skipped without reading them.
            let a = (reach2 - rho2).sqrt();
            let i0 = ((g.center[0] - a).floor() as i64).max(lo[0]);
            let i1 = ((g.center[0] + a).ceil() as i64).min(hi[0]);
            let inner2 = r2 - rho2;
            let (s0, s1) = if inner2 > 0.0 {
                let b = inner2.sqrt() - 1e-6;
                (
                    (g.center[0] - b).ceil() as i64,
                    (g.center[0] + b).floor() as i64,
                )
            } else {
                (i64::MAX, i64::MIN)
            };
            for i in i0..=i1 {
                if i >= s0 && i <= s1 {
                    continue;
                }
                let x = wrap(i, grid.nx);
                let f = grid.idx(x, y, z);
                // The fluid's links (bit j: x − e_j solid; none at a solid node) name the
                // candidates x + e_q, q = ī; only those are checked for this grain.
                let mut cand = links[f];
                if cand == 0 {
                    continue;
                }
                let mut dirs = 0u32;
                while cand != 0 {
                    let j = cand.trailing_zeros() as usize;
                    cand &= cand - 1;
                    let q = L::OPP[j];
                    let s = if interior {
                        (f as isize + offset[q]) as usize
                    } else {
                        grid.neighbor(x, y, z, L::E[q])
                    };
                    dirs |= ((owner[s] == body) as u32) << q;
                }
                if dirs != 0 {
                    out.push(BoundaryNode {
                        fluid: f as u32,
                        dirs,
                        pos: [x as u32, y as u32, z as u32],
                    });
                }
            }
        }
    }
}

/// The boundary nodes from the solid nodes' side, sorted by fluid node (the fallback of
/// [`collect_boundary`] for a grain nearly as wide as the box).
fn collect_boundary_from_solid<L: Lattice>(
    grid: &Grid,
    owner: &[u32],
    body: u32,
    solid: &[usize],
    out: &mut Vec<BoundaryNode>,
) {
    let mut links: Vec<(usize, usize)> = Vec::new();
    for &s in solid {
        if owner[s] != body {
            continue;
        }
        let [x, y, z] = grid.coords(s);
        for i in 1..L::Q {
            let e = L::E[i];
            let f = grid.neighbor(x, y, z, [-e[0], -e[1], -e[2]]);
            if owner[f] == FLUID {
                links.push((f, i));
            }
        }
    }
    links.sort_unstable();
    for (f, i) in links {
        match out.last_mut() {
            Some(b) if b.fluid as usize == f => b.dirs |= 1 << i,
            _ => {
                let [x, y, z] = grid.coords(f);
                out.push(BoundaryNode {
                    fluid: f as u32,
                    dirs: 1 << i,
                    pos: [x as u32, y as u32, z as u32],
                });
            }
        }
    }
}

/// Minimum-image lever arm p − c in a periodic box. Where |p − c| < L/4 the image
/// correction L·round((p − c)/L) is exactly zero, so it is skipped (same bits).
#[inline]
pub fn lever(p: [f64; 3], c: [f64; 3], dims: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|a| {
        let mut d = p[a] - c[a];
        if d.abs() >= 0.25 * dims[a] {
            d -= dims[a] * (d / dims[a]).round();
        }
        d
    })
}

#[inline]
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// The momentum exchange with one grain: force and torque (about its centre) and the
/// isotropic drag of the Ladd term, lattice units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Exchange {
    pub force: [f64; 3],
    pub torque: [f64; 3],
    /// ζ_t = tr ζ_tt/3 (force per unit velocity) and ζ_r = tr ζ_rr/3 (torque per unit
    /// angular velocity), see the module documentation.
    pub drag: [f64; 2],
}

/// Force, torque and drag from the boundary nodes of one grain; `near_rho` holds the
/// density Σ_k f*_k(x) of each node next to a solid ([`Fluid::near_density`], summed by
/// the fluid's bounce-back staging from these populations).
///
/// [`Fluid::near_density`]: quicksand_lbm::Fluid::near_density
pub fn force_torque<L: Lattice, T: Real>(
    grid: &Grid,
    f: &[T],
    near_rho: &[f64],
    body: &BodyMotion,
    nodes: &[BoundaryNode],
    rule: MomentumRule,
    rho_ref: f64,
) -> Exchange {
    let n = grid.n();
    let dims = [grid.nx as f64, grid.ny as f64, grid.nz as f64];
    let mut force = [0.0; 3];
    let mut torque = [0.0; 3];
    let mut drag = [0.0; 2];
    for &b in nodes {
        let x = b.fluid as usize;
        let rho = near_rho[x];
        for i in b.links() {
            let fi = f[i * n + x].to_f64();
            let r = lever(b.midpoint::<L>(i), body.center, dims);
            let (dp, dr) = link_terms::<L>(body, r, rho, fi, i, rule, rho_ref);
            let t = cross(r, dp);
            for c in 0..3 {
                force[c] += dp[c];
                torque[c] += t[c];
            }
            drag[0] += dr[0];
            drag[1] += dr[1];
        }
    }
    Exchange {
        force,
        torque,
        drag: drag.map(|d| d / 3.0),
    }
}

/// One link's momentum exchange ΔP and drag terms [c_i |e_i|², c_i |r × e_i|²]: the
/// population f*_i(x) = `fi` towards the solid, the fluid node's density `rho`, the lever
/// `r` from the body's centre to the link midpoint (minimum image).
#[inline]
pub(crate) fn link_terms<L: Lattice>(
    body: &BodyMotion,
    r: [f64; 3],
    rho: f64,
    fi: f64,
    i: usize,
    rule: MomentumRule,
    rho_ref: f64,
) -> ([f64; 3], [f64; 2]) {
    // The kernel adds the Ladd term only for a moving body; it is zero otherwise.
    let moving = body.velocity != [0.0; 3] || body.omega != [0.0; 3];
    // u_b = v + ω × r, as `BodyMotion::velocity_at` (same lever, same bits).
    let ub = if moving {
        body.velocity_with_lever(r)
    } else {
        [0.0; 3]
    };
    let f_back = bounced::<L>(ub, moving, rho, fi, i);
    let e = L::EF[i];
    // Minus the exchange of a uniform fluid at rest at ρ_ref (CouplingParams).
    let background = 2.0 * L::W[i] * rho_ref;
    let mut dp = [0, 1, 2].map(|c| e[c] * (fi + f_back - background));
    if rule == MomentumRule::GalileanInvariant {
        for c in 0..3 {
            dp[c] -= ub[c] * (fi - f_back);
        }
    }
    let ci = 2.0 * L::W[i] * rho / CS2;
    let ee = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    let re = cross(r, e);
    (
        dp,
        [
            ci * ee,
            ci * (re[0] * re[0] + re[1] * re[1] + re[2] * re[2]),
        ],
    )
}

/// The population f*_i(x) = `fi` that left towards the solid along e_i, as it comes back:
/// fi − 2 w_i ρ (e_i·u_b)/c_s² for a moving body, fi otherwise: the staging's value
/// (`bounce_back`: f_ī + 2 w ρ (e_ī·u_b)/c_s², e_ī = −e_i) up to round-off — the staging
/// takes e_ī·u at the node, equal to e_ī·u_b at the midpoint, and 2 w/c_s² from a table;
/// this per-grain reference keeps the midpoint's form.
#[inline(always)]
pub(crate) fn bounced<L: Lattice>(ub: [f64; 3], moving: bool, rho: f64, fi: f64, i: usize) -> f64 {
    if moving {
        let e = L::EF[i];
        let eu = e[0] * ub[0] + e[1] * ub[1] + e[2] * ub[2];
        fi - 2.0 * L::W[i] * rho * eu / CS2
    } else {
        fi
    }
}
