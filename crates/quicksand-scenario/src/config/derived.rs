//! Quantities derived from a configuration, and the physically derived checks of SPEC
//! §6.2 and §9 (τ margin, lattice Mach number, δt_DEM against the critical step, grain
//! resolution, bubble size against the box, fluid compressibility against the skeleton).

use serde::Serialize;

use quicksand_lbm::multiphase::coexistence::mechanical_stability;
use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::units::{Units, UnitsParams};

use super::builtin::{ELCENTRO_AT2, ELCENTRO_NAME};
use super::{invalid, Config, ConfigError};
use crate::motion::{
    parse_peer, read_peer, BaseMotion, GroundMotion, MotionSource, Multisine, RampedSine,
};

/// Mach number of the base motion above which a run is refused (SPEC §9 aims < 0.05).
pub const MACH_ERROR: f64 = 0.1;
/// Mach number above which a warning is given.
pub const MACH_WARN: f64 = 0.05;

/// Smallest bubble diameter (lattice nodes) the paper found stable at its resolution
/// (SPEC §4, §9); smaller ones get a warning.
pub const PAPER_BUBBLE_MIN_NODES: f64 = 60.0;
/// Nodes a bubble needs beyond its diameter: its diffuse interface, about two nodes each
/// side (the set-up's tanh profile has width 2.5).
pub const BUBBLE_INTERFACE_NODES: f64 = 4.0;
/// Porosity assumed to estimate the deposit's height before pluviating it (the paper's).
pub const POROSITY_ESTIMATE: f64 = 0.41;

/// The deposit's height before pluviation: the grains' volume (diameters uniform in
/// [d_min, d_max], so E[d³] = (d_max⁴ − d_min⁴) / (4 (d_max − d_min))) over the box's
/// floor and the solid fraction 1 − n.
pub fn deposit_height_estimate_m(cfg: &Config) -> f64 {
    let g = &cfg.grains;
    let (a, b) = (g.d_min_m, g.d_max_m);
    let d3 = if b > a {
        (b.powi(4) - a.powi(4)) / (4.0 * (b - a))
    } else {
        a.powi(3)
    };
    let [nx, ny, _] = cfg.domain.nodes;
    let floor = nx as f64 * ny as f64 * cfg.domain.dx_m.powi(2);
    g.count as f64 * std::f64::consts::PI / 6.0 * d3 / ((1.0 - POROSITY_ESTIMATE) * floor)
}

/// What `show NAME --json` reports under `derived`.
#[derive(Debug, Clone, Serialize)]
pub struct Derived {
    pub lattice: [usize; 3],
    pub dx_m: f64,
    pub dt_lbm_s: f64,
    pub dt_dem_s: f64,
    pub dem_substeps: usize,
    pub dem_critical_step_s: f64,
    pub tau: f64,
    pub g_level: f64,
    pub nodes_per_diameter: f64,
    pub grain_count: usize,
    pub lattice_mach_max: f64,
    pub base_velocity_max_m_s: f64,
    /// Liquid and vapour coexistence densities (mean field), lattice units.
    pub rho_liquid_lattice: f64,
    pub rho_vapor_lattice: f64,
    /// K_f = ρ_l (dp/dρ)|ρ_l × pressure scale (SPEC §9).
    pub fluid_bulk_modulus_pa: f64,
    /// A skeleton bulk modulus estimate from the contact stiffness, K_n / d_mean.
    pub skeleton_modulus_estimate_pa: f64,
    /// Skempton's B = 1/(1 + n K_skeleton/K_f) with n = 0.41 and the estimate above.
    pub skempton_b_estimate: f64,
    /// Shaking duration simulated, prototype s, and the LBM steps it takes.
    pub duration_s_prototype: f64,
    pub lbm_steps: u64,
    pub pressure_scale_pa: f64,
    pub warnings: Vec<String>,
}

/// The potential named by the configuration.
pub fn potential(cfg: &Config) -> Potential {
    let m = &cfg.multiphase;
    match m.potential.as_str() {
        "vdw" => Potential::van_der_waals(m.t_over_tc),
        "cs" => Potential::carnahan_starling(m.t_over_tc),
        "pr" => Potential::peng_robinson(m.t_over_tc),
        _ => Potential::exponential(),
    }
}

/// The base motion named by the configuration (model units).
pub fn base_motion(cfg: &Config) -> Result<BaseMotion, ConfigError> {
    let m = &cfg.motion;
    let err =
        |e: crate::motion::MotionError| invalid("motion", "…", "a valid motion", &e.to_string());
    let source = match m.kind.as_str() {
        "record" => {
            let rec = if m.record == ELCENTRO_NAME {
                parse_peer(ELCENTRO_AT2, None).map_err(err)?
            } else {
                read_peer(std::path::Path::new(&m.record)).map_err(err)?
            };
            MotionSource::Record(GroundMotion::from_peer(&rec, 1.0).map_err(err)?)
        }
        "multisine" => MotionSource::Multisine(
            Multisine::new(
                m.peak_accel_g_prototype,
                m.band_hz_prototype,
                m.ramp_up_s_prototype,
                m.hold_s_prototype,
                m.ramp_down_s_prototype,
            )
            .map_err(err)?,
        ),
        _ => MotionSource::RampedSine(RampedSine {
            peak_accel_g: m.peak_accel_g_prototype,
            frequency_hz: m.frequency_hz_prototype,
            ramp_up_s: m.ramp_up_s_prototype,
            hold_s: m.hold_s_prototype,
            ramp_down_s: m.ramp_down_s_prototype,
        }),
    };
    BaseMotion::new(source, m.scale, cfg.domain.g_level).map_err(err)
}

