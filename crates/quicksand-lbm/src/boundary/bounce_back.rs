//! Halfway bounce-back (Ladd 1994, J. Fluid Mech. 271, 285, doi:10.1017/S0022112094001771;
//! Ziegler 1993): a population that would stream from a solid node into fluid node x is
//! replaced by the one that left x towards that solid in the previous step,
//! f_i(x, t+1) = f*_ī(x, t) (+ the moving-wall term of [`super::moving_wall`]). The wall
//! lies halfway along the link.
//!
//! In the pull scheme used here, "source node x − e_i is solid" triggers the rule; the
//! returned populations are staged in the solid source slots before the step ([`stage`]).

use rayon::prelude::*;

use super::moving_wall::ladd_term;
use super::BodyMotion;
use crate::grid::Grid;
use crate::lattice::{Lattice, Q_MAX};
use crate::prefetch::prefetch_lines;
use crate::real::Real;
use crate::stream_collide::{Pops, SyncPtr};

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Start of the source row of each direction for row (y, z): `src_row[i]` is the SoA index
/// of population i at node (0, y − e_iy, z − e_iz).
#[inline]
pub(crate) fn source_rows<L: Lattice>(grid: &Grid, y: usize, z: usize) -> [usize; Q_MAX] {
    let n = grid.n();
    let mut r = [0usize; Q_MAX];
    for i in 0..L::Q {
        let e = L::E[i];
        r[i] = i * n
            + grid.idx(
                0,
                Grid::wrap(y, -e[1], grid.ny),
                Grid::wrap(z, -e[2], grid.nz),
            );
    }
    r
}

/// What staging the bounce-back needs besides the populations: the link masks
/// (`links[x]`, bit i: source x − e_i solid; set only at fluid nodes next to a solid),
/// the bodies' motions, where each near node's density goes, and the per-plane lists in
/// which every staged link is recorded for a [`Restaging`] of the same step.
pub(crate) struct Staging<'a> {
    pub links: &'a [u32],
    pub bodies: &'a [BodyMotion],
    near_rho: SyncPtr<f64>,
    record: SyncPtr<LinkPlane>,
    planes: usize,
    /// Whether the populations staged are the gas component's ([`LinkAt::gas`]).
    gas: bool,
    /// Thread-summed time of the staged rows, ns.
    busy_ns: AtomicU64,
    _life: std::marker::PhantomData<&'a mut [f64]>,
}

/// One staged link as [`Restaging`] needs it (32 bytes): the solid slot written, the
/// body that owns it, f*_ī(x), the node's density, the node x and the direction i the
/// bounced population arrives along.
#[derive(Debug, Clone, Copy)]
pub struct Relink {
    slot: u32,
    body: u32,
    f_out: f64,
    rho: f64,
    node: [u16; 3],
    dir: u16,
}

impl Relink {
    /// The fluid node x.
    #[inline(always)]
    pub fn node(&self) -> [usize; 3] {
        self.node.map(usize::from)
    }

    /// The direction i the bounced population arrives along (x − e_i is solid).
    #[inline(always)]
    pub fn dir(&self) -> usize {
        self.dir as usize
    }

    /// The owner of the solid node.
    #[inline(always)]
    pub fn body(&self) -> u32 {
        self.body
    }

    /// The solid node x − e_i, in a grid of `n` nodes.
    #[inline(always)]
    pub fn solid(&self, n: usize) -> usize {
        self.slot as usize - self.dir as usize * n
    }
}

/// The links of one plane z as staged, row by row: nodes in index order, each node's
/// links by ascending direction.
#[derive(Debug, Default, Clone)]
pub struct LinkPlane {
    links: Vec<Relink>,
    /// Per row y: the range of its links in `links` (set for the rows staged).
    rows: Vec<(u32, u32)>,
}

impl LinkPlane {
    /// The plane's links in staging order.
    pub fn links(&self) -> &[Relink] {
        &self.links
    }

    /// The links recorded for row `y`.
    #[inline]
    fn row(&self, y: usize) -> &[Relink] {
        let (a, b) = self.rows[y];
        &self.links[a as usize..b as usize]
    }
}

