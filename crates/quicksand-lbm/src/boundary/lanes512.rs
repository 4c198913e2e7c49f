//! A fluid node's bounce-back links in one AVX-512 vector, for f32 populations of a
//! lattice of at most 16 directions (D3Q15): lane k is the link along direction k.
//!
//! The scalar staging handles a group's links one by one, in a loop whose trip count is
//! the group's link count (≈ 2.5 on a packed bed): by cachegrind's count (session 29)
//! about 180 instructions and two mispredicted branches per link. Here a group costs the
//! same straight-line code whatever its links: the node's populations by one gather, its
//! density, f*_ī(x) of every lane by one permute, the moving-wall terms lane by lane and
//! the values by one masked scatter into their solid slots. Each lane performs the
//! scalar path's operations in its order ([`super::bounce_back`]'s `node_density`,
//! `WallAt::bounced`), so the two give the same bits; `restage_bit_identical` and the
//! coupled bench's digest check it.

use std::arch::x86_64::*;

use crate::grid::Grid;
use crate::lattice::{Lattice, CS2, Q_MAX};

/// Lanes of one vector of f32.
const LANES: usize = 16;

/// Whether the links of lattice `L` on a grid of `n` nodes fit the lanes and the 32-bit
/// indices of the gathers and scatters.
#[inline(always)]
pub(crate) fn fits<L: Lattice>(n: usize) -> bool {
    L::Q <= LANES && L::Q * n <= i32::MAX as usize
}

/// Per lane k (direction k; lanes from Q on stay zero and are never in a link mask).
struct Dirs {
    /// The lane whose population leaves towards the solid: OPP[k].
    opp: [i32; LANES],
    /// e_kx.
    ex: [i32; LANES],
    /// 2 w_k / c_s² (the moving-wall factor).
    k: [f64; LANES],
    ef: [[f64; LANES]; 3],
}

const fn dirs<L: Lattice>() -> Dirs {
    let mut d = Dirs {
        opp: [0; LANES],
        ex: [0; LANES],
        k: [0.0; LANES],
        ef: [[0.0; LANES]; 3],
    };
    let mut k = 0;
    while k < LANES {
        if k < L::Q {
            d.opp[k] = L::OPP[k] as i32;
            d.ex[k] = L::E[k][0];
            d.k[k] = 2.0 * L::W[k] / CS2;
            d.ef[0][k] = L::EF[k][0];
            d.ef[1][k] = L::EF[k][1];
            d.ef[2][k] = L::EF[k][2];
        } else {
            // Lane k gathers nothing (zero) and permutes from itself.
            d.opp[k] = k as i32;
        }
        k += 1;
    }
    d
}

/// The low and high eight lanes of `v`, widened to f64.
#[inline(always)]
fn widen(v: __m512) -> [__m512d; 2] {
    // SAFETY: AVX-512F is enabled at compile time (this module's cfg).
    unsafe {
        let hi = _mm512_extracti64x4_epi64::<1>(_mm512_castps_si512(v));
        [
            _mm512_cvtps_pd(_mm512_castps512_ps256(v)),
            _mm512_cvtps_pd(_mm256_castsi256_ps(hi)),
        ]
    }
}

/// Stores 16 lanes (two vectors) into `out[0..16]`.
#[inline(always)]
pub(crate) fn store(v: [__m512d; 2], out: &mut [f64; Q_MAX]) {
    // SAFETY: AVX-512F (this module's cfg); Q_MAX ≥ 16, so each store writes inside.
    unsafe {
        _mm512_storeu_pd(out.as_mut_ptr(), v[0]);
        _mm512_storeu_pd(out.as_mut_ptr().add(8), v[1]);
    }
}

