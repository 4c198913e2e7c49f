//! Set-up of a run (issue 5): the deposit (pluviated by the DEM crate), the fluid (at
//! rest, hydrostatic with fluid gravity), the coupled system, and the bubbles.

use quicksand_coupling::{CoupledSystem, CouplingParams, FluidGravity, LatticeFrame, MomentumRule};
use quicksand_dem::deposit::pluviation::Pluviation;
use quicksand_dem::{ContactParams, Dem, DemParams, Domain, Particles, Wall, G0};
use quicksand_lbm::binary::BinaryParams;
use quicksand_lbm::boundary::{BodyMotion, FLUID};
use quicksand_lbm::collision::Collision;
use quicksand_lbm::fluid::Gas;
use quicksand_lbm::multiphase::eos::Potential;
use quicksand_lbm::units::Units;
use quicksand_lbm::verify::coexistence::{equilibrate_slab, mean_field, Slab};
use quicksand_lbm::{Fluid, FluidParams, Forcing, Grid, Lattice, Real, ShanChen};

use super::RunError;
use crate::config::derived::{self, Derived};
use crate::config::Config;

/// What the set-up measured about the fluid: the actual bulk densities of this lattice,
/// collision and forcing (the mean-field values differ for Guo forcing), σ, and the
/// density of the top face.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct FluidState {
    pub rho_liquid: f64,
    pub rho_vapor: f64,
    pub surface_tension_lu: f64,
    pub rho_top: f64,
    pub rho_wall: f64,
}

impl FluidState {
    /// The density `fraction` of the way from the vapour to the top face's liquid.
    fn of_the_way(&self, fraction: f64) -> f64 {
        self.rho_vapor + fraction * (self.rho_top - self.rho_vapor)
    }

    /// The bulk liquid's lower bound for [`reset_liquid`]: 90 % of the way from the
    /// vapour to the top face's liquid. Wide enough to take in liquid 25 kPa below the
    /// top's pressure (4.8 % of the way at the demo's K_f), which the reset is there to
    /// restore; only the interfaces' liquid sides lie below it.
    pub fn bulk_liquid_threshold(&self) -> f64 {
        self.of_the_way(0.9)
    }

    /// The probes' liquid lower bound: 97 % of the way from the vapour to the top face's
    /// liquid. In the scenario's flat-interface slab the equation-of-state pressure of
    /// the interface nodes is off the bulk's by 88 / 62 / 19 / 4.5 / 1.0 kPa at 0.57 /
    /// 0.85 / 0.96 / 0.991 / 0.998 of the way (demo fluid, `probes` test), so a node
    /// below 0.97 is an interface node; the band left below the top's density is ~17 kPa
    /// of pore pressure at the demo's K_f, more than the suctions the runs meet (≤ 8 kPa).
    pub fn piezometer_threshold(&self) -> f64 {
        self.of_the_way(0.97)
    }
}

pub(crate) fn collision(cfg: &Config) -> Collision {
    match cfg.fluid.collision.as_str() {
        "bgk" => Collision::Bgk { tau: cfg.fluid.tau },
        _ => Collision::Trt {
            tau: cfg.fluid.tau,
            magic: cfg.fluid.magic,
        },
    }
}

pub(crate) fn forcing(cfg: &Config) -> Forcing {
    Forcing::parse(&cfg.fluid.forcing).unwrap_or_default()
}

/// The gas component, when the bubbles hold gas and there are bubbles (a saturated run
/// is the single-component fluid: the two-component model without gas is that fluid to
/// round-off, `tests/binary_gas.rs`).
pub(crate) fn gas(cfg: &Config) -> Option<Gas> {
    let b = &cfg.bubbles;
    (b.kind == "gas" && b.target_saturation < 1.0).then_some(Gas {
        g_wg: b.gas_repulsion,
    })
}

/// The run's pore-fluid equation of state (the probes' pressure).
pub(crate) fn pore_eos(cfg: &Config) -> crate::run::probes::PoreEos {
    crate::run::probes::PoreEos {
        pot: derived::potential(cfg),
        g: cfg.multiphase.g,
        g_wg: gas(cfg).map(|g| g.g_wg),
    }
}

/// A gas bubble's density beyond which the model leaves its range (the water's vapour
/// inside goes negative: measured at 0.28, `docs/gas_component_plan.md`).
const GAS_DENSITY_MAX: f64 = 0.25;

