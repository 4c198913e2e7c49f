//! The `verify gas-bubble` case: a gas bubble in a water column under a constant-pressure
//! top ([`crate::binary`], docs/gas_component_plan.md step 2), against the same column's
//! single-component vapour bubble.
//!
//! A column nx × nx × nz (floor at z = 0, top face at the water's mean-field coexistence
//! density, so at the coexistence pressure p0; no gravity) holds a bubble of radius R at
//! mid-height, filled with gas at density ρ_g0. Three phases:
//! 1. `steps` steps at p0: the bubble must keep its size over the second half (a vapour
//!    bubble is a critical nucleus at constant pressure, SPEC §9), and the gas its mass;
//! 2. the same column without gas (G_wg = 0, ρ_g = 0) for `steps` steps: the vapour
//!    bubble must condense (the reason for the gas);
//! 3. `steps` more steps of the gas column with the top density raised by `top_rise`:
//!    the bubble must shrink as an ideal gas of fixed amount, p_g V = const (Boyle).
//!
//! V is the equimolar (Gibbs) volume of the water: the water missing from the column
//! against the far liquid's density, over the liquid–inside density difference; R is
//! (3V/4π)^(1/3).

use crate::binary::{BinaryFluid, BinaryParams, GAS, WATER};
use crate::error::LbmError;
use crate::grid::Grid;
use crate::lattice::{Lattice, CS2, D3Q19};
use crate::multiphase::coexistence::mechanical_stability;
use crate::real::Real;
use quicksand_report::Report;

/// Inputs of the case (lattice units; D3Q19, the paper's water).
#[derive(Debug, Clone, PartialEq)]
pub struct GasBubbleInput {
    /// Column width (nodes, x and y).
    pub nx: usize,
    /// Column height (nodes, with the floor and the top face).
    pub nz: usize,
    /// Initial bubble radius (nodes).
    pub radius: f64,
    /// Initial gas density inside the bubble.
    pub rho_gas: f64,
    /// Water–gas cross repulsion.
    pub g_wg: f64,
    /// BGK relaxation time of both components.
    pub tau: f64,
    /// Steps of each phase.
    pub steps: usize,
    /// Rise of the top's water density in phase 3.
    pub top_rise: f64,
}

impl Default for GasBubbleInput {
    fn default() -> Self {
        Self {
            nx: 24,
            nz: 48,
            radius: 7.0,
            rho_gas: 0.15,
            g_wg: 5.0,
            tau: 1.0,
            steps: 4000,
            top_rise: 0.035,
        }
    }
}

impl GasBubbleInput {
    /// Checks the inputs, naming the first one out of range.
    pub fn validate(&self) -> Result<(), LbmError> {
        if !(self.radius.is_finite() && self.radius >= 3.0) {
            return Err(LbmError::invalid("radius", self.radius, ">= 3 nodes"));
        }
        let need = (2.0 * self.radius + 6.0).ceil() as usize;
        if self.nx < need {
            return Err(LbmError::invalid(
                "nx",
                self.nx,
                &format!(">= 2 radius + 6 = {need} (bubble, interface and liquid across)"),
            ));
        }
        if self.nz < 2 * need {
            return Err(LbmError::invalid(
                "nz",
                self.nz,
                &format!(
                    ">= 2 (2 radius + 6) = {} (liquid above and below)",
                    2 * need
                ),
            ));
        }
        if !(self.rho_gas.is_finite() && self.rho_gas > 0.0 && self.rho_gas <= 0.25) {
            return Err(LbmError::invalid(
                "rho_gas",
                self.rho_gas,
                "(0, 0.25] (denser gas drives the water inside negative at G_wg = 5)",
            ));
        }
        if self.steps < 200 {
            return Err(LbmError::invalid("steps", self.steps, ">= 200"));
        }
        if !(self.top_rise.is_finite() && self.top_rise > 0.0 && self.top_rise <= 0.1) {
            return Err(LbmError::invalid("top_rise", self.top_rise, "(0, 0.1]"));
        }
        BinaryParams::paper_water(self.tau, self.g_wg).validate()
    }
}

