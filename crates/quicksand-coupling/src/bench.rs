//! `bench coupled`: the coupled step at the paper's resolution per grain (50 mm / 103 nodes,
//! ≈ 12.4 nodes per 6 mm grain), Shan–Chen liquid (ψ = 1 − e^{−ρ}, G = −5.2, wetting
//! grains), D3Q15, f32 populations, TRT τ = 1, the paper's fluid (5 Pa·s at 30 g) and
//! N_sub = 4 DEM sub-steps (δt_DEM at 0.16 of the critical step of the smallest grain).
//!
//! Grains: the DEM's pluviation cloud (random sequential addition at solid fraction 0.3,
//! at rest, falling during the run) — the stages' cost depends on how many grains and
//! surface links there are, not on the packing being settled. Reduced box: 103 × 103 × 120
//! with 300 grains. `--paper`: the full 103 × 103 × 480 lattice; the paper's 3100 grains of
//! 4.8–7.2 mm cannot be placed without overlap in it (they would fill 77 % of a
//! 50 × 50 × 190 mm deposit), so as many as fit at 0.3 are used and the grain stages
//! (mapping, momentum exchange, Shan–Chen, DEM) are scaled linearly to 3100 grains for the
//! projection. lbm_steps = (25 s prototype shaking / N = 30) / δt_LBM.
//!
//! `--packed`: the demo scenario's case instead (`demo-s100`: 36 × 36 × 150 nodes at
//! δx = 0.833 mm, f64 populations, D3Q15, TRT τ = 1, Λ = 3/16, Guo forcing, Shan–Chen
//! liquid, wetting grains, 450 grains of 4.8–7.2 mm, N_sub = 10), with the grains
//! pluviated and settled by the DEM (solid fraction ≈ 0.6 in the bed) and then put at
//! rest: in a packed bed most fluid nodes are next to a solid, which the falling cloud
//! does not show. The report also gives a digest of the final populations and grain
//! positions, so two builds can be checked for identical results.

use std::time::Instant;

use quicksand_dem::deposit::pluviation::Pluviation;
use quicksand_dem::{ContactParams, Dem, DemParams, Domain, Wall, G0};
use quicksand_lbm::boundary::{BodyMotion, FLUID};
use quicksand_lbm::collision::MAGIC_DEFAULT;
use quicksand_lbm::units::{Units, UnitsParams};
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, Lattice, Real, ShanChen, D3Q15};
use quicksand_report::Report;

use crate::coupling::CouplingParams;
use crate::error::CouplingError;
use crate::frame::LatticeFrame;
use crate::step::{CoupledSystem, FluidGravity};
use crate::subcycle;

/// Inputs of the coupled benchmark.
#[derive(Debug, Clone, Copy)]
pub struct BenchInput {
    /// Full paper lattice and projection.
    pub paper: bool,
    /// The demo scenario's packed bed (settled grains) instead of the falling cloud.
    pub packed: bool,
    /// Timed steps.
    pub steps: usize,
}

const RHO_L: f64 = 2.0;
const PAPER_GRAINS: f64 = 3100.0;

