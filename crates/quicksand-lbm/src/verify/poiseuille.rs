//! Plane Poiseuille flow driven by a body force g between two halfway bounce-back walls.
//!
//! Walls are the solid layers z = 0 and z = nz − 1, so the walls sit at z = ½ and
//! z = nz − 3/2 and the channel width is H = nz − 2. Steady state:
//! u_x(z) = g/(2ν) (z − ½)(nz − 3/2 − z), ν = c_s² (τ − ½).
//! With TRT and Λ = 3/16 the discrete steady state is this parabola exactly (Ginzburg &
//! d'Humières 2003, Phys. Rev. E 68, 066614); BGK's wall slip makes the error O(1/H²).
//!
//! With f32 storage the steady state is not reached: the flow stops developing once its
//! per-step change is below half the spacing of the stored populations, at a relative
//! L2 error below [`stagnation_bound`] (∝ ε H²/ν; measured 3e-7 … 4e-4 at H = 8 … 16,
//! τ = 0.6 … 3, against bounds 9e-6 … 9e-4).

use quicksand_report::Report;

use crate::boundary::FLUID;
use crate::collision::Collision;
use crate::error::LbmError;
use crate::fluid::{Fluid, FluidParams};
use crate::forcing::Forcing;
use crate::grid::Grid;
use crate::lattice::{Lattice, LatticeKind, CS2};
use crate::real::{Precision, Real};

/// Inputs of the Poiseuille case.
#[derive(Debug, Clone, Copy)]
pub struct PoiseuilleInput {
    pub collision: Collision,
    /// Channel width H in nodes.
    pub n: usize,
    pub lattice: LatticeKind,
    /// Storage of the populations (f32: moments and forces in f64, the relaxation in f32).
    pub precision: Precision,
    /// Peak velocity aimed at (sets g).
    pub u_max: f64,
}

/// Relative L2 error of the steady profile against the parabola, and the steps taken,
/// with the populations stored as `T`.
pub fn l2_error<L: Lattice, T: Real>(inp: &PoiseuilleInput) -> Result<(f64, u64), LbmError> {
    if inp.n < 4 {
        return Err(LbmError::invalid(
            "n",
            inp.n,
            ">= 4 nodes across the channel",
        ));
    }
    let h = inp.n as f64;
    let nz = inp.n + 2;
    let tau = inp.collision.tau();
    let nu = CS2 * (tau - 0.5);
    let g = 8.0 * nu * inp.u_max / (h * h);
    let params = FluidParams {
        collision: inp.collision,
        forcing: Forcing::Guo,
        shan_chen: None,
        accel: [g, 0.0, 0.0],
        top_density: None,
    };
    let grid = Grid::new(3, 1, nz);
    let mut fl = Fluid::<L, T>::new(grid, params)?;
    for x in 0..3 {
        fl.set_solid(grid.idx(x, 0, 0), 0);
        fl.set_solid(grid.idx(x, 0, nz - 1), 0);
    }
    let exact = |z: usize| g / (2.0 * nu) * (z as f64 - 0.5) * (nz as f64 - 1.5 - z as f64);
    // Diffusive time H²/ν; run until the profile stops changing at round-off level.
    let t_diff = h * h / nu;
    let max_steps = (60.0 * t_diff) as u64 + 1000;
    let mut prev = vec![0.0; nz];
    let mut steps = 0;
    loop {
        for _ in 0..100 {
            fl.step();
        }
        fl.step_with_moments();
        steps += 101;
        let u: Vec<f64> = (0..nz)
            .map(|z| fl.velocity()[grid.idx(1, 0, z)][0])
            .collect();
        let change = u
            .iter()
            .zip(&prev)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        prev = u;
        if change < 1e-15 * inp.u_max || steps > max_steps {
            break;
        }
    }
    let (mut num, mut den) = (0.0, 0.0);
    for (z, &uz) in prev.iter().enumerate().take(nz - 1).skip(1) {
        debug_assert_eq!(fl.owner()[grid.idx(1, 0, z)], FLUID);
        let e = exact(z);
        num += (uz - e).powi(2);
        den += e * e;
    }
    Ok(((num / den).sqrt(), steps))
}