/// A measured column state.
struct State {
    radius: f64,
    volume: f64,
    p_gas: f64,
    p_out: f64,
    water_inside: f64,
}

struct Column {
    fl: BinaryFluid<D3Q19>,
    centre: usize,
    far: usize,
}

impl Column {
    fn new(inp: &GasBubbleInput, gas: bool) -> Result<Self, LbmError> {
        let grid = Grid::new(inp.nx, inp.nx, inp.nz);
        let g_wg = if gas { inp.g_wg } else { 0.0 };
        let mut p = BinaryParams::paper_water(inp.tau, g_wg);
        let co = mechanical_stability(&p.water, p.g_ww)
            .map_err(|e| LbmError::Setup(format!("coexistence of the water: {e}")))?;
        p.bottom_wall = true;
        p.top_water_density = Some(co.rho_liquid);
        let mut fl = BinaryFluid::<D3Q19>::new(grid, p)?;
        let c = [
            inp.nx as f64 / 2.0 - 0.5,
            inp.nx as f64 / 2.0 - 0.5,
            inp.nz as f64 / 2.0 - 1.5,
        ];
        let rho_gas = if gas { inp.rho_gas } else { 0.0 };
        place_bubble(&mut fl, c, inp.radius, rho_gas)?;
        let centre = grid.idx(inp.nx / 2, inp.nx / 2, inp.nz / 2 - 2);
        let far = grid.idx(inp.nx / 2, inp.nx / 2, inp.nz - 4);
        Ok(Self { fl, centre, far })
    }

    fn run(&mut self, steps: usize) {
        for _ in 0..steps {
            self.fl.step();
        }
        self.fl.refresh();
    }

    fn state(&self) -> State {
        let volume = equimolar_volume(&self.fl, self.centre, self.far);
        State {
            radius: equivalent_radius(volume),
            volume,
            p_gas: CS2 * self.fl.density(GAS)[self.centre],
            p_out: self.fl.pressure_at(self.far),
            water_inside: self.fl.density(WATER)[self.centre],
        }
    }
}

/// Sets the fluid to a bubble of radius `r0` centred at `c` (node coordinates) at rest:
/// the water at its mean-field vapour density inside and liquid density outside, across a
/// tanh profile 1.5 nodes wide, the gas at `rho_gas` inside and none outside.
pub fn place_bubble<L: Lattice, T: Real>(
    fl: &mut BinaryFluid<L, T>,
    c: [f64; 3],
    r0: f64,
    rho_gas: f64,
) -> Result<(), LbmError> {
    let p = *fl.params();
    let co = mechanical_stability(&p.water, p.g_ww)
        .map_err(|e| LbmError::Setup(format!("coexistence of the water: {e}")))?;
    fl.init_with(|x, y, z| {
        let d = ((x as f64 - c[0]).powi(2) + (y as f64 - c[1]).powi(2) + (z as f64 - c[2]).powi(2))
            .sqrt();
        let out = 0.5 * (1.0 + ((d - r0) / 1.5).tanh());
        (
            co.rho_vapor + (co.rho_liquid - co.rho_vapor) * out,
            rho_gas * (1.0 - out),
            [0.0; 3],
        )
    });
    Ok(())
}

/// The radius of a sphere of volume `v`, (3v/4π)^(1/3).
pub fn equivalent_radius(v: f64) -> f64 {
    (3.0 * v / (4.0 * std::f64::consts::PI)).cbrt()
}

