//! The paper's input motion (Nateghi & El Shamy 2023, Geosciences 13, 15,
//! doi:10.3390/geosciences13010015, Fig. 7) and the small-amplitude resonance input (its
//! §4.1), in prototype units.
//!
//! a(t) = g·a_peak·A(t)·sin(2π f t), with the envelope A piecewise linear: 0 → 1 over
//! `ramp_up_s`, 1 for `hold_s`, 1 → 0 over `ramp_down_s`, and a = 0 afterwards.
//!
//! Reading of the paper: the amplitude "reaches its maximum at 4.5 s, stays constant for
//! 7.5 s and decreases to zero about 13 s later". We read "13 s later" as the length of the
//! down-ramp (from 12 s to 25 s), not as the time of the end (which would be 12 s + 1 s,
//! an abrupt stop at odds with "ramps down"). Peak and frequency were lost with the figure;
//! defaults 0.2 g and 2 Hz (SPEC §4).
//!
//! Velocity is the exact integral of the piecewise-linear-times-sine acceleration
//! (∫(p + qτ) sin ωτ dτ = −(p + qτ) cos ωτ/ω + q sin ωτ/ω²), from rest. It ends at
//!
//! v(T) = g·a_peak/ω² · [sin ωt₁/t₁ − (sin ωT − sin ωt₂)/(T − t₂)]
//!
//! (t₁, t₂ the envelope's corners), which is zero exactly when 2f·t₁, 2f·t₂, 2f·T are
//! whole numbers, as at the defaults (2 Hz: 18, 48, 100) — no drift at all. For other
//! choices the residual v(T) (at most [1/t₁ + 2/(T − t₂)]/ω of the velocity amplitude,
//! < 3 % at the paper's timing and f ≥ 2 Hz) is removed by the linear velocity baseline
//! v(T)·t/T, i.e. a constant acceleration −v(T)/T during the motion, so the base always
//! comes back to rest. [`RampedSine::raw_end_velocity_m_s`] tells its size.

use std::f64::consts::PI;

use super::{MotionError, G};

/// A sine whose amplitude ramps up, holds, and ramps down (prototype units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampedSine {
    /// Peak acceleration, g (prototype).
    pub peak_accel_g: f64,
    /// Frequency, Hz (prototype).
    pub frequency_hz: f64,
    /// Time for the amplitude to grow from 0 to the peak, s.
    pub ramp_up_s: f64,
    /// Time at the peak amplitude, s.
    pub hold_s: f64,
    /// Time for the amplitude to fall from the peak to 0, s.
    pub ramp_down_s: f64,
}

impl Default for RampedSine {
    /// The paper's input: 0.2 g, 2 Hz, up 4.5 s, hold 7.5 s, down 13 s.
    fn default() -> Self {
        Self::paper()
    }
}

impl RampedSine {
    /// The paper's input: 0.2 g, 2 Hz, up 4.5 s, hold 7.5 s, down 13 s.
    pub fn paper() -> Self {
        Self {
            peak_accel_g: 0.2,
            frequency_hz: 2.0,
            ramp_up_s: 4.5,
            hold_s: 7.5,
            ramp_down_s: 13.0,
        }
    }

    /// The small-amplitude resonance input (paper §4.1): 0.01 g at 3 Hz. The paper gives no
    /// envelope; a constant amplitude for 8 s between 1 s ramps (whole numbers of
    /// half-periods, so drift-free) avoids the start-up transient of an abrupt sine.
    pub fn resonance() -> Self {
        Self {
            peak_accel_g: 0.01,
            frequency_hz: 3.0,
            ramp_up_s: 1.0,
            hold_s: 8.0,
            ramp_down_s: 1.0,
        }
    }

