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
use super::{BodyMotion, FLUID};
use crate::clock;
use crate::grid::Grid;
use crate::lattice::{Lattice, Q_MAX};
use crate::prefetch::prefetch_lines;
use crate::real::Real;
use crate::stream_collide::{Pops, SyncPtr};

use std::sync::atomic::{AtomicU64, Ordering};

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
/// which every staged link is recorded for a [`Restaging`] of the same step (and for the
/// next step's staging, while the plane's record stays current: [`reuse_row`]).
pub(crate) struct Staging<'a> {
    pub links: &'a [u32],
    pub bodies: &'a [BodyMotion],
    near_rho: SyncPtr<f64>,
    record: SyncPtr<LinkPlane>,
    planes: usize,
    /// Whether the populations staged are the gas component's ([`LinkAt::gas`]).
    gas: bool,

    /// Thread-summed time of the staged rows.
    busy: clock::Busy,
    /// Planes staged from their record ([`reuse_row`]).
    reused: AtomicU64,
    /// Rows of those planes decoded afresh (their record was stale).
    redecoded: AtomicU64,
    _life: std::marker::PhantomData<&'a mut [f64]>,
}

/// One staged link as [`Restaging`] needs it (16 bytes): the solid slot written, the
/// direction i the bounced population arrives along and f*_ī(x); its node, body and
/// density are its group's ([`NodeLinks`]).
#[derive(Debug, Clone, Copy)]
pub struct Relink {
    slot: u32,
    dir: u32,
    f_out: f64,
}

impl Relink {
    /// A link as a staging records it: solid slot `slot` (i n + s), direction `dir` and
    /// f*_ī(x) = `f_out` (for hooks' tests; the stagings build their own).
    pub fn new(slot: u32, dir: usize, f_out: f64) -> Self {
        Self {
            slot,
            dir: dir as u32,
            f_out,
        }
    }

    /// The direction i the bounced population arrives along (x − e_i is solid).
    #[inline(always)]
    pub fn dir(&self) -> usize {
        self.dir as usize
    }

    /// The solid node x − e_i, in a grid of `n` nodes.
    #[inline(always)]
    pub fn solid(&self, n: usize) -> usize {
        self.slot as usize - self.dir as usize * n
    }

    /// f*_ī(x): the population that left x towards the solid.
    #[inline(always)]
    pub fn f_out(&self) -> f64 {
        self.f_out
    }
}

/// The links of one fluid node towards one body, as staged: a node's links by ascending
/// direction, a new group wherever the owner changes along them (so a node next to two
/// bodies has two or more groups).
#[derive(Debug, Clone, Copy)]
pub struct NodeLinks {
    node: [u16; 3],
    body: u32,
    rho: f64,
    /// The group's links in [`LinkPlane::links`].
    start: u32,
    end: u32,
}

impl NodeLinks {
    /// The fluid node x.
    #[inline(always)]
    pub fn node(&self) -> [usize; 3] {
        self.node.map(usize::from)
    }

    /// The owner of the links' solid nodes.
    #[inline(always)]
    pub fn body(&self) -> u32 {
        self.body
    }
}

/// The links of one plane z as staged, row by row: nodes in index order, each node's
/// links by ascending direction, grouped by node and body ([`NodeLinks`]).
///
/// A row's groups (and their links) are contiguous; the rows need not be in order: a
/// row decoded afresh in a plane otherwise reused appends its groups and links at the
/// end, and its old ones stay unreferenced (`dead`) until the plane is decoded whole.
#[derive(Debug, Default, Clone)]
pub struct LinkPlane {
    groups: Vec<NodeLinks>,
    links: Vec<Relink>,
    /// Per row y: the range of its groups in `groups` (set for the rows staged).
    rows: Vec<(u32, u32)>,
    /// Whether the record's rows, but those marked `stale`, still match the link masks
    /// and owners (nodes, bodies, directions, slots): the next staging then reuses them
    /// ([`reuse_row`]) instead of decoding the masks again. Cleared for the whole plane
    /// by [`Self::invalidate`].
    current: bool,
    /// Per row y: whether a node of the row had its flags refreshed since the row was
    /// staged (`Fluid::refresh_flags`, [`Self::invalidate_row`]): the next staging
    /// decodes that row afresh.
    stale: Vec<bool>,
    /// Links in `links` that no row refers to any more.
    dead: usize,
}

