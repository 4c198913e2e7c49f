//! `verify sphere-drag|rotating-sphere|buoyancy|settling|permeability` and
//! `bench coupled`: flags, their ranges, and dispatch to quicksand-coupling.

use anyhow::Context;
use clap::{Args, Subcommand};
use quicksand_coupling::verify::{buoyancy, permeability, rotating_sphere, settling, sphere_drag};
use quicksand_report::Report;

#[derive(Subcommand)]
pub enum CouplingCase {
    /// Stokes drag of a simple-cubic array of fixed spheres vs Zick & Homsy (1982).
    SphereDrag(SphereDragArgs),
    /// Torque on a sphere spinning in a periodic box vs 8πμR³ω (extrapolated in box size).
    RotatingSphere {
        /// Sphere radius R in nodes, in [2, 24].
        #[arg(long, default_value_t = 8.0)]
        radius: f64,
    },
    /// Fluid gravity on, a grain held at rest: force vs ρ_f V g.
    Buoyancy {
        /// Sphere radius R in nodes, in [2, 24].
        #[arg(long, default_value_t = 8.0)]
        radius: f64,
    },
    /// A grain settling from rest in a periodic box (DEM + sub-cycling) vs Stokes.
    Settling {
        /// Grain radius in nodes.
        #[arg(long, default_value_t = 5.0)]
        radius: f64,
        /// LBM steps.
        #[arg(long, default_value_t = 3000)]
        steps: u64,
    },
    /// Darcy flow through a DEM-pluviated deposit vs Kozeny–Carman (paper Eq. 23).
    Permeability {
        /// Number of grains pluviated into the 50 × 50 mm box (depth follows).
        #[arg(long, default_value_t = 400)]
        grains: usize,
        /// Random seed of the deposit.
        #[arg(long, default_value_t = 1)]
        seed: u64,
    },
}

#[derive(Args)]
pub struct SphereDragArgs {
    /// Solid fraction c of the array, in (0, 0.52).
    #[arg(long, default_value_t = 0.125)]
    pub solid_fraction: f64,
    /// Sphere radius a in nodes, in [2, 40] (5 % tolerance needs a >= 8).
    #[arg(long, default_value_t = 8.0)]
    pub radius: f64,
    /// Relaxation time τ (TRT, > 0.5; the drag does not depend on it).
    #[arg(long, default_value_t = 1.0)]
    pub tau: f64,
    /// TRT magic parameter Λ (3/16 places the wall midway for straight walls).
    #[arg(long, default_value_t = quicksand_lbm::collision::MAGIC_DEFAULT)]
    pub magic: f64,
}

#[derive(Subcommand)]
pub enum CouplingBench {
    /// The coupled step (LBM + Shan–Chen + mapping + momentum exchange + DEM) and its split.
    Coupled {
        /// Full paper lattice (103 × 103 × 480) and a projection of one paper case.
        #[arg(long)]
        paper: bool,
        /// The demo scenario's case (36 × 36 × 150, f64, 450 grains) with a settled,
        /// packed bed, and a digest of the results.
        #[arg(long, conflicts_with = "paper")]
        packed: bool,
        /// Timed LBM steps (default 20, or 5 with --paper).
        #[arg(long)]
        steps: Option<usize>,
        /// Use the portable fluid kernels instead of the vector ones (AVX-512 or AVX2;
        /// same results; for comparison).
        #[arg(long)]
        portable: bool,
    },
}

pub fn bench(b: CouplingBench) -> anyhow::Result<Report> {
    match b {
        CouplingBench::Coupled {
            paper,
            packed,
            steps,
            portable,
        } => {
            if portable {
                quicksand_lbm::set_vector_kernels(false);
            }
            let steps = steps.unwrap_or(if paper { 5 } else { 20 });
            if steps == 0 {
                anyhow::bail!("--steps = 0 is out of range: must be >= 1");
            }
            let inp = quicksand_coupling::bench::BenchInput {
                paper,
                packed,
                steps,
            };
            // Inside a pool, as `run` does: the stepping thread is then a worker, so the
            // many parallel loops of a coupled step do not each hand their work to the pool
            // and sleep until it is done.
            let pool = rayon::ThreadPoolBuilder::new()
                .build()
                .context("building the thread pool")?;
            Ok(pool.install(|| quicksand_coupling::bench::run(&inp))?)
        }
    }
}

pub fn verify(case: CouplingCase) -> anyhow::Result<Report> {
    Ok(match case {
        CouplingCase::SphereDrag(a) => {
            let inp = sphere_drag::SphereDragInput {
                solid_fraction: a.solid_fraction,
                radius: a.radius,
                tau: a.tau,
                magic: a.magic,
                ..Default::default()
            };
            sphere_drag::run(&inp)?
        }
        CouplingCase::RotatingSphere { radius } => {
            rotating_sphere::run(&rotating_sphere::RotatingSphereInput {
                radius,
                ..Default::default()
            })?
        }
        CouplingCase::Settling { radius, steps } => settling::run(&settling::SettlingInput {
            radius,
            steps,
            ..Default::default()
        })?,
        CouplingCase::Permeability { grains, seed } => {
            permeability::run(&permeability::PermeabilityInput {
                grains,
                seed,
                ..Default::default()
            })?
        }
        CouplingCase::Buoyancy { radius } => buoyancy::run(&buoyancy::BuoyancyInput {
            radius,
            ..Default::default()
        })?,
    })
}
