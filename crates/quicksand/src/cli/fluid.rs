//! `verify coexistence|laplace|poiseuille|taylor-green|gas-bubble` and `bench lbm`: flags, their
//! validation, and dispatch into quicksand-lbm.

use anyhow::bail;
use clap::{Args, Subcommand};
use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::verify::{coexistence, gas_bubble, laplace, poiseuille, taylor_green};
use quicksand_lbm::{collision::MAGIC_DEFAULT, Collision, Forcing, LatticeKind, Precision};
use quicksand_report::Report;

#[derive(Subcommand)]
pub enum FluidCase {
    /// Flat liquid–vapour slab: bulk densities vs mean-field coexistence.
    Coexistence(CoexistenceArgs),
    /// Vapour bubbles of several radii: Laplace's law ΔP = 2σ/R, σ vs the flat interface.
    Laplace(LaplaceArgs),
    /// Body-force-driven channel flow between halfway bounce-back walls.
    Poiseuille(PoiseuilleArgs),
    /// Decay of a 3-D Taylor–Green vortex: measured viscosity vs c_s²(τ − ½).
    TaylorGreen(TaylorGreenArgs),
    /// Water with a non-condensable gas: a gas bubble under a constant-pressure top keeps
    /// its size (the vapour bubble condenses) and follows Boyle when compressed.
    GasBubble(GasBubbleArgs),
}

#[derive(Args)]
pub struct GasBubbleArgs {
    /// Column width (nodes).
    #[arg(long, default_value_t = 24)]
    pub nx: usize,
    /// Column height (nodes).
    #[arg(long, default_value_t = 48)]
    pub nz: usize,
    /// Initial bubble radius (nodes).
    #[arg(long, default_value_t = 7.0)]
    pub radius: f64,
    /// Water–gas cross repulsion G_wg.
    #[arg(long, default_value_t = 5.0)]
    pub g_wg: f64,
    /// BGK relaxation time of both components.
    #[arg(long, default_value_t = 1.0)]
    pub tau: f64,
    /// Steps of each of the three phases.
    #[arg(long, default_value_t = 4000)]
    pub steps: usize,
}

/// Shan–Chen flags shared by the multiphase cases.
#[derive(Args)]
pub struct ShanChenArgs {
    /// Interaction strength G (< 0; below −4 for the exp potential).
    #[arg(long, allow_hyphen_values = true)]
    pub g: Option<f64>,
    /// Pseudopotential: exp (ψ = 1 − e^(−ρ)), vdw, cs or pr (EOS-based, Yuan & Schaefer).
    #[arg(long, default_value = "exp")]
    pub potential: String,
    /// T/T_c of an EOS-based potential (default: vdw 0.55, cs 0.7, pr 0.8).
    #[arg(long)]
    pub t_over_tc: Option<f64>,
    /// Forcing scheme: guo, shift or edm.
    #[arg(long, default_value = "guo")]
    pub forcing: String,
    /// BGK relaxation time τ (> 0.5).
    #[arg(long, default_value_t = 1.0)]
    pub tau: f64,
    /// Lattice: d3q15, d3q19 or d3q27.
    #[arg(long, default_value = "d3q15")]
    pub lattice: String,
    /// Storage precision of the populations: f32 or f64 (f32: moments and forces in f64, the relaxation in f32).
    #[arg(long, default_value = "f64")]
    pub precision: String,
}

#[derive(Args)]
pub struct CoexistenceArgs {
    #[command(flatten)]
    pub sc: ShanChenArgs,
    /// Box length across the two interfaces (nodes, >= 32).
    #[arg(long, default_value_t = 128)]
    pub nz: usize,
    /// Step cap.
    #[arg(long, default_value_t = 200_000)]
    pub max_steps: u64,
}

#[derive(Args)]
pub struct LaplaceArgs {
    #[command(flatten)]
    pub sc: ShanChenArgs,
    /// Box side N (N³ nodes).
    #[arg(long, default_value_t = 100)]
    pub n: usize,
    /// Initial bubble radii, comma-separated (nodes).
    #[arg(long, default_value = "20,25,30,35,40")]
    pub radii: String,
    /// Step cap per bubble.
    #[arg(long, default_value_t = 2000)]
    pub max_steps: u64,
}

#[derive(Args)]
pub struct PoiseuilleArgs {
    /// Collision operator: bgk or trt.
    #[arg(long, default_value = "trt")]
    pub collision: String,
    /// Relaxation time τ (> 0.5).
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    pub tau: f64,
    /// Channel width in nodes.
    #[arg(long, default_value_t = 16)]
    pub n: usize,
    /// TRT magic parameter Λ.
    #[arg(long, default_value_t = MAGIC_DEFAULT)]
    pub magic: f64,
    /// Lattice: d3q15, d3q19 or d3q27.
    #[arg(long, default_value = "d3q15")]
    pub lattice: String,
    /// Storage precision of the populations: f32 or f64 (f32: moments and forces in f64, the relaxation in f32).
    #[arg(long, default_value = "f64")]
    pub precision: String,
}

