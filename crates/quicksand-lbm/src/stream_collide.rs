//! The fused pull-stream + collide kernel and the pseudopotential pass (SPEC §2, §7).
//!
//! One step reads post-collision populations `src` (time t), pulls them along the links
//! (x − e_i → x), collides with the Shan–Chen and body forces, and writes post-collision
//! populations `dst` (time t + 1). The interior of every row goes by chunks of W nodes:
//! contiguous loads per direction, the collision in vector registers, contiguous
//! stores; the two periodic ends of every row take the per-node path. Halfway
//! bounce-back needs no branch here: its returned populations are staged in the solid
//! source slots that the links pull from (`boundary::bounce_back::stage_row`), row by row
//! just before the row's pull (by the ψ pass, and by the step itself when the bodies'
//! motions changed), so only solid lanes are special: they are not stored (a solid node's
//! populations are not state). Kernels are free functions over slices; planes run in
//! parallel with rayon, each node written by exactly one task, so results do not depend
//! on the thread count.

use rayon::prelude::*;

use crate::boundary::bounce_back::{
    restage_row, source_rows, stage_or_reuse_row, HookAt, LinkHook, PsiRow, Restaging, Staging,
};

use crate::boundary::FLUID;
use crate::clock;
use crate::collision::node::{collide, Chunk};
use crate::collision::vector::{self, ChunkIo, Isa, Store};
use crate::collision::Rates;
use crate::grid::Grid;
use crate::lattice::{Lattice, Q_MAX};
use crate::real::Real;

/// Nodes per chunk of the fast path: one AVX-512 vector of f64, or two AVX2 ones.
const W: usize = vector::LANES;
/// The lane bits of a whole chunk.
const FULL: u8 = ((1u32 << W) - 1) as u8;

/// Node flags: plain fluid, fluid next to a solid (bounce-back links), solid.
pub(crate) const PLAIN: u8 = 0;
pub(crate) const NEAR: u8 = 1;
pub(crate) const SOLID: u8 = 2;

/// A raw pointer that may be shared between rayon tasks writing disjoint elements.
#[derive(Clone, Copy)]
pub(crate) struct SyncPtr<T>(pub *mut T);
unsafe impl<T: Send> Send for SyncPtr<T> {}
unsafe impl<T: Send> Sync for SyncPtr<T> {}

impl<T> SyncPtr<T> {
    /// Writes element `i`.
    ///
    /// # Safety
    /// `i` is in bounds and no other task reads or writes element `i` concurrently.
    #[inline(always)]
    pub(crate) unsafe fn write(self, i: usize, v: T) {
        unsafe { self.0.add(i).write(v) }
    }
}

/// The source populations of a pass, as a raw view: each task reads the slots its own
/// nodes pull and, when the pass stages the bounce-back as it goes
/// ([`crate::boundary::bounce_back::stage_row`]), writes the solid slots its own links
/// fill. Slot (i, s) is pulled by node s + e_i alone, so no slot a task reads is written
/// by another; no shared slice of the whole grid exists during the pass.
#[derive(Clone, Copy)]
pub(crate) struct Pops<'a, T> {
    ptr: *mut T,
    len: usize,
    _life: std::marker::PhantomData<&'a mut [T]>,
}
unsafe impl<T: Send> Send for Pops<'_, T> {}
unsafe impl<T: Send + Sync> Sync for Pops<'_, T> {}

impl<'a, T: Copy> Pops<'a, T> {
    pub(crate) fn new(f: &'a mut [T]) -> Self {
        Self {
            ptr: f.as_mut_ptr(),
            len: f.len(),
            _life: std::marker::PhantomData,
        }
    }

    /// Slots `start..start + len`.
    ///
    /// # Safety
    /// No task writes these slots while the slice lives.
    #[inline(always)]
    pub(crate) unsafe fn slice(self, start: usize, len: usize) -> &'a [T] {
        assert!(start + len <= self.len);
        // SAFETY: in bounds (checked); not written concurrently, by the caller.
        unsafe { std::slice::from_raw_parts(self.ptr.add(start), len) }
    }

    /// Slots in the view.
    pub(crate) fn len(self) -> usize {
        self.len
    }

    pub(crate) fn ptr(self) -> *const T {
        self.ptr
    }

    /// Slot `i`.
    ///
    /// # Safety
    /// No task writes slot `i` concurrently.
    #[inline(always)]
    pub(crate) unsafe fn get(self, i: usize) -> T {
        assert!(i < self.len);
        // SAFETY: in bounds (checked); by the caller.
        unsafe { self.ptr.add(i).read() }
    }

    /// Writes slot `i`.
    ///
    /// # Safety
    /// No other task reads or writes slot `i` concurrently.
    #[inline(always)]
    pub(crate) unsafe fn write(self, i: usize, v: T) {
        assert!(i < self.len);
        // SAFETY: in bounds (checked); by the caller.
        unsafe { self.ptr.add(i).write(v) }
    }
}

