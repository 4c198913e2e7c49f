//! `quicksand run`: one shaking scenario end to end (issue 5; SPEC §4, §6.3).
//!
//! Set-up (deposit → fluid → bubbles → equilibration), then the shaking loop: each LBM
//! step the base wall (DEM floor and the fluid's floor layer) moves with the base
//! velocity, the coupled step runs, and at the probe interval the measurements are
//! streamed to `series/*.csv`. At the end: `summary.json`, `run.json`, figures.

pub mod measure;
mod probes;
mod setup;

pub use probes::{Sample, Slab};
pub use setup::{saturation, FluidState};

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;
use thiserror::Error;

use quicksand_coupling::{CoupledSystem, CouplingError, FluidGravity};
use quicksand_dem::DemError;
use quicksand_lbm::boundary::{BodyMotion, FLUID};
use quicksand_lbm::lattice::CS2;
use quicksand_lbm::{Lattice, LatticeKind, LbmError, Real};

use crate::config::{derived, render_commented, Config, ConfigError};
use crate::output::series::{Quantity, SeriesWriter};
use crate::output::vtk::{
    write_fluid_vti, write_grains_vtp, FluidFrame, GrainFrame, PvdCollection,
};
use crate::output::{figures, OutputError};

/// Errors of a run.
#[derive(Debug, Error)]
pub enum RunError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("fluid: {0}")]
    Lbm(#[from] LbmError),
    #[error("grains: {0}")]
    Dem(#[from] DemError),
    #[error("coupling: {0}")]
    Coupling(#[from] CouplingError),
    #[error("output: {0}")]
    Output(#[from] OutputError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("set-up: {0}")]
    Setup(String),
    /// The run became unstable; the message names the step, time, place and quantity.
    #[error("unstable at LBM step {step} (prototype t = {time_s:.4} s): {what}")]
    Unstable {
        step: u64,
        time_s: f64,
        what: String,
    },
}

/// Progress of a run, for a progress bar or periodic log lines.
#[derive(Debug, Clone)]
pub struct Progress<'a> {
    pub phase: &'a str,
    pub step: u64,
    pub total: u64,
    pub message: String,
}

/// Per-probe summary (issue 6's summary.json shape).
#[derive(Debug, Clone, Serialize)]
pub struct ProbeSummary {
    pub depth_m: f64,
    pub peak_ru: f64,
    pub min_effective_stress_ratio: f64,
    pub min_coordination_number: f64,
    pub final_settlement_m: f64,
    pub peak_accel_g: f64,
    pub initial_effective_stress_kpa: f64,
}

/// A scenario's summary.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioSummary {
    pub name: String,
    pub target_saturation: f64,
    pub achieved_saturation: f64,
    /// S at the start of shaking minus S right after the bubbles were placed.
    pub saturation_drift_before_shaking: f64,
    pub final_saturation: f64,
    pub wall_s: f64,
    pub lbm_steps: u64,
    pub probes: Vec<ProbeSummary>,
    pub final_settlement_m: f64,
    pub mass_drift: f64,
    pub forcing: String,
    pub collision: String,
    pub fluid: FluidState,
    pub bubbles: usize,
    pub grains: usize,
}

/// Runs `cfg` into directory `out`, reporting progress through `progress`.
pub fn run(
    cfg: &Config,
    out: &Path,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<ScenarioSummary, RunError> {
    let kind = LatticeKind::parse(&cfg.fluid.lattice).expect("validated");
    quicksand_lbm::with_lattice!(kind, L => match cfg.fluid.precision.as_str() {
        "f32" => run_with::<L, f32>(cfg, out, progress),
        _ => run_with::<L, f64>(cfg, out, progress),
    })
}

fn epoch_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

fn git_revision() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

fn host() -> String {
    std::fs::read_to_string("/etc/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

struct Writers {
    w: Vec<(Quantity, SeriesWriter)>,
}

impl Writers {
    fn new(out: &Path, depths: &[f64]) -> Result<Self, RunError> {
        std::fs::create_dir_all(out.join(crate::output::SERIES_DIR))?;
        let mut w = Vec::new();
        for q in Quantity::ALL {
            w.push((q, SeriesWriter::create(&q.path(out), &q.columns(depths))?));
        }
        Ok(Self { w })
    }

    fn push(&mut self, q: Quantity, t: f64, v: &[f64]) -> Result<(), RunError> {
        let w = &mut self
            .w
            .iter_mut()
            .find(|(k, _)| *k == q)
            .expect("every quantity")
            .1;
        w.push(t, v)?;
        Ok(())
    }
}

fn run_with<L: Lattice, T: Real>(
    cfg: &Config,
    out: &Path,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<ScenarioSummary, RunError> {
    let wall = Instant::now();
    let start = epoch_s();
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("config.toml"), render_commented(cfg))?;
    let d = setup::derive(cfg)?;
    let mut warnings = d.warnings.clone();
    let mut log = |phase: &str, message: String| {
        progress(Progress {
            phase,
            step: 0,
            total: 0,
            message,
        })
    };
    for w in &warnings {
        log("warning", w.clone());
    }
    let n_level = cfg.domain.g_level;
    let gravity = if cfg.fluid.fluid_gravity {
        FluidGravity::On
    } else {
        FluidGravity::Off
    };
    let pot = derived::potential(cfg);
    log(
        "setup",
        "measuring the flat-interface coexistence of this fluid".into(),
    );
    let fs = setup::fluid_state::<L>(cfg, pot)?;
    let units = derived::units(cfg, fs.rho_liquid)?;
    log("setup", format!("pluviating {} grains", cfg.grains.count));
    let (dem, d_mean) = setup::deposit(cfg, &d, gravity)?;
    let (mut sys, base) = setup::coupled::<L, T>(cfg, &units, &fs, pot, dem, gravity)?;
    let (surface0, top_set) = probes::surface_m(&sys.dem, d_mean);
    let surface_lu = units.length_to_lu(surface0) + 0.5;
    let (s_placed, bubbles) = setup::place_bubbles(cfg, &mut sys, &fs, surface_lu)?;
    log(
        "setup",
        format!(
            "{} bubble(s): S = {:.4} (target {})",
            bubbles.len(),
            s_placed,
            cfg.bubbles.target_saturation
        ),
    );

    // Equilibration before shaking.
    let eq = cfg.run.equilibration_steps as u64;
    for k in 0..eq {
        sys.step()?;
        if k % 200 == 0 {
            progress(Progress {
                phase: "equilibrate",
                step: k,
                total: eq,
                message: String::new(),
            });
        }
    }
    sys.step_with_moments()?;
    let grid = sys.fluid.grid();
    let threshold = 0.5 * (fs.rho_liquid + fs.rho_vapor);
    let k_surface = surface_lu.floor() as usize;
    let pressure_of =
        |r: f64| CS2 * r + 0.5 * cfg.multiphase.g * CS2 * pot.psi(r, cfg.multiphase.g).powi(2);
    let s_start = saturation(
        sys.fluid.owner(),
        sys.fluid.density(),
        grid,
        1,
        k_surface,
        threshold,
    )
    .0;

    // Probes and their initial values.
    let (surface, _) = probes::surface_m(&sys.dem, d_mean);
    let thickness = cfg.probes.slab_diameters * d_mean;
    let depths = cfg.probes.depths_m_prototype.clone();
    let mut slabs = probes::slabs(&sys.dem, &depths, n_level, surface, thickness, &units);
    for sl in slabs.iter_mut() {
        sl.u0_pa = probes::liquid_pressure_pa(
            sys.fluid.owner(),
            sys.fluid.density(),
            grid,
            sl.k0,
            sl.k1,
            threshold,
            pressure_of,
            &units,
        );
        sl.sigma_v0_pa = quicksand_dem::measure::stress::slab_stress(&sys.dem, sl.z0, sl.z1)[2][2];
        sl.s0 = saturation(
            sys.fluid.owner(),
            sys.fluid.density(),
            grid,
            sl.k0,
            sl.k1,
            threshold,
        )
        .0;
        if sl.sigma_v0_pa.is_nan() || sl.sigma_v0_pa <= 0.0 || sl.grains.is_empty() {
            return Err(RunError::Setup(format!(
                "probe at {} m (prototype) lies outside the deposit (surface at {:.2} m prototype depth 0): \
                 choose probes.depths_m_prototype within the deposit",
                sl.depth_m,
                surface * n_level
            )));
        }
    }
    let mut tracker = probes::Tracker::new(&sys.dem);
    let mut writers = Writers::new(out, &depths)?;
    let motion = derived::base_motion(cfg)?;
    let dt = units.dt_s();
    let total = d.lbm_steps;
    let sample_every = ((cfg.probes.interval_s_prototype / n_level / dt).round() as u64).max(1);
    let vtk_every = if cfg.output.vtk_interval_s > 0.0 {
        Some(((cfg.output.vtk_interval_s / n_level / dt).round() as u64).max(1))
    } else {
        None
    };
    let mut pvd =
        vtk_every.map(|_| PvdCollection::new(&out.join(crate::output::VTK_DIR).join("run.pvd")));
    let mut peak = vec![(f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY, 0.0f64); slabs.len()];
    let mut settlement = 0.0;
    let mut mass_drift = 0.0;
    let mut last_sample = Instant::now();
    let mut last_step = 0u64;
    let mut s_total = s_start;
    let shaking_start = Instant::now();
    for k in 0..total {
        let t_model = (k as f64 + 0.5) * dt;
        let v = motion.velocity_model_m_s(t_model);
        sys.fluid.set_body_motion(
            base,
            BodyMotion {
                velocity: [units.velocity_to_lu(v), 0.0, 0.0],
                ..BodyMotion::STATIC
            },
        );
        sys.dem.set_wall_velocity(0, [v, 0.0, 0.0])?;
        let sample = (k + 1) % sample_every == 0 || k + 1 == total;
        if sample {
            sys.step_with_moments()?;
        } else {
            sys.step()?;
        }
        if !sample {
            continue;
        }
        let t_proto = (k + 1) as f64 * dt * n_level;
        tracker.update(&sys.dem, sample_every as f64 * dt);
        let rho = sys.fluid.density();
        let owner = sys.fluid.owner();
        // Health: density and Mach number.
        let mut mach: f64 = 0.0;
        let mut mach_at = 0usize;
        for (id, (&r, u)) in rho.iter().zip(sys.fluid.velocity()).enumerate() {
            if owner[id] != FLUID {
                continue;
            }
            if !(r.is_finite() && r > 0.0) {
                let [x, y, z] = grid.coords(id);
                return Err(RunError::Unstable {
                    step: k + 1,
                    time_s: t_proto,
                    what: format!("fluid density {r} at node ({x}, {y}, {z})"),
                });
            }
            let m = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt() / CS2.sqrt();
            if m > mach {
                mach = m;
                mach_at = id;
            }
        }
        if mach > 0.5 {
            let [x, y, z] = grid.coords(mach_at);
            return Err(RunError::Unstable {
                step: k + 1,
                time_s: t_proto,
                what: format!(
                    "lattice Mach number {mach:.3} > 0.5 at node ({x}, {y}, {z}), density {:.4}",
                    rho[mach_at]
                ),
            });
        }
        let ke = sys.dem.kinetic_energy();
        if !ke.is_finite() {
            return Err(RunError::Unstable {
                step: k + 1,
                time_s: t_proto,
                what: "grain kinetic energy is not finite".into(),
            });
        }
        let samples: Vec<Sample> = slabs
            .iter()
            .map(|sl| {
                let u = probes::liquid_pressure_pa(
                    owner,
                    rho,
                    grid,
                    sl.k0,
                    sl.k1,
                    threshold,
                    pressure_of,
                    &units,
                );
                let s = saturation(owner, rho, grid, sl.k0, sl.k1, threshold).0;
                probes::sample(sl, &sys.dem, &tracker, u, s, n_level)
            })
            .collect();
        s_total = saturation(owner, rho, grid, 1, k_surface, threshold).0;
        settlement = -n_level * top_set.iter().map(|&i| tracker.disp[i][2]).sum::<f64>()
            / top_set.len().max(1) as f64;
        mass_drift = sys.mass_drift();
        let rate = (k + 1 - last_step) as f64 / last_sample.elapsed().as_secs_f64().max(1e-9);
        last_sample = Instant::now();
        last_step = k + 1;
        let col = |f: &dyn Fn(&Sample) -> f64| -> Vec<f64> { samples.iter().map(f).collect() };
        writers.push(
            Quantity::Motion,
            t_proto,
            &[
                motion.accel_prototype_m_s2(t_proto) / quicksand_dem::G0,
                motion.velocity_prototype_m_s(t_proto),
            ],
        )?;
        writers.push(Quantity::PorePressure, t_proto, &col(&|s| s.ue_kpa))?;
        writers.push(Quantity::Ru, t_proto, &col(&|s| s.ru))?;
        writers.push(
            Quantity::EffectiveStress,
            t_proto,
            &col(&|s| s.sigma_zz_kpa),
        )?;
        writers.push(Quantity::ShearStress, t_proto, &col(&|s| s.tau_xz_kpa))?;
        writers.push(Quantity::ShearStrain, t_proto, &col(&|s| s.gamma_pct))?;
        writers.push(Quantity::Settlement, t_proto, &[settlement])?;
        writers.push(Quantity::Acceleration, t_proto, &col(&|s| s.accel_g))?;
        let mut sat = col(&|s| s.saturation);
        sat.push(s_total);
        writers.push(Quantity::Saturation, t_proto, &sat)?;
        let mut cn = col(&|s| s.cn);
        cn.extend(col(&|s| s.cn_mech));
        writers.push(Quantity::Coordination, t_proto, &cn)?;
        writers.push(Quantity::Health, t_proto, &[mass_drift, mach, ke, rate])?;
        for (p, s) in peak.iter_mut().zip(&samples) {
            p.0 = p.0.max(s.ru);
            p.3 = p.3.max(s.accel_g.abs());
            p.2 = p.2.min(s.cn);
        }
        for ((p, s), sl) in peak.iter_mut().zip(&samples).zip(&slabs) {
            p.1 = p.1.min(s.sigma_zz_kpa * 1e3 / sl.sigma_v0_pa);
        }
        if let (Some(every), Some(pvd)) = (vtk_every, pvd.as_mut()) {
            if (k + 1) % (every / sample_every * sample_every).max(sample_every) == 0 {
                write_vtk(
                    out,
                    &sys,
                    &units,
                    pressure_of,
                    threshold,
                    k + 1,
                    t_proto,
                    pvd,
                )?;
            }
        }
        progress(Progress {
            phase: "shake",
            step: k + 1,
            total,
            message: format!(
                "t = {t_proto:.2} s, r_u = [{}], S = {s_total:.3}",
                samples
                    .iter()
                    .map(|s| format!("{:.2}", s.ru))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        });
    }
    let shake_wall = shaking_start.elapsed().as_secs_f64();
    let summary = ScenarioSummary {
        name: cfg.name.clone(),
        target_saturation: cfg.bubbles.target_saturation,
        achieved_saturation: s_placed,
        saturation_drift_before_shaking: s_start - s_placed,
        final_saturation: s_total,
        wall_s: wall.elapsed().as_secs_f64(),
        lbm_steps: total,
        probes: slabs
            .iter()
            .zip(&peak)
            .map(|(sl, p)| ProbeSummary {
                depth_m: sl.depth_m,
                peak_ru: p.0,
                min_effective_stress_ratio: p.1,
                min_coordination_number: p.2,
                final_settlement_m: settlement,
                peak_accel_g: p.3,
                initial_effective_stress_kpa: sl.sigma_v0_pa / 1e3,
            })
            .collect(),
        final_settlement_m: settlement,
        mass_drift,
        forcing: cfg.fluid.forcing.clone(),
        collision: cfg.fluid.collision.clone(),
        fluid: fs,
        bubbles: bubbles.len(),
        grains: sys.dem.len(),
    };
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&summary).expect("plain data"),
    )?;
    let label = format!("S = {:.0} %", 100.0 * cfg.bubbles.target_saturation);
    if cfg.output.figures {
        if let Err(e) = figures::draw_run(out, &label) {
            warnings.push(format!("figures: {e}"));
        }
    }
    let run_json = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "git_revision": git_revision(),
        "host": host(),
        "threads": rayon::current_num_threads(),
        "start_epoch_s": start,
        "end_epoch_s": epoch_s(),
        "lbm_steps": total,
        "equilibration_steps": eq,
        "wall_s": summary.wall_s,
        "shaking_wall_s": shake_wall,
        "lbm_steps_per_s": total as f64 / shake_wall.max(1e-9),
        "mlups": (total as f64 * grid.n() as f64) / shake_wall.max(1e-9) / 1e6,
        "forcing_scheme": cfg.fluid.forcing,
        "collision": cfg.fluid.collision,
        "lattice": L::NAME,
        "precision": T::NAME,
        "fluid_state": fs,
        "derived": d,
        "bubbles": bubbles.iter().map(|(c, r)| serde_json::json!({"center_lu": c, "radius_lu": r})).collect::<Vec<_>>(),
        "saturation": {"target": cfg.bubbles.target_saturation, "placed": s_placed, "start_of_shaking": s_start, "end": s_total},
        "mass_drift": mass_drift,
        "warnings": warnings,
    });
    std::fs::write(
        out.join("run.json"),
        serde_json::to_string_pretty(&run_json).expect("plain data"),
    )?;
    Ok(summary)
}

#[allow(clippy::too_many_arguments)]
fn write_vtk<L: Lattice, T: Real>(
    out: &Path,
    sys: &CoupledSystem<L, T>,
    units: &quicksand_lbm::units::Units,
    pressure_of: impl Fn(f64) -> f64,
    threshold: f64,
    step: u64,
    t_proto: f64,
    pvd: &mut PvdCollection,
) -> Result<(), RunError> {
    let dir = out.join(crate::output::VTK_DIR);
    std::fs::create_dir_all(&dir)?;
    let p = sys.dem.particles();
    let counts = sys.dem.contact_counts(true);
    let ids: Vec<u64> = p.id.clone();
    let force: Vec<[f64; 3]> = (0..p.len()).map(|i| p.force[i]).collect();
    let gname = format!("grains_{step:09}.vtp");
    write_grains_vtp(
        &dir.join(&gname),
        &GrainFrame {
            positions: &p.x,
            radius: &p.radius,
            velocity: &p.v,
            force: &force,
            contact_count: &counts,
            id: &ids,
        },
    )?;
    let grid = sys.fluid.grid();
    let rho = sys.fluid.density();
    let owner = sys.fluid.owner();
    let dens: Vec<f64> = rho.iter().map(|&r| units.density_to_kg_m3(r)).collect();
    let pres: Vec<f64> = rho
        .iter()
        .map(|&r| units.pressure_to_pa(pressure_of(r)))
        .collect();
    let vel: Vec<[f64; 3]> = sys
        .fluid
        .velocity()
        .iter()
        .map(|u| u.map(|c| units.velocity_to_m_s(c)))
        .collect();
    let phase: Vec<u8> = rho.iter().map(|&r| (r > threshold) as u8).collect();
    let solid: Vec<u8> = owner.iter().map(|&o| (o != FLUID) as u8).collect();
    let dx = units.dx_m();
    let fname = format!("fluid_{step:09}.vti");
    write_fluid_vti(
        &dir.join(&fname),
        &FluidFrame {
            dims: [grid.nx, grid.ny, grid.nz],
            origin: [0.0, 0.0, -0.5 * dx],
            spacing: [dx; 3],
            density: &dens,
            pressure: &pres,
            velocity: &vel,
            phase: &phase,
            solid: &solid,
        },
    )?;
    pvd.add(t_proto, &gname)?;
    pvd.add(t_proto, &fname)?;
    Ok(())
}

/// The output directory for a scenario: `out` if given, else `runs/<name>`.
pub fn default_out(name: &str, out: Option<&Path>) -> PathBuf {
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("runs").join(name))
}
