//! The coupled fluid with a non-condensable gas: step 3 of `docs/gas_component_plan.md`.
//! The two-component model of [`crate::binary`] (water + an ideal gas with a cross
//! repulsion G_wg; one collision, Guo's source per component at the common velocity)
//! inside [`Fluid`], so that the grains' bounce-back, momentum exchange and refills see
//! both components:
//!
//! - the gas is a second structure-of-arrays population set with its own staging record:
//!   [`Fluid::prepare_with`] stages both sets with the same links and bodies
//!   ([`bounce_back::stage`], the Ladd term with each component's own density), handing
//!   every link of both to the coupling's hook (the water's planes first, then the
//!   gas's), then computes ρ_w, ψ_w and ρ_g from plain pulls (the solid slots hold the
//!   bounced values); the solids take the neutral values of both potentials
//!   ([`stream_collide::psi_virtual_walls`]);
//! - the step restages both record lists row by row when a body's motion changed (the
//!   links of that body only), then
//!   collides each row with the two-component row kernel ([`binary::RowScratch`]), then
//!   applies the top face to both ([`binary::top_face`]).
//!
//! Restrictions (checked by [`FluidParams::validate`]): Guo forcing, neutral wetting (a
//! solid carries its fluid neighbours' ψ_w and ρ_g, so it adds no interaction force of
//! its own: the model [`crate::binary`] was verified with). The vector single-component
//! kernel is not used with gas. The independent reference is [`binary::BinaryFluid`],
//! whose bounce-back is applied in its pull (not staged): `tests/fluid_gas.rs`.

use rayon::prelude::*;

use super::{book_planes, Fluid, FluidParams};
use crate::binary::{self, Fields, Kernel, RowScratch};
use crate::boundary::bounce_back::{self, restage_row, source_rows, LinkHook, LinkPlane};
use crate::boundary::bounce_back::{Restaging, Staging};
use crate::boundary::FLUID;
use crate::equilibrium::feq;
use crate::grid::Grid;
use crate::lattice::{Lattice, Q_MAX};
use crate::memory::node_vec;
use crate::real::Real;
use crate::stream_collide::{Pops, SyncPtr};

/// The gas component of a Shan–Chen fluid ([`crate::ShanChen::gas`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gas {
    /// Water–gas cross repulsion G_wg (≥ 0; 5 is the verified choice,
    /// `docs/gas_component_plan.md`).
    pub g_wg: f64,
}

/// The gas's populations and fields.
pub(crate) struct GasState<T> {
    pub(crate) f: Vec<T>,
    pub(crate) f_next: Vec<T>,
    /// ρ_g of every node as of the last staging (solids: their neutral value).
    pub(crate) rho: Vec<f64>,
    pub(crate) near_rho: Vec<f64>,
    pub(crate) staged_links: Vec<LinkPlane>,
}

impl<T: Real> GasState<T> {
    pub(crate) fn new(q: usize, grid: &Grid) -> Self {
        let n = grid.n();
        Self {
            f: node_vec(q * n, T::default()),
            f_next: node_vec(q * n, T::default()),
            rho: node_vec(n, 0.0),
            near_rho: node_vec(n, 0.0),
            staged_links: vec![LinkPlane::default(); grid.nz],
        }
    }
}

impl FluidParams {
    /// The two-component row kernel's constants, when the fluid has gas.
    pub(crate) fn gas_kernel(&self) -> Option<Kernel> {
        let sc = self.shan_chen?;
        let gas = sc.gas?;
        Some(Kernel {
            water: sc.potential,
            g_ww: sc.g,
            g_wg: gas.g_wg,
            accel: self.accel,
            rates: self.collision.rates(),
        })
    }
}

impl<L: Lattice, T: Real> Fluid<L, T> {
    /// Whether the fluid carries a gas component.
    pub fn has_gas(&self) -> bool {
        self.gas.is_some()
    }

    /// Sets the gas at every fluid node to equilibrium at the (ρ_g, u) given by
    /// `init(x, y, z)` (nothing without gas).
    pub fn init_gas_with(&mut self, init: impl Fn(usize, usize, usize) -> (f64, [f64; 3])) {
        self.prepared = false;
        let g = self.grid;
        let n = g.n();
        let Some(gas) = self.gas.as_mut() else {
            return;
        };
        let mut fe = [0.0; Q_MAX];
        for id in 0..n {
            let [x, y, z] = g.coords(id);
            let (rho, u) = init(x, y, z);
            feq::<L>(rho, u, &mut fe);
            for i in 0..L::Q {
                gas.f[i * n + id] = T::from_f64(fe[i]);
            }
            gas.rho[id] = rho;
        }
    }

    /// Gas population i at node `id` (post-collision); 0 without gas.
    pub fn gas_population(&self, i: usize, id: usize) -> f64 {
        self.gas
            .as_ref()
            .map_or(0.0, |g| g.f[i * self.grid.n() + id].to_f64())
    }

    /// Sets gas population i at node `id` (ignored without gas).
    pub fn set_gas_population(&mut self, i: usize, id: usize, v: f64) {
        let n = self.grid.n();
        if let Some(g) = self.gas.as_mut() {
            g.f[i * n + id] = T::from_f64(v);
            self.prepared = false;
        }
    }

    /// ρ_g of every node as of the last staging ([`Fluid::prepare`] or the start of the
    /// last step; solids hold their neutral value); None without gas.
    pub fn gas_density(&self) -> Option<&[f64]> {
        self.gas.as_ref().map(|g| g.rho.as_slice())
    }

    /// The gas's bounce-back links of the last staging (as [`Fluid::staged_links`]).
    pub fn gas_staged_links(&self) -> Option<&[LinkPlane]> {
        self.gas.as_ref().map(|g| g.staged_links.as_slice())
    }

