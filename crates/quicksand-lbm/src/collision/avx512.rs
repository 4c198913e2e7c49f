//! The chunk collision of [`super::node::collide`] for 8 lanes in AVX-512 registers
//! (issue 7: explicit SIMD with runtime detection).
//!
//! The portable kernel keeps every per-lane quantity in a stack array, and LLVM (which
//! prefers 256-bit vectors on this CPU) moves most of them through L1 on every use. Here
//! the 8 lanes of each quantity are one `__m512d`: the chunk's populations, ρ, u and the
//! forcing terms stay in the 32 vector registers for the whole collision.
//!
//! Every operation mirrors the portable kernel's, in the same order and without fused
//! multiply–adds, so both give the same bits for every non-zero result (the projections
//! e·u are formed with additions and subtractions instead of multiplications by 0 and ±1,
//! which can change only the sign of a zero). `tests` checks this on random chunks.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

#[cfg(test)]
use super::node::Chunk;
use super::Rates;
use crate::forcing::{EDM, GUO, NONE, SHIFT};
use crate::lattice::{Lattice, Q_MAX};
use crate::stream_collide::Pops;

/// Whether the vector kernels may be used (see [`crate::set_vector_kernels`]).
pub(crate) static ENABLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Lanes of the vector kernel.
pub(crate) const LANES: usize = 8;

/// Whether this CPU runs the AVX-512 kernel (F and VL; std caches the detection).
/// Unless [`crate::set_vector_kernels`] turned them off.
#[inline]
pub(crate) fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        ENABLED.load(std::sync::atomic::Ordering::Relaxed)
            && std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Stores the lanes of `mask` of the vector `v` at `dst` as `T` (f32: rounded to
/// nearest, as `as f32`). Regular stores: streaming (non-temporal) stores of the full
/// aligned chunks made the step slower here at every size measured, D3Q15: one core, f64,
/// 27 vs 35 MLUPS at 100³ (the populations fit the 480 MiB L3) and 31 vs 50 MLUPS at 170³
/// (1.2 GB, the paper's lattice size); two cores without the prefetchw, 50 vs 92 MLUPS in
/// f64 and 24 vs 127 in f32 (half-line streaming stores). lbmpy gains from them (126 →
/// 166 MLUPS f64, `benches/lbmpy_compare.sh`) with rows padded to whole aligned lines,
/// which this layout lacks.
///
/// # Safety
/// The CPU supports AVX-512F and VL; `dst..dst + 8` is valid for writes.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn store_vec<T: crate::real::Real>(dst: *mut T, v: __m512d, mask: u8) {
    // SAFETY: by the caller.
    unsafe {
        if T::BYTES == 8 {
            _mm512_mask_storeu_pd(dst.cast::<f64>(), mask, v);
        } else {
            _mm256_mask_storeu_ps(dst.cast::<f32>(), mask, _mm512_cvtpd_ps(v));
        }
    }
}

/// Prefetch distance, bytes (measured best among 128–768 on one core).
const PREFETCH: usize = 256;

/// e·v for a direction with components in {−1, 0, 1}: a sum of ±v_c in component order.
/// (`inline(always)` rather than `target_feature`, which may not be combined: it is
/// inlined into the AVX-512 functions that call it, so its intrinsics are too.)
///
/// # Safety
/// The CPU supports AVX-512F.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn edot(e: [i32; 3], v: &[__m512d; 3]) -> __m512d {
    let mut acc: Option<__m512d> = None;
    for c in 0..3 {
        acc = match (e[c], acc) {
            (1, None) => Some(v[c]),
            (1, Some(a)) => Some(_mm512_add_pd(a, v[c])),
            (-1, None) => Some(_mm512_sub_pd(_mm512_setzero_pd(), v[c])),
            (-1, Some(a)) => Some(_mm512_sub_pd(a, v[c])),
            (_, a) => a,
        };
    }
    acc.unwrap_or(_mm512_setzero_pd())
}