/// Everything one step reads (parameters and geometry, immutable during the step).
pub(crate) struct StepInput<'a, T> {
    pub grid: Grid,
    /// The source populations (read through [`Pops`]: a pass may stage the bounce-back
    /// into their solid slots as it goes).
    pub src: Pops<'a, T>,
    pub owner: &'a [u32],
    /// Per node: [`PLAIN`], [`NEAR`] (fluid with a solid source) or [`SOLID`].
    pub flags: &'a [u8],
    /// Per (y, z) row: whether any node of the row is flagged.
    pub row_flagged: &'a [bool],
    pub rates: Rates,
    /// Pseudopotential field (Shan–Chen only), solids holding ψ(ρ_w).
    pub psi: &'a [f64],
    /// Shan–Chen G (used only when the kernel is instantiated with SC).
    pub g: f64,
    /// Body acceleration (force per unit density), lattice units.
    pub accel: [f64; 3],
}

/// Optional outputs of a step: density and physical velocity at each fluid node.
pub(crate) struct Moments<'a> {
    pub rho: SyncPtr<f64>,
    pub u: SyncPtr<[f64; 3]>,
    _life: std::marker::PhantomData<&'a mut ()>,
}

impl<'a> Moments<'a> {
    pub(crate) fn new(rho: &'a mut [f64], u: &'a mut [[f64; 3]]) -> Self {
        Self {
            rho: SyncPtr(rho.as_mut_ptr()),
            u: SyncPtr(u.as_mut_ptr()),
            _life: std::marker::PhantomData,
        }
    }
}

#[inline(always)]
fn wrap(c: usize, d: i32, n: usize) -> usize {
    Grid::wrap(c, d, n)
}

/// Shan–Chen interaction force F = −G ψ(x) Σ w_i ψ(x + e_i) e_i at one node
/// (Shan & Chen 1993, paper Eq. 10), periodic neighbours.
#[inline]
pub(crate) fn sc_force_node<L: Lattice>(
    grid: &Grid,
    psi: &[f64],
    g: f64,
    x: usize,
    y: usize,
    z: usize,
) -> [f64; 3] {
    let mut acc = [0.0; 3];
    for i in 1..L::Q {
        let e = L::E[i];
        let p = psi[grid.neighbor(x, y, z, e)] * L::W[i];
        for c in 0..3 {
            acc[c] += e[c] as f64 * p;
        }
    }
    let s = -g * psi[grid.idx(x, y, z)];
    [s * acc[0], s * acc[1], s * acc[2]]
}

#[inline(always)]
fn load_chunk<T: Real>(dst: &mut [f64; W], src: &[T]) {
    let src = &src[..W];
    for l in 0..W {
        dst[l] = src[l].to_f64();
    }
}

/// Stores the lanes of `mask` of a chunk at `dst` (the portable path).
///
/// # Safety
/// `dst..dst + W` is in bounds and written by no other task.
#[inline(always)]
unsafe fn store_chunk<T: Real>(dst: *mut T, src: &[f64; W], mask: u8) {
    for l in 0..W {
        if mask & (1 << l) != 0 {
            // SAFETY: bounds by the caller.
            unsafe { dst.add(l).write(T::from_f64(src[l])) };
        }
    }
}

/// The chunks of W nodes that cover x = 1..nx−1 of a row whose first destination element
/// has element phase `phase` (mod W), with the lanes each one stores: a head chunk at
/// x = 1 up to the first aligned origin, aligned chunks, and a tail chunk ending at
/// nx − 1. Chunks may overlap; each node is stored by exactly one of them. Needs
/// nx ≥ W + 2.
#[inline(always)]
pub(crate) fn chunks(phase: usize, nx: usize) -> impl Iterator<Item = (usize, u8)> {
    // First x ≥ 1 with (phase + x) % W == 0.
    let mut a = (W - phase) % W;
    if a == 0 {
        a = W;
    }
    let head = (a > 1).then(|| (1, ((1u32 << (a - 1)) - 1) as u8));
    let n_aligned = (nx - 1 - a) / W;
    let end = a + n_aligned * W;
    let tail = (end < nx - 1).then(|| {
        let x0 = nx - 1 - W;
        (x0, ((FULL as u32) << (end - x0)) as u8)
    });
    head.into_iter()
        .chain((0..n_aligned).map(move |k| (a + k * W, FULL)))
        .chain(tail)
}

/// Rows whose ends [`RowEnds`] collides as one chunk: two end nodes per row.
pub(crate) const ENDS_ROWS: usize = W / 2;

/// Whether row y closes a batch of row ends that began at row y0 (full, or the plane's
/// last row): the pull's and the AA pattern's plane loops.
#[inline(always)]
pub(crate) fn ends_batch_closes(y0: usize, y: usize, ny: usize) -> bool {
    y + 1 - y0 == ENDS_ROWS || y + 1 == ny
}

/// The slot that population i of node (x, y, z) pulls in the pull scheme, with periodic
/// wraps: the per-node path's and the row ends' source.
#[inline(always)]
fn pulled_slot<L: Lattice>(grid: &Grid, i: usize, x: usize, y: usize, z: usize) -> usize {
    let e = L::E[i];
    i * grid.n() + grid.neighbor(x, y, z, [-e[0], -e[1], -e[2]])
}

