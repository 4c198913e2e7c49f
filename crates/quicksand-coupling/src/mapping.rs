//! Node-ownership map of the grains (SPEC §2.5): a node is solid when its centre lies
//! strictly inside a sphere, and stores the owning body id. Re-mapped every LBM step by
//! visiting only each grain's bounding box, in unwrapped lattice coordinates wrapped
//! periodically, so a grain straddling a periodic seam owns nodes on both sides.
//!
//! A node inside two overlapping grains keeps its current owner; static walls (body 0)
//! are never claimed. A node a grain leaves goes to another grain that now covers it, or
//! else becomes fluid ("uncovered", refilled by [`crate::refill`]); a fluid node a grain
//! enters is "covered" (its momentum goes to the grain). The visiting order is fixed
//! (grain index, then z, y, x), so the map does not depend on the thread count.

use rayon::prelude::*;

use quicksand_lbm::boundary::FLUID;
use quicksand_lbm::{Fluid, Grid, Lattice, Real};

use crate::coupling::GrainLu;
use crate::error::CouplingError;

/// Inclusive bounding box in unwrapped lattice coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NodeBox {
    pub lo: [i64; 3],
    pub hi: [i64; 3],
}

impl NodeBox {
    /// The nodes that can lie inside a sphere.
    pub fn of_sphere(g: &GrainLu) -> Self {
        Self {
            lo: [0, 1, 2].map(|c| (g.center[c] - g.radius).floor() as i64),
            hi: [0, 1, 2].map(|c| (g.center[c] + g.radius).ceil() as i64),
        }
    }
}

/// Whether offset `d` from a centre lies strictly inside radius² `r2` (one formula
/// everywhere, so every pass agrees on the same nodes).
#[inline(always)]
pub fn inside(d: [f64; 3], r2: f64) -> bool {
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r2
}

#[inline(always)]
fn wrap(c: i64, n: usize) -> usize {
    c.rem_euclid(n as i64) as usize
}

/// Calls `visit(node, offset)` for every node whose centre is inside grain `g`, in the
/// fixed order z, y, x; `offset` is node − centre, unwrapped.
pub fn for_each_inside(grid: &Grid, g: &GrainLu, mut visit: impl FnMut(usize, [f64; 3])) {
    let b = NodeBox::of_sphere(g);
    let r2 = g.radius * g.radius;
    for k in b.lo[2]..=b.hi[2] {
        let dz = k as f64 - g.center[2];
        let z = wrap(k, grid.nz);
        for j in b.lo[1]..=b.hi[1] {
            let dy = j as f64 - g.center[1];
            if dy * dy + dz * dz >= r2 {
                continue;
            }
            let y = wrap(j, grid.ny);
            for i in b.lo[0]..=b.hi[0] {
                let d = [i as f64 - g.center[0], dy, dz];
                if inside(d, r2) {
                    visit(grid.idx(wrap(i, grid.nx), y, z), d);
                }
            }
        }
    }
}

/// What one re-mapping changed: (node, grain index) pairs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapChanges {
    /// Fluid nodes now inside a grain.
    pub covered: Vec<(usize, usize)>,
    /// Nodes left by a grain and by every other grain: now fluid, to be refilled.
    pub uncovered: Vec<(usize, usize)>,
}

/// The ownership map's bookkeeping (the owner array itself lives in the fluid).
#[derive(Debug, Clone)]
pub struct OwnershipMap {
    pub(crate) first_body: u32,
    /// The nodes each grain owns, in the visiting order of [`for_each_inside`].
    pub(crate) owned: Vec<Vec<usize>>,
    released: Vec<(usize, usize)>,
    taken: Vec<bool>,
}

impl OwnershipMap {
    /// A map for `grains` grains owning bodies `first_body..first_body + grains`.
    pub fn new(first_body: u32, grains: usize) -> Self {
        Self {
            first_body,
            owned: vec![Vec::new(); grains],
            released: Vec::new(),
            taken: Vec::new(),
        }
    }

    /// Body id of grain `p`.
    #[inline]
    pub fn body(&self, p: usize) -> u32 {
        self.first_body + p as u32
    }

    /// The nodes grain `p` owns (after the last update), in z, y, x visiting order.
    #[inline]
    pub fn owned(&self, p: usize) -> &[usize] {
        &self.owned[p]
    }

