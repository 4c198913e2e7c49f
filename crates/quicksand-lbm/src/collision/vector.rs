//! The chunk collision of [`super::node::collide`] in vector registers (issue 7: explicit
//! SIMD with runtime detection): AVX-512 (8 lanes of f64 per `__m512d`, the whole chunk
//! at once) or AVX2 (4 lanes per `__m256d`, the chunk's two halves one after the other).
//!
//! The portable kernel keeps every per-lane quantity in a stack array, and LLVM moves
//! most of them through L1 on every use. Here the lanes of each quantity are one vector:
//! the populations, ρ, u and the forcing terms stay in registers for the whole collision
//! (AVX-512 has 32; AVX2's 16 hold D3Q15's 15 populations and spill a few temporaries).
//! One generic body over [`Vector`] serves both widths.
//!
//! Every operation mirrors the portable kernel's, in the same order and without fused
//! multiply–adds, so every path gives the same bits for every non-zero result (the
//! projections e·u are formed with additions and subtractions instead of multiplications
//! by 0 and ±1, which can change only the sign of a zero). `tests` checks this on random
//! chunks for each instruction set the CPU has.

#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

#[cfg(test)]
use super::node::Chunk;
use super::Rates;
use crate::forcing::{EDM, GUO, NONE, SHIFT};
use crate::lattice::{Lattice, Q_MAX};
use crate::real::Real;
use crate::stream_collide::Pops;

/// Whether the vector kernels may be used (see [`crate::set_vector_kernels`]).
pub(crate) static ENABLED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Streaming stores in the f64 pull ([`Store`]): 0 where they pay ([`streams`]), 1 always,
/// 2 never (see [`crate::set_streaming_stores`]).
pub(crate) static STREAMING: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Whether the f64 pull streams its aligned chunks into grids of `bytes` (both grids
/// together): by default where they exceed twice the last-level cache, so that the lines
/// written would have left the cache before the next step reads them anyway. Smaller,
/// they partly stay there, and streaming them out costs: `bench coupled --packed` (f64,
/// 36 × 36 × 150, 47 MB in both grids, 1.4 × the 32 MiB L3 of session 33's machine) ran
/// its fluid kernel in 6.1 instead of 4.8 ms with streaming (median of 8), and `bench
/// lbm` at 48³ (27 MB) gained nothing (1.03 ×); at 64³ (63 MB) 1.24 ×, 80³ 1.37 ×, 100³
/// 1.17–1.31 ×. Without a known cache size, no streaming.
pub(crate) fn streams(bytes: usize) -> bool {
    match STREAMING.load(std::sync::atomic::Ordering::Relaxed) {
        1 => true,
        2 => false,
        _ => crate::memory::last_level_cache_bytes().is_some_and(|c| bytes > 2 * c),
    }
}

/// Lanes of a chunk (nodes collided together; AVX2 takes them in two halves).
pub(crate) const LANES: usize = 8;

/// The instruction set the step's chunks run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Isa {
    /// The portable kernel ([`super::node::collide`], as the compiler vectorises it).
    Portable,
    /// AVX2 (256-bit vectors: AMD Zen, Intel since Haswell).
    Avx2,
    /// AVX-512 F and VL.
    Avx512,
}

impl Isa {
    /// Name in benchmark reports.
    pub(crate) fn name(self) -> &'static str {
        match self {
            Isa::Portable => "portable",
            Isa::Avx2 => "avx2",
            Isa::Avx512 => "avx512",
        }
    }
}

/// The widest vector kernel this CPU runs (std caches the detection), or
/// [`Isa::Portable`] where there is none or [`crate::set_vector_kernels`] turned them off.
#[inline]
pub(crate) fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if !ENABLED.load(std::sync::atomic::Ordering::Relaxed) {
            Isa::Portable
        } else if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
        {
            Isa::Avx512
        } else if std::arch::is_x86_feature_detected!("avx2") {
            Isa::Avx2
        } else {
            Isa::Portable
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Isa::Portable
    }
}

/// The arithmetic of the relaxation ([`relax`]), for the f64 lanes of a [`Vector`] or the
/// f32 lanes of `__m256` (the f32 storage's relaxation, [`chunk_f32`]). Methods are
/// `inline(always)`, so they are compiled with the features of the per-ISA entry point
/// that inlines them (`chunk_avx512`, `chunk_avx2`, `chunk_f32`).
#[cfg(target_arch = "x86_64")]
pub(crate) trait Arith: Copy {
    /// Whether the rest population takes the mass the other directions' changes leave
    /// ([`crate::real::Real::CLOSES_MASS`]).
    const CLOSES_MASS: bool;
    /// `x` in every lane (f32 lanes: rounded to nearest, as `x as f32`).
    ///
    /// # Safety
    /// The CPU has the vector's instruction set (likewise for every method).
    unsafe fn splat(x: f64) -> Self;
    unsafe fn add(self, o: Self) -> Self;
    unsafe fn sub(self, o: Self) -> Self;
    unsafe fn mul(self, o: Self) -> Self;
}

/// The f64 vector operations the collision needs, for one register width.
#[cfg(target_arch = "x86_64")]
pub(crate) trait Vector: Arith {
    /// f64 lanes per register.
    const LANES: usize;
    /// # Safety
    /// The CPU has the vector's instruction set (likewise for every method).
    unsafe fn div(self, o: Self) -> Self;
    /// −x (the sign bit flipped, as the scalar `-x`).
    unsafe fn neg(self) -> Self;
    /// Lane-wise minimum and maximum (for NaN lanes unspecified: callers select those).
    unsafe fn min(self, o: Self) -> Self;
    unsafe fn max(self, o: Self) -> Self;
    /// `a` where `self > t`, else `b`.
    unsafe fn select_gt(self, t: Self, a: Self, b: Self) -> Self;
    /// `a` where `self < t`, else `b`.
    unsafe fn select_lt(self, t: Self, a: Self, b: Self) -> Self;
    /// `a` where `self` is NaN, else `b`.
    unsafe fn select_nan(self, a: Self, b: Self) -> Self;
    /// f64 from the bits (self.to_bits() − round.to_bits()) << 52, lane by lane
    /// ([`crate::multiphase::expm1`]'s 2^k).
    unsafe fn exponent_from_bits(self, round: Self) -> Self;
    /// `LANES` consecutive values of `T` as f64; `p..p + LANES` readable.
    unsafe fn load<T: Real>(p: *const T) -> Self;
    /// Stores the lanes of `mask` at `dst` as `T` (f32: rounded to nearest, as `as f32`);
    /// `dst..dst + LANES` writable where `mask` has a bit.
    unsafe fn store<T: Real>(dst: *mut T, v: Self, mask: u8);
    /// Stores every lane at `dst` as `T`, with a streaming (non-temporal) store where the
    /// register fills a cache line (AVX-512, f64: [`Store::Stream`]); else as `store`.
    /// `dst` 64-byte aligned.
    #[inline(always)]
    unsafe fn stream<T: Real>(dst: *mut T, v: Self) {
        // SAFETY: as `store`, by the caller.
        unsafe { Self::store(dst, v, 0xff) }
    }
    /// Writes the lanes to `out[..LANES]`.
    fn spill(self, out: &mut [f64]);
    /// Leaves the values as they are, but through one empty `asm!` that takes and gives
    /// back all of them at once: whatever uses one of them comes after all were formed.
    /// Independent dependency chains then stay interleaved step by step in the code —
    /// LLVM's scheduler otherwise lays them one after the other, and a long chain fills
    /// the FP scheduler of Zen 3 before the next one's operations can issue. No
    /// instruction is emitted. Slices of 2, 4 or 6 registers; others are left alone.
    ///
    /// # Safety
    /// As every method: the CPU has the vector's instruction set (the values pass through
    /// its registers).
    unsafe fn pin(v: &mut [Self]);
}

/// [`Vector::pin`] for one register class: one empty `asm!` over the slice's registers,
/// for slices of 2, 4 or 6.
#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
macro_rules! pin_regs {
    ($v:expr, $class:ident) => {
        match $v {
            [a, b] => pin_regs!(@asm $class; a b),
            [a, b, c, d] => pin_regs!(@asm $class; a b c d),
            [a, b, c, d, e, f] => pin_regs!(@asm $class; a b c d e f),
            _ => {}
        }
    };
    (@asm $class:ident; $($r:ident)+) => {
        // SAFETY: an empty template: no instruction, no memory, no flags.
        unsafe {
            std::arch::asm!(
                concat!("/*", $(" {", stringify!($r), "}",)+ " */"),
                $($r = inout($class) *$r,)+
                options(pure, nomem, nostack, preserves_flags)
            )
        }
    };
}

