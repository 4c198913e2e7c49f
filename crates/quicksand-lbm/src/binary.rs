//! Water with a non-condensable gas: a two-component Shan–Chen fluid (multiphase
//! multicomponent), steps 1–2 of `docs/gas_component_plan.md`. Fluid-only: periodic, with
//! static solid nodes (halfway bounce-back), optionally a floor at z = 0 and a
//! constant-pressure face at the top; no moving grains yet.
//!
//! Components σ ∈ {water, gas} (Shan & Doolen 1995, J. Stat. Phys. 81, 379; Martys &
//! Chen 1996, Phys. Rev. E 53, 743; for unsaturated soils Galindo-Torres et al. 2013, the
//! paper's ref. 46):
//! - water: the scenarios' liquid, ψ_w(ρ_w) from a [`Potential`], self-interaction
//!   G_ww < 0 (liquid and its vapour);
//! - gas: ideal, ψ_g = ρ_g, no self-interaction, so p_g = c_s² ρ_g (Boyle);
//! - a cross repulsion G_wg > 0:
//!   F_w(x) = −ψ_w(x) Σ_i w_i [G_ww ψ_w(x + e_i) + G_wg ρ_g(x + e_i)] e_i,
//!   F_g(x) = −G_wg ρ_g(x) Σ_i w_i ψ_w(x + e_i) e_i, each plus ρ_σ a (gravity);
//! - both relax with one collision (BGK, or TRT as the scenarios) towards equilibria at
//!   the common velocity
//!   u = (Σ_σ Σ_i f_σi e_i + ½ Σ_σ F_σ)/Σ_σ ρ_σ, each component with its own force through
//!   Guo's source (the multicomponent form of Porter, Coon, Kang, Moore & Carey 2012,
//!   Phys. Rev. E 86, 036701). With one τ the sum over components is the single-fluid Guo
//!   scheme for the mixture, so the total momentum changes by exactly the total force;
//!   the components' relative motion (diffusion, D = c_s² (τ − ½)) is driven by the
//!   difference of their forces per unit mass.
//!
//! Bulk pressure (the gradient expansion of the forces, Σ_i w_i e_i e_i = c_s² I):
//! p = c_s² (ρ_w + ρ_g) + (c_s² G_ww/2) ψ_w² + c_s² G_wg ψ_w ρ_g.
//!
//! Gas dissolves in the liquid: its chemical potential is c_s² ln ρ_g + c_s² G_wg ψ_w, so
//! in equilibrium ρ_g(liquid)/ρ_g(bubble) ≈ exp(−G_wg (ψ_w,l − ψ_w,v)) (Henry's law with
//! that constant); G_wg sets how non-condensable a bubble is.
//!
//! Storage: two structure-of-arrays population sets `f[σ][i n + node]` in f64 (the
//! coupled runs' `Fluid` is generic over f32/f64; this model is f64 until it is coupled).
//! A step: density pass (ρ_σ of every node from the pulled populations, ψ_w stored once),
//! then one fused pull–force–collide pass row by row (every quantity a run over x, so the
//! loops vectorise), then the top face.

use rayon::prelude::*;

use crate::collision::{Collision, Rates};
use crate::equilibrium::feq_i;
use crate::error::LbmError;
use crate::forcing::guo;
use crate::grid::Grid;
use crate::lattice::{Lattice, CS2, Q_MAX};
use crate::multiphase::eos::Potential;
use crate::real::Real;
use crate::stream_collide::{psi_virtual_walls, SyncPtr, PLAIN, SOLID};

/// Index of the water component.
pub const WATER: usize = 0;
/// Index of the gas component.
pub const GAS: usize = 1;

/// Parameters of the two-component fluid (lattice units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BinaryParams {
    /// Collision of both components: BGK, or TRT (the even part relaxing at τ, which
    /// sets the viscosity, the odd part at the rate the magic Λ gives), as the scenarios'.
    pub collision: Collision,
    /// Water's pseudopotential.
    pub water: Potential,
    /// Water's self-interaction G_ww (< 0).
    pub g_ww: f64,
    /// Water–gas cross repulsion G_wg (≥ 0).
    pub g_wg: f64,
    /// Body acceleration (force density ρ_σ a on each component).
    pub accel: [f64; 3],
    /// Water density of the constant-pressure face z = nz − 1, if any (the gas there has
    /// a zero normal gradient, and no gas crosses the face: see `top_face`).
    pub top_water_density: Option<f64>,
    /// A floor of solid nodes at z = 0 (needed with a top face; neutral wetting as every
    /// solid: [`BinaryFluid::set_solid`]).
    pub bottom_wall: bool,
}

