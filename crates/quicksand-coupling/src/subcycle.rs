//! Subcycling (paper §2.3; SPEC §2.5): δt_LBM = N_sub δt_DEM with N_sub an integer; the
//! hydrodynamic forces and torques of one LBM step, converted to model units by
//! [`Units`], are held constant over the N_sub DEM steps (they sit in the DEM's external
//! slot, apart from the contact forces, so the DEM integrates only its own state).

use quicksand_dem::Dem;
use quicksand_lbm::units::Units;

use crate::coupling::GrainForce;
use crate::error::CouplingError;

/// Velocities and angular velocities of every grain (model units).
pub type GrainMotions = (Vec<[f64; 3]>, Vec<[f64; 3]>);

/// The number of DEM steps per LBM step, checked against the two time steps.
pub fn substeps(units: &Units, dem_dt_s: f64) -> Result<usize, CouplingError> {
    let r = units.dt_s() / dem_dt_s;
    let n = r.round();
    if !(n >= 1.0 && (r - n).abs() <= 1e-9 * r) {
        return Err(CouplingError::invalid(
            "dt_lbm / dt_dem",
            r,
            "a positive integer N_sub (δt_LBM = N_sub δt_DEM)",
        ));
    }
    Ok(n as usize)
}

/// The DEM time step that gives `n_sub` sub-steps per LBM step, s.
pub fn dem_dt_s(units: &Units, n_sub: usize) -> f64 {
    units.dt_s() / n_sub as f64
}

/// Writes the lattice forces into the DEM's external slot (N, N·m) and runs `n_sub` steps.
///
/// With `drag_lu` (per grain [ζ_t, ζ_r], lattice units; see
/// [`crate::CouplingParams::implicit_drag`]) the slot holds F + ζ_t v₀ and T + ζ_r ω₀, v₀
/// and ω₀ the grain's motion now (the one the fluid step used), and the DEM subtracts
/// ζ_t v and ζ_r ω implicitly; without it the drag is zero and F, T are held constant.
/// With `prev_motion` (the grains' v and ω at the start of the previous step) the slot
/// also holds the added-mass compensation m_v (v₀ − v₋₁)/δt_LBM and I_v (ω₀ − ω₋₁)/δt_LBM
/// for the grains' virtual masses ([`crate::CouplingParams::virtual_mass_coefficient`]).
/// With `mean` the sub-steps run one at a time and `mean` receives each grain's v and ω
/// averaged over the ends of the N_sub sub-steps (model units) — the motion the fluid's
/// bounce-back of this step then uses (see [`crate::CouplingParams::implicit_drag`]).
pub fn run(
    dem: &mut Dem,
    units: &Units,
    forces_lu: &[GrainForce],
    drag_lu: Option<&[[f64; 2]]>,
    prev_motion: Option<&GrainMotions>,
    n_sub: usize,
    mean: Option<&mut GrainMotions>,
) -> Result<(), CouplingError> {
    // ζ_lu (force_lu per velocity_lu) → N per m/s, and torque_lu per rad/step → N·m per rad/s.
    let zt = units.force_to_n(1.0) * units.velocity_to_lu(1.0);
    let zr = units.torque_to_n_m(1.0) * units.time_to_s(1.0);
    let dt = units.dt_s();
    let (v0, w0, mv): (Vec<_>, Vec<_>, Vec<_>) = {
        let p = dem.particles();
        (p.v.clone(), p.w.clone(), p.virtual_mass.clone())
    };
    let (fe, te, dg) = dem.external_with_drag_mut();
    for (p, f) in forces_lu.iter().enumerate() {
        fe[p] = f.force.map(|v| units.force_to_n(v));
        te[p] = f.torque.map(|v| units.torque_to_n_m(v));
        dg[p] = [0.0; 2];
        if let Some(d) = drag_lu {
            let z = [d[p][0] * zt, d[p][1] * zr];
            for c in 0..3 {
                fe[p][c] += z[0] * v0[p][c];
                te[p][c] += z[1] * w0[p][c];
            }
            dg[p] = z;
        }
        if let Some((pv, pw)) = prev_motion {
            let [m, i] = mv[p];
            if m != 0.0 || i != 0.0 {
                for c in 0..3 {
                    fe[p][c] += m * (v0[p][c] - pv[p][c]) / dt;
                    te[p][c] += i * (w0[p][c] - pw[p][c]) / dt;
                }
            }
        }
    }
    let Some((mv, mw)) = mean else {
        dem.step_n(n_sub)?;
        return Ok(());
    };
    let n = forces_lu.len();
    mv.clear();
    mv.resize(n, [0.0; 3]);
    mw.clear();
    mw.resize(n, [0.0; 3]);
    let share = 1.0 / n_sub as f64;
    for _ in 0..n_sub {
        // Bit-identical to one call of step_n(n_sub) (Dem::step_n).
        dem.step_n(1)?;
        let p = dem.particles();
        for i in 0..n {
            for c in 0..3 {
                mv[i][c] += share * p.v[i][c];
                mw[i][c] += share * p.w[i][c];
            }
        }
    }
    Ok(())
}
