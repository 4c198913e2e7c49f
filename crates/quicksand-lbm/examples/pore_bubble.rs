//! A gas bubble in a pore of fixed spheres versus the same bubble in free liquid: how
//! much water each column takes in when its top pressure is raised (the bubble's
//! compliance, docs/gas_component_plan.md). Usage:
//! `cargo run --release -p quicksand-lbm --example pore_bubble -- SPHERES(0|1) BUBBLE(0|1) [STEPS] [STEPS_AFTER]`:
//! STEPS at the coexistence pressure, then STEPS_AFTER with the top density 0.035 higher.
use quicksand_lbm::binary::{BinaryFluid, BinaryParams, GAS, WATER};
use quicksand_lbm::multiphase::coexistence::mechanical_stability;
use quicksand_lbm::verify::gas_bubble::place_bubble;
use quicksand_lbm::{Grid, D3Q19};

fn main() {
    let a: Vec<usize> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (spheres, with_bubble) = (a.first() == Some(&1), a.get(1) != Some(&0));
    let grid = Grid::new(24, 24, 48);
    let mut p = BinaryParams::paper_water(1.0, 5.0);
    let co = mechanical_stability(&p.water, p.g_ww).unwrap();
    p.bottom_wall = true;
    p.top_water_density = Some(co.rho_liquid);
    let mut fl = BinaryFluid::<D3Q19>::new(grid, p).unwrap();
    // Simple cubic array of spheres, spacing 12, radius 5, three layers (z = 7, 19, 31).
    if spheres {
        for id in 0..grid.n() {
            let [x, y, z] = grid.coords(id);
            for (cx, cy, cz) in (0..3).flat_map(|i| {
                (0..3).flat_map(move |j| {
                    (0..3).map(move |k| (12.0 * i as f64, 12.0 * j as f64, 7.0 + 12.0 * k as f64))
                })
            }) {
                let d2 =
                    (x as f64 - cx).powi(2) + (y as f64 - cy).powi(2) + (z as f64 - cz).powi(2);
                if d2 < 25.0 {
                    fl.set_solid(id);
                }
            }
        }
    }
    if with_bubble {
        place_bubble(&mut fl, [6.0, 6.0, 13.0], 5.0, 0.15).unwrap();
    } else {
        fl.init_with(|_, _, _| (co.rho_liquid, 0.0, [0.0; 3]));
    }
    let centre = grid.idx(6, 6, 13);
    let report = |fl: &mut BinaryFluid<D3Q19>, k: usize| {
        fl.refresh();
        println!("step {k:5} water {:.3} gas {:.4} rho_w(centre) {:.4} rho_g(centre) {:.4} p_top-2 {:.5}",
            fl.total_mass(WATER), fl.total_mass(GAS), fl.density(WATER)[centre], fl.density(GAS)[centre],
            fl.pressure_at(grid.idx(12, 12, 45)));
    };
    let steps = a.get(2).copied().unwrap_or(3000);
    let after = a.get(3).copied().unwrap_or(steps);
    let mut m_before = 0.0;
    for k in 0..steps + after {
        if k % 1000 == 0 {
            report(&mut fl, k);
        }
        if k == steps {
            m_before = fl.total_mass(WATER);
            let mut q = *fl.params();
            q.top_water_density = Some(co.rho_liquid + 0.035);
            fl = fl.with_params(q).unwrap();
        }
        fl.step();
    }
    report(&mut fl, steps + after);
    let fluid = (0..grid.n()).filter(|&i| !fl.is_solid(i)).count();
    println!(
        "fluid nodes {fluid}; water taken in {:.3} (lattice mass)",
        fl.total_mass(WATER) - m_before
    );
}
