//! The gas inside the coupled runs' solver (`Fluid` with `ShanChen::gas`,
//! docs/gas_component_plan.md step 3) against the independent two-component reference
//! `binary::BinaryFluid`:
//! - with static solids, a floor, gravity and the constant-pressure top, the two give the
//!   same populations of both components: `Fluid` stages the bounce-back into the solid
//!   slots before the step and pulls plainly, `BinaryFluid` substitutes the node's own
//!   slot ī in its pull — two implementations of the same halfway bounce-back;
//! - a moving body restaged inside the step writes what a fresh staging would (both
//!   record lists), bit for bit;
//! - a checkpoint with gas resumes bit for bit;
//! - bad parameters name their key.

use quicksand_lbm::binary::{BinaryFluid, BinaryParams, GAS, WATER};
use quicksand_lbm::boundary::BodyMotion;
use quicksand_lbm::fluid::Gas;
use quicksand_lbm::multiphase::coexistence::mechanical_stability;
use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, ShanChen, D3Q19};
use quicksand_report::codec::{Decoder, Encoder};

const G_WG: f64 = 5.0;
const TAU: f64 = 0.79;

fn water() -> Potential {
    Potential::Exponential {
        psi0: 1.0,
        rho0: 1.0,
    }
}

fn params(top: Option<f64>, accel: [f64; 3]) -> FluidParams {
    FluidParams {
        collision: Collision::Trt {
            tau: TAU,
            magic: 3.0 / 16.0,
        },
        forcing: Forcing::Guo,
        shan_chen: Some(ShanChen {
            g: -5.2,
            potential: water(),
            rho_wall: -1.0,
            gas: Some(Gas { g_wg: G_WG }),
        }),
        accel,
        top_density: top,
    }
}

/// Water (mean-field coexistence densities across a tanh profile) and gas of a bubble of
/// radius `r` at `c`, at node (x, y, z).
fn bubble_at(c: [f64; 3], r: f64) -> impl Fn(usize, usize, usize) -> (f64, f64) {
    let co = mechanical_stability(&water(), -5.2).unwrap();
    move |x, y, z| {
        let d = [x, y, z]
            .iter()
            .zip(c)
            .map(|(&p, q)| (p as f64 - q).powi(2))
            .sum::<f64>()
            .sqrt();
        let out = 0.5 * (1.0 + ((d - r) / 1.5).tanh());
        (
            co.rho_vapor + (co.rho_liquid - co.rho_vapor) * out,
            0.15 * (1.0 - out),
        )
    }
}

fn in_sphere(p: [usize; 3], c: [f64; 3], r: f64) -> bool {
    p.iter()
        .zip(c)
        .map(|(&a, b)| (a as f64 - b).powi(2))
        .sum::<f64>()
        < r * r
}

/// A column with a floor, a static sphere touching a gas bubble, gravity and the top at
/// the liquid's coexistence density: 150 steps of `Fluid` and of `BinaryFluid` agree to
/// round-off in both components' populations (measured: identical bits — the same row
/// kernel, densities, neutral wetting and top face, the bounce-back's values the same).
#[test]
fn with_static_solids_it_is_the_reference_two_component_fluid() {
    let grid = Grid::new(16, 14, 20);
    let co = mechanical_stability(&water(), -5.2).unwrap();
    let accel = [0.0, 0.0, -2e-5];
    let (bc, br) = ([8.0, 7.0, 10.0], 4.5);
    let (sc, sr) = ([3.5, 3.5, 6.0], 3.2);
    let init = bubble_at(bc, br);

    let mut fl = Fluid::<D3Q19, f64>::new(grid, params(Some(co.rho_liquid), accel)).unwrap();
    let mut bp = BinaryParams::paper_water(TAU, G_WG);
    bp.collision = params(None, accel).collision;
    bp.accel = accel;
    bp.bottom_wall = true;
    bp.top_water_density = Some(co.rho_liquid);
    let mut rf = BinaryFluid::<D3Q19>::new(grid, bp).unwrap();
    for id in 0..grid.n() {
        let p = grid.coords(id);
        if p[2] == 0 || in_sphere(p, sc, sr) {
            fl.set_solid(id, 0);
            rf.set_solid(id);
        }
    }
    fl.init_with(|x, y, z| (init(x, y, z).0, [0.0; 3]));
    fl.init_gas_with(|x, y, z| (init(x, y, z).1, [0.0; 3]));
    rf.init_with(|x, y, z| {
        let (w, g) = init(x, y, z);
        (w, g, [0.0; 3])
    });
    let (m_w, m_g) = (fl.total_mass(), fl.gas_mass());
    assert!(m_g > 0.0);
    for _ in 0..150 {
        fl.step();
        rf.step();
    }
    let n = grid.n();
    let mut worst: f64 = 0.0;
    for id in (0..n).filter(|&id| !rf.is_solid(id)) {
        for i in 0..19 {
            let dw = fl.population(i, id) - rf.population(WATER, i, id);
            let dg = fl.gas_population(i, id) - rf.population(GAS, i, id);
            worst = worst.max(dw.abs()).max(dg.abs());
        }
    }
    eprintln!(
        "worst population difference {worst:e}; water mass {:e}, gas mass {:e} relative change",
        fl.total_mass() / m_w - 1.0,
        fl.gas_mass() / m_g - 1.0
    );
    // Round-off of the liquid's populations (~0.1): the two should agree bit for bit, and
    // any difference in the bounce-back, forces or top face is of the order of the
    // populations' changes per step (> 1e-6 here).
    assert!(worst < 1e-14, "populations differ by {worst:e}");
    // The same gas, summed in another order.
    assert!((fl.gas_mass() / rf.total_mass(GAS) - 1.0).abs() < 1e-13);
}

