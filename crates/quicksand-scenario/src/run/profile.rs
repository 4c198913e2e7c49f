//! The deposit's vertical profile at the start of shaking (`initial_profile.csv` of a run
//! directory): per lattice layer, the skeleton's vertical stress through the layer's plane,
//! the two loads it carries (the grains' buoyant weight above the plane, and the fluid's
//! vertical force on those grains), the gas fraction of the pores and the pressures of the
//! liquid and of the gas.
//!
//! Statics of the skeleton: the contact force through a horizontal plane carries what
//! the grains above it weigh, less what the fluid lifts of them,
//! σ'_zz(z) A ≈ W'(z) − F_fluid,z(z): exact for the contacts whose branches cross the
//! plane, up to the grains' remaining accelerations and the implicit drag −ζv, which are
//! not in the balance; F_fluid is the grains' external slot, i.e. the momentum exchange
//! with the added-mass term C_v ρ_f V a_prev (≈ 0 at rest). So the columns close on each
//! other, and a bubble that props up the grains above it shows as a fluid load where the
//! saturated deposit has none (docs/gas_component_plan.md, session 16).

use std::fmt::Write as _;
use std::path::Path;

use quicksand_dem::measure::stress::plane_stress;
use quicksand_dem::{Dem, G0};
use quicksand_lbm::boundary::FLUID;
use quicksand_lbm::units::Units;
use quicksand_lbm::Grid;

/// The profile's file in a run directory.
pub const PROFILE_FILE: &str = "initial_profile.csv";

/// One lattice layer of the profile (the plane through its nodes), prototype depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    /// Prototype depth of the plane below the deposit surface, m.
    pub depth_m: f64,
    /// Share of the layer's fluid nodes below the liquid/vapour midpoint (gas or vapour).
    pub gas_fraction: f64,
    /// Share of the layer's nodes covered by grains.
    pub solid_fraction: f64,
    /// Mean pressure of the bulk liquid nodes, kPa (NaN without any).
    pub liquid_kpa: f64,
    /// The part of it that is the dissolved gas's (its partial pressure with the
    /// cross-interaction term, c_s² ρ_g (1 + G_wg ψ_w)), kPa; 0 without gas.
    pub dissolved_kpa: f64,
    /// Mean equation-of-state pressure of the gas/vapour nodes, kPa (NaN without any).
    pub gas_kpa: f64,
    /// Vertical contact stress through the plane (compression positive), kPa.
    pub sigma_zz_kpa: f64,
    /// Buoyant weight of the grains whose centres lie above the plane, per area, kPa.
    pub weight_kpa: f64,
    /// Upward fluid force on those grains, per area, kPa.
    pub fluid_lift_kpa: f64,
}

/// What the profile reads from the fluid, per node (lattice units): the owners, the
/// water density, the two bounds, the pressure and the dissolved gas's share of it.
pub struct FluidView<'a, P: Fn(usize) -> f64, D: Fn(usize) -> f64> {
    pub grid: Grid,
    pub owner: &'a [u32],
    pub rho: &'a [f64],
    /// Water density above which a node is bulk liquid (the probes' bound).
    pub liquid_above: f64,
    /// Water density below which a node is gas or vapour (the liquid/vapour midpoint).
    pub gas_below: f64,
    pub pressure: P,
    /// The dissolved gas's share of `pressure` at a node (0 without gas).
    pub dissolved: D,
}

/// The profile from the floor's first layer to the surface, deepest first.
pub fn profile<P: Fn(usize) -> f64, D: Fn(usize) -> f64>(
    dem: &Dem,
    fluid: &FluidView<'_, P, D>,
    units: &Units,
    surface_m: f64,
) -> Vec<Layer> {
    let p = dem.particles();
    let area = dem.domain().area_xy();
    let g = units.g_level() * G0;
    let rho_f = dem.params().buoyancy_fluid_density_kg_m3;
    let grid = fluid.grid;
    let dx = units.dx_m();
    let k_top = ((surface_m / dx + 0.5).floor() as usize).min(grid.nz - 1);
    (1..=k_top)
        .map(|k| {
            // Node k sits at model z = (k − ½) δx.
            let z = (k as f64 - 0.5) * dx;
            let (mut n_solid, mut n_gas, mut n_fluid) = (0usize, 0usize, 0usize);
            let (mut p_l, mut n_l, mut p_g, mut p_d) = (0.0, 0usize, 0.0, 0.0);
            let b = grid.idx(0, 0, k);
            for id in b..b + grid.nx * grid.ny {
                if fluid.owner[id] != FLUID {
                    n_solid += 1;
                    continue;
                }
                n_fluid += 1;
                let r = fluid.rho[id];
                if r > fluid.liquid_above {
                    p_l += (fluid.pressure)(id);
                    p_d += (fluid.dissolved)(id);
                    n_l += 1;
                } else if r < fluid.gas_below {
                    p_g += (fluid.pressure)(id);
                    n_gas += 1;
                }
            }
            let (mut w, mut lift) = (0.0, 0.0);
            for i in 0..p.len() {
                if p.x[i][2] > z {
                    w += p.mass[i] * (1.0 - rho_f / p.density[i]) * g;
                    lift += p.f_ext[i][2];
                }
            }
            let mean_pa = |s: f64, n: usize| {
                if n == 0 {
                    f64::NAN
                } else {
                    units.pressure_to_pa(s / n as f64) / 1e3
                }
            };
            Layer {
                depth_m: (surface_m - z) * units.g_level(),
                gas_fraction: n_gas as f64 / n_fluid.max(1) as f64,
                solid_fraction: n_solid as f64 / (grid.nx * grid.ny) as f64,
                liquid_kpa: mean_pa(p_l, n_l),
                dissolved_kpa: mean_pa(p_d, n_l),
                gas_kpa: mean_pa(p_g, n_gas),
                sigma_zz_kpa: plane_stress(dem, z) / 1e3,
                weight_kpa: w / area / 1e3,
                fluid_lift_kpa: lift / area / 1e3,
            }
        })
        .collect()
}

/// Writes the profile as CSV (a header line, then one row per layer).
pub fn write_csv(path: &Path, layers: &[Layer]) -> std::io::Result<()> {
    let mut s = String::from(
        "depth_m,gas_fraction,solid_fraction,liquid_kpa,dissolved_kpa,gas_kpa,sigma_zz_kpa,weight_kpa,fluid_lift_kpa\n",
    );
    for l in layers {
        let _ = writeln!(
            s,
            "{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
            l.depth_m,
            l.gas_fraction,
            l.solid_fraction,
            l.liquid_kpa,
            l.dissolved_kpa,
            l.gas_kpa,
            l.sigma_zz_kpa,
            l.weight_kpa,
            l.fluid_lift_kpa
        );
    }
    std::fs::write(path, s)
}
