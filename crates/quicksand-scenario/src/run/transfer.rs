//! The deposit's natural frequency from its transfer function (paper §4.1; issue 5), which
//! needs no local stress or strain.
//!
//! For a uniform visco-elastic layer of height H on a rigid base, the ratio of the
//! horizontal acceleration at depth z below the surface to the base's is
//! H(f) = cos(k* z)/cos(k* H), k* = 2πf/V_s*, V_s* = V_s √(1 + 2iξ) (Kramer 1996,
//! *Geotechnical Earthquake Engineering*, §7.2.1). Its first peak is where cos(k* H) is
//! smallest, f_0 = V_s/(4H) (times 1 + O(ξ²)), at every depth z < H: each probe gives f_0,
//! and V_s = 4 H f_0, G_0 = ρ_sat V_s².
//!
//! Per probe: the DFT amplitudes of the probe's grain acceleration and of the base
//! acceleration (both with the means removed and a Tukey taper, on a linear frequency grid
//! four times finer than 1/T), each smoothed with the Konno–Ohmachi window (Konno &
//! Ohmachi 1998, BSSA 88(1):228–241, doi:10.1785/BSSA0880010228; b = 40), and their
//! ratio. Frequencies where the smoothed base amplitude is below [`COVERED_FRACTION`] of
//! its maximum carry no input: the ratio there is noise over noise and is not searched.
//! f_0 is the lowest local maximum of the ratio that reaches half the ratio's maximum and
//! whose half-power points (ratio below peak/√2) both lie in the covered band, reached
//! without passing a higher value (so a wiggle on the flank of the peak is skipped),
//! refined by a parabola through the three grid points around it; a probe with no such
//! peak is *not resolved* (a narrow-band input such as a 3 Hz sine, or f_0 outside the
//! input's band).
//!
//! The deposit's f_0 is the mean over the resolved probes in its upper half (z ≤ H/2;
//! all resolved probes when none is there): with damping the peak of
//! |cos(k* z)/cos(k* H)| lies at V_s/(4H) only near the surface; deeper, the numerator,
//! zero at f_0 H/z, pulls it down — by 0.1 / 0.4 % at z/H = 0.2 but 0.8 / 2.6 % at
//! z/H = 0.8 for ξ = 0.05 / 0.1, and more once smoothed (tests/transfer_f0.rs).

use std::f64::consts::{PI, SQRT_2};

use serde::Serialize;

use crate::output::series::{names, Series};

/// Konno–Ohmachi bandwidth coefficient b (their paper uses 20; 40 is the narrower common
/// choice, and keeps the window's half width at half weight at 5.9 % of f).
pub const KO_BANDWIDTH: f64 = 40.0;
/// Fraction of the smoothed base amplitude's maximum below which a frequency counts as
/// carrying no input.
pub const COVERED_FRACTION: f64 = 0.05;
/// Tukey taper: this fraction of the record is tapered (half at each end).
pub const TAPER_FRACTION: f64 = 0.1;
/// Grid points per 1/T (zero padding): the peak is then found to a fraction of 1/T.
pub const GRID_PER_RESOLUTION: f64 = 4.0;
/// Lowest frequency searched, in multiples of 1/T (fewer cycles give no spectrum).
pub const LOWEST_CYCLES: f64 = 4.0;
/// Highest frequency searched, Hz (prototype earthquakes carry little above it), and at
/// most this fraction of the Nyquist frequency.
pub const HIGHEST_HZ: f64 = 50.0;
/// See [`HIGHEST_HZ`].
pub const NYQUIST_FRACTION: f64 = 0.8;

/// The first resonance found at one probe.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProbeResonance {
    /// Prototype depth, m.
    pub depth_m: f64,
    /// First peak of the smoothed spectral ratio, Hz (prototype); `None`: not resolved.
    pub f0_hz: Option<f64>,
    /// The smoothed ratio at that peak (the amplification).
    pub peak_ratio: Option<f64>,
    /// Half-power points around the peak, Hz (widened by the smoothing).
    pub half_power_hz: Option<[f64; 2]>,
    /// Why the peak is not resolved, when it is not.
    pub not_resolved: Option<String>,
}