/// Collides the 8-lane chunk `f` in place, as [`super::node::collide`] with `W = 8` (the
/// unit test's entry to [`collide_regs`]).
///
/// # Safety
/// The CPU supports AVX-512F ([`available`]).
#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx512f")]
pub(crate) unsafe fn collide<L: Lattice, const FORCING: u8>(
    f: &mut Chunk<LANES>,
    force: &[[f64; LANES]; 3],
    accel: [f64; 3],
    r: &Rates,
    rho_out: &mut [f64; LANES],
    u_out: &mut [[f64; LANES]; 3],
) {
    let mut v = [_mm512_setzero_pd(); Q_MAX];
    for i in 0..L::Q {
        // SAFETY: each row of the chunk holds LANES values.
        v[i] = unsafe { _mm512_loadu_pd(f[i].as_ptr()) };
    }
    // SAFETY: each force row holds LANES values.
    let force = force.map(|row| unsafe { _mm512_loadu_pd(row.as_ptr()) });
    // SAFETY: AVX-512F by this function's contract.
    let (rho, u) = unsafe { collide_regs::<L, FORCING>(&mut v, force, accel, r) };
    for i in 0..L::Q {
        // SAFETY: each row of the chunk holds LANES values.
        unsafe { _mm512_storeu_pd(f[i].as_mut_ptr(), v[i]) };
    }
    // SAFETY: the outputs hold LANES values per row.
    unsafe {
        _mm512_storeu_pd(rho_out.as_mut_ptr(), rho);
        for c in 0..3 {
            _mm512_storeu_pd(u_out[c].as_mut_ptr(), u[c]);
        }
    }
}

/// Loads 8 consecutive values of `T` as f64.
///
/// # Safety
/// AVX-512F; `p..p + 8` readable.
#[cfg(target_arch = "x86_64")]
#[inline]
#[target_feature(enable = "avx512f")]
unsafe fn load<T: crate::real::Real>(p: *const T) -> __m512d {
    // SAFETY: by the caller.
    unsafe {
        if T::BYTES == 8 {
            _mm512_loadu_pd(p.cast::<f64>())
        } else {
            _mm512_cvtps_pd(_mm256_loadu_ps(p.cast::<f32>()))
        }
    }
}

/// Where [`chunk`] finds ψ: lane 0 of the neighbour x + e_i at `psi[at[i]]`, of the node
/// itself at `psi[center]`; and G.
#[derive(Clone, Copy)]
pub(crate) struct ShanChenRows<'a> {
    pub psi: &'a [f64],
    pub at: &'a [usize; Q_MAX],
    pub center: usize,
    pub g: f64,
}

