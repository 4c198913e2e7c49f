//! Speed of the two-component step (`quicksand_lbm::binary`), D3Q19, a periodic n³ box
//! of a perturbed liquid with a little gas: `binary_speed N STEPS` prints MLUPS. Compare
//! with `quicksand bench lbm --lattice d3q19 --shan-chen --n N` in the same minutes.
use quicksand_lbm::binary::{BinaryFluid, BinaryParams};
use quicksand_lbm::{Grid, D3Q19};
fn main() {
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let steps: usize = std::env::args().nth(2).unwrap().parse().unwrap();
    let grid = Grid::new(n, n, n);
    let mut fl = BinaryFluid::<D3Q19>::new(grid, BinaryParams::paper_water(1.0, 5.0)).unwrap();
    fl.init_with(|x, _, _| (1.0 + 0.01 * (x % 7) as f64, 0.01, [0.0; 3]));
    fl.step();
    let t = std::time::Instant::now();
    for _ in 0..steps {
        fl.step();
    }
    println!(
        "binary D3Q19 {n}^3: {:.2} MLUPS",
        (steps * grid.n()) as f64 / t.elapsed().as_secs_f64() / 1e6
    );
}