/// Writes the lanes of `mask` of `v`, ascending, to `dst[0..popcount]` (the lanes packed
/// by a compress in the registers; each of the two stores writes eight values, so up to
/// `dst[16]` is overwritten).
///
/// # Safety
/// `dst[0..16]` is writable.
#[inline(always)]
pub(crate) unsafe fn keep(v: [__m512d; 2], mask: u32, dst: *mut f64) {
    // SAFETY: by the caller; AVX-512F (this module's cfg).
    unsafe {
        let lo = (mask & 0xff) as u8;
        _mm512_storeu_pd(dst, _mm512_maskz_compress_pd(lo, v[0]));
        let at = dst.add(lo.count_ones() as usize);
        _mm512_storeu_pd(at, _mm512_maskz_compress_pd((mask >> 8) as u8, v[1]));
    }
}

/// Per 8-bit lane mask m: for each lane k of m, the position of its value among m's
/// values (popcount of m below k), for [`recall`]'s permutes.
const EXPAND: [[u8; 8]; 256] = {
    let mut t = [[0u8; 8]; 256];
    let mut m = 0;
    while m < 256 {
        let mut k = 0;
        let mut at = 0;
        while k < 8 {
            if m & (1 << k) != 0 {
                t[m][k] = at;
                at += 1;
            }
            k += 1;
        }
        m += 1;
    }
    t
};

/// The lanes that [`keep`] wrote from `src` (lanes outside `mask` zero). The inverse of
/// the compress is a permute by [`EXPAND`]: the expand instruction, which the compiler
/// fuses with its load, is microcoded on Zen 5 and cost twice the restaging it served
/// (session 30's profile).
///
/// # Safety
/// `src[0..16]` is readable.
#[inline(always)]
pub(crate) unsafe fn recall(src: *const f64, mask: u32) -> [__m512d; 2] {
    // SAFETY: by the caller; AVX-512F (this module's cfg); each table row is 8 bytes.
    unsafe {
        let lo = (mask & 0xff) as u8;
        let hi = (mask >> 8) as u8;
        let at = src.add(lo.count_ones() as usize);
        let index =
            |m: u8| _mm512_cvtepu8_epi64(_mm_loadl_epi64(EXPAND[m as usize].as_ptr().cast()));
        [
            _mm512_maskz_permutexvar_pd(lo, index(lo), _mm512_loadu_pd(src)),
            _mm512_maskz_permutexvar_pd(hi, index(hi), _mm512_loadu_pd(at)),
        ]
    }
}

/// What the lanes of one row (y, z) share: the populations' offsets k n, the start of
/// each direction's source row and e_kx.
#[derive(Clone, Copy)]
pub(crate) struct RowLanes {
    kn: __m512i,
    rows: __m512i,
    ex: __m512i,
    nx: __m512i,
    q: __mmask16,
}

impl RowLanes {
    /// Row (y, z) of `grid`, whose source rows are `rows` (`source_rows`); requires
    /// [`fits`].
    #[inline(always)]
    pub(crate) fn new<L: Lattice>(grid: &Grid, rows: &[usize; Q_MAX]) -> Self {
        debug_assert!(fits::<L>(grid.n()));
        let d = const { &dirs::<L>() };
        let mut r = [0i32; LANES];
        let mut kn = [0i32; LANES];
        for k in 0..L::Q {
            r[k] = rows[k] as i32;
            kn[k] = (k * grid.n()) as i32;
        }
        // SAFETY: AVX-512F (this module's cfg); each load reads 16 i32 of an array.
        unsafe {
            Self {
                kn: _mm512_loadu_si512(kn.as_ptr().cast()),
                rows: _mm512_loadu_si512(r.as_ptr().cast()),
                ex: _mm512_loadu_si512(d.ex.as_ptr().cast()),
                nx: _mm512_set1_epi32(grid.nx as i32),
                q: ((1u32 << L::Q) - 1) as u16,
            }
        }
    }

