//! Flat liquid–vapour coexistence: a liquid slab between vapour layers in a periodic box,
//! run to equilibrium; its bulk densities against the mean-field mechanical-stability
//! construction ([`crate::multiphase::coexistence::mechanical_stability`]).
//!
//! The problem is one-dimensional, so the box is 3 × 1 × nz (periodic in all directions),
//! the interfaces normal to z at nz/4 and 3nz/4. The slab starts from the mean-field
//! densities joined by tanh profiles and runs until the bulk densities change by less than
//! `tol` (relative) per 1000 steps, or `max_steps`.
//!
//! How close the simulation comes to mean field depends on the forcing (SPEC §2.3, §9):
//! the velocity shift at τ = 1 and the exact difference method (any τ) reproduce it
//! (Huang, Krafczyk & Lu 2011, Phys. Rev. E 84, 046710, doi:10.1103/PhysRevE.84.046710);
//! Guo forcing adds a τ-dependent term to the pressure tensor that moves mostly ρ_v.

use quicksand_report::Report;

use crate::collision::Collision;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidParams, ShanChen};
use crate::forcing::Forcing;
use crate::grid::Grid;
use crate::lattice::{Lattice, LatticeKind};
use crate::multiphase::coexistence::{mechanical_stability, Coexistence, CoexistenceError};
use crate::multiphase::eos::Potential;
use crate::real::{Precision, Real};
use crate::verify::pressure_tensor;

/// Inputs of the coexistence case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CoexistenceInput {
    /// Shan–Chen G (< 0; below −4 for the exponential ψ).
    pub g: f64,
    pub potential: Potential,
    pub forcing: Forcing,
    /// BGK relaxation time.
    pub tau: f64,
    pub lattice: LatticeKind,
    /// Storage of the populations (f32: moments and forces in f64, the relaxation in f32).
    pub precision: Precision,
    /// Box length across the interfaces (nodes).
    pub nz: usize,
    /// Step cap.
    pub max_steps: u64,
    /// Convergence: relative change of the bulk densities per 1000 steps.
    pub tol: f64,
}

impl Default for CoexistenceInput {
    fn default() -> Self {
        Self {
            g: -5.2,
            potential: Potential::exponential(),
            forcing: Forcing::Guo,
            tau: 1.0,
            lattice: LatticeKind::D3Q15,
            precision: Precision::F64,
            nz: 128,
            max_steps: 200_000,
            tol: 1e-7,
        }
    }
}

impl CoexistenceInput {
    /// Fluid parameters of the case: BGK, Shan–Chen with neutral walls (none are used).
    pub fn fluid_params(&self) -> FluidParams {
        FluidParams {
            collision: Collision::Bgk { tau: self.tau },
            forcing: self.forcing,
            shan_chen: Some(ShanChen {
                g: self.g,
                potential: self.potential,
                rho_wall: 0.0,
                gas: None,
            }),
            accel: [0.0; 3],
            top_density: None,
        }
    }
}

/// An equilibrated flat slab.
#[derive(Debug, Clone, PartialEq)]
pub struct Slab {
    /// Bulk liquid density (mean of the 5 nodes around the slab's centre).
    pub rho_liquid: f64,
    /// Bulk vapour density (mean of the 5 nodes around z = 0).
    pub rho_vapor: f64,
    pub steps: u64,
    /// Relative change of the bulk densities over the last 1000 steps.
    pub rel_change: f64,
    pub converged: bool,
    /// ρ(z) at the end.
    pub rho: Vec<f64>,
    /// σ = ½ Σ_z (P_N − P_T), Shan 2008 lattice tensor (two interfaces).
    pub surface_tension: f64,
    /// The same from the continuum form −(G c_s⁴/2) Σ (Δψ)² / 2.
    pub surface_tension_continuum: f64,
    /// Gradient thickness (ρ_l − ρ_v)/max|Δρ| (2ξ for a tanh profile of width ξ).
    pub width: f64,
    /// Relative drift of the total mass.
    pub mass_drift: f64,
}

