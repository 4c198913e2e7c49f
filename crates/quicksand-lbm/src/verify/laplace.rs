//! Laplace's law for vapour bubbles in liquid: ΔP = P_in − P_out = 2σ/R in 3-D.
//!
//! Bubbles of several radii, each alone at the centre of a periodic n³ box (the paper's
//! test: 100³, density ratio about 20). P_in and P_out are the bulk pressures
//! p = c_s² ρ + (G c_s²/2) ψ² ([`crate::Fluid::pressure_of`]) of the mean densities of a
//! small core at the centre and of all the liquid farther than R0 + 3 interface widths from
//! it. R is the equimolar radius (3 V_gas/(4π))^(1/3), V_gas = Σ (ρ_out − ρ)/(ρ_out − ρ_in)
//! over all nodes. A least-squares line ΔP = a/R + b gives the slope a = 2σ, compared with σ
//! from the flat interface's pressure tensor ([`crate::verify::pressure_tensor`], Shan
//! 2008) of a slab at the same G, τ and forcing.
//!
//! The paper (Nateghi & El Shamy 2023) writes ΔP = σ/r and reports a slope of 0.095 lu;
//! it is reported beside ours, not checked (its τ and forcing are not stated).
//!
//! Each bubble starts near its equilibrium, to keep the run short: the flat slab's
//! equilibrium profile laid out radially, with its bulk densities shifted for the expected
//! Laplace pressure ΔP0 = 2σ_flat/R0 (linearised mechanical stability, δp_l/ψ_l = δp_v/ψ_v:
//! δp_v = −ΔP0 ψ_v/(ψ_l − ψ_v), δp_l = −ΔP0 ψ_l/(ψ_l − ψ_v)). Sound waves from what is left
//! of the mismatch decay on the viscous time 1/(ν k²) of the box, and the periodic images
//! focus them at the box corner, so ΔP is averaged over each interval of `check_every`
//! steps (10 samples); the run stops when the interval mean changes by less than `tol`
//! (relative) twice in a row, or at `max_steps`.

use quicksand_report::Report;
use serde_json::json;

use crate::error::LbmError;
use crate::fluid::{Fluid, FluidParams};
use crate::forcing::Forcing;
use crate::grid::Grid;
use crate::lattice::{Lattice, LatticeKind};
use crate::multiphase::eos::Potential;
use crate::real::{Precision, Real};
use crate::verify::coexistence::{self, CoexistenceInput, Slab};

/// The paper's slope of ΔP against 1/r (lattice units).
pub const PAPER_SLOPE: f64 = 0.095;

/// Margin in nodes beyond the diameter: two interface widths and some bulk liquid.
pub const BOX_MARGIN: f64 = 10.0;

/// Inputs of the Laplace case.
#[derive(Debug, Clone, PartialEq)]
pub struct LaplaceInput {
    /// Shan–Chen G. Default −5.2, the paper's: with Guo forcing at τ = 1 the simulated
    /// ρ_l/ρ_v is 22.5, the paper's "about 20" (mean field 15.8; G = −5.5 with Guo gives
    /// 40), and 2σ_flat = 0.0947 is the paper's slope 0.095.
    pub g: f64,
    pub potential: Potential,
    pub forcing: Forcing,
    pub tau: f64,
    pub lattice: LatticeKind,
    /// Storage of the populations (f32: moments and forces in f64, the relaxation in f32).
    pub precision: Precision,
    /// Box side (nodes).
    pub n: usize,
    /// Initial bubble radii (nodes).
    pub radii: Vec<f64>,
    /// Step cap per bubble.
    pub max_steps: u64,
    /// Steps per averaging interval (a multiple of 10).
    pub check_every: u64,
    /// Convergence: relative change of the interval-mean ΔP.
    pub tol: f64,
    /// Length of the flat slab used for σ_flat (nodes).
    pub slab_nz: usize,
}

impl Default for LaplaceInput {
    fn default() -> Self {
        Self {
            g: -5.2,
            potential: Potential::exponential(),
            forcing: Forcing::Guo,
            tau: 1.0,
            lattice: LatticeKind::D3Q15,
            precision: Precision::F64,
            n: 100,
            radii: vec![20.0, 25.0, 30.0, 35.0, 40.0],
            max_steps: 2000,
            check_every: 200,
            tol: 2e-3,
            slab_nz: 128,
        }
    }
}

impl LaplaceInput {
    fn slab_input(&self) -> CoexistenceInput {
        CoexistenceInput {
            g: self.g,
            potential: self.potential,
            forcing: self.forcing,
            tau: self.tau,
            lattice: self.lattice,
            precision: self.precision,
            nz: self.slab_nz,
            max_steps: 200_000,
            tol: 1e-7,
        }
    }