impl BinaryParams {
    /// The paper's water (ψ = 1 − e^(−ρ), G_ww = −5.2) with cross repulsion `g_wg`, BGK
    /// at τ.
    pub fn paper_water(tau: f64, g_wg: f64) -> Self {
        Self {
            collision: Collision::Bgk { tau },
            water: Potential::Exponential {
                psi0: 1.0,
                rho0: 1.0,
            },
            g_ww: -5.2,
            g_wg,
            accel: [0.0; 3],
            top_water_density: None,
            bottom_wall: false,
        }
    }

    /// Checks every parameter, naming the first one out of range.
    pub fn validate(&self) -> Result<(), LbmError> {
        self.collision.validate()?;
        if !(self.g_ww.is_finite() && self.g_ww < 0.0) {
            return Err(LbmError::invalid("g_ww", self.g_ww, "< 0"));
        }
        if !(self.g_wg.is_finite() && self.g_wg >= 0.0) {
            return Err(LbmError::invalid("g_wg", self.g_wg, ">= 0"));
        }
        self.water
            .validate(self.g_ww)
            .map_err(|e| LbmError::invalid("water", format!("{:?}", self.water), &e.to_string()))?;
        if self.accel.iter().any(|a| !a.is_finite()) {
            return Err(LbmError::invalid(
                "accel",
                format!("{:?}", self.accel),
                "finite values",
            ));
        }
        if let Some(r) = self.top_water_density {
            if !(r.is_finite() && r > 0.0) {
                return Err(LbmError::invalid("top_water_density", r, "> 0"));
            }
            if !self.bottom_wall {
                return Err(LbmError::invalid(
                    "bottom_wall",
                    false,
                    "true when top_water_density is set (the column needs a floor)",
                ));
            }
        }
        Ok(())
    }

    /// Bulk pressure of a uniform mixture.
    pub fn pressure(&self, rho_w: f64, rho_g: f64) -> f64 {
        let psi = self.water.psi(rho_w, self.g_ww);
        CS2 * (rho_w + rho_g) + 0.5 * CS2 * self.g_ww * psi * psi + CS2 * self.g_wg * psi * rho_g
    }
}

/// The two-component fluid: state, parameters and scratch.
pub struct BinaryFluid<L: Lattice, T: Real = f64> {
    grid: Grid,
    params: BinaryParams,
    /// Post-collision populations of each component, `f[σ][i n + node]`, stored as `T`
    /// (the arithmetic is f64 throughout, as in `Fluid`).
    f: [Vec<T>; 2],
    tmp: [Vec<T>; 2],
    /// ψ_w of every node (density pass).
    psi_w: Vec<f64>,
    /// ρ_σ of every node (density pass; the gas's ψ).
    rho: [Vec<f64>; 2],
    /// Barycentric velocity (with the half-force term) from the last collide pass.
    u: Vec<[f64; 3]>,
    /// Per node: `SOLID` (static: halfway bounce-back for both components) or `PLAIN`.
    flags: Vec<u8>,
    /// Per (y, z) row: whether any of its nodes is solid.
    row_solid: Vec<bool>,
    steps: u64,
    _l: std::marker::PhantomData<L>,
}

impl<L: Lattice, T: Real> BinaryFluid<L, T> {
    /// A box at rest, water density 1 and no gas, until [`BinaryFluid::init_with`].
    pub fn new(grid: Grid, params: BinaryParams) -> Result<Self, LbmError> {
        params.validate()?;
        let min_nz = if params.bottom_wall { 3 } else { 1 };
        for (key, v, min) in [
            ("nx", grid.nx, 1),
            ("ny", grid.ny, 1),
            ("nz", grid.nz, min_nz),
        ] {
            if v < min {
                return Err(LbmError::invalid(key, v, &format!(">= {min}")));
            }
        }
        let n = grid.n();
        let pops = || vec![T::from_f64(0.0); L::Q * n];
        let mut fl = Self {
            grid,
            params,
            f: [pops(), pops()],
            tmp: [pops(), pops()],
            psi_w: vec![0.0; n],
            rho: [vec![0.0; n], vec![0.0; n]],
            u: vec![[0.0; 3]; n],
            flags: vec![PLAIN; n],
            row_solid: vec![false; grid.rows()],
            steps: 0,
            _l: std::marker::PhantomData,
        };
        if params.bottom_wall {
            for id in 0..grid.nx * grid.ny {
                fl.set_solid(id);
            }
        }
        fl.init_with(|_, _, _| (1.0, 0.0, [0.0; 3]));
        Ok(fl)
    }