impl<'a> Staging<'a> {
    /// A staging that records its links into `record` (one [`LinkPlane`] per plane z).
    pub(crate) fn new(
        links: &'a [u32],
        bodies: &'a [BodyMotion],
        near_rho: &'a mut [f64],
        record: &'a mut [LinkPlane],
    ) -> Self {
        assert_eq!(near_rho.len(), links.len());
        Self {
            links,
            bodies,
            near_rho: SyncPtr(near_rho.as_mut_ptr()),
            record: SyncPtr(record.as_mut_ptr()),
            planes: record.len(),
            gas: false,
            busy_ns: AtomicU64::new(0),
            _life: std::marker::PhantomData,
        }
    }

    /// The same staging, of the gas component's populations.
    pub(crate) fn of_gas(mut self) -> Self {
        self.gas = true;
        self
    }

    /// Starts the record of plane `z` (its rows `ny`), forgetting the last one.
    ///
    /// # Safety
    /// Only the task that stages plane z calls this or stages rows of plane z.
    #[inline]
    pub(crate) unsafe fn begin_plane(&self, z: usize, ny: usize) {
        assert!(z < self.planes);
        // SAFETY: plane z's record is this task's (the caller's contract).
        let rec = unsafe { &mut *self.record.0.add(z) };
        rec.links.clear();
        rec.rows.clear();
        rec.rows.resize(ny, (0, 0));
    }

    /// Adds the time since `t` to the staging's busy time (once per plane).
    #[inline]
    pub(crate) fn add_busy(&self, t: Instant) {
        self.add_busy_ns(t.elapsed().as_nanos() as u64);
    }

    /// Adds `ns` to the staging's busy time.
    #[inline]
    pub(crate) fn add_busy_ns(&self, ns: u64) {
        self.busy_ns.fetch_add(ns, Ordering::Relaxed);
    }

    /// Thread-summed time spent staging, s.
    pub(crate) fn busy_s(&self) -> f64 {
        self.busy_ns.load(Ordering::Relaxed) as f64 * 1e-9
    }
}

/// A second staging of the same step after the bodies' motions changed (the populations
/// and the ownership unchanged): each link recorded by the step's [`Staging`] gets its
/// slot rewritten with the moving-wall term of the body's new motion — the value the
/// first staging would have written with it, bit for bit, without visiting the link
/// masks, owners or populations again.
pub(crate) struct Restaging<'a> {
    bodies: &'a [BodyMotion],
    planes: &'a [LinkPlane],
    busy_ns: AtomicU64,
}

impl<'a> Restaging<'a> {
    pub(crate) fn new(bodies: &'a [BodyMotion], planes: &'a [LinkPlane]) -> Self {
        Self {
            bodies,
            planes,
            busy_ns: AtomicU64::new(0),
        }
    }

    /// Adds `ns` to the restaging's busy time.
    #[inline]
    pub(crate) fn add_busy_ns(&self, ns: u64) {
        self.busy_ns.fetch_add(ns, Ordering::Relaxed);
    }

    /// Thread-summed time spent restaging, s.
    pub(crate) fn busy_s(&self) -> f64 {
        self.busy_ns.load(Ordering::Relaxed) as f64 * 1e-9
    }
}

/// Restages the links of row (y, z) that the step's first staging recorded.
///
/// # Safety
/// As [`stage_row`]: no other task reads or writes the slots of the row's links.
#[inline]
pub(crate) unsafe fn restage_row<L: Lattice, T: Real>(
    grid: &Grid,
    pops: Pops<'_, T>,
    rs: &Restaging<'_>,
    y: usize,
    z: usize,
) {
    let dims = [grid.nx as f64, grid.ny as f64, grid.nz as f64];
    for l in rs.planes[z].row(y) {
        let body = &rs.bodies[l.body as usize];
        let i = l.dir as usize;
        // The same operations as `stage_row` with this motion.
        let lever = if body.omega != [0.0; 3] {
            body.lever(link_point::<L>(l.node(), i), dims)
        } else {
            [0.0; 3]
        };
        let (_, v) = bounced::<L>(body, lever, i, l.rho, l.f_out);
        // SAFETY: slot (i, s) is written by this link alone (the caller's contract).
        unsafe { pops.write(l.slot as usize, T::from_f64(v)) };
    }
}