/// The fast path's whole work for a chunk of 8 nodes, in registers: loads population i
/// of lane l from `src[src_at[i] + l]` (bounce-back links find their values staged
/// there), collides, and stores the lanes of `mask` at `dst[dst_of(i) + l]`
/// ([`store_vec`]): the pull scheme's `dst_at + i n`, or the AA pattern's swapped and
/// shifted slots (`crate::aa`). Returns ρ and u of the lanes.
///
/// # Safety
/// AVX-512F and VL; every index range of 8 is in bounds and the destination range is
/// written by no other task.
#[cfg(target_arch = "x86_64")]
#[allow(clippy::too_many_arguments)]
#[target_feature(enable = "avx512f,avx512vl")]
pub(crate) unsafe fn chunk<L: Lattice, T: crate::real::Real, const FORCING: u8, D>(
    src: Pops<'_, T>,
    src_at: &[usize; Q_MAX],
    dst: *mut T,
    dst_of: D,
    accel: [f64; 3],
    r: &Rates,
    mask: u8,
    sc: Option<ShanChenRows<'_>>,
) -> (__m512d, [__m512d; 3])
where
    D: Fn(usize) -> usize,
{
    let mut v = [_mm512_setzero_pd(); Q_MAX];
    for i in 0..L::Q {
        // SAFETY: the slots this chunk pulls (`Pops`), by the caller.
        let s = unsafe { src.slice(src_at[i], LANES) };
        // SAFETY: `s` holds LANES values.
        v[i] = unsafe { load(s.as_ptr()) };
        // Software prefetch a few lines ahead: 2 × Q streams per thread are more than the
        // hardware prefetchers follow well (+15 % measured on one core).
        _mm_prefetch::<_MM_HINT_T0>(s.as_ptr().wrapping_add(PREFETCH / T::BYTES).cast::<i8>());
    }
    // The Shan–Chen force F = −G ψ(x) Σ w_i ψ(x + e_i) e_i, in the portable kernel's
    // order (`stream_collide`).
    let mut force = [_mm512_setzero_pd(); 3];
    if let Some(sc) = sc {
        for i in 1..L::Q {
            let e = L::E[i];
            let pn = &sc.psi[sc.at[i]..sc.at[i] + LANES];
            // The ψ rows are more streams than the hardware prefetchers follow beside the
            // populations': prefetch each neighbour row once (the direction with e_x ≥ 0
            // of each (e_y, e_z)).
            if e[0] >= 0 {
                _mm_prefetch::<_MM_HINT_T0>(pn.as_ptr().wrapping_add(PREFETCH / 8).cast::<i8>());
            }
            // SAFETY: `pn` holds LANES values.
            let wp = _mm512_mul_pd(_mm512_set1_pd(L::W[i]), unsafe {
                _mm512_loadu_pd(pn.as_ptr())
            });
            for c in 0..3 {
                match e[c] {
                    1 => force[c] = _mm512_add_pd(force[c], wp),
                    -1 => force[c] = _mm512_sub_pd(force[c], wp),
                    _ => {}
                }
            }
        }
        let pc = &sc.psi[sc.center..sc.center + LANES];
        // SAFETY: `pc` holds LANES values.
        let s = _mm512_mul_pd(_mm512_set1_pd(-sc.g), unsafe {
            _mm512_loadu_pd(pc.as_ptr())
        });
        for f in &mut force {
            *f = _mm512_mul_pd(*f, s);
        }
    }
    // SAFETY: AVX-512F by this function's contract.
    let out = unsafe { collide_regs::<L, FORCING>(&mut v, force, accel, r) };
    for i in 0..L::Q {
        let d = dst_of(i);
        // SAFETY: by the caller.
        unsafe { store_vec(dst.add(d), v[i], mask) };
        // And the destination for writing (prefetchw): its read-for-ownership starts
        // early (a further +15 %).
        _mm_prefetch::<_MM_HINT_ET0>(dst.wrapping_add(d + PREFETCH / T::BYTES).cast::<i8>());
    }
    out
}

/// Writes the vectors ρ and u of [`chunk`] to arrays.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn spill(
    rho: __m512d,
    u: [__m512d; 3],
    rho_out: &mut [f64; LANES],
    u_out: &mut [[f64; LANES]; 3],
) {
    // SAFETY: __m512d and [f64; 8] have the same size; any bits are valid f64s.
    *rho_out = unsafe { std::mem::transmute::<__m512d, [f64; LANES]>(rho) };
    for c in 0..3 {
        u_out[c] = unsafe { std::mem::transmute::<__m512d, [f64; LANES]>(u[c]) };
    }
}