    /// Total gas mass Σ f_g over fluid nodes (0 without gas).
    pub fn gas_mass(&self) -> f64 {
        self.gas.as_ref().map_or(0.0, |g| self.mass_of(&g.f))
    }

    /// [`Fluid::prepare_with`]'s staging with gas: both sets staged (the hook sees the
    /// water's links, then the gas's: planes returned in that order), then the densities.
    pub(crate) fn stage_two<H: LinkHook<L, T>>(&mut self, hook: &H) -> Vec<H::Plane> {
        let gas = self.gas.as_mut().expect("a fluid with gas");
        let water = Staging::new(
            &self.links,
            &self.bodies,
            &mut self.near_rho,
            &mut self.staged_links,
        );
        let mut planes = bounce_back::stage::<L, T, H>(
            &self.grid,
            &mut self.f,
            &self.row_flagged,
            &self.owner,
            &water,
            hook,
        );
        let gas_st = Staging::new(
            &self.links,
            &self.bodies,
            &mut gas.near_rho,
            &mut gas.staged_links,
        )
        .of_gas();
        planes.extend(bounce_back::stage::<L, T, H>(
            &self.grid,
            &mut gas.f,
            &self.row_flagged,
            &self.owner,
            &gas_st,
            hook,
        ));
        self.staging_busy_s += water.busy_s() + gas_st.busy_s();
        book_planes(&mut self.planes_staged, self.grid.nz, &water);
        book_planes(&mut self.planes_staged, self.grid.nz, &gas_st);
        let kernel = self.params.gas_kernel().expect("gas parameters");
        let (grid, f, fg) = (self.grid, &self.f, &gas.f);
        let row_pull = |y: usize, z: usize| {
            let rows = source_rows::<L>(&grid, y, z);
            let nx = grid.nx;
            move |s: usize, i: usize, out: &mut [f64]| {
                let f = if s == 0 { f } else { fg };
                binary::shifted(&f[rows[i]..rows[i] + nx], -L::E[i][0], out)
            }
        };
        // Plain pulls (the bounce-back is staged in the solid slots); z is not periodic
        // under a top face: the floor's neutral values come from its upper side (the seam
        // fix of `crate::binary`).
        binary::densities::<L, _>(
            &grid,
            &kernel,
            (&self.flags, &self.row_flagged),
            [&mut self.rho, &mut gas.rho],
            &mut self.psi,
            self.params.top_density.is_some(),
            row_pull,
        );
        planes
    }

    /// The step's collision with gas (staging done): restaging of both record lists
    /// where a body's motion changed, the two-component row kernel, the top face.
    pub(crate) fn advance_two(&mut self, restage: bool, with_moments: bool) {
        let grid = self.grid;
        let n = grid.n();
        let kernel = self.params.gas_kernel().expect("gas parameters");
        let gas = self.gas.as_mut().expect("a fluid with gas");
        // Only the links of bodies whose motion changed since the staging (both
        // components were staged with the same motions, so they share the flags).
        let water = Restaging::new(&self.bodies, &self.staged_links).after(&self.staged_bodies);
        let gas_rs = water.of_planes(&gas.staged_links);
        let rs = [water, gas_rs];
        let src = [Pops::new(&mut self.f), Pops::new(&mut gas.f)];
        let dst = [
            SyncPtr(self.f_next.as_mut_ptr()),
            SyncPtr(gas.f_next.as_mut_ptr()),
        ];
        let u_out = with_moments.then_some(SyncPtr(self.u.as_mut_ptr()));
        let fields = Fields {
            psi_w: &self.psi,
            rho: [&self.rho, &gas.rho],
        };
        let (flags, row_flagged) = (&self.flags, &self.row_flagged);
        (0..grid.nz).into_par_iter().for_each(|z| {
            let nx = grid.nx;
            let mut row = RowScratch::new(L::Q, nx);
            for y in 0..grid.ny {
                let flagged = row_flagged[grid.row(y, z)];
                if restage && flagged {
                    for (s, r) in rs.iter().enumerate() {
                        let t = crate::clock::ticks();
                        // SAFETY: the row's own links; the slots they write are pulled by
                        // the row's own nodes alone, next.
                        unsafe { restage_row::<L, T>(&grid, src[s], r, y, z) };
                        r.add_busy(crate::clock::since(t));
                    }
                }
                let rows = source_rows::<L>(&grid, y, z);
                let (_, nbr) = binary::row_tables::<L>(&grid, y, z);
                let first = grid.idx(0, y, z);
                let mut pull = |s: usize, i: usize, out: &mut [f64]| {
                    // SAFETY: the source row of direction i is pulled by this row alone.
                    let run = unsafe { src[s].slice(rows[i], nx) };
                    binary::shifted(run, -L::E[i][0], out);
                };
                row.collide::<L>(&fields, &kernel, first, &nbr, &mut pull);
                let solids = flagged.then(|| &flags[first..first + nx]);
                // SAFETY: row (y, z) of `dst` and of u is this task's alone; nothing reads
                // `dst` during the pass.
                unsafe { row.store::<L, T>(dst, n, first, solids, u_out) };
            }
        });
        self.staging_busy_s += rs[0].busy_s() + rs[1].busy_s();
        if let Some(rho_b) = self.params.top_density {
            let owner = &self.owner;
            binary::top_face::<L, T>(
                &grid,
                [&mut self.f_next, &mut gas.f_next],
                |id| owner[id] == FLUID,
                rho_b,
            );
        }
        std::mem::swap(&mut gas.f, &mut gas.f_next);
    }
}
