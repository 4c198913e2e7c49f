//! e^x − 1 written so that the compiler can run it across vector lanes: the ψ pass takes
//! ψ(ρ) = −ψ0 expm1(−ρ/ρ0) at every fluid node, and the C library's `expm1` (one call per
//! node, not vectorised) was ~7 % of the paper-sized coupled step.
//!
//! Method (as in fdlibm's `expm1`, Tang's table-free variant): x = k ln 2 + r with
//! k = nearest integer to x/ln 2 and |r| ≤ ln 2 / 2 (ln 2 split into a head whose
//! product with k is exact and a tail), expm1(r) by its Taylor series to degree 13
//! (truncation < 5·10⁻¹⁸ relative on |r| ≤ 0.347), and
//! expm1(x) = 2^k expm1(r) + (2^k − 1), where 2^k − 1 is exact; k = 0 returns expm1(r)
//! itself, so small arguments keep their relative accuracy. Below −40, e^x < 2⁻⁵⁷ and the
//! result rounds to −1; above 709 it is +∞ (the true value overflows above 709.78: the
//! last 0.78 are given up so that 2^k stays a normal number — ψ there would need a
//! density below −709 ρ0); NaN stays NaN. Measured against the C library in the tests
//! below: within 2 ulp on a dense sweep of [−45, 45], for tiny arguments and at 700.3 and
//! 709 (the arguments between 45 and 700 were not swept).

/// ln 2 to 32 bits (6.93147180369123816490e-1): k · LN2_HI is exact for |k| < 2²⁰.
const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
/// ln 2 − LN2_HI (1.90821492927058770002e-10).
const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
const LOG2_E: f64 = std::f64::consts::LOG2_E;
/// 1.5 · 2⁵²: adding and subtracting it rounds |t| < 2⁵¹ to the nearest integer.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// 1/n!, n = 2..=13.
const INV_FACT: [f64; 12] = {
    let mut c = [0.0; 12];
    let mut f = 1.0;
    let mut n = 2;
    while n <= 13 {
        f *= n as f64;
        c[n - 2] = 1.0 / f;
        n += 1;
    }
    c
};

/// e^x − 1 (see the module doc; within 2 ulp of the C library): [`exp_m1_lanes`] of one
/// argument.
#[inline(always)]
pub fn exp_m1(x: f64) -> f64 {
    exp_m1_lanes(&[x])[0]
}

/// e^x − 1 of `N` arguments, written stage by stage over the lanes so that each stage
/// compiles to vector instructions (the method: module doc).
#[inline(always)]
pub fn exp_m1_lanes<const N: usize>(x: &[f64; N]) -> [f64; N] {
    let mut k = [0.0; N];
    let mut r = [0.0; N];
    for l in 0..N {
        let xc = x[l].clamp(-40.0, 709.0);
        k[l] = (xc * LOG2_E + ROUND) - ROUND;
        r[l] = (xc - k[l] * LN2_HI) - k[l] * LN2_LO;
    }
    let mut p = [INV_FACT[11]; N];
    for c in INV_FACT[..11].iter().rev() {
        for l in 0..N {
            p[l] = p[l] * r[l] + c;
        }
    }
    let mut y = [0.0; N];
    for l in 0..N {
        let em1_r = r[l] + r[l] * r[l] * p[l];
        // 2^k from the bits of k + 1023 + ROUND, whose low mantissa bits hold the integer
        // k + 1023 ∈ [983, 1732] (the ulp there is 1): the same bits as
        // `(k as i64 + 1023) << 52`, without a float-to-integer conversion, which AVX2
        // lacks (LLVM then ran this whole function scalar on Zen 3).
        let biased = (k[l] + (1023.0 + ROUND)).to_bits() - ROUND.to_bits();
        let two_k = f64::from_bits(biased << 52);
        y[l] = two_k * em1_r + (two_k - 1.0);
    }
    for l in 0..N {
        let v = x[l];
        y[l] = if v.is_nan() {
            v
        } else if v > 709.0 {
            f64::INFINITY
        } else if v < -40.0 {
            -1.0
        } else {
            y[l]
        };
    }
    y
}

