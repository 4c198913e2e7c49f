//! The single-grid AA pattern (Bailey, Myre, Walsh, Lilja & Saar 2009, "Accelerating
//! lattice Boltzmann fluid flow simulations using graphics processors", ICPP '09) for
//! periodic boxes without solids or open faces (SPEC §7, issue 7: "a single-grid
//! streaming pattern … where it fits").
//!
//! One population array instead of the pull scheme's two, and every step reads and
//! writes the same slots: no cache line is fetched only to be overwritten (the two-grid
//! scheme's write-allocate traffic, Q values per node on top of the 2Q it must move), and
//! the memory footprint halves. The two steps alternate:
//! - even (the array holds each node's incoming values in place): node x reads slot i of
//!   x, collides, writes f*_i(x) to slot ī of x;
//! - odd (the array holds post-collision values in swapped slots): node x reads
//!   f*_i(x − e_i) from slot ī of x − e_i, collides, writes f*_i(x) to slot i of x + e_i.
//!
//! Each slot is read and written by exactly one node in each step (slot i of x + e_i is
//! read, in the odd step, only by x), so nodes and planes run in any order and in
//! parallel, and a node may overwrite what it has read. The collision, the Shan–Chen force
//! and ψ are the pull kernel's own functions on the same values in the same order, so an
//! [`AaFluid`] gives [`crate::Fluid`]'s bits step for step (`tests/aa_pattern.rs`).
//!
//! Used where it fits: fluid-only periodic boxes (`bench lbm --pattern aa`). The coupled
//! runs keep the two-grid pull, whose bounce-back is staged in solid source slots that
//! the AA pattern's odd step would overwrite.

use rayon::prelude::*;

use crate::collision::node::Chunk;
use crate::collision::vector::{self, ChunkIo, Isa, Store};
use crate::collision::Rates;
use crate::equilibrium::feq;
use crate::error::LbmError;
use crate::fluid::FluidParams;
use crate::forcing;
use crate::grid::Grid;
use crate::lattice::{Lattice, Q_MAX};
use crate::memory::node_vec;
use crate::real::Real;
use crate::stream_collide::{chunks, collide_node, ends_batch_closes, Pops, RowEnds, SyncPtr};

const W: usize = vector::LANES;

/// A periodic fluid box stepped with the AA pattern.
pub struct AaFluid<L: Lattice, T: Real> {
    grid: Grid,
    params: FluidParams,
    rates: Rates,
    f: Vec<T>,
    psi: Vec<f64>,
    /// The array holds post-collision values in swapped slots (the next step is odd).
    swapped: bool,
    steps: u64,
    _lattice: std::marker::PhantomData<L>,
}

/// Where one step reads population i of node (x, y, z), and where it writes f*_i.
#[derive(Clone, Copy)]
struct Pattern {
    odd: bool,
}

impl Pattern {
    /// Slot read for population i of the node: i of x (even), ī of x − e_i (odd).
    #[inline(always)]
    fn read<L: Lattice>(self, g: &Grid, i: usize, x: usize, y: usize, z: usize) -> usize {
        let n = g.n();
        if self.odd {
            let e = L::E[i];
            L::OPP[i] * n + g.neighbor(x, y, z, [-e[0], -e[1], -e[2]])
        } else {
            i * n + g.idx(x, y, z)
        }
    }

    /// Slot written with f*_i of the node: ī of x (even), i of x + e_i (odd).
    #[inline(always)]
    fn write<L: Lattice>(self, g: &Grid, i: usize, x: usize, y: usize, z: usize) -> usize {
        let n = g.n();
        if self.odd {
            i * n + g.neighbor(x, y, z, L::E[i])
        } else {
            L::OPP[i] * n + g.idx(x, y, z)
        }
    }

    /// For row (y, z): per direction, the read and the write slot of x = 0 as if the row
    /// did not wrap — exact for the interior 1 ≤ x ≤ nx − 2 (slot + x), where |e_x| ≤ 1
    /// stays inside the row.
    #[inline(always)]
    fn row_slots<L: Lattice>(
        self,
        g: &Grid,
        y: usize,
        z: usize,
    ) -> ([isize; Q_MAX], [isize; Q_MAX]) {
        let (mut rd, mut wr) = ([0isize; Q_MAX], [0isize; Q_MAX]);
        let n = g.n();
        for i in 0..L::Q {
            let e = L::E[i];
            let o = L::OPP[i];
            if self.odd {
                let from = g.idx(0, Grid::wrap(y, -e[1], g.ny), Grid::wrap(z, -e[2], g.nz));
                let to = g.idx(0, Grid::wrap(y, e[1], g.ny), Grid::wrap(z, e[2], g.nz));
                rd[i] = (o * n + from) as isize - e[0] as isize;
                wr[i] = (i * n + to) as isize + e[0] as isize;
            } else {
                let at = g.idx(0, y, z);
                rd[i] = (i * n + at) as isize;
                wr[i] = (o * n + at) as isize;
            }
        }
        (rd, wr)
    }
}