/// The measured flat-interface coexistence for the run's own fluid parameters.
pub(crate) fn fluid_state<L: Lattice>(
    cfg: &Config,
    pot: Potential,
) -> Result<FluidState, RunError> {
    fluid_state_of(cfg, pot, &flat_slab::<L>(cfg, pot)?)
}

/// [`fluid_state`] from an equilibrated [`flat_slab`] of the scenario's fluid.
pub(crate) fn fluid_state_of(
    cfg: &Config,
    pot: Potential,
    slab: &Slab,
) -> Result<FluidState, RunError> {
    let g = cfg.multiphase.g;
    let rho_wall = match cfg.multiphase.wetting.as_str() {
        "liquid" => slab.rho_liquid,
        "fixed" => cfg.multiphase.wall_density,
        // Negative: the fluid's virtual-density (neutral) wetting.
        _ => -1.0,
    };
    let b = &cfg.bubbles;
    let rho_top = if b.target_saturation < 1.0 && b.top_pressure == "laplace" {
        let shift = laplace_liquid_shift(
            slab.rho_liquid,
            slab.rho_vapor,
            slab.surface_tension,
            0.5 * b.diameter_nodes,
        );
        liquid_density_at(&pot, g, slab.rho_liquid, shift)?
    } else if b.top_pressure == "compressed" {
        liquid_density_at(&pot, g, slab.rho_liquid, b.top_overpressure_lu)?
    } else {
        slab.rho_liquid
    };
    Ok(FluidState {
        rho_liquid: slab.rho_liquid,
        rho_vapor: slab.rho_vapor,
        surface_tension_lu: slab.surface_tension,
        rho_top,
        rho_wall,
    })
}

/// The scenario's liquid and vapour at rest in a periodic 3 × 1 × 96 column with two
/// flat interfaces, equilibrated (the flat-interface coexistence the run is built on).
pub(crate) fn flat_slab<L: Lattice>(cfg: &Config, pot: Potential) -> Result<Slab, RunError> {
    let g = cfg.multiphase.g;
    let mf = mean_field(&pot, g)?;
    let params = FluidParams {
        collision: collision(cfg),
        forcing: forcing(cfg),
        shan_chen: Some(ShanChen {
            g,
            potential: pot,
            rho_wall: 0.0,
            gas: None,
        }),
        accel: [0.0; 3],
        top_density: None,
    };
    Ok(equilibrate_slab::<L, f64>(&params, 96, &mf, 100_000, 1e-7)?)
}

/// How far below the flat-interface coexistence pressure the liquid around a vapour
/// bubble of radius `r` stands in equilibrium: Young–Laplace p_v − p_l = 2σ/r with both
/// phases at one chemical potential (δp_l/ρ_l = δp_v/ρ_v, Gibbs–Thomson), so
/// δp_l = −(2σ/r) ρ_l/(ρ_l − ρ_v). Lattice units.
pub(crate) fn laplace_liquid_shift(rho_l: f64, rho_v: f64, sigma: f64, r: f64) -> f64 {
    -2.0 * sigma / r * rho_l / (rho_l - rho_v)
}

/// [`crate::config::derived::liquid_density_at`], or the error naming the key.
pub(crate) fn liquid_density_at(
    pot: &Potential,
    g: f64,
    rho_l: f64,
    dp: f64,
) -> Result<f64, RunError> {
    crate::config::derived::liquid_density_at(pot, g, rho_l, dp).ok_or_else(|| {
        RunError::Setup(format!(
            "bubbles.top_pressure: no liquid density has the pressure {dp:+.3e} lattice units from \
             coexistence (\"laplace\": choose larger bubbles.diameter_nodes; \"compressed\": a \
             smaller bubbles.top_overpressure_lu), or top_pressure = \"coexistence\""
        ))
    })
}

