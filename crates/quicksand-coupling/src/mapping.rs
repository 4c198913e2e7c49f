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
    /// Per grain, from its last full visit when every node inside was its own: the
    /// centre then and the distance from the sphere to the nearest node of its box
    /// ([`surface_margin`]). Until the grain has moved that far no node can change
    /// sides, and no other grain can free a node inside it, so its visit is skipped.
    settled: Vec<Option<([f64; 3], f64)>>,
}

/// The smallest distance | |x − c| − R | from the surface of grain `g` to a node of its
/// bounding box (nodes outside the box are at least 1 from the sphere), at most ½.
pub fn surface_margin(g: &GrainLu) -> f64 {
    let b = NodeBox::of_sphere(g);
    let mut m = 0.5f64;
    for k in b.lo[2]..=b.hi[2] {
        let dz = k as f64 - g.center[2];
        for j in b.lo[1]..=b.hi[1] {
            let dy = j as f64 - g.center[1];
            for i in b.lo[0]..=b.hi[0] {
                let dx = i as f64 - g.center[0];
                m = m.min(((dx * dx + dy * dy + dz * dz).sqrt() - g.radius).abs());
            }
        }
    }
    m
}

/// Whether `g` can skip its visit: it has moved less than its margin since a full
/// visit that left it every node inside (`settled`). The margin is shortened by 1e-9
/// lattice units for the round-off of the squared-distance test ([`inside`]).
fn unchanged(settled: &Option<([f64; 3], f64)>, g: &GrainLu) -> bool {
    settled.is_some_and(|(c0, m)| {
        let d2: f64 = (0..3).map(|a| (g.center[a] - c0[a]).powi(2)).sum();
        d2.sqrt() < m - 1e-9
    })
}

impl OwnershipMap {
    /// A map for `grains` grains owning bodies `first_body..first_body + grains`.
    pub fn new(first_body: u32, grains: usize) -> Self {
        Self {
            first_body,
            owned: vec![Vec::new(); grains],
            released: Vec::new(),
            taken: Vec::new(),
            settled: vec![None; grains],
        }
    }