/// The one-instruction methods of [`Arith`] and [`Vector`] for a register type, from its
/// intrinsics.
#[cfg(target_arch = "x86_64")]
macro_rules! simple_ops {
    (arith $t:ty, $closes:literal, $splat:expr, $add:ident, $sub:ident, $mul:ident) => {
        impl Arith for $t {
            const CLOSES_MASS: bool = $closes;
            #[inline(always)]
            unsafe fn splat(x: f64) -> Self {
                // SAFETY: by the caller (likewise below).
                unsafe { $splat(x) }
            }
            simple_ops!(@bin add $add, sub $sub, mul $mul);
        }
    };
    ($div:ident, $min:ident, $max:ident) => {
        simple_ops!(@bin div $div, min $min, max $max);
    };
    (@bin $($name:ident $op:ident),*) => {
        $(
            #[inline(always)]
            unsafe fn $name(self, o: Self) -> Self {
                unsafe { $op(self, o) }
            }
        )*
    };
}

#[cfg(target_arch = "x86_64")]
simple_ops!(arith __m512d, false, _mm512_set1_pd, _mm512_add_pd, _mm512_sub_pd, _mm512_mul_pd);
#[cfg(target_arch = "x86_64")]
simple_ops!(arith __m256d, false, _mm256_set1_pd, _mm256_add_pd, _mm256_sub_pd, _mm256_mul_pd);
// Eight f32 lanes: the relaxation of f32 populations (`chunk_f32`).
#[cfg(target_arch = "x86_64")]
simple_ops!(arith __m256, true, |x: f64| _mm256_set1_ps(x as f32), _mm256_add_ps, _mm256_sub_ps, _mm256_mul_ps);

/// Streaming (non-temporal) stores: the f64 pull's aligned chunks only ([`Store`]). On
/// an earlier AVX-512 machine, streaming stores as first tried made the step slower at
/// every size measured (D3Q15, one core, f64: 27 vs 35 MLUPS at 100³,
/// 31 vs 50 at 170³; two cores, f32 with half-line streaming stores: 24 vs 127).
#[cfg(target_arch = "x86_64")]
impl Vector for __m512d {
    const LANES: usize = 8;
    simple_ops!(_mm512_div_pd, _mm512_min_pd, _mm512_max_pd);
    #[inline(always)]
    unsafe fn neg(self) -> Self {
        unsafe {
            _mm512_castsi512_pd(_mm512_xor_si512(
                _mm512_castpd_si512(self),
                _mm512_castpd_si512(_mm512_set1_pd(-0.0)),
            ))
        }
    }
    #[inline(always)]
    unsafe fn select_gt(self, t: Self, a: Self, b: Self) -> Self {
        unsafe { _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_GT_OQ>(self, t), b, a) }
    }
    #[inline(always)]
    unsafe fn select_lt(self, t: Self, a: Self, b: Self) -> Self {
        unsafe { _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_LT_OQ>(self, t), b, a) }
    }
    #[inline(always)]
    unsafe fn select_nan(self, a: Self, b: Self) -> Self {
        unsafe { _mm512_mask_blend_pd(_mm512_cmp_pd_mask::<_CMP_UNORD_Q>(self, self), b, a) }
    }
    #[inline(always)]
    unsafe fn exponent_from_bits(self, round: Self) -> Self {
        unsafe {
            let d = _mm512_sub_epi64(_mm512_castpd_si512(self), _mm512_castpd_si512(round));
            _mm512_castsi512_pd(_mm512_slli_epi64::<52>(d))
        }
    }
    #[inline(always)]
    unsafe fn load<T: Real>(p: *const T) -> Self {
        unsafe {
            if T::BYTES == 8 {
                _mm512_loadu_pd(p.cast::<f64>())
            } else {
                _mm512_cvtps_pd(_mm256_loadu_ps(p.cast::<f32>()))
            }
        }
    }
    #[inline(always)]
    unsafe fn store<T: Real>(dst: *mut T, v: Self, mask: u8) {
        unsafe {
            if T::BYTES == 8 {
                _mm512_mask_storeu_pd(dst.cast::<f64>(), mask, v);
            } else {
                _mm256_mask_storeu_ps(dst.cast::<f32>(), mask, _mm512_cvtpd_ps(v));
            }
        }
    }
    #[inline(always)]
    unsafe fn stream<T: Real>(dst: *mut T, v: Self) {
        unsafe {
            if T::BYTES == 8 {
                debug_assert!((dst as usize).is_multiple_of(64));
                _mm512_stream_pd(dst.cast::<f64>(), v);
            } else {
                Self::store(dst, v, 0xff);
            }
        }
    }
    #[inline(always)]
    fn spill(self, out: &mut [f64]) {
        // SAFETY: __m512d and [f64; 8] have the same size; any bits are valid f64s.
        out[..8].copy_from_slice(&unsafe { std::mem::transmute::<__m512d, [f64; 8]>(self) });
    }
    #[inline(always)]
    unsafe fn pin(_: &mut [Self]) {
        // Not measured on an AVX-512 machine since it was written: left as it was.
    }
}

/// AVX2: full chunks store whole vectors; partial ones (row ends, lanes next to grains)
/// use `vmaskmov`.
#[cfg(target_arch = "x86_64")]
impl Vector for __m256d {
    const LANES: usize = 4;
    simple_ops!(_mm256_div_pd, _mm256_min_pd, _mm256_max_pd);
    #[inline(always)]
    unsafe fn neg(self) -> Self {
        unsafe { _mm256_xor_pd(self, _mm256_set1_pd(-0.0)) }
    }
    #[inline(always)]
    unsafe fn select_gt(self, t: Self, a: Self, b: Self) -> Self {
        unsafe { _mm256_blendv_pd(b, a, _mm256_cmp_pd::<_CMP_GT_OQ>(self, t)) }
    }
    #[inline(always)]
    unsafe fn select_lt(self, t: Self, a: Self, b: Self) -> Self {
        unsafe { _mm256_blendv_pd(b, a, _mm256_cmp_pd::<_CMP_LT_OQ>(self, t)) }
    }
    #[inline(always)]
    unsafe fn select_nan(self, a: Self, b: Self) -> Self {
        unsafe { _mm256_blendv_pd(b, a, _mm256_cmp_pd::<_CMP_UNORD_Q>(self, self)) }
    }
    #[inline(always)]
    unsafe fn exponent_from_bits(self, round: Self) -> Self {
        unsafe {
            let d = _mm256_sub_epi64(_mm256_castpd_si256(self), _mm256_castpd_si256(round));
            _mm256_castsi256_pd(_mm256_slli_epi64::<52>(d))
        }
    }
    #[inline(always)]
    unsafe fn load<T: Real>(p: *const T) -> Self {
        unsafe {
            if T::BYTES == 8 {
                _mm256_loadu_pd(p.cast::<f64>())
            } else {
                _mm256_cvtps_pd(_mm_loadu_ps(p.cast::<f32>()))
            }
        }
    }
    #[inline(always)]
    unsafe fn store<T: Real>(dst: *mut T, v: Self, mask: u8) {
        let lane = |l: u8| lane_mask(mask, l);
        let full = mask & 0xf == 0xf;
        unsafe {
            if T::BYTES == 8 {
                if full {
                    _mm256_storeu_pd(dst.cast::<f64>(), v);
                } else {
                    let m = _mm256_set_epi64x(lane(3), lane(2), lane(1), lane(0));
                    _mm256_maskstore_pd(dst.cast::<f64>(), m, v);
                }
            } else {
                let h = _mm256_cvtpd_ps(v);
                if full {
                    _mm_storeu_ps(dst.cast::<f32>(), h);
                } else {
                    let m = _mm_set_epi32(
                        lane(3) as i32,
                        lane(2) as i32,
                        lane(1) as i32,
                        lane(0) as i32,
                    );
                    _mm_maskstore_ps(dst.cast::<f32>(), m, h);
                }
            }
        }
    }
    #[inline(always)]
    fn spill(self, out: &mut [f64]) {
        // SAFETY: __m256d and [f64; 4] have the same size; any bits are valid f64s.
        out[..4].copy_from_slice(&unsafe { std::mem::transmute::<__m256d, [f64; 4]>(self) });
    }
    #[inline(always)]
    unsafe fn pin(v: &mut [Self]) {
        // The ymm register class needs AVX where the `asm!` is written; a build for a
        // target without it at compile time (the AVX2 kernels then run behind runtime
        // detection) leaves the chains to the compiler: scheduling only, the same bits.
        #[cfg(target_feature = "avx")]
        pin_regs!(v, ymm_reg);
        #[cfg(not(target_feature = "avx"))]
        let _ = v;
    }
}

