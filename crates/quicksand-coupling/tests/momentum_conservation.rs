//! Invariant: in a closed periodic box (no body force, no walls) the momentum of fluid
//! plus grains is conserved to round-off by the coupled step — momentum exchange counted
//! from the populations the bounce-back reflects, covered/uncovered nodes accounted, the
//! Shan–Chen fluid–solid force given back to the grain. Also with a vapour bubble at a
//! neutral-wetting grain and the force measured against a reference liquid (as the
//! scenarios run): the reference's part must cancel over the grain's surface — and that
//! case gives the same bits with one thread and with three. And with a gas bubble (the
//! two-component fluid, `ShanChen::gas`): both components' links in the exchange, the
//! cross pair forces on the solid, both components covered and refilled.

use quicksand_coupling::{CoupledSystem, CouplingParams, FluidGravity, LatticeFrame};
use quicksand_dem::{Dem, DemParams, Domain, Particles};
use quicksand_lbm::fluid::Gas;
use quicksand_lbm::units::{Units, UnitsParams};
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, ShanChen, D3Q15};

#[derive(Clone, Copy, PartialEq)]
enum Case {
    Plain,
    /// Shan–Chen, uniform liquid, wetting grain (ρ_w = 1.5).
    Wetting,
    /// Shan–Chen, neutral wetting, a bubble cut by the grain, reference density ρ_l.
    NeutralBubble,
    /// The same with the bubble holding a non-condensable gas (ρ_g 0.15, G_wg 5).
    GasBubble,
}

fn closed_box(case: Case) -> CoupledSystem<D3Q15, f64> {
    let n = 24;
    let shan_chen = case != Case::Plain;
    let rho_l = if shan_chen { 2.0 } else { 1.0 };
    let units = Units::from_tau(
        &UnitsParams {
            dx_m: 5e-4,
            nu_m2_s: 5e-3,
            rho_liquid_kg_m3: 1000.0,
            rho_liquid_lattice: rho_l,
            g_level: 1.0,
        },
        1.0,
    )
    .unwrap();
    let l = units.length_to_m(n as f64);
    let mut p = Particles::new();
    let v = units.velocity_to_m_s(0.02);
    p.push_sphere(
        [0.3 * l, 0.5 * l, 0.45 * l],
        [v, 0.5 * v, -0.3 * v],
        units.length_to_m(3.2),
        2650.0,
    )
    .unwrap();
    p.w[0] = [0.0, 0.0, 0.01 / units.dt_s()];
    let dem = Dem::new(
        p,
        Vec::new(),
        Domain {
            lo: [0.0; 3],
            hi: [l; 3],
            periodic: [true; 3],
        },
        DemParams {
            dt_s: units.dt_s() / 2.0,
            gravity_m_s2: [0.0; 3],
            buoyancy_fluid_density_kg_m3: units.density_to_kg_m3(rho_l),
            ..Default::default()
        },
    )
    .unwrap();
    let bubble = matches!(case, Case::NeutralBubble | Case::GasBubble);
    let mut fluid = Fluid::<D3Q15, f64>::new(
        Grid::new(n, n, n),
        FluidParams {
            collision: Collision::Bgk { tau: 1.0 },
            forcing: Forcing::Guo,
            shan_chen: shan_chen.then_some(ShanChen {
                gas: (case == Case::GasBubble).then_some(Gas { g_wg: 5.0 }),
                ..ShanChen::exponential(-5.2, if bubble { -1.0 } else { 1.5 })
            }),
            accel: [0.0; 3],
            top_density: None,
        },
    )
    .unwrap();
    let grain = [0.3 * n as f64, 0.5 * n as f64, 0.45 * n as f64];
    // Outside the bubble: 0 inside radius 5 about a centre 4 nodes from the grain's, 1
    // far from it.
    let outside = |x: usize, y: usize, z: usize| {
        let p = [
            x as f64 - grain[0] - 4.0,
            y as f64 - grain[1],
            z as f64 - grain[2],
        ];
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        0.5 * (1.0 + ((r - 5.0) / 1.5).tanh())
    };
    fluid.init_with(|x, y, z| {
        if !bubble {
            return (rho_l, [0.0; 3]);
        }
        // Vapour (0.09) inside.
        (0.09 + (rho_l - 0.09) * outside(x, y, z), [0.0; 3])
    });
    fluid.init_gas_with(|x, y, z| (0.15 * (1.0 - outside(x, y, z)), [0.0; 3]));
    CoupledSystem::new(
        fluid,
        dem,
        units,
        LatticeFrame::default(),
        FluidGravity::Off,
        rho_l,
        // The implicit drag trades exact conservation for stability (CouplingParams).
        CouplingParams {
            implicit_drag: false,
            reference_density: bubble.then_some(rho_l),
            ..CouplingParams::default()
        },
    )
    .unwrap()
}

fn check(case: Case) {
    let mut sys = closed_box(case);
    let p0 = sys.total_momentum_lu();
    let scale = p0.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let mut covered = 0;
    for _ in 0..150 {
        sys.step().unwrap();
        covered = sys.coupling().ledger().covered_nodes;
    }
    let p1 = sys.total_momentum_lu();
    for c in 0..3 {
        assert!(
            (p1[c] - p0[c]).abs() < 1e-10 * scale,
            "component {c}: {} -> {} (scale {scale})",
            p0[c],
            p1[c]
        );
    }
    // The grain moved across nodes, so covering and refilling were exercised.
    assert!(covered > 10, "covered nodes: {covered}");
    // It was slowed by the fluid (momentum went somewhere).
    let v = sys.dem.particles().v[0][0];
    assert!(v < sys.units().velocity_to_m_s(0.02));
}

#[test]
fn fluid_plus_grain_momentum_is_conserved() {
    check(Case::Plain);
}

#[test]
fn momentum_is_conserved_with_shan_chen_wetting_grain() {
    check(Case::Wetting);
}

#[test]
fn momentum_is_conserved_with_a_bubble_at_a_neutral_grain() {
    check(Case::NeutralBubble);
}

#[test]
fn momentum_is_conserved_with_a_gas_bubble_at_a_grain() {
    let sys = closed_box(Case::GasBubble);
    assert!(sys.fluid.gas_mass() > 10.0, "the bubble holds gas");
    check(Case::GasBubble);
}

/// The same bubble case with one and with three threads: the neutral walls' ψ and the
/// Shan–Chen pass are summed plane by plane in a fixed order, so the grain and the fluid
/// come out bit for bit the same.
#[test]
fn the_bubble_case_does_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let mut sys = closed_box(Case::NeutralBubble);
                for _ in 0..60 {
                    sys.step().unwrap();
                }
                let p = sys.dem.particles();
                (sys.total_momentum_lu(), p.x[0], p.v[0], p.w[0])
            })
    };
    let (a, b) = (run(1), run(3));
    let bits = |v: [f64; 3]| v.map(f64::to_bits);
    assert_eq!(bits(a.0), bits(b.0), "momentum {:?} vs {:?}", a.0, b.0);
    assert_eq!(bits(a.1), bits(b.1), "position");
    assert_eq!(bits(a.2), bits(b.2), "velocity");
    assert_eq!(bits(a.3), bits(b.3), "spin");
}