    /// Replaces the owned node lists (a restored checkpoint); every grain is visited in
    /// full at the next update.
    pub(crate) fn set_owned(&mut self, owned: Vec<Vec<usize>>) {
        self.settled = vec![None; owned.len()];
        self.owned = owned;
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

    /// Records grain `p`'s visit: settled when it owns every one of the `inside` nodes
    /// inside it (none held by another body).
    fn settle(&mut self, p: usize, grains: &[GrainLu], inside: usize, margin: f64) {
        self.settled[p] = (self.owned[p].len() == inside).then_some((grains[p].center, margin));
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
        assert_eq!(self.settled.len(), grains.len());
        let skip: Vec<bool> = self
            .settled
            .iter()
            .zip(grains)
            .map(|(s, g)| unchanged(s, g))
            .collect();
        let released: Vec<Vec<usize>> = {
            let owner = fluid.owner();
            self.owned
                .par_iter()
                .zip(grains)
                .enumerate()
                .map(|(p, (owned, g))| {
                    let mut out = Vec::new();
                    if skip[p] {
                        return out;
                    }
                    let r2 = g.radius * g.radius;
                    let b = NodeBox::of_sphere(g);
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
        // Each visited grain's nodes inside, in visiting order: those it owns and the free
        // ones (their positions in `free`; nodes of other grains are skipped), with the
        // number of nodes inside and the grain's surface margin.
        let free: Vec<(Vec<usize>, usize, f64)> = {
            let owner = fluid.owner();
            self.owned
                .par_iter_mut()
                .zip(grains)
                .enumerate()
                .map(|(p, (owned, g))| {
                    let mut free = Vec::new();
                    if skip[p] {
                        return (free, 0, 0.0);
                    }
                    owned.clear();
                    let mut inside = 0;
                    for_each_inside(&grid, g, |id, _| {
                        inside += 1;
                        let o = owner[id];
                        if o == body(p) {
                            owned.push(id);
                        } else if o == FLUID {
                            free.push(owned.len());
                            owned.push(id);
                        }
                    });
                    (free, inside, surface_margin(g))
                })
                .collect()
        };
        // Claims in grain order: a free node already claimed by an earlier grain is
        // dropped from this grain's list.
        let mut changes = MapChanges::default();
        let mut claims = Vec::new();
        for (p, (free, inside, margin)) in free.iter().enumerate() {
            if skip[p] {
                continue;
            }
            if free.is_empty() {
                self.settle(p, grains, *inside, *margin);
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
            self.settle(p, grains, *inside, *margin);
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

#[cfg(test)]
mod tests {
    use super::*;
    use quicksand_lbm::{Collision, FluidParams, Forcing, D3Q15};

    fn fluid(n: usize) -> Fluid<D3Q15, f64> {
        Fluid::new(
            Grid::new(n, n, n),
            FluidParams {
                collision: Collision::Bgk { tau: 0.8 },
                forcing: Forcing::Guo,
                shan_chen: None,
                accel: [0.0; 3],
                top_density: None,
            },
        )
        .unwrap()
    }

    /// Skipping the grains that cannot have changed gives the full visit's map exactly:
    /// owners, each grain's node list (order included) and the covered/uncovered nodes,
    /// step by step, for a grain at rest that another one overlaps and slowly leaves (the
    /// resting one is contested: it must take the nodes the other lets go), one that
    /// crosses the periodic seam, one that stops for a while and one that moves fast. The full
    /// visit is forced on the second map by forgetting its settled grains every step.
    #[test]
    fn skipping_settled_grains_changes_nothing() {
        let n = 22;
        let (mut fa, mut fb) = (fluid(n), fluid(n));
        let mut grains: Vec<GrainLu> = [
            ([5.3, 5.1, 5.7], 3.1),
            ([10.9, 5.4, 5.2], 3.0), // 5.6 from the first, at rest: overlap lens
            ([16.2, 12.3, 11.1], 2.7),
            ([20.6, 15.2, 4.4], 3.3), // crosses the x seam
            ([8.2, 15.7, 16.3], 2.9),
            ([13.1, 9.0, 17.9], 3.2),
        ]
        .iter()
        .map(|&(center, radius)| GrainLu {
            center,
            radius,
            velocity: [0.0; 3],
            omega: [0.0; 3],
        })
        .collect();
        let first = fa.bodies().len() as u32;
        for g in &grains {
            fa.add_body(g.motion());
            fb.add_body(g.motion());
        }
        let (mut ma, mut mb) = (
            OwnershipMap::new(first, grains.len()),
            OwnershipMap::new(first, grains.len()),
        );
        let mut seed = 12345u64;
        let mut rand = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let mut skipped = 0;
        for step in 0..300 {
            skipped += ma
                .settled
                .iter()
                .zip(&grains)
                .filter(|(s, g)| unchanged(s, g))
                .count();
            let ca = ma.update(&mut fa, &grains);
            mb.set_owned(mb.owned.clone());
            let cb = mb.update(&mut fb, &grains);
            assert_eq!(ca, cb, "changes at step {step}");
            assert_eq!(ma.owned, mb.owned, "node lists at step {step}");
            assert_eq!(fa.owner(), fb.owner(), "owners at step {step}");
            for (p, g) in grains.iter_mut().enumerate() {
                let speed = match p {
                    1 => 0.0,
                    3 => 0.05,
                    4 if (100..200).contains(&step) => 0.0,
                    5 => 0.3,
                    _ => 0.02,
                };
                for c in 0..3 {
                    g.center[c] += speed * rand();
                }
                if p == 3 {
                    g.center[0] += 0.04;
                }
            }
            // The first grain leaves the second, at rest, slowly: the second must take
            // the nodes of their lens as the first lets them go.
            grains[0].center[0] -= 0.004;
        }
        // The path under test ran: most visits of the slow grains were skipped.
        assert!(skipped > 300, "only {skipped} visits skipped");
    }
}