/// Pluviates the deposit and rebuilds its solver at the run's time step and contact law;
/// `None` when `stop` asked it to give up.
pub(crate) fn deposit(
    cfg: &Config,
    d: &Derived,
    gravity: FluidGravity,
    stop: &dyn Fn() -> bool,
) -> Result<Option<(Dem, f64)>, RunError> {
    let [nx, ny, nz] = cfg.domain.nodes;
    let dx = cfg.domain.dx_m;
    let (lx, ly) = (nx as f64 * dx, ny as f64 * dx);
    let contact = contact_params(cfg);
    let pluv = Pluviation {
        box_xy_m: [lx, ly],
        grains: cfg.grains.count,
        d_min_m: cfg.grains.d_min_m,
        d_max_m: cfg.grains.d_max_m,
        density_kg_m3: cfg.grains.density_kg_m3,
        g_level: cfg.domain.g_level,
        // Always pluviate with the buoyant weight: the deposit is formed under water.
        buoyancy_fluid_density_kg_m3: cfg.fluid.density_kg_m3,
        contact: ContactParams {
            mu: cfg.deposit.pluviation_friction,
            ..contact
        },
        ke_tolerance: cfg.deposit.settle_ke_ratio,
        seed: cfg.deposit.seed,
        ..Default::default()
    };
    let Some(dep) = pluv.run_stoppable(stop)? else {
        return Ok(None);
    };
    if !dep.settled {
        return Err(RunError::Setup(format!(
            "the pluviated deposit did not settle (kinetic energy ratio {:.3e} > deposit.settle_ke_ratio = {:.1e})",
            dep.ke_ratio, cfg.deposit.settle_ke_ratio
        )));
    }
    let top = dep.top_m;
    // The top face is a pressure boundary: keep at least 3 grain diameters of fluid above.
    let room = (nz as f64 - 1.5) * dx - 3.0 * dep.d_mean_m;
    if top > room {
        return Err(RunError::Setup(format!(
            "the deposit of {} grains is {:.1} mm tall but the lattice leaves room for {:.1} mm below the fluid \
             layer: increase domain.nodes[2] or reduce grains.count",
            cfg.grains.count,
            top * 1e3,
            room * 1e3
        )));
    }
    let mut particles = dep.dem.particles().clone();
    for v in particles.v.iter_mut() {
        *v = [0.0; 3];
    }
    for w in particles.w.iter_mut() {
        *w = [0.0; 3];
    }
    Ok(Some((
        grain_solver(cfg, d, gravity, particles)?,
        dep.d_mean_m,
    )))
}

fn contact_params(cfg: &Config) -> ContactParams {
    let c = &cfg.contact;
    ContactParams {
        kn_n_per_m: c.kn_n_m,
        ks_n_per_m: c.ks_n_m,
        beta_n: c.damping_normal,
        beta_s: c.damping_shear,
        mu: c.friction,
    }
}

/// The run's grain solver (time step, contact law, base wall, periodic box) holding
/// `particles`. A resume builds it empty: the checkpoint replaces the grains.
pub(crate) fn grain_solver(
    cfg: &Config,
    d: &Derived,
    gravity: FluidGravity,
    particles: Particles,
) -> Result<Dem, RunError> {
    let [nx, ny, _] = cfg.domain.nodes;
    let dx = cfg.domain.dx_m;
    let rho_b = match gravity {
        FluidGravity::Off => cfg.fluid.density_kg_m3,
        FluidGravity::On => 0.0,
    };
    Ok(Dem::new(
        particles,
        vec![Wall::floor(0.0)],
        Domain::periodic_xy(nx as f64 * dx, ny as f64 * dx),
        DemParams {
            contact: contact_params(cfg),
            dt_s: d.dt_dem_s,
            gravity_m_s2: [0.0, 0.0, -cfg.domain.g_level * G0],
            buoyancy_fluid_density_kg_m3: rho_b,
            skin_m: None,
        },
    )?)
}

