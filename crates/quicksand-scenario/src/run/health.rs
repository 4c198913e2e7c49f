//! Instability checks of a running scenario (SPEC §8): a run that goes wrong stops with
//! the step, the place and the quantity, before the bad state reaches a checkpoint.
//!
//! Checked, in this order (the first failure is reported):
//! - fluid: density finite and positive, velocity finite, lattice Mach number
//!   |u|/c_s ≤ `run.mach_limit` at every fluid node (ρ and u of the last step with moments);
//! - grains: position and velocity finite, centre between the floor (z = 0) and the top
//!   fluid layer (z = (n_z − 3/2) δx): a grain outside has left the box;
//! - grains: total kinetic energy finite and at most [`KE_FACTOR`] times an energy the
//!   deposit cannot exceed physically — all its grains falling through the whole box
//!   height and moving at the peak base velocity, Σ m (g_model H + ½ v_max²).

use quicksand_coupling::CoupledSystem;
use quicksand_lbm::boundary::FLUID;
use quicksand_lbm::lattice::CS2;
use quicksand_lbm::{Lattice, Real};

/// Margin on the physical bound of the grains' kinetic energy.
pub const KE_FACTOR: f64 = 10.0;

/// The limits of a run, from its configuration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub mach: f64,
    /// Highest grain centre, model m (the top fluid layer).
    pub z_max_m: f64,
    /// Model m/s² (N g).
    pub g_model_m_s2: f64,
    /// Peak base velocity, m/s.
    pub v_base_max_m_s: f64,
}

/// What a healthy check measured.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Health {
    /// Largest lattice Mach number in the fluid.
    pub mach: f64,
    /// Kinetic energy of the grains, J (model).
    pub kinetic_energy_j: f64,
}

/// Checks the fluid (as of the last step with moments) and the grains; `Err` names the
/// quantity, its value and where.
pub(crate) fn check<L: Lattice, T: Real>(
    sys: &CoupledSystem<L, T>,
    lim: &Limits,
) -> Result<Health, String> {
    let grid = sys.fluid.grid();
    let rho = sys.fluid.density();
    let owner = sys.fluid.owner();
    let dx_mm = sys.units().dx_m() * 1e3;
    let at = |id: usize| {
        let [x, y, z] = grid.coords(id);
        format!(
            "node ({x}, {y}, {z}), {:.2} mm above the floor",
            (z as f64 - 0.5) * dx_mm
        )
    };
    let mut mach: f64 = 0.0;
    let mut mach_at = 0usize;
    for (id, (&r, u)) in rho.iter().zip(sys.fluid.velocity()).enumerate() {
        if owner[id] != FLUID {
            continue;
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(format!("fluid density {r} at {}", at(id)));
        }
        let m = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt() / CS2.sqrt();
        if !m.is_finite() {
            return Err(format!("fluid velocity {u:?} (lattice) at {}", at(id)));
        }
        if m > mach {
            mach = m;
            mach_at = id;
        }
    }
    if mach > lim.mach {
        return Err(format!(
            "lattice Mach number {} > run.mach_limit = {} at {}, density {:.4}",
            significant(mach),
            lim.mach,
            at(mach_at),
            rho[mach_at]
        ));
    }
    let p = sys.dem.particles();
    let mut bound = 0.0;
    for i in 0..p.len() {
        let (x, v) = (p.x[i], p.v[i]);
        if !x.iter().chain(&v).all(|c| c.is_finite()) {
            return Err(format!(
                "grain {} (id {}) has position {x:?} m, velocity {v:?} m/s",
                i, p.id[i]
            ));
        }
        if x[2] < 0.0 || x[2] > lim.z_max_m {
            return Err(format!(
                "grain {} (id {}) left the box: centre at z = {:.3} mm, the box holds 0 to {:.3} mm \
                 (x = {:.3} mm, y = {:.3} mm, velocity {v:?} m/s)",
                i,
                p.id[i],
                x[2] * 1e3,
                lim.z_max_m * 1e3,
                x[0] * 1e3,
                x[1] * 1e3,
            ));
        }
        bound += p.mass[i] * (lim.g_model_m_s2 * lim.z_max_m + 0.5 * lim.v_base_max_m_s.powi(2));
    }
    let ke = sys.dem.kinetic_energy();
    if !(ke.is_finite() && ke <= KE_FACTOR * bound) {
        let fastest = (0..p.len())
            .max_by(|&a, &b| speed(p.v[a]).total_cmp(&speed(p.v[b])))
            .map(|i| {
                format!(
                    "; fastest grain {} at ({:.3}, {:.3}, {:.3}) mm, {:.4} m/s",
                    i,
                    p.x[i][0] * 1e3,
                    p.x[i][1] * 1e3,
                    p.x[i][2] * 1e3,
                    speed(p.v[i])
                )
            })
            .unwrap_or_default();
        return Err(format!(
            "grain kinetic energy {ke:.4e} J exceeds {KE_FACTOR} × {bound:.4e} J (all grains falling \
             through the box and moving at the peak base velocity){fastest}"
        ));
    }
    Ok(Health {
        mach,
        kinetic_energy_j: ke,
    })
}

