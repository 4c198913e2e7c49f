//! The fluid solver: state (populations, solid map, body motions), parameters and
//! scratch kept apart; one `step` runs ψ pass → fused stream/collide → pressure face.

use crate::boundary::bounce_back::{self, LinkHook, LinkPlane, NoHook, Restaging, Staging};
use crate::boundary::{pressure, BodyMotion, FLUID};
use crate::collision::{Collision, Rates};
use crate::equilibrium::feq;
use crate::error::LbmError;
use crate::forcing::{self, Forcing};
use crate::grid::Grid;
use crate::lattice::{Lattice, CS2, Q_MAX};
use crate::memory::node_vec;
use crate::multiphase::eos::Potential;
use crate::real::Real;
use crate::stream_collide::{self, Moments, Pops, StepInput};

mod checkpoint;
mod gas;

pub use gas::Gas;
use gas::GasState;

/// Shan–Chen single-component multiphase parameters (SPEC §2.3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShanChen {
    /// Interaction strength G (< 0 for phase separation; paper −5.2).
    pub g: f64,
    /// Pseudopotential ψ(ρ).
    pub potential: Potential,
    /// Wall pseudo-density ρ_w: solid nodes carry ψ(ρ_w) (sets the contact angle).
    /// Negative: neutral wetting — each solid node takes the mean ψ of its fluid
    /// neighbours (virtual density), so solids add no Shan–Chen force of their own.
    pub rho_wall: f64,
    /// A non-condensable gas as a second component ([`Gas`], `crate::binary`'s model):
    /// needs neutral wetting and Guo forcing.
    pub gas: Option<Gas>,
}

impl ShanChen {
    /// ψ = 1 − e^(−ρ) (ψ0 = ρ0 = 1, the paper's §2.2 choice) with strength `g` and wall
    /// pseudo-density `rho_wall`.
    pub fn exponential(g: f64, rho_wall: f64) -> Self {
        Self {
            g,
            potential: Potential::Exponential {
                psi0: 1.0,
                rho0: 1.0,
            },
            rho_wall,
            gas: None,
        }
    }

    /// Whether every solid node carries the same ψ(ρ_w) (`rho_wall` ≥ 0); with neutral
    /// wetting the solids' ψ follows from their fluid neighbours.
    pub fn wall_psi_is_constant(&self) -> bool {
        self.rho_wall >= 0.0
    }
}

/// Fluid parameters, immutable during a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidParams {
    pub collision: Collision,
    pub forcing: Forcing,
    pub shan_chen: Option<ShanChen>,
    /// Body acceleration (gravity), lattice units: force density ρ·accel.
    pub accel: [f64; 3],
    /// Constant density on the top face z = nz − 1 (pressure boundary), if any.
    pub top_density: Option<f64>,
}

impl FluidParams {
    /// A single-phase fluid with BGK at relaxation time `tau`, no forces.
    pub fn bgk(tau: f64) -> Self {
        Self {
            collision: Collision::Bgk { tau },
            forcing: Forcing::Guo,
            shan_chen: None,
            accel: [0.0; 3],
            top_density: None,
        }
    }