/// Builds the coupled system: fluid at rest (hydrostatic with fluid gravity), the floor
/// layer a moving wall body (the base), grains mapped. Returns the system and the id of
/// the base body.
pub(crate) fn coupled<L: Lattice, T: Real>(
    cfg: &Config,
    units: &Units,
    fs: &FluidState,
    pot: Potential,
    dem: Dem,
    gravity: FluidGravity,
) -> Result<(CoupledSystem<L, T>, u32), RunError> {
    let [nx, ny, nz] = cfg.domain.nodes;
    let grid = Grid::new(nx, ny, nz);
    let g_model = [0.0, 0.0, -cfg.domain.g_level * G0];
    let accel = gravity.fluid_accel_lu(units, g_model);
    let params = FluidParams {
        collision: collision(cfg),
        forcing: forcing(cfg),
        shan_chen: Some(ShanChen {
            g: cfg.multiphase.g,
            potential: pot,
            rho_wall: fs.rho_wall,
            gas: gas(cfg),
        }),
        accel,
        top_density: Some(fs.rho_top),
    };
    let mut fluid = Fluid::<L, T>::new(grid, params)?;
    // Hydrostatic liquid: dp/dz = ρ g_z, linearised with the liquid's dp/dρ.
    let dpdrho = pot.dp_drho(fs.rho_liquid, cfg.multiphase.g);
    let ztop = (nz - 1) as f64;
    fluid.init_with(|_, _, z| {
        let rho = fs.rho_top * (1.0 - accel[2] * (ztop - z as f64) / dpdrho);
        (rho, [0.0; 3])
    });
    let base = fluid.add_body(BodyMotion::STATIC);
    for y in 0..ny {
        for x in 0..nx {
            fluid.set_solid(grid.idx(x, y, 0), base);
        }
    }
    let rule = if cfg.coupling.galilean_correction {
        MomentumRule::GalileanInvariant
    } else {
        MomentumRule::Ladd
    };
    let sys = CoupledSystem::new(
        fluid,
        dem,
        *units,
        LatticeFrame {
            origin_lu: [0.0, 0.0, 0.5],
        },
        gravity,
        fs.rho_liquid,
        CouplingParams {
            rule,
            fallback_density: fs.rho_liquid,
            // The uniform fluid whose exchange is subtracted: the liquid as the top face
            // holds it (the pore liquid's ambient state, whatever the top's pressure) —
            // a pressure beyond it otherwise acts on the grains' surfaces the lattice
            // leaves open at contacts and the floor (+4.7 kPa of σ'_v0 at every probe
            // of demo-s100 with the reference at coexistence and the top 0.02 above it,
            // docs/gas_component_plan.md session 14). The same as the coexistence
            // liquid for a coexistence top, below it for a laplace one (since session
            // 15; until then the laplace runs kept the coexistence liquid's).
            reference_density: Some(fs.rho_top),
            implicit_drag: cfg.coupling.implicit_drag,
            virtual_mass_coefficient: cfg.coupling.virtual_mass_coefficient,
        },
    )?;
    Ok((sys, base))
}

/// Degree of saturation of the fluid nodes in lattice layers [k0, k1): liquid nodes
/// (ρ above the mid density) over all fluid nodes (SPEC §4).
pub fn saturation(
    owner: &[u32],
    rho: &[f64],
    grid: Grid,
    k0: usize,
    k1: usize,
    threshold: f64,
) -> (f64, usize) {
    let (mut liquid, mut fluid) = (0usize, 0usize);
    for k in k0..k1.min(grid.nz) {
        let b = grid.idx(0, 0, k);
        for id in b..b + grid.nx * grid.ny {
            if owner[id] == FLUID {
                fluid += 1;
                if rho[id] > threshold {
                    liquid += 1;
                }
            }
        }
    }
    (
        if fluid > 0 {
            liquid as f64 / fluid as f64
        } else {
            1.0
        },
        fluid,
    )
}

/// A placed bubble: centre (lattice units) and radius (nodes).
pub type Bubble = ([f64; 3], f64);

