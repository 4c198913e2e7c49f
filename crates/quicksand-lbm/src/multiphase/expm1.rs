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
        let two_k = f64::from_bits(((k[l] as i64 + 1023) as u64) << 52);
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

#[cfg(test)]
mod tests {
    use super::*;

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
