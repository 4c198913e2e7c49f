//! The bubbles' budget during shaking, `series/bubbles.csv` (runs with bubbles only).
//!
//! Per bubble depth, over a band of lattice layers around the bubbles placed there: the
//! gas volume (the nodes whose water is below the liquid/vapour midpoint, as the
//! saturation counts them), the band's share of the fluid's gas (bubble and dissolved),
//! the pressure inside the bubble (the equation of state over the nodes whose water is
//! within 3 % of the vapour, mirroring the probes' 97 % liquid bound), the bulk liquid's
//! pressure around it (the probes' bound), and their difference — the capillary pressure
//! (suction) p_g − p_l that holds the bubble's menisci.
//!
//! What it is for: a bubble acts as a spring in the pore fluid only if its gas follows the
//! liquid's pressure (Boyle: V ∝ 1/p_g at fixed mass, p_g − p_l fixed by the menisci).
//! Where the capillary pressure changes as much as the liquid's, the menisci, not the gas,
//! set the bubble's volume (docs/gas_component_plan.md, session 17). Pressures are
//! absolute lattice pressures in kPa (the pressure scale times the equation of state, as
//! the VTK `pressure`); only their changes and differences are physical.

use quicksand_lbm::boundary::FLUID;
use quicksand_lbm::Grid;

use super::setup::{Bubble, FluidState};
use crate::output::series::{probe_column, Column};

/// The file name under `series/`.
pub const FILE: &str = crate::output::series::BUBBLES_FILE;

/// A band of lattice layers [k0, k1) around the bubbles at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Prototype depth of the bubbles' centres below the deposit surface, m.
    pub depth_m: f64,
    pub k0: usize,
    pub k1: usize,
}

/// The bands of `bubbles`: bubbles whose centres lie within a node of each other in z
/// share one; each band reaches 1.5 radii above and below its centre, but not past the
/// midpoint to the next band, the floor layer or the deposit surface `surface_lu`.
/// `length_m_per_lu` converts lattice lengths to prototype metres (δx × N).
pub fn bands(bubbles: &[Bubble], surface_lu: f64, length_m_per_lu: f64) -> Vec<Band> {
    let mut groups: Vec<(f64, f64)> = Vec::new(); // (centre z, largest radius)
    let mut sorted: Vec<&Bubble> = bubbles.iter().collect();
    sorted.sort_by(|a, b| a.0[2].total_cmp(&b.0[2]));
    for (c, r) in sorted {
        match groups.last_mut() {
            Some(g) if (c[2] - g.0).abs() <= 1.0 => g.1 = g.1.max(*r),
            _ => groups.push((c[2], *r)),
        }
    }
    let k_surface = surface_lu.floor().max(1.0);
    (0..groups.len())
        .map(|i| {
            let (z, r) = groups[i];
            let mut lo = (z - 1.5 * r).max(1.0);
            let mut hi = (z + 1.5 * r).min(k_surface);
            if i > 0 {
                lo = lo.max(0.5 * (groups[i - 1].0 + z));
            }
            if i + 1 < groups.len() {
                hi = hi.min(0.5 * (groups[i + 1].0 + z));
            }
            Band {
                depth_m: (surface_lu - z) * length_m_per_lu,
                k0: lo.round() as usize,
                k1: (hi.round() as usize).max(lo.round() as usize),
            }
        })
        .collect()
}

/// The columns of `bubbles.csv` for `bands`, five per band.
pub fn columns(bands: &[Band]) -> Vec<Column> {
    bands
        .iter()
        .flat_map(|b| {
            [
                ("gas_volume", "m3"),
                ("gas_share", "-"),
                ("gas_kpa", "kPa"),
                ("liquid_kpa", "kPa"),
                ("capillary_kpa", "kPa"),
            ]
            .map(|(p, u)| Column::new(probe_column(p, b.depth_m), u))
        })
        .collect()
}

/// One band's reading, lattice units: gas nodes, the gas mass in the band, and the mean
/// pressure inside the gas and in the bulk liquid (NaN where the band has none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    pub gas_nodes: usize,
    pub gas_mass: f64,
    pub gas_pressure: f64,
    pub liquid_pressure: f64,
}

/// The fields a reading needs (lattice units).
pub struct FluidFields<'a, P: Fn(usize) -> f64> {
    pub grid: Grid,
    pub owner: &'a [u32],
    pub rho: &'a [f64],
    /// The gas component's density; `None` for vapour bubbles (no gas share).
    pub gas: Option<&'a [f64]>,
    pub pressure_at: P,
}