/// Work a coupling does on each link while the first staging of a step
/// ([`crate::Fluid::prepare_with`]) has it at hand: called for every link of the rows
/// near a solid as the link is staged (nodes in index order, links ascending), planes in
/// parallel, each plane's result returned in plane order (so sums over planes in that
/// order do not depend on the thread count).
pub trait LinkHook<L: Lattice, T: Real>: Sync {
    /// Whether [`LinkHook::link`] does anything (the staging then works out the lever
    /// and wall velocity of every link for it).
    const ACTIVE: bool = true;
    /// Per-thread scratch, reused across the planes a thread visits.
    type Scratch: Send;
    /// What one plane gives.
    type Plane: Send;
    fn scratch(&self) -> Self::Scratch;
    fn plane(&self) -> Self::Plane;
    fn link(&self, scratch: &mut Self::Scratch, plane: &mut Self::Plane, link: &LinkAt);
    /// Called for each row near a solid once its ψ is computed, when the solids' ψ is the
    /// constant ψ(ρ_w) (Shan–Chen with `rho_wall` ≥ 0; not for neutral wetting, whose
    /// wall ψ follows from the whole pass).
    fn row_psi(&self, _scratch: &mut Self::Scratch, _plane: &mut Self::Plane, _row: &PsiRow<'_>) {}
    /// After the plane's last row.
    fn end_plane(&self, scratch: &mut Self::Scratch, plane: &mut Self::Plane);
}

/// No work: [`crate::Fluid::prepare`].
pub struct NoHook;

impl<L: Lattice, T: Real> LinkHook<L, T> for NoHook {
    const ACTIVE: bool = false;
    type Scratch = ();
    type Plane = ();
    fn scratch(&self) {}
    fn plane(&self) {}
    #[inline(always)]
    fn link(&self, _: &mut (), _: &mut (), _: &LinkAt) {}
    fn end_plane(&self, _: &mut (), _: &mut ()) {}
}

/// A row near a solid with its ψ just computed ([`LinkHook::row_psi`]); the row is the
/// one whose links the hook was handed last.
pub struct PsiRow<'a> {
    /// ψ of the row's nodes, x = 0..nx.
    pub psi: &'a [f64],
    /// ψ of every solid node.
    pub psi_wall: f64,
}

/// One bounce-back link as staged: fluid node `node`, the direction `dir` along which
/// the bounced population arrives (source node x − e_dir solid, owned by `body`), the
/// population f*_{dir̄}(x) that leaves towards the solid, the node's density
/// Σ_k f*_k(x), the lever from the body's centre to the link midpoint x − e_dir/2
/// (minimum image) and the wall velocity there (zero for a body at rest).
#[derive(Debug, Clone, Copy)]
pub struct LinkAt {
    pub node: [usize; 3],
    pub dir: usize,
    pub body: u32,
    pub f_out: f64,
    pub rho: f64,
    pub lever: [f64; 3],
    pub wall_velocity: [f64; 3],
    /// The staged value f*_{dir̄}(x) + the moving-wall term: the population that comes
    /// back from the wall.
    pub bounced: f64,
    /// Whether the link is the gas component's (a fluid with gas stages the water's
    /// links, then the gas's; `rho`, `f_out` and `bounced` are then the gas's).
    pub gas: bool,
}