impl<L: Lattice, T: Real> AaFluid<L, T> {
    /// A fluid at rest with density 1 everywhere. Periodic in x, y and z: a pressure face
    /// (`top_density`) is refused.
    pub fn new(grid: Grid, params: FluidParams) -> Result<Self, LbmError> {
        params.validate()?;
        if let Some(rho) = params.top_density {
            return Err(LbmError::invalid(
                "top_density",
                rho,
                "none: the AA pattern here serves periodic boxes only (use Fluid)",
            ));
        }
        if grid.nx < 3 || grid.ny < 1 || grid.nz < 1 {
            return Err(LbmError::invalid("nx", grid.nx, ">= 3 nodes"));
        }
        let n = grid.n();
        let mut fl = Self {
            grid,
            params,
            rates: params.collision.rates(),
            f: node_vec(L::Q * n, T::default()),
            psi: if params.shan_chen.is_some() {
                node_vec(n, 0.0)
            } else {
                Vec::new()
            },
            swapped: true,
            steps: 0,
            _lattice: std::marker::PhantomData,
        };
        fl.init_with(|_, _, _| (1.0, [0.0; 3]));
        Ok(fl)
    }

    pub fn grid(&self) -> Grid {
        self.grid
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Sets every node to equilibrium at the (ρ, u) of `init(x, y, z)`, as
    /// [`crate::Fluid::init_with`]: the equilibria are the post-collision values of step 0.
    pub fn init_with(&mut self, init: impl Fn(usize, usize, usize) -> (f64, [f64; 3])) {
        let g = self.grid;
        let n = g.n();
        let mut fe = [0.0; Q_MAX];
        for z in 0..g.nz {
            for y in 0..g.ny {
                for x in 0..g.nx {
                    let (rho, u) = init(x, y, z);
                    feq::<L>(rho, u, &mut fe);
                    let id = g.idx(x, y, z);
                    for i in 0..L::Q {
                        self.f[L::OPP[i] * n + id] = T::from_f64(fe[i]);
                    }
                }
            }
        }
        self.swapped = true;
    }

    /// Post-collision population i of node `id` after the last step (what
    /// [`crate::Fluid::population`] returns).
    pub fn population(&self, i: usize, id: usize) -> f64 {
        let g = &self.grid;
        let [x, y, z] = g.coords(id);
        let at = if self.swapped {
            L::OPP[i] * g.n() + id
        } else {
            i * g.n() + g.neighbor(x, y, z, L::E[i])
        };
        self.f[at].to_f64()
    }

    /// Σ ρ over the box (f64 accumulation).
    pub fn total_mass(&self) -> f64 {
        self.f.iter().map(|v| v.to_f64()).sum()
    }

    /// Advances one time step.
    pub fn step(&mut self) {
        let pattern = Pattern { odd: self.swapped };
        let sc = self.params.shan_chen;
        if let Some(s) = sc {
            let pot = s.potential;
            psi_pass::<L, T>(&self.grid, &self.f, pattern, &mut self.psi, |r, out| {
                pot.psi_row(r, out, s.g)
            });
        }
        let accel = self.params.accel;
        let code = if sc.is_none() && accel == [0.0; 3] {
            forcing::NONE
        } else {
            self.params.forcing.code()
        };
        let k = Kernel {
            grid: self.grid,
            rates: self.rates,
            psi: &self.psi,
            g: sc.map(|s| s.g).unwrap_or(0.0),
            accel,
            pattern,
        };
        let f = &mut self.f;
        match (code, sc.is_some()) {
            (forcing::NONE, _) => k.run::<L, T, { forcing::NONE }, false>(f),
            (forcing::GUO, false) => k.run::<L, T, { forcing::GUO }, false>(f),
            (forcing::GUO, true) => k.run::<L, T, { forcing::GUO }, true>(f),
            (forcing::SHIFT, false) => k.run::<L, T, { forcing::SHIFT }, false>(f),
            (forcing::SHIFT, true) => k.run::<L, T, { forcing::SHIFT }, true>(f),
            (forcing::EDM, false) => k.run::<L, T, { forcing::EDM }, false>(f),
            (_, _) => k.run::<L, T, { forcing::EDM }, true>(f),
        }
        self.swapped = !self.swapped;
        self.steps += 1;
    }
}

/// ψ(ρ) at every node from the densities the step is about to read, summed over the
/// directions in the pull ψ pass's order (so the same bits); ψ a row at a time
/// ([`crate::multiphase::eos::Potential::psi_row`]).
fn psi_pass<L: Lattice, T: Real>(
    g: &Grid,
    f: &[T],
    pattern: Pattern,
    psi: &mut [f64],
    psi_row_of: impl Fn(&[f64], &mut [f64]) + Sync,
) {
    let nxy = g.nx * g.ny;
    psi.par_chunks_mut(nxy).enumerate().for_each(|(z, plane)| {
        let mut rho = vec![0.0f64; g.nx + W];
        let last = g.nx - 1;
        for y in 0..g.ny {
            rho.fill(0.0);
            let (rd, _) = pattern.row_slots::<L>(g, y, z);
            for i in 0..L::Q {
                rho[0] += f[pattern.read::<L>(g, i, 0, y, z)].to_f64();
                let from = (rd[i] + 1) as usize;
                for (r, v) in rho[1..last].iter_mut().zip(&f[from..from + last - 1]) {
                    *r += v.to_f64();
                }
                rho[last] += f[pattern.read::<L>(g, i, last, y, z)].to_f64();
            }
            psi_row_of(&rho[..g.nx], &mut plane[g.nx * y..g.nx * (y + 1)]);
        }
    });
}

/// One AA step's parameters.
struct Kernel<'a> {
    grid: Grid,
    rates: Rates,
    psi: &'a [f64],
    g: f64,
    accel: [f64; 3],
    pattern: Pattern,
}