impl LinkPlane {
    /// The plane's links, row by row in staging order.
    pub fn links(&self) -> impl Iterator<Item = &Relink> {
        self.groups().flat_map(|(_, links)| links)
    }

    /// The plane's groups, row by row in staging order, each with its links.
    pub fn groups(&self) -> impl Iterator<Item = (&NodeLinks, &[Relink])> {
        (0..self.rows.len())
            .flat_map(|y| self.row(y))
            .map(|g| (g, &self.links[g.start as usize..g.end as usize]))
    }

    /// Marks the record as stale: the next staging of its plane decodes the link masks
    /// and owners afresh.
    pub(crate) fn invalidate(&mut self) {
        self.current = false;
    }

    /// Marks row `y`'s record as stale: the next staging decodes that row afresh and
    /// reuses the plane's other rows. Its links stop counting as the plane's
    /// ([`Self::links`]) at once: a row that no longer has a node next to a solid is
    /// not staged again.
    pub(crate) fn invalidate_row(&mut self, y: usize) {
        if !self.current || self.stale.get(y) != Some(&false) {
            return;
        }
        self.stale[y] = true;
        let (a, b) = self.rows[y];
        if a < b {
            let start = self.groups[a as usize].start as usize;
            self.dead += self.groups[b as usize - 1].end as usize - start;
        }
        self.rows[y] = (a, a);
    }

    /// Whether row `y` of a record being reused must be decoded afresh.
    #[inline(always)]
    fn is_stale(&self, y: usize) -> bool {
        self.stale[y]
    }

    /// The groups recorded for row `y`.
    #[inline]
    fn row(&self, y: usize) -> &[NodeLinks] {
        let (a, b) = self.rows[y];
        &self.groups[a as usize..b as usize]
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
            busy: clock::Busy::default(),
            reused: AtomicU64::new(0),
            redecoded: AtomicU64::new(0),
            _life: std::marker::PhantomData,
        }
    }

    /// The same staging, of the gas component's populations.
    pub(crate) fn of_gas(mut self) -> Self {
        self.gas = true;
        self
    }

    /// Starts the staging of plane `z` (its rows `ny`): returns true when the plane's
    /// record is current, and its rows are then staged with [`reuse_row`] (those marked
    /// stale with [`stage_row`]); otherwise the record is cleared for [`stage_row`] to
    /// fill afresh.
    ///
    /// A current record whose unreferenced links (left by its rows decoded afresh,
    /// [`LinkPlane::invalidate_row`]) outnumber the referenced ones twice is decoded
    /// whole instead, which compacts it: a record holds at most three times the plane's
    /// links, and a plane decoded whole costs about 1.5 reused ones (session 29's
    /// profile), so the compaction costs little where rows go stale one by one.
    ///
    /// # Safety
    /// Only the task that stages plane z calls this or stages rows of plane z.
    #[inline]
    pub(crate) unsafe fn begin_plane(&self, z: usize, ny: usize) -> bool {
        assert!(z < self.planes);
        // SAFETY: plane z's record is this task's (the caller's contract).
        let rec = unsafe { &mut *self.record.0.add(z) };
        if rec.current && rec.rows.len() == ny && rec.dead <= 2 * (rec.links.len() - rec.dead) {
            self.reused.fetch_add(1, Ordering::Relaxed);
            return true;
        }
        rec.links.clear();
        rec.groups.clear();
        rec.rows.clear();
        rec.rows.resize(ny, (0, 0));
        rec.stale.clear();
        rec.stale.resize(ny, false);
        rec.dead = 0;
        rec.current = true;
        false
    }

    /// Adds the time since `t` ([`clock::ticks`]) to the staging's busy time (once per
    /// plane).
    #[inline]
    pub(crate) fn add_busy_since(&self, t: u64) {
        self.add_busy(clock::since(t));
    }

    /// Adds `ticks` ([`clock`]) to the staging's busy time.
    #[inline]
    pub(crate) fn add_busy(&self, ticks: u64) {
        self.busy.add(ticks);
    }

    /// Thread-summed time spent staging, s.
    pub(crate) fn busy_s(&self) -> f64 {
        self.busy.seconds()
    }

    /// Planes staged from their record so far.
    pub(crate) fn reused_planes(&self) -> u64 {
        self.reused.load(Ordering::Relaxed)
    }

    /// Rows of those planes decoded afresh so far (their record was stale).
    pub(crate) fn redecoded_rows(&self) -> u64 {
        self.redecoded.load(Ordering::Relaxed)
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
    /// Per body, whether its motion is the one the staging ran with ([`Self::after`]):
    /// those bodies' groups are not rewritten. Empty when unknown (all rewritten).
    unchanged: Vec<bool>,
    /// Thread-summed time of the restaged rows.
    busy: clock::Busy,
}

