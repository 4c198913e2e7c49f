//! `quicksand run`: one shaking scenario end to end (issue 5; SPEC §4, §6.3), and its
//! reliability (issue 8; SPEC §8).
//!
//! Set-up (deposit → fluid → bubbles → equilibration, [`setup`]), then the shaking loop
//! ([`shake`]): each LBM step the base wall (DEM floor and the fluid's floor layer) moves
//! with the base velocity, the coupled step runs, and at the probe interval the
//! measurements are streamed to `series/*.csv`. At the end: `summary.json`, `run.json`,
//! figures.
//!
//! Reliability:
//! - every `run.health_interval_steps`, every probe sample and before every checkpoint the
//!   state is checked ([`health`]); a failure stops the run with [`RunError::Unstable`]
//!   naming the step, time, place and quantity, and no checkpoint of the bad state is
//!   written, so the last good one is kept;
//! - checkpoints (`checkpoints/ckpt_<step>.qsck`, [`crate::checkpoint`]) are written every
//!   `output.checkpoint_interval_s`, at the end, and when the run is stopped; the payload
//!   is the coupled system's state and the loop's ([`state`]);
//! - a [`Control`] stop flag (raised by the binary on SIGINT/SIGTERM) ends the run after
//!   the current step with a checkpoint: [`RunError::Interrupted`];
//! - [`resume`] continues a run directory from its newest loadable checkpoint (older ones
//!   are used when newer ones are damaged, with the reason), cutting every series back to
//!   the rows the checkpoint counted, so the finished series are byte-identical to an
//!   uninterrupted run's;
//! - a run holds the lock of its directory (`DIR/.lock`, [`lock`]) from its start to its
//!   end, so a second run or resume into the same directory is refused
//!   ([`RunError::Locked`]) before it writes anything.

pub mod bubbles;
mod health;
mod lock;
pub mod measure;
mod probes;
pub mod profile;
mod setup;
mod shake;
pub mod small_strain;
mod state;
pub mod transfer;

pub use health::KE_FACTOR;
pub use lock::LOCK_FILE;
pub use probes::{Sample, Slab};
pub use setup::{saturation, FluidState};

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;
use thiserror::Error;

use quicksand_coupling::{CoupledSystem, CouplingError};
use quicksand_dem::DemError;
use quicksand_lbm::boundary::FLUID;
use quicksand_lbm::{Lattice, LatticeKind, LbmError, Real};

use crate::checkpoint::CheckpointError;
use crate::config::{load_str, Config, ConfigError};
use crate::output::vtk::{
    write_fluid_vti, write_grains_vtp, FluidFrame, GrainFrame, PvdCollection,
};
use crate::output::OutputError;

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
    #[error("checkpoint: {0}")]
    Checkpoint(#[from] CheckpointError),
    #[error("{0}")]
    Io(#[from] std::io::Error),
    #[error("set-up: {0}")]
    Setup(String),
    /// Another process holds the run directory's lock (see [`LOCK_FILE`]).
    #[error("{}", locked(.dir, .holder))]
    Locked {
        dir: PathBuf,
        /// What the lock file says about its holder ("pid N on HOST"), or empty.
        holder: String,
    },
    /// The run became unstable; the message names the step, time, place and quantity, and
    /// the last good checkpoint (none of the bad state is written).
    #[error("unstable at LBM step {step} (prototype t = {time_s:.4} s): {what}; {}", last_good(.checkpoint.as_deref()))]
    Unstable {
        step: u64,
        time_s: f64,
        what: String,
        /// The newest checkpoint written or resumed from, all of good states.
        checkpoint: Option<PathBuf>,
    },
    /// The run was stopped through [`Control`] (a signal, or a step limit) after finishing
    /// a step; with a checkpoint when it got as far as shaking. A stop during the set-up
    /// ends it at once, with nothing resumable written.
    #[error("{}", interrupted(*.step, *.total, *.time_s, .checkpoint.as_deref(), .run_dir, .phase))]
    Interrupted {
        /// Shaking steps done (0 when stopped during the set-up).
        step: u64,
        total: u64,
        time_s: f64,
        checkpoint: Option<PathBuf>,
        run_dir: PathBuf,
        /// What the run was doing: "shaking", or the set-up's phase.
        phase: String,
    },
}

fn last_good(ckpt: Option<&Path>) -> String {
    match ckpt {
        Some(p) => format!("the last good checkpoint is {}", p.display()),
        None => "no checkpoint was written before (see output.checkpoint_interval_s)".into(),
    }
}

fn locked(dir: &Path, holder: &str) -> String {
    let who = if holder.is_empty() {
        "another process".to_string()
    } else {
        format!("another process ({holder})")
    };
    format!(
        "the run directory {} is in use: {who} holds its lock {}; wait for that run to end, \
         stop it (Ctrl-C writes a checkpoint) or choose another --out. The lock is released \
         by the kernel when its process ends, even by a crash, so a {LOCK_FILE} file left \
         behind never blocks a run",
        dir.display(),
        dir.join(LOCK_FILE).display()
    )
}

fn interrupted(
    step: u64,
    total: u64,
    time_s: f64,
    ckpt: Option<&Path>,
    dir: &Path,
    phase: &str,
) -> String {
    match ckpt {
        Some(p) => format!(
            "stopped after LBM step {step} of {total} (prototype t = {time_s:.4} s); checkpoint {}; \
             continue with `quicksand run --resume {}`",
            p.display(),
            dir.display()
        ),
        None => format!(
            "stopped during the set-up ({phase}), before shaking began: nothing resumable was written \
             in {} (the first checkpoint comes with the first shaking step); run the scenario again \
             to start over",
            dir.display()
        ),
    }
}

/// How a run can be stopped from outside, beyond its configuration.
#[derive(Debug, Clone, Copy, Default)]
pub struct Control<'a> {
    /// When raised (e.g. by a SIGINT/SIGTERM handler), the run finishes the current LBM
    /// step, writes a checkpoint and its outputs, and returns [`RunError::Interrupted`].
    /// Checked before every shaking step; during the set-up (every millisecond of model
    /// time of the pluviation, between its phases and before every equilibration step) it
    /// ends the run at once, without a checkpoint.
    pub stop: Option<&'a AtomicBool>,
    /// Stop as if `stop` were raised once this many shaking steps are done (tests, and
    /// running a long scenario in pieces).
    pub stop_after_steps: Option<u64>,
}