/// Stages the halfway bounce-back of the coming step in the source grid itself: for every
/// fluid node x next to a solid and each of its links i (source s = x − e_i solid, bit i
/// of `links[x]`), writes f*_ī(x) plus the moving-wall term of the body
/// owning s — into slot (i, s), the slot that the pull of x reads. The node's density
/// ρ(x) = Σ_k f*_k(x) (summed in k order) goes to `near_rho[x]`, for the momentum
/// exchange. Every link is recorded ([`Relink`]) for the step's [`Restaging`] once the
/// bodies' motions changed. The stream–collide step and the ψ pass then pull every fluid
/// node alike, with no bounce-back branch; the ψ pass stages row by row itself (its
/// `staging` argument), this standalone pass serves a fluid without a ψ pass.
///
/// Slot (i, s) is the pull source of exactly one node, s + e_i, so no two links write the
/// same slot; the pass reads only fluid nodes and writes only solid ones, so planes run
/// in parallel and the order does not matter. A solid node's other slots are never
/// pulled by a fluid node; nothing reads solid populations as fluid (mass, momentum and
/// moments are over fluid nodes). Staging again after a body's motion changed gives the
/// new wall term, as the fluid slots it reads are untouched.
pub(crate) fn stage<L: Lattice, T: Real, H: LinkHook<L, T>>(
    grid: &Grid,
    f: &mut [T],
    row_flagged: &[bool],
    owner: &[u32],
    st: &Staging<'_>,
    hook: &H,
) -> Vec<H::Plane> {
    assert_eq!(f.len(), L::Q * grid.n());
    assert_eq!(st.links.len(), grid.n());
    let pops = Pops::new(f);
    (0..grid.nz)
        .into_par_iter()
        .map_init(
            || hook.scratch(),
            |scratch, z| {
                let mut plane = hook.plane();
                let t = Instant::now();
                // SAFETY: plane z is this task's.
                unsafe { st.begin_plane(z, grid.ny) };
                for y in 0..grid.ny {
                    if row_flagged[grid.row(y, z)] {
                        // SAFETY: rows write disjoint slots and read only fluid nodes.
                        unsafe {
                            stage_row::<L, T, H>(
                                grid, pops, owner, st, hook, scratch, &mut plane, y, z,
                            )
                        };
                    }
                }
                st.add_busy(t);
                hook.end_plane(scratch, &mut plane);
                plane
            },
        )
        .collect()
}

/// [`stage`] for the links of row (y, z), each handed to `hook` as it is staged.
///
/// # Safety
/// No other task reads or writes the slots the row's links fill (those its own nodes
/// pull) or writes its nodes' populations; `near_rho` of the row and the record of plane
/// z ([`Staging::begin_plane`] called for this pass) are this task's.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn stage_row<L: Lattice, T: Real, H: LinkHook<L, T>>(
    grid: &Grid,
    pops: Pops<'_, T>,
    owner: &[u32],
    st: &Staging<'_>,
    hook: &H,
    scratch: &mut H::Scratch,
    plane: &mut H::Plane,
    y: usize,
    z: usize,
) {
    let n = grid.n();
    let dims = [grid.nx as f64, grid.ny as f64, grid.nz as f64];
    let rows = source_rows::<L>(grid, y, z);
    let base = grid.idx(0, y, z);
    if y + 1 < grid.ny {
        prefetch_row::<L, T>(grid, pops, owner, st, y + 1, z);
    }
    // SAFETY: plane z's record is this task's.
    let rec = unsafe { &mut *st.record.0.add(z) };
    let start = rec.links.len() as u32;
    for x in 0..grid.nx {
        let id = base + x;
        // Links are set only at fluid nodes next to a solid.
        let mut m = st.links[id];
        if m == 0 {
            continue;
        }
        // SAFETY: a slot of fluid node `id`, which no staging writes.
        let column = |k: usize| unsafe { pops.get(k * n + id) }.to_f64();
        // SAFETY: node `id` belongs to this task's row.
        let rho: f64 = (0..L::Q).map(column).sum();
        unsafe { st.near_rho.write(id, rho) };
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let xs = Grid::wrap(x, -L::E[i][0], grid.nx);
            let si = rows[i] + xs;
            let b = owner[si - i * n];
            let body = &st.bodies[b as usize];
            let f_out = column(L::OPP[i]);
            // f*_ī(x) plus, for a moving body, the moving-wall term at the link midpoint
            // (the lever is needed there only for a spinning body, or by the hook).
            let lever = if H::ACTIVE || body.omega != [0.0; 3] {
                body.lever(link_point::<L>([x, y, z], i), dims)
            } else {
                [0.0; 3]
            };
            let (wall_velocity, v) = bounced::<L>(body, lever, i, rho, f_out);
            if H::ACTIVE {
                let link = LinkAt {
                    node: [x, y, z],
                    dir: i,
                    body: b,
                    f_out,
                    rho,
                    lever,
                    wall_velocity,
                    bounced: v,
                    gas: st.gas,
                };
                hook.link(scratch, plane, &link);
            }
            // SAFETY: slot (i, s) of solid node s is written by this link alone and
            // pulled by node `id` alone.
            unsafe { pops.write(si, T::from_f64(v)) };
            rec.links.push(Relink {
                slot: si as u32,
                body: b,
                f_out,
                rho,
                node: [x as u16, y as u16, z as u16],
                dir: i as u16,
            });
        }
    }
    rec.rows[y] = (start, rec.links.len() as u32);
}

