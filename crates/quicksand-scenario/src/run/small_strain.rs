//! The small-strain stiffness of a deposit from its τ–γ histories (paper §4.1; the
//! `resonance` scenario): "using the acceleration and shear-strain histories, the
//! low-stress mean shear modulus was found to be about 70 MPa, which corresponds to a mean
//! shear wave velocity of about 187 m/s; the natural frequency of the deposit (the shear
//! wave velocity divided by four times the height of the deposit) was about 8.2 Hz".
//!
//! Per probe, G is minus the least-squares slope of τ_xz against γ over the steady part of
//! the motion (for the ramped sine: from the end of the ramp-up to the start of the
//! ramp-down; for a record: all of it), the means removed — for a linear, lightly damped
//! response that is the secant modulus of the loops. Minus, because the series' stresses
//! are compression-positive (soil mechanics: σ'_zz > 0) while γ is the engineering strain
//! of the layer displacements (tension-positive kinematics), so an elastic layer has
//! τ_xz = −G γ in these two series. G_0 is the mean over the probes,
//! V_s = √(G_0/ρ_sat) with the deposit's saturated density, and f_0 = V_s/(4H) with H the
//! prototype height of the deposit (velocities are the same in model and prototype; H
//! scales by N).
//!
//! These local τ–γ fits did not resolve the skeleton's modulus (README, "Small-strain
//! stiffness"); the run's summary also carries f_0 from the transfer function
//! ([`super::transfer`]) in [`SmallStrain::transfer`].

use serde::Serialize;

/// The modulus found at one probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ProbeModulus {
    /// Prototype depth, m.
    pub depth_m: f64,
    /// Secant shear modulus, MPa.
    pub g_mpa: f64,
    /// Coefficient of determination of the τ–γ fit (1: a straight line).
    pub r2: f64,
    /// Rows in the fitted window.
    pub samples: usize,
}

/// The deposit's small-strain stiffness.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SmallStrain {
    pub probes: Vec<ProbeModulus>,
    /// Mean of the probes' G, MPa.
    pub g0_mpa: f64,
    /// √(G_0/ρ_sat), m/s.
    pub vs_m_s: f64,
    /// V_s/(4H), Hz (prototype).
    pub f0_hz: f64,
    /// Prototype deposit height H, m.
    pub height_m: f64,
    /// Saturated density of the deposit, kg/m³.
    pub density_kg_m3: f64,
    /// Prototype time window of the fit, s.
    pub window_s: [f64; 2],
    /// f_0, V_s and G_0 from the transfer function base → probes
    /// ([`super::transfer`]), which needs no local stress or strain; `None` when the run
    /// has no acceleration series.
    pub transfer: Option<super::transfer::Transfer>,
}

/// Least-squares slope of `y` against `x` with the means removed, and r²; `None` with
/// fewer than 3 points or no variation of `x`.
pub fn slope(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len().min(y.len());
    if n < 3 {
        return None;
    }
    let mx = x[..n].iter().sum::<f64>() / n as f64;
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in x[..n].iter().zip(&y[..n]) {
        let (dx, dy) = (a - mx, b - my);
        sxx += dx * dx;
        sxy += dx * dy;
        syy += dy * dy;
    }
    if !(sxx > 0.0 && sxx.is_finite()) {
        return None;
    }
    let r2 = if syy > 0.0 {
        sxy * sxy / (sxx * syy)
    } else {
        1.0
    };
    Some((sxy / sxx, r2))
}