/// The collision proper on the populations `v` of 8 lanes; returns ρ and u_phys. Always
/// inlined (see [`edot`]), so that `v` stays in registers.
///
/// # Safety
/// The CPU supports AVX-512F.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn collide_regs<L: Lattice, const FORCING: u8>(
    v: &mut [__m512d; Q_MAX],
    force: [__m512d; 3],
    accel: [f64; 3],
    r: &Rates,
) -> (__m512d, [__m512d; 3]) {
    let zero = _mm512_setzero_pd();
    let k = _mm512_set1_pd;
    let mut rho = zero;
    let mut j = [zero; 3];
    for i in 0..L::Q {
        rho = _mm512_add_pd(rho, v[i]);
        for c in 0..3 {
            match L::E[i][c] {
                1 => j[c] = _mm512_add_pd(j[c], v[i]),
                -1 => j[c] = _mm512_sub_pd(j[c], v[i]),
                _ => {}
            }
        }
    }
    let inv_rho = _mm512_div_pd(k(1.0), rho);
    let mut fo = [zero; 3];
    if FORCING != NONE {
        for c in 0..3 {
            fo[c] = _mm512_add_pd(force[c], _mm512_mul_pd(rho, k(accel[c])));
        }
    }
    let tau = 1.0 / r.omega_plus;
    let mut u_phys = [zero; 3];
    let mut ueq = [zero; 3];
    for c in 0..3 {
        u_phys[c] = _mm512_mul_pd(_mm512_add_pd(j[c], _mm512_mul_pd(k(0.5), fo[c])), inv_rho);
        ueq[c] = match FORCING {
            GUO => u_phys[c],
            SHIFT => _mm512_mul_pd(_mm512_add_pd(j[c], _mm512_mul_pd(k(tau), fo[c])), inv_rho),
            _ => _mm512_mul_pd(j[c], inv_rho),
        };
    }
    let dot3 = |a: &[__m512d; 3], b: &[__m512d; 3]| {
        _mm512_add_pd(
            _mm512_add_pd(_mm512_mul_pd(a[0], b[0]), _mm512_mul_pd(a[1], b[1])),
            _mm512_mul_pd(a[2], b[2]),
        )
    };
    let uu = dot3(&ueq, &ueq);
    let uf = dot3(&ueq, &fo);
    let mut du = [zero; 3];
    let mut vv = [zero; 3];
    let mut du2 = zero;
    if FORCING == EDM {
        for c in 0..3 {
            du[c] = _mm512_mul_pd(fo[c], inv_rho);
            vv[c] = _mm512_add_pd(ueq[c], du[c]);
        }
        du2 = _mm512_sub_pd(dot3(&vv, &vv), uu);
    }
    let (wp, wm) = (r.omega_plus, r.omega_minus);
    let gp = k(1.0 - 0.5 * wp);
    let gm = k(1.0 - 0.5 * wm);
    let (nwp, nwm) = (k(-wp), k(-wm));
    let uu15 = _mm512_mul_pd(k(1.5), uu);
    let uf3 = _mm512_mul_pd(k(3.0), uf);

    // Rest population.
    let w0 = L::W[0];
    let wr0 = _mm512_mul_pd(k(w0), rho);
    let feq0 = _mm512_mul_pd(wr0, _mm512_sub_pd(k(1.0), uu15));
    let mut d0 = _mm512_mul_pd(nwp, _mm512_sub_pd(v[0], feq0));
    if FORCING == GUO {
        d0 = _mm512_add_pd(
            d0,
            _mm512_mul_pd(gp, _mm512_mul_pd(k(w0), _mm512_sub_pd(zero, uf3))),
        );
    } else if FORCING == EDM {
        let s = _mm512_sub_pd(zero, _mm512_mul_pd(k(1.5), du2));
        d0 = _mm512_add_pd(d0, _mm512_mul_pd(wr0, s));
    }
    v[0] = _mm512_add_pd(v[0], d0);

    // Pairs (i, ī), i < ī.
    for i in 1..L::Q {
        let o = L::OPP[i];
        if o < i {
            continue;
        }
        let e = L::E[i];
        let w = L::W[i];
        let wr = _mm512_mul_pd(k(w), rho);
        let eu = edot(e, &ueq);
        let feq_p = _mm512_mul_pd(
            wr,
            _mm512_sub_pd(
                _mm512_add_pd(k(1.0), _mm512_mul_pd(_mm512_mul_pd(k(4.5), eu), eu)),
                uu15,
            ),
        );
        let feq_m = _mm512_mul_pd(_mm512_mul_pd(wr, k(3.0)), eu);
        let fp = _mm512_mul_pd(k(0.5), _mm512_add_pd(v[i], v[o]));
        let fm = _mm512_mul_pd(k(0.5), _mm512_sub_pd(v[i], v[o]));
        let mut dp = _mm512_mul_pd(nwp, _mm512_sub_pd(fp, feq_p));
        let mut dm = _mm512_mul_pd(nwm, _mm512_sub_pd(fm, feq_m));
        if FORCING == GUO {
            let ef = edot(e, &fo);
            let even = _mm512_mul_pd(
                k(w),
                _mm512_sub_pd(_mm512_mul_pd(_mm512_mul_pd(k(9.0), eu), ef), uf3),
            );
            dp = _mm512_add_pd(dp, _mm512_mul_pd(gp, even));
            dm = _mm512_add_pd(dm, _mm512_mul_pd(gm, _mm512_mul_pd(k(3.0 * w), ef)));
        } else if FORCING == EDM {
            let ev = edot(e, &vv);
            let edu = edot(e, &du);
            let sq = _mm512_sub_pd(_mm512_mul_pd(ev, ev), _mm512_mul_pd(eu, eu));
            let even = _mm512_mul_pd(
                wr,
                _mm512_sub_pd(_mm512_mul_pd(k(4.5), sq), _mm512_mul_pd(k(1.5), du2)),
            );
            dp = _mm512_add_pd(dp, even);
            dm = _mm512_add_pd(dm, _mm512_mul_pd(_mm512_mul_pd(k(3.0), wr), edu));
        }
        v[i] = _mm512_add_pd(v[i], _mm512_add_pd(dp, dm));
        v[o] = _mm512_add_pd(v[o], _mm512_sub_pd(dp, dm));
    }
    (rho, u_phys)
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::collision::Collision;
    use crate::forcing::{EDM, GUO, NONE, SHIFT};
    use crate::lattice::{D3Q15, D3Q19, D3Q27};

    /// Uniform in [0, 1): xorshift64*, enough to spread test inputs.
    fn uniform(s: &mut u64) -> f64 {
        *s ^= *s >> 12;
        *s ^= *s << 25;
        *s ^= *s >> 27;
        (s.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A random near-equilibrium chunk (ρ ≈ 1, |u| ≲ 0.1) and force.
    fn chunk<L: Lattice>(rng: &mut u64) -> (Chunk<LANES>, [[f64; LANES]; 3]) {
        let mut f = [[0.0; LANES]; Q_MAX];
        for (i, row) in f.iter_mut().enumerate().take(L::Q) {
            for x in row.iter_mut() {
                *x = L::W[i] * (1.0 + 0.2 * (uniform(rng) - 0.5));
            }
        }
        let mut force = [[0.0; LANES]; 3];
        for row in &mut force {
            for x in row.iter_mut() {
                *x = 1e-3 * (uniform(rng) - 0.5);
            }
        }
        (f, force)
    }

    fn same<L: Lattice, const FORCING: u8>(rates: Rates) {
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200 {
            let (f0, force) = chunk::<L>(&mut rng);
            let accel = [1e-4, -2e-4, 3e-5];
            let (mut a, mut b) = (f0, f0);
            let (mut ra, mut rb) = ([0.0; LANES], [0.0; LANES]);
            let (mut ua, mut ub) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
            crate::collision::node::collide::<L, FORCING, LANES>(
                &mut a, &force, accel, &rates, &mut ra, &mut ua,
            );
            // SAFETY: run only where the CPU has AVX-512F.
            unsafe { collide::<L, FORCING>(&mut b, &force, accel, &rates, &mut rb, &mut ub) };
            // Exact equality: the two kernels perform the same IEEE operations.
            assert_eq!(a, b, "{} forcing {FORCING}", L::NAME);
            assert_eq!(ra, rb);
            assert_eq!(ua, ub);
        }
    }

    #[test]
    fn vector_kernel_gives_the_portable_kernels_bits() {
        if !available() {
            eprintln!("no AVX-512F on this CPU: the vector kernel is not used here");
            return;
        }
        for rates in [
            Collision::Bgk { tau: 0.8 }.rates(),
            Collision::Trt {
                tau: 0.79,
                magic: 3.0 / 16.0,
            }
            .rates(),
        ] {
            same::<D3Q15, NONE>(rates);
            same::<D3Q15, GUO>(rates);
            same::<D3Q15, SHIFT>(rates);
            same::<D3Q15, EDM>(rates);
            same::<D3Q19, GUO>(rates);
            same::<D3Q27, GUO>(rates);
            same::<D3Q27, EDM>(rates);
        }
    }
}