/// ψ(ρ) = −ψ0 expm1(−ρ/ρ0) of 8 densities, with [`exp_m1_lanes`]'s operations: in vector
/// registers where the CPU has AVX-512 or AVX2 ([`crate::collision::vector`]; LLVM left the
/// lane loops scalar on Zen 3, 10 % of the paper-sized coupled step), else portable.
/// Every path gives the same bits (tested).
#[inline]
pub(crate) fn psi_exponential_8(rho: &[f64; 8], psi0: f64, rho0: f64) -> [f64; 8] {
    #[cfg(target_arch = "x86_64")]
    {
        use crate::collision::vector::{isa, Isa};
        match isa() {
            // SAFETY: the CPU has the instruction set (detected).
            Isa::Avx512 => return unsafe { psi8_avx512(rho, psi0, rho0) },
            Isa::Avx2 => return unsafe { psi8_avx2(rho, psi0, rho0) },
            Isa::Portable => {}
        }
    }
    psi_exponential_lanes(rho, psi0, rho0)
}

/// ψ(ρ) = −ψ0 expm1(−ρ/ρ0) of `N` densities without vector intrinsics ([`exp_m1_lanes`]).
#[inline(always)]
pub(crate) fn psi_exponential_lanes<const N: usize>(
    rho: &[f64; N],
    psi0: f64,
    rho0: f64,
) -> [f64; N] {
    let t = rho.map(|r| -r / rho0);
    exp_m1_lanes(&t).map(|v| v * -psi0)
}

/// [`psi_exponential_8`] in AVX-512 registers.
///
/// # Safety
/// AVX-512F and VL.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn psi8_avx512(rho: &[f64; 8], psi0: f64, rho0: f64) -> [f64; 8] {
    use std::arch::x86_64::__m512d;
    let mut out = [0.0; 8];
    // SAFETY: AVX-512F (this function's feature); 8 values each.
    unsafe { psi_block::<__m512d, 1>(rho, &mut out, psi0, rho0) };
    out
}

/// [`psi_exponential_8`] in AVX2 registers, 4 lanes at a time.
///
/// # Safety
/// AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn psi8_avx2(rho: &[f64; 8], psi0: f64, rho0: f64) -> [f64; 8] {
    use std::arch::x86_64::__m256d;
    let mut out = [0.0; 8];
    // SAFETY: AVX2 (this function's feature); 8 values each.
    unsafe { psi_block::<__m256d, 2>(rho, &mut out, psi0, rho0) };
    out
}

/// ψ(ρ) = −ψ0 expm1(−ρ/ρ0) of every density of `rho` into `out` (of the same length):
/// [`psi_exponential_8`]'s bits, node for node, but blocks of [`ROW_BLOCK`] densities at
/// a time in vector registers: four independent AVX2 vectors whose series are held in
/// step ([`crate::collision::vector::Vector::pin`]; on AVX-512, two vectors, not pinned
/// and not measured). The series is a chain of 24 dependent operations; eight densities
/// per call, one vector's chain laid after the other's, left the ψ pass waiting on it
/// (Zen 3: ~12 cycles a node, 6.8 % of a one-thread `bench coupled` profile; 2.7 % with
/// the four chains in step). A length that is not a multiple of the block takes a last
/// block overlapping the one before (the same values again); rows shorter than a block go
/// 8 at a time, then node by node.
pub(crate) fn psi_exponential_row(rho: &[f64], out: &mut [f64], psi0: f64, rho0: f64) {
    assert_eq!(rho.len(), out.len());
    let n = rho.len();
    #[cfg(target_arch = "x86_64")]
    {
        use crate::collision::vector::{isa, Isa};
        let block: Option<RowBlock> = match isa() {
            Isa::Avx512 => Some(psi_row_block_avx512),
            Isa::Avx2 => Some(psi_row_block_avx2),
            Isa::Portable => None,
        };
        if let Some(block) = block.filter(|_| n >= ROW_BLOCK) {
            let mut at = 0;
            while at < n {
                let a = at.min(n - ROW_BLOCK);
                // SAFETY: the CPU has the instruction set (detected); a..a + ROW_BLOCK is in
                // bounds of both (n ≥ ROW_BLOCK).
                unsafe { block(&rho[a..], &mut out[a..], psi0, rho0) };
                at = a + ROW_BLOCK;
            }
            return;
        }
    }
    let mut chunks = rho.chunks_exact(8).zip(out.chunks_exact_mut(8));
    for (r, o) in &mut chunks {
        let r: &[f64; 8] = r.try_into().expect("chunks of 8");
        o.copy_from_slice(&psi_exponential_8(r, psi0, rho0));
    }
    let done = n - n % 8;
    for (r, o) in rho[done..].iter().zip(&mut out[done..]) {
        *o = psi_exponential_lanes(&[*r], psi0, rho0)[0];
    }
}

/// One block of [`psi_exponential_row`] (`rho`, `out`, ψ0, ρ0) for one instruction set.
#[cfg(target_arch = "x86_64")]
type RowBlock = unsafe fn(&[f64], &mut [f64], f64, f64);