    /// The populations f*_k(x) of node `id`, lane k (zero from Q on).
    ///
    /// # Safety
    /// `f` holds the Q populations of node `id` at k n + id, which no task writes
    /// meanwhile.
    #[inline(always)]
    pub(crate) unsafe fn gather(&self, f: *const f32, id: usize) -> __m512 {
        // SAFETY: by the caller; AVX-512F (this module's cfg).
        unsafe {
            let at = _mm512_add_epi32(self.kn, _mm512_set1_epi32(id as i32));
            _mm512_mask_i32gather_ps::<4>(_mm512_setzero_ps(), self.q, at, f.cast())
        }
    }

    /// Σ_k f*_k(x) of populations `p` ([`RowLanes::gather`]) with `node_density`'s
    /// operations: partial sums s_j = (((0 + f_j) + f_(j+4)) + f_(j+8)) + f_(j+12) (a lane
    /// from Q on adds +0, which changes no sum of positive populations), then
    /// (s_0 + s_1) + (s_2 + s_3).
    #[inline(always)]
    pub(crate) fn density(p: __m512) -> f64 {
        let [lo, hi] = widen(p);
        // SAFETY: AVX-512F (this module's cfg).
        unsafe {
            let quarter = |v: __m512d, h: bool| {
                if h {
                    _mm512_extractf64x4_pd::<1>(v)
                } else {
                    _mm512_castpd512_pd256(v)
                }
            };
            let mut s = _mm256_add_pd(_mm256_setzero_pd(), quarter(lo, false));
            s = _mm256_add_pd(s, quarter(lo, true));
            s = _mm256_add_pd(s, quarter(hi, false));
            s = _mm256_add_pd(s, quarter(hi, true));
            let a = _mm256_castpd256_pd128(s);
            let b = _mm256_extractf128_pd::<1>(s);
            let s01 = _mm_add_sd(a, _mm_unpackhi_pd(a, a));
            let s23 = _mm_add_sd(b, _mm_unpackhi_pd(b, b));
            _mm_cvtsd_f64(_mm_add_sd(s01, s23))
        }
    }

    /// f*_k̄(x) of each lane k, from the node's populations `p` ([`RowLanes::gather`]).
    #[inline(always)]
    pub(crate) fn f_out<L: Lattice>(p: __m512) -> [__m512d; 2] {
        let d = const { &dirs::<L>() };
        // SAFETY: AVX-512F (this module's cfg); the load reads the 16 lanes of `opp`.
        unsafe {
            widen(_mm512_permutexvar_ps(
                _mm512_loadu_si512(d.opp.as_ptr().cast()),
                p,
            ))
        }
    }

