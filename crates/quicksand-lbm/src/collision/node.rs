//! The collision of a chunk of W nodes, shared by every kernel path: moments, forcing,
//! TRT/BGK relaxation. Loops run over directions outside and lanes (nodes) inside, so
//! every inner loop is a plain vector loop whatever the compiler decides about
//! unrolling the direction loop; all work stays in stack buffers (L1).

use super::Rates;
use crate::forcing::{edm, guo, shift, EDM, GUO, NONE, SHIFT};
use crate::lattice::{Lattice, Q_MAX};

/// Populations of a chunk: `[direction][lane]`.
pub(crate) type Chunk<const W: usize> = [[f64; W]; Q_MAX];

#[inline(always)]
fn edot<const W: usize>(e: [i32; 3], v: &[[f64; W]; 3], l: usize) -> f64 {
    e[0] as f64 * v[0][l] + e[1] as f64 * v[1][l] + e[2] as f64 * v[2][l]
}

/// Collides the chunk `f` in place under interaction force `force` plus the body force
/// ρ·`accel`. Writes ρ and the physical velocity u = (Σ f e + F/2)/ρ of each lane.
#[inline(always)]
pub(crate) fn collide<L: Lattice, const FORCING: u8, const W: usize>(
    f: &mut Chunk<W>,
    force: &[[f64; W]; 3],
    accel: [f64; 3],
    r: &Rates,
    rho: &mut [f64; W],
    u_phys: &mut [[f64; W]; 3],
) {
    let j = moments::<L, W>(f, rho);
    let mut inv_rho = [0.0f64; W];
    for l in 0..W {
        inv_rho[l] = 1.0 / rho[l];
    }
    let mut fo = [[0.0f64; W]; 3];
    if FORCING != NONE {
        for c in 0..3 {
            for l in 0..W {
                fo[c][l] = force[c][l] + rho[l] * accel[c];
            }
        }
    }
    let tau = 1.0 / r.omega_plus;
    let mut ueq = [[0.0f64; W]; 3];
    for c in 0..3 {
        for l in 0..W {
            u_phys[c][l] = (j[c][l] + 0.5 * fo[c][l]) * inv_rho[l];
            ueq[c][l] = match FORCING {
                GUO => u_phys[c][l],
                SHIFT => shift::u_eq(j[c][l], fo[c][l], tau, inv_rho[l]),
                _ => j[c][l] * inv_rho[l],
            };
        }
    }
    let mut uu = [0.0f64; W];
    let mut uf = [0.0f64; W];
    let mut du = [[0.0f64; W]; 3];
    let mut v = [[0.0f64; W]; 3];
    let mut du2 = [0.0f64; W];
    for l in 0..W {
        uu[l] = ueq[0][l] * ueq[0][l] + ueq[1][l] * ueq[1][l] + ueq[2][l] * ueq[2][l];
        uf[l] = ueq[0][l] * fo[0][l] + ueq[1][l] * fo[1][l] + ueq[2][l] * fo[2][l];
    }
    if FORCING == EDM {
        for l in 0..W {
            for c in 0..3 {
                du[c][l] = fo[c][l] * inv_rho[l];
                v[c][l] = ueq[c][l] + du[c][l];
            }
            du2[l] = v[0][l] * v[0][l] + v[1][l] * v[1][l] + v[2][l] * v[2][l] - uu[l];
        }
    }
    let gp = 1.0 - 0.5 * r.omega_plus;
    let gm = 1.0 - 0.5 * r.omega_minus;
    let (wp, wm) = (r.omega_plus, r.omega_minus);

    let w0 = L::W[0];
    for l in 0..W {
        let feq0 = w0 * rho[l] * (1.0 - 1.5 * uu[l]);
        let mut d0 = -wp * (f[0][l] - feq0);
        if FORCING == GUO {
            d0 += gp * guo::source_even(w0, 0.0, 0.0, uf[l]);
        } else if FORCING == EDM {
            d0 += edm::source_even(w0 * rho[l], 0.0, 0.0, du2[l]);
        }
        f[0][l] += d0;
    }
    let ctx = PairCtx {
        rho,
        ueq: &ueq,
        uu: &uu,
        uf: &uf,
        fo: &fo,
        v: &v,
        du: &du,
        du2: &du2,
        wp,
        wm,
        gp,
        gm,
    };
    for i in 1..L::Q {
        let o = L::OPP[i];
        if o < i {
            continue;
        }
        // o > i: split so that the two rows are visibly disjoint (lets the loop vectorise).
        let (lo, hi) = f.split_at_mut(o);
        relax_pair::<FORCING, W>(&mut lo[i], &mut hi[0], L::E[i], L::W[i], &ctx);
    }
}

