//! Invariant: the vectorised chunk path handles nodes next to solids exactly like the
//! per-node path — a Poiseuille channel whose walls cut through every chunk (walls normal
//! to y, long rows in x) is exact to round-off with TRT Λ = 3/16; and a solid node's
//! populations are not state: garbage (NaN) written into every solid slot before the run
//! changes no fluid node's result (the bounce-back staging fills the slots the fluid
//! pulls; the kernels neither store nor read the rest).

use quicksand_lbm::lattice::CS2;
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, D3Q15, D3Q19};

/// The worst velocity error of the channel and the velocities of every node.
fn channel<L: quicksand_lbm::Lattice>(garbage: bool) -> (f64, Vec<[f64; 3]>) {
    let (nx, ny, nz) = (40, 10, 3);
    let grid = Grid::new(nx, ny, nz);
    let tau = 0.9;
    let nu = CS2 * (tau - 0.5);
    let h = (ny - 2) as f64;
    let g = 8.0 * nu * 0.01 / (h * h);
    let params = FluidParams {
        collision: Collision::Trt {
            tau,
            magic: 3.0 / 16.0,
        },
        forcing: Forcing::Guo,
        accel: [g, 0.0, 0.0],
        ..FluidParams::bgk(tau)
    };
    let mut fl = Fluid::<L, f64>::new(grid, params).unwrap();
    for z in 0..nz {
        for x in 0..nx {
            fl.set_solid(grid.idx(x, 0, z), 0);
            fl.set_solid(grid.idx(x, ny - 1, z), 0);
        }
    }
    if garbage {
        for z in 0..nz {
            for x in 0..nx {
                for y in [0, ny - 1] {
                    for i in 0..L::Q {
                        fl.set_population(i, grid.idx(x, y, z), f64::NAN);
                    }
                }
            }
        }
    }
    for _ in 0..4000 {
        fl.step();
    }
    fl.step_with_moments();
    let mut worst = 0.0f64;
    for y in 1..ny - 1 {
        for x in [0, 1, 17, 38, 39] {
            let u = fl.velocity()[grid.idx(x, y, 1)][0];
            let exact = g / (2.0 * nu) * (y as f64 - 0.5) * (ny as f64 - 1.5 - y as f64);
            worst = worst.max((u - exact).abs() / 0.01);
        }
    }
    let fluid_u = (0..grid.n())
        .filter(|&id| fl.owner()[id] == quicksand_lbm::boundary::FLUID)
        .map(|id| fl.velocity()[id])
        .collect();
    (worst, fluid_u)
}

#[test]
fn walls_through_chunks_are_exact() {
    // 1e-10 of the peak velocity: the TRT steady state is exact; 4000 steps converge
    // the 8-node channel (diffusive time H²/ν ≈ 480) to round-off.
    let (a, b) = (channel::<D3Q15>(false).0, channel::<D3Q19>(false).0);
    assert!(a < 1e-10 && b < 1e-10, "{a} {b}");
}

#[test]
fn solid_populations_do_not_reach_the_fluid() {
    for (clean, dirty) in [
        (channel::<D3Q15>(false), channel::<D3Q15>(true)),
        (channel::<D3Q19>(false), channel::<D3Q19>(true)),
    ] {
        let same = clean.1.len() == dirty.1.len()
            && clean
                .1
                .iter()
                .zip(&dirty.1)
                .all(|(a, b)| a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits()));
        assert!(same, "NaN in solid slots changed the fluid");
    }
}