impl<'a> Restaging<'a> {
    pub(crate) fn new(bodies: &'a [BodyMotion], planes: &'a [LinkPlane]) -> Self {
        Self {
            bodies,
            planes,
            unchanged: Vec::new(),
            busy: clock::Busy::default(),
        }
    }

    /// The restaging after a staging that ran with the motions `staged`: the links of a
    /// body whose motion did not change keep the values that staging wrote (the same
    /// bits a restaging would give: the same operations on the same values). A body added
    /// since counts as changed.
    pub(crate) fn after(mut self, staged: &[BodyMotion]) -> Self {
        self.unchanged = (self.bodies.iter().enumerate())
            .map(|(b, m)| staged.get(b) == Some(m))
            .collect();
        self
    }

    /// The same restaging of another record, `planes`, staged with the same motions (the
    /// gas component's): the per-body flags of [`Self::after`] are taken over, not
    /// worked out again.
    pub(crate) fn of_planes(&self, planes: &'a [LinkPlane]) -> Self {
        Self {
            bodies: self.bodies,
            planes,
            unchanged: self.unchanged.clone(),
            busy: clock::Busy::default(),
        }
    }

    /// Adds `ticks` ([`clock`]) to the restaging's busy time.
    #[inline]
    pub(crate) fn add_busy(&self, ticks: u64) {
        self.busy.add(ticks);
    }

    /// Thread-summed time spent restaging, s.
    pub(crate) fn busy_s(&self) -> f64 {
        self.busy.seconds()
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
    let plane = &rs.planes[z];
    for g in plane.row(y) {
        if rs.unchanged.get(g.body as usize) == Some(&true) {
            // Written by the staging with this same motion.
            continue;
        }
        let body = &rs.bodies[g.body as usize];
        let links = &plane.links[g.start as usize..g.end as usize];
        // The same operations as `stage_row` with this motion.
        let wall = WallAt::new(body, g.node(), dims, false);
        for l in links {
            let v = wall.bounced::<L>(g.rho, l.dir as usize, l.f_out);
            // SAFETY: slot (i, s) is written by this link alone (the caller's contract).
            unsafe { pops.write(l.slot as usize, T::from_f64(v)) };
        }
    }
}

/// A body's wall as seen from one fluid node x: the lever from the body's centre to x
/// (minimum image) and the wall velocity there, u_x = v + ω × r_x.
///
/// The moving-wall term of a link needs e_i·u_b at the link midpoint x − e_i/2, where
/// u_b = u_x − ½ ω × e_i; since e_i·(ω × e_i) = 0, e_i·u_b = e_i·u_x: one wall velocity
/// per node and body serves all of the node's links (equal up to round-off to the
/// midpoint's; the lever and velocity are worked out once per group instead of per
/// link). Both stagings take their values from here.
#[derive(Debug, Clone, Copy)]
pub(crate) struct WallAt {
    moving: bool,
    /// r_x, when the body spins or the caller asked for it (else zero).
    lever: [f64; 3],
    /// u_x (zero for a body at rest).
    velocity: [f64; 3],
}

impl WallAt {
    /// The wall of `body` at node `at`; the lever is worked out for a spinning body, or
    /// always with `lever` (a constant at each call).
    #[inline(always)]
    fn new(body: &BodyMotion, at: [usize; 3], dims: [f64; 3], lever: bool) -> Self {
        let spinning = body.omega != [0.0; 3];
        let moving = spinning || body.velocity != [0.0; 3];
        let lever = if lever || spinning {
            body.lever(at.map(|c| c as f64), dims)
        } else {
            [0.0; 3]
        };
        let velocity = if moving {
            body.velocity_with_lever(lever)
        } else {
            [0.0; 3]
        };
        Self {
            moving,
            lever,
            velocity,
        }
    }