    /// Checks every parameter; errors name the parameter and its allowed range.
    pub fn validate(&self) -> Result<(), LbmError> {
        self.collision.validate()?;
        if let Some(sc) = &self.shan_chen {
            if !(sc.g.is_finite() && sc.g < 0.0) {
                return Err(LbmError::invalid(
                    "g",
                    sc.g,
                    "< 0 (attractive interaction separates the phases)",
                ));
            }
            if !sc.rho_wall.is_finite() {
                return Err(LbmError::invalid(
                    "rho_wall",
                    sc.rho_wall,
                    "finite (>= 0, or < 0 for neutral wetting)",
                ));
            }
            if let Some(gas) = sc.gas {
                if !(gas.g_wg.is_finite() && gas.g_wg >= 0.0) {
                    return Err(LbmError::invalid("g_wg", gas.g_wg, ">= 0"));
                }
                if sc.rho_wall >= 0.0 {
                    return Err(LbmError::invalid(
                        "rho_wall",
                        sc.rho_wall,
                        "< 0 (neutral wetting) with a gas component",
                    ));
                }
                if self.forcing != Forcing::Guo {
                    return Err(LbmError::invalid(
                        "forcing",
                        format!("{:?}", self.forcing),
                        "Guo with a gas component",
                    ));
                }
            }
        }
        if self.accel.iter().any(|a| !a.is_finite()) {
            return Err(LbmError::invalid(
                "accel",
                format!("{:?}", self.accel),
                "finite values",
            ));
        }
        if let Some(r) = self.top_density {
            if !(r.is_finite() && r > 0.0) {
                return Err(LbmError::invalid("top_density", r, "> 0"));
            }
        }
        Ok(())
    }
}

/// A lattice Boltzmann fluid on a periodic box with optional solids.
pub struct Fluid<L: Lattice, T: Real> {
    grid: Grid,
    params: FluidParams,
    rates: Rates,
    // --- state ---
    f: Vec<T>,
    owner: Vec<u32>,
    bodies: Vec<BodyMotion>,
    steps: u64,
    // --- scratch ---
    f_next: Vec<T>,
    psi: Vec<f64>,
    flags: Vec<u8>,
    /// Per fluid node: bit i set when its source x − e_i is solid (a bounce-back link).
    links: Vec<u32>,
    row_flagged: Vec<bool>,
    /// Nodes whose owner changed since the flags were last brought up to date.
    changed: Vec<usize>,
    all_dirty: bool,
    /// Whether [`Fluid::prepare`] ran since the last step (flags, staged bounce-back and
    /// ψ are current).
    prepared: bool,
    /// Whether a body's motion changed since the bounce-back was staged.
    restage: bool,
    /// Thread-summed time spent staging the bounce-back, s (cumulative).
    staging_busy_s: f64,
    /// Plane stagings so far, those of them that reused the plane's record, and the rows
    /// of those decoded afresh.
    planes_staged: [u64; 3],
    /// Density Σ f* of each fluid node next to a solid, from the last staging.
    near_rho: Vec<f64>,
    /// The links of the last staging, plane by plane, for the step's restaging (and
    /// the next staging's, where still current: [`LinkPlane::invalidate`]).
    staged_links: Vec<LinkPlane>,
    /// The bodies' motions at the last staging: the step's restaging rewrites only the
    /// links of bodies whose motion changed since ([`Restaging::after`]).
    staged_bodies: Vec<BodyMotion>,
    /// Whether a staging may reuse a plane's record ([`Fluid::set_link_record_reuse`]).
    reuse_records: bool,
    rho: Vec<f64>,
    u: Vec<[f64; 3]>,
    /// The gas component, when [`ShanChen::gas`] is set.
    gas: Option<GasState<T>>,
    _lattice: std::marker::PhantomData<L>,
}

