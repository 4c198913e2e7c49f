//! Invariant: the fluid step writes every node from one task and reduces nothing across
//! tasks, so results are bit-identical for any number of threads (Shan–Chen included).

use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::{Fluid, FluidParams, Forcing, Grid, ShanChen, D3Q15};

fn run(threads: usize) -> Vec<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let grid = Grid::new(24, 6, 20);
        let params = FluidParams {
            shan_chen: Some(ShanChen {
                g: -5.5,
                potential: Potential::exponential(),
                rho_wall: 2.0,
                gas: None,
            }),
            forcing: Forcing::Guo,
            accel: [0.0, 0.0, -1e-5],
            ..FluidParams::bgk(1.0)
        };
        let mut fl = Fluid::<D3Q15, f64>::new(grid, params).unwrap();
        fl.init_with(|x, y, z| {
            let liquid = (z as f64 - 10.0).abs() < 5.0 + ((x + y) % 3) as f64;
            (if liquid { 2.3 } else { 0.11 }, [0.0; 3])
        });
        for x in 0..24 {
            fl.set_solid(grid.idx(x, 2, 0), 0);
        }
        for _ in 0..30 {
            fl.step();
        }
        fl.step_with_moments();
        fl.density().to_vec()
    })
}

#[test]
fn one_and_two_threads_agree_bitwise() {
    let a = run(1);
    let b = run(2);
    assert!(a.iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits()));
}