    /// The population that comes back along i to a node of density `rho`: f*_ī(x) =
    /// `f_out`, plus the moving-wall term [`ladd_term`] for a moving body (none for a
    /// body at rest). Worked out link by link from the constant tables: a group's terms
    /// of all directions at once, kept in an array on the stack, cost more than they
    /// saved once the AVX-512 build wrote them with masked stores that its loads of one
    /// term could not be forwarded from (measured on Zen 5, session 28).
    #[inline(always)]
    fn bounced<L: Lattice>(&self, rho: f64, i: usize, f_out: f64) -> f64 {
        if self.moving {
            f_out + ladd_term::<L>(i, rho, self.velocity)
        } else {
            f_out
        }
    }
}

/// Work a coupling does on the links while the first staging of a step
/// ([`crate::Fluid::prepare_with`]) has them at hand: called for every group of links
/// (one fluid node's links towards one body, [`LinkGroup`]) of the rows near a solid as
/// the group is staged (nodes in index order, links ascending), planes in parallel, each
/// plane's result returned in plane order (so sums over planes in that order do not
/// depend on the thread count).
pub trait LinkHook<L: Lattice, T: Real>: Sync {
    /// Whether [`LinkHook::group`] does anything (the staging then works out the lever of
    /// every group for it).
    const ACTIVE: bool = true;
    /// Per-thread scratch, reused across the planes a thread visits.
    type Scratch: Send;
    /// What one plane gives.
    type Plane: Send;
    fn scratch(&self) -> Self::Scratch;
    fn plane(&self) -> Self::Plane;
    fn group(&self, scratch: &mut Self::Scratch, plane: &mut Self::Plane, group: &LinkGroup<'_>);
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
    fn group(&self, _: &mut (), _: &mut (), _: &LinkGroup<'_>) {}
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

/// One fluid node's bounce-back links towards one body, as staged: fluid node `node`,
/// the owner `body` of the links' solid nodes, the node's density Σ_k f*_k(x), the lever
/// r_x from the body's centre to x (minimum image; a link's lever to its midpoint
/// x − e_i/2 is r_x − e_i/2), the body's velocity there u_x = v + ω × r_x and its ω
/// (zero for a body at rest), and per link (direction i along which the bounced
/// population arrives, x − e_i solid; f*_ī(x) that leaves towards the solid) the value
/// that comes back from the wall, f*_ī(x) + the moving-wall term.
#[derive(Debug, Clone, Copy)]
pub struct LinkGroup<'a> {
    pub node: [usize; 3],
    pub body: u32,
    pub rho: f64,
    pub lever: [f64; 3],
    pub wall_velocity: [f64; 3],
    pub omega: [f64; 3],
    pub links: &'a [Relink],
    /// Per link, the population that comes back from the wall.
    pub bounced: &'a [f64],
    /// Whether the links are the gas component's (a fluid with gas stages the water's
    /// links, then the gas's; `rho`, `f_out` and `bounced` are then the gas's).
    pub gas: bool,
}

/// Stages the halfway bounce-back of the coming step in the source grid itself: for every
/// fluid node x next to a solid and each of its links i (source s = x − e_i solid, bit i
/// of `links[x]`), writes f*_ī(x) plus the moving-wall term of the body
/// owning s — into slot (i, s), the slot that the pull of x reads. The node's density
/// ρ(x) = Σ_k f*_k(x) ([`node_density`]) goes to `near_rho[x]`, for the momentum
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
                let t = clock::ticks();
                // SAFETY: plane z is this task's.
                let reuse = unsafe { st.begin_plane(z, grid.ny) };
                for y in 0..grid.ny {
                    if row_flagged[grid.row(y, z)] {
                        let at = HookAt {
                            hook,
                            scratch: &mut *scratch,
                            plane: &mut plane,
                        };
                        // SAFETY: rows write disjoint slots and read only fluid nodes.
                        unsafe {
                            stage_or_reuse_row::<L, T, H>(reuse, grid, pops, owner, st, at, y, z)
                        };
                    }
                }
                st.add_busy_since(t);
                hook.end_plane(scratch, &mut plane);
                plane
            },
        )
        .collect()
}