/// Runs `$body` once for each direction `$i` in `$lo..$q`, unrolled: the compiler leaves
/// the AVX2 body's direction loops rolled (the populations then live on the stack and
/// every `e_i` component is a runtime branch: 17–20 MLUPS on one Zen 3 core at 60³),
/// so the copies are written out here and the out-of-range ones folded away.
macro_rules! unrolled {
    ($i:ident in $lo:literal..$q:expr => $body:block) => {
        unrolled!(@ $i, $lo, $q, $body,
            0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26)
    };
    (@ $i:ident, $lo:literal, $q:expr, $body:block, $($n:literal)*) => {
        $(
            #[allow(clippy::reversed_empty_ranges, unused_comparisons)]
            if $n >= $lo && $n < $q {
                let $i: usize = $n;
                $body
            }
        )*
    };
}

/// Prefetch distance, bytes (measured best among 128–768 on one core of the AVX-512
/// machine).
const PREFETCH: usize = 256;

/// e·v for a direction with components in {−1, 0, 1}: a sum of ±v_c in component order.
///
/// # Safety
/// The CPU has `V`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn edot<V: Arith>(e: [i32; 3], v: &[V; 3]) -> V {
    let mut acc: Option<V> = None;
    // SAFETY: by the caller.
    unsafe {
        for c in 0..3 {
            acc = match (e[c], acc) {
                (1, None) => Some(v[c]),
                (1, Some(a)) => Some(a.add(v[c])),
                (-1, None) => Some(V::splat(0.0).sub(v[c])),
                (-1, Some(a)) => Some(a.sub(v[c])),
                (_, a) => a,
            };
        }
        acc.unwrap_or(V::splat(0.0))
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

/// ρ and u of a chunk's lanes, as [`chunk`] returns them (lanes outside its mask hold
/// garbage or 0).
pub(crate) struct ChunkMoments {
    pub rho: [f64; LANES],
    pub u: [[f64; LANES]; 3],
}

impl ChunkMoments {
    fn zero() -> Self {
        Self {
            rho: [0.0; LANES],
            u: [[0.0; LANES]; 3],
        }
    }
}

/// What [`chunk`] reads and writes.
pub(crate) struct ChunkIo<'a, 'b, T, D> {
    pub src: Pops<'a, T>,
    /// Population i of lane l is loaded from `src[src_at[i] + l]` (bounce-back links find
    /// their values staged there).
    pub src_at: &'b [usize; Q_MAX],
    pub dst: *mut T,
    /// Population i of lane l is stored at `dst[dst_of(i) + l]`: the pull scheme's
    /// `dst_at + i n`, or the AA pattern's swapped and shifted slots (`crate::aa`).
    pub dst_of: D,
    pub accel: [f64; 3],
    pub rates: &'b Rates,
    /// Lanes stored.
    pub mask: u8,
    pub sc: Option<ShanChenRows<'b>>,
    /// How the lanes are stored.
    pub store: Store,
}

/// How [`chunk`] stores its lanes. A streaming (non-temporal) store writes a whole cache
/// line without reading it first — a third less memory traffic in the two-grid pull —
/// but pays only where no ordinary store touches a streamed line around the same time.
/// With the pull's head and tail chunks storing whole vectors across the first and last
/// aligned chunk's lines (`Store::Plain`, as without streaming), the streaming f64 pull
/// ran 0.75–0.86 × as fast as the plain one; with those chunks' lanes stored one by one
/// (`Store::Lanes`), 1.14–1.35 × (session 33: `bench lbm` D3Q15 100³, two threads,
/// paired runs on the Zen 5 machine). The f32 pull gained nothing (0.96 ×: its kernel
/// is bound by its f64 arithmetic, not by memory), so only the f64 kernel streams.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Store {
    /// Vector stores of the mask's lanes, each chunk prefetching its lines ahead for
    /// writing.
    Plain,
    /// The chunk's destination lines are whole and its own (f64, eight lanes, AVX-512,
    /// 64-byte aligned): streaming stores when every lane is stored, else masked vector
    /// stores; no prefetch for writing (it would read a line that a later chunk streams).
    Stream,
    /// Lane by lane (scalar stores of the mask's lanes only), no prefetch: a row's head
    /// and tail chunks, whose vectors would overlap streamed lines.
    Lanes,
}

/// The fast path's whole work for a chunk of [`LANES`] nodes, in registers: loads,
/// collides, stores the lanes of `io.mask`; returns ρ and u of the lanes.
///
/// # Safety
/// `isa` is not [`Isa::Portable`] and the CPU has it; every range the chunk reads lies in
/// its slice ([`ranges_in`]: the callers check it once per row, not here per chunk) and
/// the destination range is written by no other task.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) unsafe fn chunk<L: Lattice, T: Real, const FORCING: u8, D: Fn(usize) -> usize>(
    isa: Isa,
    io: ChunkIo<'_, '_, T, D>,
) -> ChunkMoments {
    debug_assert!(ranges_in(io.src_at[..L::Q].iter().copied(), io.src.len()));
    debug_assert!(io.store == Store::Plain || (T::BYTES == 8 && isa == Isa::Avx512));
    if let Some(sc) = io.sc {
        debug_assert!(ranges_in(
            sc.at[1..L::Q].iter().copied().chain([sc.center]),
            sc.psi.len()
        ));
    }
    // SAFETY: by the caller, who checks the reads' ranges once per row (`ranges_in`).
    unsafe {
        if T::BYTES == 4 {
            if isa == Isa::Avx512 {
                chunk_f32_avx512::<L, T, FORCING, D>(io)
            } else {
                chunk_f32::<L, T, FORCING, D>(io)
            }
        } else if isa == Isa::Avx512 {
            chunk_avx512::<L, T, FORCING, D>(io)
        } else {
            chunk_avx2::<L, T, FORCING, D>(io)
        }
    }
}

/// The mask-store element of lane `l` under the lane bits `mask`: all ones where the lane
/// is stored, 0 where not (the f64 and the f32 masked stores).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn lane_mask(mask: u8, l: u8) -> i64 {
    -(((mask >> l) & 1) as i64)
}

/// Whether every range of [`LANES`] elements that starts at one of `starts` lies in a
/// slice of `len`: what [`chunk`] needs of its source and ψ offsets. A row's chunks read
/// at offsets that grow with x, so the callers check the row's first and last chunk.
pub(crate) fn ranges_in(mut starts: impl Iterator<Item = usize>, len: usize) -> bool {
    starts.all(|a| a.checked_add(LANES).is_some_and(|end| end <= len))
}

/// The ψ pass's chunks of one row: for each chunk start x0 of `starts` (ascending, each
/// chunk inside the row), the density Σ_i f_i of the [`LANES`] nodes x0.. whose
/// population i is at `src[base[i] + x]`, into `out[x0..x0 + LANES]`, summed in
/// direction order from 0.0 as the portable ψ pass does (the same bits), in AVX-512 or
/// AVX2 registers. One call and one bounds check per row instead of per chunk (the
/// chunks' offsets were worked out afresh for every chunk: 10 M instructions per step
/// of `bench coupled`'s 560 M, session 29's counts).
///
/// # Safety
/// `isa` is not [`Isa::Portable`] and the CPU has it; no task writes the slots read.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) unsafe fn row_density<L: Lattice, T: Real>(
    isa: Isa,
    src: Pops<'_, T>,
    base: &[usize; Q_MAX],
    starts: &[usize],
    out: &mut [f64],
) {
    debug_assert_ne!(isa, Isa::Portable);
    let Some(&last) = starts.last() else {
        return;
    };
    assert!(starts.windows(2).all(|w| w[0] <= w[1]) && last + LANES <= out.len());
    assert!(ranges_in(base[..L::Q].iter().map(|&b| b + last), src.len()));
    // SAFETY: the ISA's instructions (by the caller: AVX-512F and VL, or AVX2, which
    // every vector ISA here has); in bounds (checked: the offsets grow with x0).
    unsafe {
        if isa == Isa::Avx512 {
            density_avx512::<L, T>(src, base, starts, out)
        } else {
            density_avx2::<L, T>(src, base, starts, out)
        }
    }
}

