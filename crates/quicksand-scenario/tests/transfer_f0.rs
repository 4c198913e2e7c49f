//! Invariant: the transfer-function estimate of f_0 (`run::transfer`) returns the f_0 of
//! an analytic damped layer on a rigid base, at every probe depth, from a broadband input
//! passed through that layer; and it reports *not resolved*, never a number, when the
//! input carries no energy around f_0 (a 3 Hz sine, as the paper's §4.1 input, or noise
//! band-limited below f_0).

use std::f64::consts::PI;

use quicksand_scenario::run::transfer::{
    estimate, first_peak, konno_ohmachi, konno_ohmachi_weight, KO_BANDWIDTH,
};

#[derive(Clone, Copy, Debug)]
struct C(f64, f64);

impl C {
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C(
            (self.0 * o.0 + self.1 * o.1) / d,
            (self.1 * o.0 - self.0 * o.1) / d,
        )
    }
    fn sqrt(self) -> C {
        let r = self.0.hypot(self.1).sqrt();
        let a = 0.5 * self.1.atan2(self.0);
        C(r * a.cos(), r * a.sin())
    }
    fn cos(self) -> C {
        C(self.0.cos() * self.1.cosh(), -self.0.sin() * self.1.sinh())
    }
}

/// Transfer function base → depth `z` of a uniform layer (height `h`, shear-wave velocity
/// `vs`, damping ratio `xi`) on a rigid base: cos(k* z)/cos(k* h), k* = ω/(V_s √(1 + 2iξ))
/// (Kramer 1996, §7.2.1).
fn layer(f: f64, z: f64, h: f64, vs: f64, xi: f64) -> C {
    let vstar = C(1.0, 2.0 * xi).sqrt();
    let k = C(2.0 * PI * f / vs, 0.0).div(vstar);
    k.mul(C(z, 0.0)).cos().div(k.mul(C(h, 0.0)).cos())
}

/// Deterministic white noise in [−1, 1] (SplitMix64).
fn noise(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = s;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        })
        .collect()
}

/// `x` (sample interval `dt`) filtered in the frequency domain by `tf` (plain DFT, the
/// Hermitian half mirrored so that the result is real; circular, so the inputs below end
/// in a quiet tail long enough for the response to decay).
fn filtered(x: &[f64], dt: f64, tf: impl Fn(f64) -> C) -> Vec<f64> {
    let n = x.len();
    let spec: Vec<C> = (0..=n / 2)
        .map(|k| {
            let (mut re, mut im) = (0.0, 0.0);
            for (j, v) in x.iter().enumerate() {
                let (s, c) = (2.0 * PI * (k * j % n) as f64 / n as f64).sin_cos();
                re += v * c;
                im -= v * s;
            }
            let h = if k == 0 {
                C(1.0, 0.0)
            } else {
                tf(k as f64 / (n as f64 * dt))
            };
            C(re, im).mul(h)
        })
        .collect();
    (0..n)
        .map(|j| {
            let mut y = spec[0].0;
            for (k, c) in spec.iter().enumerate().skip(1) {
                let (s, co) = (2.0 * PI * (k * j % n) as f64 / n as f64).sin_cos();
                let w = if 2 * k == n { 1.0 } else { 2.0 };
                y += w * (c.0 * co - c.1 * s);
            }
            y / n as f64
        })
        .collect()
}

const H: f64 = 3.0;
const VS: f64 = 120.0;
const DT: f64 = 0.005;
const N: usize = 1600;

fn f0() -> f64 {
    VS / (4.0 * H)
}

/// Broadband base motion: white noise for 6 s of the 8 s record, then quiet.
fn broadband(seed: u64) -> Vec<f64> {
    let mut x = noise(N, seed);
    x[(6.0 / DT) as usize..].iter_mut().for_each(|v| *v = 0.0);
    x
}

fn times() -> Vec<f64> {
    (0..N).map(|k| k as f64 * DT).collect()
}

#[test]
fn konno_ohmachi_window() {
    // W = 1 at the centre; half weight where b·log10(f/fc) = ±1.00191 ((sin x/x)^4 = 1/2,
    // solved by bisection), i.e. ±5.9 % of f at b = 40; a constant is unchanged by the
    // weighted mean.
    assert_eq!(konno_ohmachi_weight(10.0, 10.0, KO_BANDWIDTH), 1.0);
    let f_half = 10.0 * 10f64.powf(1.00191 / KO_BANDWIDTH);
    let w = konno_ohmachi_weight(f_half, 10.0, KO_BANDWIDTH);
    assert!((w - 0.5).abs() < 1e-4, "{w}");
    assert!((f_half / 10.0 - 1.0594).abs() < 1e-4);
    let f: Vec<f64> = (1..200).map(|k| k as f64 * 0.1).collect();
    let s = konno_ohmachi(&f, &vec![3.0; f.len()], KO_BANDWIDTH);
    assert!(s.iter().all(|v| (v - 3.0).abs() < 1e-12));
}