    /// Stages the links `mask` of node x (density `rho`, f*_k̄(x) in lane k of `f_out`)
    /// towards a wall moving (`moving`) with velocity `u` at the node: per lane k,
    /// f*_k̄(x) plus (2 w_k / c_s²) ρ (e_k·u) for a moving wall, written as f32 into slot
    /// (k, x − e_k). Returns the lanes' values (f64).
    ///
    /// # Safety
    /// `f` is the grid's populations; the slots of `mask` are written by these links
    /// alone and read by no other task meanwhile.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) unsafe fn bounce<L: Lattice>(
        &self,
        f: *mut f32,
        f_out: [__m512d; 2],
        x: usize,
        mask: u32,
        moving: bool,
        u: [f64; 3],
        rho: f64,
    ) -> [__m512d; 2] {
        let d = const { &dirs::<L>() };
        // SAFETY: AVX-512F (this module's cfg); the loads read 16 lanes of `Dirs`'
        // arrays; the stores by the caller.
        unsafe {
            let bounced = if moving {
                let (ux, uy, uz) = (
                    _mm512_set1_pd(u[0]),
                    _mm512_set1_pd(u[1]),
                    _mm512_set1_pd(u[2]),
                );
                let r = _mm512_set1_pd(rho);
                [0, 1].map(|h| {
                    let at = |a: &[f64; LANES]| _mm512_loadu_pd(a.as_ptr().add(8 * h));
                    // e·u = (e_x u_x + e_y u_y) + e_z u_z (`dot_dynamic`), the term
                    // (k ρ)(e·u) (`ladd_term`), added to f*_k̄.
                    let dot = _mm512_add_pd(
                        _mm512_add_pd(
                            _mm512_mul_pd(at(&d.ef[0]), ux),
                            _mm512_mul_pd(at(&d.ef[1]), uy),
                        ),
                        _mm512_mul_pd(at(&d.ef[2]), uz),
                    );
                    let term = _mm512_mul_pd(_mm512_mul_pd(at(&d.k), r), dot);
                    _mm512_add_pd(f_out[h], term)
                })
            } else {
                f_out
            };
            let lo = _mm256_castps_si256(_mm512_cvtpd_ps(bounced[0]));
            let hi = _mm256_castps_si256(_mm512_cvtpd_ps(bounced[1]));
            let v = _mm512_castsi512_ps(_mm512_inserti64x4::<1>(_mm512_castsi256_si512(lo), hi));
            // Source x − e_kx, wrapped into 0..nx.
            let mut xs = _mm512_sub_epi32(_mm512_set1_epi32(x as i32), self.ex);
            let zero = _mm512_setzero_si512();
            xs = _mm512_mask_add_epi32(xs, _mm512_cmplt_epi32_mask(xs, zero), xs, self.nx);
            xs = _mm512_mask_sub_epi32(xs, _mm512_cmpge_epi32_mask(xs, self.nx), xs, self.nx);
            let slot = _mm512_add_epi32(self.rows, xs);
            store_lanes(f, mask, slot, _mm512_castps_si512(v));
            bounced
        }
    }
}

/// Writes lane k of `v` (f32 bits) to `f[slot_k]` for the lanes of `mask` (not empty):
/// the lanes packed to the front (compress), the lanes after them filled with the first
/// one (written twice, the same value), four stores whatever the count and a loop only
/// for the rare node with more than four links. A masked scatter does the same in one
/// instruction but cost more than the scalar staging on Zen 5 (session 30).
///
/// # Safety
/// As [`RowLanes::bounce`].
#[inline(always)]
unsafe fn store_lanes(f: *mut f32, mask: u32, slot: __m512i, v: __m512i) {
    // SAFETY: AVX-512F (this module's cfg); the writes by the caller.
    unsafe {
        let m = mask as u16;
        let k0 = mask.trailing_zeros();
        let idx0 = _mm512_set1_epi32(k0 as i32);
        let s = _mm512_mask_compress_epi32(_mm512_permutexvar_epi32(idx0, slot), m, slot);
        let x = _mm512_mask_compress_epi32(_mm512_permutexvar_epi32(idx0, v), m, v);
        let f = f.cast::<i32>();
        let s4 = _mm512_castsi512_si128(s);
        let x4 = _mm512_castsi512_si128(x);
        f.offset(_mm_cvtsi128_si32(s4) as isize)
            .write(_mm_cvtsi128_si32(x4));
        f.offset(_mm_extract_epi32::<1>(s4) as isize)
            .write(_mm_extract_epi32::<1>(x4));
        f.offset(_mm_extract_epi32::<2>(s4) as isize)
            .write(_mm_extract_epi32::<2>(x4));
        f.offset(_mm_extract_epi32::<3>(s4) as isize)
            .write(_mm_extract_epi32::<3>(x4));
        let count = mask.count_ones() as usize;
        if count > 4 {
            let mut ss = [0i32; 16];
            let mut xx = [0i32; 16];
            _mm512_storeu_si512(ss.as_mut_ptr().cast(), s);
            _mm512_storeu_si512(xx.as_mut_ptr().cast(), x);
            for j in 4..count {
                f.offset(ss[j] as isize).write(xx[j]);
            }
        }
    }
}