/// The end nodes x = 0 and x = nx − 1 of up to [`ENDS_ROWS`] consecutive rows of a plane,
/// whose neighbours wrap, as the lanes of one vector chunk (lane 2k: x = 0 of row y0 + k,
/// lane 2k + 1: its x = nx − 1): the populations they pull (and, with Shan–Chen, the ψ of
/// their neighbours) are gathered into contiguous stack rows and collided by the kernel
/// that runs the rest of the rows. The operations are those of the per-node path
/// ([`collide_node`]), so the bits are the same. The ends were ~10 % of `bench lbm`'s f32
/// samples as two scalar nodes per row (session 22) and ~10 % of its MLUPS as one chunk
/// per row (session 23, measured by leaving them out); rows share a chunk since.
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) struct RowEnds<'a, R> {
    pub grid: &'a Grid,
    /// The slot that population i of node (x, y, z) pulls, for `read(i, x, y)`.
    pub read: R,
    pub psi: &'a [f64],
    pub g: f64,
    pub accel: [f64; 3],
    pub rates: &'a Rates,
    /// The first row and the number of rows, 1 ..= [`ENDS_ROWS`].
    pub y0: usize,
    pub rows: usize,
    pub z: usize,
}

#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
impl<R> RowEnds<'_, R> {
    /// (x, y) of lane l's node; lanes past the rows repeat row y0's ends.
    pub(crate) fn node(&self, l: usize) -> (usize, usize) {
        let k = if l / 2 < self.rows { l / 2 } else { 0 };
        ([0, self.grid.nx - 1][l % 2], self.y0 + k)
    }

    /// The lanes that hold a row's end (not a repeat).
    pub(crate) fn lanes(&self) -> u8 {
        ((1u32 << (2 * self.rows)) - 1) as u8
    }
}

#[cfg(target_arch = "x86_64")]
impl<R: Fn(usize, usize, usize) -> usize> RowEnds<'_, R> {
    /// Collides the ends (lane l: node [`RowEnds::node`]). Returns population i of lane l
    /// as `f[i][l]`, and the lanes' moments; the caller stores the ends that are fluid.
    ///
    /// # Safety
    /// `isa` is not [`Isa::Portable`] and the CPU has it; no task writes the slots read.
    #[inline(always)]
    pub(crate) unsafe fn collide<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
        &self,
        isa: Isa,
        src: Pops<'_, T>,
    ) -> ([[T; W]; Q_MAX], vector::ChunkMoments) {
        debug_assert!((1..=ENDS_ROWS).contains(&self.rows));
        let g = self.grid;
        let nodes: [(usize, usize); W] = std::array::from_fn(|l| self.node(l));
        let mut f = [T::from_f64(0.0); Q_MAX * W];
        let mut psi = [0.0f64; (Q_MAX + 1) * W];
        for i in 0..L::Q {
            let e = L::E[i];
            for (l, &(x, y)) in nodes.iter().enumerate() {
                // SAFETY: a slot these nodes pull, not written concurrently (the caller).
                f[i * W + l] = unsafe { src.get((self.read)(i, x, y)) };
                if SC {
                    psi[i * W + l] = self.psi[g.neighbor(x, y, self.z, e)];
                }
            }
        }
        let center = Q_MAX * W;
        if SC {
            for (l, &(x, y)) in nodes.iter().enumerate() {
                psi[center + l] = self.psi[g.idx(x, y, self.z)];
            }
        }
        let at: [usize; Q_MAX] = std::array::from_fn(|i| i * W);
        let mut out = [T::from_f64(0.0); Q_MAX * W];
        // SAFETY: the CPU has `isa` (the caller); every range lies in the stack rows above.
        let cm = unsafe {
            vector::chunk::<L, T, FORCING, _>(
                isa,
                ChunkIo {
                    src: Pops::new(&mut f),
                    src_at: &at,
                    dst: out.as_mut_ptr(),
                    dst_of: |i| i * W,
                    accel: self.accel,
                    rates: self.rates,
                    // Whole stores into the stack rows; the f64 kernel (two 4-lane halves
                    // on AVX2) skips the second half where only lanes 0..4 are rows'.
                    mask: if T::BYTES == 8 && self.lanes() <= 0x0f {
                        0x0f
                    } else {
                        FULL
                    },
                    sc: SC.then_some(vector::ShanChenRows {
                        psi: &psi,
                        at: &at,
                        center,
                        g: self.g,
                    }),
                    store: Store::Plain,
                },
            )
        };
        (
            std::array::from_fn(|i| std::array::from_fn(|l| out[i * W + l])),
            cm,
        )
    }
}