/// Runs the benchmark.
pub fn run(inp: &BenchInput) -> Result<Report, CouplingError> {
    if inp.steps == 0 {
        return Err(CouplingError::invalid("steps", 0, ">= 1"));
    }
    if inp.packed {
        return run_packed(inp);
    }
    let n = 103;
    let nz = if inp.paper { 480 } else { 120 };
    let box_m = 0.05;
    let g_level = 30.0;
    let tau = 1.0;
    let units = Units::from_tau(
        &UnitsParams {
            dx_m: box_m / n as f64,
            nu_m2_s: 5.0 / 1000.0,
            rho_liquid_kg_m3: 1000.0,
            rho_liquid_lattice: RHO_L,
            g_level,
        },
        tau,
    )?;
    let height_m = units.length_to_m(nz as f64 - 2.0);
    let fraction = 0.3;
    let mean_volume = std::f64::consts::PI / 6.0 * 224.64e-9; // E[d³] of U(4.8, 7.2) mm
    let fit = (fraction * box_m * box_m * 0.9 * height_m / mean_volume) as usize;
    let grains = if inp.paper { fit } else { 300.min(fit) };
    let cloud = Pluviation {
        box_xy_m: [box_m; 2],
        grains,
        g_level,
        buoyancy_fluid_density_kg_m3: 1000.0,
        cloud_solid_fraction: fraction,
        ..Default::default()
    }
    .cloud()?;
    let n_sub = 4;
    let g = [0.0, 0.0, -g_level * G0];
    let dem = Dem::new(
        cloud,
        vec![Wall::floor(0.0)],
        Domain::periodic_xy(box_m, box_m),
        DemParams {
            dt_s: subcycle::dem_dt_s(&units, n_sub),
            gravity_m_s2: g,
            buoyancy_fluid_density_kg_m3: FluidGravity::Off.dem_buoyancy_density(&units, RHO_L),
            ..Default::default()
        },
    )?;
    let grid = Grid::new(n, n, nz);
    let mut fluid = liquid::<f32>(
        grid,
        tau,
        RHO_L,
        FluidGravity::Off.fluid_accel_lu(&units, g),
    )?;
    for y in 0..n {
        for x in 0..n {
            fluid.set_solid(grid.idx(x, y, 0), 0);
        }
    }
    let mut sys = CoupledSystem::new(
        fluid,
        dem,
        units,
        LatticeFrame {
            origin_lu: [0.0, 0.0, 0.5],
        },
        FluidGravity::Off,
        RHO_L,
        CouplingParams::default(),
    )?;
    let split = timed_steps(&mut sys, inp.steps)?;
    let mut r = Report::new("bench-coupled");
    split.report(&mut r, grid.n());
    report_links(&mut r, &split, &sys);
    r.metric("grains", grains as u64)
        .metric("mass_drift", sys.mass_drift());
    r.check_max("coupling_fraction", split.coupling_fraction(), 0.5);
    r.input("lattice", format!("{n} x {n} x {nz}, d3q15, f32"))
        .input("nodes_per_mean_diameter", units.length_to_lu(6e-3))
        .input("tau", tau)
        .input("dt_lbm_s", units.dt_s())
        .input("n_sub", n_sub as u64)
        .input("steps", inp.steps as u64)
        .input("threads", rayon::current_num_threads() as u64)
        .input("kernels", quicksand_lbm::kernels_name())
        .input(
            "fluid",
            "Shan-Chen exp psi, G = -5.2, rho_l = 2 (lattice), wetting grains",
        )
        .input(
            "grains_source",
            "pluviation cloud at solid fraction 0.3 (random sequential addition)",
        );
    if inp.paper {
        let shaking_model_s = units.time_prototype_to_model_s(25.0);
        let lbm_steps = (shaking_model_s / units.dt_s()).ceil();
        let scale = PAPER_GRAINS / grains as f64;
        let projected_ms = split.lbm + split.grain_stages() * scale;
        r.metric("lbm_steps", lbm_steps)
            .metric("projected_ms_per_step", projected_ms)
            .metric("projected_hours", projected_ms * lbm_steps / 3.6e6);
        r.input("shaking_prototype_s", 25.0)
            .input("g_level", g_level)
            .input("paper_grains", PAPER_GRAINS)
            .input(
                "projection",
                "ms_per_step = lbm + (grain stages: bounce_back + mapping + momentum_exchange + dem) x 3100/grains; hours = that x lbm_steps",
            );
    }
    r.why(COUPLING_WHY);
    Ok(r)
}

/// What the coupling fraction measures (both benches' `why`).
const COUPLING_WHY: &str = "coupling_fraction = (bounce_back + mapping + momentum_exchange + dem) / lbm: bounce_back is the staging of the bounce-back links (twice per step) with the momentum exchange summed in it (and the Shan-Chen solid force with wetting grains), momentum_exchange the force assembly (and the Shan-Chen pass for neutral wetting), lbm the fluid passes without the staging; target <= 0.5 (SPEC §7: the coupled step should cost little more than the fluid step)";

/// Milliseconds per LBM step: the wall time and the stages of [`CoupledSystem::times`]
/// (see [`crate::timing::StageTimes`]).
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Split {
    pub ms_per_step: f64,
    pub lbm: f64,
    pub bounce_back: f64,
    pub mapping: f64,
    pub momentum_exchange: f64,
    pub dem: f64,
}

impl Split {
    /// The stages whose cost grows with the grains, ms.
    pub fn grain_stages(&self) -> f64 {
        self.bounce_back + self.mapping + self.momentum_exchange + self.dem
    }

    fn coupling_fraction(&self) -> f64 {
        self.grain_stages() / self.lbm
    }

