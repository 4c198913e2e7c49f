//! Decay of the 3-D Taylor–Green vortex u = U (sin kx cos ky cos kz, −cos kx sin ky cos kz, 0)
//! in a periodic cube of side n, k = 2π/n. At low Reynolds number every component obeys
//! the diffusion equation with |k|² = 3k², so the mode amplitude decays as
//! exp(−3 ν k² t): the measured ν is compared with ν = c_s²(τ − ½).

use quicksand_report::Report;

use crate::collision::Collision;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidParams};
use crate::grid::Grid;
use crate::lattice::{Lattice, LatticeKind, CS2};
use crate::real::{Precision, Real};

#[derive(Debug, Clone, Copy)]
pub struct TaylorGreenInput {
    pub tau: f64,
    pub n: usize,
    pub lattice: LatticeKind,
    /// Storage of the populations (f32: moments and forces in f64, the relaxation in f32).
    pub precision: Precision,
    /// Initial amplitude (lattice units); small, so that the flow is viscous.
    pub u0: f64,
}

fn amplitude<L: Lattice, T: Real>(fl: &Fluid<L, T>, grid: Grid, k: f64) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for z in 0..grid.nz {
        for y in 0..grid.ny {
            for x in 0..grid.nx {
                let (xf, yf, zf) = (x as f64 * k, y as f64 * k, z as f64 * k);
                let m = [
                    xf.sin() * yf.cos() * zf.cos(),
                    -xf.cos() * yf.sin() * zf.cos(),
                ];
                let u = fl.velocity()[grid.idx(x, y, z)];
                num += u[0] * m[0] + u[1] * m[1];
                den += m[0] * m[0] + m[1] * m[1];
            }
        }
    }
    num / den
}

/// Measured kinematic viscosity (lattice units) from the decay between two times, with
/// the populations stored as `T`.
pub fn measured_nu<L: Lattice, T: Real>(inp: &TaylorGreenInput) -> Result<f64, LbmError> {
    if inp.n < 8 {
        return Err(LbmError::invalid("n", inp.n, ">= 8"));
    }
    let grid = Grid::new(inp.n, inp.n, inp.n);
    let mut fl = Fluid::<L, T>::new(grid, FluidParams::bgk(inp.tau))?;
    let k = 2.0 * std::f64::consts::PI / inp.n as f64;
    let u0 = inp.u0;
    fl.init_with(|x, y, z| {
        let (xf, yf, zf) = (x as f64 * k, y as f64 * k, z as f64 * k);
        let p = u0 * u0 / 16.0 * ((2.0 * xf).cos() + (2.0 * yf).cos()) * ((2.0 * zf).cos() + 2.0);
        (
            1.0 + p / CS2,
            [
                u0 * xf.sin() * yf.cos() * zf.cos(),
                -u0 * xf.cos() * yf.sin() * zf.cos(),
                0.0,
            ],
        )
    });
    let nu = CS2 * (inp.tau - 0.5);
    // Skip the initial adjustment of the non-equilibrium part (a few relaxation times),
    // then measure over about one e-folding of the amplitude.
    let t_decay = 1.0 / (3.0 * nu * k * k);
    let t1 = (5.0 * inp.tau).ceil() as u64 + 10;
    let t2 = t1 + t_decay.ceil() as u64;
    let mut a1 = 0.0;
    for t in 1..=t2 {
        if t == t1 || t == t2 {
            fl.step_with_moments();
            if t == t1 {
                a1 = amplitude(&fl, grid, k);
            }
        } else {
            fl.step();
        }
    }
    let a2 = amplitude(&fl, grid, k);
    Ok(-(a2 / a1).ln() / (3.0 * k * k * (t2 - t1) as f64))
}

/// The `verify taylor-green` case: ν within 1 %.
pub fn run(inp: &TaylorGreenInput) -> Result<Report, LbmError> {
    Collision::Bgk { tau: inp.tau }.validate()?;
    let nu = crate::with_lattice!(inp.lattice, L => crate::with_real!(inp.precision, T =>
        measured_nu::<L, T>(inp)?));
    let mut r = Report::new("taylor-green");
    r.input("tau", inp.tau)
        .input("n", inp.n as u64)
        .input("lattice", inp.lattice.name())
        .input("precision", inp.precision.name())
        .input("u0", inp.u0);
    r.input("collision", "bgk");
    r.check_relative("nu", nu, CS2 * (inp.tau - 0.5), 0.01);
    r.why("BGK's viscosity is c_s²(τ − ½) up to O((k δx)²) dispersion; 1 % at n ≥ 32 (k δx ≤ 0.2)");
    Ok(r)
}