impl<L: Lattice, T: Real> Fluid<L, T> {
    /// A fluid at rest with density 1 everywhere. Body 0 is the static wall.
    pub fn new(grid: Grid, params: FluidParams) -> Result<Self, LbmError> {
        params.validate()?;
        if grid.nx < 3 || grid.ny < 1 || grid.nz < 1 {
            return Err(LbmError::invalid("nx", grid.nx, ">= 3 nodes"));
        }
        if params.top_density.is_some() && grid.nz < 3 {
            return Err(LbmError::invalid(
                "nz",
                grid.nz,
                ">= 3 with a pressure face",
            ));
        }
        let n = grid.n();
        // The staging records slots as u32 and nodes as u16 (`bounce_back::Relink`).
        if L::Q * n > u32::MAX as usize || [grid.nx, grid.ny, grid.nz].iter().any(|&d| d > 65535) {
            return Err(LbmError::invalid(
                "nodes",
                format!("{} x {} x {}", grid.nx, grid.ny, grid.nz),
                "Q * nodes < 2^32 and each extent <= 65535",
            ));
        }
        let mut fl = Self {
            grid,
            params,
            rates: params.collision.rates(),
            f: node_vec(L::Q * n, T::default()),
            owner: node_vec(n, FLUID),
            bodies: vec![BodyMotion::STATIC],
            steps: 0,
            f_next: node_vec(L::Q * n, T::default()),
            psi: if params.shan_chen.is_some() {
                node_vec(n, 0.0)
            } else {
                Vec::new()
            },
            flags: node_vec(n, stream_collide::PLAIN),
            links: node_vec(n, 0),
            row_flagged: vec![false; grid.rows()],
            changed: Vec::new(),
            all_dirty: true,
            prepared: false,
            restage: false,
            staging_busy_s: 0.0,
            planes_staged: [0; 3],
            near_rho: node_vec(n, 0.0),
            staged_links: vec![LinkPlane::default(); grid.nz],
            staged_bodies: Vec::new(),
            reuse_records: true,
            rho: node_vec(n, 0.0),
            u: node_vec(n, [0.0; 3]),
            gas: params
                .shan_chen
                .and_then(|s| s.gas)
                .map(|_| GasState::new(L::Q, &grid)),
            _lattice: std::marker::PhantomData,
        };
        fl.init_with(|_, _, _| (1.0, [0.0; 3]));
        Ok(fl)
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }

    pub fn params(&self) -> &FluidParams {
        &self.params
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets every fluid node to equilibrium at the (ρ, u) given by `init(x, y, z)`.
    pub fn init_with(&mut self, init: impl Fn(usize, usize, usize) -> (f64, [f64; 3])) {
        self.prepared = false;
        let n = self.grid.n();
        let mut fe = [0.0; Q_MAX];
        for z in 0..self.grid.nz {
            for y in 0..self.grid.ny {
                for x in 0..self.grid.nx {
                    let id = self.grid.idx(x, y, z);
                    let (rho, u) = init(x, y, z);
                    feq::<L>(rho, u, &mut fe);
                    for i in 0..L::Q {
                        self.f[i * n + id] = T::from_f64(fe[i]);
                    }
                    self.rho[id] = rho;
                    self.u[id] = u;
                }
            }
        }
    }

    /// Adds a solid body and returns its owner id.
    pub fn add_body(&mut self, motion: BodyMotion) -> u32 {
        self.bodies.push(motion);
        (self.bodies.len() - 1) as u32
    }

    /// Sets the rigid motion of body `b` (lattice units).
    pub fn set_body_motion(&mut self, b: u32, motion: BodyMotion) {
        if self.bodies[b as usize] != motion {
            self.restage = true;
        }
        self.bodies[b as usize] = motion;
    }

    /// Marks node `id` as solid, owned by body `b` (0: static wall).
    pub fn set_solid(&mut self, id: usize, b: u32) {
        self.prepared = false;
        assert!((b as usize) < self.bodies.len(), "unknown body {b}");
        if self.owner[id] != b {
            self.owner[id] = b;
            self.changed.push(id);
        }
    }

    /// Marks node `id` as fluid (its populations must then be set by the caller).
    pub fn set_fluid(&mut self, id: usize) {
        self.prepared = false;
        if self.owner[id] != FLUID {
            self.owner[id] = FLUID;
            self.changed.push(id);
        }
    }

    /// Per node: 0 plain fluid, 1 fluid with a bounce-back link (a solid source node),
    /// 2 solid — as of the last step (flags are refreshed at the start of each step).
    pub fn node_flags(&self) -> &[u8] {
        &self.flags
    }

    /// Per node, its bounce-back links: bit i set when the node is fluid and its source
    /// x − e_i is solid (0 for solid nodes), as of the last [`Fluid::prepare`] or step.
    pub fn node_links(&self) -> &[u32] {
        &self.links
    }

    /// Per node next to a solid (flag 1), its density Σ_k f*_k summed in k order, as of
    /// the last [`Fluid::prepare`] (or the last step's set-up); other entries are stale.
    pub fn near_density(&self) -> &[f64] {
        &self.near_rho
    }

    /// Owner of each node (`FLUID` or a body id).
    pub fn owner(&self) -> &[u32] {
        &self.owner
    }

    /// Rigid motions of the bodies (index = owner id; 0 is the static wall).
    pub fn bodies(&self) -> &[BodyMotion] {
        &self.bodies
    }

    /// All post-collision populations, structure of arrays `f[i * n + node]`.
    pub fn populations(&self) -> &[T] {
        &self.f
    }

    /// Pseudopotential ψ used by the last step (solid nodes hold ψ(ρ_w)); empty without
    /// Shan–Chen.
    pub fn psi(&self) -> &[f64] {
        &self.psi
    }

    /// Population i at node id (post-collision).
    pub fn population(&self, i: usize, id: usize) -> f64 {
        self.f[i * self.grid.n() + id].to_f64()
    }

    /// Sets population i at node id.
    pub fn set_population(&mut self, i: usize, id: usize, v: f64) {
        let n = self.grid.n();
        self.f[i * n + id] = T::from_f64(v);
        self.prepared = false;
    }

    /// Density at each node from the last `step_with_moments` (or initialisation); with a
    /// gas component the water's, from the last staging (every step).
    pub fn density(&self) -> &[f64] {
        &self.rho
    }

    /// Physical velocity u = (Σ f e + F/2)/ρ from the last `step_with_moments`.
    pub fn velocity(&self) -> &[[f64; 3]] {
        &self.u
    }

    /// Fluid pressure for density ρ: the non-ideal EOS p = c_s² ρ + (G c_s²/2) ψ² with
    /// Shan–Chen, c_s² ρ otherwise (lattice units). With a gas component this is the
    /// water's part alone (`binary::BinaryParams::pressure` adds the gas's).
    pub fn pressure_of(&self, rho: f64) -> f64 {
        match &self.params.shan_chen {
            Some(sc) => {
                let p = sc.potential.psi(rho, sc.g);
                CS2 * rho + 0.5 * sc.g * CS2 * p * p
            }
            None => CS2 * rho,
        }
    }

    /// Total mass Σ f over fluid nodes (f64 accumulation, in a fixed order): the water's
    /// with a gas component ([`Fluid::gas_mass`] for the gas).
    pub fn total_mass(&self) -> f64 {
        self.mass_of(&self.f)
    }

    /// Σ of a population set `f` (i n + node) over the fluid nodes.
    fn mass_of(&self, f: &[T]) -> f64 {
        let n = self.grid.n();
        let mut m = 0.0;
        for id in 0..n {
            if self.owner[id] == FLUID {
                for i in 0..L::Q {
                    m += f[i * n + id].to_f64();
                }
            }
        }
        m
    }

    /// Total momentum Σ f e over fluid nodes (post-collision populations), of both
    /// components with gas.
    pub fn total_momentum(&self) -> [f64; 3] {
        let n = self.grid.n();
        let mut p = [0.0; 3];
        let sets = std::iter::once(&self.f).chain(self.gas.as_ref().map(|g| &g.f));
        for f in sets {
            for id in 0..n {
                if self.owner[id] == FLUID {
                    for i in 0..L::Q {
                        let v = f[i * n + id].to_f64();
                        for c in 0..3 {
                            p[c] += L::E[i][c] as f64 * v;
                        }
                    }
                }
            }
        }
        p
    }

    /// The flag of node `id` and its bounce-back links (bit i: source x − e_i solid).
    fn flag_of(&self, id: usize) -> (u8, u32) {
        if self.owner[id] != FLUID {
            return (stream_collide::SOLID, 0);
        }
        let [x, y, z] = self.grid.coords(id);
        let mut links = 0u32;
        for i in 1..L::Q {
            let e = L::E[i];
            if self.owner[self.grid.neighbor(x, y, z, [-e[0], -e[1], -e[2]])] != FLUID {
                links |= 1 << i;
            }
        }
        let flag = if links != 0 {
            stream_collide::NEAR
        } else {
            stream_collide::PLAIN
        };
        (flag, links)
    }

    fn refresh_row(&mut self, y: usize, z: usize) {
        let b = self.grid.idx(0, y, z);
        self.row_flagged[self.grid.row(y, z)] = self.flags[b..b + self.grid.nx]
            .iter()
            .any(|&f| f != stream_collide::PLAIN);
    }

    /// Whether a staging may take the links of a plane whose nodes' flags did not change
    /// since the last staging from that staging's record (`bounce_back::reuse_row`, the
    /// default) instead of decoding the link masks and owners again: the same bits
    /// either way (`tests/link_record_reuse.rs`); off, every staging starts afresh.
    pub fn set_link_record_reuse(&mut self, on: bool) {
        self.reuse_records = on;
    }

    /// How many plane stagings (water and gas each count) there have been, and how many
    /// of them took the plane's links from its record ([`Fluid::set_link_record_reuse`]).
    pub fn link_planes_staged(&self) -> (u64, u64) {
        (self.planes_staged[0], self.planes_staged[1])
    }

    /// How many rows the plane stagings that reused their record decoded afresh: rows
    /// with a node whose flags changed since the last staging (the plane's other rows
    /// are taken from the record).
    pub fn link_rows_redecoded(&self) -> u64 {
        self.planes_staged[2]
    }

    /// Marks the link records of plane `z` (the water's and the gas's) as stale.
    fn invalidate_plane(&mut self, z: usize) {
        self.staged_links[z].invalidate();
        if let Some(gas) = self.gas.as_mut() {
            gas.staged_links[z].invalidate();
        }
    }

    /// Marks the link records of row (y, z) (the water's and the gas's) as stale.
    fn invalidate_row(&mut self, y: usize, z: usize) {
        self.staged_links[z].invalidate_row(y);
        if let Some(gas) = self.gas.as_mut() {
            gas.staged_links[z].invalidate_row(y);
        }
    }

    /// Brings the node flags up to date: everything after construction, otherwise only
    /// the changed nodes and their neighbours (a grain moving touches a thin shell). The
    /// rows of every node refreshed lose their link records' currency (the plane's other
    /// rows keep theirs): a node's links and their owners change only with the owners of
    /// the node and of its neighbours, and those are the nodes refreshed.
    fn refresh_flags(&mut self) {
        let g = self.grid;
        if self.all_dirty {
            for id in 0..g.n() {
                (self.flags[id], self.links[id]) = self.flag_of(id);
            }
            for z in 0..g.nz {
                for y in 0..g.ny {
                    self.refresh_row(y, z);
                }
                self.invalidate_plane(z);
            }
            self.all_dirty = false;
            self.changed.clear();
            return;
        }
        if self.changed.is_empty() {
            return;
        }
        let changed = std::mem::take(&mut self.changed);
        let mut rows = Vec::with_capacity(changed.len() * 3);
        for &id in &changed {
            let [x, y, z] = g.coords(id);
            for i in 0..L::Q {
                let nb = g.neighbor(x, y, z, L::E[i]);
                (self.flags[nb], self.links[nb]) = self.flag_of(nb);
                let [_, ny_, nz_] = g.coords(nb);
                rows.push(g.row(ny_, nz_));
            }
        }
        rows.sort_unstable();
        rows.dedup();
        for r in rows {
            self.refresh_row(r % g.ny, r / g.ny);
            self.invalidate_row(r % g.ny, r / g.ny);
        }
        self.changed = changed;
        self.changed.clear();
    }

    /// Advances one time step.
    pub fn step(&mut self) {
        self.advance(false);
    }

    /// Advances one time step and records ρ and u at every fluid node.
    pub fn step_with_moments(&mut self) {
        self.advance(true);
    }

    /// The bounce-back links of the last staging, plane by plane (z), in staging order;
    /// current after [`Fluid::prepare`] until the fluid is changed.
    pub fn staged_links(&self) -> &[LinkPlane] {
        &self.staged_links
    }

    /// Thread-summed wall time spent staging the bounce-back links (both stagings of
    /// every step, and whatever a [`LinkHook`] did on the links), s since creation: a
    /// coupling books this share of the fluid passes as its own.
    pub fn staging_seconds(&self) -> f64 {
        self.staging_busy_s
    }

    /// Brings the node flags up to date, stages the bounce-back ([`bounce_back::stage`])
    /// and computes the pseudopotential ψ the next step will use, from the populations
    /// and body motions as they are now. The next [`Fluid::step`] then skips them, so a
    /// coupling can read [`Fluid::psi`] (the Shan–Chen force on its solids) before it sets
    /// the bodies' motions for that step (the step restages the bounce-back with the
    /// motions it finds; ψ keeps the densities of this call). Populations or ownership
    /// changed after this call would not be seen by ψ: call it after them.
    pub fn prepare(&mut self) {
        self.prepare_with(&NoHook);
    }

    /// [`Fluid::prepare`], running `hook` on each row near a solid right after the row is
    /// staged (while its populations are in cache); returns the planes' results in plane
    /// order.
    pub fn prepare_with<H: LinkHook<L, T>>(&mut self, hook: &H) -> Vec<H::Plane> {
        self.refresh_flags();
        let planes = self.stage_and_psi(hook);
        self.prepared = true;
        planes
    }

    /// Stages the bounce-back with the bodies' current motions and computes ψ: in one
    /// pass with Shan–Chen (row by row, [`stream_collide::psi_pass`]), else alone.
    fn stage_and_psi<H: LinkHook<L, T>>(&mut self, hook: &H) -> Vec<H::Plane> {
        if !self.reuse_records {
            for z in 0..self.grid.nz {
                self.invalidate_plane(z);
            }
        }
        let planes = if self.gas.is_some() {
            self.stage_two(hook)
        } else {
            self.stage_one(hook)
        };
        self.staged_bodies.clone_from(&self.bodies);
        self.restage = false;
        planes
    }

    /// [`Self::stage_and_psi`] of a fluid without gas.
    fn stage_one<H: LinkHook<L, T>>(&mut self, hook: &H) -> Vec<H::Plane> {
        let staging = Staging::new(
            &self.links,
            &self.bodies,
            &mut self.near_rho,
            &mut self.staged_links,
        );
        let planes = if self.params.shan_chen.is_none() {
            bounce_back::stage::<L, T, H>(
                &self.grid,
                &mut self.f,
                &self.row_flagged,
                &self.owner,
                &staging,
                hook,
            )
        } else {
            Self::psi_pass(
                self.grid,
                &self.params,
                Pops::new(&mut self.f),
                &self.owner,
                &self.flags,
                &self.row_flagged,
                self.rates,
                &mut self.psi,
                &staging,
                hook,
            )
        };
        self.staging_busy_s += staging.busy_s();
        book_planes(&mut self.planes_staged, self.grid.nz, &staging);
        planes
    }

    #[allow(clippy::too_many_arguments)]
    fn psi_pass<H: LinkHook<L, T>>(
        grid: Grid,
        params: &FluidParams,
        src: Pops<'_, T>,
        owner: &[u32],
        flags: &[u8],
        row_flagged: &[bool],
        rates: Rates,
        psi: &mut [f64],
        staging: &Staging<'_>,
        hook: &H,
    ) -> Vec<H::Plane> {
        let sc = params.shan_chen;
        let accel = params.accel;
        let g = sc.map(|s| s.g).unwrap_or(0.0);
        if let Some(s) = sc {
            let pot = s.potential;
            let constant = s.wall_psi_is_constant();
            let psi_wall = if constant {
                pot.psi(s.rho_wall, g)
            } else {
                0.0
            };
            let inp = StepInput {
                grid,
                src,
                owner,
                flags,
                row_flagged,
                rates,
                psi: &[],
                g,
                accel,
            };
            let psi_of = |r| pot.psi(r, g);
            let psi_row_of = |r: &[f64], out: &mut [f64]| pot.psi_row(r, out, g);
            let planes = stream_collide::psi_pass::<L, T, _, _, H>(
                &inp, psi, psi_of, psi_row_of, psi_wall, staging, hook, constant,
            );
            if !constant {
                stream_collide::psi_virtual_walls::<L>(&grid, flags, psi, psi_wall, false);
            }
            planes
        } else {
            Vec::new()
        }
    }

    fn advance(&mut self, with_moments: bool) {
        if !std::mem::take(&mut self.prepared) {
            self.refresh_flags();
            self.stage_and_psi(&NoHook);
        }
        // A body's motion changed since the staging: the step restages row by row.
        let restage = std::mem::take(&mut self.restage);
        if self.gas.is_some() {
            self.advance_two(restage, with_moments);
            std::mem::swap(&mut self.f, &mut self.f_next);
            self.steps += 1;
            return;
        }
        let sc = self.params.shan_chen;
        let accel = self.params.accel;
        let code = if sc.is_none() && accel == [0.0; 3] {
            forcing::NONE
        } else {
            self.params.forcing.code()
        };
        let g = sc.map(|s| s.g).unwrap_or(0.0);
        let restaging = Restaging::new(&self.bodies, &self.staged_links).after(&self.staged_bodies);
        let staging = restage.then_some(&restaging);
        let inp = StepInput {
            grid: self.grid,
            src: Pops::new(&mut self.f),
            owner: &self.owner,
            flags: &self.flags,
            row_flagged: &self.row_flagged,
            rates: self.rates,
            psi: &self.psi,
            g,
            accel,
        };
        let moments = if with_moments {
            Some(Moments::new(&mut self.rho, &mut self.u))
        } else {
            None
        };
        let m = moments.as_ref();
        let dst = &mut self.f_next;
        match (code, sc.is_some()) {
            (forcing::NONE, _) => {
                stream_collide::step::<L, T, { forcing::NONE }, false>(&inp, dst, m, staging)
            }
            (forcing::GUO, false) => {
                stream_collide::step::<L, T, { forcing::GUO }, false>(&inp, dst, m, staging)
            }
            (forcing::GUO, true) => {
                stream_collide::step::<L, T, { forcing::GUO }, true>(&inp, dst, m, staging)
            }
            (forcing::SHIFT, false) => {
                stream_collide::step::<L, T, { forcing::SHIFT }, false>(&inp, dst, m, staging)
            }
            (forcing::SHIFT, true) => {
                stream_collide::step::<L, T, { forcing::SHIFT }, true>(&inp, dst, m, staging)
            }
            (forcing::EDM, false) => {
                stream_collide::step::<L, T, { forcing::EDM }, false>(&inp, dst, m, staging)
            }
            (_, _) => stream_collide::step::<L, T, { forcing::EDM }, true>(&inp, dst, m, staging),
        }
        self.staging_busy_s += restaging.busy_s();
        if let Some(rho_b) = self.params.top_density {
            pressure::apply_top::<L, T>(&self.grid, &mut self.f_next, &self.owner, rho_b);
        }
        std::mem::swap(&mut self.f, &mut self.f_next);
        self.steps += 1;
    }
}

/// Books a finished staging's `nz` planes into [`Fluid::link_planes_staged`]'s counts.
pub(crate) fn book_planes(counts: &mut [u64; 3], nz: usize, st: &Staging<'_>) {
    counts[0] += nz as u64;
    counts[1] += st.reused_planes();
    counts[2] += st.redecoded_rows();
}