/// Densities per block of [`psi_exponential_row`].
#[cfg(target_arch = "x86_64")]
const ROW_BLOCK: usize = 16;

/// [`psi_exponential_row`]'s block in AVX-512 registers.
///
/// # Safety
/// AVX-512F and VL; `rho` and `out` hold at least [`ROW_BLOCK`] values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl")]
unsafe fn psi_row_block_avx512(rho: &[f64], out: &mut [f64], psi0: f64, rho0: f64) {
    // SAFETY: by the caller.
    unsafe { psi_block::<std::arch::x86_64::__m512d, 2>(rho, out, psi0, rho0) }
}

/// [`psi_exponential_row`]'s block in AVX2 registers.
///
/// # Safety
/// AVX2; `rho` and `out` hold at least [`ROW_BLOCK`] values.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn psi_row_block_avx2(rho: &[f64], out: &mut [f64], psi0: f64, rho0: f64) {
    // SAFETY: by the caller.
    unsafe { psi_block::<std::arch::x86_64::__m256d, 4>(rho, out, psi0, rho0) }
}

/// ψ of the first K · `V::LANES` densities of `rho` into `out`: [`psi_v`] on K vectors,
/// stage by stage across them (K independent chains).
///
/// # Safety
/// The CPU has `V`'s instruction set; `rho` and `out` hold at least K · `V::LANES` values.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn psi_block<V: crate::collision::vector::Vector, const K: usize>(
    rho: &[f64],
    out: &mut [f64],
    psi0: f64,
    rho0: f64,
) {
    debug_assert!(rho.len() >= K * V::LANES && out.len() >= K * V::LANES);
    // SAFETY: by the caller (the instruction set, K · LANES values in bounds).
    unsafe {
        let r: [V; K] = std::array::from_fn(|j| V::load(rho.as_ptr().add(j * V::LANES)));
        let y = psi_v::<V, K>(r, psi0, rho0);
        for (j, v) in y.into_iter().enumerate() {
            v.spill(&mut out[j * V::LANES..]);
        }
    }
}

