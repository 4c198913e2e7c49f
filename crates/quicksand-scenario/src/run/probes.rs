//! The paper's measurements (§4.1–4.2, SPEC §4) in horizontal slabs at prototype depths:
//! excess pore pressure and r_u, σ'_zz and τ_xz (Love–Weber), shear strain from layer
//! displacements, grain acceleration, saturation and coordination; and the deposit's
//! settlement. All reported in prototype units (stress ×1, time ×N, length ×N,
//! acceleration ÷N against the model).

use quicksand_dem::measure::coordination::slab_coordination;
use quicksand_dem::measure::stress::slab_stress;
use quicksand_dem::Dem;
use quicksand_lbm::boundary::FLUID;
use quicksand_lbm::lattice::CS2;
use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::units::Units;
use quicksand_lbm::{Fluid, Grid, Lattice, Real};

/// The pore fluid's bulk equation of state (lattice units): the single-component
/// Shan–Chen p = c_s² ρ + (G c_s²/2) ψ², and with a gas component its terms
/// c_s² ρ_g + c_s² G_wg ψ ρ_g (`quicksand_lbm::binary::BinaryParams::pressure`).
#[derive(Debug, Clone, Copy)]
pub struct PoreEos {
    pub pot: Potential,
    pub g: f64,
    /// G_wg when the fluid carries gas.
    pub g_wg: Option<f64>,
}

impl PoreEos {
    /// Pressure of water at `rho_w` with gas at `rho_g` (ignored without gas).
    pub fn pressure(&self, rho_w: f64, rho_g: f64) -> f64 {
        let psi = self.pot.psi(rho_w, self.g);
        CS2 * rho_w + 0.5 * self.g * CS2 * psi * psi + self.gas_term(psi, rho_g)
    }

    /// The dissolved gas's share of [`PoreEos::pressure`]: c_s² ρ_g (1 + G_wg ψ(ρ_w)).
    pub fn gas_share(&self, rho_w: f64, rho_g: f64) -> f64 {
        self.gas_term(self.pot.psi(rho_w, self.g), rho_g)
    }

    fn gas_term(&self, psi: f64, rho_g: f64) -> f64 {
        self.g_wg
            .map_or(0.0, |g_wg| CS2 * rho_g + CS2 * g_wg * psi * rho_g)
    }

    /// [`PoreEos::gas_share`] at each node of `fluid`.
    pub fn gas_share_at<'a, L: Lattice, T: Real>(
        &'a self,
        fluid: &'a Fluid<L, T>,
    ) -> impl Fn(usize) -> f64 + 'a {
        let rho = fluid.density();
        let gas = fluid.gas_density();
        move |id| gas.map_or(0.0, |g| self.gas_share(rho[id], g[id]))
    }

    /// The pressure at each node of `fluid`, from the densities of its last step.
    pub fn at<'a, L: Lattice, T: Real>(
        &'a self,
        fluid: &'a Fluid<L, T>,
    ) -> impl Fn(usize) -> f64 + 'a {
        let rho = fluid.density();
        let gas = fluid.gas_density();
        move |id| self.pressure(rho[id], gas.map_or(0.0, |g| g[id]))
    }
}

/// One probe slab, model units.
#[derive(Debug, Clone)]
pub struct Slab {
    /// Prototype depth below the surface, m.
    pub depth_m: f64,
    /// Model elevations of the slab, m.
    pub z0: f64,
    pub z1: f64,
    /// Lattice layers covering the slab.
    pub k0: usize,
    pub k1: usize,
    /// Grains (indices) of the slab and of the layers above and below (for γ).
    pub grains: Vec<usize>,
    pub above: Vec<usize>,
    pub below: Vec<usize>,
    /// Distance between the centres of the layers above and below, model m.
    pub lever_m: f64,
    /// Values at the start of shaking.
    pub u0_pa: f64,
    pub sigma_v0_pa: f64,
    pub s0: f64,
}

/// One sample of one slab.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sample {
    pub ue_kpa: f64,
    pub ru: f64,
    pub sigma_zz_kpa: f64,
    pub tau_xz_kpa: f64,
    pub gamma_pct: f64,
    pub accel_g: f64,
    pub saturation: f64,
    pub cn: f64,
    pub cn_mech: f64,
}

