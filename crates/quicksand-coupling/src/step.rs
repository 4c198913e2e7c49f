//! The coupled system: one fluid, one DEM, one unit system. [`CoupledSystem::step`] is the
//! paper's §2.3 loop as named, timed stages:
//! map grains → fluid forces and torques → N_sub DEM sub-steps → stream/collide with
//! bounce-back at the grains' mean motion over the sub-steps (the implicit coupling,
//! [`CouplingParams::implicit_drag`], default). With it off, the paper's explicit order:
//! the bounce-back uses the motion the forces were computed with, then the DEM runs.
//!
//! Fluid gravity (SPEC §2.3): with [`FluidGravity::Off`] (the paper's default) the fluid
//! is weightless, its pressure is the excess pore pressure, and the DEM applies the
//! buoyant weight (ρ_s − ρ_f) g; with [`FluidGravity::On`] the fluid carries a body force
//! ρ g and the grains their full weight, so buoyancy comes from the hydrostatic pressure.

use quicksand_dem::Dem;
use quicksand_lbm::units::Units;
use quicksand_lbm::{Fluid, Lattice, Real};

use crate::coupling::{CouplingParams, FluidGrainCoupling, GrainLu};
use crate::error::CouplingError;
use crate::frame::LatticeFrame;
use crate::subcycle;
use crate::timing::{timed, StageTimes};

/// Whether the fluid carries its weight (SPEC §2.3 `fluid_gravity`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FluidGravity {
    /// Weightless fluid, buoyant grain weight (paper).
    #[default]
    Off,
    /// Body force ρ g on the fluid, full grain weight.
    On,
}

impl FluidGravity {
    /// The fluid's body acceleration (lattice units) for gravity `g_m_s2` (model units).
    pub fn fluid_accel_lu(self, units: &Units, g_m_s2: [f64; 3]) -> [f64; 3] {
        match self {
            FluidGravity::Off => [0.0; 3],
            FluidGravity::On => g_m_s2.map(|a| units.acceleration_to_lu(a)),
        }
    }

    /// The fluid density the DEM uses for the buoyant weight, kg/m³.
    pub fn dem_buoyancy_density(self, units: &Units, rho_liquid_lattice: f64) -> f64 {
        match self {
            FluidGravity::Off => units.density_to_kg_m3(rho_liquid_lattice),
            FluidGravity::On => 0.0,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            FluidGravity::Off => "off (buoyant grain weight)",
            FluidGravity::On => "on (fluid body force, full grain weight)",
        }
    }
}

/// A fluid and its grains, coupled.
pub struct CoupledSystem<L: Lattice, T: Real> {
    pub fluid: Fluid<L, T>,
    pub dem: Dem,
    units: Units,
    frame: LatticeFrame,
    gravity: FluidGravity,
    pub(crate) coupling: FluidGrainCoupling,
    n_sub: usize,
    pub(crate) grains: Vec<GrainLu>,
    pub(crate) steps: u64,
    /// Grain velocities and angular velocities (model units) at the start of the previous
    /// LBM step, for the added-mass stabilisation.
    pub(crate) prev_motion: subcycle::GrainMotions,
    /// Scratch: the grains' v and ω averaged over the last step's DEM sub-steps.
    mean_motion: subcycle::GrainMotions,
}

impl<L: Lattice, T: Real> CoupledSystem<L, T> {
    /// Couples `fluid` and `dem`. Checks δt_LBM = N_sub δt_DEM and that the fluid's body
    /// force and the DEM's buoyancy agree with `gravity` (for `Off`, the fluid may carry
    /// another body force, e.g. a driving pressure gradient, but the DEM must apply the
    /// buoyant weight with the fluid density of `rho_liquid_lattice`).
    pub fn new(
        mut fluid: Fluid<L, T>,
        dem: Dem,
        units: Units,
        frame: LatticeFrame,
        gravity: FluidGravity,
        rho_liquid_lattice: f64,
        params: CouplingParams,
    ) -> Result<Self, CouplingError> {
        let n_sub = subcycle::substeps(&units, dem.dt())?;
        let g = dem.params().gravity_m_s2;
        let rho_b = dem.params().buoyancy_fluid_density_kg_m3;
        let want_rho_b = gravity.dem_buoyancy_density(&units, rho_liquid_lattice);
        if (rho_b - want_rho_b).abs() > 1e-9 * want_rho_b.max(1.0) {
            return Err(CouplingError::invalid(
                "buoyancy_fluid_density_kg_m3",
                rho_b,
                "the fluid density with fluid_gravity off, 0 with it on",
            ));
        }
        if gravity == FluidGravity::On {
            let want = gravity.fluid_accel_lu(&units, g);
            let have = fluid.params().accel;
            let scale = want.iter().map(|a| a.abs()).fold(0.0, f64::max).max(1e-300);
            if (0..3).any(|c| (have[c] - want[c]).abs() > 1e-9 * scale) {
                return Err(CouplingError::invalid(
                    "fluid accel (lattice)",
                    format!("{have:?}"),
                    "the DEM gravity in lattice units when fluid_gravity is on",
                ));
            }
        }
        let grains = Self::grains_lu_of(&dem, &units, &frame);
        let coupling = FluidGrainCoupling::new(&mut fluid, &grains, params)?;
        let mut dem = dem;
        if params.virtual_mass_coefficient > 0.0 {
            let rho_f = units.density_to_kg_m3(rho_liquid_lattice);
            let p = dem.particles();
            let mv: Vec<[f64; 2]> = (0..p.len())
                .map(|i| {
                    let m = params.virtual_mass_coefficient * rho_f * p.volume(i);
                    [m, 0.4 * m * p.radius[i] * p.radius[i]]
                })
                .collect();
            dem.set_virtual_mass(&mv)?;
        }
        let prev_motion = (dem.particles().v.clone(), dem.particles().w.clone());
        Ok(Self {
            fluid,
            dem,
            units,
            frame,
            gravity,
            coupling,
            n_sub,
            grains,
            steps: 0,
            prev_motion,
            mean_motion: (Vec::new(), Vec::new()),
        })
    }