    /// Checks the box and radii (the fluid parameters are checked by the fluid).
    pub fn validate(&self) -> Result<(), LbmError> {
        if self.radii.len() < 3 {
            return Err(LbmError::invalid(
                "radii",
                format!("{:?}", self.radii),
                "at least 3 radii (a line through 2 points has R² = 1 by construction)",
            ));
        }
        for &r in &self.radii {
            if !(r.is_finite() && r >= 3.0) {
                return Err(LbmError::invalid(
                    "radii",
                    r,
                    ">= 3 nodes (smaller bubbles are all interface)",
                ));
            }
            if 2.0 * r + BOX_MARGIN > self.n as f64 {
                return Err(LbmError::invalid(
                    "n",
                    self.n,
                    &format!(
                        ">= 2R + {BOX_MARGIN} = {} for radius {r} (the bubble, its interface \
                         and bulk liquid must fit in the box)",
                        2.0 * r + BOX_MARGIN
                    ),
                ));
            }
        }
        if self.check_every < 10 || !self.check_every.is_multiple_of(10) {
            return Err(LbmError::invalid(
                "check_every",
                self.check_every,
                "a multiple of 10, >= 10",
            ));
        }
        if self.max_steps < self.check_every {
            return Err(LbmError::invalid(
                "max_steps",
                self.max_steps,
                &format!(">= check_every = {}", self.check_every),
            ));
        }
        Ok(())
    }
}

/// Smallest bubble radius that is stable in a closed periodic box of volume V.
///
/// At fixed total mass, growing the bubble by dV_b compresses the liquid,
/// dρ_l = (ρ_l − ρ_v) dV_b/V_l, raising p_l by (dp/dρ)_l dρ_l and p_v by ψ_v/ψ_l of that
/// (linearised mechanical stability), so ΔP = p_v − p_l falls; 2σ/R falls too, by
/// 2σ/R² dR. The bubble is stable when ΔP falls faster:
/// R⁴ > σ V_l / (2π (1 − ψ_v/ψ_l) (dp/dρ)_l (ρ_l − ρ_v)), with V_l ≈ V (conservative).
/// Below it the bubble condenses (SPEC §9). The result carries an empirical factor 1.5:
/// the start-up sound waves kick marginal bubbles over (at G = −5.2, Guo, τ = 1 in 32³ the
/// estimate is 5.7 and R0 = 8 condensed, R0 = 9 did not).
pub fn min_stable_radius(slab: &Slab, pot: &Potential, g: f64, volume: f64) -> f64 {
    let (rl, rv) = (slab.rho_liquid, slab.rho_vapor);
    let k = 1.0 - pot.psi(rv, g) / pot.psi(rl, g);
    let den = 2.0 * std::f64::consts::PI * k * pot.dp_drho(rl, g) * (rl - rv);
    1.5 * (slab.surface_tension * volume / den).powf(0.25)
}

/// One equilibrated bubble.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Bubble {
    /// Radius it started with.
    pub radius_initial: f64,
    /// Equimolar radius at the end.
    pub radius: f64,
    /// Interval means of the core and far-liquid densities.
    pub rho_in: f64,
    pub rho_out: f64,
    /// Interval mean of P_in − P_out.
    pub dp: f64,
    pub steps: u64,
    /// Relative change of the interval-mean ΔP over the last interval.
    pub rel_change: f64,
    pub converged: bool,
}

/// Normalised slab profile s(d) ∈ [0, 1] (0 vapour, 1 liquid) at signed distance d from
/// the interface, by linear interpolation of the slab's rising interface near nz/4.
fn slab_shape(slab: &Slab, d: f64) -> f64 {
    let rho = &slab.rho;
    let nz = rho.len();
    let s = |z: usize| (rho[z] - slab.rho_vapor) / (slab.rho_liquid - slab.rho_vapor);
    // Crossing of s = ½ on the rising side (z from 0 to nz/2).
    let mut zc = 0.25 * nz as f64;
    for z in 0..nz / 2 {
        let (a, b) = (s(z), s(z + 1));
        if a < 0.5 && b >= 0.5 {
            zc = z as f64 + (0.5 - a) / (b - a);
            break;
        }
    }
    let reach = 0.25 * nz as f64 - 2.0;
    let zq = zc + d.clamp(-reach, reach);
    let z0 = zq.floor() as usize;
    let t = zq - z0 as f64;
    ((1.0 - t) * s(z0) + t * s(z0 + 1)).clamp(0.0, 1.0)
}

struct Sample {
    rho_in: f64,
    rho_out: f64,
    radius: f64,
    dp: f64,
}

