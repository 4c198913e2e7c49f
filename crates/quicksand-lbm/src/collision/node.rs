//! The collision of a chunk of W nodes, shared by every kernel path: moments, forcing,
//! TRT/BGK relaxation. Loops run over directions outside and lanes (nodes) inside, so
//! every inner loop is a plain vector loop whatever the compiler decides about
//! unrolling the direction loop; all work stays in stack buffers (L1).

use super::Rates;
use crate::forcing::{edm, guo, shift, EDM, GUO, NONE, SHIFT};
use crate::lattice::{Lattice, Q_MAX};
use crate::real::Real;

/// Populations of a chunk: `[direction][lane]`.
pub(crate) type Chunk<const W: usize> = [[f64; W]; Q_MAX];

/// Collides the chunk `f` in place under interaction force `force` plus the body force
/// ρ·`accel`. Writes ρ and the physical velocity u = (Σ f e + F/2)/ρ of each lane.
#[inline(always)]
pub(crate) fn collide<L: Lattice, const FORCING: u8, const W: usize, T: Real>(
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
    // The relaxation in T's arithmetic, from the per-node terms rounded to it.
    let k = |a: &[f64; W]| a.map(T::from_f64);
    let t = Terms {
        rho: k(rho),
        ueq: ueq.each_ref().map(k),
        fo: fo.each_ref().map(k),
        v: v.each_ref().map(k),
        du: du.each_ref().map(k),
        du2: k(&du2),
        uu: k(&uu),
        uf: k(&uf),
    };
    relax::<L, FORCING, W, T>(f, &t, r);
}

/// Per-lane quantities shared by all directions of a chunk, in the relaxation's
/// arithmetic `T`.
struct Terms<T, const W: usize> {
    rho: [T; W],
    ueq: [[T; W]; 3],
    fo: [[T; W]; 3],
    /// EDM: u + F/ρ and F/ρ, and |u + F/ρ|² − |u|².
    v: [[T; W]; 3],
    du: [[T; W]; 3],
    du2: [T; W],
    uu: [T; W],
    uf: [T; W],
}

/// Relaxes the chunk `f` towards the equilibrium of `t`, with the forcing scheme's
/// source, in `T`'s arithmetic: f64 for f64 storage; f32 for f32 storage, whose
/// populations are f32 values already (the f64 rows hold them exactly), so each
/// post-collision value is formed by f32 operations from f32 operands and stored without
/// a further rounding. ρ, j, the forces and u are formed in f64 before (SPEC §1:
/// accumulations in f64); every vector path relaxes with the same operations in the same
/// order (`vector::relax`).
#[inline(always)]
fn relax<L: Lattice, const FORCING: u8, const W: usize, T: Real>(
    f: &mut Chunk<W>,
    t: &Terms<T, W>,
    r: &Rates,
) {
    let k = T::from_f64;
    let gp = k(1.0 - 0.5 * r.omega_plus);
    let gm = k(1.0 - 0.5 * r.omega_minus);
    let (nwp, nwm) = (k(-r.omega_plus), k(-r.omega_minus));
    let w0 = k(L::W[0]);
    let zero = k(0.0);
    if !T::CLOSES_MASS {
        for l in 0..W {
            let feq0 = w0 * t.rho[l] * (k(1.0) - k(1.5) * t.uu[l]);
            let mut d0 = nwp * (k(f[0][l]) - feq0);
            if FORCING == GUO {
                d0 = d0 + gp * guo::source_even(w0, zero, zero, t.uf[l]);
            } else if FORCING == EDM {
                d0 = d0 + edm::source_even(w0 * t.rho[l], zero, zero, t.du2[l]);
            }
            f[0][l] = (k(f[0][l]) + d0).to_f64();
        }
    }
    // Σ of the pairs' even changes, in pair order.
    let mut even_sum = [zero; W];
    for i in 1..L::Q {
        let o = L::OPP[i];
        if o < i {
            continue;
        }
        // o > i: split so that the two rows are visibly disjoint (lets the loop vectorise).
        let (lo, hi) = f.split_at_mut(o);
        let g = [nwp, nwm, gp, gm];
        relax_pair::<FORCING, W, T>(
            &mut lo[i],
            &mut hi[0],
            L::E[i],
            L::W[i],
            t,
            g,
            &mut even_sum,
        );
    }
    if T::CLOSES_MASS {
        // Each pair changes the mass by 2 dp.
        for l in 0..W {
            f[0][l] = (k(f[0][l]) + k(-2.0) * even_sum[l]).to_f64();
        }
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

/// Relaxes the pair (i, ī) of a chunk; `g` is −ω⁺, −ω⁻, 1 − ω⁺/2, 1 − ω⁻/2. Separate
/// `&mut` rows carry no-alias information into the lane loop, which is what lets it
/// vectorise.
#[inline(always)]
fn relax_pair<const FORCING: u8, const W: usize, T: Real>(
    fi: &mut [f64; W],
    fo_: &mut [f64; W],
    e: [i32; 3],
    w: f64,
    t: &Terms<T, W>,
    g: [T; 4],
    even_sum: &mut [T; W],
) {
    let k = T::from_f64;
    let [nwp, nwm, gp, gm] = g;
    let w = k(w);
    let e = e.map(|c| k(c as f64));
    let edot = |v: &[[T; W]; 3], l: usize| e[0] * v[0][l] + e[1] * v[1][l] + e[2] * v[2][l];
    for l in 0..W {
        let (a, b) = (k(fi[l]), k(fo_[l]));
        let eu = edot(&t.ueq, l);
        let feq_p = w * t.rho[l] * (k(1.0) + k(4.5) * eu * eu - k(1.5) * t.uu[l]);
        let feq_m = w * t.rho[l] * k(3.0) * eu;
        let fp = k(0.5) * (a + b);
        let fm = k(0.5) * (a - b);
        let mut dp = nwp * (fp - feq_p);
        let mut dm = nwm * (fm - feq_m);
        if FORCING == GUO {
            let ef = edot(&t.fo, l);
            dp = dp + gp * guo::source_even(w, eu, ef, t.uf[l]);
            dm = dm + gm * guo::source_odd(w, ef);
        } else if FORCING == EDM {
            let ev = edot(&t.v, l);
            let edu = edot(&t.du, l);
            dp = dp + edm::source_even(w * t.rho[l], eu, ev, t.du2[l]);
            dm = dm + edm::source_odd(w * t.rho[l], edu);
        }
        fi[l] = (a + (dp + dm)).to_f64();
        fo_[l] = (b + (dp - dm)).to_f64();
        even_sum[l] = even_sum[l] + dp;
    }
}