/// [`row_density`]'s body with AVX-512: each chunk's eight lanes in one register.
///
/// # Safety
/// As [`row_density`], with the ranges in bounds; AVX-512F and VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn density_avx512<L: Lattice, T: Real>(
    src: Pops<'_, T>,
    base: &[usize; Q_MAX],
    starts: &[usize],
    out: &mut [f64],
) {
    // SAFETY: AVX-512F and VL (this function's features); in bounds, by the caller.
    unsafe { densities::<__m512d, L, T, 1>(src, base, starts, out) }
}

/// [`row_density`]'s body with AVX2: each chunk in two registers.
///
/// # Safety
/// As [`row_density`], with the ranges in bounds; AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn density_avx2<L: Lattice, T: Real>(
    src: Pops<'_, T>,
    base: &[usize; Q_MAX],
    starts: &[usize],
    out: &mut [f64],
) {
    // SAFETY: AVX2 (this function's feature); in bounds, by the caller.
    unsafe { densities::<__m256d, L, T, 2>(src, base, starts, out) }
}

/// The chunks' densities in `H` registers of `V` per chunk of [`LANES`] nodes: each
/// direction added to every register in turn, so each lane sums in direction order from
/// 0.0, the portable ψ pass's order (the same bits for every `V`).
///
/// # Safety
/// As [`row_density`], with the ranges in bounds; the CPU has `V`'s instruction set
/// (`inline(always)`: compiled with the features of the per-ISA caller).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn densities<V: Vector, L: Lattice, T: Real, const H: usize>(
    src: Pops<'_, T>,
    base: &[usize; Q_MAX],
    starts: &[usize],
    out: &mut [f64],
) {
    const { assert!(H * V::LANES == LANES) };
    for &x0 in starts {
        // SAFETY: `V`'s instruction set, by the caller; in bounds, by the caller.
        unsafe {
            let mut acc = [V::splat(0.0); H];
            unrolled!(i in 0..L::Q => {
                let p = src.ptr().add(base[i] + x0);
                // A few lines ahead in each of the Q streams, as the fluid kernel does
                // (without its prefetches the kernel ran at 0.45-0.7 of its speed here,
                // session 31): the hardware prefetchers do not follow this many.
                _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(PREFETCH / T::BYTES).cast::<i8>());
                for (h, a) in acc.iter_mut().enumerate() {
                    *a = a.add(V::load(p.add(h * V::LANES)));
                }
            });
            for (h, a) in acc.iter().enumerate() {
                a.spill(&mut out[x0 + h * V::LANES..x0 + (h + 1) * V::LANES]);
            }
        }
    }
}

/// [`chunk`] with AVX-512: the 8 lanes at once.
///
/// # Safety
/// As [`chunk`]; AVX-512F and VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn chunk_avx512<L: Lattice, T: Real, const FORCING: u8, D: Fn(usize) -> usize>(
    io: ChunkIo<'_, '_, T, D>,
) -> ChunkMoments {
    let mut m = ChunkMoments::zero();
    // SAFETY: by the caller.
    let (rho, u) = unsafe { body::<__m512d, L, T, FORCING, D>(&io, 0, io.mask) };
    rho.spill(&mut m.rho);
    for c in 0..3 {
        u[c].spill(&mut m.u[c]);
    }
    m
}

/// [`chunk`] with AVX2: lanes 0–3, then 4–7 (a half with no lane to store is skipped).
///
/// # Safety
/// As [`chunk`]; AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn chunk_avx2<L: Lattice, T: Real, const FORCING: u8, D: Fn(usize) -> usize>(
    io: ChunkIo<'_, '_, T, D>,
) -> ChunkMoments {
    let mut m = ChunkMoments::zero();
    for lane0 in (0..LANES).step_by(__m256d::LANES) {
        let mask = (io.mask >> lane0) & 0xf;
        if mask == 0 {
            continue;
        }
        // SAFETY: by the caller.
        let (rho, u) = unsafe { body::<__m256d, L, T, FORCING, D>(&io, lane0, mask) };
        rho.spill(&mut m.rho[lane0..]);
        for c in 0..3 {
            u[c].spill(&mut m.u[c][lane0..]);
        }
    }
    m
}

/// Lanes `lane0..lane0 + V::LANES` of [`chunk`], storing those of `mask` (bit 0 is lane
/// `lane0`).
///
/// # Safety
/// As [`chunk`]; the CPU has `V`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn body<V: Vector, L: Lattice, T: Real, const FORCING: u8, D: Fn(usize) -> usize>(
    io: &ChunkIo<'_, '_, T, D>,
    lane0: usize,
    mask: u8,
) -> (V, [V; 3]) {
    // One prefetch per chunk and stream: an AVX2 second half lies in the same lines.
    let prefetch = lane0 == 0;
    // SAFETY: the CPU has V's instruction set (every vector operation below); the
    // ranges and slots by the caller.
    unsafe {
        let mut v = [V::splat(0.0); Q_MAX];
        unrolled!(i in 0..L::Q => {
            // The slots this chunk pulls (`Pops`; in bounds, checked per row by the caller).
            let s = io.src.ptr().add(io.src_at[i] + lane0);
            v[i] = V::load(s);
            // Software prefetch a few lines ahead: 2 × Q streams per thread are more than
            // the hardware prefetchers follow well (+15 % measured on one AVX-512 core).
            if prefetch {
                _mm_prefetch::<_MM_HINT_T0>(
                    s.wrapping_add(PREFETCH / T::BYTES).cast::<i8>(),
                );
            }
        });
        let force = sc_force::<V, L, T, D>(io, lane0);
        let out = collide_regs::<V, L, FORCING>(&mut v, force, io.accel, io.rates);
        if io.store != Store::Plain {
            let whole = io.store == Store::Stream && V::LANES == LANES && mask == 0xff;
            let mut spilled = [0.0f64; LANES];
            unrolled!(i in 0..L::Q => {
                let d = io.dst.add((io.dst_of)(i) + lane0);
                if whole {
                    V::stream(d, v[i]);
                } else if io.store == Store::Stream {
                    V::store(d, v[i], mask);
                } else {
                    v[i].spill(&mut spilled);
                    for (l, &x) in spilled[..V::LANES].iter().enumerate() {
                        if mask & (1 << l) != 0 {
                            d.add(l).write(T::from_f64(x));
                        }
                    }
                }
            });
            return out;
        }
        unrolled!(i in 0..L::Q => {
            let d = (io.dst_of)(i) + lane0;
            V::store(io.dst.add(d), v[i], mask);
            // And the destination for writing (prefetchw): its read-for-ownership starts
            // early (a further +15 % on the AVX-512 machine).
            if prefetch {
                _mm_prefetch::<_MM_HINT_ET0>(
                    io.dst.wrapping_add(d + PREFETCH / T::BYTES).cast::<i8>(),
                );
            }
        });
        out
    }
}

/// The Shan–Chen force F = −G ψ(x) Σ w_i ψ(x + e_i) e_i on lanes `lane0..lane0 +
/// V::LANES` of a chunk (zero without Shan–Chen), in the portable kernel's order
/// (`stream_collide`).
///
/// # Safety
/// As [`chunk`]; the CPU has `V`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sc_force<V: Vector, L: Lattice, T: Real, D: Fn(usize) -> usize>(
    io: &ChunkIo<'_, '_, T, D>,
    lane0: usize,
) -> [V; 3] {
    // SAFETY: by the caller.
    let [force] = unsafe { sc_forces::<V, L, T, D, 1>(io, lane0) };
    force
}