#[derive(Args)]
pub struct TaylorGreenArgs {
    /// Relaxation time τ (> 0.5).
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    pub tau: f64,
    /// Box side in nodes.
    #[arg(long, default_value_t = 48)]
    pub n: usize,
    /// Lattice: d3q15, d3q19 or d3q27.
    #[arg(long, default_value = "d3q15")]
    pub lattice: String,
    /// Storage precision of the populations: f32 or f64 (f32: moments and forces in f64, the relaxation in f32).
    #[arg(long, default_value = "f64")]
    pub precision: String,
}

#[derive(Subcommand)]
pub enum FluidBench {
    /// Fluid kernel throughput against the measured memory bandwidth.
    Lbm(LbmBenchArgs),
}

#[derive(Args)]
pub struct LbmBenchArgs {
    /// Lattice: d3q15, d3q19 or d3q27.
    #[arg(long, default_value = "d3q15")]
    pub lattice: String,
    /// Storage precision: f32 or f64.
    #[arg(long, default_value = "f64")]
    pub precision: String,
    /// Box side in nodes (n³ nodes).
    #[arg(long, default_value_t = 100)]
    pub n: usize,
    /// Timed steps.
    #[arg(long, default_value_t = 50)]
    pub steps: usize,
    /// Include the Shan–Chen interaction (ψ pass and force).
    #[arg(long)]
    pub shan_chen: bool,
    /// Use the portable kernels instead of the vector ones (AVX-512 or AVX2; same results; for comparison).
    #[arg(long)]
    pub portable: bool,
    /// Streaming pattern: pull (two grids; what every run with grains uses) or aa (one
    /// grid, in place; periodic fluid-only boxes). Same results.
    #[arg(long, default_value = "pull")]
    pub pattern: String,
}

pub(crate) fn lattice(s: &str) -> anyhow::Result<LatticeKind> {
    match LatticeKind::parse(s) {
        Some(k) => Ok(k),
        None => bail!("invalid --lattice {s:?}: allowed d3q15, d3q19, d3q27"),
    }
}

pub(crate) fn tau(t: f64) -> anyhow::Result<f64> {
    if !(t.is_finite() && t > 0.5) {
        bail!("invalid --tau {t}: allowed > 0.5 (the viscosity c_s²(τ − ½) must be positive)");
    }
    Ok(t)
}

pub(crate) fn precision(s: &str) -> anyhow::Result<Precision> {
    match Precision::parse(s) {
        Some(p) => Ok(p),
        None => bail!("invalid --precision {s:?}: allowed f32, f64"),
    }
}

fn forcing(s: &str) -> anyhow::Result<Forcing> {
    match Forcing::parse(s) {
        Some(f) => Ok(f),
        None => bail!("invalid --forcing {s:?}: allowed guo, shift, edm"),
    }
}

/// Validated Shan–Chen flags: (G, potential, forcing, τ, lattice).
fn shan_chen(
    a: &ShanChenArgs,
    g_default: f64,
) -> anyhow::Result<(f64, Potential, Forcing, f64, LatticeKind)> {
    let t_default = |d: f64| -> anyhow::Result<f64> {
        let t = a.t_over_tc.unwrap_or(d);
        if !(t.is_finite() && t > 0.0 && t < 1.0) {
            bail!("invalid --t-over-tc {t}: allowed in (0, 1) (below the critical temperature)");
        }
        Ok(t)
    };
    let potential = match a.potential.to_ascii_lowercase().as_str() {
        "exp" | "exponential" => {
            if a.t_over_tc.is_some() {
                bail!("invalid --t-over-tc: only for the EOS-based potentials vdw, cs, pr");
            }
            Potential::exponential()
        }
        "vdw" => Potential::van_der_waals(t_default(0.55)?),
        "cs" => Potential::carnahan_starling(t_default(0.7)?),
        "pr" => Potential::peng_robinson(t_default(0.8)?),
        other => bail!("invalid --potential {other:?}: allowed exp, vdw, cs, pr"),
    };
    // EOS-based ψ: G only scales ψ (G ψ² is fixed by the EOS), so −1 is the natural value.
    let g = a.g.unwrap_or(if potential.is_eos_based() {
        -1.0
    } else {
        g_default
    });
    if !(g.is_finite() && g < 0.0) {
        bail!(
            "invalid --g {g}: allowed < 0 (multiphase Shan–Chen needs an attractive interaction)"
        );
    }
    if let Some(gc) = potential.critical_g() {
        if g >= gc {
            bail!(
                "invalid --g {g}: allowed < {gc} for the exp potential ψ = 1 − e^(−ρ): its \
                 critical G is {gc}, and at or above it there is no two-phase region"
            );
        }
    }
    Ok((
        g,
        potential,
        forcing(&a.forcing)?,
        tau(a.tau)?,
        lattice(&a.lattice)?,
    ))
}