/// One fused stream–collide step over the whole box, writing `dst`.
pub(crate) fn step<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
    inp: &StepInput<'_, T>,
    dst: &mut [T],
    moments: Option<&Moments<'_>>,
    restaging: Option<&Restaging<'_>>,
) {
    let grid = inp.grid;
    assert_eq!(dst.len(), L::Q * grid.n());
    assert!(grid.nx >= 3 && grid.ny >= 1 && grid.nz >= 1);
    let out = SyncPtr(dst.as_mut_ptr());
    let isa = vector::isa();
    // The vector rows leave their ends to `vector_ends`, a few rows at a time.
    let batch_ends = isa != Isa::Portable && grid.nx >= W + 2;
    // Streaming stores for the f64 kernel's aligned chunks (`vector::Store`), where
    // every population's row has the same phase (n a multiple of W): then an aligned
    // chunk (by `phase`, of the addresses) fills one 64-byte line in each population.
    let streams = cfg!(target_arch = "x86_64")
        && T::BYTES == 8
        && isa == Isa::Avx512
        && grid.n().is_multiple_of(W)
        && vector::streams(2 * L::Q * grid.n() * T::BYTES);
    (0..grid.nz).into_par_iter().for_each(|z| {
        let mut staged = 0u64;
        let mut y0 = 0;
        for y in 0..grid.ny {
            if let Some(rs) = restaging {
                if inp.row_flagged[grid.row(y, z)] {
                    let t = clock::ticks();
                    // SAFETY: the row's own links; the slots they write are pulled by
                    // the row's own nodes alone (after, here or in `vector_ends`).
                    unsafe { restage_row::<L, T>(&grid, inp.src, rs, y, z) };
                    staged += clock::since(t);
                }
            }
            // SAFETY: row (y, z) of `dst` and of the moments is written only by this task.
            unsafe { row::<L, T, FORCING, SC>(inp, out, moments, isa, streams, y, z) };
            if batch_ends && ends_batch_closes(y0, y, grid.ny) {
                // SAFETY: as `row`, for rows y0 ..= y.
                #[cfg(target_arch = "x86_64")]
                unsafe {
                    vector_ends::<L, T, FORCING, SC>(inp, out, moments, isa, y0, y + 1 - y0, z)
                };
                y0 = y + 1;
            }
        }
        #[cfg(target_arch = "x86_64")]
        if streams {
            // Streaming stores are weakly ordered: fenced here, before the task's end
            // hands `dst` over (other tasks' neighbours, the next step's `src`).
            // SAFETY: SSE, which every x86-64 CPU has.
            unsafe { std::arch::x86_64::_mm_sfence() };
        }
        if let Some(rs) = restaging {
            rs.add_busy(staged);
        }
    });
}

