//! A light grain a few nodes across, released with a velocity in fluid at rest: with the
//! explicit momentum exchange (the force of one LBM step, computed at the step's start
//! velocity, held over the DEM sub-steps) its velocity overshoots and oscillates with
//! growing amplitude once ζ_t δt/m is of order one (Ladd & Verberg 2001, §4.3); with the
//! Ladd drag applied implicitly (`CouplingParams::implicit_drag`) it decays as a sphere
//! in a viscous fluid does, monotonically and without changing sign.

use quicksand_coupling::{CoupledSystem, CouplingParams, FluidGravity, LatticeFrame};
use quicksand_dem::{Dem, DemParams, Domain, Particles};
use quicksand_lbm::units::{Units, UnitsParams};
use quicksand_lbm::{Collision, Fluid, FluidParams, Forcing, Grid, D3Q15};

const N: usize = 24;

/// A grain of radius 2.6 nodes and density `ratio` × the fluid's, moving at 0.01 lu.
fn system(ratio: f64, implicit_drag: bool) -> CoupledSystem<D3Q15, f64> {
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
    let mut p = Particles::new();
    p.push_sphere(
        [0.5 * l; 3],
        [units.velocity_to_m_s(0.01), 0.0, 0.0],
        units.length_to_m(2.6),
        1000.0 * ratio,
    )
    .unwrap();
    let dem = Dem::new(
        p,
        Vec::new(),
        Domain {
            lo: [0.0; 3],
            hi: [l; 3],
            periodic: [true; 3],
        },
        DemParams {
            dt_s: units.dt_s() / 40.0,
            gravity_m_s2: [0.0; 3],
            // Weightless (fluid gravity "on" with g = 0), so the DEM accepts ρ_s < ρ_f.
            buoyancy_fluid_density_kg_m3: 0.0,
            ..Default::default()
        },
    )
    .unwrap();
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
    fluid.init_with(|_, _, _| (1.0, [0.0; 3]));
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

/// The grain's x velocity (lattice units) over `steps` steps; stops early if it exceeds
/// 10× the start (diverged).
fn history(sys: &mut CoupledSystem<D3Q15, f64>, steps: usize) -> Vec<f64> {
    let mut v = Vec::new();
    for _ in 0..steps {
        if sys.step().is_err() {
            break;
        }
        let vx = sys.units().velocity_to_lu(sys.dem.particles().v[0][0]);
        v.push(vx);
        if vx.is_nan() || vx.abs() >= 0.1 {
            break;
        }
    }
    v
}

fn zeta_dt_over_m(sys: &CoupledSystem<D3Q15, f64>) -> f64 {
    let m = sys.units().mass_to_lu(sys.dem.particles().mass[0]);
    sys.coupling().drag()[0][0] / m
}

#[test]
fn light_grain_is_stable_with_the_implicit_drag_only() {
    // ρ_s/ρ_f = 0.3 puts the grain in the unstable regime of the explicit update.
    let ratio = 0.3;
    let mut exp = system(ratio, false);
    let ve = history(&mut exp, 60);
    let mut imp = system(ratio, true);
    let vi = history(&mut imp, 60);
    let z = zeta_dt_over_m(&imp);
    // The regime: ζ_t δt/m above 2, where explicit Euler on the drag alone diverges.
    assert!(z > 2.0, "ζ_t δt/m = {z}");
    // Explicit: the velocity changes sign every step and grows past 5× its start.
    let flips = ve.windows(2).filter(|w| w[0] * w[1] < 0.0).count();
    let peak = ve.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(
        flips >= 2 && peak > 0.05,
        "explicit: {flips} sign changes, peak {peak}: {ve:?}"
    );
    // Implicit: all 60 steps, never reversed, never above the start, and decaying: the
    // envelope of the last 10 steps below a fifth of the first 10's (a viscous sphere
    // loses its momentum to the fluid on the time scale R²/ν ≈ 40 steps here; the
    // step-to-step ripple is the fluid's delayed return of the reflected momentum).
    assert_eq!(vi.len(), 60, "{vi:?}");
    assert!(vi.iter().all(|&v| v > 0.0 && v < 0.01), "{vi:?}");
    let env = |s: &[f64]| s.iter().copied().fold(0.0, f64::max);
    assert!(env(&vi[50..]) < 0.2 * env(&vi[..10]), "{vi:?}");
}
