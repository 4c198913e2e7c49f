//! Covered and uncovered nodes (SPEC §2.5, §9), lattice units.
//!
//! A fluid node that a grain covers is removed; its momentum Σ f_i e_i goes to the grain
//! (and its angular momentum about the centre), its mass leaves the fluid. A node a grain
//! uncovers is refilled with f^eq(ρ̄, u_b), ρ̄ the mean density of its fluid neighbours —
//! the local phase, so a node next to a vapour bubble gets vapour density — and u_b the
//! grain's surface velocity there; the momentum ρ̄ u_b it receives is taken from the grain
//! (Aidun, Lu & Ding 1998, J. Fluid Mech. 373, 287). The mass changes are tracked by the
//! coupling as fluid mass drift. With a gas component both are handled alike: a covered
//! node's gas momentum goes to the grain too, a refilled node gets the gas at its
//! neighbours' mean ρ_g (the local composition) as well; the ledger counts the water.

use quicksand_lbm::boundary::{BodyMotion, FLUID};
use quicksand_lbm::equilibrium::feq;
use quicksand_lbm::lattice::Q_MAX;
use quicksand_lbm::{Fluid, Lattice, Real};

use crate::momentum_exchange::{cross, lever};

/// Momentum (of both components, with gas) and water mass of the populations at `node`.
pub fn node_momentum<L: Lattice, T: Real>(fluid: &Fluid<L, T>, node: usize) -> ([f64; 3], f64) {
    let mut p = [0.0; 3];
    let mut m = 0.0;
    for i in 0..L::Q {
        let v = fluid.population(i, node);
        m += v;
        for c in 0..3 {
            p[c] += L::E[i][c] as f64 * v;
        }
    }
    if fluid.has_gas() {
        for i in 0..L::Q {
            let v = fluid.gas_population(i, node);
            for c in 0..3 {
                p[c] += L::E[i][c] as f64 * v;
            }
        }
    }
    (p, m)
}

/// Impulse and angular impulse a grain receives from one covered node.
pub fn cover<L: Lattice, T: Real>(
    fluid: &Fluid<L, T>,
    node: usize,
    body: &BodyMotion,
) -> ([f64; 3], [f64; 3], f64) {
    let g = fluid.grid();
    let (p, m) = node_momentum(fluid, node);
    let c = g.coords(node);
    let r = lever(
        [c[0] as f64, c[1] as f64, c[2] as f64],
        body.center,
        [g.nx as f64, g.ny as f64, g.nz as f64],
    );
    (p, cross(r, p), m)
}

/// Mean densities (water, gas; the gas 0 without one) of the fluid neighbours of `node`
/// that are not in `fresh` (sorted).
pub fn neighbour_density<L: Lattice, T: Real>(
    fluid: &Fluid<L, T>,
    node: usize,
    fresh: &[usize],
) -> Option<[f64; 2]> {
    let g = fluid.grid();
    let [x, y, z] = g.coords(node);
    let mut sum = [0.0; 2];
    let mut count = 0usize;
    for i in 1..L::Q {
        let nb = g.neighbor(x, y, z, L::E[i]);
        if fluid.owner()[nb] != FLUID || fresh.binary_search(&nb).is_ok() {
            continue;
        }
        sum[0] += (0..L::Q).map(|k| fluid.population(k, nb)).sum::<f64>();
        if fluid.has_gas() {
            sum[1] += (0..L::Q).map(|k| fluid.gas_population(k, nb)).sum::<f64>();
        }
        count += 1;
    }
    (count > 0).then(|| sum.map(|s| s / count as f64))
}

/// Refills `node` with f^eq(ρ̄, u_b) (`rho`: water, gas); returns the impulse and angular
/// impulse the grain receives (minus what the node got) and the water mass added.
pub fn refill<L: Lattice, T: Real>(
    fluid: &mut Fluid<L, T>,
    node: usize,
    rho: [f64; 2],
    body: &BodyMotion,
) -> ([f64; 3], [f64; 3], f64) {
    let g = fluid.grid();
    let dims = [g.nx as f64, g.ny as f64, g.nz as f64];
    let c = g.coords(node);
    let pos = [c[0] as f64, c[1] as f64, c[2] as f64];
    let ub = body.velocity_at(pos, dims);
    let mut fe = [0.0; Q_MAX];
    feq::<L>(rho[0], ub, &mut fe);
    for i in 0..L::Q {
        fluid.set_population(i, node, fe[i]);
    }
    if fluid.has_gas() {
        feq::<L>(rho[1], ub, &mut fe);
        for i in 0..L::Q {
            fluid.set_gas_population(i, node, fe[i]);
        }
    }
    // Momentum actually stored (f32 storage rounds).
    let (p, m) = node_momentum(fluid, node);
    let minus = p.map(|v| -v);
    (minus, cross(lever(pos, body.center, dims), minus), m)
}
