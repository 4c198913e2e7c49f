//! A short measured run of a scenario's coupled step, and the time to solution projected
//! from it (SPEC §7; `quicksand show NAME --json --measure`).
//!
//! The method of `bench coupled --paper` (`quicksand_coupling::bench`), applied to the
//! scenario's own lattice, fluid, precision, contact law, time steps and grain count: the
//! fluid as the run builds it, the grains as the pluviation cloud at solid fraction 0.3
//! (at rest, falling) instead of a settled deposit — the stages' cost depends on how many
//! grains and surface links there are, not on the packing — one warm-up step (first
//! mapping, page faults), then `steps` timed steps split by stage. Where the scenario's
//! grains do not fit as such a cloud below the fluid layer (the paper's 2400 grains in
//! 480 nodes do not), as many as fit are placed and the grain stages (Shan–Chen solid
//! force, mapping, momentum exchange, DEM) are scaled linearly to the scenario's count.
//! Not included: the set-up (pluviation, the flat-slab fluid state) and the probe
//! sampling, which run once or every few steps.

use serde::Serialize;

use quicksand_coupling::bench::Split;
use quicksand_coupling::FluidGravity;
use quicksand_dem::deposit::pluviation::Pluviation;
use quicksand_dem::{ContactParams, Dem, DemParams, Domain, Wall, G0};
use quicksand_lbm::{Lattice, LatticeKind, Real};

use super::{setup, RunError};
use crate::config::{derived, Config, ConfigError};

/// Solid fraction of the grain cloud (the bench's; random sequential addition jams above).
const CLOUD_FRACTION: f64 = 0.3;

/// What a measurement found and projected.
#[derive(Debug, Clone, Serialize)]
pub struct Measurement {
    /// Timed LBM steps (after one warm-up step).
    pub steps: usize,
    pub threads: usize,
    /// The scenario's grain count, and how many were placed for the measurement.
    pub grains: usize,
    pub grains_placed: usize,
    /// Measured wall time per step with `grains_placed` grains, ms.
    pub measured_ms_per_step: f64,
    /// Wall time per LBM step of each stage, ms.
    pub split_ms: Split,
    /// Per step at the scenario's grain count: measured + grain stages × (grains/placed − 1), ms.
    pub ms_per_step: f64,
    /// LBM steps of the run: shaking plus equilibration.
    pub lbm_steps: u64,
    pub equilibration_steps: u64,
    /// `ms_per_step` × (`lbm_steps` + `equilibration_steps`), hours.
    pub projected_hours: f64,
    pub method: String,
}

/// Times `steps` coupled steps of `cfg` and projects the run's wall time.
pub fn measure(cfg: &Config, steps: usize) -> Result<Measurement, RunError> {
    if steps == 0 {
        return Err(RunError::Config(ConfigError::Invalid {
            key: "--measure-steps".into(),
            value: "0".into(),
            allowed: ">= 1".into(),
            why: "timed steps".into(),
        }));
    }
    let kind = LatticeKind::parse(&cfg.fluid.lattice).expect("validated");
    quicksand_lbm::with_lattice!(kind, L => match cfg.fluid.precision.as_str() {
        "f32" => measure_with::<L, f32>(cfg, steps),
        _ => measure_with::<L, f64>(cfg, steps),
    })
}