    /// Checks every parameter once; the error names it, its value and the allowed range.
    pub fn validate(&self) -> Result<(), MotionError> {
        let check = super::check_param;
        let p = self;
        check(
            "peak_accel_g",
            p.peak_accel_g,
            p.peak_accel_g > 0.0 && p.peak_accel_g <= 10.0,
            "(0, 10] g",
            "a base shaking amplitude (prototype); beyond 10 g no soil test is meaningful",
        )?;
        check(
            "frequency_hz",
            p.frequency_hz,
            p.frequency_hz > 0.0 && p.frequency_hz <= 100.0,
            "(0, 100] Hz",
            "prototype earthquake frequencies lie well below 100 Hz",
        )?;
        for (name, v) in [
            ("ramp_up_s", p.ramp_up_s),
            ("hold_s", p.hold_s),
            ("ramp_down_s", p.ramp_down_s),
        ] {
            check(
                name,
                v,
                v >= 0.0,
                "[0, ∞) s",
                "a duration cannot be negative",
            )?;
        }
        check(
            "duration_s",
            self.duration_s(),
            self.duration_s() > 0.0,
            "(0, ∞) s",
            "ramp_up_s + hold_s + ramp_down_s must be positive for any shaking",
        )
    }

    /// Total length of the motion, s.
    pub fn duration_s(&self) -> f64 {
        self.ramp_up_s + self.hold_s + self.ramp_down_s
    }

    fn omega(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }

    /// The envelope A(t) ∈ [0, 1].
    pub fn envelope(&self, t_s: f64) -> f64 {
        let t1 = self.ramp_up_s;
        let t2 = t1 + self.hold_s;
        let t3 = self.duration_s();
        if !(0.0..=t3).contains(&t_s) {
            0.0
        } else if t_s < t1 {
            t_s / t1
        } else if t_s <= t2 {
            1.0
        } else {
            (t3 - t_s) / self.ramp_down_s
        }
    }

    /// Velocity from rest without the end correction, m/s.
    fn raw_velocity_m_s(&self, t_s: f64) -> f64 {
        let w = self.omega();
        let t1 = self.ramp_up_s;
        let t2 = t1 + self.hold_s;
        let t3 = self.duration_s();
        let t = t_s.clamp(0.0, t3);
        // Envelope segments as (start, end, p, q) with A = p + q τ.
        let segs = [
            (0.0, t1, 0.0, if t1 > 0.0 { 1.0 / t1 } else { 0.0 }),
            (t1, t2, 1.0, 0.0),
            (
                t2,
                t3,
                if self.ramp_down_s > 0.0 {
                    t3 / self.ramp_down_s
                } else {
                    0.0
                },
                if self.ramp_down_s > 0.0 {
                    -1.0 / self.ramp_down_s
                } else {
                    0.0
                },
            ),
        ];
        let anti =
            |p: f64, q: f64, x: f64| -(p + q * x) * (w * x).cos() / w + q * (w * x).sin() / (w * w);
        let mut v = 0.0;
        for (a, b, p, q) in segs {
            if t <= a || b <= a {
                continue;
            }
            let hi = t.min(b);
            v += anti(p, q, hi) - anti(p, q, a);
        }
        G * self.peak_accel_g * v
    }

    /// v(T) before the end correction, m/s (zero at the defaults; see the module doc).
    pub fn raw_end_velocity_m_s(&self) -> f64 {
        self.raw_velocity_m_s(self.duration_s())
    }

    /// Base acceleration, m/s², at prototype time `t_s` (including the constant correction
    /// −v(T)/T that makes the velocity end at zero).
    pub fn accel_m_s2(&self, t_s: f64) -> f64 {
        let t3 = self.duration_s();
        if !(0.0..=t3).contains(&t_s) {
            return 0.0;
        }
        G * self.peak_accel_g * self.envelope(t_s) * (self.omega() * t_s).sin()
            - self.raw_end_velocity_m_s() / t3
    }

    /// Base velocity, m/s, at prototype time `t_s`: the exact integral of
    /// [`Self::accel_m_s2`] from rest; zero before 0 and after the end.
    pub fn velocity_m_s(&self, t_s: f64) -> f64 {
        let t3 = self.duration_s();
        if !(0.0..t3).contains(&t_s) {
            return 0.0;
        }
        self.raw_velocity_m_s(t_s) - self.raw_end_velocity_m_s() * t_s / t3
    }
}