/// Reads `band` of `f`: gas nodes below the liquid/vapour midpoint, the interior within
/// 3 % of the vapour, the bulk liquid above the probes' 97 % bound.
pub fn read<P: Fn(usize) -> f64>(band: Band, f: &FluidFields<'_, P>, fs: &FluidState) -> Reading {
    let mid = 0.5 * (fs.rho_liquid + fs.rho_vapor);
    let inside = fs.rho_vapor + 0.03 * (fs.rho_top - fs.rho_vapor);
    let liquid = fs.piezometer_threshold();
    let (mut nodes, mut mass) = (0usize, 0.0);
    let (mut pg, mut ng, mut pl, mut nl) = (0.0, 0usize, 0.0, 0usize);
    let layer = f.grid.nx * f.grid.ny;
    for k in band.k0..band.k1.min(f.grid.nz) {
        let b = f.grid.idx(0, 0, k);
        for id in b..b + layer {
            if f.owner[id] != FLUID {
                continue;
            }
            let w = f.rho[id];
            mass += f.gas.map_or(0.0, |g| g[id]);
            if w < mid {
                nodes += 1;
            }
            if w < inside {
                pg += (f.pressure_at)(id);
                ng += 1;
            } else if w > liquid {
                pl += (f.pressure_at)(id);
                nl += 1;
            }
        }
    }
    let mean = |s: f64, n: usize| if n > 0 { s / n as f64 } else { f64::NAN };
    Reading {
        gas_nodes: nodes,
        gas_mass: mass,
        gas_pressure: mean(pg, ng),
        liquid_pressure: mean(pl, nl),
    }
}

/// The gas mass over all fluid nodes of `f`, from the same density field the bands sum (0
/// without gas), so the bands' shares are parts of this whole.
pub fn total_gas<P: Fn(usize) -> f64>(f: &FluidFields<'_, P>) -> f64 {
    f.gas.map_or(0.0, |g| {
        g.iter()
            .zip(f.owner)
            .filter(|&(_, &o)| o == FLUID)
            .map(|(x, _)| x)
            .sum()
    })
}

/// A row of `bubbles.csv` from the bands' readings: prototype volume (m³) from
/// `volume_m3_per_node`, the share of `total_gas_mass` (NaN without gas), pressures in
/// kPa from `pa_per_lu`.
pub fn row(
    readings: &[Reading],
    total_gas_mass: f64,
    volume_m3_per_node: f64,
    pa_per_lu: f64,
) -> Vec<f64> {
    readings
        .iter()
        .flat_map(|r| {
            let kpa = |p: f64| p * pa_per_lu / 1e3;
            [
                r.gas_nodes as f64 * volume_m3_per_node,
                if total_gas_mass > 0.0 {
                    r.gas_mass / total_gas_mass
                } else {
                    f64::NAN
                },
                kpa(r.gas_pressure),
                kpa(r.liquid_pressure),
                kpa(r.gas_pressure - r.liquid_pressure),
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fs() -> FluidState {
        FluidState {
            rho_liquid: 2.0,
            rho_vapor: 0.1,
            surface_tension_lu: 0.1,
            rho_top: 2.1,
            rho_wall: 0.0,
        }
    }

    #[test]
    fn bands_split_between_depths_and_stop_at_the_surface() {
        // Two bubbles at z 20 (one of them a node off: the same depth), one at z 50.
        let b = [
            ([5.0, 5.0, 20.0], 6.0),
            ([9.0, 9.0, 20.5], 8.0),
            ([5.0, 5.0, 50.0], 6.0),
        ];
        let bands = bands(&b, 55.0, 0.025);
        assert_eq!(bands.len(), 2);
        // Lower band: 1.5 × 8 below z 20 → 8; above, 1.5 × 8 → 32 (the midpoint is 35).
        assert_eq!((bands[0].k0, bands[0].k1), (8, 32));
        // Upper band: from 41 (1.5 × 6 below 50; the midpoint 35 is lower) to the surface 55.
        assert_eq!((bands[1].k0, bands[1].k1), (41, 55));
        assert!((bands[1].depth_m - 5.0 * 0.025).abs() < 1e-12);
        assert_eq!(columns(&bands).len(), 10);
    }

    #[test]
    fn a_reading_separates_gas_interior_interface_and_liquid() {
        // One layer of 4 nodes: gas interior, interface (below the midpoint but not
        // interior), interface liquid (above the midpoint, below 97 %), bulk liquid.
        let grid = Grid::new(2, 2, 3);
        let owner = vec![FLUID; grid.n()];
        let mut rho = vec![2.1; grid.n()];
        let mut gas = vec![0.0; grid.n()];
        let l = grid.idx(0, 0, 1);
        rho[l..l + 4].copy_from_slice(&[0.12, 0.9, 1.5, 2.1]);
        gas[l..l + 4].copy_from_slice(&[0.2, 0.1, 0.01, 0.001]);
        let p: Vec<f64> = (0..grid.n()).map(|i| 1.0 + i as f64).collect();
        let f = FluidFields {
            grid,
            owner: &owner,
            rho: &rho,
            gas: Some(&gas),
            pressure_at: |id: usize| p[id],
        };
        let r = read(
            Band {
                depth_m: 1.0,
                k0: 1,
                k1: 2,
            },
            &f,
            &fs(),
        );
        assert_eq!(r.gas_nodes, 2);
        assert!((r.gas_mass - 0.311).abs() < 1e-12);
        assert_eq!(r.gas_pressure, p[l]);
        assert_eq!(r.liquid_pressure, p[l + 3]);
        let row = row(&[r], 0.622, 0.5, 1e3);
        let want = [1.0, 0.5, p[l], p[l + 3], p[l] - p[l + 3]];
        assert!(
            row.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
            "{row:?}"
        );
    }
}
