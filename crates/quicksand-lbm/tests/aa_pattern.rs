//! The single-grid AA pattern (`quicksand_lbm::aa`) against the two-grid pull kernel
//! (`Fluid`): the same collision, force and ψ on the same values in the same order, so
//! the post-collision populations agree bit for bit after every step — even steps (read
//! and write in place) and odd steps (read from and write to the neighbours' slots) —
//! with and without Shan–Chen, body force, f32 and f64 storage, the vector path (rows of
//! 20 nodes) and the per-node path (rows of 7). Any slip in the pattern's slot arithmetic
//! moves a population to the wrong node and shows as a mismatch at the first step.

use quicksand_lbm::aa::AaFluid;
use quicksand_lbm::collision::Collision;
use quicksand_lbm::{
    Fluid, FluidParams, Forcing, Grid, Lattice, Real, ShanChen, D3Q15, D3Q19, D3Q27,
};

/// A disturbed state: a dense blob with a swirl, so every direction carries a distinct value.
fn init(x: usize, y: usize, z: usize) -> (f64, [f64; 3]) {
    let (fx, fy, fz) = (x as f64, y as f64, z as f64);
    let r2 = (fx - 6.3).powi(2) + (fy - 4.1).powi(2) + (fz - 5.2).powi(2);
    let rho = 0.3 + 1.8 * (-r2 / 12.0).exp();
    let u = [
        0.02 * (0.7 * fy).sin(),
        0.015 * (0.5 * fz + 0.3 * fx).cos(),
        -0.01 * (0.9 * fx).sin(),
    ];
    (rho, u)
}

fn same<L: Lattice, T: Real>(grid: Grid, params: FluidParams, steps: usize) {
    let mut pull = Fluid::<L, T>::new(grid, params).unwrap();
    let mut aa = AaFluid::<L, T>::new(grid, params).unwrap();
    pull.init_with(init);
    aa.init_with(init);
    for s in 1..=steps {
        pull.step();
        aa.step();
        for id in 0..grid.n() {
            for i in 0..L::Q {
                let (a, b) = (pull.population(i, id), aa.population(i, id));
                assert_eq!(
                    a.to_bits(),
                    b.to_bits(),
                    "{} {}: step {s}, node {:?}, direction {i}: pull {a}, AA {b}",
                    L::NAME,
                    T::NAME,
                    grid.coords(id)
                );
            }
        }
    }
    let (ma, mb) = (pull.total_mass(), aa.total_mass());
    assert!((ma - mb).abs() <= 1e-12 * ma, "mass {ma} vs {mb}");
}

fn multiphase(forcing: Forcing) -> FluidParams {
    FluidParams {
        collision: Collision::Trt {
            tau: 0.79,
            magic: 3.0 / 16.0,
        },
        forcing,
        shan_chen: Some(ShanChen::exponential(-5.2, 0.0)),
        accel: [1e-5, -2e-5, 3e-6],
        top_density: None,
    }
}

#[test]
fn aa_gives_the_pull_kernels_bits_shan_chen() {
    for nx in [20, 7] {
        let grid = Grid::new(nx, 9, 11);
        same::<D3Q15, f64>(grid, multiphase(Forcing::Guo), 5);
        same::<D3Q15, f32>(grid, multiphase(Forcing::Edm), 4);
        same::<D3Q19, f64>(grid, multiphase(Forcing::Shift), 3);
    }
}

#[test]
fn aa_gives_the_pull_kernels_bits_single_phase() {
    for nx in [20, 7] {
        let grid = Grid::new(nx, 6, 5);
        same::<D3Q15, f64>(grid, FluidParams::bgk(0.8), 4);
        same::<D3Q27, f32>(grid, FluidParams::bgk(1.3), 3);
        let mut forced = FluidParams::bgk(0.9);
        forced.accel = [2e-5, 0.0, -1e-5];
        same::<D3Q19, f64>(grid, forced, 3);
    }
}

#[test]
fn aa_refuses_a_pressure_face() {
    let mut p = FluidParams::bgk(0.8);
    p.top_density = Some(1.0);
    let e = AaFluid::<D3Q15, f64>::new(Grid::new(8, 8, 8), p)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("top_density"), "{e}");
}