fn moving_fluid() -> Fluid<D3Q19, f64> {
    let grid = Grid::new(14, 12, 16);
    let mut fl = Fluid::<D3Q19, f64>::new(grid, params(None, [1e-5, 0.0, -1e-5])).unwrap();
    let init = bubble_at([7.0, 6.0, 10.0], 3.5);
    fl.init_with(|x, y, z| (init(x, y, z).0, [0.003, 0.0, 0.0]));
    fl.init_gas_with(|x, y, z| (init(x, y, z).1, [0.003, 0.0, 0.0]));
    let b = fl.add_body(motion(0));
    // A second sphere whose motion never changes: the restaging skips its links.
    let s = fl.add_body(STEADY);
    for id in 0..grid.n() {
        if in_sphere(grid.coords(id), motion(0).center, 3.0) {
            fl.set_solid(id, b);
        } else if in_sphere(grid.coords(id), STEADY.center, 2.0) {
            fl.set_solid(id, s);
        }
    }
    fl
}

/// The second sphere's motion (clear of the first sphere and of the bubble).
const STEADY: BodyMotion = BodyMotion {
    velocity: [0.004, 0.002, -0.003],
    omega: [0.0, 0.004, 0.0],
    center: [3.0, 3.0, 13.0],
};

fn motion(k: usize) -> BodyMotion {
    let s = 1.0 + k as f64;
    BodyMotion {
        velocity: [0.01 * s, -0.004, 0.002 * s],
        omega: [0.003, -0.002 * s, 0.005],
        center: [7.0, 6.0, 4.0],
    }
}

/// A body's motion changed after the staging ([`Fluid::prepare`]) is restaged inside the
/// step for both components: the populations the near-wall nodes pull are then those a
/// staging with the new motion gives, so each component's mass after the step — the sum
/// of what the fluid nodes pulled (the collision keeps each node's mass) — is that of a
/// fluid staged with the new motion from the start, to round-off. (The forces may differ:
/// ψ_w and ρ_g keep the densities of the prepare, as the single-component ψ does, so the
/// populations are not compared bit for bit as `restage_bit_identical.rs` does without
/// Shan–Chen.) Without the restaging the masses differ by the Ladd term's change. The
/// second sphere's motion does not change: its links keep the staging's values (the
/// restaging skips them), which must equal a fresh staging's for the masses to agree.
#[test]
fn a_moving_body_restages_both_components() {
    let mut a = moving_fluid();
    let mut b = moving_fluid();
    let mut c = moving_fluid();
    // One step: after it the forces (from the prepare's densities) have made the states
    // differ, so later steps pull different populations.
    a.prepare();
    a.set_body_motion(1, motion(1));
    a.step();
    b.set_body_motion(1, motion(1));
    b.step();
    // c: stepped with the old motion.
    c.step();
    let rel = |x: f64, y: f64| (x / y - 1.0).abs();
    let (wa, wb, wc) = (a.total_mass(), b.total_mass(), c.total_mass());
    let (ga, gb, gc) = (a.gas_mass(), b.gas_mass(), c.gas_mass());
    eprintln!(
        "water: restaged {:e}, not {:e}; gas: restaged {:e}, not {:e}",
        rel(wa, wb),
        rel(wc, wb),
        rel(ga, gb),
        rel(gc, gb)
    );
    // Round-off of sums over ~2500 nodes; the Ladd term's change moves the mass by
    // more than 1e-9 of it.
    assert!(rel(wa, wb) < 1e-13 && rel(ga, gb) < 1e-13);
    assert!(rel(wc, wb) > 1e-9 && rel(gc, gb) > 1e-9);
    assert!(a
        .gas_staged_links()
        .unwrap()
        .iter()
        .any(|p| p.links().next().is_some()));
}

/// Saved after 20 steps and loaded into a fresh fluid, 20 more steps give the same bits
/// as the uninterrupted run (both components).
#[test]
fn a_checkpoint_with_gas_resumes_bit_for_bit() {
    let mut a = moving_fluid();
    for _ in 0..20 {
        a.step();
    }
    let mut enc = Encoder::new();
    a.save_state(&mut enc);
    let bytes = enc.into_bytes();
    let mut b = moving_fluid();
    let mut dec = Decoder::new(&bytes);
    b.load_state(&mut dec).unwrap();
    dec.finish().unwrap();
    for _ in 0..20 {
        a.step();
        b.step();
    }
    assert_eq!(a.gas_mass().to_bits(), b.gas_mass().to_bits());
    let n = a.grid().n();
    for id in 0..n {
        for i in 0..19 {
            if a.owner()[id] == quicksand_lbm::boundary::FLUID {
                assert_eq!(
                    a.gas_population(i, id).to_bits(),
                    b.gas_population(i, id).to_bits()
                );
            }
        }
    }
}

#[test]
fn bad_gas_parameters_name_their_key() {
    let grid = Grid::new(8, 8, 8);
    let key = |p: FluidParams| match Fluid::<D3Q19, f64>::new(grid, p) {
        Err(e) => e.to_string(),
        Ok(_) => String::from("accepted"),
    };
    let mut p = params(None, [0.0; 3]);
    p.shan_chen.as_mut().unwrap().gas = Some(Gas { g_wg: -1.0 });
    assert!(key(p).contains("g_wg"), "{}", key(p));
    let mut p = params(None, [0.0; 3]);
    p.shan_chen.as_mut().unwrap().rho_wall = 2.0;
    assert!(key(p).contains("rho_wall"), "{}", key(p));
    let mut p = params(None, [0.0; 3]);
    p.forcing = Forcing::Shift;
    assert!(key(p).contains("forcing"), "{}", key(p));
}