/// The stiffness from the per-probe histories `probes` — (prototype depth m, τ_xz in kPa,
/// γ in %) on the common prototype times `time_s` — over `window_s`, for a deposit of
/// prototype height `height_m` and saturated density `density_kg_m3`. `None` when no
/// probe has a usable fit (too few rows in the window, or no strain).
pub fn estimate(
    time_s: &[f64],
    probes: &[(f64, &[f64], &[f64])],
    window_s: [f64; 2],
    height_m: f64,
    density_kg_m3: f64,
) -> Option<SmallStrain> {
    let rows: Vec<usize> = (0..time_s.len())
        .filter(|&r| time_s[r] >= window_s[0] && time_s[r] <= window_s[1])
        .collect();
    let fits: Vec<ProbeModulus> = probes
        .iter()
        .filter_map(|&(depth_m, tau_kpa, gamma_pct)| {
            let x: Vec<f64> = rows.iter().map(|&r| gamma_pct[r] / 100.0).collect();
            let y: Vec<f64> = rows.iter().map(|&r| tau_kpa[r] * 1e3).collect();
            let (g, r2) = slope(&x, &y)?;
            Some(ProbeModulus {
                depth_m,
                g_mpa: -g / 1e6,
                r2,
                samples: rows.len(),
            })
        })
        .collect();
    if fits.is_empty() {
        return None;
    }
    let g0_mpa = fits.iter().map(|p| p.g_mpa).sum::<f64>() / fits.len() as f64;
    let vs_m_s = (g0_mpa.max(0.0) * 1e6 / density_kg_m3).sqrt();
    Some(SmallStrain {
        probes: fits,
        g0_mpa,
        vs_m_s,
        f0_hz: vs_m_s / (4.0 * height_m),
        height_m,
        density_kg_m3,
        window_s,
        transfer: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_numbers_are_consistent() {
        // Paper §4.1: G_0 ≈ 70 MPa, saturated density 1967.4 kg/m³ (§4), H = 5.7 m
        // prototype → V_s = √(G/ρ) = 188.6 m/s (paper "about 187") and f_0 = V_s/4H =
        // 8.27 Hz (paper "approximately 8.2"). A straight τ = −G γ line over one cycle.
        let t: Vec<f64> = (0..200).map(|k| k as f64 * 0.005).collect();
        let gamma: Vec<f64> = t.iter().map(|t| 1e-3 * (6.0 * t).sin()).collect();
        let tau: Vec<f64> = gamma.iter().map(|g| -70e6 * g / 100.0 / 1e3).collect();
        let s = estimate(&t, &[(0.6, &tau, &gamma)], [0.0, 1.0], 5.7, 1967.4).unwrap();
        assert!((s.g0_mpa - 70.0).abs() < 1e-9, "{}", s.g0_mpa);
        assert!((s.vs_m_s - 187.0).abs() < 0.01 * 187.0, "{}", s.vs_m_s);
        assert!((s.f0_hz - 8.2).abs() < 0.01 * 8.2, "{}", s.f0_hz);
        assert!((s.probes[0].r2 - 1.0).abs() < 1e-12);
    }

    #[test]
    fn damped_loops_give_the_secant_modulus() {
        // −τ = G γ + η γ̇ (compression-positive τ): an ellipse whose axis slope is G; the η term is in quadrature
        // with γ and drops out of the fit over whole cycles (two cycles, 400 rows: the
        // leftover of a partial sum of sin·cos is below 1e-3 relative).
        let w = 2.0 * std::f64::consts::PI * 3.0;
        let t: Vec<f64> = (0..400).map(|k| k as f64 * 2.0 / 3.0 / 400.0).collect();
        let gamma: Vec<f64> = t.iter().map(|t| 2e-3 * (w * t).sin()).collect();
        let tau: Vec<f64> = t
            .iter()
            .map(|t| -(50e6 * 2e-5 * (w * t).sin() + 5e6 * 2e-5 * (w * t).cos()) / 1e3)
            .collect();
        let s = estimate(&t, &[(1.0, &tau, &gamma)], [0.0, 1.0], 3.0, 2000.0).unwrap();
        assert!((s.g0_mpa - 50.0).abs() < 1e-3 * 50.0, "{}", s.g0_mpa);
        assert!(s.probes[0].r2 < 1.0);
    }

    #[test]
    fn no_strain_no_estimate() {
        let t = [0.0, 1.0, 2.0, 3.0];
        let z = [0.0; 4];
        assert!(estimate(&t, &[(1.0, &z, &z)], [0.0, 3.0], 3.0, 2000.0).is_none());
        assert!(estimate(&t, &[(1.0, &z, &z)], [5.0, 6.0], 3.0, 2000.0).is_none());
    }
}