/// Mean fluid pressure (Pa) over the liquid nodes (water density `rho` above
/// `threshold`) of lattice layers [k0, k1); `pressure_at(node)` in lattice units.
/// The runs pass the probes' bound (`FluidState::piezometer_threshold`), not the
/// liquid/vapour midpoint: what a piezometer reads is the bulk liquid's pressure, and at
/// an interface node the equation of state's pressure is not the mechanical one (the
/// pressure tensor's gradient terms balance it): over the midpoint's nodes the flat
/// slab's mean is 6.9 kPa low (test below), a bubble's slab in the demo 2–7 kPa
/// (docs/gas_component_plan.md, session 14). In a saturated run every pore node is bulk
/// liquid, so the bound changes nothing there.
#[allow(clippy::too_many_arguments)]
pub fn liquid_pressure_pa(
    owner: &[u32],
    rho: &[f64],
    grid: Grid,
    k0: usize,
    k1: usize,
    threshold: f64,
    pressure_at: impl Fn(usize) -> f64,
    units: &Units,
) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for k in k0..k1.min(grid.nz) {
        let b = grid.idx(0, 0, k);
        for id in b..b + grid.nx * grid.ny {
            if owner[id] == FLUID && rho[id] > threshold {
                sum += pressure_at(id);
                n += 1;
            }
        }
    }
    if n == 0 {
        return f64::NAN;
    }
    units.pressure_to_pa(sum / n as f64)
}

/// Unwrapped grain positions: the DEM wraps positions into the periodic box, so the
/// displacement is accumulated by minimum image between samples.
#[derive(Debug, Clone)]
pub struct Tracker {
    pub last: Vec<[f64; 3]>,
    pub disp: Vec<[f64; 3]>,
    pub last_v: Vec<[f64; 3]>,
    pub accel: Vec<[f64; 3]>,
}

impl Tracker {
    pub fn new(dem: &Dem) -> Self {
        let p = dem.particles();
        Self {
            last: p.x.clone(),
            disp: vec![[0.0; 3]; p.len()],
            last_v: p.v.clone(),
            accel: vec![[0.0; 3]; p.len()],
        }
    }

    /// Advances the unwrapped displacements and the accelerations (Δv/Δt, model units).
    pub fn update(&mut self, dem: &Dem, dt_s: f64) {
        let p = dem.particles();
        let dom = dem.domain();
        for i in 0..p.len() {
            let d = dom.min_image([
                p.x[i][0] - self.last[i][0],
                p.x[i][1] - self.last[i][1],
                p.x[i][2] - self.last[i][2],
            ]);
            for c in 0..3 {
                self.disp[i][c] += d[c];
                self.accel[i][c] = (p.v[i][c] - self.last_v[i][c]) / dt_s;
            }
            self.last[i] = p.x[i];
            self.last_v[i] = p.v[i];
        }
    }

    fn mean(&self, set: &[usize], f: impl Fn(usize) -> f64) -> f64 {
        if set.is_empty() {
            return f64::NAN;
        }
        set.iter().map(|&i| f(i)).sum::<f64>() / set.len() as f64
    }
}

/// The deposit surface (model m): mean top of the grains within one mean diameter of the
/// highest grain top.
pub fn surface_m(dem: &Dem, d_mean: f64) -> (f64, Vec<usize>) {
    let p = dem.particles();
    let top = (0..p.len())
        .map(|i| p.x[i][2] + p.radius[i])
        .fold(0.0, f64::max);
    let set: Vec<usize> = (0..p.len())
        .filter(|&i| p.x[i][2] + p.radius[i] > top - d_mean)
        .collect();
    let s = set.iter().map(|&i| p.x[i][2] + p.radius[i]).sum::<f64>() / set.len().max(1) as f64;
    (s, set)
}

/// Builds the slabs at the configured depths.
pub fn slabs(
    dem: &Dem,
    depths_m: &[f64],
    g_level: f64,
    surface: f64,
    thickness: f64,
    units: &Units,
) -> Vec<Slab> {
    let p = dem.particles();
    let in_range = |z0: f64, z1: f64| -> Vec<usize> {
        (0..p.len())
            .filter(|&i| p.x[i][2] >= z0 && p.x[i][2] < z1)
            .collect()
    };
    depths_m
        .iter()
        .map(|&d| {
            let zc = surface - d / g_level;
            let (z0, z1) = (zc - 0.5 * thickness, zc + 0.5 * thickness);
            // Lattice layers: node k sits at model z = (k − ½) δx.
            let k0 = (units.length_to_lu(z0) + 0.5).ceil().max(1.0) as usize;
            let k1 = (units.length_to_lu(z1) + 0.5).ceil().max(k0 as f64 + 1.0) as usize;
            Slab {
                depth_m: d,
                z0,
                z1,
                k0,
                k1,
                grains: in_range(z0, z1),
                above: in_range(z1, z1 + thickness),
                below: in_range((z0 - thickness).max(0.0), z0),
                lever_m: 2.0 * thickness,
                u0_pa: 0.0,
                sigma_v0_pa: 0.0,
                s0: 1.0,
            }
        })
        .collect()
}