impl Kernel<'_> {
    fn run<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(&self, f: &mut [T]) {
        let g = self.grid;
        assert_eq!(f.len(), L::Q * g.n());
        let view = Pops::new(f);
        let out = SyncPtr(view.ptr() as *mut T);
        let isa = if g.nx >= W + 2 {
            vector::isa()
        } else {
            Isa::Portable
        };
        (0..g.nz).into_par_iter().for_each(|z| {
            let mut y0 = 0;
            for y in 0..g.ny {
                // SAFETY: the nodes of row (y, z) read and write slots no other node
                // touches in this step (module doc).
                unsafe { self.row::<L, T, FORCING, SC>(view, out, isa, y, z) };
                if isa != Isa::Portable && ends_batch_closes(y0, y, g.ny) {
                    // SAFETY: as `row`, for the ends of rows y0 ..= y.
                    #[cfg(target_arch = "x86_64")]
                    unsafe {
                        self.ends::<L, T, FORCING, SC>(view, out, isa, y0, y + 1 - y0, z)
                    };
                    y0 = y + 1;
                }
            }
        });
    }

    /// # Safety
    /// Touches only the slots of row (y, z)'s nodes (module doc).
    unsafe fn row<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
        &self,
        view: Pops<'_, T>,
        out: SyncPtr<T>,
        isa: Isa,
        y: usize,
        z: usize,
    ) {
        let g = &self.grid;
        let simd = isa != Isa::Portable;
        #[cfg(target_arch = "x86_64")]
        if simd {
            let mut psi_row = [0usize; Q_MAX];
            if SC {
                for i in 1..L::Q {
                    let e = L::E[i];
                    psi_row[i] = g.idx(0, Grid::wrap(y, e[1], g.ny), Grid::wrap(z, e[2], g.nz));
                }
            }
            let base = g.idx(0, y, z);
            let (rd0, wr0) = self.pattern.row_slots::<L>(g, y, z);
            // Chunks are laid out by the phase of the row start (the pull kernel's; the
            // odd step's stores are shifted by e_x and cannot all be aligned).
            let phase = (out.0 as usize / std::mem::size_of::<T>() + base) % W;
            // The chunks' offsets grow with x0 = 1 ..= nx − 1 − W: the ranges of the first
            // and the last one bound every chunk's (`vector::chunk` relies on this check).
            let x_last = (g.nx - 1 - W) as isize;
            assert!((0..L::Q).all(|i| rd0[i] + 1 >= 0));
            assert!(vector::ranges_in(
                (0..L::Q).map(|i| (rd0[i] + x_last) as usize),
                view.len()
            ));
            if SC {
                assert!(vector::ranges_in(
                    (1..L::Q)
                        .map(|i| (psi_row[i] as isize + x_last + L::E[i][0] as isize) as usize)
                        .chain([base + x_last as usize]),
                    self.psi.len()
                ));
            }
            for (x0, mask) in chunks(phase, g.nx) {
                let (mut rd, mut wr) = ([0usize; Q_MAX], [0usize; Q_MAX]);
                for i in 0..L::Q {
                    rd[i] = (rd0[i] + x0 as isize) as usize;
                    wr[i] = (wr0[i] + x0 as isize) as usize;
                }
                let mut psi_at = [0usize; Q_MAX];
                if SC {
                    for i in 1..L::Q {
                        psi_at[i] = ((psi_row[i] + x0) as isize + L::E[i][0] as isize) as usize;
                    }
                }
                // SAFETY: the CPU has `isa` (checked by the caller); the chunk's slots
                // are its own nodes' (lanes outside `mask` are loaded as garbage and not
                // stored).
                unsafe {
                    vector::chunk::<L, T, FORCING, _>(
                        isa,
                        ChunkIo {
                            src: view,
                            src_at: &rd,
                            dst: out.0,
                            dst_of: |i| wr[i],
                            accel: self.accel,
                            rates: &self.rates,
                            mask,
                            sc: SC.then_some(vector::ShanChenRows {
                                psi: self.psi,
                                at: &psi_at,
                                center: base + x0,
                                g: self.g,
                            }),
                            store: Store::Plain,
                        },
                    )
                };
            }
        }
        // The vector path's ends: `ends`, after the row.
        if simd {
            return;
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = simd;
        // The whole row without the vector path.
        for x in 0..g.nx {
            // SAFETY: by the caller.
            unsafe { self.node::<L, T, FORCING, SC>(view, out, x, y, z) };
        }
    }

    /// The ends of rows y0 .. y0 + rows of plane z, collided as one vector chunk
    /// ([`RowEnds`]).
    ///
    /// # Safety
    /// Touches only those nodes' own slots (module doc); the CPU has `isa`, which is not
    /// [`Isa::Portable`].
    #[cfg(target_arch = "x86_64")]
    #[inline(never)]
    unsafe fn ends<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
        &self,
        view: Pops<'_, T>,
        out: SyncPtr<T>,
        isa: Isa,
        y0: usize,
        rows: usize,
        z: usize,
    ) {
        let g = &self.grid;
        let ends = RowEnds {
            grid: g,
            read: |i: usize, x: usize, y: usize| self.pattern.read::<L>(g, i, x, y, z),
            psi: self.psi,
            g: self.g,
            accel: self.accel,
            rates: &self.rates,
            y0,
            rows,
            z,
        };
        // SAFETY: the CPU has `isa`; the ends' own slots (module doc).
        let (f, _) = unsafe { ends.collide::<L, T, FORCING, SC>(isa, view) };
        for l in 0..2 * rows {
            let (x, y) = ends.node(l);
            for (i, fi) in f.iter().enumerate().take(L::Q) {
                // SAFETY: this node's slot.
                unsafe { out.write(self.pattern.write::<L>(g, i, x, y, z), fi[l]) };
            }
        }
    }

    /// One node with periodic wraps.
    ///
    /// # Safety
    /// Touches only the node's own slots (module doc).
    unsafe fn node<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
        &self,
        view: Pops<'_, T>,
        out: SyncPtr<T>,
        x: usize,
        y: usize,
        z: usize,
    ) {
        let g = &self.grid;
        let mut f: Chunk<1> = [[0.0]; Q_MAX];
        for (i, fi) in f.iter_mut().enumerate().take(L::Q) {
            // SAFETY: this node's slot.
            fi[0] = unsafe { view.get(self.pattern.read::<L>(g, i, x, y, z)) }.to_f64();
        }
        collide_node::<L, T, FORCING, SC>(
            &mut f,
            g,
            self.psi,
            self.g,
            self.accel,
            &self.rates,
            [x, y, z],
        );
        for (i, fi) in f.iter().enumerate().take(L::Q) {
            // SAFETY: this node's slot.
            unsafe { out.write(self.pattern.write::<L>(g, i, x, y, z), T::from_f64(fi[0])) };
        }
    }
}
