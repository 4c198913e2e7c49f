//! The coupling sums the momentum exchange and the Shan–Chen force of all grains in one
//! pass over the boundary links, plane by plane. Invariant: it equals, to round-off, the
//! per-grain reference sums (`momentum_exchange::collect_boundary` + `force_torque`,
//! `shan_chen_solid::force_torque`) — for moving, spinning grains, one across a periodic
//! seam, two close enough to share fluid nodes, with Shan–Chen and a non-uniform fluid;
//! with wetting solids (ψ(ρ_w), the solid force summed in the staging pass) and with
//! neutral wetting (virtual-wall ψ, the solid force in a pass of its own).

use quicksand_coupling::momentum_exchange::{collect_boundary, force_torque, MomentumRule};
use quicksand_coupling::{shan_chen_solid, CouplingParams, FluidGrainCoupling, GrainLu};
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, ShanChen, D3Q15};

fn check(rule: MomentumRule, rho_wall: f64) {
    let n = 24;
    let sc = ShanChen::exponential(-5.2, rho_wall);
    let mut fluid = Fluid::<D3Q15, f64>::new(
        Grid::new(n, n, n),
        FluidParams {
            collision: Collision::Bgk { tau: 0.9 },
            forcing: Forcing::Guo,
            shan_chen: Some(sc),
            accel: [0.0; 3],
            top_density: None,
        },
    )
    .unwrap();
    // A smooth, non-uniform liquid in motion, so that every term is non-zero.
    fluid.init_with(|x, y, z| {
        let a = std::f64::consts::TAU / n as f64;
        (
            2.0 + 0.05 * (a * x as f64).sin() * (a * z as f64).cos(),
            [0.01 * (a * y as f64).sin(), 0.0, 0.005],
        )
    });
    let grains = [
        GrainLu {
            center: [5.3, 6.1, 7.7],
            radius: 3.2,
            velocity: [0.01, -0.004, 0.002],
            omega: [0.001, 0.0, -0.002],
        },
        // Its shell touches the first grain's (shared fluid nodes).
        GrainLu {
            center: [12.1, 6.4, 7.2],
            radius: 3.0,
            velocity: [-0.003, 0.0, 0.0],
            omega: [0.0; 3],
        },
        // Across the x and z seams.
        GrainLu {
            center: [23.2, 15.5, 0.4],
            radius: 3.6,
            velocity: [0.0, 0.006, -0.001],
            omega: [0.0, 0.003, 0.0],
        },
    ];
    let params = CouplingParams {
        rule,
        reference_density: Some(2.0),
        ..CouplingParams::default()
    };
    let mut cp = FluidGrainCoupling::new(&mut fluid, &grains, params).unwrap();
    cp.begin(&mut fluid, &grains).unwrap();
    let grid = fluid.grid();
    let first = fluid.bodies().len() as u32 - grains.len() as u32;
    let psi_ref = sc.potential.psi(2.0, sc.g);
    for (p, g) in grains.iter().enumerate() {
        let body = first + p as u32;
        let mut nodes = Vec::new();
        collect_boundary::<D3Q15>(
            &grid,
            fluid.owner(),
            fluid.node_links(),
            body,
            g,
            cp.solid_nodes(p),
            &mut nodes,
        );
        assert!(!nodes.is_empty());
        let m = &fluid.bodies()[body as usize];
        let x = force_torque::<D3Q15, f64>(
            &grid,
            fluid.populations(),
            fluid.near_density(),
            m,
            &nodes,
            rule,
            2.0,
        );
        let (fs, ts) = shan_chen_solid::force_torque::<D3Q15>(
            &grid,
            fluid.psi(),
            sc.g,
            m,
            &nodes,
            psi_ref,
            sc.wall_psi_is_constant(),
        );
        let got = cp.exchange_forces()[p];
        let got_sc = cp.shan_chen_forces()[p];
        // Round-off of sums over ~10³ links of terms up to the scale: 1e-12 of it is
        // several hundred ulps, and far below any physical difference.
        let close = |a: [f64; 3], b: [f64; 3], what: &str| {
            let scale = b.iter().fold(1e-6f64, |s, v| s.max(v.abs()));
            for c in 0..3 {
                assert!(
                    (a[c] - b[c]).abs() <= 1e-12 * scale,
                    "grain {p} {what}[{c}]: link pass {} vs per grain {}",
                    a[c],
                    b[c]
                );
            }
        };
        close(got.force, x.force, "force");
        close(got.torque, x.torque, "torque");
        close(got_sc.force, fs, "Shan–Chen force");
        close(got_sc.torque, ts, "Shan–Chen torque");
        let d = cp.drag()[p];
        for k in 0..2 {
            assert!(
                (d[k] - x.drag[k]).abs() <= 1e-12 * x.drag[k].abs(),
                "grain {p} drag {k}"
            );
        }
    }
}

#[test]
fn the_link_pass_matches_the_per_grain_sums() {
    for rho_wall in [1.5, -1.0] {
        check(MomentumRule::Ladd, rho_wall);
        check(MomentumRule::GalileanInvariant, rho_wall);
    }
}