/// −ψ0 expm1(−ρ/ρ0) over the lanes of K vectors `V`: [`exp_m1_lanes`]'s operations in its
/// order, each stage on the K vectors in turn.
///
/// # Safety
/// The CPU has `V`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn psi_v<V: crate::collision::vector::Vector, const K: usize>(
    rho: [V; K],
    psi0: f64,
    rho0: f64,
) -> [V; K] {
    let k = |x: f64| unsafe { V::splat(x) };
    // SAFETY: by the caller (every operation).
    unsafe {
        let x = rho.map(|r| r.neg().div(k(rho0)));
        let xc = x.map(|x| x.max(k(-40.0)).min(k(709.0)));
        let kk = xc.map(|xc| xc.mul(k(LOG2_E)).add(k(ROUND)).sub(k(ROUND)));
        let r: [V; K] =
            std::array::from_fn(|j| xc[j].sub(kk[j].mul(k(LN2_HI))).sub(kk[j].mul(k(LN2_LO))));
        let mut p = [k(INV_FACT[11]); K];
        for c in INV_FACT[..11].iter().rev() {
            for j in 0..K {
                p[j] = p[j].mul(r[j]).add(k(*c));
            }
            // The K chains step by step (see `Vector::pin`).
            V::pin(&mut p);
        }
        std::array::from_fn(|j| {
            let em1_r = r[j].add(r[j].mul(r[j]).mul(p[j]));
            let two_k = kk[j].add(k(1023.0 + ROUND)).exponent_from_bits(k(ROUND));
            let y = two_k.mul(em1_r).add(two_k.sub(k(1.0)));
            let y = x[j].select_lt(k(-40.0), k(-1.0), y);
            let y = x[j].select_gt(k(709.0), k(f64::INFINITY), y);
            x[j].select_nan(x[j], y).mul(k(-psi0))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vector ψ gives the portable ψ's bits, over densities from −5 to 50 (negative
    /// ones give positive arguments), tiny ones, ±0, NaN (compared as NaN) and ±∞.
    #[test]
    fn vector_psi_equals_portable_psi() {
        let (psi0, rho0) = (4.0, 1.0);
        let mut rho = [0.0; 8];
        let mut t = -5.0;
        while t < 50.0 {
            for (l, v) in rho.iter_mut().enumerate() {
                *v = t + 0.113 * l as f64;
            }
            rho[2] = 1.0e-12 * t;
            if t < -4.99 {
                rho[3] = f64::NAN;
                rho[4] = f64::INFINITY;
                rho[5] = f64::NEG_INFINITY;
                rho[6] = -0.0;
                rho[7] = 0.0;
            }
            let a = psi_exponential_lanes(&rho, psi0, rho0);
            let b = psi_exponential_8(&rho, psi0, rho0);
            for l in 0..8 {
                // NaN as NaN: its sign is not specified (see `row_psi_equals_node_psi`).
                if a[l].is_nan() {
                    assert!(b[l].is_nan(), "rho = {}: {}", rho[l], b[l]);
                } else {
                    assert_eq!(a[l].to_bits(), b[l].to_bits(), "rho = {}", rho[l]);
                }
            }
            t += 0.0071;
        }
    }

    /// The row form gives the per-node ψ's bits at every length: shorter than a block
    /// (8 at a time, then node by node), whole blocks, and a last block overlapping the
    /// one before; densities across the range of `vector_psi_equals_portable_psi`, NaN,
    /// +∞ and −0 among them.
    #[test]
    fn row_psi_equals_node_psi() {
        let (psi0, rho0) = (4.0, 1.3);
        for n in [0, 1, 7, 8, 9, 15, 16, 17, 31, 32, 33, 101, 102] {
            let rho: Vec<f64> = (0..n)
                .map(|x| match x % 13 {
                    5 => f64::NAN,
                    7 => f64::INFINITY,
                    11 => -0.0,
                    _ => -5.0 + 0.731 * x as f64,
                })
                .collect();
            let mut out = vec![7.0; n];
            psi_exponential_row(&rho, &mut out, psi0, rho0);
            for (x, (&r, &p)) in rho.iter().zip(&out).enumerate() {
                let want = psi_exponential_lanes(&[r], psi0, rho0)[0];
                // A NaN's sign and payload are not specified (LLVM may give either sign
                // for the same source in two places): NaN for NaN, else the same bits.
                if want.is_nan() {
                    assert!(p.is_nan(), "n {n}, x {x}: {p}");
                } else {
                    assert_eq!(p.to_bits(), want.to_bits(), "n {n}, x {x}, rho {r}");
                }
            }
        }
    }

    /// Distance in units in the last place (same-sign finite values).
    fn ulps(a: f64, b: f64) -> u64 {
        if a == b {
            return 0;
        }
        assert_eq!(a.is_sign_negative(), b.is_sign_negative(), "{a} vs {b}");
        (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs()
    }

    /// Dense sweep of the arguments the ψ pass sees (−ρ/ρ0 for densities up to 40ρ0, and
    /// positive ones should a density go negative) plus tiny ones, against the C library:
    /// 2 ulp covers the reconstruction's one rounding and the series' (a half ulp each)
    /// with the library's own half ulp.
    #[test]
    fn matches_the_c_library_within_two_ulp() {
        let mut worst = 0;
        let mut x = -45.0;
        while x < 45.0 {
            worst = worst.max(ulps(exp_m1(x), x.exp_m1()));
            x += 1.0e-4 * std::f64::consts::PI;
        }
        for e in -300..0 {
            for s in [1.0, -1.0, 1.7, -1.3] {
                let x = s * 10f64.powi(e);
                worst = worst.max(ulps(exp_m1(x), x.exp_m1()));
            }
        }
        assert!(worst <= 2, "worst {worst} ulp");
    }

    /// The lane form gives the scalar form's bits.
    #[test]
    fn lanes_equal_scalar() {
        let mut x = [0.0; 8];
        let mut t = -45.3;
        while t < 12.0 {
            for (l, v) in x.iter_mut().enumerate() {
                *v = t + 0.37 * l as f64;
            }
            x[3] = f64::NAN;
            x[5] = 1.0e-9 * t;
            let y = exp_m1_lanes(&x);
            for l in 0..8 {
                assert_eq!(y[l].to_bits(), exp_m1(x[l]).to_bits(), "x = {}", x[l]);
            }
            t += 0.0123;
        }
    }

    #[test]
    fn ends_and_special_values() {
        assert_eq!(exp_m1(0.0), 0.0);
        assert_eq!(exp_m1(-41.0), -1.0);
        assert_eq!(exp_m1(-1.0e300), -1.0);
        assert_eq!(exp_m1(709.5), f64::INFINITY);
        assert_eq!(exp_m1(f64::INFINITY), f64::INFINITY);
        assert_eq!(exp_m1(f64::NEG_INFINITY), -1.0);
        assert!(exp_m1(f64::NAN).is_nan());
        // At the top of the range the result is finite and matches the library.
        assert!(ulps(exp_m1(709.0), 709f64.exp_m1()) <= 2);
        assert!(ulps(exp_m1(700.3), 700.3f64.exp_m1()) <= 2);
    }
}