/// `streams`: the f64 vector kernel's aligned chunks stream (`vector::Store`).
///
/// # Safety
/// Writes only row (y, z) of `out` and of the moments; the caller fences the streamed
/// stores before `out` is read.
#[inline(always)]
unsafe fn row<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
    inp: &StepInput<'_, T>,
    out: SyncPtr<T>,
    moments: Option<&Moments<'_>>,
    isa: Isa,
    streams: bool,
    y: usize,
    z: usize,
) {
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (isa, streams);
    let grid = &inp.grid;
    let nx = grid.nx;
    let base = grid.idx(0, y, z);
    let flagged = inp.row_flagged[grid.row(y, z)];
    if nx < W + 2 {
        for x in 0..nx {
            unsafe { node::<L, T, FORCING, SC, true>(inp, out, moments, x, y, z) };
        }
        return;
    }
    let n = grid.n();
    // Start (x = 0) of the source row of each direction, and of the ψ row of each neighbour.
    let mut src_row = [0usize; Q_MAX];
    let mut psi_row = [0usize; Q_MAX];
    for i in 0..L::Q {
        let e = L::E[i];
        src_row[i] = i * n + grid.idx(0, wrap(y, -e[1], grid.ny), wrap(z, -e[2], grid.nz));
        psi_row[i] = grid.idx(0, wrap(y, e[1], grid.ny), wrap(z, e[2], grid.nz));
    }
    let mut fc = [[0.0f64; W]; Q_MAX];
    // Element phase of the row start in the destination: chunks whose first element is a
    // multiple of W store whole aligned vectors (no store splits a cache line).
    let phase = (out.0 as usize / std::mem::size_of::<T>() + base) % W;
    let mut src_at = [0usize; Q_MAX];
    // The chunks' offsets grow with x0 = 1 ..= nx − 1 − W: the ranges of the last one
    // bound every chunk's (`vector::chunk` relies on this check).
    let x_last = nx - 1 - W;
    assert!(vector::ranges_in(
        (0..L::Q).map(|i| ((src_row[i] + x_last) as isize - L::E[i][0] as isize) as usize),
        inp.src.len()
    ));
    if SC {
        assert!(vector::ranges_in(
            (1..L::Q)
                .map(|i| ((psi_row[i] + x_last) as isize + L::E[i][0] as isize) as usize)
                .chain([base + x_last]),
            inp.psi.len()
        ));
    }
    for (x0, mask) in chunks(phase, nx) {
        for i in 0..L::Q {
            src_at[i] = ((src_row[i] + x0) as isize - L::E[i][0] as isize) as usize;
        }
        let flags = &inp.flags[base + x0..base + x0 + W];
        // Bounce-back is staged in the solid slots (`bounce_back::stage_row`): solid
        // lanes are only left out of the stores (a solid node's populations are not
        // state: the staging fills the slots that are pulled, a refill the rest).
        // The lanes' flags compared all at once (`contains` called memchr per chunk:
        // 1 % of a one-thread `bench coupled` step).
        let mut solid = 0u8;
        if flagged {
            for (l, &f) in flags.iter().enumerate() {
                solid |= u8::from(f == SOLID) << l;
            }
            if solid != 0 && solid & mask == mask {
                continue;
            }
        }
        let mask = mask & !solid;
        #[cfg(target_arch = "x86_64")]
        if isa != Isa::Portable {
            // A head or tail chunk with no solid lane stores whole vectors: the lanes
            // outside `mask` are the neighbouring chunk's first or last nodes, computed
            // from the same sources with the same lane-wise arithmetic, so they get the
            // bits that chunk stores too (the two grids of the pull: no chunk reads
            // `dst`). A masked store (`vmaskmov`) costs ~9 % of a plain copy of the
            // streams on Zen 3 (session 22); the whole store, +12 % MLUPS on one and
            // two threads (session 23, f32).
            // Only the aligned chunks (the head's and the tail's are never aligned: the
            // tail ends at nx − 1 past the last aligned one, the head starts at 1 before
            // the first) own whole lines; beside streamed lines the head and the tail
            // store their own lanes alone.
            let how = match (streams, (phase + x0).is_multiple_of(W)) {
                (false, _) => Store::Plain,
                (true, true) => Store::Stream,
                (true, false) => Store::Lanes,
            };
            let lanes = if solid == 0 && how == Store::Plain {
                FULL
            } else {
                mask
            };
            // Straight from `src` through the registers into `dst`.
            let mut psi_at = [0usize; Q_MAX];
            if SC {
                for i in 1..L::Q {
                    psi_at[i] = ((psi_row[i] + x0) as isize + L::E[i][0] as isize) as usize;
                }
            }
            // SAFETY: the CPU has `isa` (the caller's detection); the source ranges lie in
            // `src` (checked for the row above); this task owns row (y, z) of `out`,
            // [base + x0, + W) of it.
            let cm = unsafe {
                vector::chunk::<L, T, FORCING, _>(
                    isa,
                    ChunkIo {
                        src: inp.src,
                        src_at: &src_at,
                        dst: out.0,
                        dst_of: |i| base + x0 + i * n,
                        accel: inp.accel,
                        rates: &inp.rates,
                        mask: lanes,
                        sc: SC.then_some(vector::ShanChenRows {
                            psi: inp.psi,
                            at: &psi_at,
                            center: base + x0,
                            g: inp.g,
                        }),
                        store: how,
                    },
                )
            };
            if let Some(m) = moments {
                for l in 0..W {
                    if mask & (1 << l) != 0 {
                        // SAFETY: node base + x0 + l of this task's row.
                        unsafe {
                            m.rho.write(base + x0 + l, cm.rho[l]);
                            m.u.write(base + x0 + l, [cm.u[0][l], cm.u[1][l], cm.u[2][l]]);
                        }
                    }
                }
            }
            continue;
        }
        let mut force = [[0.0f64; W]; 3];
        if SC {
            let pc = &inp.psi[base + x0..base + x0 + W];
            for i in 1..L::Q {
                let e = L::E[i];
                let start = (psi_row[i] + x0) as isize + e[0] as isize;
                let pn = &inp.psi[start as usize..start as usize + W];
                let w = L::W[i];
                for c in 0..3 {
                    if e[c] == 1 {
                        for l in 0..W {
                            force[c][l] += w * pn[l];
                        }
                    } else if e[c] == -1 {
                        for l in 0..W {
                            force[c][l] -= w * pn[l];
                        }
                    }
                }
            }
            for c in 0..3 {
                for l in 0..W {
                    force[c][l] *= -inp.g * pc[l];
                }
            }
        }
        for i in 0..L::Q {
            // SAFETY: the slots this row pulls (`Pops`).
            load_chunk(&mut fc[i], unsafe { inp.src.slice(src_at[i], W) });
        }
        // Solid lanes are collided as garbage and not stored.
        let mut rho_c = [0.0f64; W];
        let mut u_c = [[0.0f64; W]; 3];
        collide::<L, FORCING, W, T>(&mut fc, &force, inp.accel, &inp.rates, &mut rho_c, &mut u_c);
        for i in 0..L::Q {
            let d = i * n + base + x0;
            // SAFETY: this task owns row (y, z); [d, d + W) lies inside it.
            unsafe { store_chunk(out.0.add(d), &fc[i], mask) };
        }
        if let Some(m) = moments {
            for l in 0..W {
                if mask & (1 << l) == 0 {
                    continue;
                }
                unsafe {
                    m.rho.write(base + x0 + l, rho_c[l]);
                    m.u.write(base + x0 + l, [u_c[0][l], u_c[1][l], u_c[2][l]]);
                }
            }
        }
    }
    // The vector path's ends: `vector_ends`, after the row.
    if isa != Isa::Portable {
        return;
    }
    if flagged {
        unsafe { node::<L, T, FORCING, SC, true>(inp, out, moments, 0, y, z) };
        unsafe { node::<L, T, FORCING, SC, true>(inp, out, moments, nx - 1, y, z) };
    } else {
        unsafe { node::<L, T, FORCING, SC, false>(inp, out, moments, 0, y, z) };
        unsafe { node::<L, T, FORCING, SC, false>(inp, out, moments, nx - 1, y, z) };
    }
}