/// [`sc_force`] of H consecutive groups of `V::LANES` lanes from `lane0` (both halves of
/// an AVX2 chunk with H = 2), direction by direction across the groups: the same
/// operations per lane in the same order (the same bits), the 3H sums' chains held in
/// step ([`Vector::pin`]). As two calls for the f32 chunk's halves, one half's chains were
/// laid after the other's (5.5 % of a one-thread `bench coupled` profile).
///
/// # Safety
/// As [`sc_force`] for every group.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn sc_forces<V: Vector, L: Lattice, T: Real, D: Fn(usize) -> usize, const H: usize>(
    io: &ChunkIo<'_, '_, T, D>,
    lane0: usize,
) -> [[V; 3]; H] {
    // SAFETY: by the caller.
    let mut force = [[unsafe { V::splat(0.0) }; 3]; H];
    let Some(sc) = io.sc else {
        return force;
    };
    // SAFETY: the CPU has V's instruction set; the ψ ranges are in bounds (checked by
    // `chunk`'s callers, once per row).
    unsafe {
        unrolled!(i in 1..L::Q => {
            let e = L::E[i];
            let pn = sc.psi.as_ptr().add(sc.at[i] + lane0);
            // The ψ rows are more streams than the hardware prefetchers follow beside
            // the populations': prefetch each neighbour row once per chunk (the
            // direction with e_x ≥ 0 of each (e_y, e_z)).
            if lane0 == 0 && e[0] >= 0 {
                _mm_prefetch::<_MM_HINT_T0>(pn.wrapping_add(PREFETCH / 8).cast::<i8>());
            }
            for (h, f) in force.iter_mut().enumerate() {
                let wp = V::splat(L::W[i]).mul(V::load(pn.add(h * V::LANES)));
                for c in 0..3 {
                    match e[c] {
                        1 => f[c] = f[c].add(wp),
                        -1 => f[c] = f[c].sub(wp),
                        _ => {}
                    }
                }
            }
            V::pin(force.as_flattened_mut());
        });
        for (h, f) in force.iter_mut().enumerate() {
            let pc = sc.psi.as_ptr().add(sc.center + lane0 + h * V::LANES);
            let s = V::splat(-sc.g).mul(V::load(pc));
            for v in f {
                *v = v.mul(s);
            }
        }
    }
    force
}

/// [`chunk`] for f32 populations, with AVX2 (AVX-512 CPUs: [`chunk_f32_avx512`]): the
/// eight lanes' populations are loaded, relaxed and stored as one `__m256`, in f32
/// arithmetic; ρ, j, the forces and the other per-node terms are formed in f64, four
/// lanes at a time ([`terms`]), and rounded to f32 for the relaxation (SPEC §1:
/// accumulations in f64; `node::collide`'s f32 path, operation for operation).
///
/// # Safety
/// As [`chunk`] with `T` = f32; AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn chunk_f32<L: Lattice, T: Real, const FORCING: u8, D: Fn(usize) -> usize>(
    io: ChunkIo<'_, '_, T, D>,
) -> ChunkMoments {
    debug_assert_eq!(T::BYTES, 4);
    let mut m = ChunkMoments::zero();
    // SAFETY: AVX2 (this function's feature); the slots and ranges by the caller.
    unsafe {
        let force = sc_forces::<__m256d, L, T, D, 2>(&io, 0);
        let mut grids = InGrids::new(&io);
        collide_f32::<L, FORCING, _>(&mut grids, force, io.accel, io.rates, &mut m);
    }
    m
}

/// [`chunk_f32`] with AVX-512: the f64 terms of the eight lanes in one `__m512d` instead
/// of two `__m256d` halves ([`collide_f32_wide`]); the f32 relaxation as in
/// [`chunk_f32`]. The same operations lane by lane, so the same bits.
///
/// # Safety
/// As [`chunk`] with `T` = f32; AVX-512F and VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn chunk_f32_avx512<L: Lattice, T: Real, const FORCING: u8, D: Fn(usize) -> usize>(
    io: ChunkIo<'_, '_, T, D>,
) -> ChunkMoments {
    debug_assert_eq!(T::BYTES, 4);
    let mut m = ChunkMoments::zero();
    // SAFETY: AVX-512F and VL (this function's features); the slots and ranges by the
    // caller.
    unsafe {
        let [force] = sc_forces::<__m512d, L, T, D, 1>(&io, 0);
        let mut grids = InGrids::new(&io);
        collide_f32_wide::<L, FORCING, _>(&mut grids, force, io.accel, io.rates, &mut m);
    }
    m
}

/// A chunk's populations as the collision reads and writes them (`get` and `set` of
/// direction i): vector registers (an array), or the grids themselves ([`InGrids`]).
#[cfg(target_arch = "x86_64")]
trait Slots<R> {
    /// # Safety
    /// The CPU has `R`'s instruction set; for [`InGrids`], as [`chunk`].
    unsafe fn get(&self, i: usize) -> R;
    /// # Safety
    /// As `get`.
    unsafe fn set(&mut self, i: usize, v: R);
}

#[cfg(target_arch = "x86_64")]
impl<R: Copy> Slots<R> for [R; Q_MAX] {
    #[inline(always)]
    unsafe fn get(&self, i: usize) -> R {
        self[i]
    }
    #[inline(always)]
    unsafe fn set(&mut self, i: usize, v: R) {
        self[i] = v;
    }
}

/// f32 populations of eight lanes, also read as f64 halves of four.
#[cfg(target_arch = "x86_64")]
trait F32Slots: Slots<__m256> {
    /// Population i of lanes 4h..4h + 4, in f64.
    ///
    /// # Safety
    /// As [`Slots::get`].
    unsafe fn half(&self, i: usize, h: usize) -> __m256d;
}

#[cfg(target_arch = "x86_64")]
impl F32Slots for [__m256; Q_MAX] {
    #[inline(always)]
    unsafe fn half(&self, i: usize, h: usize) -> __m256d {
        // SAFETY: AVX2, by the caller.
        unsafe {
            _mm256_cvtps_pd(if h == 0 {
                _mm256_castps256_ps128(self[i])
            } else {
                _mm256_extractf128_ps::<1>(self[i])
            })
        }
    }
}

/// f32 populations of eight lanes read as one f64 vector of the eight (AVX-512).
#[cfg(target_arch = "x86_64")]
trait F32Wide: Slots<__m256> {
    /// Population i of the eight lanes, in f64.
    ///
    /// # Safety
    /// As [`Slots::get`]; AVX-512F.
    unsafe fn wide(&self, i: usize) -> __m512d;
}

#[cfg(target_arch = "x86_64")]
impl F32Wide for [__m256; Q_MAX] {
    #[inline(always)]
    unsafe fn wide(&self, i: usize) -> __m512d {
        // SAFETY: AVX-512F, by the caller.
        unsafe { _mm512_cvtps_pd(self[i]) }
    }
}

/// [`chunk_f32`]'s populations in the grids: each is loaded where the collision uses it
/// (its f64 halves for the moments, then the f32 vector for the relaxation, from L1) and
/// stored as soon as it is relaxed, so that the fifteen of D3Q15 need not all be held at
/// once: beside the collision's temporaries they do not fit in AVX2's sixteen registers,
/// and an array of them spilled to the stack (session 22: 152 stack moves per chunk).
#[cfg(target_arch = "x86_64")]
struct InGrids<'c, 'a, 'b, T, D> {
    io: &'c ChunkIo<'a, 'b, T, D>,
    full: bool,
    mask: __m256i,
}

