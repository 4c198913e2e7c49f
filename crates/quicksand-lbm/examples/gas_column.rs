//! A gas bubble in a liquid column under the constant-pressure top, on D3Q15 or D3Q19:
//! the non-liquid volume (nodes with ρ_w below the liquid–vapour midpoint), both masses
//! and the gas density at the centre every 500 steps. Usage:
//! `cargo run --release -p quicksand-lbm --example gas_column -- Q(15|19) TAU R RHO_G STEPS [N [DP]]`;
//! RHO_G < 0: the bubble is placed with the inside `BinaryParams::bubble_inside` gives
//! for the Laplace pressure p_l + 2 |RHO_G| / R (|RHO_G| the surface tension). DP: the top
//! face's liquid pressure above the flat-interface coexistence (lattice units, default 0).
use quicksand_lbm::binary::{BinaryFluid, BinaryParams, GAS, WATER};
use quicksand_lbm::collision::Collision;
use quicksand_lbm::multiphase::coexistence::mechanical_stability;
use quicksand_lbm::verify::gas_bubble::place_bubble;
use quicksand_lbm::{Grid, Lattice, D3Q15, D3Q19};

fn run<L: Lattice>(tau: f64, r: f64, rho_g: f64, steps: usize, n: usize, dp: f64) {
    let grid = Grid::new(n, n, 2 * n);
    let mut p = BinaryParams::paper_water(tau, 5.0);
    p.collision = Collision::Trt {
        tau,
        magic: 3.0 / 16.0,
    };
    let co = mechanical_stability(&p.water, p.g_ww).unwrap();
    p.bottom_wall = true;
    // The liquid density at p(ρ_l) + dp, by Newton on the liquid branch.
    let mut rho_top = co.rho_liquid;
    let target = p.water.pressure(co.rho_liquid, p.g_ww) + dp;
    for _ in 0..50 {
        rho_top -= (p.water.pressure(rho_top, p.g_ww) - target) / p.water.dp_drho(rho_top, p.g_ww);
    }
    p.top_water_density = Some(rho_top);
    let mut fl = BinaryFluid::<L>::new(grid, p).unwrap();
    let c = [n as f64 / 2.0, n as f64 / 2.0, n as f64];
    if rho_g > 0.0 {
        place_bubble(&mut fl, c, r, rho_g).unwrap();
    } else {
        let p_l = p.pressure(rho_top, 0.0);
        let t = std::time::Instant::now();
        let [rw, rg] = p
            .bubble_inside(p_l - 2.0 * rho_g / r, co.rho_vapor)
            .unwrap();
        println!(
            "gas phase at p {:.5}: rho_w {rw:.5} rho_g {rg:.5} ({:.1} s)",
            p_l - 2.0 * rho_g / r,
            t.elapsed().as_secs_f64()
        );
        fl.init_with(|x, y, z| {
            let d =
                ((x as f64 - c[0]).powi(2) + (y as f64 - c[1]).powi(2) + (z as f64 - c[2]).powi(2))
                    .sqrt();
            let out = 0.5 * (1.0 + ((d - r) / 1.5).tanh());
            (rw + (rho_top - rw) * out, rg * (1.0 - out), [0.0; 3])
        });
    }
    let centre = grid.idx(n / 2, n / 2, n);
    let mid = 0.5 * (co.rho_liquid + co.rho_vapor);
    for k in 0..=steps {
        if k % 500 == 0 {
            fl.refresh();
            let v = (0..grid.n())
                .filter(|&i| !fl.is_solid(i) && fl.density(WATER)[i] < mid)
                .count();
            println!(
                "step {k:5} V {v:6} R_eq {:.2} water {:.2} gas {:.4} rho_w(c) {:.4} rho_g(c) {:.4} p_g {:.5} p_far {:.5}",
                (3.0 * v as f64 / (4.0 * std::f64::consts::PI)).cbrt(),
                fl.total_mass(WATER),
                fl.total_mass(GAS),
                fl.density(WATER)[centre],
                fl.density(GAS)[centre],
                fl.pressure_at(centre),
                fl.pressure_at(grid.idx(0, 0, 2 * n - 3)),
            );
        }
        fl.step();
    }
}

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (tau, r, rho_g, steps) = (a[1], a[2], a[3], a[4] as usize);
    let n = a.get(5).map_or(32, |&v| v as usize);
    let dp = a.get(6).copied().unwrap_or(0.0);
    if a[0] == 15.0 {
        run::<D3Q15>(tau, r, rho_g, steps, n, dp);
    } else {
        run::<D3Q19>(tau, r, rho_g, steps, n, dp);
    }
}
