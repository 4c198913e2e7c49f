//! Invariant: the multisine base motion has the requested peak, its velocity is the exact
//! integral of its acceleration and is at rest at both ends, its spectrum is flat inside
//! its band and small outside it, it is the same on every construction, and bad
//! parameters are refused with the parameter named.

use std::f64::consts::PI;

use quicksand_scenario::motion::{MotionError, Multisine, G};

fn demo() -> Multisine {
    Multisine::new(0.05, [3.0, 30.0], 0.25, 2.25, 0.25).unwrap()
}

#[test]
fn peak_and_rest_at_both_ends() {
    let m = demo();
    assert_eq!(m.lines(), 75); // (30 − 3) × 2.75 s, floored, + 1
                               // The peak was set on a scan at 20 points per period of 30 Hz; a finer scan may find
                               // a little more (a sine sampled 20 times per period misses its crest by at most
                               // 1 − cos(π/20) = 1.2 %).
    let t = m.duration_s();
    let top = (0..=200_000)
        .map(|i| m.accel_m_s2(i as f64 * t / 200_000.0).abs())
        .fold(0.0, f64::max);
    assert!(
        (0.05 * G * (1.0 - 1e-12)..=0.05 * G * 1.013).contains(&top),
        "{top}"
    );
    assert_eq!(m.velocity_m_s(0.0), 0.0);
    assert!(m.velocity_m_s(t).abs() < 1e-15);
    assert_eq!(m.velocity_m_s(t + 1.0), 0.0);
    assert_eq!(m.accel_m_s2(-1.0), 0.0);
    assert_eq!(m, demo());
}

#[test]
fn velocity_is_the_integral_of_the_acceleration() {
    // Simpson with h = 10 µs: error ~ h⁴ ω⁴ ≈ 1e-11 of the amplitude at 30 Hz; the
    // envelope's corners have continuous first derivatives, so a 1e-6 m/s tolerance
    // (the velocity is ~1e-3 m/s) is generous.
    let m = demo();
    let (t_end, n) = (m.duration_s(), 275_000usize);
    let h = t_end / n as f64;
    let mut v = 0.0;
    let mut worst: f64 = 0.0;
    for k in (0..n).step_by(2) {
        let t0 = k as f64 * h;
        v += h / 3.0 * (m.accel_m_s2(t0) + 4.0 * m.accel_m_s2(t0 + h) + m.accel_m_s2(t0 + 2.0 * h));
        worst = worst.max((v - m.velocity_m_s(t0 + 2.0 * h)).abs());
    }
    assert!(worst < 1e-6, "{worst}");
}

#[test]
fn spectrum_is_flat_in_the_band() {
    // DFT amplitude of the acceleration (1 ms samples, the whole motion): inside 5–25 Hz
    // the amplitude at each line stays within a factor 2 of the mean (the taper and the
    // neighbouring lines' leakage make it uneven); at 40 Hz and 1 Hz, away from the band
    // by more than the taper's leakage, it is below 5 % of the in-band mean.
    let m = demo();
    let dt = 1e-3;
    let n = (m.duration_s() / dt) as usize;
    let a: Vec<f64> = (0..n).map(|k| m.accel_m_s2(k as f64 * dt)).collect();
    let amp = |f: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for (k, v) in a.iter().enumerate() {
            let (s, c) = (2.0 * PI * f * k as f64 * dt).sin_cos();
            re += v * c;
            im -= v * s;
        }
        re.hypot(im) * dt
    };
    let lines: Vec<f64> = (0..m.lines())
        .map(|k| 3.0 + k as f64 / m.duration_s())
        .filter(|f| (5.0..=25.0).contains(f))
        .collect();
    let inside: Vec<f64> = lines.iter().map(|&f| amp(f)).collect();
    let mean = inside.iter().sum::<f64>() / inside.len() as f64;
    for (f, a) in lines.iter().zip(&inside) {
        assert!(*a > 0.5 * mean && *a < 2.0 * mean, "{f} Hz: {a} vs {mean}");
    }
    for f in [1.0, 40.0] {
        assert!(amp(f) < 0.05 * mean, "{f} Hz: {} vs {mean}", amp(f));
    }
}

#[test]
fn bad_parameters_are_refused() {
    let bad = [
        Multisine::new(0.0, [3.0, 30.0], 0.25, 2.0, 0.25),
        Multisine::new(0.05, [30.0, 3.0], 0.25, 2.0, 0.25),
        Multisine::new(0.05, [0.0, 30.0], 0.25, 2.0, 0.25),
        Multisine::new(0.05, [3.0, 300.0], 0.25, 2.0, 0.25),
        Multisine::new(0.05, [3.0, 30.0], 0.0, 2.0, 0.25),
        Multisine::new(0.05, [3.0, 30.0], 0.25, -1.0, 0.25),
        Multisine::new(0.05, [3.0, 30.0], 0.25, f64::NAN, 0.25),
        Multisine::new(0.05, [0.001, 100.0], 0.25, 1000.0, 0.25),
    ];
    for r in bad {
        assert!(matches!(r, Err(MotionError::Parameter { .. })), "{r:?}");
    }
}