    /// The same state under new parameters (a changed top pressure, say), validated.
    pub fn with_params(mut self, params: BinaryParams) -> Result<Self, LbmError> {
        params.validate()?;
        if params.bottom_wall != self.params.bottom_wall {
            return Err(LbmError::invalid(
                "bottom_wall",
                params.bottom_wall,
                "unchanged (the wall layer holds no fluid)",
            ));
        }
        self.params = params;
        Ok(self)
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }

    pub fn params(&self) -> &BinaryParams {
        &self.params
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Makes node `id` a static solid (halfway bounce-back for both components, neutral
    /// wetting: its ψ_w and ρ_g are the w-weighted means of its fluid neighbours'
    /// (`stream_collide::psi_virtual_walls`, as the coupled solver's), so it exerts no
    /// Shan–Chen force of its own). Its populations are discarded.
    pub fn set_solid(&mut self, id: usize) {
        if self.flags[id] == SOLID {
            return;
        }
        let n = self.grid.n();
        self.flags[id] = SOLID;
        self.row_solid[id / self.grid.nx] = true;
        for f in &mut self.f {
            for i in 0..L::Q {
                f[i * n + id] = T::from_f64(0.0);
            }
        }
    }

    /// Whether node `id` is solid.
    pub fn is_solid(&self, id: usize) -> bool {
        self.flags[id] == SOLID
    }

    /// Sets every fluid node to equilibrium at (ρ_w, ρ_g, u) = `init(x, y, z)`; solid
    /// nodes hold nothing.
    pub fn init_with(&mut self, init: impl Fn(usize, usize, usize) -> (f64, f64, [f64; 3])) {
        let g = self.grid;
        let n = g.n();
        for id in 0..n {
            let [x, y, z] = g.coords(id);
            let (rw, rg, u) = if self.flags[id] == SOLID {
                (0.0, 0.0, [0.0; 3])
            } else {
                init(x, y, z)
            };
            for i in 0..L::Q {
                self.f[WATER][i * n + id] = T::from_f64(feq_i::<L>(i, rw, u));
                self.f[GAS][i * n + id] = T::from_f64(feq_i::<L>(i, rg, u));
            }
        }
        self.density_pass();
        self.u.iter_mut().for_each(|u| *u = [0.0; 3]);
    }

    /// Post-collision population i of component σ at node `id`.
    pub fn population(&self, sigma: usize, i: usize, id: usize) -> f64 {
        self.f[sigma][i * self.grid.n() + id].to_f64()
    }

    /// ρ_σ of every node as of the last density pass (the start of the last step; after
    /// [`BinaryFluid::refresh`], of the present populations).
    pub fn density(&self, sigma: usize) -> &[f64] {
        &self.rho[sigma]
    }

    /// The barycentric velocity of the last step's collision.
    pub fn velocity(&self) -> &[[f64; 3]] {
        &self.u
    }

    /// Recomputes densities and ψ from the present populations (what the next step will
    /// see), for measurements between steps.
    pub fn refresh(&mut self) {
        self.density_pass();
    }

    /// Bulk pressure at node `id` from the stored densities.
    pub fn pressure_at(&self, id: usize) -> f64 {
        self.params.pressure(self.rho[WATER][id], self.rho[GAS][id])
    }

    /// Total mass of component σ (post-collision populations, which stream without loss;
    /// solid nodes hold none).
    pub fn total_mass(&self, sigma: usize) -> f64 {
        self.f[sigma].iter().map(|v| v.to_f64()).sum()
    }

    /// Total momentum Σ_σ Σ_i f_σi e_i (post-collision).
    pub fn total_momentum(&self) -> [f64; 3] {
        let n = self.grid.n();
        let mut m = [0.0; 3];
        for f in &self.f {
            for i in 0..L::Q {
                let s: f64 = f[i * n..(i + 1) * n].iter().map(|v| v.to_f64()).sum();
                for (c, mc) in m.iter_mut().enumerate() {
                    *mc += L::EF[i][c] * s;
                }
            }
        }
        m
    }

    /// One step: density pass, fused pull–force–collide, top face.
    pub fn step(&mut self) {
        self.density_pass();
        self.collide_pass();
        std::mem::swap(&mut self.f, &mut self.tmp);
        if let Some(rho_top) = self.params.top_water_density {
            let flags = &self.flags;
            let [fw, fg] = &mut self.f;
            top_face::<L, T>(&self.grid, [fw, fg], |id| flags[id] != SOLID, rho_top);
        }
        self.steps += 1;
    }

    /// Population i of component σ that the nodes of the row starting at node `first`
    /// pull, into `out` (nx values, in x order): the source row `src` shifted by e_i,x
    /// periodically — one contiguous run per direction, so the passes read each
    /// population array in order — and, where the source node is solid, the node's own
    /// slot ī (halfway bounce-back).
    #[inline(always)]
    fn pull_row(&self, sigma: usize, src: usize, i: usize, first: usize, out: &mut [f64]) {
        let (n, nx) = (self.grid.n(), out.len());
        let f = &self.f[sigma];
        let ex = L::E[i][0];
        shifted(&f[i * n + src..i * n + src + nx], -ex, out);
        if self.row_solid[src / nx] {
            let own = L::OPP[i] * n + first;
            for (x, o) in out.iter_mut().enumerate() {
                if self.flags[src + Grid::wrap(x, -ex, nx)] == SOLID {
                    *o = f[own + x].to_f64();
                }
            }
        }
    }

    /// ρ_σ and ψ_w of every fluid node from the populations it pulls; solids take the
    /// neutral values of their fluid neighbours.
    fn density_pass(&mut self) {
        let g = self.grid;
        // The fields are overwritten row by row; their buffers are reused.
        let [mut rho_w, mut rho_g] = std::mem::take(&mut self.rho);
        let mut psi = std::mem::take(&mut self.psi_w);
        let this = &*self;
        let row_pull = |y: usize, z: usize| {
            let (src, _) = row_tables::<L>(&g, y, z);
            let first = g.idx(0, y, z);
            move |s: usize, i: usize, out: &mut [f64]| this.pull_row(s, src[i], i, first, out)
        };
        // The floor's neutral values from its upper side only: z is not periodic with a
        // floor.
        densities::<L, _>(
            &g,
            &this.kernel(),
            (&this.flags, &this.row_solid),
            [&mut rho_w, &mut rho_g],
            &mut psi,
            this.params.bottom_wall,
            row_pull,
        );
        self.rho = [rho_w, rho_g];
        self.psi_w = psi;
    }

    /// The interaction and collision constants of the row kernel.
    fn kernel(&self) -> Kernel {
        let p = &self.params;
        Kernel {
            water: p.water,
            g_ww: p.g_ww,
            g_wg: p.g_wg,
            accel: p.accel,
            rates: p.collision.rates(),
        }
    }

    fn collide_pass(&mut self) {
        let g = self.grid;
        let n = g.n();
        let kernel = self.kernel();
        let dst = [
            SyncPtr(self.tmp[WATER].as_mut_ptr()),
            SyncPtr(self.tmp[GAS].as_mut_ptr()),
        ];
        let u_out = SyncPtr(self.u.as_mut_ptr());
        let this = &*self;
        let fields = Fields {
            psi_w: &this.psi_w,
            rho: [&this.rho[WATER], &this.rho[GAS]],
        };
        (0..g.nz).into_par_iter().for_each(|z| {
            let nx = g.nx;
            let mut row = RowScratch::new(L::Q, nx);
            for y in 0..g.ny {
                let (src, nbr) = row_tables::<L>(&g, y, z);
                let first = g.idx(0, y, z);
                let mut pull =
                    |s: usize, i: usize, out: &mut [f64]| this.pull_row(s, src[i], i, first, out);
                row.collide::<L>(&fields, &kernel, first, &nbr, &mut pull);
                let solids = this.row_solid[first / nx].then(|| &this.flags[first..first + nx]);
                // SAFETY: row (y, z) of the scratch and of u is this task's alone.
                unsafe { row.store::<L, T>(dst, n, first, solids, Some(u_out)) };
            }
        });
    }
}

/// The constants of the two-component row kernel.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Kernel {
    pub water: Potential,
    pub g_ww: f64,
    pub g_wg: f64,
    pub accel: [f64; 3],
    pub rates: Rates,
}

/// The fields a row's collision reads around it (every node of the grid): ψ_w and ρ_σ,
/// solids holding their neutral values.
pub(crate) struct Fields<'a> {
    pub psi_w: &'a [f64],
    pub rho: [&'a [f64]; 2],
}

/// Per direction i, for the row (y, z): the first node of the row its nodes pull
/// population i from, and the first node of the row of their neighbours x + e_i.
#[inline(always)]
pub(crate) fn row_tables<L: Lattice>(
    g: &Grid,
    y: usize,
    z: usize,
) -> ([usize; Q_MAX], [usize; Q_MAX]) {
    let mut src = [0; Q_MAX];
    let mut nbr = [0; Q_MAX];
    for i in 0..L::Q {
        let e = L::E[i];
        src[i] = g.idx(0, Grid::wrap(y, -e[1], g.ny), Grid::wrap(z, -e[2], g.nz));
        nbr[i] = g.idx(0, Grid::wrap(y, e[1], g.ny), Grid::wrap(z, e[2], g.nz));
    }
    (src, nbr)
}

/// The density pass of both two-component solvers: ρ_w, ρ_g and ψ_w (`rho`, `psi`) of
/// every fluid node from the populations it pulls (`row_pull(y, z)`: the pull of row
/// (y, z), as [`row_densities`] takes it), plane-parallel; then the solids (`flags` per
/// node, and per row whether it has any) take the neutral values of both interaction
/// potentials ([`psi_virtual_walls`]; `walled`: z is not periodic, a floor's values come
/// from its upper side).
pub(crate) fn densities<L: Lattice, P>(
    g: &Grid,
    kernel: &Kernel,
    (flags, row_flagged): (&[u8], &[bool]),
    rho: [&mut [f64]; 2],
    psi: &mut [f64],
    walled: bool,
    row_pull: impl Fn(usize, usize) -> P + Sync,
) where
    P: FnMut(usize, usize, &mut [f64]),
{
    let nxy = g.nx * g.ny;
    let [rw, rg] = rho;
    rw.par_chunks_mut(nxy)
        .zip(rg.par_chunks_mut(nxy))
        .zip(psi.par_chunks_mut(nxy))
        .enumerate()
        .for_each(|(z, ((rw, rg), ps))| {
            let nx = g.nx;
            let mut buf = vec![0.0; nx];
            for y in 0..g.ny {
                let first = g.idx(0, y, z);
                let k = nx * y;
                let row = [&mut rw[k..k + nx], &mut rg[k..k + nx], &mut ps[k..k + nx]];
                let solids = row_flagged[g.row(y, z)].then(|| &flags[first..first + nx]);
                row_densities::<L>(kernel, &mut row_pull(y, z), row, solids, &mut buf);
            }
        });
    psi_virtual_walls::<L>(g, flags, psi, 0.0, walled);
    psi_virtual_walls::<L>(g, flags, rg, 0.0, walled);
}

/// ρ_w, ρ_g and ψ_w (`row`, in that order) of one row's nodes from the populations they
/// pull (`pull(σ, i, out)`: population i of component σ for each node of the row);
/// solid nodes (`flags` of the row, when it has any) get zeros (their neutral values
/// come after the whole pass). `buf`: nx values of scratch.
#[inline]
pub(crate) fn row_densities<L: Lattice>(
    k: &Kernel,
    pull: &mut impl FnMut(usize, usize, &mut [f64]),
    row: [&mut [f64]; 3],
    flags: Option<&[u8]>,
    buf: &mut [f64],
) {
    let [rw, rg, ps] = row;
    let nx = rw.len();
    for (s, acc) in [&mut *rw, &mut *rg].into_iter().enumerate() {
        acc.fill(0.0);
        for i in 0..L::Q {
            pull(s, i, &mut buf[..nx]);
            for x in 0..nx {
                acc[x] += buf[x];
            }
        }
    }
    for x in 0..nx {
        ps[x] = k.water.psi(rw[x], k.g_ww);
    }
    if let Some(flags) = flags {
        for x in 0..nx {
            if flags[x] == SOLID {
                (rw[x], rg[x], ps[x]) = (0.0, 0.0, 0.0);
            }
        }
    }
}

/// Non-equilibrium extrapolation (as [`crate::boundary::pressure`]) of both components
/// `f` (water, gas) from the layer below onto the top layer z = nz − 1, at the fluid
/// nodes (`fluid(id)`) whose node below is fluid too: water at `rho_top`, the gas at the
/// density below it (zero normal gradient); the face's velocity is the tangential part
/// of the barycentric velocity below. The gas populations are then scaled to the gas
/// mass the top node held before the overwrite, so no gas enters or leaves through the
/// face (without it the extrapolation gained 0.2 % of a column's gas per 2000 steps,
/// measured with the `pore_bubble` example): a bubble cannot vent, the face is a
/// reservoir of water only.
pub(crate) fn top_face<L: Lattice, T: Real>(
    g: &Grid,
    f: [&mut [T]; 2],
    fluid: impl Fn(usize) -> bool,
    rho_top: f64,
) {
    let n = g.n();
    let (zt, zb) = (g.nz - 1, g.nz - 2);
    let [fw, fg] = f;
    for y in 0..g.ny {
        for x in 0..g.nx {
            let (top, nb) = (g.idx(x, y, zt), g.idx(x, y, zb));
            if !fluid(top) || !fluid(nb) {
                continue;
            }
            let mut rho = [0.0; 2];
            let mut j = [0.0; 3];
            for (s, f) in [&*fw, &*fg].into_iter().enumerate() {
                for i in 0..L::Q {
                    let v = f[i * n + nb].to_f64();
                    rho[s] += v;
                    for (c, jc) in j.iter_mut().enumerate() {
                        *jc += L::EF[i][c] * v;
                    }
                }
            }
            let tot = rho[0] + rho[1];
            let u = [j[0] / tot, j[1] / tot, j[2] / tot];
            let u_b = [u[0], u[1], 0.0];
            let rho_b = [rho_top, rho[GAS]];
            for (s, f) in [(WATER, &mut *fw), (GAS, &mut *fg)] {
                let held: f64 = (0..L::Q).map(|i| f[i * n + top].to_f64()).sum();
                let mut sum = 0.0;
                for i in 0..L::Q {
                    let neq = f[i * n + nb].to_f64() - feq_i::<L>(i, rho[s], u);
                    let v = feq_i::<L>(i, rho_b[s], u_b) + neq;
                    f[i * n + top] = T::from_f64(v);
                    sum += v;
                }
                if s == GAS && sum > 0.0 && held >= 0.0 {
                    let scale = held / sum;
                    for i in 0..L::Q {
                        f[i * n + top] = T::from_f64(f[i * n + top].to_f64() * scale);
                    }
                }
            }
        }
    }
}

/// `out[x] = s[(x + dx) mod nx]` as f64, for a row `s` of nx values and |dx| ≤ 1.
#[inline(always)]
pub(crate) fn shifted<T: Real>(s: &[T], dx: i32, out: &mut [f64]) {
    let nx = out.len();
    let s = &s[..nx];
    let copy = |dst: &mut [f64], src: &[T]| {
        for (d, v) in dst.iter_mut().zip(src) {
            *d = v.to_f64();
        }
    };
    match dx {
        0 => copy(out, s),
        -1 => {
            out[0] = s[nx - 1].to_f64();
            copy(&mut out[1..], &s[..nx - 1]);
        }
        _ => {
            copy(&mut out[..nx - 1], &s[1..]);
            out[nx - 1] = s[0].to_f64();
        }
    }
}

/// One task's row buffers for the collide pass, every quantity as a run over x so that
/// the loops over x vectorise: pulled and post-collision populations (i nx + x) of both
/// components, the neighbours' ψ_w and ρ_g, and the row's moments, forces and velocity.
pub(crate) struct RowScratch {
    nx: usize,
    pull: [Vec<f64>; 2],
    out: [Vec<f64>; 2],
    nb_psi: Vec<f64>,
    nb_gas: Vec<f64>,
    /// Per component: Σ_i f_i e_i, then the force.
    j: [[Vec<f64>; 3]; 2],
    /// Per component: Σ_i w_i (its neighbours' interaction potential) e_i.
    sum: [[Vec<f64>; 3]; 2],
    /// Per component: the row's densities Σ_i f_i of the pulled populations.
    rho: [Vec<f64>; 2],
    u: [Vec<f64>; 3],
}

impl RowScratch {
    /// Zero populations and velocity for the row's solid nodes (their lanes computed
    /// from nothing).
    fn clear_solids(&mut self, flags: &[u8]) {
        let nx = self.nx;
        for (x, _) in flags.iter().enumerate().filter(|(_, &f)| f == SOLID) {
            for out in &mut self.out {
                for v in out.iter_mut().skip(x).step_by(nx) {
                    *v = 0.0;
                }
            }
            for u in &mut self.u {
                u[x] = 0.0;
            }
        }
    }