/// Places vapour bubbles (spheres of `diameter_nodes`) in the pore space until the
/// deposit's saturation reaches the target; the last bubble is shrunk by bisection so
/// that the target is met closely. Depths are prototype metres below the surface.
/// Returns the achieved saturation and the bubble centres (lattice units) and radii.
///
/// With `bubbles.kind = "gas"` each bubble is filled with gas (the water inside at its
/// vapour density, the gas across the same tanh profile) at the Laplace pressure over
/// the liquid around it: ρ_g = (p_l + 2σ_wg/R)/c_s², p_l the bulk pressure of the liquid
/// at the bubble's centre before it is placed, σ_wg = `bubbles.gas_surface_tension_lu`
/// (the water inside is expelled to ~0.002 within the first few hundred steps, so the
/// gas's own pressure carries the bubble: `tests/binary_gas.rs`).
pub(crate) fn place_bubbles<L: Lattice, T: Real>(
    cfg: &Config,
    sys: &mut CoupledSystem<L, T>,
    fs: &FluidState,
    surface_lu: f64,
) -> Result<(f64, Vec<Bubble>), RunError> {
    let grid = sys.fluid.grid();
    let k_top = surface_lu.floor() as usize;
    let threshold = 0.5 * (fs.rho_liquid + fs.rho_vapor);
    let target = cfg.bubbles.target_saturation;
    let mut rho: Vec<f64> = (0..grid.n())
        .map(|id| (0..L::Q).map(|i| sys.fluid.population(i, id)).sum())
        .collect();
    let s0 = saturation(sys.fluid.owner(), &rho, grid, 1, k_top, threshold).0;
    if target >= 1.0 || s0 <= target {
        return Ok((s0, Vec::new()));
    }
    let r_full = 0.5 * cfg.bubbles.diameter_nodes;
    let n_level = cfg.domain.g_level;
    // Depths: the configured ones, else an even spread through the deposit.
    let depth_lu: Vec<f64> = if cfg.bubbles.depths_m_prototype.is_empty() {
        let h = surface_lu - 1.0;
        [0.5, 0.25, 0.75, 0.375, 0.625, 0.125, 0.875]
            .iter()
            .map(|f| f * h)
            .collect()
    } else {
        let u = sys.units();
        cfg.bubbles
            .depths_m_prototype
            .iter()
            .map(|d| u.length_to_lu(d / n_level))
            .collect()
    };
    let owner: Vec<u32> = sys.fluid.owner().to_vec();
    let mut placed = Vec::new();
    let mut s = s0;
    let nodes_in = |c: [f64; 3], r: f64| {
        let mut v = Vec::new();
        let lo = [0, 1, 2].map(|a| (c[a] - r).floor() as i64);
        let hi = [0, 1, 2].map(|a| (c[a] + r).ceil() as i64);
        for k in lo[2]..=hi[2] {
            if k < 1 || k as usize >= k_top {
                continue;
            }
            for j in lo[1]..=hi[1] {
                for i in lo[0]..=hi[0] {
                    let d2 = (i as f64 - c[0]).powi(2)
                        + (j as f64 - c[1]).powi(2)
                        + (k as f64 - c[2]).powi(2);
                    if d2 <= r * r {
                        let id = grid.idx(
                            i.rem_euclid(grid.nx as i64) as usize,
                            j.rem_euclid(grid.ny as i64) as usize,
                            k as usize,
                        );
                        if owner[id] == FLUID {
                            v.push(id);
                        }
                    }
                }
            }
        }
        v
    };
    // Alternate the lateral position so that bubbles at the same depth do not overlap.
    let centre = |b: usize, dl: f64| {
        [
            grid.nx as f64 * (0.5 + 0.25 * ((b % 2) as f64)),
            grid.ny as f64 * (0.5 + 0.25 * (((b / 2) % 2) as f64)),
            (surface_lu - dl).clamp(r_full.min(surface_lu / 2.0), surface_lu - 1.0),
        ]
    };
    // S with vapour in the spheres (c, r) over the present field.
    let s_with = |spheres: &[([f64; 3], f64)], rho: &[f64]| {
        let mut t = rho.to_vec();
        for &(c, r) in spheres {
            for id in nodes_in(c, r) {
                t[id] = fs.rho_vapor;
            }
        }
        saturation(&owner, &t, grid, 1, k_top, threshold).0
    };
    // Depths given: one bubble at each, all of one radius (the paper's "one bubble at
    // selected depth locations to yield the targeted degree of saturation", its §2.5),
    // found by bisection. Otherwise full bubbles at the spread depths, the last shrunk.
    let explicit = !cfg.bubbles.depths_m_prototype.is_empty();
    let common = if explicit {
        let cs: Vec<[f64; 3]> = (depth_lu.iter().enumerate())
            .map(|(b, &dl)| centre(b, dl))
            .collect();
        let at = |r: f64| s_with(&cs.iter().map(|&c| (c, r)).collect::<Vec<_>>(), &rho);
        let s_full = at(r_full);
        if s_full > target {
            return Err(RunError::Setup(format!(
                "bubbles.target_saturation = {target}: {} bubble(s) of bubbles.diameter_nodes = {} at \
                 bubbles.depths_m_prototype reach S = {s_full:.3} only: choose larger bubbles or more depths",
                cs.len(),
                cfg.bubbles.diameter_nodes
            )));
        }
        Some(radius_for(r_full, |r| at(r) > target))
    } else {
        None
    };
    let count = if explicit { depth_lu.len() } else { 64 };
    for (b, &dl) in depth_lu.iter().cycle().take(count).enumerate() {
        if !explicit && s <= target {
            break;
        }
        let c = centre(b, dl);
        let r = match common {
            Some(r) => r,
            None if s_with(&[(c, r_full)], &rho) >= target => r_full,
            // Shrink the last bubble so that S lands on the target.
            None => radius_for(r_full, |r| s_with(&[(c, r)], &rho) > target),
        };
        // The inside at the Laplace pressure over the liquid at the centre (a placed
        // bubble's centre is liquid until then; nodes of a grain: the liquid's mean).
        let inside = match sys.fluid.has_gas() {
            true => {
                let at = grid.idx(
                    (c[0] as usize).min(grid.nx - 1),
                    (c[1] as usize).min(grid.ny - 1),
                    (c[2] as usize).min(grid.nz - 1),
                );
                let r_l = if owner[at] == FLUID {
                    rho[at]
                } else {
                    fs.rho_liquid
                };
                let eos = pore_eos(cfg);
                let p_in = eos.pressure(r_l, 0.0) + 2.0 * cfg.bubbles.gas_surface_tension_lu / r;
                let mut bp = BinaryParams::paper_water(cfg.fluid.tau, cfg.bubbles.gas_repulsion);
                (bp.water, bp.g_ww) = (eos.pot, eos.g);
                match bp.bubble_inside(p_in, fs.rho_vapor) {
                    Some(v) if v[1] <= GAS_DENSITY_MAX => Some(v),
                    _ => {
                        return Err(RunError::Setup(format!(
                            "a gas bubble of radius {r:.1} nodes needs bulk pressure {p_in:.4} inside, \
                             beyond the gas densities the model holds (0.005 to {GAS_DENSITY_MAX}: the \
                             water inside goes negative above): change bubbles.diameter_nodes"
                        )))
                    }
                }
            }
            false => None,
        };
        let rho_in = inside.map_or(fs.rho_vapor, |v| v[0]);
        // A diffuse interface (tanh, width ~ the equilibrium one) instead of a density
        // step, which launches pressure waves strong enough to drive the density negative.
        let width = 2.5;
        let mid = 0.5 * (fs.rho_liquid + rho_in);
        let half = 0.5 * (fs.rho_liquid - rho_in);
        let fe = quicksand_lbm::equilibrium::feq_i::<L>;
        for id in nodes_in(c, r + 2.0 * width) {
            let [x, y, z] = grid.coords(id);
            let d = [x as f64 - c[0], y as f64 - c[1], z as f64 - c[2]];
            let d = [0, 1, 2].map(|a| {
                let l = [grid.nx, grid.ny, grid.nz][a] as f64;
                if a < 2 {
                    d[a] - l * (d[a] / l).round()
                } else {
                    d[a]
                }
            });
            let dist = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let inside_frac = (2.0 * (r - dist) / width).tanh();
            let profile = mid - half * inside_frac;
            if profile < rho[id] {
                rho[id] = profile;
                for i in 0..L::Q {
                    sys.fluid.set_population(i, id, fe(i, profile, [0.0; 3]));
                }
                if let Some([_, gas_in]) = inside {
                    let rho_g = gas_in * 0.5 * (1.0 + inside_frac);
                    for i in 0..L::Q {
                        sys.fluid.set_gas_population(i, id, fe(i, rho_g, [0.0; 3]));
                    }
                }
            }
        }
        s = saturation(&owner, &rho, grid, 1, k_top, threshold).0;
        placed.push((c, r));
    }
    Ok((s, placed))
}