    fn report(&self, r: &mut Report, nodes: usize) {
        r.metric("ms_per_step", self.ms_per_step)
            .metric(
                "split",
                serde_json::json!({"lbm": self.lbm, "bounce_back": self.bounce_back,
                    "mapping": self.mapping, "momentum_exchange": self.momentum_exchange,
                    "dem": self.dem, "unit": "ms per LBM step"}),
            )
            .metric("mlups", nodes as f64 / (self.lbm * 1e3));
    }
}

/// The links of the last step's first staging and the core time per link of the
/// step's two stagings (`bounce_back` × threads / links): the figure the coupling
/// fraction scales with.
fn report_links<L: Lattice, T: Real>(r: &mut Report, split: &Split, sys: &CoupledSystem<L, T>) {
    let links: usize = sys
        .fluid
        .staged_links()
        .iter()
        .map(|p| p.links().count())
        .sum();
    let threads = rayon::current_num_threads() as f64;
    // Since the run's start (its set-up's stagings included).
    let (staged, reused) = sys.fluid.link_planes_staged();
    let rows = (sys.fluid.grid().ny as u64 * reused).max(1);
    r.metric("links", links as u64)
        .metric(
            "staging_ns_per_link",
            split.bounce_back * 1e6 * threads / links.max(1) as f64,
        )
        .metric("planes_reusing_links", reused as f64 / staged.max(1) as f64)
        .metric(
            "reused_planes_rows_redecoded",
            sys.fluid.link_rows_redecoded() as f64 / rows as f64,
        );
}

/// Both benchmarks' pore liquid: the Shan–Chen liquid at rest at density `rho_l` (lattice)
/// with wetting walls and a pressure face at that density, TRT and Guo forcing.
fn liquid<T: Real>(
    grid: Grid,
    tau: f64,
    rho_l: f64,
    accel: [f64; 3],
) -> Result<Fluid<D3Q15, T>, CouplingError> {
    let mut fluid = Fluid::<D3Q15, T>::new(
        grid,
        FluidParams {
            collision: Collision::Trt {
                tau,
                magic: MAGIC_DEFAULT,
            },
            forcing: Forcing::Guo,
            shan_chen: Some(ShanChen::exponential(-5.2, rho_l)),
            accel,
            top_density: Some(rho_l),
        },
    )?;
    fluid.init_with(|_, _, _| (rho_l, [0.0; 3]));
    Ok(fluid)
}

/// One warm-up step (first mapping of the links, page faults), then `steps` timed ones:
/// the wall time per step and the stages' split (also `show --measure`'s timing).
pub fn timed_steps<L: Lattice, T: Real>(
    sys: &mut CoupledSystem<L, T>,
    steps: usize,
) -> Result<Split, CouplingError> {
    sys.step()?;
    let t0 = *sys.times();
    let wall = Instant::now();
    for _ in 0..steps {
        sys.step()?;
    }
    let wall_s = wall.elapsed().as_secs_f64();
    let t1 = *sys.times();
    let per = |a: f64, b: f64| 1e3 * (a - b) / steps as f64;
    Ok(Split {
        ms_per_step: 1e3 * wall_s / steps as f64,
        lbm: per(t1.lbm, t0.lbm),
        bounce_back: per(t1.bounce_back, t0.bounce_back),
        mapping: per(t1.mapping, t0.mapping),
        momentum_exchange: per(t1.momentum_exchange, t0.momentum_exchange),
        dem: per(t1.dem, t0.dem),
    })
}