    fn grains_lu_of(dem: &Dem, units: &Units, frame: &LatticeFrame) -> Vec<GrainLu> {
        let p = dem.particles();
        let dt = units.time_to_s(1.0);
        (0..p.len())
            .map(|i| GrainLu {
                center: frame.position_to_lu(units, p.x[i]),
                radius: units.length_to_lu(p.radius[i]),
                velocity: p.v[i].map(|v| units.velocity_to_lu(v)),
                // rad/s → rad per lattice step.
                omega: p.w[i].map(|w| w * dt),
            })
            .collect()
    }

    /// One coupled step: map grains → fluid forces → N_sub DEM sub-steps → stream/collide
    /// with bounce-back (see the module documentation for the two orders).
    pub fn step(&mut self) -> Result<(), CouplingError> {
        self.advance(false)
    }

    /// As [`Self::step`], recording fluid density and velocity.
    pub fn step_with_moments(&mut self) -> Result<(), CouplingError> {
        self.advance(true)
    }

    fn advance(&mut self, with_moments: bool) -> Result<(), CouplingError> {
        let mut dem_time = 0.0;
        timed(&mut dem_time, || {
            self.grains = Self::grains_lu_of(&self.dem, &self.units, &self.frame);
        });
        let implicit = self.coupling.params.implicit_drag;
        let forces = self.coupling.begin(&mut self.fluid, &self.grains)?.to_vec();
        let drag = implicit.then(|| self.coupling.drag().to_vec());
        let r = timed(&mut dem_time, || {
            let p = self.dem.particles();
            let now = (p.v.clone(), p.w.clone());
            let prev = std::mem::replace(&mut self.prev_motion, now);
            subcycle::run(
                &mut self.dem,
                &self.units,
                &forces,
                drag.as_deref(),
                Some(&prev),
                self.n_sub,
                implicit.then_some(&mut self.mean_motion),
            )
        });
        self.coupling.times_mut().dem += dem_time;
        r?;
        if implicit {
            // The bounce-back moves the solids with the grains' mean motion over the
            // sub-steps, the one their implicit drag answered (CouplingParams::implicit_drag).
            let (mv, mw) = &self.mean_motion;
            let dt = self.units.time_to_s(1.0);
            for (i, g) in self.grains.iter_mut().enumerate() {
                g.velocity = mv[i].map(|v| self.units.velocity_to_lu(v));
                g.omega = mw[i].map(|w| w * dt);
            }
        }
        self.coupling
            .finish(&mut self.fluid, &self.grains, with_moments)?;
        self.steps += 1;
        Ok(())
    }

    /// LBM steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// DEM sub-steps per LBM step.
    pub fn n_sub(&self) -> usize {
        self.n_sub
    }

    pub fn units(&self) -> &Units {
        &self.units
    }

    pub fn frame(&self) -> &LatticeFrame {
        &self.frame
    }

    pub fn gravity(&self) -> FluidGravity {
        self.gravity
    }

    pub fn coupling(&self) -> &FluidGrainCoupling {
        &self.coupling
    }

    /// The grains as the fluid saw them at the last step (lattice units).
    pub fn grains_lu(&self) -> &[GrainLu] {
        &self.grains
    }

    /// Wall time per stage.
    pub fn times(&self) -> &StageTimes {
        self.coupling.times()
    }

    /// Total momentum of fluid plus grains, lattice units.
    pub fn total_momentum_lu(&self) -> [f64; 3] {
        let mut p = self.fluid.total_momentum();
        let g = self.dem.particles();
        for i in 0..g.len() {
            let m = self.units.mass_to_lu(g.mass[i]);
            for c in 0..3 {
                p[c] += m * self.units.velocity_to_lu(g.v[i][c]);
            }
        }
        p
    }

    /// Relative fluid mass drift since the coupling started (or since
    /// [`Self::reset_mass_reference`]).
    pub fn mass_drift(&self) -> f64 {
        self.coupling.mass_drift(&self.fluid)
    }

    /// Measures the mass drift from the fluid's present mass on (after placing bubbles).
    pub fn reset_mass_reference(&mut self) {
        self.coupling.reset_mass_reference(&self.fluid);
    }
}
