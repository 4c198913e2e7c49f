//! Invariant: a coupled system (fluid with Shan–Chen, grains moving through a periodic box)
//! saved after A LBM steps and loaded into a freshly constructed system continues bit for
//! bit like the original: after B more steps the fluid, the grains and the coupling (map,
//! solid nodes, held forces, mass ledger) are the same, byte for byte. The fresh system may
//! be built with the original grains or with none.

use quicksand_coupling::{CoupledSystem, CouplingParams, FluidGravity, LatticeFrame};
use quicksand_dem::{Dem, DemParams, Domain, Particles};
use quicksand_lbm::units::{Units, UnitsParams};
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, ShanChen, D3Q15};
use quicksand_report::codec::{Decoder, Encoder};

const N: usize = 20;
const RHO_L: f64 = 2.0;

fn units() -> Units {
    Units::from_tau(
        &UnitsParams {
            dx_m: 5e-4,
            nu_m2_s: 5e-3,
            rho_liquid_kg_m3: 1000.0,
            rho_liquid_lattice: RHO_L,
            g_level: 1.0,
        },
        1.0,
    )
    .unwrap()
}

fn system(with_grains: bool) -> CoupledSystem<D3Q15, f64> {
    let units = units();
    let l = units.length_to_m(N as f64);
    let v = units.velocity_to_m_s(0.02);
    let mut p = Particles::new();
    if with_grains {
        for (k, (x, vel)) in [
            ([0.25, 0.5, 0.45], [v, 0.5 * v, -0.3 * v]),
            ([0.7, 0.2, 0.5], [-0.5 * v, v, 0.2 * v]),
            ([0.6, 0.75, 0.2], [0.3 * v, -0.2 * v, v]),
        ]
        .into_iter()
        .enumerate()
        {
            p.push_sphere(
                x.map(|c| c * l),
                vel,
                units.length_to_m(2.6 + 0.2 * k as f64),
                2650.0,
            )
            .unwrap();
            p.w[k] = [0.0, 0.01 / units.dt_s(), 0.005 / units.dt_s()];
        }
    }
    let dem = Dem::new(
        p,
        Vec::new(),
        Domain {
            lo: [0.0; 3],
            hi: [l; 3],
            periodic: [true; 3],
        },
        DemParams {
            dt_s: units.dt_s() / 3.0,
            gravity_m_s2: [0.0; 3],
            buoyancy_fluid_density_kg_m3: units.density_to_kg_m3(RHO_L),
            skin_m: Some(units.length_to_m(1.0)),
            ..Default::default()
        },
    )
    .unwrap();
    let mut fluid = Fluid::<D3Q15, f64>::new(
        Grid::new(N, N, N),
        FluidParams {
            collision: Collision::Bgk { tau: 1.0 },
            forcing: Forcing::Guo,
            shan_chen: Some(ShanChen::exponential(-5.2, 1.5)),
            accel: [0.0; 3],
            top_density: None,
        },
    )
    .unwrap();
    let c = N as f64 / 2.0;
    // A vapour bubble, so that refilled nodes see both phases.
    fluid.init_with(|x, y, z| {
        let r2 = (x as f64 - c).powi(2) + (y as f64 - 2.0).powi(2) + (z as f64 - c).powi(2);
        (if r2 < 12.0 { 0.15 } else { RHO_L }, [0.0; 3])
    });
    CoupledSystem::new(
        fluid,
        dem,
        units,
        LatticeFrame::default(),
        FluidGravity::Off,
        RHO_L,
        CouplingParams::default(),
    )
    .unwrap()
}

fn run(s: &mut CoupledSystem<D3Q15, f64>, steps: usize) {
    for k in 0..steps {
        if k % 5 == 4 {
            s.step_with_moments().unwrap();
        } else {
            s.step().unwrap();
        }
    }
}

fn bytes(s: &CoupledSystem<D3Q15, f64>) -> Vec<u8> {
    let mut e = Encoder::new();
    s.save_state(&mut e);
    e.into_bytes()
}

fn resume(with_grains: bool) {
    let mut a = system(true);
    run(&mut a, 30);
    let saved = bytes(&a);
    let covered_at_save = a.coupling().ledger().covered_nodes;
    run(&mut a, 30);
    let x = bytes(&a);

    let mut b = system(with_grains);
    let mut dec = Decoder::new(&saved);
    b.load_state(&mut dec).unwrap();
    dec.finish().unwrap();
    assert_eq!(b.steps(), 30);
    assert_eq!(b.coupling().len(), 3);
    run(&mut b, 30);
    let y = bytes(&b);
    assert!(
        x == y,
        "resumed coupled system differs from the uninterrupted one"
    );
    assert_eq!(a.coupling().forces(), b.coupling().forces());
    assert_eq!(a.fluid.density(), b.fluid.density());
    // The grains moved across nodes after the save.
    let covered = a.coupling().ledger().covered_nodes;
    assert!(
        covered > covered_at_save,
        "covered {covered_at_save} -> {covered}"
    );
}

#[test]
fn resumed_coupled_system_is_bit_identical() {
    resume(true);
}

#[test]
fn resume_into_a_system_built_without_grains_is_bit_identical() {
    resume(false);
}

#[test]
fn other_coupled_configuration_is_refused() {
    let saved = bytes(&system(true));
    // Same fluid and grain parameters, another coupling parameter.
    let CoupledSystem { fluid, dem, .. } = system(false);
    let mut b = CoupledSystem::new(
        fluid,
        dem,
        units(),
        LatticeFrame::default(),
        FluidGravity::Off,
        RHO_L,
        CouplingParams {
            fallback_density: 0.5,
            ..CouplingParams::default()
        },
    )
    .unwrap();
    let e = b.load_state(&mut Decoder::new(&saved)).unwrap_err();
    assert!(e.to_string().contains("coupled configuration"), "{e}");
    system(false).load_state(&mut Decoder::new(&saved)).unwrap();
}