    /// Writes the row's post-collision populations (both components, solid nodes as
    /// zeros: `flags` of the row when it has solids) to slots (i, first..first + nx) of
    /// `dst` (grids of `n` nodes), and the velocity to `u` (when given).
    ///
    /// # Safety
    /// `dst` and `u` point to whole grids; the row's slots are written by this task alone
    /// and read by none during the pass.
    pub(crate) unsafe fn store<L: Lattice, T: Real>(
        &mut self,
        dst: [SyncPtr<T>; 2],
        n: usize,
        first: usize,
        flags: Option<&[u8]>,
        u: Option<SyncPtr<[f64; 3]>>,
    ) {
        let nx = self.nx;
        if let Some(flags) = flags {
            self.clear_solids(flags);
        }
        for (s, buf) in self.out.iter().enumerate() {
            for i in 0..L::Q {
                let run = &buf[i * nx..(i + 1) * nx];
                let at = i * n + first;
                assert!(at + nx <= L::Q * n);
                // SAFETY: in bounds (checked); slots (i, first..first + nx) are written by
                // this row's task alone and nothing reads them during the pass (the
                // caller's contract), so this is the only reference.
                let slots = unsafe { std::slice::from_raw_parts_mut(dst[s].0.add(at), nx) };
                for (d, &v) in slots.iter_mut().zip(run) {
                    *d = T::from_f64(v);
                }
            }
        }
        if let Some(u_out) = u {
            for x in 0..nx {
                let v = [self.u[0][x], self.u[1][x], self.u[2][x]];
                // SAFETY: element first + x is written by this row's task alone.
                unsafe { u_out.write(first + x, v) };
            }
        }
    }