fn radii(s: &str) -> anyhow::Result<Vec<f64>> {
    let parsed: Result<Vec<f64>, _> = s.split(',').map(|r| r.trim().parse::<f64>()).collect();
    match parsed {
        Ok(v) if v.len() >= 3 && v.iter().all(|r| r.is_finite() && *r >= 3.0) => Ok(v),
        _ => bail!(
            "invalid --radii {s:?}: allowed a comma-separated list of at least 3 radii, each \
             >= 3 nodes (e.g. 20,25,30,35,40)"
        ),
    }
}

pub fn verify(case: FluidCase) -> anyhow::Result<Report> {
    Ok(match case {
        FluidCase::Coexistence(a) => {
            let (g, potential, forcing, tau, lattice) = shan_chen(&a.sc, -5.2)?;
            if a.nz < 32 {
                bail!(
                    "invalid --nz {}: allowed >= 32 (two interfaces and bulk between them)",
                    a.nz
                );
            }
            if a.max_steps < 1000 {
                bail!("invalid --max-steps {}: allowed >= 1000", a.max_steps);
            }
            coexistence::run(&coexistence::CoexistenceInput {
                g,
                potential,
                forcing,
                tau,
                lattice,
                precision: precision(&a.sc.precision)?,
                nz: a.nz,
                max_steps: a.max_steps,
                ..Default::default()
            })?
        }
        FluidCase::Laplace(a) => {
            let (g, potential, forcing, tau, lattice) = shan_chen(&a.sc, -5.2)?;
            let radii = radii(&a.radii)?;
            let r_max = radii.iter().cloned().fold(0.0, f64::max);
            let need = 2.0 * r_max + laplace::BOX_MARGIN;
            if (a.n as f64) < need {
                bail!(
                    "invalid --n {}: allowed >= 2R + {} = {need} for the largest radius R = \
                     {r_max} (the bubble, its interface and bulk liquid must fit in the box)",
                    a.n,
                    laplace::BOX_MARGIN
                );
            }
            let defaults = laplace::LaplaceInput::default();
            if a.max_steps < defaults.check_every {
                bail!(
                    "invalid --max-steps {}: allowed >= {}",
                    a.max_steps,
                    defaults.check_every
                );
            }
            laplace::run(&laplace::LaplaceInput {
                g,
                potential,
                forcing,
                tau,
                lattice,
                precision: precision(&a.sc.precision)?,
                n: a.n,
                radii,
                max_steps: a.max_steps,
                ..defaults
            })?
        }
        FluidCase::GasBubble(a) => gas_bubble::run(&gas_bubble::GasBubbleInput {
            nx: a.nx,
            nz: a.nz,
            radius: a.radius,
            g_wg: a.g_wg,
            tau: a.tau,
            steps: a.steps,
            ..Default::default()
        })?,
        FluidCase::Poiseuille(a) => {
            let tau = tau(a.tau)?;
            let collision = match a.collision.as_str() {
                "bgk" => Collision::Bgk { tau },
                "trt" => Collision::Trt {
                    tau,
                    magic: a.magic,
                },
                other => bail!("invalid --collision {other:?}: allowed bgk, trt"),
            };
            if a.n < 4 {
                bail!("invalid --n {}: allowed >= 4 nodes across the channel", a.n);
            }
            poiseuille::run(&poiseuille::PoiseuilleInput {
                collision,
                n: a.n,
                lattice: lattice(&a.lattice)?,
                precision: precision(&a.precision)?,
                u_max: 0.01,
            })?
        }
        FluidCase::TaylorGreen(a) => {
            if a.n < 8 {
                bail!("invalid --n {}: allowed >= 8", a.n);
            }
            taylor_green::run(&taylor_green::TaylorGreenInput {
                tau: tau(a.tau)?,
                n: a.n,
                lattice: lattice(&a.lattice)?,
                precision: precision(&a.precision)?,
                u0: 0.01,
            })?
        }
    })
}

pub fn bench(b: FluidBench) -> anyhow::Result<Report> {
    match b {
        FluidBench::Lbm(a) => {
            let precision = precision(&a.precision)?;
            if a.n < 8 {
                bail!("invalid --n {}: allowed >= 8", a.n);
            }
            if a.steps < 1 {
                bail!("invalid --steps {}: allowed >= 1", a.steps);
            }
            let aa = match a.pattern.to_ascii_lowercase().as_str() {
                "pull" => false,
                "aa" => true,
                other => bail!("invalid --pattern {other}: allowed pull or aa"),
            };
            if a.portable {
                quicksand_lbm::set_vector_kernels(false);
            }
            Ok(quicksand_lbm::bench::run(
                &quicksand_lbm::bench::LbmBenchInput {
                    lattice: lattice(&a.lattice)?,
                    precision,
                    n: a.n,
                    steps: a.steps,
                    shan_chen: a.shan_chen,
                    aa,
                },
            )?)
        }
    }
}
