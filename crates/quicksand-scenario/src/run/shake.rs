//! The run in phases: [`set_up`] (or a checkpoint, for a resume) produces the coupled
//! system and the [`LoopState`]; [`shake`] advances them to the end of the motion,
//! checking health, sampling the probes and writing checkpoints; [`finish`] writes the
//! summary, the run record and the figures. Parameters ([`Plan`]) are rebuilt from the
//! configuration each session; only state travels in a checkpoint.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::run::probes::PoreEos;
use quicksand_coupling::{CoupledSystem, FluidGravity};
use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::units::Units;
use quicksand_lbm::{Lattice, Real};

use super::bubbles;
use super::health::{self, Health, Limits};
use super::probes::{self, Sample, Tracker};
use super::profile::{self, PROFILE_FILE};
use super::setup::{self, saturation};
use super::state::{self, LoopState, Peak};
use super::{
    epoch_s, git_revision, host, write_vtk, Control, ProbeSummary, Progress, RunError,
    ScenarioSummary,
};
use crate::checkpoint::{self, CheckpointError};
use crate::config::derived::{self, Derived};
use crate::config::{render_commented, Config};
use crate::motion::BaseMotion;
use crate::output::series::{Quantity, SeriesWriter};
use crate::output::vtk::PvdCollection;
use crate::output::{figures, write_atomic, SERIES_DIR, VTK_DIR};

/// The run's parameters, derived from the configuration and the measured fluid state;
/// never changed by a step, rebuilt identically by a resume.
pub(crate) struct Plan {
    pub d: Derived,
    pub units: Units,
    pub motion: BaseMotion,
    pub n_level: f64,
    /// LBM time step, model s.
    pub dt: f64,
    /// Shaking steps.
    pub total: u64,
    pub sample_every: u64,
    pub vtk_every: Option<u64>,
    pub checkpoint_every: Option<u64>,
    pub health_every: u64,
    pub limits: Limits,
    /// Liquid/vapour threshold density (lattice).
    pub threshold: f64,
    /// The liquid's lower density bound for the probes' pore pressure (lattice): the
    /// mean is over the nodes above it ([`setup::FluidState::piezometer_threshold`]).
    pub piezometer: f64,
    /// Top lattice layer of the deposit (bounds the total saturation).
    pub k_surface: usize,
    /// The pore fluid's equation of state (probes' pressure).
    pub eos: PoreEos,
}

impl Plan {
    fn new(cfg: &Config, d: Derived, st: &LoopState) -> Result<Self, RunError> {
        let units = derived::units(cfg, st.fs.rho_liquid)?;
        let n_level = cfg.domain.g_level;
        let dt = units.dt_s();
        // Prototype seconds → LBM steps, at least 1.
        let every = |s: f64| ((s / n_level / dt).round() as u64).max(1);
        let positive = |s: f64| (s > 0.0).then(|| every(s));
        let nz = cfg.domain.nodes[2];
        Ok(Plan {
            motion: derived::base_motion(cfg)?,
            n_level,
            dt,
            total: d.lbm_steps,
            sample_every: every(cfg.probes.interval_s_prototype),
            vtk_every: positive(cfg.output.vtk_interval_s),
            checkpoint_every: positive(cfg.output.checkpoint_interval_s),
            health_every: cfg.run.health_interval_steps as u64,
            limits: Limits {
                mach: cfg.run.mach_limit,
                z_max_m: (nz as f64 - 1.5) * cfg.domain.dx_m,
                g_model_m_s2: n_level * quicksand_dem::G0,
                v_base_max_m_s: d.base_velocity_max_m_s,
            },
            threshold: 0.5 * (st.fs.rho_liquid + st.fs.rho_vapor),
            piezometer: st.fs.piezometer_threshold(),
            k_surface: st.surface_lu.floor() as usize,
            eos: setup::pore_eos(cfg),
            units,
            d,
        })
    }

    /// Prototype metres per lattice unit of length (δx × N).
    fn prototype_m_per_lu(&self) -> f64 {
        self.units.length_to_m(1.0) * self.n_level
    }