/// The scenario's grains as a cloud, as many as fit below the fluid layer.
fn cloud(cfg: &Config, dt_dem_s: f64, gravity: FluidGravity) -> Result<(Dem, usize), RunError> {
    let [nx, ny, nz] = cfg.domain.nodes;
    let dx = cfg.domain.dx_m;
    let (lx, ly) = (nx as f64 * dx, ny as f64 * dx);
    let g = &cfg.grains;
    let d_mean = 0.5 * (g.d_min_m + g.d_max_m);
    // The run's room: up to 3 mean diameters below the top face (setup::deposit).
    let room = (nz as f64 - 1.5) * dx - 3.0 * d_mean - g.d_max_m;
    // E[d³] of U(a, b) = (b⁴ − a⁴) / (4 (b − a)).
    let (a, b) = (g.d_min_m, g.d_max_m);
    let d3 = if b > a {
        (b.powi(4) - a.powi(4)) / (4.0 * (b - a))
    } else {
        a.powi(3)
    };
    let volume = std::f64::consts::PI / 6.0 * d3;
    // 0.9: the sampled sizes' volume exceeds the mean by a few per cent at most.
    let fit = (0.9 * room.max(0.0) * CLOUD_FRACTION * lx * ly / volume) as usize;
    if fit == 0 {
        return Err(RunError::Setup(format!(
            "no grain fits below the fluid layer of a {nz}-node lattice: increase domain.nodes[2]"
        )));
    }
    let placed = g.count.min(fit);
    let c = &cfg.contact;
    let contact = ContactParams {
        kn_n_per_m: c.kn_n_m,
        ks_n_per_m: c.ks_n_m,
        beta_n: c.damping_normal,
        beta_s: c.damping_shear,
        mu: c.friction,
    };
    let particles = Pluviation {
        box_xy_m: [lx, ly],
        grains: placed,
        d_min_m: g.d_min_m,
        d_max_m: g.d_max_m,
        density_kg_m3: g.density_kg_m3,
        g_level: cfg.domain.g_level,
        contact,
        cloud_solid_fraction: CLOUD_FRACTION,
        seed: cfg.deposit.seed,
        ..Default::default()
    }
    .cloud()?;
    let rho_b = match gravity {
        FluidGravity::Off => cfg.fluid.density_kg_m3,
        FluidGravity::On => 0.0,
    };
    let dem = Dem::new(
        particles,
        vec![Wall::floor(0.0)],
        Domain::periodic_xy(lx, ly),
        DemParams {
            contact,
            dt_s: dt_dem_s,
            gravity_m_s2: [0.0, 0.0, -cfg.domain.g_level * G0],
            buoyancy_fluid_density_kg_m3: rho_b,
            skin_m: None,
        },
    )?;
    Ok((dem, placed))
}

fn measure_with<L: Lattice, T: Real>(cfg: &Config, steps: usize) -> Result<Measurement, RunError> {
    let d = setup::derive(cfg)?;
    let gravity = if cfg.fluid.fluid_gravity {
        FluidGravity::On
    } else {
        FluidGravity::Off
    };
    let pot = derived::potential(cfg);
    let fs = setup::fluid_state::<L>(cfg, pot)?;
    let units = derived::units(cfg, fs.rho_liquid)?;
    let (dem, placed) = cloud(cfg, d.dt_dem_s, gravity)?;
    let (mut sys, _) = setup::coupled::<L, T>(cfg, &units, &fs, pot, dem, gravity)?;
    let t = quicksand_coupling::bench::timed_steps(&mut sys, steps)?;
    let split = t;
    let measured = t.ms_per_step;
    let grain_stages = split.grain_stages();
    let scale = cfg.grains.count as f64 / placed as f64;
    let ms_per_step = measured + grain_stages * (scale - 1.0);
    let eq = cfg.run.equilibration_steps as u64;
    Ok(Measurement {
        steps,
        threads: rayon::current_num_threads(),
        grains: cfg.grains.count,
        grains_placed: placed,
        measured_ms_per_step: measured,
        split_ms: split,
        ms_per_step,
        lbm_steps: d.lbm_steps,
        equilibration_steps: eq,
        projected_hours: ms_per_step * (d.lbm_steps + eq) as f64 / 3.6e6,
        method: format!(
            "{steps} timed coupled steps (after 1 warm-up) at the scenario's lattice, fluid and \
             time steps, {placed} of {} grains as a falling cloud at solid fraction {CLOUD_FRACTION}; \
             grain stages scaled × {scale:.3}; hours = ms_per_step × (shaking + equilibration \
             steps); set-up and probe sampling not included",
            cfg.grains.count
        ),
    })
}