impl Control<'_> {
    fn stop_requested(&self) -> bool {
        self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
    }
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
    /// G_0, V_s and f_0 from the τ–γ histories (paper §4.1; meaningful for the
    /// small-amplitude `resonance` scenario), when the probes recorded strain.
    pub small_strain: Option<small_strain::SmallStrain>,
}

/// Runs `cfg` into directory `out`, reporting progress through `progress`.
pub fn run(
    cfg: &Config,
    out: &Path,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
) -> Result<ScenarioSummary, RunError> {
    run_with_control(cfg, out, progress, &Control::default())
}

/// As [`run`], stoppable through `control`. The whole run works in a pool of
/// `run.threads` threads (`progress` is called from one of them).
pub fn run_with_control(
    cfg: &Config,
    out: &Path,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
    control: &Control<'_>,
) -> Result<ScenarioSummary, RunError> {
    std::fs::create_dir_all(out)?;
    let _lock = take_lock(out, progress)?;
    let kind = LatticeKind::parse(&cfg.fluid.lattice).expect("validated");
    pool(cfg.run.threads)?.install(|| {
        quicksand_lbm::with_lattice!(kind, L => match cfg.fluid.precision.as_str() {
            "f32" => shake::fresh::<L, f32>(cfg, out, progress, control),
            _ => shake::fresh::<L, f64>(cfg, out, progress, control),
        })
    })
}

/// Continues the run in `dir` (its `config.toml` and newest loadable checkpoint; damaged
/// newer ones are skipped, reported as warnings and renamed `*.rejected`), stoppable
/// through `control` like [`run_with_control`]. The series are cut back to the rows the
/// checkpoint counted and continued, so a resumed run's series equal an uninterrupted one's.
pub fn resume(
    dir: &Path,
    progress: &mut (dyn FnMut(Progress<'_>) + Send),
    control: &Control<'_>,
) -> Result<ScenarioSummary, RunError> {
    let path = dir.join("config.toml");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        RunError::Setup(format!(
            "cannot resume {}: {}: {e} (is it a run directory?)",
            dir.display(),
            path.display()
        ))
    })?;
    let cfg = load_str(&text, &[]).map_err(|e| {
        RunError::Setup(format!(
            "cannot resume {}: {}: {e}",
            dir.display(),
            path.display()
        ))
    })?;
    // Locked only once it is known to be a run directory (no `.lock` left in a mistyped
    // directory), and before anything in it is renamed, cut back or written.
    let _lock = take_lock(dir, progress)?;
    let kind = LatticeKind::parse(&cfg.fluid.lattice).expect("validated");
    pool(cfg.run.threads)?.install(|| {
        quicksand_lbm::with_lattice!(kind, L => match cfg.fluid.precision.as_str() {
            "f32" => shake::resumed::<L, f32>(&cfg, dir, progress, control),
            _ => shake::resumed::<L, f64>(&cfg, dir, progress, control),
        })
    })
}

/// The run's worker pool: `threads` threads, 0 meaning rayon's default (all cores, or
/// `RAYON_NUM_THREADS` when set). Every parallel loop of the run executes in it, and
/// `run.json` records its size.
fn pool(threads: usize) -> Result<rayon::ThreadPool, RunError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| {
            RunError::Setup(format!(
                "run.threads = {threads}: cannot start the worker threads: {e}"
            ))
        })
}