/// The deposit's f_0, V_s and G_0 from the transfer function.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Transfer {
    pub probes: Vec<ProbeResonance>,
    /// Mean of the resolved probes' f_0 in the upper half of the deposit (module doc), Hz;
    /// `None` when none is resolved.
    pub f0_hz: Option<f64>,
    /// The probes averaged into `f0_hz`, m.
    pub f0_from_depths_m: Vec<f64>,
    /// 4 H f_0, m/s.
    pub vs_m_s: Option<f64>,
    /// ρ_sat V_s², MPa.
    pub g0_mpa: Option<f64>,
    /// Prototype deposit height H, m.
    pub height_m: f64,
    /// Saturated density of the deposit, kg/m³.
    pub density_kg_m3: f64,
    /// Frequencies searched, Hz.
    pub band_hz: [f64; 2],
    /// Where the base motion carries input (smoothed amplitude ≥ [`COVERED_FRACTION`] of
    /// its maximum): lowest and highest covered frequency, Hz.
    pub input_band_hz: Option<[f64; 2]>,
    /// The smoothing applied, in words.
    pub smoothing: String,
}

/// The Konno–Ohmachi weight of frequency `f` for centre `fc`:
/// [sin(b log₁₀(f/fc)) / (b log₁₀(f/fc))]⁴, 1 at f = fc, 0 for f ≤ 0.
pub fn konno_ohmachi_weight(f: f64, fc: f64, b: f64) -> f64 {
    if f <= 0.0 || fc <= 0.0 {
        return 0.0;
    }
    let x = b * (f / fc).log10();
    if x.abs() < 1e-9 {
        1.0
    } else {
        (x.sin() / x).powi(4)
    }
}

/// `amp` on the grid `freqs` smoothed with the Konno–Ohmachi window of bandwidth `b`
/// (weighted mean over the whole grid; O(M²)).
pub fn konno_ohmachi(freqs: &[f64], amp: &[f64], b: f64) -> Vec<f64> {
    freqs
        .iter()
        .map(|&fc| {
            let (mut s, mut w) = (0.0, 0.0);
            for (&f, &a) in freqs.iter().zip(amp) {
                let k = konno_ohmachi_weight(f, fc, b);
                s += k * a;
                w += k;
            }
            if w > 0.0 {
                s / w
            } else {
                0.0
            }
        })
        .collect()
}

/// Tukey window of `n` points tapering `fraction` of them (half at each end).
pub fn tukey(n: usize, fraction: f64) -> Vec<f64> {
    let m = ((fraction * n as f64) / 2.0).floor() as usize;
    (0..n)
        .map(|i| {
            let k = i.min(n - 1 - i);
            if m == 0 || k >= m {
                1.0
            } else {
                0.5 * (1.0 - (PI * k as f64 / m as f64).cos())
            }
        })
        .collect()
}

/// |Σ_n x_n e^{−2πi f t_n}|·Δt at each of `freqs` (a plain DFT at the sample times, so a
/// frequency grid finer than 1/T and uneven rows need nothing special).
pub fn dft_amplitude(time_s: &[f64], x: &[f64], freqs: &[f64]) -> Vec<f64> {
    let n = time_s.len().min(x.len());
    let dt = if n > 1 {
        (time_s[n - 1] - time_s[0]) / (n - 1) as f64
    } else {
        1.0
    };
    freqs
        .iter()
        .map(|&f| {
            let w = 2.0 * PI * f;
            let (mut re, mut im) = (0.0, 0.0);
            for k in 0..n {
                let (s, c) = (w * (time_s[k] - time_s[0])).sin_cos();
                re += x[k] * c;
                im -= x[k] * s;
            }
            re.hypot(im) * dt
        })
        .collect()
}

/// `x` with its mean removed and the Tukey taper applied.
fn prepared(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n.max(1) as f64;
    tukey(n, TAPER_FRACTION)
        .iter()
        .zip(x)
        .map(|(w, v)| w * (v - mean))
        .collect()
}