/// The mean-field coexistence for `potential` at `g`, with errors naming the flag.
pub fn mean_field(potential: &Potential, g: f64) -> Result<Coexistence, LbmError> {
    potential
        .validate(g)
        .map_err(|e| LbmError::Setup(e.to_string()))?;
    mechanical_stability(potential, g).map_err(|e| match e {
        CoexistenceError::SupercriticalG { g, g_critical, .. } => LbmError::invalid(
            "g",
            g,
            &format!(
                "< {g_critical} (the critical G of ψ = ψ0(1 − e^(−ρ/ρ0))): at or above it there \
                 is no two-phase region"
            ),
        ),
        other => LbmError::Setup(other.to_string()),
    })
}

/// Periodic tanh slab: vapour ρ_v, liquid ρ_l on [z1, z2), interface half-width `xi`.
pub(crate) fn slab_profile(z: f64, nz: f64, rho_l: f64, rho_v: f64, xi: f64) -> f64 {
    let (z1, z2) = (0.25 * nz, 0.75 * nz);
    // Periodic images of both interfaces so that the profile is smooth across z = 0.
    let mut s = 0.0;
    for k in [-1.0, 0.0, 1.0] {
        s += ((z - z1 - k * nz) / xi).tanh() - ((z - z2 - k * nz) / xi).tanh();
    }
    rho_v + 0.5 * (rho_l - rho_v) * s.clamp(0.0, 2.0)
}

fn mean_around(rho: &[f64], c: usize) -> f64 {
    let nz = rho.len();
    (0..5).map(|k| rho[(c + nz + k - 2) % nz]).sum::<f64>() / 5.0
}

/// Runs a flat slab to equilibrium and measures its bulk densities and surface tension,
/// storing the populations as `T`.
pub fn equilibrate_slab<L: Lattice, T: Real>(
    params: &FluidParams,
    nz: usize,
    start: &Coexistence,
    max_steps: u64,
    tol: f64,
) -> Result<Slab, LbmError> {
    if nz < 32 {
        return Err(LbmError::invalid(
            "nz",
            nz,
            ">= 32 (two interfaces and bulk between them)",
        ));
    }
    let sc = params
        .shan_chen
        .ok_or_else(|| LbmError::Setup("coexistence needs Shan–Chen parameters".into()))?;
    let grid = Grid::new(3, 1, nz);
    let mut fl = Fluid::<L, T>::new(grid, *params)?;
    let (rl, rv) = (start.rho_liquid, start.rho_vapor);
    fl.init_with(|_, _, z| (slab_profile(z as f64, nz as f64, rl, rv, 2.0), [0.0; 3]));
    let m0 = fl.total_mass();
    let profile = |fl: &Fluid<L, T>| -> Vec<f64> {
        (0..nz).map(|z| fl.density()[grid.idx(1, 0, z)]).collect()
    };
    let mut prev = (rl, rv);
    let mut steps = 0u64;
    let mut rel_change = f64::INFINITY;
    let mut converged = false;
    let mut rho = profile(&fl);
    while steps < max_steps {
        for _ in 0..999 {
            fl.step();
        }
        fl.step_with_moments();
        steps += 1000;
        rho = profile(&fl);
        if let Some(z) = rho.iter().position(|r| !(r.is_finite() && *r > 0.0)) {
            return Err(LbmError::Setup(format!(
                "unstable: density {} at z = {z} after {steps} steps (G = {}, τ = {}, {} \
                 forcing); raise τ or use a smaller |G|",
                rho[z],
                sc.g,
                params.collision.tau(),
                params.forcing.name()
            )));
        }
        let now = (mean_around(&rho, nz / 2), mean_around(&rho, 0));
        rel_change = ((now.0 - prev.0) / now.0)
            .abs()
            .max(((now.1 - prev.1) / now.1).abs());
        prev = now;
        if rel_change < tol {
            converged = true;
            break;
        }
    }
    let psi: Vec<f64> = rho.iter().map(|&r| sc.potential.psi(r, sc.g)).collect();
    let max_grad = (0..nz)
        .map(|z| (rho[(z + 1) % nz] - rho[z]).abs())
        .fold(0.0, f64::max);
    Ok(Slab {
        rho_liquid: prev.0,
        rho_vapor: prev.1,
        steps,
        rel_change,
        converged,
        surface_tension: 0.5 * pressure_tensor::integrated_anisotropy::<L>(&rho, &psi, sc.g),
        surface_tension_continuum: 0.5 * pressure_tensor::continuum_anisotropy(&psi, sc.g),
        width: (prev.0 - prev.1) / max_grad,
        mass_drift: (fl.total_mass() - m0) / m0,
        rho,
    })
}