/// Where a staging hands its groups of links: the hook, with the scratch of the thread
/// and the result of the plane it works into.
pub(crate) struct HookAt<'h, L: Lattice, T: Real, H: LinkHook<L, T>> {
    pub hook: &'h H,
    pub scratch: &'h mut H::Scratch,
    pub plane: &'h mut H::Plane,
}

/// The group of links being staged: fluid node `node`, the owner `body` of its links'
/// solid nodes, the node's density and the body's wall as seen from the node.
#[derive(Debug, Clone, Copy)]
struct OpenGroup {
    node: [usize; 3],
    body: u32,
    rho: f64,
    wall: WallAt,
}

/// [`reuse_row`] when `reuse` (the plane's record is current) and the row's record is
/// not stale, else [`stage_row`] (which appends the row's record to the plane's).
///
/// # Safety
/// As [`stage_row`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn stage_or_reuse_row<L: Lattice, T: Real, H: LinkHook<L, T>>(
    reuse: bool,
    grid: &Grid,
    pops: Pops<'_, T>,
    owner: &[u32],
    st: &Staging<'_>,
    at: HookAt<'_, L, T, H>,
    y: usize,
    z: usize,
) {
    let fresh = {
        // SAFETY: plane z's record is this task's (the caller's contract); the reference
        // ends before the row's staging takes its own.
        let rec = unsafe { &mut *st.record.0.add(z) };
        if y + 1 < grid.ny {
            // A reused row reads neither link masks nor owners.
            let decode = !reuse || rec.is_stale(y + 1);
            prefetch_row::<L, T>(grid, pops, owner, st, y + 1, z, decode);
        }
        let fresh = !reuse || rec.is_stale(y);
        if reuse && fresh {
            rec.stale[y] = false;
            st.redecoded.fetch_add(1, Ordering::Relaxed);
        }
        fresh
    };
    // SAFETY: by the caller.
    unsafe {
        if fresh {
            stage_row::<L, T, H>(grid, pops, owner, st, at, y, z)
        } else {
            reuse_row::<L, T, H>(grid, pops, st, at, y, z)
        }
    }
}

/// [`stage_row`] from the row's record of the last staging, when the link masks and
/// owners have not changed since (the plane's record is current): the same groups and
/// links, so the same slots, directions and bodies, in the same order; only the
/// populations' values (ρ and f*_ī per link) and the bodies' motions are read anew, with
/// the same operations as [`stage_row`] — the same bits, and the same calls of `hook`.
/// It skips what made the staging cost most: the masks' decoding, the owner lookups,
/// the grouping and the record's growth.
///
/// # Safety
/// As [`stage_row`]; the plane's record is current ([`Staging::begin_plane`] said so).
#[inline]
unsafe fn reuse_row<L: Lattice, T: Real, H: LinkHook<L, T>>(
    grid: &Grid,
    pops: Pops<'_, T>,
    st: &Staging<'_>,
    mut at: HookAt<'_, L, T, H>,
    y: usize,
    z: usize,
) {
    let n = grid.n();
    let dims = [grid.nx as f64, grid.ny as f64, grid.nz as f64];
    let base = grid.idx(0, y, z);
    // Every node of the row has its Q slots k n + id in the view.
    assert!(base + grid.nx <= n && L::Q * n <= pops.len());
    let f = pops.ptr();
    // SAFETY: plane z's record is this task's.
    let rec = unsafe { &mut *st.record.0.add(z) };
    let (a, b) = rec.rows[y];
    let mut bounced = [0.0f64; Q_MAX];
    // The node of the last group and its density (a node next to two bodies has two
    // groups, one after the other).
    let mut last = (usize::MAX, 0.0);
    for gi in a as usize..b as usize {
        let g = rec.groups[gi];
        let node = g.node();
        let id = base + node[0];
        // SAFETY: a slot of fluid node `id` of this row (asserted in the view), which no
        // staging writes.
        let column = |k: usize| unsafe { f.add(k * n + id).read() }.to_f64();
        let rho = if last.0 == id {
            last.1
        } else {
            let rho = node_density::<L>(column);
            // SAFETY: node `id` belongs to this task's row.
            unsafe { st.near_rho.write(id, rho) };
            rho
        };
        last = (id, rho);
        let open = OpenGroup {
            node,
            body: g.body,
            rho,
            wall: WallAt::new(&st.bodies[g.body as usize], node, dims, H::ACTIVE),
        };
        let links = &mut rec.links[g.start as usize..g.end as usize];
        for (l, v) in links.iter_mut().zip(bounced.iter_mut()) {
            let i = l.dir as usize;
            l.f_out = column(L::OPP[i]);
            // SAFETY: as in `stage_row`.
            *v = unsafe { bounce_link::<L, T>(pops, &open.wall, rho, i, l.f_out, l.slot) };
        }
        rec.groups[gi].rho = rho;
        let links = &rec.links[g.start as usize..g.end as usize];
        hand_over(&mut at, st, &open, &bounced, links);
    }
}