/// The frequency grid searched for a record of `time_s`: from [`LOWEST_CYCLES`]/T to
/// min([`HIGHEST_HZ`], [`NYQUIST_FRACTION`] of Nyquist), spacing 1/(4T).
pub fn grid(time_s: &[f64]) -> Vec<f64> {
    let n = time_s.len();
    if n < 8 {
        return Vec::new();
    }
    let t = time_s[n - 1] - time_s[0];
    if !(t > 0.0 && t.is_finite()) {
        return Vec::new();
    }
    let dt = t / (n - 1) as f64;
    let hi = HIGHEST_HZ.min(NYQUIST_FRACTION * 0.5 / dt);
    let lo = LOWEST_CYCLES / t;
    let df = 1.0 / (GRID_PER_RESOLUTION * t);
    let m = ((hi - lo) / df).floor() as usize;
    (0..=m).map(|k| lo + k as f64 * df).collect()
}

/// The first resonance of the smoothed `ratio` on `freqs`, searched where `covered`
/// (module doc): (f_0, ratio at the peak, half-power points), or why there is none.
pub fn first_peak(
    freqs: &[f64],
    ratio: &[f64],
    covered: &[bool],
) -> Result<(f64, f64, [f64; 2]), String> {
    let m = freqs.len();
    let top = (0..m)
        .filter(|&i| covered[i])
        .map(|i| ratio[i])
        .fold(f64::NEG_INFINITY, f64::max);
    if !(top.is_finite() && top > 0.0) {
        return Err("the base motion carries no input in the band searched".into());
    }
    let mut reason = String::from("the ratio has no peak inside the input's band");
    for i in 1..m.saturating_sub(1) {
        let local = covered[i] && ratio[i] >= ratio[i - 1] && ratio[i] > ratio[i + 1];
        if !local || ratio[i] < 0.5 * top {
            continue;
        }
        // Half-power points, reached without leaving the input's band or passing a higher
        // value (a wiggle on the flank of a higher peak is no resonance).
        let half = ratio[i] / SQRT_2;
        let ok = |j: &usize| covered[*j] && ratio[*j] <= ratio[i];
        let lo = (0..i).rev().take_while(ok).find(|&j| ratio[j] < half);
        let hi = (i + 1..m).take_while(ok).find(|&j| ratio[j] < half);
        let (Some(lo), Some(hi)) = (lo, hi) else {
            reason = format!(
                "no peak with both half-power points inside the input's band (the last \
                 candidate near {:.2} Hz; an input without energy around f_0)",
                freqs[i]
            );
            continue;
        };
        // Vertex of the parabola through the three points (even grid).
        let (a, b, c) = (ratio[i - 1], ratio[i], ratio[i + 1]);
        let den = a - 2.0 * b + c;
        let shift = if den < 0.0 {
            (0.5 * (a - c) / den).clamp(-0.5, 0.5)
        } else {
            0.0
        };
        let df = freqs[i + 1] - freqs[i];
        return Ok((freqs[i] + shift * df, b, [freqs[lo], freqs[hi]]));
    }
    Err(reason)
}