/// The lock of run directory `dir`, held until the returned guard is dropped.
fn take_lock(
    dir: &Path,
    progress: &mut dyn FnMut(Progress<'_>),
) -> Result<Option<lock::RunLock>, RunError> {
    let (guard, warning) = lock::RunLock::acquire(dir)?;
    if let Some(message) = warning {
        progress(Progress {
            phase: "warning",
            step: 0,
            total: 0,
            message,
        });
    }
    Ok(guard)
}

fn epoch_s() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// The commit checked out in the working directory's repository, abbreviated to 7 hex
/// digits (as `git rev-parse --short HEAD` usually prints it), or "unknown": read from
/// the repository's files (`HEAD`, the branch's ref or `packed-refs`; a worktree's
/// `.git` file and `commondir` followed), once per process. Not by running `git`: a
/// child process holds a copy of every open file of its parent until it executes, the
/// run-directory locks included (`lock`), so a run that released its directory's lock
/// while another thread spawned `git` could find the directory still locked when it took
/// the lock again at once (seen with the runs of many tests in one process, session 32).
fn git_revision() -> String {
    static REVISION: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    REVISION
        .get_or_init(|| head_commit().unwrap_or_else(|| "unknown".into()))
        .clone()
}

/// [`git_revision`]'s lookup: the full hash of HEAD, cut to 7 digits.
fn head_commit() -> Option<String> {
    let cwd = std::env::current_dir().ok()?;
    let dot_git = cwd
        .ancestors()
        .map(|d| d.join(".git"))
        .find(|p| p.exists())?;
    let git_dir = if dot_git.is_file() {
        let text = std::fs::read_to_string(&dot_git).ok()?;
        let target = text.trim().strip_prefix("gitdir:")?.trim();
        dot_git.parent()?.join(target)
    } else {
        dot_git
    };
    let common = match std::fs::read_to_string(git_dir.join("commondir")) {
        Ok(c) => git_dir.join(c.trim()),
        Err(_) => git_dir.clone(),
    };
    let head = std::fs::read_to_string(git_dir.join("HEAD")).ok()?;
    let hash = match head.trim().strip_prefix("ref:") {
        None => head.trim().to_string(),
        Some(name) => {
            let name = name.trim();
            [&git_dir, &common]
                .iter()
                .find_map(|d| std::fs::read_to_string(d.join(name)).ok())
                .map(|h| h.trim().to_string())
                .or_else(|| {
                    let packed = std::fs::read_to_string(common.join("packed-refs")).ok()?;
                    packed.lines().find_map(|l| {
                        let (h, n) = l.split_once(' ')?;
                        (n.trim() == name).then(|| h.to_string())
                    })
                })?
        }
    };
    let ok = hash.len() >= 7 && hash.bytes().all(|b| b.is_ascii_hexdigit());
    ok.then(|| hash[..7].to_string())
}

fn host() -> String {
    std::fs::read_to_string("/etc/hostname")
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|_| "unknown".into())
}

#[allow(clippy::too_many_arguments)]
fn write_vtk<L: Lattice, T: Real>(
    out: &Path,
    sys: &CoupledSystem<L, T>,
    units: &quicksand_lbm::units::Units,
    pressure_at: impl Fn(usize) -> f64,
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
    let pres: Vec<f64> = (0..rho.len())
        .map(|id| units.pressure_to_pa(pressure_at(id)))
        .collect();
    let vel: Vec<[f64; 3]> = sys
        .fluid
        .velocity()
        .iter()
        .map(|u| u.map(|c| units.velocity_to_m_s(c)))
        .collect();
    let phase: Vec<u8> = rho.iter().map(|&r| (r > threshold) as u8).collect();
    let solid: Vec<u8> = owner.iter().map(|&o| (o != FLUID) as u8).collect();
    let gas: Option<Vec<f64>> = sys
        .fluid
        .gas_density()
        .map(|g| g.iter().map(|&r| units.density_to_kg_m3(r)).collect());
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
            gas_density: gas.as_deref(),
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

#[cfg(test)]
mod tests {
    /// Read from the repository's files, HEAD's commit is the one `git` names (when this
    /// test runs inside a checkout with `git` installed, as the repository's CI does; no
    /// test of this binary holds a run-directory lock, so spawning `git` here is safe).
    #[test]
    fn head_commit_is_the_one_git_names() {
        let Ok(out) = std::process::Command::new("git")
            .args(["rev-parse", "HEAD"])
            .output()
        else {
            return;
        };
        if !out.status.success() {
            return;
        }
        let full = String::from_utf8_lossy(&out.stdout).trim().to_string();
        assert_eq!(super::head_commit().as_deref(), Some(&full[..7]));
    }
}