/// The ends of rows y0 .. y0 + rows of plane z, collided as one vector chunk
/// ([`RowEnds`]).
///
/// # Safety
/// Writes only those rows' ends in `out` and the moments; the CPU has `isa`, which is not
/// [`Isa::Portable`].
#[cfg(target_arch = "x86_64")]
// Not inlined into the plane's loop: inlined, it made the f64 rows' chunk loop ~15 %
// slower on one thread (session 23, alternating runs).
#[inline(never)]
unsafe fn vector_ends<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
    inp: &StepInput<'_, T>,
    out: SyncPtr<T>,
    moments: Option<&Moments<'_>>,
    isa: Isa,
    y0: usize,
    rows: usize,
    z: usize,
) {
    let grid = &inp.grid;
    let n = grid.n();
    let ends = RowEnds {
        grid,
        read: |i: usize, x: usize, y: usize| pulled_slot::<L>(grid, i, x, y, z),
        psi: inp.psi,
        g: inp.g,
        accel: inp.accel,
        rates: &inp.rates,
        y0,
        rows,
        z,
    };
    // Solid ends (in flagged rows) are left out of the stores.
    let mut mask = ends.lanes();
    for l in 0..2 * rows {
        let (x, y) = ends.node(l);
        if inp.row_flagged[grid.row(y, z)] && inp.owner[grid.idx(x, y, z)] != FLUID {
            mask &= !(1 << l);
        }
    }
    if mask == 0 {
        return;
    }
    // SAFETY: the CPU has `isa`; the slots these nodes pull (`Pops`).
    let (f, cm) = unsafe { ends.collide::<L, T, FORCING, SC>(isa, inp.src) };
    for l in 0..2 * rows {
        if mask & (1 << l) == 0 {
            continue;
        }
        let (x, y) = ends.node(l);
        let id = grid.idx(x, y, z);
        for (i, fi) in f.iter().enumerate().take(L::Q) {
            // SAFETY: node `id` of this task's rows.
            unsafe { out.write(i * n + id, fi[l]) };
        }
        if let Some(m) = moments {
            // SAFETY: as above.
            unsafe {
                m.rho.write(id, cm.rho[l]);
                m.u.write(id, [cm.u[0][l], cm.u[1][l], cm.u[2][l]]);
            }
        }
    }
}

/// Collides one node's incoming populations `f` (lane 0) in place under the Shan–Chen
/// force at `at` (when `SC`, periodic neighbours) and the body force: the per-node step of
/// both streaming patterns (this module's pull and [`crate::aa`]). Returns ρ and u.
#[inline(always)]
pub(crate) fn collide_node<L: Lattice, T: Real, const FORCING: u8, const SC: bool>(
    f: &mut Chunk<1>,
    grid: &Grid,
    psi: &[f64],
    g: f64,
    accel: [f64; 3],
    rates: &Rates,
    at: [usize; 3],
) -> (f64, [f64; 3]) {
    let force = if SC {
        sc_force_node::<L>(grid, psi, g, at[0], at[1], at[2])
    } else {
        [0.0; 3]
    };
    let (mut rho, mut u) = ([0.0], [[0.0]; 3]);
    collide::<L, FORCING, 1, T>(
        f,
        &[[force[0]], [force[1]], [force[2]]],
        accel,
        rates,
        &mut rho,
        &mut u,
    );
    (rho[0], [u[0][0], u[1][0], u[2][0]])
}

/// The per-node path: periodic wrap; when `SOLIDS` (a row near a solid), solid nodes are
/// left untouched.
///
/// # Safety
/// Writes only node (x, y, z) of `out` and of the moments.
#[inline(always)]
unsafe fn node<L: Lattice, T: Real, const FORCING: u8, const SC: bool, const SOLIDS: bool>(
    inp: &StepInput<'_, T>,
    out: SyncPtr<T>,
    moments: Option<&Moments<'_>>,
    x: usize,
    y: usize,
    z: usize,
) {
    let grid = &inp.grid;
    let id = grid.idx(x, y, z);
    if SOLIDS && inp.owner[id] != FLUID {
        return;
    }
    // A plain pull: bounce-back links find their values staged in the solid slots.
    let n = grid.n();
    let mut f: Chunk<1> = [[0.0]; Q_MAX];
    for (i, fi) in f.iter_mut().enumerate().take(L::Q) {
        // SAFETY: a slot this node pulls (`Pops`).
        fi[0] = unsafe { inp.src.get(pulled_slot::<L>(grid, i, x, y, z)) }.to_f64();
    }
    let (rho, u) = collide_node::<L, T, FORCING, SC>(
        &mut f,
        grid,
        inp.psi,
        inp.g,
        inp.accel,
        &inp.rates,
        [x, y, z],
    );
    for i in 0..L::Q {
        unsafe { out.write(i * n + id, T::from_f64(f[i][0])) };
    }
    if let Some(m) = moments {
        unsafe {
            m.rho.write(id, rho);
            m.u.write(id, u);
        }
    }
}