/// The fluid's unit conversions.
pub fn units(cfg: &Config, rho_liquid_lattice: f64) -> Result<Units, ConfigError> {
    let p = UnitsParams {
        dx_m: cfg.domain.dx_m,
        nu_m2_s: cfg.fluid.viscosity_pa_s / cfg.fluid.density_kg_m3,
        rho_liquid_kg_m3: cfg.fluid.density_kg_m3,
        rho_liquid_lattice,
        g_level: cfg.domain.g_level,
    };
    Units::from_tau(&p, cfg.fluid.tau)
        .map_err(|e| invalid("fluid", "…", "valid units", &e.to_string()))
}

/// Computes the derived quantities; errors for what would make a run meaningless.
pub fn derive(cfg: &Config) -> Result<Derived, ConfigError> {
    cfg.validate()?;
    let mut warnings = Vec::new();
    let pot = potential(cfg);
    let g = cfg.multiphase.g;
    let co = mechanical_stability(&pot, g).map_err(|e| {
        invalid(
            "multiphase",
            format!("G = {g}"),
            "a two-phase region",
            &e.to_string(),
        )
    })?;
    let units = units(cfg, co.rho_liquid)?;
    let dx = cfg.domain.dx_m;
    let tau = cfg.fluid.tau;
    if tau < 0.55 {
        warnings.push(format!(
            "fluid.tau = {tau} is close to 0.5: Shan–Chen becomes fragile (SPEC §9)"
        ));
    }

    // Grains: resolution and the DEM step.
    let gr = &cfg.grains;
    let d_mean = 0.5 * (gr.d_min_m + gr.d_max_m);
    let nodes_per_diameter = d_mean / dx;
    if nodes_per_diameter < 4.0 {
        return Err(invalid(
            "domain.dx_m",
            dx,
            &format!("<= {:.3e} (4 nodes per mean diameter)", d_mean / 4.0),
            "grains must be resolved",
        ));
    }
    if nodes_per_diameter < 10.0 {
        warnings.push(format!(
            "{nodes_per_diameter:.1} nodes per mean grain diameter: below the 10 recommended by Mei et al. (2002)"
        ));
    }
    let m_min = gr.density_kg_m3 * std::f64::consts::PI * gr.d_min_m.powi(3) / 6.0;
    let t_crit = (m_min / cfg.contact.kn_n_m).sqrt();
    let dt_lbm = units.dt_s();
    let dem_substeps = match cfg.coupling.dem_substeps {
        0 => (dt_lbm / (0.2 * t_crit)).ceil().max(1.0) as usize,
        n => n,
    };
    let dt_dem = dt_lbm / dem_substeps as f64;
    if dt_dem > t_crit {
        return Err(invalid(
            "coupling.dem_substeps",
            dem_substeps,
            &format!(">= {}", (dt_lbm / t_crit).ceil()),
            &format!("δt_DEM = {dt_dem:.3e} s exceeds the critical step sqrt(m_min/K_n) = {t_crit:.3e} s"),
        ));
    }
    if dt_dem > 0.2 * t_crit {
        warnings.push(format!(
            "δt_DEM = {dt_dem:.3e} s is above 0.2 of the critical step {t_crit:.3e} s"
        ));
    }

    // Base motion: Mach number and duration.
    let motion = base_motion(cfg)?;
    let dur_model = motion.duration_model_s();
    let n_samples = 20_000;
    let vmax = (0..=n_samples)
        .map(|k| {
            motion
                .velocity_model_m_s(dur_model * k as f64 / n_samples as f64)
                .abs()
        })
        .fold(0.0, f64::max);
    let mach = units.mach(vmax);
    if mach > MACH_ERROR {
        return Err(invalid(
            "fluid.tau",
            tau,
            "a smaller τ or δx",
            &format!(
                "the base velocity reaches Mach {mach:.3} in lattice units (limit {MACH_ERROR})"
            ),
        ));
    }
    if mach > MACH_WARN {
        warnings.push(format!(
            "base motion reaches lattice Mach {mach:.3} (aim < {MACH_WARN})"
        ));
    }
    let dur_proto = cfg.run.duration_s.unwrap_or(dur_model * cfg.domain.g_level);
    let lbm_steps = (dur_proto / cfg.domain.g_level / dt_lbm).ceil() as u64;

    // Bubbles against the box (SPEC §4, §9).
    let b = &cfg.bubbles;
    let [nx, ny, nz] = cfg.domain.nodes;
    if b.target_saturation < 1.0 {
        let dia = b.diameter_nodes;
        let lateral = nx.min(ny) as f64;
        if dia + BUBBLE_INTERFACE_NODES > lateral {
            return Err(invalid(
                "bubbles.diameter_nodes",
                dia,
                &format!(
                    "<= {} (the lateral box min(nx, ny) = {lateral} minus an interface)",
                    lateral - BUBBLE_INTERFACE_NODES
                ),
                "a bubble must fit in the periodic box, or it meets its own image and becomes a vapour layer",
            ));
        }
        // The layers between the base wall (k = 0) and the pressure face (k = nz − 1).
        let vertical = nz as f64 - 2.0;
        if dia + BUBBLE_INTERFACE_NODES > vertical {
            return Err(invalid(
                "bubbles.diameter_nodes",
                dia,
                &format!(
                    "<= {} (the fluid column domain.nodes[2] − 2 = {vertical} minus an interface)",
                    vertical - BUBBLE_INTERFACE_NODES
                ),
                "a bubble must fit between the base wall and the top pressure face",
            ));
        }
        let deposit = deposit_height_estimate_m(cfg) / dx;
        if dia > deposit {
            warnings.push(format!(
                "bubbles.diameter_nodes = {dia} exceeds the deposit's height (about {deposit:.0} nodes at porosity \
                 {POROSITY_ESTIMATE}): the bubbles are cut at its surface"
            ));
        }
        // The paper's limit is its vapour bubbles'; a gas bubble is held by its gas.
        if dia < PAPER_BUBBLE_MIN_NODES && cfg.bubbles.kind == "vapour" {
            warnings.push(format!(
                "bubbles.diameter_nodes = {dia} is below the {PAPER_BUBBLE_MIN_NODES} nodes the paper found a \
                 bubble needs to stay stable at its resolution: smaller ones may condense or grow before \
                 shaking (see saturation_drift_before_shaking in summary.json)"
            ));
        }
    }

    // Fluid stiffness against the skeleton (SPEC §9).
    // At the liquid's density under the top face: coexistence's, or compressed above it.
    let rho_l = match cfg.bubbles.top_pressure.as_str() {
        "compressed" => {
            let dp = cfg.bubbles.top_overpressure_lu;
            liquid_density_at(&pot, g, co.rho_liquid, dp).ok_or_else(|| {
                invalid(
                    "bubbles.top_overpressure_lu",
                    dp,
                    "a pressure the liquid branch reaches",
                    "Newton on the liquid branch did not converge",
                )
            })?
        }
        _ => co.rho_liquid,
    };
    let dpdrho = pot.dp_drho(rho_l, g);
    let k_f = units.pressure_to_pa(rho_l * dpdrho);
    let k_sk = cfg.contact.kn_n_m / d_mean;
    let b_est = 1.0 / (1.0 + 0.41 * k_sk / k_f);
    if b_est < 0.5 {
        warnings.push(format!(
            "the lattice fluid (K_f = {:.3e} Pa) is soft against the skeleton (~{:.3e} Pa): Skempton's B ≈ {:.2} \
             limits pore-pressure generation; a smaller τ stiffens the fluid",
            k_f, k_sk, b_est
        ));
    }
    Ok(Derived {
        lattice: cfg.domain.nodes,
        dx_m: dx,
        dt_lbm_s: dt_lbm,
        dt_dem_s: dt_dem,
        dem_substeps,
        dem_critical_step_s: t_crit,
        tau,
        g_level: cfg.domain.g_level,
        nodes_per_diameter,
        grain_count: gr.count,
        lattice_mach_max: mach,
        base_velocity_max_m_s: vmax,
        rho_liquid_lattice: co.rho_liquid,
        rho_vapor_lattice: co.rho_vapor,
        fluid_bulk_modulus_pa: k_f,
        skeleton_modulus_estimate_pa: k_sk,
        skempton_b_estimate: b_est,
        duration_s_prototype: dur_proto,
        lbm_steps,
        pressure_scale_pa: units.pressure_scale_pa(),
        warnings,
    })
}

/// The liquid density whose bulk pressure ([`Potential::pressure`]) is p(ρ_l) + `dp`
/// (Newton's method from ρ_l on the liquid branch); None when `dp` would take the liquid
/// past its spinodal.
pub(crate) fn liquid_density_at(pot: &Potential, g: f64, rho_l: f64, dp: f64) -> Option<f64> {
    let target = pot.pressure(rho_l, g) + dp;
    let mut r = rho_l;
    for _ in 0..50 {
        let slope = pot.dp_drho(r, g);
        if slope.is_nan() || slope <= 0.0 {
            break;
        }
        let step = (pot.pressure(r, g) - target) / slope;
        r -= step;
        if step.abs() < 1e-14 * r {
            return Some(r);
        }
    }
    None
}
