//! Invariant of neutral wetting (`ShanChen::rho_wall < 0`, solids at their fluid
//! neighbours' mean ψ): a liquid–vapour interface meets a flat wall at 90°, so in a
//! channel between two walls it stays flat; a wetting wall (ρ_w = 1.2 between the phases'
//! 0.09 and 2.04), as a control, bends it into a meniscus. (That the grains receive the
//! opposite of the force the fluid does is `quicksand-coupling`'s
//! `tests/momentum_conservation.rs`.)

use quicksand_lbm::{Fluid, FluidParams, Grid, ShanChen, D3Q15};

/// Flat-interface coexistence densities of G = −5.2, ψ = 1 − e^(−ρ), Guo, τ = 1
/// (`tests/coexistence_case.rs`), rounded: only the initial state uses them.
const RHO_L: f64 = 2.04;
const RHO_V: f64 = 0.09;

fn params(rho_wall: f64) -> FluidParams {
    // BGK τ = 1 with Guo forcing.
    FluidParams {
        shan_chen: Some(ShanChen::exponential(-5.2, rho_wall)),
        ..FluidParams::bgk(1.0)
    }
}

/// Smooth step from `a` (d ≪ 0) to `b` (d ≫ 0) over about 3 nodes.
fn profile(d: f64, a: f64, b: f64) -> f64 {
    a + (b - a) * 0.5 * (1.0 + (d / 1.5).tanh())
}

/// x of the left liquid–vapour interface (density halfway between the phases, linear
/// interpolation) on row z of a quasi-2D channel.
fn interface_x(fl: &Fluid<D3Q15, f64>, z: usize) -> f64 {
    let g = fl.grid();
    let half = 0.5 * (RHO_L + RHO_V);
    let rho = |x: usize| fl.density()[g.idx(x, 0, z)];
    for x in 0..g.nx / 2 {
        let (a, b) = (rho(x), rho(x + 1));
        if a < half && b >= half {
            return x as f64 + (half - a) / (b - a);
        }
    }
    panic!("no interface on row {z}");
}

/// The meniscus: how far the interface at the wall (first fluid row) stands from the
/// interface at mid-channel, in nodes, after `steps`.
fn meniscus(rho_wall: f64, steps: usize) -> f64 {
    let (nx, nz) = (48, 26);
    let grid = Grid::new(nx, 1, nz);
    let mut fl = Fluid::<D3Q15, f64>::new(grid, params(rho_wall)).unwrap();
    // Liquid for 12 ≤ x < 36 (two flat interfaces, periodic in x), walls at z = 0, nz − 1.
    fl.init_with(|x, _, _| {
        let d = (x as f64 - 12.0).min(35.5 - x as f64);
        (profile(d, RHO_V, RHO_L), [0.0; 3])
    });
    for x in 0..nx {
        fl.set_solid(grid.idx(x, 0, 0), 0);
        fl.set_solid(grid.idx(x, 0, nz - 1), 0);
    }
    for _ in 0..steps {
        fl.step();
    }
    fl.step_with_moments();
    interface_x(&fl, 1) - interface_x(&fl, nz / 2)
}

#[test]
fn neutral_wall_meets_an_interface_at_right_angles() {
    // A contact angle θ bends the interface between walls 24 nodes apart into an arc
    // whose ends stand (H/2)(1 − sin θ)/cos θ from its middle: 0.9 nodes at 80°, 2.1 at
    // 65°. |Δ| < 0.5 node is θ within about 5° of 90° (the discrete interface is 3 nodes
    // wide; its half-density crossing is resolved to a few hundredths).
    let neutral = meniscus(-1.0, 6000);
    assert!(
        neutral.abs() < 0.5,
        "neutral wall: meniscus {neutral} nodes"
    );
    // The control: the liquid climbs the wetting walls (Δ < 0 on the left interface; ρ_w
    // = ρ_l itself diverges at τ = 1), by more than 2 nodes — the measure sees a contact
    // angle. Measured: neutral 0.14 node, wetting −4.07 nodes.
    let wetting = meniscus(1.2, 6000);
    eprintln!("meniscus: neutral {neutral:.3} nodes, wetting {wetting:.3} nodes");
    assert!(wetting < -2.0, "wetting wall: meniscus {wetting} nodes");
}
