//! Invariant: the vector kernels (AVX-512 or AVX2, whichever the CPU has) and the
//! portable kernels give the same populations, bit for bit (every non-zero value; see
//! `collision/vector.rs`), over whole steps of a Shan–Chen fluid with a moving solid body, a second body across the
//! periodic x boundary (solid row ends), a body force and rows whose lengths put the
//! head and tail chunks at every offset (and, with n a multiple of 8, the f64 pull's
//! streaming stores) — so the vector path can be trusted wherever the
//! portable one was verified. Where the CPU has neither, both runs take the portable
//! path and the test checks only determinism.

use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, Lattice, Real, ShanChen};
use quicksand_lbm::{D3Q15, D3Q19};

fn run<L: Lattice, T: Real>(nx: usize, forcing: Forcing, vector: bool) -> (Vec<T>, Vec<f64>) {
    quicksand_lbm::set_vector_kernels(vector);
    let grid = Grid::new(nx, 11, 9);
    let params = FluidParams {
        collision: Collision::Trt {
            tau: 0.8,
            magic: 3.0 / 16.0,
        },
        forcing,
        shan_chen: Some(ShanChen {
            g: -5.2,
            potential: Potential::exponential(),
            rho_wall: 1.5,
            gas: None,
        }),
        accel: [1e-5, 0.0, -2e-5],
        top_density: None,
    };
    let mut fl = Fluid::<L, T>::new(grid, params).unwrap();
    // A vapour bubble in liquid, and a moving, spinning solid sphere.
    let c = [nx as f64 / 2.0, 5.0, 4.0];
    fl.init_with(|x, y, z| {
        let r2 = (x as f64 - 3.0).powi(2) + (y as f64 - 5.0).powi(2) + (z as f64 - 4.0).powi(2);
        (if r2 < 6.0 { 0.2 } else { 2.0 }, [0.01, 0.0, 0.0])
    });
    let b = fl.add_body(BodyMotion {
        center: c,
        velocity: [0.003, -0.001, 0.002],
        omega: [0.0, 0.001, 0.0005],
    });
    // A second, translating body across the periodic x boundary: the rows' end nodes
    // x = 0 and x = nx − 1 (gathered into one chunk by the vector path) are solid in some
    // rows, next to a solid in others.
    let wrap = fl.add_body(BodyMotion {
        center: [0.0, 3.0, 6.0],
        velocity: [-0.002, 0.001, 0.0],
        omega: [0.0; 3],
    });
    for z in 0..grid.nz {
        for y in 0..grid.ny {
            for x in 0..nx {
                let d2 = (x as f64 - c[0]).powi(2)
                    + (y as f64 - c[1]).powi(2)
                    + (z as f64 - c[2]).powi(2);
                let dx = x.min(nx - x) as f64;
                let w2 = dx.powi(2) + (y as f64 - 3.0).powi(2) + (z as f64 - 6.0).powi(2);
                if d2 < 7.0 {
                    fl.set_solid(grid.idx(x, y, z), b);
                } else if w2 < 2.5 {
                    fl.set_solid(grid.idx(x, y, z), wrap);
                }
            }
        }
    }
    for _ in 0..20 {
        fl.step();
    }
    fl.step_with_moments();
    (fl.populations().to_vec(), fl.density().to_vec())
}

fn same<L: Lattice, T: Real>(nx: usize, forcing: Forcing) {
    let (fa, ra) = run::<L, T>(nx, forcing, true);
    let (fb, rb) = run::<L, T>(nx, forcing, false);
    quicksand_lbm::set_vector_kernels(true);
    // Exact equality (== treats ±0 alike): both kernels perform the same IEEE operations.
    assert!(
        fa == fb,
        "{} {} nx {nx} {forcing:?}: populations differ",
        L::NAME,
        T::NAME
    );
    assert!(
        ra == rb,
        "{} {} nx {nx}: densities differ",
        L::NAME,
        T::NAME
    );
}

#[test]
fn vector_and_portable_kernels_agree_bit_for_bit() {
    // nx from 10 (head and tail chunks only) to 26: every phase of the aligned chunks.
    for nx in [10, 13, 16, 17, 21, 26] {
        same::<D3Q15, f64>(nx, Forcing::Guo);
        same::<D3Q15, f32>(nx, Forcing::Guo);
    }
    // n = 99 nx a multiple of 8, streaming forced (these grids are far smaller than a
    // cache): the f64 pull streams its aligned chunks on AVX-512 (`vector::Store`), its
    // head and tail storing lane by lane.
    quicksand_lbm::set_streaming_stores(Some(true));
    for nx in [16, 24, 32] {
        same::<D3Q15, f64>(nx, Forcing::Guo);
    }
    quicksand_lbm::set_streaming_stores(None);
    same::<D3Q15, f64>(19, Forcing::Shift);
    same::<D3Q15, f64>(19, Forcing::Edm);
    same::<D3Q19, f64>(23, Forcing::Guo);
}