#[test]
fn damped_layer_gives_its_f0_at_every_depth() {
    // Tolerances. The estimator's own errors are small: the grid (1/(4T) = 0.031 Hz, and a
    // parabola through the peak) < 0.1 %. The physics is not: the peak of
    // |cos(k* z)/cos(k* H)| lies at f_0 (1 + O(ξ²)) only near the surface; deeper, the
    // numerator (zero at f_0 H/z) pulls it down: by 0.1 / 0.4 % at z/H = 0.2 and by
    // 0.8 / 2.6 % at z/H = 0.8, for ξ = 0.05 / 0.1 (the maximum of the analytic |H| found
    // on a fine grid). The smoothing adds to both: the smoothed ratio is a weighted mean of
    // |H| with weights W·|X| (a random input's |X| fluctuates ~30 % between the ~15
    // independent bins inside the window), and a peak asymmetric in log f moves within the
    // window's half width at half weight, 5.9 % of f at b = 40. Over 18 random inputs
    // (ξ = 0.02–0.1) a prototype of this estimator erred by at most 1.3 % for z ≤ H/2 and
    // 5.4 % at z = 0.8 H. Hence 2 % for the probes in the upper half (and for the
    // deposit's f_0, which is their mean) and 7 % for the deep one (a peak, resolved,
    // below f_0).
    let t = times();
    for (xi, seed) in [(0.02, 1), (0.05, 2), (0.10, 3)] {
        let base = broadband(seed);
        let depths = [0.6, 1.5, 2.4];
        let outs: Vec<Vec<f64>> = depths
            .iter()
            .map(|&z| filtered(&base, DT, |f| layer(f, z, H, VS, xi)))
            .collect();
        let probes: Vec<(f64, &[f64])> = depths
            .iter()
            .zip(&outs)
            .map(|(&z, o)| (z, o.as_slice()))
            .collect();
        let tr = estimate(&t, &base, &probes, H, 2000.0).unwrap();
        for p in &tr.probes {
            let f = p
                .f0_hz
                .unwrap_or_else(|| panic!("ξ {xi}, z {}: {:?}", p.depth_m, p));
            let tol = if p.depth_m <= 0.5 * H { 0.02 } else { 0.07 };
            assert!(
                (f / f0() - 1.0).abs() < tol,
                "ξ {xi}, z {}: f_0 {f} vs {}",
                p.depth_m,
                f0()
            );
        }
        assert_eq!(tr.f0_from_depths_m, vec![0.6, 1.5]);
        let f = tr.f0_hz.unwrap();
        assert!((f / f0() - 1.0).abs() < 0.02, "ξ {xi}: mean {f}");
        // V_s = 4 H f_0 and G_0 = ρ V_s² follow.
        let vs = tr.vs_m_s.unwrap();
        assert!((vs - 4.0 * H * f).abs() < 1e-9);
        assert!((tr.g0_mpa.unwrap() - 2000.0 * vs * vs / 1e6).abs() < 1e-9);
        assert!((vs / VS - 1.0).abs() < 0.02);
    }
}

#[test]
fn no_input_near_f0_is_not_resolved() {
    // The paper's §4.1 input, a 3 Hz sine (ramped in and out), through a layer with
    // f_0 = 10 Hz: the input's band is 3 Hz ± the smoothing, the ratio rises towards
    // f_0 across it without a peak.
    let t = times();
    let sine: Vec<f64> = t
        .iter()
        .map(|&t| {
            let env = (t / 1.0).min(1.0).min(((6.0 - t) / 1.0).max(0.0));
            env * (2.0 * PI * 3.0 * t).sin()
        })
        .collect();
    // Noise low-passed to below 5 Hz (a moving average of 40 samples has its first zero at
    // 5 Hz and side lobes below 22 % there: `filtered` applies an ideal cut instead).
    let low = filtered(&broadband(7), DT, |f| {
        if f < 5.0 {
            C(1.0, 0.0)
        } else {
            C(0.0, 0.0)
        }
    });
    for (name, base) in [("3 Hz sine", sine), ("noise below 5 Hz", low)] {
        let out = filtered(&base, DT, |f| layer(f, 0.6, H, VS, 0.05));
        let tr = estimate(&t, &base, &[(0.6, &out)], H, 2000.0).unwrap();
        let p = &tr.probes[0];
        assert!(p.f0_hz.is_none(), "{name}: {p:?}");
        assert!(p.not_resolved.is_some());
        assert!(tr.f0_hz.is_none() && tr.g0_mpa.is_none(), "{name}");
        let band = tr.input_band_hz.unwrap();
        assert!(band[1] < f0(), "{name}: input band {band:?}");
    }
}

#[test]
fn peak_at_the_edge_of_the_input_is_refused() {
    // A ratio still rising where the input ends has no half-power point above the peak.
    let f: Vec<f64> = (0..200).map(|k| 1.0 + 0.1 * k as f64).collect();
    let ratio: Vec<f64> = f
        .iter()
        .map(|f| {
            let r = f / 12.0;
            1.0 / ((1.0 - r * r).powi(2) + (0.1 * r).powi(2)).sqrt()
        })
        .collect();
    let covered: Vec<bool> = f.iter().map(|&f| f < 10.0).collect();
    assert!(first_peak(&f, &ratio, &covered).is_err());
    // The same ratio with the whole band covered: a peak at 12 Hz.
    let (f0, _, half) = first_peak(&f, &ratio, &vec![true; f.len()]).unwrap();
    assert!((f0 - 12.0).abs() < 0.1, "{f0}");
    assert!(half[0] < 12.0 && half[1] > 12.0);
}