/// FNV-1a over the bits of every fluid node's populations and every grain position and velocity: equal
/// digests mean (up to a collision) identical results.
fn digest<L: Lattice, T: Real>(sys: &CoupledSystem<L, T>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |v: f64| {
        for b in v.to_bits().to_le_bytes() {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    };
    // Fluid nodes only: what a solid node's slots hold (bounce-back values staged for the
    // next pull) is not part of the result.
    let f = sys.fluid.populations();
    let owner = sys.fluid.owner();
    let n = owner.len();
    for i in 0..L::Q {
        for (id, _) in owner.iter().enumerate().filter(|(_, &o)| o == FLUID) {
            eat(f[i * n + id].to_f64());
        }
    }
    let p = sys.dem.particles();
    for i in 0..p.len() {
        for c in 0..3 {
            eat(p.x[i][c]);
            eat(p.v[i][c]);
            eat(p.w[i][c]);
        }
    }
    format!("{h:016x}")
}

/// `bench coupled --packed`: the demo scenario's lattice, fluid and grains, settled.
fn run_packed(inp: &BenchInput) -> Result<Report, CouplingError> {
    let (nx, nz) = (36, 150);
    let dx = 0.03 / nx as f64;
    let g_level = 30.0;
    let tau = 1.0;
    let rho_l = RHO_L;
    let units = Units::from_tau(
        &UnitsParams {
            dx_m: dx,
            nu_m2_s: 5.0 / 1000.0,
            rho_liquid_kg_m3: 1000.0,
            rho_liquid_lattice: rho_l,
            g_level,
        },
        tau,
    )?;
    let grains = 450;
    let contact = ContactParams::default();
    let settle = Instant::now();
    let dep = Pluviation {
        box_xy_m: [nx as f64 * dx; 2],
        grains,
        g_level,
        buoyancy_fluid_density_kg_m3: 1000.0,
        contact,
        cloud_solid_fraction: 0.3,
        // A bed at rest is all the bench needs; the run settles further (1e-6).
        ke_tolerance: 1e-4,
        seed: 1,
        ..Default::default()
    }
    .run()?;
    let settle_s = settle.elapsed().as_secs_f64();
    let mut particles = dep.dem.particles().clone();
    particles.v.iter_mut().for_each(|v| *v = [0.0; 3]);
    particles.w.iter_mut().for_each(|w| *w = [0.0; 3]);
    let n_sub = 10;
    let g = [0.0, 0.0, -g_level * G0];
    let dem = Dem::new(
        particles,
        vec![Wall::floor(0.0)],
        Domain::periodic_xy(nx as f64 * dx, nx as f64 * dx),
        DemParams {
            contact,
            dt_s: subcycle::dem_dt_s(&units, n_sub),
            gravity_m_s2: g,
            buoyancy_fluid_density_kg_m3: FluidGravity::Off.dem_buoyancy_density(&units, rho_l),
            skin_m: None,
        },
    )?;
    let grid = Grid::new(nx, nx, nz);
    let mut fluid = liquid::<f64>(
        grid,
        tau,
        rho_l,
        FluidGravity::Off.fluid_accel_lu(&units, g),
    )?;
    let base = fluid.add_body(BodyMotion::STATIC);
    for y in 0..nx {
        for x in 0..nx {
            fluid.set_solid(grid.idx(x, y, 0), base);
        }
    }
    let mut sys = CoupledSystem::new(
        fluid,
        dem,
        units,
        LatticeFrame {
            origin_lu: [0.0, 0.0, 0.5],
        },
        FluidGravity::Off,
        rho_l,
        CouplingParams {
            fallback_density: rho_l,
            reference_density: Some(rho_l),
            virtual_mass_coefficient: 1.0,
            ..Default::default()
        },
    )?;
    let split = timed_steps(&mut sys, inp.steps)?;
    let flags = sys.fluid.node_flags();
    let count = |f: u8| flags.iter().filter(|&&v| v == f).count() as u64;
    let mut r = Report::new("bench-coupled-packed");
    split.report(&mut r, grid.n());
    report_links(&mut r, &split, &sys);
    r.metric("grains", grains as u64)
        .metric("plain_nodes", count(0))
        .metric("near_nodes", count(1))
        .metric("solid_nodes", count(2))
        .metric("bed_top_m", dep.top_m)
        .metric("settle_s", settle_s)
        .metric("mass_drift", sys.mass_drift())
        .metric("digest", digest(&sys));
    r.check_max("coupling_fraction", split.coupling_fraction(), 0.5);
    r.input("lattice", format!("{nx} x {nx} x {nz}, d3q15, f64"))
        .input("nodes_per_mean_diameter", units.length_to_lu(6e-3))
        .input("tau", tau)
        .input("dt_lbm_s", units.dt_s())
        .input("n_sub", n_sub as u64)
        .input("steps", inp.steps as u64)
        .input("threads", rayon::current_num_threads() as u64)
        .input("kernels", quicksand_lbm::kernels_name())
        .input(
            "fluid",
            "Shan-Chen exp psi, G = -5.2, rho_l = 2 (lattice), wetting grains, TRT, Guo",
        )
        .input(
            "grains_source",
            "450 grains pluviated and settled (kinetic energy ratio 1e-4), then at rest",
        );
    r.why(&format!("the demo scenario's packed bed; {COUPLING_WHY}; digest: FNV-1a of the final populations of the fluid nodes and grain states, equal across builds that give identical results"));
    Ok(r)
}
