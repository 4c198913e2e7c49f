//! Invariant: the constant-density top face (non-equilibrium extrapolation) imposes its
//! density on a closed column — uniform without gravity, hydrostatic with gravity,
//! c_s² dρ/dz = ρ g_z, i.e. ρ(z) = ρ_top exp(g_z (z − z_top)/c_s²) — on every lattice.

use quicksand_lbm::lattice::{Lattice, CS2};
use quicksand_lbm::{Fluid, FluidParams, Grid, D3Q15, D3Q19, D3Q27};

fn column<L: Lattice>(gz: f64, steps: usize) -> f64 {
    let nz = 24;
    let grid = Grid::new(4, 3, nz);
    let rho_top = 1.02;
    let params = FluidParams {
        accel: [0.0, 0.0, gz],
        top_density: Some(rho_top),
        ..FluidParams::bgk(1.0)
    };
    let mut fl = Fluid::<L, f64>::new(grid, params).unwrap();
    for y in 0..3 {
        for x in 0..4 {
            fl.set_solid(grid.idx(x, y, 0), 0);
        }
    }
    for _ in 0..steps {
        fl.step();
    }
    fl.step_with_moments();
    let mut worst = 0.0f64;
    for z in 1..nz - 1 {
        let rho = fl.density()[grid.idx(2, 1, z)];
        let exact = rho_top * (gz * (z as f64 - (nz - 1) as f64) / CS2).exp();
        worst = worst.max((rho - exact).abs() / exact);
    }
    worst
}

#[test]
fn uniform_column_takes_the_top_density() {
    // No force: the steady state is exactly uniform; 1e-9 after 30000 steps (acoustic
    // waves leave through the face slowly: 7e-6 remains after 8000 steps, 3e-14 after 30000).
    for e in [
        column::<D3Q15>(0.0, 30000),
        column::<D3Q19>(0.0, 30000),
        column::<D3Q27>(0.0, 30000),
    ] {
        assert!(e < 1e-9, "{e}");
    }
}

#[test]
fn hydrostatic_column_under_gravity() {
    // g = −1e-4: the density varies by 0.7 % over the column. The lattice solution
    // differs from the continuous exponential at O(g²) per node and the extrapolated
    // face at O(g); 2e-4 relative bounds both.
    for e in [
        column::<D3Q15>(-1e-4, 8000),
        column::<D3Q19>(-1e-4, 8000),
        column::<D3Q27>(-1e-4, 8000),
    ] {
        assert!(e < 2e-4, "{e}");
    }
}

/// The paper's Shan–Chen liquid (exponential ψ, G = −5.2) in an 8 × 8 × 40 D3Q15 column on
/// a liquid-wetting floor under the pressure face, seeded with a ±10⁻⁴ checkerboard of
/// density; returns max |u| after `steps` steps (∞ if not finite).
fn liquid_column(steps: usize, init_u: [f64; 3]) -> (f64, [f64; 3]) {
    use quicksand_lbm::{Collision, Forcing, ShanChen};
    // ρ_l of this liquid (flat-interface coexistence, `verify coexistence`).
    let rl = 2.087706;
    let (n, nz) = (8, 40);
    let grid = Grid::new(n, n, nz);
    let params = FluidParams {
        collision: Collision::Trt {
            tau: 1.0,
            magic: 3.0 / 16.0,
        },
        forcing: Forcing::default(),
        shan_chen: Some(ShanChen::exponential(-5.2, rl)),
        accel: [0.0; 3],
        top_density: Some(rl),
    };
    let mut fl = Fluid::<D3Q15, f64>::new(grid, params).unwrap();
    fl.init_with(|x, y, z| {
        let s = if (x + y + z) % 2 == 0 { 1.0 } else { -1.0 };
        (rl * (1.0 + 1e-4 * s), init_u)
    });
    for y in 0..n {
        for x in 0..n {
            fl.set_solid(grid.idx(x, y, 0), 0);
        }
    }
    for _ in 0..steps {
        fl.step();
    }
    fl.step_with_moments();
    let mut worst = 0.0f64;
    let mut mean = [0.0; 3];
    let mut count = 0.0;
    for z in 1..nz - 1 {
        for y in 0..n {
            for x in 0..n {
                let u = fl.velocity()[grid.idx(x, y, z)];
                let m = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
                worst = if m.is_finite() {
                    worst.max(m)
                } else {
                    f64::INFINITY
                };
                for c in 0..3 {
                    mean[c] += u[c];
                }
                count += 1.0;
            }
        }
    }
    (worst, mean.map(|m| m / count))
}

#[test]
fn shan_chen_liquid_column_settles_under_the_face() {
    // The seeded perturbation starts at |u| ≈ 4e-5 and decays (measured 9e-8 after 1500
    // steps); with the whole velocity extrapolated (Guo et al.'s form) the same column
    // reached |u| ≈ 0.5 after 1000 steps. 1e-6 separates the two by orders of magnitude.
    let (u, _) = liquid_column(1500, [0.0; 3]);
    assert!(u < 1e-6, "max |u| = {u:e}");
}

#[test]
fn sideways_flow_slides_under_the_face() {
    // A column moving sideways at U = 0.01 over a static floor (Stokes' first problem):
    // the face passes the tangential velocity on, so only the floor's shear layer slows
    // the column, whose mean velocity over the L = 38 fluid layers is then
    // U (1 − 2 √(ν t/π)/L), ν = (τ − ½)/3 = 1/6, t = 301 steps: 0.007897 (measured
    // 0.007898). 2 % covers the discretisation (the halfway wall, the slight variation
    // of ρ) with room; a face that held the whole velocity at zero would shear the
    // column from the top too, doubling the deficit (measured 0.00593).
    let (u, mean) = liquid_column(300, [0.01, 0.0, 0.0]);
    assert!(u.is_finite() && u < 0.0101, "max |u| = {u:e}");
    let (nu, t, l) = (1.0 / 6.0, 301.0, 38.0);
    let exact = 0.01 * (1.0 - 2.0 * (nu * t / std::f64::consts::PI).sqrt() / l);
    assert!(
        (mean[0] - exact).abs() < 0.02 * exact,
        "mean u_x = {:e}, Stokes {exact:e}",
        mean[0]
    );
}
