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
            "lattice Mach number {mach:.3} > run.mach_limit = {} at {}, density {:.4}",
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

fn speed(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}