/// The ψ pass's chunks of W nodes along a row of `nx`: starts 1, 1 + W, … and a last one
/// ending at nx − 1 (overlapping the one before), covering the interior 1..nx − 1.
fn chunk_starts(nx: usize) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut next = 1;
    while next + 1 < nx {
        let x0 = next.min(nx - 1 - W);
        next = x0 + W;
        starts.push(x0);
    }
    starts
}

/// For each chunk start x0 of `starts`, Σ_i f_i of the W nodes x0.. whose population i
/// is at `src[base[i] + x]`, in direction order from 0.0 (as `node_psi` in
/// [`psi_pass`]), into `out[x0..x0 + W]`: in vector registers where the CPU has them.
///
/// # Safety
/// `isa` is the caller's detection; no task writes the slots read.
#[inline(always)]
unsafe fn row_density<L: Lattice, T: Real>(
    isa: Isa,
    src: Pops<'_, T>,
    base: &[usize; Q_MAX],
    starts: &[usize],
    out: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if isa != Isa::Portable {
        // SAFETY: by the caller.
        return unsafe { vector::row_density::<L, T>(isa, src, base, starts, out) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = isa;
    for &x0 in starts {
        let mut acc = [0.0f64; W];
        for i in 0..L::Q {
            // SAFETY: by the caller.
            let s = unsafe { src.slice(base[i] + x0, W) };
            for l in 0..W {
                acc[l] += s[l].to_f64();
            }
        }
        out[x0..x0 + W].copy_from_slice(&acc);
    }
}

/// Computes ψ(ρ) at every fluid node from the post-streaming density, and ψ_w at solid
/// nodes (the wall pseudo-density, which sets wettability). `psi_of` is monomorphised.
/// With `staging`, each row near a solid first stages its bounce-back
/// ([`stage_or_reuse_row`]), whose slots only that row pulls: the staging's reads and writes are
/// the lines the row's pull is about to load.
#[allow(clippy::too_many_arguments)]
pub(crate) fn psi_pass<
    L: Lattice,
    T: Real,
    P: Fn(f64) -> f64 + Sync,
    PR: Fn(&[f64], &mut [f64]) + Sync,
    H: LinkHook<L, T>,
>(
    inp: &StepInput<'_, T>,
    psi: &mut [f64],
    psi_of: P,
    psi_row_of: PR,
    psi_wall: f64,
    staging: &Staging<'_>,
    hook: &H,
    wall_psi_constant: bool,
) -> Vec<H::Plane> {
    let grid = inp.grid;
    let nxy = grid.nx * grid.ny;
    let isa = vector::isa();
    let starts = if grid.nx >= W + 2 {
        chunk_starts(grid.nx)
    } else {
        Vec::new()
    };
    psi.par_chunks_mut(nxy)
        .enumerate()
        .map_init(
            || hook.scratch(),
            |scratch, (z, plane)| {
                let mut out = hook.plane();
                let mut staged = 0u64;
                let mut rho_row = vec![0.0f64; grid.nx];
                let chunked = grid.nx >= W + 2;
                // SAFETY: plane z is this task's.
                let reuse = unsafe { staging.begin_plane(z, grid.ny) };
                for y in 0..grid.ny {
                    if inp.row_flagged[grid.row(y, z)] {
                        let t = clock::ticks();
                        let at = HookAt {
                            hook,
                            scratch: &mut *scratch,
                            plane: &mut out,
                        };
                        // SAFETY: the row's own links (see `step`).
                        unsafe {
                            stage_or_reuse_row::<L, T, H>(
                                reuse, &grid, inp.src, inp.owner, staging, at, y, z,
                            )
                        };
                        staged += clock::since(t);
                    }
                    let src_row = source_rows::<L>(&grid, y, z);
                    let row = grid.idx(0, y, z);
                    // Densities of the row's interior by chunks of W (contiguous loads, the
                    // same additions in the same order as one node at a time), then their ψ
                    // a row at a time (`psi_row_of`: the same bits node for node), the ends
                    // one by one below; bounce-back links pull the values staged in the
                    // solid slots. Solid nodes' values are replaced below.
                    if chunked {
                        // Population i of node x is at src_row[i] + x − e_ix (src_row[i] ≥
                        // i n ≥ e_ix: not negative).
                        let mut base = [0usize; Q_MAX];
                        for i in 0..L::Q {
                            base[i] = (src_row[i] as isize - L::E[i][0] as isize) as usize;
                        }
                        // SAFETY: the slots this row pulls (`Pops`); `isa` detected.
                        unsafe { row_density::<L, T>(isa, inp.src, &base, &starts, &mut rho_row) };
                    }
                    let psi_out = &mut plane[grid.nx * y..grid.nx * (y + 1)];
                    // The interior as computed by chunks, the ends (and rows too short for
                    // chunks) node by node; then ψ_w at the solid nodes of a flagged row
                    // (a row that is not flagged has none).
                    let node_psi = |x: usize| {
                        let mut s = 0.0;
                        for i in 0..L::Q {
                            let at = src_row[i] + Grid::wrap(x, -L::E[i][0], grid.nx);
                            // SAFETY: a slot this node pulls (`Pops`).
                            s += unsafe { inp.src.get(at) }.to_f64();
                        }
                        psi_of(s)
                    };
                    if chunked {
                        let inner = 1..grid.nx - 1;
                        psi_row_of(&rho_row[inner.clone()], &mut psi_out[inner]);
                        psi_out[0] = node_psi(0);
                        psi_out[grid.nx - 1] = node_psi(grid.nx - 1);
                    } else {
                        for (x, p) in psi_out.iter_mut().enumerate() {
                            *p = node_psi(x);
                        }
                    }
                    if inp.row_flagged[grid.row(y, z)] {
                        let flags = &inp.flags[row..row + grid.nx];
                        for (p, &flag) in psi_out.iter_mut().zip(flags) {
                            if flag == SOLID {
                                *p = psi_wall;
                            }
                        }
                    }
                    if wall_psi_constant && inp.row_flagged[grid.row(y, z)] {
                        let t = clock::ticks();
                        let row = PsiRow {
                            psi: &plane[grid.nx * y..grid.nx * (y + 1)],
                            psi_wall,
                        };
                        hook.row_psi(scratch, &mut out, &row);
                        staged += clock::since(t);
                    }
                }
                staging.add_busy(staged);
                hook.end_plane(scratch, &mut out);
                out
            },
        )
        .collect()
}

/// Neutral wetting (virtual wall density; cf. Li, Luo & Kang 2014, Phys. Rev. E 90,
/// 053301): every solid node takes the w-weighted mean ψ of its fluid neighbours, so the
/// fluid sees no Shan–Chen force from the solid beyond what a continuation of itself
/// would exert (a 90° contact angle, no adsorbed layer). Solid nodes with no fluid
/// neighbour keep `psi_wall`. Reads only fluid nodes and writes only solid nodes, so the
/// planes run in parallel without conflict. The field may be any interaction potential
/// (the two-component fluid passes ψ_w and ρ_g in turn).
///
/// `z_walled`: z is not periodic (a floor at z = 0 under a top face at nz − 1), so
/// neighbours across the z = 0 | nz − 1 seam do not count — the floor's value is its
/// upper side's. Counting them made a floor under a bubble water-wetting, the top
/// layer's liquid averaged in (a bubble on it stood at 2.1 × its base radius;
/// `tests/binary_gas.rs`). The single-component scenarios still pass `false` (README,
/// Known problems).
pub(crate) fn psi_virtual_walls<L: Lattice>(
    grid: &Grid,
    flags: &[u8],
    psi: &mut [f64],
    psi_wall: f64,
    z_walled: bool,
) {
    assert_eq!(psi.len(), grid.n());
    let out = SyncPtr(psi.as_mut_ptr());
    (0..grid.nz).into_par_iter().for_each(|z| {
        for y in 0..grid.ny {
            let base = grid.idx(0, y, z);
            let row = &flags[base..base + grid.nx];
            if !row.contains(&SOLID) {
                continue;
            }
            // Start (x = 0) of each direction's neighbour row; the directions across a
            // walled seam left out.
            let mut nb_row = [0usize; Q_MAX];
            let mut counted = 0u32;
            for i in 1..L::Q {
                let e = L::E[i];
                let across = (z == 0 && e[2] < 0) || (z + 1 == grid.nz && e[2] > 0);
                if z_walled && across {
                    continue;
                }
                counted |= 1 << i;
                nb_row[i] = grid.idx(
                    0,
                    Grid::wrap(y, e[1], grid.ny),
                    Grid::wrap(z, e[2], grid.nz),
                );
            }
            for (x, &flag) in row.iter().enumerate() {
                if flag != SOLID {
                    continue;
                }
                let (mut sw, mut s) = (0.0, 0.0);
                for i in 1..L::Q {
                    if counted & (1 << i) == 0 {
                        continue;
                    }
                    let nb = nb_row[i] + Grid::wrap(x, L::E[i][0], grid.nx);
                    if flags[nb] != SOLID {
                        sw += L::W[i];
                        // SAFETY: in bounds; fluid nodes are not written by this pass.
                        s += L::W[i] * unsafe { *out.0.add(nb) };
                    }
                }
                let v = if sw > 0.0 { s / sw } else { psi_wall };
                // SAFETY: only solid node `id` is written, by the task of plane z.
                unsafe { out.write(base + x, v) };
            }
        }
    });
}