/// ρ = f_0 + Σ (f_i + f_ī) and j = Σ e_i (f_i − f_ī) over the direction pairs (i < ī)
/// of a chunk, into `rho`; returns j. Every kernel path sums in this order, so that they
/// give the same bits:
/// - ρ: four partial sums, s_0 = f_0 and s_1 = s_2 = s_3 = 0, pair (i, ī) added to
///   s_(i mod 4), then ρ = (s_0 + s_1) + (s_2 + s_3);
/// - j_c: two, a_0 = a_1 = 0, pair (i, ī) with e_ic ≠ 0 adding e_ic (f_i − f_ī) to
///   a_(i mod 2), then j_c = a_0 + a_1.
///
/// The collision is bound by the latency of its dependency chains more than by its
/// arithmetic or memory: a serial sum over the Q directions (3 cycles per addition) held
/// back 1/ρ and everything after it (`bench lbm`, D3Q15 f64 on Zen 3, README
/// *Performance*, session 20).
#[inline(always)]
fn moments<L: Lattice, const W: usize>(f: &Chunk<W>, rho: &mut [f64; W]) -> [[f64; W]; 3] {
    let mut rs = [f[0], [0.0; W], [0.0; W], [0.0; W]];
    let mut js = [[[0.0f64; W]; 2]; 3];
    for i in 1..L::Q {
        let o = L::OPP[i];
        if o < i {
            continue;
        }
        for l in 0..W {
            rs[i % 4][l] += f[i][l] + f[o][l];
        }
        for c in 0..3 {
            let e = L::E[i][c];
            let a = &mut js[c][i % 2];
            for l in 0..W {
                let m = f[i][l] - f[o][l];
                if e == 1 {
                    a[l] += m;
                } else if e == -1 {
                    a[l] -= m;
                }
            }
        }
    }
    for l in 0..W {
        rho[l] = (rs[0][l] + rs[1][l]) + (rs[2][l] + rs[3][l]);
    }
    js.map(|[a, b]| {
        let mut s = [0.0f64; W];
        for l in 0..W {
            s[l] = a[l] + b[l];
        }
        s
    })
}

/// Per-lane quantities shared by all direction pairs of a chunk.
struct PairCtx<'a, const W: usize> {
    rho: &'a [f64; W],
    ueq: &'a [[f64; W]; 3],
    uu: &'a [f64; W],
    uf: &'a [f64; W],
    fo: &'a [[f64; W]; 3],
    v: &'a [[f64; W]; 3],
    du: &'a [[f64; W]; 3],
    du2: &'a [f64; W],
    wp: f64,
    wm: f64,
    gp: f64,
    gm: f64,
}

/// Relaxes the pair (i, ī) of a chunk. Separate `&mut` rows carry no-alias information
/// into the lane loop, which is what lets it vectorise.
#[inline(always)]
fn relax_pair<const FORCING: u8, const W: usize>(
    fi: &mut [f64; W],
    fo_: &mut [f64; W],
    e: [i32; 3],
    w: f64,
    c: &PairCtx<'_, W>,
) {
    for l in 0..W {
        let eu = edot(e, c.ueq, l);
        let feq_p = w * c.rho[l] * (1.0 + 4.5 * eu * eu - 1.5 * c.uu[l]);
        let feq_m = w * c.rho[l] * 3.0 * eu;
        let fp = 0.5 * (fi[l] + fo_[l]);
        let fm = 0.5 * (fi[l] - fo_[l]);
        let mut dp = -c.wp * (fp - feq_p);
        let mut dm = -c.wm * (fm - feq_m);
        if FORCING == GUO {
            let ef = edot(e, c.fo, l);
            dp += c.gp * guo::source_even(w, eu, ef, c.uf[l]);
            dm += c.gm * guo::source_odd(w, ef);
        } else if FORCING == EDM {
            let ev = edot(e, c.v, l);
            let edu = edot(e, c.du, l);
            dp += edm::source_even(w * c.rho[l], eu, ev, c.du2[l]);
            dm += edm::source_odd(w * c.rho[l], edu);
        }
        fi[l] += dp + dm;
        fo_[l] += dp - dm;
    }
}
