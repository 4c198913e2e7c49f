//! A broadband base motion for measuring a deposit's transfer function (issue 5's K_n
//! calibration): a random-phase multisine (Pintelon & Schoukens 2012, *System
//! Identification: A Frequency Domain Approach*, 2nd ed., §2.5), in prototype units.
//!
//! Lines f_k = f_lo + k/T (k = 0, 1, … while f_k ≤ f_hi; T the motion's length) of equal
//! acceleration amplitude with phases φ_k from a fixed SplitMix64 sequence, so the input's
//! spectrum is flat over [f_lo, f_hi] at the record's own resolution 1/T, and the same on
//! every run. The velocity is built first, so that the base comes to rest exactly:
//!
//! v(t) = c e(t) Σ_k sin(ω_k t + φ_k)/ω_k,
//! a(t) = v'(t) = c [e'(t) Σ_k sin(ω_k t + φ_k)/ω_k + e(t) Σ_k cos(ω_k t + φ_k)],
//!
//! e the envelope with cosine ramps (sin² up over `ramp_up_s`, 1 for `hold_s`, sin² down
//! over `ramp_down_s`; both ramps > 0, so v is continuous and zero at both ends). c is
//! chosen so that max |a| over a scan at 20 points per period of f_hi is the requested
//! peak (the true peak may exceed it by the scan's error, ~1 %).

use std::f64::consts::PI;

use super::{MotionError, G};

/// Seed of the phases (fixed: the motion is part of the scenario, not a random draw).
const PHASE_SEED: u64 = 0x5EED_0F05;

/// A multisine with tapered ends (prototype units).
#[derive(Debug, Clone, PartialEq)]
pub struct Multisine {
    /// Peak acceleration, g (prototype).
    pub peak_accel_g: f64,
    /// Lowest and highest line, Hz (prototype).
    pub band_hz: [f64; 2],
    /// Cosine ramp from rest, s.
    pub ramp_up_s: f64,
    /// Full amplitude, s.
    pub hold_s: f64,
    /// Cosine ramp to rest, s.
    pub ramp_down_s: f64,
    /// (ω_k, φ_k) of the lines.
    lines: Vec<(f64, f64)>,
    /// c, m/s² per line.
    amplitude_m_s2: f64,
}

/// At most this many lines (band × length): beyond it a step's motion costs more than
/// its grains.
pub const MAX_LINES: usize = 20_000;

impl Multisine {
    /// The motion; the error names the parameter out of range.
    pub fn new(
        peak_accel_g: f64,
        band_hz: [f64; 2],
        ramp_up_s: f64,
        hold_s: f64,
        ramp_down_s: f64,
    ) -> Result<Self, MotionError> {
        let check = super::check_param;
        check(
            "peak_accel_g",
            peak_accel_g,
            peak_accel_g > 0.0 && peak_accel_g <= 10.0,
            "(0, 10] g",
            "a base shaking amplitude (prototype); beyond 10 g no soil test is meaningful",
        )?;
        let [lo, hi] = band_hz;
        check(
            "band_hz[0]",
            lo,
            lo > 0.0 && lo < hi,
            "(0, band_hz[1]) Hz",
            "the lowest line of the multisine, below the highest",
        )?;
        check(
            "band_hz[1]",
            hi,
            hi <= 100.0,
            "(band_hz[0], 100] Hz",
            "prototype earthquake frequencies lie well below 100 Hz",
        )?;
        for (name, v) in [("ramp_up_s", ramp_up_s), ("ramp_down_s", ramp_down_s)] {
            check(
                name,
                v,
                v > 0.0,
                "(0, ∞) s",
                "the multisine's velocity starts and ends at rest only through its ramps",
            )?;
        }
        check(
            "hold_s",
            hold_s,
            hold_s >= 0.0,
            "[0, ∞) s",
            "a duration cannot be negative",
        )?;
        let t = ramp_up_s + hold_s + ramp_down_s;
        let n = ((hi - lo) * t).floor() + 1.0;
        check(
            "band_hz[1]",
            hi,
            n <= MAX_LINES as f64,
            "(band_hz[1] − band_hz[0]) × duration < 20000",
            "one line per 1/duration: the motion would cost more than the grains",
        )?;
        let mut s = PHASE_SEED;
        let lines = (0..n as usize)
            .map(|k| (2.0 * PI * (lo + k as f64 / t), 2.0 * PI * splitmix(&mut s)))
            .collect();
        let mut m = Self {
            peak_accel_g,
            band_hz,
            ramp_up_s,
            hold_s,
            ramp_down_s,
            lines,
            amplitude_m_s2: 1.0,
        };
        let samples = (20.0 * hi * t).ceil() as usize;
        let top = (0..=samples)
            .map(|i| m.accel_m_s2(i as f64 * t / samples as f64).abs())
            .fold(0.0, f64::max);
        m.amplitude_m_s2 = G * peak_accel_g / top;
        Ok(m)
    }

    /// Total length of the motion, s.
    pub fn duration_s(&self) -> f64 {
        self.ramp_up_s + self.hold_s + self.ramp_down_s
    }

    /// Number of lines.
    pub fn lines(&self) -> usize {
        self.lines.len()
    }

    /// The envelope e(t) and its derivative.
    fn envelope(&self, t: f64) -> (f64, f64) {
        let (t1, t3) = (self.ramp_up_s, self.duration_s());
        let t2 = t1 + self.hold_s;
        if t < t1 {
            let x = 0.5 * PI * t / t1;
            (x.sin().powi(2), 0.5 * PI / t1 * (2.0 * x).sin())
        } else if t <= t2 {
            (1.0, 0.0)
        } else {
            let x = 0.5 * PI * (t3 - t) / self.ramp_down_s;
            (
                x.sin().powi(2),
                -0.5 * PI / self.ramp_down_s * (2.0 * x).sin(),
            )
        }
    }

    /// (Σ sin(ω t + φ)/ω, Σ cos(ω t + φ)).
    fn sums(&self, t: f64) -> (f64, f64) {
        self.lines.iter().fold((0.0, 0.0), |(s, c), &(w, p)| {
            let (sn, cs) = (w * t + p).sin_cos();
            (s + sn / w, c + cs)
        })
    }

    /// Base acceleration, m/s², at prototype time `t_s` (0 outside the motion).
    pub fn accel_m_s2(&self, t_s: f64) -> f64 {
        if !(0.0..=self.duration_s()).contains(&t_s) {
            return 0.0;
        }
        let (e, de) = self.envelope(t_s);
        let (s, c) = self.sums(t_s);
        self.amplitude_m_s2 * (de * s + e * c)
    }

    /// Base velocity, m/s, at prototype time `t_s`: the exact integral of
    /// [`Self::accel_m_s2`] from rest; zero before 0 and after the end.
    pub fn velocity_m_s(&self, t_s: f64) -> f64 {
        if !(0.0..=self.duration_s()).contains(&t_s) {
            return 0.0;
        }
        self.amplitude_m_s2 * self.envelope(t_s).0 * self.sums(t_s).0
    }
}

/// SplitMix64 (Steele, Lea & Flood 2014), as a uniform number in [0, 1).
fn splitmix(s: &mut u64) -> f64 {
    *s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *s;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}