fn measure<L: Lattice, T: Real>(fl: &Fluid<L, T>, r_core: f64, r_far: f64) -> Sample {
    let g = fl.grid();
    let n = g.nx;
    let c = 0.5 * (n as f64 - 1.0);
    let rho = fl.density();
    let (mut s_in, mut k_in, mut s_out, mut k_out) = (0.0, 0usize, 0.0, 0usize);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let d = [x as f64 - c, y as f64 - c, z as f64 - c];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let v = rho[g.idx(x, y, z)];
                if r <= r_core {
                    s_in += v;
                    k_in += 1;
                } else if r >= r_far {
                    s_out += v;
                    k_out += 1;
                }
            }
        }
    }
    let (rho_in, rho_out) = (s_in / k_in as f64, s_out / k_out as f64);
    let v_gas: f64 = rho
        .iter()
        .map(|&r| (rho_out - r) / (rho_out - rho_in))
        .sum();
    Sample {
        rho_in,
        rho_out,
        radius: (3.0 * v_gas / (4.0 * std::f64::consts::PI)).cbrt(),
        dp: fl.pressure_of(rho_in) - fl.pressure_of(rho_out),
    }
}

/// Runs one bubble of initial radius `r0` in an n³ box to equilibrium, storing the
/// populations as `T`.
pub fn equilibrate_bubble<L: Lattice, T: Real>(
    params: &FluidParams,
    inp: &LaplaceInput,
    slab: &Slab,
    r0: f64,
) -> Result<Bubble, LbmError> {
    let sc = params
        .shan_chen
        .ok_or_else(|| LbmError::Setup("laplace needs Shan–Chen parameters".into()))?;
    let (pot, g) = (sc.potential, sc.g);
    let n = inp.n;
    let grid = Grid::new(n, n, n);
    let mut fl = Fluid::<L, T>::new(grid, *params)?;
    let (rl, rv) = (slab.rho_liquid, slab.rho_vapor);
    let (pl, pv) = (pot.psi(rl, g), pot.psi(rv, g));
    let dp0 = 2.0 * slab.surface_tension / r0;
    let rho_l = rl - dp0 * pl / (pl - pv) / pot.dp_drho(rl, g);
    let rho_v = rv - dp0 * pv / (pl - pv) / pot.dp_drho(rv, g);
    let c = 0.5 * (n as f64 - 1.0);
    fl.init_with(|x, y, z| {
        let d = [x as f64 - c, y as f64 - c, z as f64 - c];
        let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        (rho_v + (rho_l - rho_v) * slab_shape(slab, r - r0), [0.0; 3])
    });
    let w = slab.width.max(1.0);
    let r_core = (r0 - 3.0 * w).max(1.5);
    let r_far = r0 + 3.0 * w;
    let sub = inp.check_every / 10;
    let mut steps = 0u64;
    let mut prev = f64::NAN;
    let mut rel_change = f64::INFINITY;
    let mut quiet = 0;
    let mut mean = Sample {
        rho_in: rho_v,
        rho_out: rho_l,
        radius: r0,
        dp: dp0,
    };
    while steps < inp.max_steps {
        let mut acc = Sample {
            rho_in: 0.0,
            rho_out: 0.0,
            radius: 0.0,
            dp: 0.0,
        };
        for _ in 0..10 {
            for _ in 1..sub {
                fl.step();
            }
            fl.step_with_moments();
            steps += sub;
            let s = measure(&fl, r_core, r_far);
            if !(s.rho_in.is_finite() && s.rho_in > 0.0 && s.dp.is_finite()) {
                return Err(LbmError::Setup(format!(
                    "unstable: bubble R0 = {r0} after {steps} steps (ρ_in = {}, ρ_out = {}); \
                     raise τ or use a smaller |G|",
                    s.rho_in, s.rho_out
                )));
            }
            if s.rho_in > 0.5 * (rho_l + rho_v) {
                return Err(LbmError::Setup(format!(
                    "bubble R0 = {r0} condensed after {steps} steps (ρ_in = {}, ρ_out = {}): \
                     too small to be stable in a closed {n}³ box; use larger --radii",
                    s.rho_in, s.rho_out
                )));
            }
            acc.rho_in += 0.1 * s.rho_in;
            acc.rho_out += 0.1 * s.rho_out;
            acc.radius += 0.1 * s.radius;
            acc.dp += 0.1 * s.dp;
        }
        mean = acc;
        rel_change = ((mean.dp - prev) / mean.dp).abs();
        prev = mean.dp;
        quiet = if rel_change < inp.tol { quiet + 1 } else { 0 };
        if quiet >= 2 {
            break;
        }
    }
    Ok(Bubble {
        radius_initial: r0,
        radius: mean.radius,
        rho_in: mean.rho_in,
        rho_out: mean.rho_out,
        dp: mean.dp,
        steps,
        rel_change,
        converged: quiet >= 2,
    })
}