/// Tolerances (relative) on ρ_l and ρ_v against mean field; `None`: reported only.
pub fn tolerances(forcing: Forcing) -> (f64, Option<f64>) {
    match forcing {
        // Guo's extra pressure-tensor term shifts ρ_v by tens of % at τ ≈ 1; ρ_l by ~1 %.
        Forcing::Guo => (0.03, None),
        Forcing::Shift | Forcing::Edm => (0.03, Some(0.10)),
    }
}

/// The `verify coexistence` case.
pub fn run(inp: &CoexistenceInput) -> Result<Report, LbmError> {
    let params = inp.fluid_params();
    params.validate()?;
    let mf = mean_field(&inp.potential, inp.g)?;
    let mut r = Report::new("coexistence");
    r.input("g", inp.g)
        .input("potential", inp.potential.name())
        .input("forcing", inp.forcing.name())
        .input("collision", "bgk")
        .input("tau", inp.tau)
        .input("lattice", inp.lattice.name())
        .input("precision", inp.precision.name())
        .input("box", format!("3x1x{}", inp.nz))
        .input("max_steps", inp.max_steps)
        .input("tol", inp.tol);
    if let Some(t) = inp.potential.t_over_tc() {
        r.input("t_over_tc", t);
    }
    let slab = crate::with_lattice!(inp.lattice, L => crate::with_real!(inp.precision, T =>
        equilibrate_slab::<L, T>(&params, inp.nz, &mf, inp.max_steps, inp.tol)?));
    let (tol_l, tol_v) = tolerances(inp.forcing);
    r.check_relative("rho_liquid", slab.rho_liquid, mf.rho_liquid, tol_l);
    match tol_v {
        Some(t) => {
            r.check_relative("rho_vapor", slab.rho_vapor, mf.rho_vapor, t);
        }
        None => {
            r.metric("rho_vapor", slab.rho_vapor)
                .reference("rho_vapor", mf.rho_vapor)
                .tolerance("rho_vapor", "reported only (Guo forcing)");
        }
    }
    r.metric("density_ratio", slab.rho_liquid / slab.rho_vapor)
        .reference("density_ratio", mf.density_ratio)
        .metric("rel_error_liquid", slab.rho_liquid / mf.rho_liquid - 1.0)
        .metric("rel_error_vapor", slab.rho_vapor / mf.rho_vapor - 1.0)
        .reference("pressure", mf.pressure)
        .metric("flat_surface_tension", slab.surface_tension)
        .metric("interface_width", slab.width)
        .metric("steps", slab.steps)
        .metric("rel_change_per_1000_steps", slab.rel_change)
        .metric("converged", slab.converged)
        .metric("mass_drift", slab.mass_drift);
    r.check_max(
        "rel_change_per_1000_steps",
        slab.rel_change,
        100.0 * inp.tol,
    );
    r.why(
        "mean field neglects lattice discreteness; with the velocity shift at τ = 1 or the \
         exact difference method the bulk densities agree with it to ~1 % (liquid) and a few \
         % (vapour, whose small value makes its relative error larger): 3 % liquid, 10 % \
         vapour. Guo forcing shifts the vapour density with τ, so it is reported only. The \
         run must have converged (change per 1000 steps below 100 × tol).",
    );
    Ok(r)
}