#[cfg(target_arch = "x86_64")]
impl<'c, 'a, 'b, T: Real, D: Fn(usize) -> usize> InGrids<'c, 'a, 'b, T, D> {
    /// The grids of chunk `io`, storing the lanes of its mask.
    ///
    /// # Safety
    /// AVX.
    #[inline(always)]
    unsafe fn new(io: &'c ChunkIo<'a, 'b, T, D>) -> Self {
        let lane = |l: u8| lane_mask(io.mask, l) as i32;
        Self {
            io,
            full: io.mask == 0xff,
            // SAFETY: AVX, by the caller.
            mask: unsafe {
                _mm256_set_epi32(
                    lane(7),
                    lane(6),
                    lane(5),
                    lane(4),
                    lane(3),
                    lane(2),
                    lane(1),
                    lane(0),
                )
            },
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl<T: Real, D: Fn(usize) -> usize> F32Wide for InGrids<'_, '_, '_, T, D> {
    #[inline(always)]
    unsafe fn wide(&self, i: usize) -> __m512d {
        // SAFETY: as `get`; AVX-512F, by the caller.
        unsafe {
            let s = self.io.src.ptr().add(self.io.src_at[i]);
            _mm_prefetch::<_MM_HINT_T0>(s.wrapping_add(PREFETCH / T::BYTES).cast::<i8>());
            __m512d::load(s)
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl<T: Real, D: Fn(usize) -> usize> Slots<__m256> for InGrids<'_, '_, '_, T, D> {
    #[inline(always)]
    unsafe fn get(&self, i: usize) -> __m256 {
        // SAFETY: the slots this chunk pulls (`Pops`; in bounds, by the caller); AVX2.
        unsafe { _mm256_loadu_ps(self.io.src.ptr().add(self.io.src_at[i]).cast::<f32>()) }
    }

    #[inline(always)]
    unsafe fn set(&mut self, i: usize, v: __m256) {
        // SAFETY: this chunk's destination slots (the caller); AVX2.
        unsafe {
            let d = self.io.dst.add((self.io.dst_of)(i)).cast::<f32>();
            if self.full {
                _mm256_storeu_ps(d, v);
            } else {
                _mm256_maskstore_ps(d, self.mask, v);
            }
            _mm_prefetch::<_MM_HINT_ET0>(d.wrapping_add(PREFETCH / T::BYTES).cast::<i8>());
        }
    }
}

#[cfg(target_arch = "x86_64")]
impl<T: Real, D: Fn(usize) -> usize> F32Slots for InGrids<'_, '_, '_, T, D> {
    #[inline(always)]
    unsafe fn half(&self, i: usize, h: usize) -> __m256d {
        // SAFETY: as `get`.
        unsafe {
            let s = self
                .io
                .src
                .ptr()
                .add(self.io.src_at[i] + h * __m256d::LANES);
            if h == 0 {
                _mm_prefetch::<_MM_HINT_T0>(s.wrapping_add(PREFETCH / T::BYTES).cast::<i8>());
            }
            __m256d::load(s)
        }
    }
}

/// The collision of [`chunk_f32`] on the f32 populations `v` of eight lanes, under the
/// force of each four-lane half; writes ρ and u_phys into `m`.
///
/// # Safety
/// AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn collide_f32<L: Lattice, const FORCING: u8, S: F32Slots>(
    v: &mut S,
    force: [[__m256d; 3]; 2],
    accel: [f64; 3],
    r: &Rates,
    m: &mut ChunkMoments,
) {
    // SAFETY: AVX2, by the caller.
    unsafe {
        let mut half = [None; 2];
        for (h, lane0) in [0, __m256d::LANES].into_iter().enumerate() {
            // AVX2, by the caller (inside this unsafe block).
            let vd = |i| v.half(i, h);
            let (t, u) = terms::<__m256d, L, FORCING>(vd, force[h], accel, r);
            t.rho.spill(&mut m.rho[lane0..]);
            for c in 0..3 {
                u[c].spill(&mut m.u[c][lane0..]);
            }
            half[h] = Some(t);
        }
        let (Some(lo), Some(hi)) = (half[0], half[1]) else {
            unreachable!("both halves are formed")
        };
        let join = |a: __m256d, b: __m256d| _mm256_set_m128(_mm256_cvtpd_ps(b), _mm256_cvtpd_ps(a));
        let join3 = |a: [__m256d; 3], b: [__m256d; 3]| [0, 1, 2].map(|c| join(a[c], b[c]));
        let t = Terms {
            rho: join(lo.rho, hi.rho),
            ueq: join3(lo.ueq, hi.ueq),
            fo: join3(lo.fo, hi.fo),
            vv: join3(lo.vv, hi.vv),
            du: join3(lo.du, hi.du),
            du2: join(lo.du2, hi.du2),
            uu: join(lo.uu, hi.uu),
            uf: join(lo.uf, hi.uf),
        };
        relax::<__m256, L, FORCING>(v, &t, r);
    }
}

/// [`collide_f32`] with the f64 terms of all eight lanes in one AVX-512 vector.
///
/// # Safety
/// AVX-512F and VL.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn collide_f32_wide<L: Lattice, const FORCING: u8, S: F32Wide>(
    v: &mut S,
    force: [__m512d; 3],
    accel: [f64; 3],
    r: &Rates,
    m: &mut ChunkMoments,
) {
    // SAFETY: AVX-512F and VL, by the caller.
    unsafe {
        let (t, u) = terms::<__m512d, L, FORCING>(|i| v.wide(i), force, accel, r);
        t.rho.spill(&mut m.rho);
        for c in 0..3 {
            u[c].spill(&mut m.u[c]);
        }
        // Rounded to nearest, as the AVX2 halves' `_mm256_cvtpd_ps`.
        let n = |a: __m512d| _mm512_cvtpd_ps(a);
        let t = Terms {
            rho: n(t.rho),
            ueq: t.ueq.map(n),
            fo: t.fo.map(n),
            vv: t.vv.map(n),
            du: t.du.map(n),
            du2: n(t.du2),
            uu: n(t.uu),
            uf: n(t.uf),
        };
        relax::<__m256, L, FORCING>(v, &t, r);
    }
}

/// The collision proper on the populations `v` of `V::LANES` lanes ([`terms`], then
/// [`relax`]); returns ρ and u_phys. Always inlined (see [`edot`]), so that `v` stays in
/// registers.
///
/// # Safety
/// The CPU has `V`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn collide_regs<V: Vector, L: Lattice, const FORCING: u8>(
    v: &mut [V; Q_MAX],
    force: [V; 3],
    accel: [f64; 3],
    r: &Rates,
) -> (V, [V; 3]) {
    // SAFETY: by the caller.
    unsafe {
        let (t, u_phys) = terms::<V, L, FORCING>(|i| v[i], force, accel, r);
        relax::<V, L, FORCING>(v, &t, r);
        (t.rho, u_phys)
    }
}

/// The per-node quantities the relaxation of every direction needs ([`terms`]), in the
/// relaxation's lanes `R` (see `node::Terms`, the portable kernel's).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Terms<R> {
    rho: R,
    ueq: [R; 3],
    fo: [R; 3],
    /// EDM: u + F/ρ and F/ρ, and |u + F/ρ|² − |u|².
    vv: [R; 3],
    du: [R; 3],
    du2: R,
    uu: R,
    uf: R,
}

/// ρ, j (in the partial sums of the portable kernel), the force, the equilibrium
/// velocity and the forcing scheme's terms of `v`'s lanes, in f64; and u_phys.
///
/// # Safety
/// The CPU has `V`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn terms<V: Vector, L: Lattice, const FORCING: u8>(
    v: impl Fn(usize) -> V,
    force: [V; 3],
    accel: [f64; 3],
    r: &Rates,
) -> (Terms<V>, [V; 3]) {
    // SAFETY: the CPU has V's instruction set (every vector operation below).
    unsafe {
        let zero = V::splat(0.0);
        let k = |x: f64| V::splat(x);
        // ρ and j from the direction pairs, in the partial sums of the portable kernel
        // (`node::moments`; j's first terms taken as they are, equal to 0 ± m but for
        // the sign of a zero; the flags fold away in the unrolled code).
        let mut rs = [v(0), zero, zero, zero];
        let mut js = [[zero; 2]; 3];
        let mut open = [[false; 2]; 3];
        unrolled!(i in 1..L::Q => {
            let o = L::OPP[i];
            if o > i {
                let (a, b) = (v(i), v(o));
                let p = a.add(b);
                let m = a.sub(b);
                rs[i % 4] = rs[i % 4].add(p);
                for c in 0..3 {
                    let (a, h) = (&mut js[c][i % 2], &mut open[c][i % 2]);
                    match (L::E[i][c], *h) {
                        (1, true) => *a = a.add(m),
                        (-1, true) => *a = a.sub(m),
                        (1, false) => *a = m,
                        (-1, false) => *a = zero.sub(m),
                        _ => continue,
                    }
                    *h = true;
                }
            }
        });
        let rho = rs[0].add(rs[1]).add(rs[2].add(rs[3]));
        let j = js.map(|[a, b]| a.add(b));
        let inv_rho = k(1.0).div(rho);
        let mut fo = [zero; 3];
        if FORCING != NONE {
            for c in 0..3 {
                fo[c] = force[c].add(rho.mul(k(accel[c])));
            }
        }
        let tau = 1.0 / r.omega_plus;
        let mut u_phys = [zero; 3];
        let mut ueq = [zero; 3];
        for c in 0..3 {
            u_phys[c] = j[c].add(k(0.5).mul(fo[c])).mul(inv_rho);
            ueq[c] = match FORCING {
                GUO => u_phys[c],
                SHIFT => j[c].add(k(tau).mul(fo[c])).mul(inv_rho),
                _ => j[c].mul(inv_rho),
            };
        }
        let dot3 = |a: &[V; 3], b: &[V; 3]| a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]));
        let uu = dot3(&ueq, &ueq);
        let uf = dot3(&ueq, &fo);
        let mut du = [zero; 3];
        let mut vv = [zero; 3];
        let mut du2 = zero;
        if FORCING == EDM {
            for c in 0..3 {
                du[c] = fo[c].mul(inv_rho);
                vv[c] = ueq[c].add(du[c]);
            }
            du2 = dot3(&vv, &vv).sub(uu);
        }
        let t = Terms {
            rho,
            ueq,
            fo,
            vv,
            du,
            du2,
            uu,
            uf,
        };
        (t, u_phys)
    }
}