/// The smallest radius in (0, r_full] at which `too_wet(r)` turns false, by 30 bisections
/// (S falls as the bubbles grow).
fn radius_for(r_full: f64, too_wet: impl Fn(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (0.0, r_full);
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        if too_wet(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// What one [`reset_liquid`] changed: the nodes it scaled and their relative density
/// change (mean of |Δρ|/ρ and the largest), i.e. how far the bulk liquid had drifted
/// from the top's pressure since the last reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Reset {
    pub nodes: usize,
    pub mean_change: f64,
    pub max_change: f64,
}

/// Brings the bulk liquid back to the top face's density during the equilibration of gas
/// bubbles: every fluid node whose water density, and every fluid neighbour's, is above
/// 90 % of the way from the vapour to the top face's liquid has its water populations
/// scaled to ρ_top (velocity and non-equilibrium shape kept). The placed bubbles settle
/// (compress, dissolve, reshape in their pores) and change the liquid's pressure around
/// them by tens of kPa (demo-s82: 55–60 kPa in the bubbles' layers against 82 kPa under
/// the top, 370 steps into the shaking); the deposit drains that only over its
/// consolidation time, ~10³ × the shaking's at the paper's viscosity, so without this the
/// probes record its relaxation as excess pore pressure (docs/gas_component_plan.md,
/// session 14). The interfaces are left alone, including the liquid nodes next to one:
/// until session 15 those were scaled too (up to 11 % denser), which pushed water into
/// every interface at each reset. Measured on demo-s92 at the start of shaking
/// (`initial_profile.csv`, session 16): the liquid below the bubbles 1.5–3.3 kPa above the
/// top's pressure instead of 2–4.6, and σ'_v0 at the probes 6.66 / 12.89 / 19.16 kPa
/// instead of 4.65 / 11.74 / 15.02 (saturated 5.28 / 14.89 / 25.63).
pub(crate) fn reset_liquid<L: Lattice, T: Real>(
    sys: &mut CoupledSystem<L, T>,
    fs: &FluidState,
) -> Reset {
    let grid = sys.fluid.grid();
    let bulk = fs.bulk_liquid_threshold();
    let rho: Vec<f64> = (0..grid.n())
        .map(|id| (0..L::Q).map(|i| sys.fluid.population(i, id)).sum())
        .collect();
    let owner = sys.fluid.owner();
    let is_bulk = |id: usize| owner[id] != FLUID || rho[id] > bulk;
    let chosen: Vec<usize> = (0..grid.n())
        .filter(|&id| {
            owner[id] == FLUID && rho[id] > bulk && {
                let [x, y, z] = grid.coords(id);
                (1..L::Q).all(|i| is_bulk(grid.neighbor(x, y, z, L::E[i])))
            }
        })
        .collect();
    let mut out = Reset {
        nodes: chosen.len(),
        mean_change: 0.0,
        max_change: 0.0,
    };
    for &id in &chosen {
        let scale = fs.rho_top / rho[id];
        out.mean_change += (scale - 1.0).abs();
        out.max_change = out.max_change.max((scale - 1.0).abs());
        for i in 0..L::Q {
            let v = sys.fluid.population(i, id);
            sys.fluid.set_population(i, id, v * scale);
        }
    }
    out.mean_change /= out.nodes.max(1) as f64;
    out
}

/// Derived quantities with the runner's own context (re-exported for the run record).
pub(crate) fn derive(cfg: &Config) -> Result<Derived, RunError> {
    Ok(derived::derive(cfg)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `reset_liquid` on a tiny desaturated deposit with gas bubbles: every bulk liquid
    /// node away from the interfaces ends at ρ_top (to round-off of the scaling); the
    /// interface and bubble nodes, the liquid next to them and the gas are untouched.
    #[test]
    fn reset_liquid_sets_the_bulk_to_the_top_density_only() {
        use quicksand_lbm::D3Q15;
        let mut cfg = crate::config::builtin::demo(0.85);
        cfg.domain.nodes = [22, 22, 48];
        cfg.grains.count = 20;
        cfg.fluid.tau = 1.0;
        cfg.bubbles.diameter_nodes = 16.0;
        cfg.bubbles.depths_m_prototype = vec![0.3];
        cfg.bubbles.target_saturation = 0.9;
        cfg.validate().unwrap();
        let d = derive(&cfg).unwrap();
        let pot = derived::potential(&cfg);
        let fs = fluid_state::<D3Q15>(&cfg, pot).unwrap();
        let units = derived::units(&cfg, fs.rho_liquid).unwrap();
        let (dem, d_mean) = deposit(&cfg, &d, FluidGravity::Off, &|| false)
            .unwrap()
            .unwrap();
        let (mut sys, _) =
            coupled::<D3Q15, f64>(&cfg, &units, &fs, pot, dem, FluidGravity::Off).unwrap();
        let dem_surface = crate::run::probes::surface_m(&sys.dem, d_mean).0;
        let surface_lu = units.length_to_lu(dem_surface) + 0.5;
        let (_, bubbles) = place_bubbles(&cfg, &mut sys, &fs, surface_lu).unwrap();
        assert_eq!(bubbles.len(), 1);
        for _ in 0..20 {
            sys.step().unwrap();
        }
        let n = sys.fluid.grid().n();
        let rho_of = |sys: &CoupledSystem<D3Q15, f64>, id: usize| -> f64 {
            (0..D3Q15::Q).map(|i| sys.fluid.population(i, id)).sum()
        };
        let before: Vec<f64> = (0..n).map(|id| rho_of(&sys, id)).collect();
        let gas_before = sys.fluid.gas_mass();
        let bulk = fs.rho_vapor + 0.9 * (fs.rho_top - fs.rho_vapor);
        let grid = sys.fluid.grid();
        let owner = sys.fluid.owner().to_vec();
        // Bulk: above the bound with every fluid neighbour above it too.
        let away_from_interfaces = |id: usize| {
            let [x, y, z] = grid.coords(id);
            before[id] > bulk
                && (1..D3Q15::Q).all(|i| {
                    let j = grid.neighbor(x, y, z, D3Q15::E[i]);
                    owner[j] != FLUID || before[j] > bulk
                })
        };
        let change = reset_liquid(&mut sys, &fs);
        // Below 10 %: the bulk liquid 20 steps after the placement has drifted by a few per
        // cent at most; the old criterion's largest changes (~0.1) were interface nodes.
        assert!(
            change.nodes > 0 && change.max_change < 0.1 && change.mean_change <= change.max_change,
            "{change:?}"
        );
        let (mut reset, mut kept, mut kept_liquid) = (0, 0, 0);
        for id in (0..n).filter(|&id| owner[id] == FLUID) {
            let after = rho_of(&sys, id);
            if before[id] > bulk && !away_from_interfaces(id) {
                kept_liquid += 1;
            }
            if away_from_interfaces(id) {
                // A scaling by ρ_top/ρ: exact to a few ulp of ρ (the sum of 15 products).
                assert!((after - fs.rho_top).abs() < 1e-12, "node {id}: {after}");
                reset += 1;
            } else {
                assert_eq!(after, before[id], "node {id} below the criterion changed");
                kept += 1;
            }
        }
        assert!(
            reset > 0 && kept > 0 && kept_liquid > 0,
            "bulk {reset}, interface and bubble {kept}, liquid next to an interface {kept_liquid}"
        );
        assert_eq!(reset, change.nodes);
        assert_eq!(sys.fluid.gas_mass(), gas_before, "the gas is not touched");
    }

    const EXP: Potential = Potential::Exponential {
        psi0: 1.0,
        rho0: 1.0,
    };

    #[test]
    fn reservoir_density_has_the_bubbles_liquid_pressure() {
        // The demo's fluid (G = −5.2, Guo, τ = 0.79): ρ_l 2.0366, ρ_v 0.0901, σ 0.0473,
        // bubbles of 30 nodes.
        let (g, rl, rv, sigma) = (-5.2, 2.0366, 0.0901, 0.0473);
        let dp = laplace_liquid_shift(rl, rv, sigma, 15.0);
        // 2σ/R = 0.00631, times ρ_l/(ρ_l − ρ_v) = 1.046.
        assert!((dp + 2.0 * sigma / 15.0 * 1.0463).abs() < 1e-5, "{dp}");
        let r = liquid_density_at(&EXP, g, rl, dp).unwrap();
        let p = |r: f64| EXP.pressure(r, g);
        // Newton to 1e-14 of ρ: the pressure matches to round-off of p (~1e-16).
        assert!((p(r) - p(rl) - dp).abs() < 1e-13, "{}", p(r) - p(rl) - dp);
        // Below ρ_l by about dp/(dp/dρ) with dp/dρ = c_s² (1 + G ψ e^(−ρ)) = 0.137 at ρ_l,
        // 0.048; dp/dρ falls towards the spinodal, so the step is a little larger (0.0498
        // measured): within 5 % of the linear estimate.
        let slope = EXP.dp_drho(rl, g);
        let linear = -dp / slope;
        assert!(rl - r > linear && rl - r < 1.05 * linear, "{r} vs {linear}");
    }

    #[test]
    fn a_shift_past_the_spinodal_is_refused() {
        let e = liquid_density_at(&EXP, -5.2, 2.0366, -0.5).unwrap_err();
        assert!(e.to_string().contains("bubbles.top_pressure"), "{e}");
    }
}