/// Relative L2 error at which the approach to the steady profile stops with populations
/// stored at machine epsilon ε: 3ε H² / (32 π² ν u_max).
///
/// Round to nearest drops any change of a stored population smaller than half its
/// spacing. Near the steady state what is left of the start-up is the slowest mode, a
/// half sine of amplitude δu across the channel (k = π/H), which decays by ν k² δu per
/// step and changes each moving population by 3 w_i ν k² δu (the equilibrium's linear
/// term). An axis population of D3Q15 (w = 1/9 ∈ [2⁻⁴, 2⁻³), spacing ε/16) freezes when
/// ν k² δu / 3 < ε/32; the diagonal ones (w = 1/72, spacing ε/128) and those of D3Q19
/// (1/18 and 1/36) give the same threshold, as their spacing scales with w. So the flow
/// freezes at δu = 3ε/(32 ν k²), and δu/u_max is the relative L2 error (a half sine and
/// the parabola of the same peak have rms values within 4 %). For f32 at H = 16, τ = 0.8
/// this is 2.9e-4; for f64 5e-13, below the 1e-10 of the f64 check.
pub fn stagnation_bound(precision: Precision, n: usize, tau: f64, u_max: f64) -> f64 {
    let h = n as f64;
    let nu = CS2 * (tau - 0.5);
    3.0 * precision.epsilon() * h * h / (32.0 * std::f64::consts::PI.powi(2) * nu * u_max)
}

/// The `verify poiseuille` case. TRT must be exact to round-off (≤ 1e-10 with f64
/// storage; with f32, within [`stagnation_bound`]); BGK must converge at second order
/// between H = n and H = 2n.
pub fn run(inp: &PoiseuilleInput) -> Result<Report, LbmError> {
    inp.collision.validate()?;
    let mut r = Report::new("poiseuille");
    r.input("collision", inp.collision.name())
        .input("tau", inp.collision.tau())
        .input("n", inp.n as u64)
        .input("lattice", inp.lattice.name())
        .input("precision", inp.precision.name())
        .input("u_max", inp.u_max)
        .input("forcing", "guo");
    if let Collision::Trt { magic, .. } = inp.collision {
        r.input("magic", magic);
    }
    let (err, steps) = crate::with_lattice!(inp.lattice, L => crate::with_real!(inp.precision, T => l2_error::<L, T>(inp)?));
    let floor = stagnation_bound(inp.precision, inp.n, inp.collision.tau(), inp.u_max);
    r.metric("steps", steps).metric("stagnation_bound", floor);
    match inp.collision {
        Collision::Trt { magic, .. } if (magic - 3.0 / 16.0).abs() < 1e-15 => {
            r.reference("l2_error", 0.0);
            match inp.precision {
                Precision::F64 => {
                    r.check_max("l2_error", err, 1e-10);
                    r.why("TRT with Λ = 3/16 reproduces the parabola exactly; 1e-10 allows round-off of the f64 steady state");
                }
                Precision::F32 => {
                    r.check_max("l2_error", err, floor);
                    r.why("TRT with Λ = 3/16 reproduces the parabola exactly, but with f32 storage the flow stops developing once its per-step change is below half the spacing of the stored populations: the error is bounded by the stagnation estimate 3ε H²/(32 π² ν u_max) (ε = 2⁻²³), not by 1e-10");
                }
            }
        }
        _ => {
            let fine = PoiseuilleInput {
                n: 2 * inp.n,
                ..*inp
            };
            let (err2, _) = crate::with_lattice!(inp.lattice, L => crate::with_real!(inp.precision, T => l2_error::<L, T>(&fine)?));
            let order = (err / err2).log2();
            r.metric("l2_error", err).metric("l2_error_fine", err2);
            r.check_range("order", order, 1.8, 2.2);
            r.reference("order", 2.0);
            r.metric(
                "stagnation_bound_fine",
                stagnation_bound(inp.precision, fine.n, inp.collision.tau(), inp.u_max),
            );
            r.why("halfway bounce-back with BGK is second order: the L2 error must fall by 4 (order 2 ± 0.2) from H = n to 2n; the storage's stagnation_bound (∝ ε H²/ν) must be well below both errors for the order to show (with f32 it is not at H ≥ 32 and τ near 0.8)");
        }
    }
    Ok(r)
}