/// Four significant digits, without an exponent where that is readable.
fn significant(x: f64) -> String {
    if x.abs() >= 0.01 {
        format!("{x:.4}")
    } else {
        format!("{x:.3e}")
    }
}

fn speed(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

#[cfg(test)]
mod tests {
    //! Each failure class is caught and named: a NaN density, grains below the floor or
    //! above the fluid, runaway kinetic energy, Mach above the limit; a quiet box passes.

    use super::*;
    use crate::config::{builtin, derived};
    use crate::run::setup::{self, FluidState};
    use quicksand_coupling::FluidGravity;
    use quicksand_dem::Particles;
    use quicksand_lbm::D3Q15;

    /// A box of fluid at rest with one grain resting 4 mm above the floor.
    fn system() -> (CoupledSystem<D3Q15, f64>, Limits, u32) {
        let mut cfg = builtin::demo(1.0);
        cfg.domain.nodes = [22, 22, 48];
        cfg.grains.count = 1;
        let d = derived::derive(&cfg).unwrap();
        let fs = FluidState {
            rho_liquid: d.rho_liquid_lattice,
            rho_vapor: d.rho_vapor_lattice,
            surface_tension_lu: 0.0,
            rho_top: d.rho_liquid_lattice,
            rho_wall: d.rho_liquid_lattice,
        };
        let units = derived::units(&cfg, fs.rho_liquid).unwrap();
        let mut p = Particles::new();
        p.push_sphere([9e-3, 9e-3, 4e-3], [0.0; 3], 3e-3, 2650.0)
            .unwrap();
        let dem = setup::grain_solver(&cfg, &d, FluidGravity::Off, p).unwrap();
        let pot = derived::potential(&cfg);
        let (mut sys, base) =
            setup::coupled::<D3Q15, f64>(&cfg, &units, &fs, pot, dem, FluidGravity::Off).unwrap();
        sys.step_with_moments().unwrap();
        let lim = Limits {
            mach: 0.5,
            z_max_m: (48.0 - 1.5) * cfg.domain.dx_m,
            g_model_m_s2: 30.0 * quicksand_dem::G0,
            v_base_max_m_s: d.base_velocity_max_m_s,
        };
        (sys, lim, base)
    }

    #[test]
    fn a_quiet_box_passes() {
        let (sys, lim, _) = system();
        let h = check(&sys, &lim).unwrap();
        assert!(h.mach < 0.01 && h.kinetic_energy_j.is_finite(), "{h:?}");
    }

    /// A NaN spreads to the neighbours' velocities through the Shan–Chen force within the
    /// step, so the first node named may be a neighbour, with its velocity.
    #[test]
    fn nan_is_named_with_its_node() {
        let (mut sys, lim, _) = system();
        let id = sys.fluid.grid().idx(3, 4, 30);
        sys.fluid.set_population(0, id, f64::NAN);
        sys.step_with_moments().unwrap();
        let e = check(&sys, &lim).unwrap_err();
        assert!(
            e.contains("NaN") && e.contains("at node (") && e.contains("above the floor"),
            "{e}"
        );
    }

    #[test]
    fn mach_above_the_limit_is_named() {
        let (mut sys, mut lim, base) = system();
        // The floor slides at 0.05 lattice units (Mach 0.087 next to it).
        sys.fluid.set_body_motion(
            base,
            quicksand_lbm::boundary::BodyMotion {
                velocity: [0.05, 0.0, 0.0],
                ..quicksand_lbm::boundary::BodyMotion::STATIC
            },
        );
        sys.step_with_moments().unwrap();
        lim.mach = 0.02;
        let e = check(&sys, &lim).unwrap_err();
        assert!(
            e.contains("lattice Mach number") && e.contains("run.mach_limit"),
            "{e}"
        );
    }

    #[test]
    fn grains_leaving_the_box_are_named() {
        for z in [-1e-3, 0.05, f64::NAN] {
            let (mut sys, lim, _) = system();
            sys.dem.state_mut().particles.x[0][2] = z;
            let e = check(&sys, &lim).unwrap_err();
            assert!(e.contains("grain 0 (id 0)"), "{z}: {e}");
            if z.is_finite() {
                assert!(e.contains("left the box"), "{z}: {e}");
            }
        }
    }

    #[test]
    fn runaway_kinetic_energy_is_named() {
        let (mut sys, lim, _) = system();
        sys.dem.state_mut().particles.v[0] = [300.0, 0.0, 0.0];
        let e = check(&sys, &lim).unwrap_err();
        assert!(
            e.contains("grain kinetic energy") && e.contains("fastest grain 0"),
            "{e}"
        );
    }
}