/// [`stage`] for the links of row (y, z), each handed to `hook` as it is staged.
///
/// # Safety
/// No other task reads or writes the slots the row's links fill (those its own nodes
/// pull) or writes its nodes' populations; `near_rho` of the row and the record of plane
/// z ([`Staging::begin_plane`] called for this pass) are this task's.
#[inline]
unsafe fn stage_row<L: Lattice, T: Real, H: LinkHook<L, T>>(
    grid: &Grid,
    pops: Pops<'_, T>,
    owner: &[u32],
    st: &Staging<'_>,
    mut at: HookAt<'_, L, T, H>,
    y: usize,
    z: usize,
) {
    let n = grid.n();
    let dims = [grid.nx as f64, grid.ny as f64, grid.nz as f64];
    let rows = source_rows::<L>(grid, y, z);
    let base = grid.idx(0, y, z);
    // Every node of the row has its Q slots k n + id in the view.
    assert!(base + grid.nx <= n && L::Q * n <= pops.len());
    let f = pops.ptr();
    // SAFETY: plane z's record is this task's.
    let rec = unsafe { &mut *st.record.0.add(z) };
    let start = rec.groups.len() as u32;
    // The values that come back, per link of the open group (a node has at most Q − 1
    // links).
    let mut bounced = [0.0f64; Q_MAX];
    for x in 0..grid.nx {
        let id = base + x;
        // Links are set only at fluid nodes next to a solid.
        let mut m = st.links[id];
        if m == 0 {
            continue;
        }
        // SAFETY: a slot of fluid node `id` of this row (asserted in the view), which no
        // staging writes.
        let column = |k: usize| unsafe { f.add(k * n + id).read() }.to_f64();
        let rho = node_density::<L>(column);
        // SAFETY: node `id` belongs to this task's row.
        unsafe { st.near_rho.write(id, rho) };
        let node = [x, y, z];
        // The open group and its first link.
        let mut open = OpenGroup {
            node,
            body: FLUID,
            rho,
            wall: WallAt::new(&BodyMotion::STATIC, node, dims, false),
        };
        let mut first = rec.links.len();
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            let xs = Grid::wrap(x, -L::E[i][0], grid.nx);
            let si = rows[i] + xs;
            let owner_i = owner[si - i * n];
            if owner_i != open.body {
                if open.body != FLUID {
                    close_group(rec, &mut at, st, &open, &bounced, first);
                }
                open.body = owner_i;
                open.wall = WallAt::new(&st.bodies[owner_i as usize], node, dims, H::ACTIVE);
                first = rec.links.len();
            }
            let f_out = column(L::OPP[i]);
            // SAFETY: slot (i, s) of solid node s is written by this link alone and
            // pulled by node `id` alone.
            bounced[rec.links.len() - first] =
                unsafe { bounce_link::<L, T>(pops, &open.wall, rho, i, f_out, si as u32) };
            rec.links.push(Relink {
                slot: si as u32,
                dir: i as u32,
                f_out,
            });
        }
        close_group(rec, &mut at, st, &open, &bounced, first);
    }
    rec.rows[y] = (start, rec.groups.len() as u32);
}