/// The wall velocity at a link of `body` (lever `lever` to its midpoint; zero unless the
/// body spins) and the population that comes back along i: f*_ī(x) = `f_out`, plus the
/// moving-wall term for a moving body. Both stagings take their values from here.
#[inline(always)]
fn bounced<L: Lattice>(
    body: &BodyMotion,
    lever: [f64; 3],
    i: usize,
    rho: f64,
    f_out: f64,
) -> ([f64; 3], f64) {
    if body.velocity != [0.0; 3] || body.omega != [0.0; 3] {
        let u = body.velocity_with_lever(lever);
        (u, f_out + ladd_term::<L>(i, rho, u))
    } else {
        ([0.0; 3], f_out)
    }
}

/// The midpoint x − e_i/2 of the link along which a population arrives at `at`.
#[inline(always)]
fn link_point<L: Lattice>(at: [usize; 3], i: usize) -> [f64; 3] {
    let e = L::EF[i];
    [0, 1, 2].map(|c| at[c] as f64 - 0.5 * e[c])
}

/// Prefetches what [`stage_row`] of row (y, z) reads first-hand: the row's link masks and
/// densities (written), its own populations (the pull of
/// the pass reads the neighbours' rows, not these) and the owners of its links' source
/// rows.
#[inline(always)]
fn prefetch_row<L: Lattice, T: Real>(
    grid: &Grid,
    pops: Pops<'_, T>,
    owner: &[u32],
    st: &Staging<'_>,
    y: usize,
    z: usize,
) {
    let n = grid.n();
    let base = grid.idx(0, y, z);
    prefetch_lines(st.links.as_ptr().wrapping_add(base), grid.nx);
    prefetch_lines(st.near_rho.0.cast_const().wrapping_add(base), grid.nx);
    let rows = source_rows::<L>(grid, y, z);
    let heads = const { row_heads::<L>() };
    for i in 0..L::Q {
        prefetch_lines(pops.ptr().wrapping_add(i * n + base), grid.nx);
        // One owner row per (e_y, e_z): directions that differ only in e_x share it.
        if heads & (1 << i) != 0 {
            prefetch_lines(owner.as_ptr().wrapping_add(rows[i] - i * n), grid.nx);
        }
    }
}

/// Bit i set where direction i is the first (lowest index) with its (e_y, e_z): one
/// direction per source row.
const fn row_heads<L: Lattice>() -> u32 {
    let mut heads = 0;
    let mut i = 0;
    while i < L::Q {
        let mut k = 0;
        let mut first = true;
        while k < i {
            if L::E[k][1] == L::E[i][1] && L::E[k][2] == L::E[i][2] {
                first = false;
            }
            k += 1;
        }
        if first {
            heads |= 1 << i;
        }
        i += 1;
    }
    heads
}

#[cfg(test)]
mod tests {
    use super::row_heads;
    use crate::lattice::{Lattice, D3Q15, D3Q19, D3Q27};

    /// Each lattice's directions reach the 9 source rows (e_y, e_z) ∈ {−1, 0, 1}², one
    /// head each.
    fn heads_cover_the_rows<L: Lattice>() {
        let h = row_heads::<L>();
        assert_eq!(h.count_ones(), 9, "{}", L::NAME);
        for i in 0..L::Q {
            let head = (0..L::Q)
                .find(|&k| L::E[k][1] == L::E[i][1] && L::E[k][2] == L::E[i][2])
                .unwrap();
            assert!(h & (1 << head) != 0 && (head == i) == (h & (1 << i) != 0));
        }
    }

    #[test]
    fn one_head_per_source_row() {
        heads_cover_the_rows::<D3Q15>();
        heads_cover_the_rows::<D3Q19>();
        heads_cover_the_rows::<D3Q27>();
    }
}