/// Measures one slab. `u_pa` is the slab's mean liquid pressure now, `s` its saturation.
pub fn sample(slab: &Slab, dem: &Dem, tr: &Tracker, u_pa: f64, s: f64, g_level: f64) -> Sample {
    let st = slab_stress(dem, slab.z0, slab.z1);
    let co = slab_coordination(dem, slab.z0, slab.z1);
    let ue = u_pa - slab.u0_pa;
    let ux_above = tr.mean(&slab.above, |i| tr.disp[i][0]);
    let ux_below = tr.mean(&slab.below, |i| tr.disp[i][0]);
    let ax = tr.mean(&slab.grains, |i| tr.accel[i][0]);
    Sample {
        ue_kpa: ue / 1e3,
        ru: ue / slab.sigma_v0_pa,
        sigma_zz_kpa: st[2][2] / 1e3,
        tau_xz_kpa: st[0][2] / 1e3,
        gamma_pct: 100.0 * (ux_above - ux_below) / slab.lever_m,
        accel_g: ax / g_level / quicksand_dem::G0,
        saturation: s,
        cn: co.z,
        cn_mech: co.z_mechanical,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{builtin, derived};
    use crate::run::setup::{flat_slab, fluid_state_of};
    use quicksand_lbm::D3Q15;

    /// A flat liquid–vapour slab at rest is in mechanical equilibrium: the normal pressure
    /// is the same at every node, so a piezometer in its liquid reads the bulk liquid's
    /// equation-of-state pressure. The mean over the nodes above the probes' bound
    /// (`FluidState::piezometer_threshold`) reads it; the mean over the nodes above the
    /// liquid/vapour midpoint takes in the liquid side of the two interfaces, where the
    /// equation of state's pressure is not the mechanical one, and misses it.
    #[test]
    fn the_bulk_liquid_mean_reads_the_flat_interface_pressure() {
        let mut cfg = builtin::demo(1.0);
        cfg.bubbles.top_pressure = "coexistence".into();
        let pot = derived::potential(&cfg);
        let slab = flat_slab::<D3Q15>(&cfg, pot).unwrap();
        let fs = fluid_state_of(&cfg, pot, &slab).unwrap();
        let nz = slab.rho.len();
        let grid = Grid::new(3, 1, nz);
        let rho: Vec<f64> = (0..grid.n())
            .map(|id| slab.rho[grid.coords(id)[2]])
            .collect();
        let owner = vec![FLUID; grid.n()];
        let eos = PoreEos {
            pot,
            g: cfg.multiphase.g,
            g_wg: None,
        };
        let units = derived::units(&cfg, fs.rho_liquid).unwrap();
        let p_bulk = units.pressure_to_pa(eos.pressure(slab.rho_liquid, 0.0));
        let mean = |threshold: f64| {
            liquid_pressure_pa(
                &owner,
                &rho,
                grid,
                0,
                nz,
                threshold,
                |id| eos.pressure(rho[id], 0.0),
                &units,
            )
        };
        let bulk = mean(fs.piezometer_threshold()) - p_bulk;
        let mid = mean(0.5 * (fs.rho_liquid + fs.rho_vapor)) - p_bulk;
        println!("piezometer mean − p_l {bulk:.1} Pa, midpoint mean − p_l {mid:.1} Pa");
        // 0.5 kPa: 0.1 in r_u at the demo's shallowest probe (σ'_v0 5.3 kPa). The
        // midpoint mean must miss by more than four times that, or the bound is moot.
        assert!(bulk.abs() < 0.5e3, "piezometer mean off by {bulk} Pa");
        assert!(mid.abs() > 2.0e3, "midpoint mean off by only {mid} Pa");
    }
}
