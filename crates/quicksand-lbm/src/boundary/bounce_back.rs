//! Halfway bounce-back (Ladd 1994, J. Fluid Mech. 271, 285, doi:10.1017/S0022112094001771;
//! Ziegler 1993): a population that would stream from a solid node into fluid node x is
//! replaced by the one that left x towards that solid in the previous step,
//! f_i(x, t+1) = f*_ī(x, t) (+ the moving-wall term of [`super::moving_wall`]). The wall
//! lies halfway along the link.
//!
//! In the pull scheme used here, "source node x − e_i is solid" triggers the rule.

use super::moving_wall::ladd_term;
use super::BodyMotion;
use crate::grid::Grid;
use crate::lattice::{Lattice, Q_MAX};
use crate::real::Real;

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

/// Pulls the post-streaming populations of fluid node (x, y, z) from `src` (post-collision
/// populations, SoA), applying bounce-back on its `links` (bit i: source x − e_i solid).
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gather_node<L: Lattice, T: Real>(
    grid: &Grid,
    src: &[T],
    owner: &[u32],
    bodies: &[BodyMotion],
    links: u32,
    x: usize,
    y: usize,
    z: usize,
    f: &mut [f64; Q_MAX],
) {
    let rows = source_rows::<L>(grid, y, z);
    gather_in_row::<L, T>(grid, src, owner, bodies, &rows, links, x, y, z, f);
}

/// [`gather_node`] with the source rows of (y, z) precomputed by [`source_rows`].
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn gather_in_row<L: Lattice, T: Real>(
    grid: &Grid,
    src: &[T],
    owner: &[u32],
    bodies: &[BodyMotion],
    rows: &[usize; Q_MAX],
    links: u32,
    x: usize,
    y: usize,
    z: usize,
    f: &mut [f64; Q_MAX],
) {
    let n = grid.n();
    let interior = x > 0 && x + 1 < grid.nx;
    let mut rho_here: Option<f64> = None;
    for i in 0..L::Q {
        let e = L::E[i];
        let xs = if interior {
            (x as isize - e[0] as isize) as usize
        } else {
            Grid::wrap(x, -e[0], grid.nx)
        };
        let si = rows[i] + xs;
        if links & (1 << i) == 0 {
            f[i] = src[si].to_f64();
        } else {
            let body = &bodies[owner[si - i * n] as usize];
            f[i] = bounced::<L, T>(grid, src, body, [x, y, z], i, &mut rho_here);
        }
    }
}

/// The population that halfway bounce-back returns into fluid node `at` along direction
/// i, whose source node belongs to `body`: f*_ī(x) plus the moving-wall term at the link
/// midpoint. `rho_here` caches the node's density Σ f*(x) for that term.
#[inline]
pub(crate) fn bounced<L: Lattice, T: Real>(
    grid: &Grid,
    src: &[T],
    body: &BodyMotion,
    at: [usize; 3],
    i: usize,
    rho_here: &mut Option<f64>,
) -> f64 {
    let n = grid.n();
    let id = grid.idx(at[0], at[1], at[2]);
    let e = L::E[i];
    let o = L::OPP[i];
    let moving = body.velocity != [0.0; 3] || body.omega != [0.0; 3];
    let mut v = src[o * n + id].to_f64();
    if moving {
        let rho =
            *rho_here.get_or_insert_with(|| (0..L::Q).map(|k| src[k * n + id].to_f64()).sum());
        let p = [0, 1, 2].map(|c| at[c] as f64 - 0.5 * e[c] as f64);
        let ub = body.velocity_at(p, [grid.nx as f64, grid.ny as f64, grid.nz as f64]);
        v += ladd_term::<L>(i, rho, ub);
    }
    v
}