    pub(crate) fn new(q: usize, nx: usize) -> Self {
        let v = || vec![0.0; nx];
        let v3 = || [v(), v(), v()];
        Self {
            nx,
            pull: [vec![0.0; q * nx], vec![0.0; q * nx]],
            out: [vec![0.0; q * nx], vec![0.0; q * nx]],
            nb_psi: v(),
            nb_gas: v(),
            j: [v3(), v3()],
            sum: [v3(), v3()],
            rho: [v(), v()],
            u: v3(),
        }
    }

    /// Pull (`pull(σ, i, out)`: population i of component σ for each node of the row),
    /// forces, common velocity and TRT/BGK–Guo collision of the row starting at node
    /// `first` (`nbr[i]`: the first node of the row of its neighbours x + e_i), into
    /// `self.out` and `self.u`.
    pub(crate) fn collide<L: Lattice>(
        &mut self,
        fl: &Fields<'_>,
        p: &Kernel,
        first: usize,
        nbr: &[usize; Q_MAX],
        pull: &mut impl FnMut(usize, usize, &mut [f64]),
    ) {
        let nx = self.nx;
        let rates = p.rates;
        for s in 0..2 {
            for c in 0..3 {
                self.j[s][c].fill(0.0);
                self.sum[s][c].fill(0.0);
            }
        }
        for i in 0..L::Q {
            let w = L::W[i];
            let e = L::EF[i];
            let (pw_nb, pg_nb) = (&mut self.nb_psi, &mut self.nb_gas);
            shifted(&fl.psi_w[nbr[i]..nbr[i] + nx], L::E[i][0], pw_nb);
            shifted(&fl.rho[GAS][nbr[i]..nbr[i] + nx], L::E[i][0], pg_nb);
            for s in 0..2 {
                pull(s, i, &mut self.pull[s][i * nx..(i + 1) * nx]);
            }
            let fw = &self.pull[WATER][i * nx..(i + 1) * nx];
            let fg = &self.pull[GAS][i * nx..(i + 1) * nx];
            let (pw_nb, pg_nb) = (&self.nb_psi[..nx], &self.nb_gas[..nx]);
            let [jw, jg] = &mut self.j;
            let [sw, sg] = &mut self.sum;
            for c in 0..3 {
                if e[c] == 0.0 {
                    continue;
                }
                let (ec, we) = (e[c], w * e[c]);
                let (jw, jg) = (&mut jw[c][..nx], &mut jg[c][..nx]);
                let (sw, sg) = (&mut sw[c][..nx], &mut sg[c][..nx]);
                for x in 0..nx {
                    jw[x] += ec * fw[x];
                    jg[x] += ec * fg[x];
                    sw[x] += we * (p.g_ww * pw_nb[x] + p.g_wg * pg_nb[x]);
                    sg[x] += we * p.g_wg * pw_nb[x];
                }
            }
        }
        // The densities of the equilibria and the body force from the pulled populations
        // (summed as the density pass does, in i order), so that the collision conserves
        // each component's mass also when the bounce-back was restaged after the fields
        // were computed; the interaction potentials ψ_w and ρ_g of the node itself from
        // the fields, as its neighbours see them (the pair forces stay antisymmetric).
        for s in 0..2 {
            let acc = &mut self.rho[s][..nx];
            acc.fill(0.0);
            for i in 0..L::Q {
                let f = &self.pull[s][i * nx..(i + 1) * nx];
                for x in 0..nx {
                    acc[x] += f[x];
                }
            }
        }
        let (rw, rg) = (&self.rho[WATER][..nx], &self.rho[GAS][..nx]);
        let pw = &fl.psi_w[first..first + nx];
        let pg = &fl.rho[GAS][first..first + nx];
        // Forces (into `sum`) and the common velocity.
        for c in 0..3 {
            let a = p.accel[c];
            let [sw, sg] = &mut self.sum;
            let (sw, sg) = (&mut sw[c][..nx], &mut sg[c][..nx]);
            let (jw, jg) = (&self.j[WATER][c][..nx], &self.j[GAS][c][..nx]);
            let u = &mut self.u[c][..nx];
            for x in 0..nx {
                let f_w = -pw[x] * sw[x] + rw[x] * a;
                let f_g = -pg[x] * sg[x] + rg[x] * a;
                sw[x] = f_w;
                sg[x] = f_g;
                u[x] = (jw[x] + jg[x] + 0.5 * (f_w + f_g)) / (rw[x] + rg[x]);
            }
        }
        let [u0, u1, u2] = &self.u;
        let (u0, u1, u2) = (&u0[..nx], &u1[..nx], &u2[..nx]);
        // Two-relaxation-time form over each pair (i, ī) (BGK: ω⁺ = ω⁻), as
        // `crate::collision`: f_i' = f_i − ω⁺ (f⁺ − f^eq+) − ω⁻ (f⁻ − f^eq−) + (1 − ω⁺/2) S⁺
        // + (1 − ω⁻/2) S⁻, with Guo's even and odd source parts.
        let (wp, wm) = (rates.omega_plus, rates.omega_minus);
        let (kp, km) = (1.0 - 0.5 * wp, 1.0 - 0.5 * wm);
        for i in 0..L::Q {
            let j = L::OPP[i];
            if j < i {
                continue;
            }
            let w = L::W[i];
            let e = L::EF[i];
            for s in 0..2 {
                let rho = if s == WATER { rw } else { rg };
                let [f0, f1, f2] = &self.sum[s];
                let (f0, f1, f2) = (&f0[..nx], &f1[..nx], &f2[..nx]);
                let pull = &self.pull[s];
                let (pi, pj) = (&pull[i * nx..(i + 1) * nx], &pull[j * nx..(j + 1) * nx]);
                let out = &mut self.out[s];
                let (lo, hi) = out.split_at_mut(j * nx);
                // The rest direction (i = ī) has no odd part and one output run.
                let (out_i, out_j): (&mut [f64], &mut [f64]) = if i == j {
                    (&mut hi[..nx], &mut [])
                } else {
                    (&mut lo[i * nx..(i + 1) * nx], &mut hi[..nx])
                };
                for x in 0..nx {
                    let u = [u0[x], u1[x], u2[x]];
                    let force = [f0[x], f1[x], f2[x]];
                    let eu = e[0] * u[0] + e[1] * u[1] + e[2] * u[2];
                    let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
                    let ef = e[0] * force[0] + e[1] * force[1] + e[2] * force[2];
                    let uf = u[0] * force[0] + u[1] * force[1] + u[2] * force[2];
                    let feq_even = w * rho[x] * (1.0 + 4.5 * eu * eu - 1.5 * uu);
                    let feq_odd = w * rho[x] * 3.0 * eu;
                    let s_even = guo::source_even(w, eu, ef, uf);
                    let s_odd = guo::source_odd(w, ef);
                    let (a, b) = (pi[x], pj[x]);
                    let even = wp * (0.5 * (a + b) - feq_even) - kp * s_even;
                    let odd = wm * (0.5 * (a - b) - feq_odd) - km * s_odd;
                    if i == j {
                        out_i[x] = a - even;
                    } else {
                        out_i[x] = a - even - odd;
                        out_j[x] = b - even + odd;
                    }
                }
            }
        }
    }
}

impl BinaryParams {
    /// The inside of a gas bubble whose bulk pressure is `p`, with the liquid outside
    /// near coexistence (vapour density `rho_vapour`): the gas density ρ_g, found by
    /// bisection on [0.005, 0.25], and the water's vapour in it, taken as
    /// ρ_w = ρ_v exp(−11.4 ρ_g) — the water the gas excludes, fitted to the equilibrium
    /// bubbles measured on D3Q15 and D3Q19 at τ 0.79 (TRT) with G_wg = 5 (ρ_g 0.096 →
    /// ρ_w 0.030, 0.088 → 0.033; `examples/gas_column.rs`; at ρ_g 0.23 it overestimates:
    /// 0.0066 against 0.002 measured). A set-up estimate: placing the gas with the water
    /// at its vapour density instead added the vapour's pressure, and the bubble swelled
    /// 2.4× in volume. Returns [ρ_w, ρ_g], or None when `p` needs ρ_g outside the range.
    pub fn bubble_inside(&self, p: f64, rho_vapour: f64) -> Option<[f64; 2]> {
        let inside = |rho_g: f64| [rho_vapour * (-11.4 * rho_g).exp(), rho_g];
        let p_of = |rho_g: f64| {
            let [w, g] = inside(rho_g);
            self.pressure(w, g)
        };
        let (mut lo, mut hi) = (0.005, 0.25);
        if !(p_of(lo) <= p && p <= p_of(hi)) {
            return None;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if p_of(mid) < p {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(inside(0.5 * (lo + hi)))
    }
}