/// Relaxes the populations `v` (TRT, or BGK where ω⁺ = ω⁻) towards the equilibrium of
/// `t`, with the forcing scheme's source, in the arithmetic of `R`: f64 lanes, or f32
/// lanes for f32 storage (the portable kernel's `node::relax`, operation for operation).
///
/// # Safety
/// The CPU has `R`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn relax<R: Arith, L: Lattice, const FORCING: u8>(
    v: &mut impl Slots<R>,
    t: &Terms<R>,
    r: &Rates,
) {
    // SAFETY: the CPU has R's instruction set (every vector operation below).
    unsafe {
        let zero = R::splat(0.0);
        let k = |x: f64| R::splat(x);
        let rho = t.rho;
        let (wp, wm) = (r.omega_plus, r.omega_minus);
        let gp = k(1.0 - 0.5 * wp);
        let gm = k(1.0 - 0.5 * wm);
        let (nwp, nwm) = (k(-wp), k(-wm));
        let uu15 = k(1.5).mul(t.uu);
        let uf3 = k(3.0).mul(t.uf);
        let du2_15 = k(1.5).mul(t.du2);

        // Rest population (closing the mass: after the pairs).
        if !R::CLOSES_MASS {
            let w0 = L::W[0];
            let wr0 = k(w0).mul(rho);
            let feq0 = wr0.mul(k(1.0).sub(uu15));
            let f0 = v.get(0);
            let mut d0 = nwp.mul(f0.sub(feq0));
            if FORCING == GUO {
                d0 = d0.add(gp.mul(k(w0).mul(zero.sub(uf3))));
            } else if FORCING == EDM {
                d0 = d0.add(wr0.mul(zero.sub(du2_15)));
            }
            v.set(0, f0.add(d0));
        }
        let mut even_sum = zero;

        // Pairs (i, ī), i < ī.
        unrolled!(i in 1..L::Q => {
            let o = L::OPP[i];
            if o > i {
                let e = L::E[i];
                let w = L::W[i];
                let wr = k(w).mul(rho);
                let eu = edot::<R>(e, &t.ueq);
                let feq_p = wr.mul(k(1.0).add(k(4.5).mul(eu).mul(eu)).sub(uu15));
                let feq_m = wr.mul(k(3.0)).mul(eu);
                let (fa, fb) = (v.get(i), v.get(o));
                let fp = k(0.5).mul(fa.add(fb));
                let fm = k(0.5).mul(fa.sub(fb));
                let mut dp = nwp.mul(fp.sub(feq_p));
                let mut dm = nwm.mul(fm.sub(feq_m));
                if FORCING == GUO {
                    let ef = edot::<R>(e, &t.fo);
                    let even = k(w).mul(k(9.0).mul(eu).mul(ef).sub(uf3));
                    dp = dp.add(gp.mul(even));
                    dm = dm.add(gm.mul(k(3.0).mul(k(w)).mul(ef)));
                } else if FORCING == EDM {
                    let ev = edot::<R>(e, &t.vv);
                    let edu = edot::<R>(e, &t.du);
                    let sq = ev.mul(ev).sub(eu.mul(eu));
                    let even = wr.mul(k(4.5).mul(sq).sub(du2_15));
                    dp = dp.add(even);
                    dm = dm.add(k(3.0).mul(wr).mul(edu));
                }
                v.set(i, fa.add(dp.add(dm)));
                v.set(o, fb.add(dp.sub(dm)));
                even_sum = even_sum.add(dp);
            }
        });
        if R::CLOSES_MASS {
            v.set(0, v.get(0).add(k(-2.0).mul(even_sum)));
        }
    }
}

/// Collides the 8-lane chunk `f` in place with vectors `V` (the unit test's entry to
/// [`collide_regs`]), as [`super::node::collide`] with `W = 8`.
///
/// # Safety
/// The CPU has `V`'s instruction set.
#[cfg(all(test, target_arch = "x86_64"))]
#[inline(always)]
unsafe fn collide_with<V: Vector, L: Lattice, const FORCING: u8>(
    f: &mut Chunk<LANES>,
    force: &[[f64; LANES]; 3],
    accel: [f64; 3],
    r: &Rates,
    rho_out: &mut [f64; LANES],
    u_out: &mut [[f64; LANES]; 3],
) {
    for lane0 in (0..LANES).step_by(V::LANES) {
        // SAFETY: by the caller; every row holds LANES values.
        unsafe {
            let mut v = [V::splat(0.0); Q_MAX];
            for i in 0..L::Q {
                v[i] = V::load(f[i][lane0..].as_ptr());
            }
            let fr = [0, 1, 2].map(|c| V::load(force[c][lane0..].as_ptr()));
            let (rho, u) = collide_regs::<V, L, FORCING>(&mut v, fr, accel, r);
            for i in 0..L::Q {
                v[i].spill(&mut f[i][lane0..]);
            }
            rho.spill(&mut rho_out[lane0..]);
            for c in 0..3 {
                u[c].spill(&mut u_out[c][lane0..]);
            }
        }
    }
}

/// [`collide_with`] in AVX-512 registers.
///
/// # Safety
/// AVX-512F and VL.
#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn collide_avx512<L: Lattice, const FORCING: u8>(
    f: &mut Chunk<LANES>,
    force: &[[f64; LANES]; 3],
    accel: [f64; 3],
    r: &Rates,
    rho_out: &mut [f64; LANES],
    u_out: &mut [[f64; LANES]; 3],
) {
    // SAFETY: by the caller.
    unsafe { collide_with::<__m512d, L, FORCING>(f, force, accel, r, rho_out, u_out) }
}

/// [`collide_with`] in AVX2 registers.
///
/// # Safety
/// AVX2.
#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
unsafe fn collide_avx2<L: Lattice, const FORCING: u8>(
    f: &mut Chunk<LANES>,
    force: &[[f64; LANES]; 3],
    accel: [f64; 3],
    r: &Rates,
    rho_out: &mut [f64; LANES],
    u_out: &mut [[f64; LANES]; 3],
) {
    // SAFETY: by the caller.
    unsafe { collide_with::<__m256d, L, FORCING>(f, force, accel, r, rho_out, u_out) }
}

/// The 8-lane chunk `f` as f32 vectors (the f32 test entries' input).
///
/// # Safety
/// AVX.
#[cfg(all(test, target_arch = "x86_64"))]
#[inline(always)]
unsafe fn f32_lanes<L: Lattice>(f: &Chunk<LANES>) -> [__m256; Q_MAX] {
    // SAFETY: AVX, by the caller; every row holds LANES values.
    unsafe {
        let mut v = [_mm256_setzero_ps(); Q_MAX];
        for i in 0..L::Q {
            v[i] = _mm256_loadu_ps(f[i].map(|x| x as f32).as_ptr());
        }
        v
    }
}

/// Writes the f32 vectors `v` back into the chunk `f` as f64 (the f32 test entries'
/// output).
///
/// # Safety
/// AVX.
#[cfg(all(test, target_arch = "x86_64"))]
#[inline(always)]
unsafe fn store_f32_lanes<L: Lattice>(v: &[__m256; Q_MAX], f: &mut Chunk<LANES>) {
    for i in 0..L::Q {
        let mut x = [0.0f32; LANES];
        // SAFETY: AVX, by the caller; `x` holds LANES values.
        unsafe { _mm256_storeu_ps(x.as_mut_ptr(), v[i]) };
        f[i] = x.map(f64::from);
    }
}

