//! A tetrahedron of four touching grains (radius 3.1 nodes, ρ_s/ρ_f = 2.65) in fluid
//! stirred by a small random velocity. Between the grains lie pocket nodes boxed in by
//! grain surfaces on most links, where the bounce-back reverses the node's momentum every
//! step and hands twice of it to the grains. With the explicit order (the bounce-back
//! uses the motion the forces were computed with, the DEM after) the grains and those
//! nodes trade a sign-alternating mode that grows — the instability of the demo
//! scenario; with the implicit coupling (`CouplingParams::implicit_drag`: DEM first, the
//! bounce-back at the grains' mean motion over the sub-steps) it stays at the stirring's
//! level. The contact stiffness sets the pair's vibration period near two LBM steps, as in
//! the demo's deposit.
use quicksand_coupling::{CoupledSystem, CouplingParams, FluidGravity, LatticeFrame};
use quicksand_dem::{ContactParams, Dem, DemParams, Domain, Particles};
use quicksand_lbm::units::{Units, UnitsParams};
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, D3Q15};

const N: usize = 20;

/// A deterministic pseudo-random number in [−½, ½) per node and component (a hash).
fn noise(x: usize, y: usize, z: usize, c: usize) -> f64 {
    let mut h = (x as u64).wrapping_mul(73856093)
        ^ (y as u64).wrapping_mul(19349663)
        ^ (z as u64).wrapping_mul(83492791)
        ^ (c as u64).wrapping_mul(2654435761);
    h ^= h >> 13;
    h = h.wrapping_mul(0x5bd1e995);
    h ^= h >> 15;
    (h % 10000) as f64 / 10000.0 - 0.5
}

/// The tetrahedron in a periodic 20³ box of plain fluid (τ = 1), contact stiffness `kn`.
fn system(implicit_drag: bool, kn: f64) -> CoupledSystem<D3Q15, f64> {
    let units = Units::from_tau(
        &UnitsParams {
            dx_m: 5e-4,
            nu_m2_s: 1e-3,
            rho_liquid_kg_m3: 1000.0,
            rho_liquid_lattice: 1.0,
            g_level: 1.0,
        },
        1.0,
    )
    .unwrap();
    let l = units.length_to_m(N as f64);
    let r = 3.1;
    let d = 2.0 * r * (1.0 - 1e-3);
    let c = [10.0, 10.0, 8.0];
    let h = d * (3.0f64).sqrt() / 2.0;
    let centres = [
        [c[0] - d / 2.0, c[1] - h / 3.0, c[2]],
        [c[0] + d / 2.0, c[1] - h / 3.0, c[2]],
        [c[0], c[1] + 2.0 * h / 3.0, c[2]],
        [c[0], c[1], c[2] + d * (2.0f64 / 3.0).sqrt()],
    ];
    let mut p = Particles::new();
    for x in centres {
        p.push_sphere(
            x.map(|v| units.length_to_m(v)),
            [0.0; 3],
            units.length_to_m(r),
            2650.0,
        )
        .unwrap();
    }
    let m = p.mass[0];
    let dem = Dem::new(
        p,
        Vec::new(),
        Domain {
            lo: [0.0; 3],
            hi: [l; 3],
            periodic: [true; 3],
        },
        DemParams {
            dt_s: units.dt_s() / 20.0,
            gravity_m_s2: [0.0; 3],
            buoyancy_fluid_density_kg_m3: 0.0,
            contact: ContactParams {
                kn_n_per_m: kn,
                ks_n_per_m: kn,
                ..Default::default()
            },
            ..Default::default()
        },
    )
    .unwrap();
    let period = 2.0 * std::f64::consts::PI * (m / (2.0 * kn)).sqrt() / units.dt_s();
    assert!(
        (2.0..2.6).contains(&period),
        "pair period {period} LBM steps"
    );
    let mut fluid = Fluid::<D3Q15, f64>::new(
        Grid::new(N, N, N),
        FluidParams {
            collision: Collision::Trt {
                tau: 1.0,
                magic: 3.0 / 16.0,
            },
            forcing: Forcing::Guo,
            shan_chen: None,
            accel: [0.0; 3],
            top_density: None,
        },
    )
    .unwrap();
    fluid.init_with(|x, y, z| (1.0, [0, 1, 2].map(|c| 2e-3 * noise(x, y, z, c))));
    CoupledSystem::new(
        fluid,
        dem,
        units,
        LatticeFrame::default(),
        FluidGravity::On,
        1.0,
        CouplingParams {
            implicit_drag,
            ..CouplingParams::default()
        },
    )
    .unwrap()
}

/// The largest fluid speed (lattice units) over steps `from..to`; infinite if a step
/// fails or the speed is not finite.
fn peak_speed(sys: &mut CoupledSystem<D3Q15, f64>, from: usize, to: usize) -> f64 {
    let mut peak = 0.0f64;
    for k in 0..to {
        if sys.step_with_moments().is_err() {
            return f64::INFINITY;
        }
        let m = sys
            .fluid
            .velocity()
            .iter()
            .map(|u| (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt())
            .fold(0.0, f64::max);
        if !m.is_finite() {
            return f64::INFINITY;
        }
        if k >= from {
            peak = peak.max(m);
        }
        if m > 0.3 {
            break;
        }
    }
    peak
}

#[test]
fn touching_grains_are_stable_with_the_implicit_coupling_only() {
    // K_n = 9e4 N/m: a pair vibrates with a period of 2.3 LBM steps.
    // Measured: explicit |u| 0.62 by step 300; implicit 1.6e-3 from step 300 to 3000
    // (the stirring's level; the box is periodic, so its mean momentum stays).
    let explicit = peak_speed(&mut system(false, 9e4), 0, 600);
    assert!(explicit > 0.1, "explicit: peak |u| = {explicit:e}");
    let implicit = peak_speed(&mut system(true, 9e4), 300, 1200);
    assert!(implicit < 5e-3, "implicit: peak |u| = {implicit:e}");
}