/// Writes the value that comes back along link i into its solid slot and returns it:
/// f*_ī(x) = `f_out` plus the moving-wall term at the node's density `rho`
/// ([`WallAt::bounced`]). The one place both [`stage_row`] and [`reuse_row`] form it, so
/// that they give the same bits.
///
/// # Safety
/// Slot `slot` is written by this link alone and no other task reads it meanwhile.
#[inline(always)]
unsafe fn bounce_link<L: Lattice, T: Real>(
    pops: Pops<'_, T>,
    wall: &WallAt,
    rho: f64,
    i: usize,
    f_out: f64,
    slot: u32,
) -> f64 {
    let v = wall.bounced::<L>(rho, i, f_out);
    // SAFETY: by the caller.
    unsafe { pops.write(slot as usize, T::from_f64(v)) };
    v
}

/// Σ_k f*_k(x) of a node whose population k is `column(k)`, in four interleaved partial
/// sums (k mod 4) added pairwise: a dependency chain of Q/4 + 2 additions instead of
/// Q − 1 before the node's links can use it.
#[inline(always)]
fn node_density<L: Lattice>(column: impl Fn(usize) -> f64) -> f64 {
    let mut s = [0.0f64; 4];
    for k in 0..L::Q {
        s[k % 4] += column(k);
    }
    (s[0] + s[1]) + (s[2] + s[3])
}

/// Records the open group, its links `first..` (the values that come back in
/// `bounced`), and hands it to the hook.
#[inline(always)]
fn close_group<L: Lattice, T: Real, H: LinkHook<L, T>>(
    rec: &mut LinkPlane,
    at: &mut HookAt<'_, L, T, H>,
    st: &Staging<'_>,
    open: &OpenGroup,
    bounced: &[f64; Q_MAX],
    first: usize,
) {
    let end = rec.links.len();
    rec.groups.push(NodeLinks {
        node: open.node.map(|c| c as u16),
        body: open.body,
        rho: open.rho,
        start: first as u32,
        end: end as u32,
    });
    hand_over(at, st, open, bounced, &rec.links[first..end]);
}

/// Hands the group `open` of `links` (the values that come back in `bounced`) to the
/// hook.
#[inline(always)]
fn hand_over<L: Lattice, T: Real, H: LinkHook<L, T>>(
    at: &mut HookAt<'_, L, T, H>,
    st: &Staging<'_>,
    open: &OpenGroup,
    bounced: &[f64; Q_MAX],
    links: &[Relink],
) {
    if H::ACTIVE {
        at.hook.group(
            at.scratch,
            at.plane,
            &LinkGroup {
                node: open.node,
                body: open.body,
                rho: open.rho,
                lever: open.wall.lever,
                wall_velocity: open.wall.velocity,
                omega: st.bodies[open.body as usize].omega,
                links,
                bounced: &bounced[..links.len()],
                gas: st.gas,
            },
        );
    }
}

/// Prefetches what the staging of row (y, z) reads first-hand: the row's densities
/// (written), its own populations (the pull of the pass reads the neighbours' rows, not
/// these) and, when it `decode`s them ([`stage_row`], not [`reuse_row`]), the row's link
/// masks and the owners of its links' source rows.
#[inline(always)]
fn prefetch_row<L: Lattice, T: Real>(
    grid: &Grid,
    pops: Pops<'_, T>,
    owner: &[u32],
    st: &Staging<'_>,
    y: usize,
    z: usize,
    decode: bool,
) {
    let n = grid.n();
    let base = grid.idx(0, y, z);
    if decode {
        prefetch_lines(st.links.as_ptr().wrapping_add(base), grid.nx);
    }
    prefetch_lines(st.near_rho.0.cast_const().wrapping_add(base), grid.nx);
    let rows = source_rows::<L>(grid, y, z);
    let heads = const { row_heads::<L>() };
    for i in 0..L::Q {
        prefetch_lines(pops.ptr().wrapping_add(i * n + base), grid.nx);
        // One owner row per (e_y, e_z): directions that differ only in e_x share it.
        if decode && heads & (1 << i) != 0 {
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
