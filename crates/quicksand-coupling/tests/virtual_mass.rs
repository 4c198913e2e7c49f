//! The added-mass stabilisation (`CouplingParams::virtual_mass_coefficient`) must not
//! change a grain's steady dynamics: with the virtual mass m_v on the inertia and the
//! compensating force m_v a_prev, a grain pulled by a constant force F accelerates at
//! F/m once its acceleration is steady. Per LBM step (m + m_v) Δv_k = F δt + m_v Δv_{k−1},
//! so Δv_k → F δt/m geometrically with ratio m_v/(m + m_v) — exact algebra, checked here
//! through `subcycle::run` as the coupled step calls it. Without the compensation the
//! grain would accelerate at F/(m + m_v) instead.

use quicksand_coupling::subcycle;
use quicksand_coupling::GrainForce;
use quicksand_dem::{Dem, DemParams, Domain, Particles};
use quicksand_lbm::units::{Units, UnitsParams};

fn setup() -> (Dem, Units) {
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
    let l = 0.05;
    let mut p = Particles::new();
    p.push_sphere([0.5 * l; 3], [0.0; 3], 1e-3, 2650.0).unwrap();
    let mut dem = Dem::new(
        p,
        Vec::new(),
        Domain {
            lo: [0.0; 3],
            hi: [l; 3],
            periodic: [true; 3],
        },
        DemParams {
            dt_s: units.dt_s() / 16.0,
            gravity_m_s2: [0.0; 3],
            ..Default::default()
        },
    )
    .unwrap();
    let m = dem.particles().mass[0];
    let i = dem.particles().inertia[0];
    // m_v = m: the convergence ratio is 1/2.
    dem.set_virtual_mass(&[[m, i]]).unwrap();
    (dem, units)
}

/// Velocity gain per LBM step after `steps` steps of a constant force, relative to F δt/m.
fn gain(compensate: bool, steps: usize) -> f64 {
    let (mut dem, units) = setup();
    let f_lu = 1e-3;
    let force = [GrainForce {
        force: [f_lu, 0.0, 0.0],
        torque: [0.0; 3],
    }];
    let m = dem.particles().mass[0];
    let want = units.force_to_n(f_lu) * units.dt_s() / m;
    let mut prev = (dem.particles().v.clone(), dem.particles().w.clone());
    let mut last = 0.0;
    for _ in 0..steps {
        let now = (dem.particles().v.clone(), dem.particles().w.clone());
        let p = std::mem::replace(&mut prev, now);
        let v0 = dem.particles().v[0][0];
        subcycle::run(
            &mut dem,
            &units,
            &force,
            None,
            compensate.then_some(&p),
            16,
            None,
        )
        .unwrap();
        last = dem.particles().v[0][0] - v0;
    }
    last / want
}

#[test]
fn virtual_mass_keeps_the_steady_acceleration() {
    // After 40 steps the geometric lag is 2^-40 of F δt/m: round-off remains.
    let g = gain(true, 40);
    assert!((g - 1.0).abs() < 1e-9, "gain {g}");
    // Uncompensated, the grain is simply heavier: m/(m + m_v) = 1/2.
    let g0 = gain(false, 40);
    assert!((g0 - 0.5).abs() < 1e-9, "gain {g0}");
}
