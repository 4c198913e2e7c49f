//! Love–Weber average stress of a region (SPEC §4): σ_ij = −(1/V) Σ_p Σ_{c of p}
//! f_i^c (x_c − x_p)_j over the grains p centred in the region, f^c the force on p.
//! For a contact with both grains inside this is −f_i l_j with l the branch vector
//! (Love 1927; Christoffersen, Mehrabadi & Nemat-Nasser 1981, doi:10.1115/1.3157601).
//! Sign: **compression positive** (soil mechanics), Pa.
//!
//! [`plane_stress`] is the traction through one horizontal plane instead: the vertical
//! contact force of the branches that cross it, per area.

use crate::{Dem, Other};

/// Love–Weber stress of the slab z0 ≤ z ≤ z1 spanning the periodic cross-section, Pa.
pub fn slab_stress(dem: &Dem, z0: f64, z1: f64) -> [[f64; 3]; 3] {
    let x = &dem.particles().x;
    let inside = |i: usize| x[i][2] >= z0 && x[i][2] <= z1;
    let mut s = [[0.0; 3]; 3];
    let mut add = |f: [f64; 3], arm: [f64; 3]| {
        for a in 0..3 {
            for b in 0..3 {
                s[a][b] -= f[a] * arm[b];
            }
        }
    };
    for c in dem.contacts() {
        let n = c.normal;
        if inside(c.i) {
            add(
                c.force_on_i,
                [c.lever_i * n[0], c.lever_i * n[1], c.lever_i * n[2]],
            );
        }
        if let Other::Grain(j) = c.other {
            if inside(j) {
                // Force −f at arm −l_j n.
                add(
                    c.force_on_i,
                    [c.lever_j * n[0], c.lever_j * n[1], c.lever_j * n[2]],
                );
            }
        }
    }
    let v = dem.domain().area_xy() * (z1 - z0);
    for row in &mut s {
        for e in row.iter_mut() {
            *e /= v;
        }
    }
    s
}

/// The vertical contact force per area through the plane z (compression positive):
/// every contact whose branch — centre to centre, or centre to the wall's contact
/// point — crosses the plane.
pub fn plane_stress(dem: &Dem, z: f64) -> f64 {
    let x = &dem.particles().x;
    let mut f = 0.0;
    for c in dem.contacts() {
        let zi = x[c.i][2];
        let zj = match c.other {
            Other::Grain(j) => x[j][2],
            Other::Wall(_) => zi + c.lever_i * c.normal[2],
        };
        // The force on the upper end from the lower one, upward = compression.
        if zi > z && zj <= z {
            f += c.force_on_i[2];
        } else if zj > z && zi <= z {
            f -= c.force_on_i[2];
        }
    }
    f / dem.domain().area_xy()
}