/// The equimolar (Gibbs) volume of the bubble centred at node `centre`: the water missing
/// from the fluid nodes against liquid at the density of node `far`, over the liquid–
/// inside density difference (partial interface nodes count in proportion, so V does not
/// jump by whole nodes as a threshold count does); 0 where the centre holds liquid
/// (above half the far density). Densities as of the last density pass.
pub fn equimolar_volume(fl: &BinaryFluid<D3Q19>, centre: usize, far: usize) -> f64 {
    let rho = fl.density(WATER);
    let (rl, rin) = (rho[far], rho[centre]);
    if rin > 0.5 * rl {
        return 0.0;
    }
    let missing: f64 = (0..rho.len())
        .filter(|&id| !fl.is_solid(id))
        .map(|id| rl - rho[id])
        .sum();
    missing / (rl - rin)
}

/// Runs the case.
pub fn run(inp: &GasBubbleInput) -> Result<Report, LbmError> {
    inp.validate()?;
    let mut rep = Report::new("gas-bubble");
    rep.input("nx", inp.nx)
        .input("nz", inp.nz)
        .input("radius", inp.radius)
        .input("rho_gas", inp.rho_gas)
        .input("g_wg", inp.g_wg)
        .input("g_ww", -5.2)
        .input("tau", inp.tau)
        .input("steps", inp.steps)
        .input("top_rise", inp.top_rise)
        .input("lattice", "d3q19");

    // 1. The gas bubble at the coexistence pressure.
    let mut gas = Column::new(inp, true)?;
    let gas0 = gas.fl.total_mass(GAS);
    gas.run(inp.steps / 2);
    let half = gas.state();
    gas.run(inp.steps - inp.steps / 2);
    let held = gas.state();
    let drift = gas.fl.total_mass(GAS) / gas0 - 1.0;
    rep.metric("gas_radius_half", half.radius)
        .metric("gas_radius_end", held.radius);
    rep.check_relative("gas_radius_change", held.radius, half.radius, 0.02);
    rep.tolerance(
        "why_gas_radius_change",
        "2 %: the bubble settles within ~600 steps; a vapour bubble at constant pressure \
         condenses or grows without bound",
    );
    rep.metric("gas_mass_drift", drift);
    let drift_ok = drift.abs() < 1e-11;
    rep.tolerance(
        "gas_mass_drift",
        "|drift| < 1e-11 (round-off; no gas crosses the top)",
    );
    rep.pass &= drift_ok;

    // 2. The single-component vapour bubble of the same column.
    let mut vapour = Column::new(inp, false)?;
    vapour.run(inp.steps);
    let vap = vapour.state();
    rep.metric("vapour_radius_end", vap.radius);
    let vap_ok = vap.radius < 0.5 * held.radius;
    rep.tolerance(
        "vapour_radius_end",
        "< 0.5 gas_radius_end (the vapour bubble condenses at constant pressure)",
    );
    rep.pass &= vap_ok;

    // 3. Compression by a higher top pressure: Boyle.
    let mut q = *gas.fl.params();
    q.top_water_density = q.top_water_density.map(|r| r + inp.top_rise);
    gas.fl = gas.fl.with_params(q)?;
    gas.run(inp.steps);
    let comp = gas.state();
    rep.metric("p_out_before", held.p_out)
        .metric("p_out_after", comp.p_out)
        .metric("p_gas_before", held.p_gas)
        .metric("p_gas_after", comp.p_gas)
        .metric("volume_before", held.volume)
        .metric("volume_after", comp.volume)
        .metric("water_inside_after", comp.water_inside);
    let compressed = comp.volume < 0.9 * held.volume && comp.water_inside >= 0.0;
    rep.tolerance(
        "volume_after",
        "< 0.9 volume_before, with the water inside non-negative",
    );
    rep.pass &= compressed;
    let boyle = (comp.p_gas * comp.volume) / (held.p_gas * held.volume);
    rep.check_relative("boyle_ratio", boyle, 1.0, 0.08);
    rep.tolerance(
        "why_boyle_ratio",
        "8 %: V is the water's equimolar volume, not the gas's; at R ~ 6 the interface \
         shell (2-3 nodes) holds ~10 % of the gas, an O(width/R) uncertainty",
    );
    rep.reference("boyle_ratio", 1.0);
    Ok(rep)
}
