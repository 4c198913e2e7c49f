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
    use crate::collision::vector::Vector;
    use std::arch::x86_64::__m512d;
    let mut out = [0.0; 8];
    // SAFETY: by the caller; `rho` holds 8 values.
    unsafe { psi_v::<__m512d>(__m512d::load(rho.as_ptr()), psi0, rho0) }.spill(&mut out);
    out
}

/// [`psi_exponential_8`] in AVX2 registers, 4 lanes at a time.
///
/// # Safety
/// AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn psi8_avx2(rho: &[f64; 8], psi0: f64, rho0: f64) -> [f64; 8] {
    use crate::collision::vector::Vector;
    use std::arch::x86_64::__m256d;
    let mut out = [0.0; 8];
    for h in (0..8).step_by(__m256d::LANES) {
        // SAFETY: by the caller; `rho[h..]` holds 4 values.
        unsafe { psi_v::<__m256d>(__m256d::load(rho[h..].as_ptr()), psi0, rho0) }
            .spill(&mut out[h..]);
    }
    out
}

/// −ψ0 expm1(−ρ/ρ0) over the lanes of `V`: [`exp_m1_lanes`]'s operations in its order.
///
/// # Safety
/// The CPU has `V`'s instruction set.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn psi_v<V: crate::collision::vector::Vector>(rho: V, psi0: f64, rho0: f64) -> V {
    let k = |x: f64| unsafe { V::splat(x) };
    // SAFETY: by the caller (every operation).
    unsafe {
        let x = rho.neg().div(k(rho0));
        let xc = x.max(k(-40.0)).min(k(709.0));
        let kk = xc.mul(k(LOG2_E)).add(k(ROUND)).sub(k(ROUND));
        let r = xc.sub(kk.mul(k(LN2_HI))).sub(kk.mul(k(LN2_LO)));
        let mut p = k(INV_FACT[11]);
        for c in INV_FACT[..11].iter().rev() {
            p = p.mul(r).add(k(*c));
        }
        let em1_r = r.add(r.mul(r).mul(p));
        let two_k = kk.add(k(1023.0 + ROUND)).exponent_from_bits(k(ROUND));
        let y = two_k.mul(em1_r).add(two_k.sub(k(1.0)));
        let y = x.select_lt(k(-40.0), k(-1.0), y);
        let y = x.select_gt(k(709.0), k(f64::INFINITY), y);
        x.select_nan(x, y).mul(k(-psi0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The vector ψ gives the portable ψ's bits, over densities from −5 to 50 (negative
    /// ones give positive arguments), tiny ones, ±0, NaN and ±∞.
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
                assert_eq!(a[l].to_bits(), b[l].to_bits(), "rho = {}", rho[l]);
            }
            t += 0.0071;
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