/// f_0, V_s and G_0 from the base acceleration `base` and the probes' grain accelerations
/// `probes` — (prototype depth m, series), all on the prototype times `time_s`, in any one
/// unit — for a deposit of prototype height `height_m` and saturated density
/// `density_kg_m3`. `None` with fewer than 8 rows.
pub fn estimate(
    time_s: &[f64],
    base: &[f64],
    probes: &[(f64, &[f64])],
    height_m: f64,
    density_kg_m3: f64,
) -> Option<Transfer> {
    let n = time_s.len().min(base.len());
    let freqs = grid(&time_s[..n]);
    if freqs.len() < 3 {
        return None;
    }
    let smooth = |x: &[f64]| {
        konno_ohmachi(
            &freqs,
            &dft_amplitude(&time_s[..n], &prepared(&x[..n]), &freqs),
            KO_BANDWIDTH,
        )
    };
    let b = smooth(base);
    let bmax = b.iter().cloned().fold(0.0, f64::max);
    let covered: Vec<bool> = b
        .iter()
        .map(|&v| bmax > 0.0 && v >= COVERED_FRACTION * bmax)
        .collect();
    let input_band_hz = {
        let mut c = freqs
            .iter()
            .zip(&covered)
            .filter(|(_, &c)| c)
            .map(|(f, _)| *f);
        c.next().map(|lo| [lo, c.next_back().unwrap_or(lo)])
    };
    let results: Vec<ProbeResonance> = probes
        .iter()
        .map(|&(depth_m, x)| {
            let found = if x.len() < n || x[..n].iter().any(|v| !v.is_finite()) {
                Err("the probe's series is short or not finite".to_string())
            } else {
                let p = smooth(x);
                let ratio: Vec<f64> = p
                    .iter()
                    .zip(&b)
                    .map(|(p, b)| if *b > 0.0 { p / b } else { 0.0 })
                    .collect();
                first_peak(&freqs, &ratio, &covered)
            };
            match found {
                Ok((f0, peak, half)) => ProbeResonance {
                    depth_m,
                    f0_hz: Some(f0),
                    peak_ratio: Some(peak),
                    half_power_hz: Some(half),
                    not_resolved: None,
                },
                Err(why) => ProbeResonance {
                    depth_m,
                    f0_hz: None,
                    peak_ratio: None,
                    half_power_hz: None,
                    not_resolved: Some(why),
                },
            }
        })
        .collect();
    let resolved = results.iter().filter(|p| p.f0_hz.is_some());
    let mut used: Vec<&ProbeResonance> = resolved
        .clone()
        .filter(|p| p.depth_m <= 0.5 * height_m)
        .collect();
    if used.is_empty() {
        used = resolved.collect();
    }
    let f0_hz = (!used.is_empty())
        .then(|| used.iter().filter_map(|p| p.f0_hz).sum::<f64>() / used.len() as f64);
    let f0_from_depths_m = used.iter().map(|p| p.depth_m).collect();
    let vs_m_s = f0_hz.map(|f| 4.0 * height_m * f);
    Some(Transfer {
        probes: results,
        f0_hz,
        f0_from_depths_m,
        vs_m_s,
        g0_mpa: vs_m_s.map(|v| density_kg_m3 * v * v / 1e6),
        height_m,
        density_kg_m3,
        band_hz: [freqs[0], freqs[freqs.len() - 1]],
        input_band_hz,
        smoothing: format!(
            "Konno-Ohmachi b = {KO_BANDWIDTH} on DFT amplitudes (Tukey taper {TAPER_FRACTION})"
        ),
    })
}

/// [`estimate`] from a run's `motion.csv` and `acceleration.csv` ([`Series`]). The base
/// acceleration is taken as the difference of the base velocity over each sample interval,
/// as the probes' grain accelerations are (Δv/Δt of the grains between samples): both then
/// carry the same box average and half-sample delay, which cancel in the ratio. `None`
/// without the columns or with fewer than 8 rows.
pub fn from_series(
    motion: &Series,
    accel: &Series,
    height_m: f64,
    density_kg_m3: f64,
) -> Option<Transfer> {
    let v = motion.column(names::VELOCITY_M_S)?;
    let rows = motion.time_s.len().min(accel.time_s.len());
    let t = &motion.time_s[..rows];
    let base: Vec<f64> = (0..rows)
        .map(|k| {
            if k == 0 {
                0.0
            } else {
                (v[k] - v[k - 1]) / (t[k] - t[k - 1]) / quicksand_dem::G0
            }
        })
        .collect();
    let probes: Vec<(f64, &[f64])> = accel
        .probe_columns(names::ACCEL)
        .into_iter()
        .map(|(d, i)| (d, &accel.values[i][..rows]))
        .collect();
    estimate(t, &base, &probes, height_m, density_kg_m3)
}