/// Least-squares line y = a x + b: (a, b, R²).
pub fn fit_line(x: &[f64], y: &[f64]) -> (f64, f64, f64) {
    let k = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / k, y.iter().sum::<f64>() / k);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let syy: f64 = y.iter().map(|b| (b - my) * (b - my)).sum();
    let a = sxy / sxx;
    let b = my - a * mx;
    let ss_res: f64 = x.iter().zip(y).map(|(p, q)| (q - a * p - b).powi(2)).sum();
    (a, b, 1.0 - ss_res / syy)
}

/// The `verify laplace` case.
pub fn run(inp: &LaplaceInput) -> Result<Report, LbmError> {
    inp.validate()?;
    let slab_in = inp.slab_input();
    let params = slab_in.fluid_params();
    params.validate()?;
    let mf = coexistence::mean_field(&inp.potential, inp.g)?;
    let t0 = std::time::Instant::now();
    let mut r = Report::new("laplace");
    r.input("g", inp.g)
        .input("potential", inp.potential.name())
        .input("forcing", inp.forcing.name())
        .input("collision", "bgk")
        .input("tau", inp.tau)
        .input("lattice", inp.lattice.name())
        .input("precision", inp.precision.name())
        .input("n", inp.n as u64)
        .input("radii", json!(inp.radii))
        .input("max_steps", inp.max_steps)
        .input("check_every", inp.check_every)
        .input("tol", inp.tol)
        .input("slab_nz", inp.slab_nz as u64);
    let volume = (inp.n as f64).powi(3);
    let (slab, bubbles) = crate::with_lattice!(inp.lattice, L => crate::with_real!(inp.precision, T => {
        let slab = coexistence::equilibrate_slab::<L, T>(
            &params, inp.slab_nz, &mf, slab_in.max_steps, slab_in.tol)?;
        let r_min = min_stable_radius(&slab, &inp.potential, inp.g, volume);
        if let Some(&r0) = inp.radii.iter().find(|&&r0| r0 < r_min) {
            return Err(LbmError::invalid(
                "radii",
                r0,
                &format!(
                    ">= {r_min:.1}, the smallest radius stable in a closed {n}³ box at these \
                     G, τ and forcing (a smaller bubble condenses); or use a smaller --n",
                    n = inp.n
                ),
            ));
        }
        let mut bubbles = Vec::with_capacity(inp.radii.len());
        for &r0 in &inp.radii {
            bubbles.push(equilibrate_bubble::<L, T>(&params, inp, &slab, r0)?);
        }
        (slab, bubbles)
    }));
    let inv_r: Vec<f64> = bubbles.iter().map(|b| 1.0 / b.radius).collect();
    let dp: Vec<f64> = bubbles.iter().map(|b| b.dp).collect();
    let (slope, intercept, r2) = fit_line(&inv_r, &dp);
    let sigma = 0.5 * slope;
    r.metric("slope", slope)
        .reference("slope", 2.0 * slab.surface_tension)
        .reference("slope_paper", PAPER_SLOPE)
        .metric("intercept", intercept)
        .reference("intercept", 0.0);
    r.check_min("r2", r2, 0.99);
    r.check_relative("surface_tension", sigma, slab.surface_tension, 0.10);
    let ratio_bubbles: Vec<f64> = bubbles.iter().map(|b| b.rho_out / b.rho_in).collect();
    r.metric("flat_surface_tension", slab.surface_tension)
        .metric(
            "flat_surface_tension_continuum",
            slab.surface_tension_continuum,
        )
        .metric("density_ratio", slab.rho_liquid / slab.rho_vapor)
        .reference("density_ratio", mf.density_ratio)
        .metric("density_ratio_bubbles", json!(ratio_bubbles))
        .metric("rho_liquid_flat", slab.rho_liquid)
        .metric("rho_vapor_flat", slab.rho_vapor)
        .metric("interface_width", slab.width)
        .metric("slab_steps", slab.steps)
        .metric(
            "min_stable_radius",
            min_stable_radius(&slab, &inp.potential, inp.g, volume),
        )
        .metric("bubbles", json!(bubbles))
        .metric(
            "all_converged",
            bubbles.iter().all(|b| b.converged) && slab.converged,
        )
        .metric("wall_s", t0.elapsed().as_secs_f64());
    r.why(
        "Laplace's law is linear in 1/R; the Tolman correction and the finite interface \
         width bend it by O(δ/R) (δ ~ 1 node), so R² >= 0.99 over the radii. σ from the \
         slope (ΔP = 2σ/R) and σ = ½ Σ (P_N − P_T) across a flat slab (Shan 2008 lattice \
         tensor, same G, τ, forcing) agree within 10 %, the size of curvature and \
         discretisation effects at R ~ 10–30 with an interface ~3 nodes wide. The paper's \
         slope (ΔP = σ/r) is shown as reference.slope_paper, not checked.",
    );
    Ok(r)
}