    /// Checks that no grain is wider than the box (a node would be visited twice).
    pub fn check_fits(grid: &Grid, grains: &[GrainLu]) -> Result<(), CouplingError> {
        for g in grains {
            let b = NodeBox::of_sphere(g);
            let dims = [grid.nx, grid.ny, grid.nz];
            for c in 0..3 {
                if (b.hi[c] - b.lo[c] + 1) as usize > dims[c] {
                    return Err(CouplingError::invalid(
                        "grain diameter (nodes)",
                        2.0 * g.radius,
                        "smaller than the box in every direction",
                    ));
                }
            }
            if !(g.radius.is_finite() && g.radius > 0.0) || g.center.iter().any(|c| !c.is_finite())
            {
                return Err(CouplingError::invalid(
                    "grain radius/centre (lattice)",
                    format!("{:?} r={}", g.center, g.radius),
                    "finite, radius > 0",
                ));
            }
        }
        Ok(())
    }

    /// Re-maps every grain at its new position; returns the covered and uncovered nodes.
    ///
    /// The same result as visiting the grains one after another (release what a grain no
    /// longer covers; then, grain by grain in order, keep its nodes inside and claim the
    /// free ones, a node two grains cover going to the first): the per-grain scans run in
    /// parallel on the owners as they stand after the releases, and only the claims of
    /// free nodes are settled in grain order.
    pub fn update<L: Lattice, T: Real>(
        &mut self,
        fluid: &mut Fluid<L, T>,
        grains: &[GrainLu],
    ) -> MapChanges {
        let grid = fluid.grid();
        let first_body = self.first_body;
        let body = |p: usize| first_body + p as u32;
        // Release the nodes each grain no longer covers (it owns exactly the nodes of its
        // list: only the mapping gives nodes to grains, and only fluid nodes). A node is
        // kept exactly when `for_each_inside` at the new position visits it: its image in
        // the new bounding box, with the same offset formula.
        let dims = [grid.nx as i64, grid.ny as i64, grid.nz as i64];
        let released: Vec<Vec<usize>> = {
            let owner = fluid.owner();
            self.owned
                .par_iter()
                .zip(grains)
                .enumerate()
                .map(|(p, (owned, g))| {
                    let r2 = g.radius * g.radius;
                    let b = NodeBox::of_sphere(g);
                    let mut out = Vec::new();
                    for &id in owned {
                        debug_assert_eq!(owner[id], body(p));
                        let c = grid.coords(id);
                        let mut d = [0.0; 3];
                        let mut in_box = true;
                        for a in 0..3 {
                            let u = b.lo[a] + (c[a] as i64 - b.lo[a]).rem_euclid(dims[a]);
                            in_box &= u <= b.hi[a];
                            d[a] = u as f64 - g.center[a];
                        }
                        if !(in_box && inside(d, r2)) {
                            out.push(id);
                        }
                    }
                    out
                })
                .collect()
        };
        self.released.clear();
        for (p, ids) in released.iter().enumerate() {
            for &id in ids {
                fluid.set_fluid(id);
                self.released.push((id, p));
            }
        }
        self.released.sort_unstable();
        self.taken.clear();
        self.taken.resize(self.released.len(), false);
        // Each grain's nodes inside, in visiting order: those it owns and the free ones
        // (their positions in `free`); nodes of other grains are skipped.
        let free: Vec<Vec<usize>> = {
            let owner = fluid.owner();
            self.owned
                .par_iter_mut()
                .zip(grains)
                .enumerate()
                .map(|(p, (owned, g))| {
                    owned.clear();
                    let mut free = Vec::new();
                    for_each_inside(&grid, g, |id, _| {
                        let o = owner[id];
                        if o == body(p) {
                            owned.push(id);
                        } else if o == FLUID {
                            free.push(owned.len());
                            owned.push(id);
                        }
                    });
                    free
                })
                .collect()
        };
        // Claims in grain order: a free node already claimed by an earlier grain is
        // dropped from this grain's list.
        let mut changes = MapChanges::default();
        let mut claims = Vec::new();
        for (p, free) in free.iter().enumerate() {
            if free.is_empty() {
                continue;
            }
            claims.clear();
            let owned = &mut self.owned[p];
            let mut lost = false;
            for &k in free {
                let id = owned[k];
                if fluid.owner()[id] != FLUID {
                    owned[k] = usize::MAX;
                    lost = true;
                    continue;
                }
                match self.released.binary_search_by(|&(n, _)| n.cmp(&id)) {
                    Ok(k) => self.taken[k] = true,
                    Err(_) => changes.covered.push((id, p)),
                }
                claims.push(id);
            }
            if lost {
                owned.retain(|&id| id != usize::MAX);
            }
            for &id in &claims {
                fluid.set_solid(id, body(p));
            }
        }
        changes.uncovered = self
            .released
            .iter()
            .zip(&self.taken)
            .filter(|(_, &t)| !t)
            .map(|(&r, _)| r)
            .collect();
        changes
    }
}