    fn time_proto_s(&self, step: u64) -> f64 {
        step as f64 * self.dt * self.n_level
    }
}

/// One writer per quantity, and `bubbles.csv` for a run with bubbles.
struct Writers {
    w: Vec<(Quantity, SeriesWriter)>,
    bubbles: Option<(Vec<bubbles::Band>, SeriesWriter)>,
}

impl Writers {
    /// Fresh series (headers only).
    fn create(out: &Path, st: &LoopState, plan: &Plan) -> Result<Self, RunError> {
        std::fs::create_dir_all(out.join(SERIES_DIR))?;
        let depths = depths(st);
        let mut w = Vec::new();
        for q in Quantity::ALL {
            w.push((q, SeriesWriter::create(&q.path(out), &q.columns(&depths))?));
        }
        let bubbles = bubble_bands(st, plan)
            .map(|b| {
                SeriesWriter::create(&bubbles_path(out), &bubbles::columns(&b)).map(|f| (b, f))
            })
            .transpose()?;
        Ok(Self { w, bubbles })
    }

    /// The series of a resumed run, cut back to `rows` rows each.
    fn resume(out: &Path, st: &LoopState, plan: &Plan) -> Result<Self, RunError> {
        std::fs::create_dir_all(out.join(SERIES_DIR))?;
        let (depths, rows) = (depths(st), st.rows);
        let mut w = Vec::new();
        for q in Quantity::ALL {
            w.push((
                q,
                SeriesWriter::resume_rows(&q.path(out), &q.columns(&depths), rows)?,
            ));
        }
        let bubbles = bubble_bands(st, plan)
            .map(|b| {
                SeriesWriter::resume_rows(&bubbles_path(out), &bubbles::columns(&b), rows)
                    .map(|f| (b, f))
            })
            .transpose()?;
        Ok(Self { w, bubbles })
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

/// What one session of a run carries through its phases.
struct Session<'a> {
    cfg: &'a Config,
    /// The configuration as `config.toml` holds it (checked against every checkpoint).
    config_text: String,
    out: &'a Path,
    wall: Instant,
    /// The newest checkpoint written or resumed from.
    last_checkpoint: Option<PathBuf>,
}

/// A new run of `cfg` into `out`.
pub(crate) fn fresh<L: Lattice, T: Real>(
    cfg: &Config,
    out: &Path,
    progress: &mut dyn FnMut(Progress<'_>),
    control: &Control<'_>,
) -> Result<ScenarioSummary, RunError> {
    let wall = Instant::now();
    let start = epoch_s();
    std::fs::create_dir_all(out)?;
    let config_text = render_commented(cfg);
    // Atomic (like summary.json and run.json): a resume reads it, a crash must not tear it.
    write_atomic(&out.join("config.toml"), config_text.as_bytes())?;
    let d = setup::derive(cfg)?;
    let (mut sys, base, mut st) = set_up::<L, T>(cfg, out, &d, progress, control)?;
    st.start_epoch_s = start;
    let plan = Plan::new(cfg, d, &st)?;
    let mut writers = Writers::create(out, &st, &plan)?;
    let mut pvd = plan
        .vtk_every
        .map(|_| PvdCollection::new(&out.join(VTK_DIR).join("run.pvd")));
    let mut ses = Session {
        cfg,
        config_text,
        out,
        wall,
        last_checkpoint: None,
    };
    let shaking_wall = shake(
        &mut ses,
        &plan,
        &mut sys,
        base,
        &mut st,
        &mut writers,
        pvd.as_mut(),
        progress,
        control,
    )?;
    finish(&ses, &plan, &sys, &st, shaking_wall)
}

/// A run continued from the newest loadable checkpoint of `dir`.
pub(crate) fn resumed<L: Lattice, T: Real>(
    cfg: &Config,
    dir: &Path,
    progress: &mut dyn FnMut(Progress<'_>),
    control: &Control<'_>,
) -> Result<ScenarioSummary, RunError> {
    let wall = Instant::now();
    let config_text = render_commented(cfg);
    let d = setup::derive(cfg)?;
    let gravity = gravity(cfg);
    let mut loaded = None;
    let found = checkpoint::latest_accepted(dir, |_, payload| {
        loaded = Some(state::load::<L, T, RunError>(
            &config_text,
            payload,
            |fs| {
                let units = derived::units(cfg, fs.rho_liquid)?;
                let dem = setup::grain_solver(cfg, &d, gravity, Default::default())?;
                let pot = derived::potential(cfg);
                setup::coupled::<L, T>(cfg, &units, fs, pot, dem, gravity)
            },
        )?);
        Ok(())
    })?;
    let (mut st, mut sys, base) = loaded.ok_or_else(|| {
        RunError::Setup(format!("{}: accepted but not loaded", found.path.display()))
    })?;
    for s in &found.skipped {
        let aside = s.path.with_extension("qsck.rejected");
        let moved = std::fs::rename(&s.path, &aside).is_ok();
        progress(Progress {
            phase: "warning",
            step: 0,
            total: 0,
            message: format!(
                "checkpoint {} refused: {}{}",
                s.path.display(),
                s.reason,
                if moved {
                    format!(" (renamed {})", aside.display())
                } else {
                    String::new()
                }
            ),
        });
    }
    progress(Progress {
        phase: "setup",
        step: st.k,
        total: d.lbm_steps,
        message: format!(
            "resuming from {} (shaking step {})",
            found.path.display(),
            st.k
        ),
    });
    let plan = Plan::new(cfg, d, &st)?;
    if st.k > plan.total {
        return Err(CheckpointError::Rejected {
            path: found.path,
            reason: format!("at shaking step {} of a run of {} steps", st.k, plan.total),
        }
        .into());
    }
    let mut writers = Writers::resume(dir, &st, &plan)?;
    let mut pvd = match plan.vtk_every {
        Some(_) => Some(PvdCollection::resume(
            &dir.join(VTK_DIR).join("run.pvd"),
            plan.time_proto_s(st.k),
        )?),
        None => None,
    };
    st.resumed_from.push(st.k);
    let mut ses = Session {
        cfg,
        config_text,
        out: dir,
        wall,
        last_checkpoint: Some(found.path),
    };
    let shaking_wall = shake(
        &mut ses,
        &plan,
        &mut sys,
        base,
        &mut st,
        &mut writers,
        pvd.as_mut(),
        progress,
        control,
    )?;
    finish(&ses, &plan, &sys, &st, shaking_wall)
}

fn gravity(cfg: &Config) -> FluidGravity {
    if cfg.fluid.fluid_gravity {
        FluidGravity::On
    } else {
        FluidGravity::Off
    }
}

fn depths(st: &LoopState) -> Vec<f64> {
    st.slabs.iter().map(|s| s.depth_m).collect()
}

/// `series/bubbles.csv` of a run directory.
pub(crate) fn bubbles_path(out: &Path) -> PathBuf {
    out.join(SERIES_DIR).join(bubbles::FILE)
}

/// The bubbles' bands, `None` without bubbles.
fn bubble_bands(st: &LoopState, plan: &Plan) -> Option<Vec<bubbles::Band>> {
    let b = bubbles::bands(&st.bubbles, st.surface_lu, plan.prototype_m_per_lu());
    (!b.is_empty()).then_some(b)
}

/// Deposit, fluid, bubbles, equilibration and the probes' initial values.
fn set_up<L: Lattice, T: Real>(
    cfg: &Config,
    out: &Path,
    d: &Derived,
    progress: &mut dyn FnMut(Progress<'_>),
    control: &Control<'_>,
) -> Result<(CoupledSystem<L, T>, u32, LoopState), RunError> {
    let mut log = |phase: &str, message: String| {
        progress(Progress {
            phase,
            step: 0,
            total: 0,
            message,
        })
    };
    for w in &d.warnings {
        log("warning", w.clone());
    }
    // A stop during the set-up ends the run at once: nothing resumable exists before the
    // first shaking step's checkpoint.
    let stopped = |phase: String| RunError::Interrupted {
        step: 0,
        total: d.lbm_steps,
        time_s: 0.0,
        checkpoint: None,
        run_dir: out.to_path_buf(),
        phase,
    };
    let n_level = cfg.domain.g_level;
    let gravity = gravity(cfg);
    let pot = derived::potential(cfg);
    log(
        "setup",
        "measuring the flat-interface coexistence of this fluid".into(),
    );
    let fs = setup::fluid_state::<L>(cfg, pot)?;
    let units = derived::units(cfg, fs.rho_liquid)?;
    log("setup", format!("pluviating {} grains", cfg.grains.count));
    let Some((dem, d_mean)) = setup::deposit(cfg, d, gravity, &|| control.stop_requested())? else {
        return Err(stopped("pluviation".into()));
    };
    if control.stop_requested() {
        return Err(stopped("after the pluviation".into()));
    }
    let (mut sys, base) = setup::coupled::<L, T>(cfg, &units, &fs, pot, dem, gravity)?;
    let (surface0, top_set) = probes::surface_m(&sys.dem, d_mean);
    let surface_lu = units.length_to_lu(surface0) + 0.5;
    let (s_placed, bubbles) = setup::place_bubbles(cfg, &mut sys, &fs, surface_lu)?;
    // The bubbles replaced liquid by vapour on purpose: the mass drift starts here.
    sys.reset_mass_reference();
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
        if control.stop_requested() {
            return Err(stopped(format!("equilibration step {k} of {eq}")));
        }
        sys.step()?;
        // Gas bubbles: the liquid back at the top's pressure every tenth of the
        // equilibration up to 3/4 of it (the deposit cannot drain what the bubbles'
        // settling changed; each reset compresses them a little more).
        if sys.fluid.has_gas()
            && !bubbles.is_empty()
            && eq >= 10
            && (k + 1) % (eq / 10) == 0
            && 4 * (k + 1) <= 3 * eq
        {
            let r = setup::reset_liquid(&mut sys, &fs);
            sys.reset_mass_reference();
            progress(Progress {
                phase: "setup",
                step: k + 1,
                total: eq,
                message: format!(
                    "step {}: the bulk liquid reset to the top's density ({} nodes; |Δρ|/ρ mean {:.2e}, largest {:.2e})",
                    k + 1,
                    r.nodes,
                    r.mean_change,
                    r.max_change
                ),
            });
        }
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
    let eos = setup::pore_eos(cfg);
    let (owner, rho) = (sys.fluid.owner(), sys.fluid.density());
    let s_start = saturation(owner, rho, grid, 1, k_surface, threshold).0;

    // Probes and their initial values.
    let (surface, _) = probes::surface_m(&sys.dem, d_mean);
    let thickness = cfg.probes.slab_diameters * d_mean;
    let depths = &cfg.probes.depths_m_prototype;
    let mut slabs = probes::slabs(&sys.dem, depths, n_level, surface, thickness, &units);
    for sl in slabs.iter_mut() {
        sl.u0_pa = probes::liquid_pressure_pa(
            owner,
            rho,
            grid,
            sl.k0,
            sl.k1,
            fs.piezometer_threshold(),
            eos.at(&sys.fluid),
            &units,
        );
        sl.sigma_v0_pa = quicksand_dem::measure::stress::slab_stress(&sys.dem, sl.z0, sl.z1)[2][2];
        sl.s0 = saturation(owner, rho, grid, sl.k0, sl.k1, threshold).0;
        if sl.sigma_v0_pa.is_nan() || sl.sigma_v0_pa <= 0.0 || sl.grains.is_empty() {
            return Err(RunError::Setup(format!(
                "probe at {} m (prototype) lies outside the deposit (surface at {:.2} m prototype depth 0): \
                 choose probes.depths_m_prototype within the deposit",
                sl.depth_m,
                surface * n_level
            )));
        }
    }
    let lines = profile::profile(
        &sys.dem,
        &profile::FluidView {
            grid,
            owner,
            rho,
            liquid_above: fs.piezometer_threshold(),
            gas_below: threshold,
            pressure: eos.at(&sys.fluid),
            dissolved: eos.gas_share_at(&sys.fluid),
        },
        &units,
        surface,
    );
    profile::write_csv(&out.join(PROFILE_FILE), &lines)?;
    let st = LoopState {
        fs,
        d_mean_m: d_mean,
        surface_lu,
        s_placed,
        s_start,
        bubbles,
        top_set,
        peaks: vec![Peak::START; slabs.len()],
        slabs,
        warnings: d.warnings.clone(),
        k: 0,
        tracker: Tracker::new(&sys.dem),
        settlement_m: 0.0,
        mass_drift: 0.0,
        s_total: s_start,
        rows: 0,
        start_epoch_s: 0.0,
        wall_before_s: 0.0,
        shaking_wall_before_s: 0.0,
        resumed_from: Vec::new(),
    };
    Ok((sys, base, st))
}

/// Writes the checkpoint of the current state and prunes the old ones.
fn write_checkpoint<L: Lattice, T: Real>(
    ses: &mut Session<'_>,
    sys: &CoupledSystem<L, T>,
    st: &LoopState,
    shaking_wall: f64,
) -> Result<(), RunError> {
    // The wall times as they will stand for the session that resumes from here.
    let mut saved = st.clone();
    saved.wall_before_s += ses.wall.elapsed().as_secs_f64();
    saved.shaking_wall_before_s += shaking_wall;
    let payload = state::save(&ses.config_text, &saved, sys);
    let path = checkpoint::write_checkpoint(ses.out, st.k, &payload)?;
    checkpoint::prune(ses.out, ses.cfg.output.checkpoints_kept)?;
    ses.last_checkpoint = Some(path);
    Ok(())
}

/// The shaking loop, from step `st.k` to the end of the motion. Returns the wall-clock
/// seconds it took in this session.
#[allow(clippy::too_many_arguments)]
fn shake<L: Lattice, T: Real>(
    ses: &mut Session<'_>,
    plan: &Plan,
    sys: &mut CoupledSystem<L, T>,
    base: u32,
    st: &mut LoopState,
    writers: &mut Writers,
    mut pvd: Option<&mut PvdCollection>,
    progress: &mut dyn FnMut(Progress<'_>),
    control: &Control<'_>,
) -> Result<f64, RunError> {
    let shaking_start = Instant::now();
    let total = plan.total;
    let mut last_sample = Instant::now();
    let mut last_step = st.k;
    let due = |every: Option<u64>, step: u64| every.is_some_and(|e| step.is_multiple_of(e));
    while st.k < total {
        let step = st.k + 1;
        let stop = control.stop_requested() || control.stop_after_steps.is_some_and(|n| step >= n);
        let last = step == total;
        let sample = step.is_multiple_of(plan.sample_every) || last;
        let checkpoint = due(plan.checkpoint_every, step) || last || stop;
        let check = sample || checkpoint || step.is_multiple_of(plan.health_every);

        let t_model = (st.k as f64 + 0.5) * plan.dt;
        let v = plan.motion.velocity_model_m_s(t_model);
        sys.fluid.set_body_motion(
            base,
            BodyMotion {
                velocity: [plan.units.velocity_to_lu(v), 0.0, 0.0],
                ..BodyMotion::STATIC
            },
        );
        sys.dem.set_wall_velocity(0, [v, 0.0, 0.0])?;
        // Moments do not change the populations, only record ρ and u: checking more
        // often than sampling leaves the results bit for bit the same.
        if check {
            sys.step_with_moments()?;
        } else {
            sys.step()?;
        }
        st.k = step;
        let t_proto = plan.time_proto_s(step);
        let health = if check {
            Some(
                health::check(sys, &plan.limits).map_err(|what| RunError::Unstable {
                    step,
                    time_s: t_proto,
                    what,
                    checkpoint: ses.last_checkpoint.clone(),
                })?,
            )
        } else {
            None
        };
        if let (true, Some(h)) = (sample, health) {
            let rate = (step - last_step) as f64 / last_sample.elapsed().as_secs_f64().max(1e-9);
            last_sample = Instant::now();
            last_step = step;
            let samples = record(plan, sys, st, writers, h, rate, t_proto)?;
            if let (Some(every), Some(pvd)) = (plan.vtk_every, pvd.as_deref_mut()) {
                let se = plan.sample_every;
                if step.is_multiple_of((every / se * se).max(se)) {
                    write_vtk(
                        ses.out,
                        sys,
                        &plan.units,
                        plan.eos.at(&sys.fluid),
                        plan.threshold,
                        step,
                        t_proto,
                        pvd,
                    )?;
                }
            }
            progress(Progress {
                phase: "shake",
                step,
                total,
                message: format!(
                    "t = {t_proto:.2} s, r_u = [{}], S = {:.3}",
                    samples
                        .iter()
                        .map(|s| format!("{:.2}", s.ru))
                        .collect::<Vec<_>>()
                        .join(", "),
                    st.s_total
                ),
            });
        }
        if checkpoint {
            write_checkpoint(ses, sys, st, shaking_start.elapsed().as_secs_f64())?;
        }
        if stop && !last {
            return Err(RunError::Interrupted {
                step,
                total,
                time_s: t_proto,
                checkpoint: ses.last_checkpoint.clone(),
                run_dir: ses.out.to_path_buf(),
                phase: "shaking".into(),
            });
        }
    }
    Ok(shaking_start.elapsed().as_secs_f64())
}

/// Samples the probes at the current step, streams one row to every series and updates
/// the loop's extremes; returns the samples (for the progress line).
fn record<L: Lattice, T: Real>(
    plan: &Plan,
    sys: &CoupledSystem<L, T>,
    st: &mut LoopState,
    writers: &mut Writers,
    h: Health,
    rate: f64,
    t_proto: f64,
) -> Result<Vec<Sample>, RunError> {
    let n_level = plan.n_level;
    st.tracker
        .update(&sys.dem, plan.sample_every as f64 * plan.dt);
    let grid = sys.fluid.grid();
    let rho = sys.fluid.density();
    let owner = sys.fluid.owner();
    let threshold = plan.threshold;
    let samples: Vec<Sample> = st
        .slabs
        .iter()
        .map(|sl| {
            let u = probes::liquid_pressure_pa(
                owner,
                rho,
                grid,
                sl.k0,
                sl.k1,
                plan.piezometer,
                plan.eos.at(&sys.fluid),
                &plan.units,
            );
            let s = saturation(owner, rho, grid, sl.k0, sl.k1, threshold).0;
            probes::sample(sl, &sys.dem, &st.tracker, u, s, n_level)
        })
        .collect();
    st.s_total = saturation(owner, rho, grid, 1, plan.k_surface, threshold).0;
    st.settlement_m = -n_level
        * st.top_set
            .iter()
            .map(|&i| st.tracker.disp[i][2])
            .sum::<f64>()
        / st.top_set.len().max(1) as f64;
    st.mass_drift = sys.mass_drift();
    let col = |f: &dyn Fn(&Sample) -> f64| -> Vec<f64> { samples.iter().map(f).collect() };
    let motion = &plan.motion;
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
    writers.push(Quantity::Settlement, t_proto, &[st.settlement_m])?;
    writers.push(Quantity::Acceleration, t_proto, &col(&|s| s.accel_g))?;
    let mut sat = col(&|s| s.saturation);
    sat.push(st.s_total);
    writers.push(Quantity::Saturation, t_proto, &sat)?;
    let mut cn = col(&|s| s.cn);
    cn.extend(col(&|s| s.cn_mech));
    writers.push(Quantity::Coordination, t_proto, &cn)?;
    writers.push(
        Quantity::Health,
        t_proto,
        &[st.mass_drift, h.mach, h.kinetic_energy_j, rate],
    )?;
    if let Some((bands, w)) = writers.bubbles.as_mut() {
        let f = bubbles::FluidFields {
            grid,
            owner,
            rho,
            gas: sys.fluid.gas_density(),
            pressure_at: plan.eos.at(&sys.fluid),
        };
        let readings: Vec<_> = bands
            .iter()
            .map(|&b| bubbles::read(b, &f, &st.fs))
            .collect();
        let l = plan.prototype_m_per_lu();
        let row = bubbles::row(
            &readings,
            bubbles::total_gas(&f),
            l * l * l,
            plan.units.pressure_to_pa(1.0),
        );
        w.push(t_proto, &row)?;
    }
    st.rows += 1;
    for ((p, s), sl) in st.peaks.iter_mut().zip(&samples).zip(&st.slabs) {
        p.ru_max = p.ru_max.max(s.ru);
        p.accel_max_g = p.accel_max_g.max(s.accel_g.abs());
        p.cn_min = p.cn_min.min(s.cn);
        p.stress_ratio_min = p
            .stress_ratio_min
            .min(s.sigma_zz_kpa * 1e3 / sl.sigma_v0_pa);
    }
    Ok(samples)
}

/// G_0, V_s and f_0 from the run's τ–γ series ([`super::small_strain`]) and from its
/// transfer function base → probes ([`super::transfer`]): the τ–γ fit window
/// is the ramped sine's steady part (the whole record otherwise); the deposit's height is
/// its surface after pluviation, × N; its saturated density ρ_s (1 − n) + ρ_f n S with the
/// porosity n of the grains below that surface and the saturation S placed.
fn small_strain_of<L: Lattice, T: Real>(
    cfg: &Config,
    out: &Path,
    sys: &CoupledSystem<L, T>,
    st: &LoopState,
    units: &Units,
) -> Option<super::small_strain::SmallStrain> {
    use crate::output::series::{names, Series};
    let tau = Series::read(&Quantity::ShearStress.path(out)).ok()?;
    let gamma = Series::read(&Quantity::ShearStrain.path(out)).ok()?;
    let m = &cfg.motion;
    let window = if m.kind == "ramped-sine" {
        [
            m.ramp_up_s_prototype,
            m.ramp_up_s_prototype + m.hold_s_prototype,
        ]
    } else {
        [f64::NEG_INFINITY, f64::INFINITY]
    };
    let height_model = units.length_to_m(st.surface_lu - 0.5);
    let p = sys.dem.particles();
    let solid: f64 = (0..p.len())
        .filter(|&i| p.x[i][2] < height_model)
        .map(|i| p.volume(i))
        .sum();
    let grid = sys.fluid.grid();
    let area = units.length_to_m(grid.nx as f64) * units.length_to_m(grid.ny as f64);
    let n = 1.0 - solid / (area * height_model);
    let rho = cfg.grains.density_kg_m3 * (1.0 - n) + cfg.fluid.density_kg_m3 * n * st.s_placed;
    let probes: Vec<(f64, &[f64], &[f64])> = tau
        .probe_columns(names::TAU_XZ)
        .into_iter()
        .filter_map(|(d, i)| {
            let (_, j) = gamma
                .probe_columns(names::GAMMA)
                .into_iter()
                .find(|(dg, _)| *dg == d)?;
            Some((d, tau.values[i].as_slice(), gamma.values[j].as_slice()))
        })
        .collect();
    let rows = tau.time_s.len().min(gamma.time_s.len());
    let height_m = height_model * cfg.domain.g_level;
    let transfer = match (
        Series::read(&Quantity::Motion.path(out)),
        Series::read(&Quantity::Acceleration.path(out)),
    ) {
        (Ok(m), Ok(a)) => super::transfer::from_series(&m, &a, height_m, rho),
        _ => None,
    };
    super::small_strain::estimate(&tau.time_s[..rows], &probes, window, height_m, rho)
        .map(|s| super::small_strain::SmallStrain { transfer, ..s })
}

/// `summary.json`, `run.json` and the figures.
fn finish<L: Lattice, T: Real>(
    ses: &Session<'_>,
    plan: &Plan,
    sys: &CoupledSystem<L, T>,
    st: &LoopState,
    shaking_wall: f64,
) -> Result<ScenarioSummary, RunError> {
    let (cfg, out) = (ses.cfg, ses.out);
    let wall_s = st.wall_before_s + ses.wall.elapsed().as_secs_f64();
    let shake_wall = st.shaking_wall_before_s + shaking_wall;
    let summary = ScenarioSummary {
        name: cfg.name.clone(),
        target_saturation: cfg.bubbles.target_saturation,
        achieved_saturation: st.s_placed,
        saturation_drift_before_shaking: st.s_start - st.s_placed,
        final_saturation: st.s_total,
        wall_s,
        lbm_steps: plan.total,
        probes: st
            .slabs
            .iter()
            .zip(&st.peaks)
            .map(|(sl, p)| ProbeSummary {
                depth_m: sl.depth_m,
                peak_ru: p.ru_max,
                min_effective_stress_ratio: p.stress_ratio_min,
                min_coordination_number: p.cn_min,
                final_settlement_m: st.settlement_m,
                peak_accel_g: p.accel_max_g,
                initial_effective_stress_kpa: sl.sigma_v0_pa / 1e3,
            })
            .collect(),
        final_settlement_m: st.settlement_m,
        mass_drift: st.mass_drift,
        forcing: cfg.fluid.forcing.clone(),
        collision: cfg.fluid.collision.clone(),
        fluid: st.fs,
        bubbles: st.bubbles.len(),
        grains: sys.dem.len(),
        small_strain: small_strain_of(cfg, out, sys, st, &plan.units),
    };
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&summary)
            .expect("plain data")
            .as_bytes(),
    )?;
    let mut warnings = st.warnings.clone();
    let label = format!("S = {:.0} %", 100.0 * cfg.bubbles.target_saturation);
    if cfg.output.figures {
        if let Err(e) = figures::draw_run(out, &label) {
            warnings.push(format!("figures: {e}"));
        }
    }
    let total = plan.total;
    let grid = sys.fluid.grid();
    let run_json = serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "git_revision": git_revision(),
        "host": host(),
        // The run's pool (run.threads, 0 resolved to the cores used).
        "threads": rayon::current_num_threads(),
        "start_epoch_s": st.start_epoch_s,
        "end_epoch_s": epoch_s(),
        "lbm_steps": total,
        "equilibration_steps": cfg.run.equilibration_steps,
        "resumed_from_steps": st.resumed_from,
        "wall_s": wall_s,
        "shaking_wall_s": shake_wall,
        "lbm_steps_per_s": total as f64 / shake_wall.max(1e-9),
        "mlups": (total as f64 * grid.n() as f64) / shake_wall.max(1e-9) / 1e6,
        "forcing_scheme": cfg.fluid.forcing,
        "collision": cfg.fluid.collision,
        "lattice": L::NAME,
        "precision": T::NAME,
        "fluid_state": st.fs,
        "derived": plan.d,
        "bubbles": st.bubbles.iter().map(|(c, r)| serde_json::json!({"center_lu": c, "radius_lu": r})).collect::<Vec<_>>(),
        "bubble_kind": cfg.bubbles.kind,
        // With gas: G_wg and the gas mass at the end (lattice units; covered nodes take
        // theirs with them, refilled ones get the local composition).
        "gas": sys.fluid.params().shan_chen.and_then(|s| s.gas).map(|g| serde_json::json!({
            "g_wg": g.g_wg,
            "mass_end_lu": sys.fluid.gas_mass(),
        })),
        "saturation": {"target": cfg.bubbles.target_saturation, "placed": st.s_placed, "start_of_shaking": st.s_start, "end": st.s_total},
        "mass_drift": st.mass_drift,
        // Where this process's coupled steps spent their wall time (equilibration and
        // shaking; `quicksand_coupling::StageTimes`): what is left of wall_s is the
        // deposit, the set-up's own passes, the probes and the outputs.
        "stage_times_s": stage_times_json(sys.times()),
        "warnings": warnings,
    });
    write_atomic(
        &out.join("run.json"),
        serde_json::to_string_pretty(&run_json)
            .expect("plain data")
            .as_bytes(),
    )?;
    Ok(summary)
}

/// The coupled step's stage times (s) as JSON, with their sum.
fn stage_times_json(t: &quicksand_coupling::StageTimes) -> serde_json::Value {
    serde_json::json!({
        "lbm": t.lbm,
        "bounce_back": t.bounce_back,
        "mapping": t.mapping,
        "momentum_exchange": t.momentum_exchange,
        "dem": t.dem,
        "total": t.total(),
    })
}