/// [`collide_f32`] on the 8-lane chunk `f` of f32 values (the unit test's entry), as
/// [`super::node::collide`] with `W = 8` and `T = f32`.
///
/// # Safety
/// AVX2.
#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx2")]
unsafe fn collide_avx2_f32<L: Lattice, const FORCING: u8>(
    f: &mut Chunk<LANES>,
    force: &[[f64; LANES]; 3],
    accel: [f64; 3],
    r: &Rates,
    rho_out: &mut [f64; LANES],
    u_out: &mut [[f64; LANES]; 3],
) {
    // SAFETY: AVX2 (this function's feature); every row holds LANES values.
    unsafe {
        let mut v = f32_lanes::<L>(f);
        let fr = [0, 4].map(|l0| [0, 1, 2].map(|c| _mm256_loadu_pd(force[c][l0..].as_ptr())));
        let mut m = ChunkMoments::zero();
        collide_f32::<L, FORCING, _>(&mut v, fr, accel, r, &mut m);
        store_f32_lanes::<L>(&v, f);
        *rho_out = m.rho;
        *u_out = m.u;
    }
}

/// [`collide_f32_wide`] on the 8-lane chunk `f` of f32 values (the unit test's entry).
///
/// # Safety
/// AVX-512F and VL.
#[cfg(all(test, target_arch = "x86_64"))]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn collide_avx512_f32<L: Lattice, const FORCING: u8>(
    f: &mut Chunk<LANES>,
    force: &[[f64; LANES]; 3],
    accel: [f64; 3],
    r: &Rates,
    rho_out: &mut [f64; LANES],
    u_out: &mut [[f64; LANES]; 3],
) {
    // SAFETY: AVX-512F and VL (this function's features); every row holds LANES values.
    unsafe {
        let mut v = f32_lanes::<L>(f);
        let fr = [0, 1, 2].map(|c| _mm512_loadu_pd(force[c].as_ptr()));
        let mut m = ChunkMoments::zero();
        collide_f32_wide::<L, FORCING, _>(&mut v, fr, accel, r, &mut m);
        store_f32_lanes::<L>(&v, f);
        *rho_out = m.rho;
        *u_out = m.u;
    }
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::*;
    use crate::collision::Collision;
    use crate::forcing::{EDM, GUO, NONE, SHIFT};
    use crate::lattice::{D3Q15, D3Q19, D3Q27};

    /// The vector ISAs this CPU has, narrowest first.
    fn vector_isas() -> Vec<Isa> {
        let mut isas = Vec::new();
        if std::arch::is_x86_feature_detected!("avx2") {
            isas.push(Isa::Avx2);
        }
        if std::arch::is_x86_feature_detected!("avx512f")
            && std::arch::is_x86_feature_detected!("avx512vl")
        {
            isas.push(Isa::Avx512);
        }
        isas
    }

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

    /// The vector kernel of `isa` against the portable one on random chunks, for storage
    /// `T` (f32: the chunks rounded to f32 values, as they are loaded from f32 storage).
    fn same<L: Lattice, const FORCING: u8, T: Real>(rates: Rates, isa: Isa) {
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..200 {
            let (mut f0, force) = chunk::<L>(&mut rng);
            for row in &mut f0 {
                *row = row.map(|x| T::from_f64(x).to_f64());
            }
            let accel = [1e-4, -2e-4, 3e-5];
            let (mut a, mut b) = (f0, f0);
            let (mut ra, mut rb) = ([0.0; LANES], [0.0; LANES]);
            let (mut ua, mut ub) = ([[0.0; LANES]; 3], [[0.0; LANES]; 3]);
            crate::collision::node::collide::<L, FORCING, LANES, T>(
                &mut a, &force, accel, &rates, &mut ra, &mut ua,
            );
            // SAFETY: called only with an instruction set the CPU has.
            unsafe {
                match isa {
                    Isa::Avx512 if T::BYTES == 4 => collide_avx512_f32::<L, FORCING>(
                        &mut b, &force, accel, &rates, &mut rb, &mut ub,
                    ),
                    _ if T::BYTES == 4 => collide_avx2_f32::<L, FORCING>(
                        &mut b, &force, accel, &rates, &mut rb, &mut ub,
                    ),
                    Isa::Avx512 => collide_avx512::<L, FORCING>(
                        &mut b, &force, accel, &rates, &mut rb, &mut ub,
                    ),
                    Isa::Avx2 => {
                        collide_avx2::<L, FORCING>(&mut b, &force, accel, &rates, &mut rb, &mut ub)
                    }
                    Isa::Portable => unreachable!("only vector instruction sets are compared"),
                }
            }
            // Exact equality: the kernels perform the same IEEE operations.
            assert_eq!(
                a,
                b,
                "{} forcing {FORCING} {} {}",
                L::NAME,
                isa.name(),
                T::NAME
            );
            assert_eq!(ra, rb);
            assert_eq!(ua, ub);
            if T::BYTES == 4 {
                // The f32 relaxation's results are f32 values (stored without rounding).
                assert!(b.iter().flatten().all(|&x| x as f32 as f64 == x));
            }
        }
    }

    #[test]
    fn vector_kernels_give_the_portable_kernels_bits() {
        let isas = vector_isas();
        if isas.is_empty() {
            eprintln!("no AVX2 or AVX-512 on this CPU: the vector kernels are not used here");
            return;
        }
        for isa in isas {
            for rates in [
                Collision::Bgk { tau: 0.8 }.rates(),
                Collision::Trt {
                    tau: 0.79,
                    magic: 3.0 / 16.0,
                }
                .rates(),
            ] {
                same::<D3Q15, NONE, f64>(rates, isa);
                same::<D3Q15, GUO, f64>(rates, isa);
                same::<D3Q15, SHIFT, f64>(rates, isa);
                same::<D3Q15, EDM, f64>(rates, isa);
                same::<D3Q19, GUO, f64>(rates, isa);
                same::<D3Q27, GUO, f64>(rates, isa);
                same::<D3Q27, EDM, f64>(rates, isa);
                same::<D3Q15, NONE, f32>(rates, isa);
                same::<D3Q15, GUO, f32>(rates, isa);
                same::<D3Q15, SHIFT, f32>(rates, isa);
                same::<D3Q15, EDM, f32>(rates, isa);
                same::<D3Q19, GUO, f32>(rates, isa);
                same::<D3Q27, EDM, f32>(rates, isa);
            }
        }
    }

    /// [`row_density`] in each vector ISA this CPU has against the portable sum in
    /// direction order from 0.0 (the ψ pass's `node_psi`): exactly equal, since every
    /// lane adds the same values in the same order. Rows of 8 to 40 nodes, chunk starts
    /// as the ψ pass lays them (the last one clamped), sources with spread magnitudes so
    /// that another order of the additions would round differently.
    fn row_density_same<L: Lattice, T: Real>(isa: Isa, rng: &mut u64) {
        for nx in [8, 9, 16, 23, 40] {
            let len = L::Q * (nx + 8) + 5;
            let mut f: Vec<T> = (0..len)
                .map(|k| T::from_f64((1.0 + (k % 7) as f64 * 1e3) * uniform(rng)))
                .collect();
            let mut base = [0; Q_MAX];
            for (i, b) in base.iter_mut().enumerate().take(L::Q) {
                *b = i * (nx + 8) + (i % 5);
            }
            let mut starts: Vec<usize> = (0..nx.saturating_sub(LANES - 1)).step_by(LANES).collect();
            if nx % LANES != 0 {
                starts.push(nx - LANES);
            }
            let mut out = vec![f64::NAN; nx];
            // SAFETY: `isa` detected by the caller; the ranges lie in `f` (the last chunk
            // ends at nx, base[i] + nx < len) — `row_density` checks them.
            unsafe { row_density::<L, T>(isa, Pops::new(&mut f), &base, &starts, &mut out) };
            for &x0 in &starts {
                for x in x0..x0 + LANES {
                    let mut sum = 0.0f64;
                    for b in &base[..L::Q] {
                        sum += f[b + x].to_f64();
                    }
                    assert_eq!(out[x].to_bits(), sum.to_bits(), "{isa:?} nx {nx} x {x}");
                }
            }
        }
    }

    #[test]
    fn row_density_gives_the_portable_sums_bits() {
        let mut rng = 0x9e37_79b9_7f4a_7c15;
        let isas = vector_isas();
        for isa in isas {
            row_density_same::<D3Q15, f64>(isa, &mut rng);
            row_density_same::<D3Q15, f32>(isa, &mut rng);
            row_density_same::<D3Q19, f32>(isa, &mut rng);
            row_density_same::<D3Q27, f64>(isa, &mut rng);
        }
    }
}
