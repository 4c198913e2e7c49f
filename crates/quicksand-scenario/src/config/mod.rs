//! Scenario configuration (SPEC §6.2): TOML in model SI units (prototype values say so in
//! their key names), one section per part. Unknown keys are errors with the nearest valid
//! key suggested; every value is range-checked once, at load, into a validated
//! [`Config`]; physically derived checks ([`derived`]) report errors or warnings before any
//! stepping.

pub mod builtin;
pub mod derived;
mod load;
mod render;

pub use load::{apply_set, load_str};
pub use render::render_commented;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Errors of configuration loading and validation.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ConfigError {
    /// TOML syntax or type error, with the parser's line and column.
    #[error("{0}")]
    Parse(String),
    /// A key that does not exist.
    #[error("unknown key `{key}`{}", suggestion.as_ref().map(|s| format!(" — did you mean `{s}`?")).unwrap_or_default())]
    UnknownKey {
        key: String,
        suggestion: Option<String>,
    },
    /// A value outside its range.
    #[error("invalid {key} = {value}: allowed {allowed} ({why})")]
    Invalid {
        key: String,
        value: String,
        allowed: String,
        why: String,
    },
    /// A `--set` that is not `section.key=value`.
    #[error("invalid --set {0:?}: expected section.key=value")]
    BadSet(String),
    /// An unknown built-in name.
    #[error("no built-in scenario or study named {name:?}; available: {available}")]
    UnknownBuiltin { name: String, available: String },
}

fn invalid(key: &str, value: impl std::fmt::Display, allowed: &str, why: &str) -> ConfigError {
    ConfigError::Invalid {
        key: key.to_string(),
        value: value.to_string(),
        allowed: allowed.to_string(),
        why: why.to_string(),
    }
}

/// A whole scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Scenario name (used for output directories and legends).
    pub name: String,
    pub domain: Domain,
    pub fluid: Fluid,
    pub multiphase: Multiphase,
    pub grains: Grains,
    pub contact: Contact,
    pub deposit: Deposit,
    pub bubbles: Bubbles,
    pub motion: Motion,
    pub coupling: Coupling,
    pub probes: Probes,
    pub output: Output,
    pub run: Run,
}

/// The box and its lattice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Domain {
    /// Centrifuge g-level N (model acceleration = N g).
    pub g_level: f64,
    /// Lattice spacing δx, model metres.
    pub dx_m: f64,
    /// Lattice nodes [nx, ny, nz]; z is vertical (up), x the shaking direction.
    pub nodes: [usize; 3],
}

/// The pore fluid and its lattice Boltzmann discretisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fluid {
    /// Liquid density, kg/m³.
    pub density_kg_m3: f64,
    /// Dynamic viscosity of the liquid at the model scale, Pa·s.
    pub viscosity_pa_s: f64,
    /// Relaxation time τ (sets δt with δx and ν).
    pub tau: f64,
    /// d3q15 | d3q19 | d3q27.
    pub lattice: String,
    /// bgk | trt.
    pub collision: String,
    /// TRT magic parameter Λ.
    pub magic: f64,
    /// guo | shift | edm.
    pub forcing: String,
    /// f32 | f64 storage of populations.
    pub precision: String,
    /// Body force ρ g on the fluid (true), or weightless fluid with buoyant grains (false).
    pub fluid_gravity: bool,
}

/// Shan–Chen single-component multiphase parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Multiphase {
    /// exp | vdw | cs | pr.
    pub potential: String,
    /// Interaction strength G (< 0).
    pub g: f64,
    /// T/T_c for the EOS-based potentials.
    pub t_over_tc: f64,
    /// Wettability of the grains: liquid (ρ_w = the liquid density, wetted grains) |
    /// neutral (virtual density: solids take their fluid neighbours' mean ψ) | fixed
    /// (ρ_w = `wall_density`).
    pub wetting: String,
    /// Wall pseudo-density ρ_w (lattice units) for wetting = "fixed".
    pub wall_density: f64,
}

/// Grain population.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Grains {
    /// Number of grains.
    pub count: usize,
    /// Smallest diameter, m.
    pub d_min_m: f64,
    /// Largest diameter, m (uniform distribution between).
    pub d_max_m: f64,
    /// Solid density, kg/m³.
    pub density_kg_m3: f64,
}

/// PFC linear contact (paper Eqs. 18–20).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Contact {
    /// Normal stiffness K_n, N/m.
    pub kn_n_m: f64,
    /// Shear stiffness K_s, N/m.
    pub ks_n_m: f64,
    /// Normal critical damping ratio β_n.
    pub damping_normal: f64,
    /// Shear critical damping ratio β_s.
    pub damping_shear: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
}

/// Deposit generation by pluviation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Deposit {
    /// Random seed of the grain sizes and drop positions.
    pub seed: u64,
    /// Friction coefficient while pluviating (lower gives a denser deposit).
    pub pluviation_friction: f64,
    /// Settling ends when the kinetic energy per grain falls below this fraction of m g d.
    pub settle_ke_ratio: f64,
}

/// Gas bubbles for desaturation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Bubbles {
    /// Target degree of saturation S (1 = fully saturated, no bubbles).
    pub target_saturation: f64,
    /// Bubble diameter in lattice nodes (paper: ≥ 60 for stable bubbles).
    pub diameter_nodes: f64,
    /// Prototype depths (m) at which bubbles are placed, one at each, all of one radius
    /// sized by bisection to the target S (the paper's §2.5); empty: full bubbles spread
    /// evenly, the last one shrunk.
    pub depths_m_prototype: Vec<f64>,
    /// Pressure of the top face's liquid reservoir when there are bubbles: `laplace`
    /// (default) — the liquid pressure a vapour bubble of `diameter_nodes` is in
    /// equilibrium with, p_coex − 2σ/R · ρ_l/(ρ_l − ρ_v) (Young–Laplace with the vapour
    /// pressure's own shift, Gibbs–Thomson); `coexistence` — the flat interface's
    /// pressure, at which every bubble condenses (SPEC §9); `compressed` — the flat
    /// interface's pressure raised by `top_overpressure_lu`, also without bubbles (the
    /// liquid stands above its vapour pressure as real pore water does, ~40× at 1 atm and
    /// 20 °C, so the water's vapour condenses and a gas bubble is held by its gas alone).
    pub top_pressure: String,
    /// The top face's liquid pressure above the flat-interface coexistence with
    /// `top_pressure = "compressed"`, lattice units (0.02: p_l ≈ 1.7 p_coex for the paper's
    /// water, `docs/gas_component_plan.md`).
    pub top_overpressure_lu: f64,
    /// What the bubbles hold: `vapour` — the liquid's own vapour (single-component
    /// Shan–Chen; a vapour bubble has no stable size at a constant-pressure top) |
    /// `gas` — a non-condensable ideal gas as a second component
    /// (`quicksand_lbm::binary`; needs `multiphase.wetting = "neutral"` and Guo forcing).
    pub kind: String,
    /// Water–gas cross repulsion G_wg with `kind = "gas"` (lattice units; 5 is the
    /// verified choice: `docs/gas_component_plan.md`).
    pub gas_repulsion: f64,
    /// Water–gas surface tension (lattice units) from which a gas bubble's initial gas
    /// density is set to the Laplace pressure over its surrounding liquid's: measured
    /// 0.100 at G_wg = 5 (Laplace test, `tests/binary_gas.rs`).
    pub gas_surface_tension_lu: f64,
}

/// Base motion along x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Motion {
    /// ramped-sine | record | multisine.
    pub kind: String,
    /// Peak acceleration of the ramped sine, g (prototype).
    pub peak_accel_g_prototype: f64,
    /// Frequency of the ramped sine, Hz (prototype).
    pub frequency_hz_prototype: f64,
    /// Lowest and highest line of the multisine, Hz (prototype).
    pub band_hz_prototype: [f64; 2],
    /// Ramp-up time to the peak, s (prototype).
    pub ramp_up_s_prototype: f64,
    /// Time at the peak amplitude, s (prototype).
    pub hold_s_prototype: f64,
    /// Ramp-down time, s (prototype).
    pub ramp_down_s_prototype: f64,
    /// PEER NGA .AT2 or .VT2 file for kind = "record".
    pub record: String,
    /// Scale factor on the record's amplitude.
    pub scale: f64,
}

/// Fluid–grain coupling.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Coupling {
    /// DEM sub-steps per LBM step; 0: the smallest number that keeps δt_DEM ≤ 0.2 of the
    /// critical step sqrt(m_min/K_n).
    pub dem_substeps: usize,
    /// Galilean-invariant momentum exchange (Wen et al. 2014) instead of Ladd's.
    pub galilean_correction: bool,
    /// The Ladd term's drag applied implicitly in the DEM (Ladd & Verberg 2001), which
    /// keeps light grains a few nodes across stable.
    pub implicit_drag: bool,
    /// Added-mass stabilisation coefficient C_v (virtual mass C_v ρ_f V per grain).
    pub virtual_mass_coefficient: f64,
}

/// Measurement slabs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Probes {
    /// Prototype depths below the deposit surface, m.
    pub depths_m_prototype: Vec<f64>,
    /// Sampling interval, prototype s (paper: 0.0048).
    pub interval_s_prototype: f64,
    /// Slab thickness in mean grain diameters (1–2).
    pub slab_diameters: f64,
}

/// Outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    /// VTK snapshot interval, prototype s (0: none).
    pub vtk_interval_s: f64,
    /// Checkpoint interval, prototype s (0: only at the end).
    pub checkpoint_interval_s: f64,
    /// Checkpoints kept in `checkpoints/` (older ones are deleted); at least 1.
    pub checkpoints_kept: usize,
    /// Draw the figures at the end of a run.
    pub figures: bool,
}

/// The run itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Run {
    /// Prototype seconds of shaking to simulate; absent: the whole motion.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Fluid equilibration before shaking (bubbles, hydrostatics), LBM steps.
    pub equilibration_steps: usize,
    /// Worker threads of the run's pool (0: all cores, or `RAYON_NUM_THREADS` when set);
    /// `run.json` records the number used. Results do not depend on it.
    #[serde(deserialize_with = "thread_count")]
    pub threads: usize,
    /// Instability checks (NaN, negative density, Mach, grains leaving the box, kinetic
    /// energy) every this many LBM steps, besides every probe sample and checkpoint.
    pub health_interval_steps: usize,
    /// Largest lattice Mach number |u|/c_s tolerated in the fluid before the run stops.
    pub mach_limit: f64,
}

impl Default for Config {
    /// The paper's fully saturated scenario (`paper-s100`).
    fn default() -> Self {
        builtin::paper(1.0)
    }
}

macro_rules! default_from_config {
    ($($t:ident => $f:ident),*) => {
        $(impl Default for $t {
            fn default() -> Self {
                Config::default().$f
            }
        })*
    };
}
default_from_config!(Domain => domain, Fluid => fluid, Multiphase => multiphase, Grains => grains,
    Contact => contact, Deposit => deposit, Bubbles => bubbles, Motion => motion,
    Coupling => coupling, Probes => probes, Output => output, Run => run);

/// The largest `run.threads` accepted.
pub const MAX_THREADS: usize = 1024;
const THREADS_ALLOWED: &str = "0 (all cores) to 1024";

/// `run.threads` as any integer, so that a negative one is refused with its range rather
/// than as a type error.
fn thread_count<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    let v = i64::deserialize(d)?;
    usize::try_from(v).map_err(|_| {
        serde::de::Error::custom(format!(
            "invalid run.threads = {v}: allowed {THREADS_ALLOWED} (worker threads of the run)"
        ))
    })
}

fn positive(key: &str, v: f64, why: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(key, v, "> 0, finite", why))
    }
}

fn within(key: &str, v: f64, lo: f64, hi: f64, why: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(invalid(key, v, &format!("[{lo}, {hi}]"), why))
    }
}

fn one_of(key: &str, v: &str, allowed: &[&str], why: &str) -> Result<(), ConfigError> {
    if allowed.contains(&v) {
        Ok(())
    } else {
        Err(invalid(key, format!("{v:?}"), &allowed.join(" | "), why))
    }
}

impl Config {
    /// Range-checks every value (the physically derived checks are in [`derived`]).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let d = &self.domain;
        within(
            "domain.g_level",
            d.g_level,
            1.0,
            1000.0,
            "centrifuge factor N; 1 is a 1 g model",
        )?;
        positive("domain.dx_m", d.dx_m, "lattice spacing")?;
        for (k, &n) in ["domain.nodes[0]", "domain.nodes[1]", "domain.nodes[2]"]
            .iter()
            .zip(&d.nodes)
        {
            if n < 8 {
                return Err(invalid(
                    k,
                    n,
                    ">= 8",
                    "the kernels need at least a few nodes per direction",
                ));
            }
        }
        let f = &self.fluid;
        positive("fluid.density_kg_m3", f.density_kg_m3, "liquid density")?;
        positive(
            "fluid.viscosity_pa_s",
            f.viscosity_pa_s,
            "dynamic viscosity",
        )?;
        if !(f.tau.is_finite() && f.tau > 0.5) {
            return Err(invalid(
                "fluid.tau",
                f.tau,
                "> 0.5",
                "the lattice viscosity c_s²(τ − ½) must be positive",
            ));
        }
        one_of(
            "fluid.lattice",
            &f.lattice,
            &["d3q15", "d3q19", "d3q27"],
            "supported velocity sets",
        )?;
        one_of(
            "fluid.collision",
            &f.collision,
            &["bgk", "trt"],
            "supported collision operators",
        )?;
        positive("fluid.magic", f.magic, "TRT Λ = (τ⁺ − ½)(τ⁻ − ½)")?;
        one_of(
            "fluid.forcing",
            &f.forcing,
            &["guo", "shift", "edm"],
            "supported forcing schemes",
        )?;
        one_of(
            "fluid.precision",
            &f.precision,
            &["f32", "f64"],
            "population storage",
        )?;
        let m = &self.multiphase;
        one_of(
            "multiphase.potential",
            &m.potential,
            &["exp", "vdw", "cs", "pr"],
            "pseudopotentials",
        )?;
        if !(m.g.is_finite() && m.g < 0.0) {
            return Err(invalid(
                "multiphase.g",
                m.g,
                "< 0",
                "an attractive interaction separates liquid and vapour",
            ));
        }
        if m.potential == "exp" && m.g >= -4.0 {
            return Err(invalid(
                "multiphase.g",
                m.g,
                "< -4",
                "ψ = 1 − e^(−ρ) has no two-phase region above G = −4",
            ));
        }
        if m.potential != "exp" && !(m.t_over_tc > 0.0 && m.t_over_tc < 1.0) {
            return Err(invalid(
                "multiphase.t_over_tc",
                m.t_over_tc,
                "(0, 1)",
                "two-phase coexistence needs T < T_c",
            ));
        }
        one_of(
            "multiphase.wetting",
            &m.wetting,
            &["liquid", "neutral", "fixed"],
            "grain wettability",
        )?;
        if !(m.wall_density.is_finite() && m.wall_density >= 0.0) {
            return Err(invalid(
                "multiphase.wall_density",
                m.wall_density,
                "finite",
                "wall pseudo-density",
            ));
        }
        let g = &self.grains;
        if g.count < 1 {
            return Err(invalid(
                "grains.count",
                g.count,
                ">= 1",
                "a deposit needs grains",
            ));
        }
        positive("grains.d_min_m", g.d_min_m, "grain diameter")?;
        positive("grains.d_max_m", g.d_max_m, "grain diameter")?;
        if g.d_max_m < g.d_min_m {
            return Err(invalid(
                "grains.d_max_m",
                g.d_max_m,
                &format!(">= grains.d_min_m = {}", g.d_min_m),
                "a size range",
            ));
        }
        positive("grains.density_kg_m3", g.density_kg_m3, "solid density")?;
        if g.density_kg_m3 <= f.density_kg_m3 {
            return Err(invalid(
                "grains.density_kg_m3",
                g.density_kg_m3,
                &format!("> fluid.density_kg_m3 = {}", f.density_kg_m3),
                "grains must sink to form a deposit",
            ));
        }
        let c = &self.contact;
        positive("contact.kn_n_m", c.kn_n_m, "normal contact stiffness")?;
        positive("contact.ks_n_m", c.ks_n_m, "shear contact stiffness")?;
        within(
            "contact.damping_normal",
            c.damping_normal,
            0.0,
            0.99,
            "critical damping ratio below 1",
        )?;
        within(
            "contact.damping_shear",
            c.damping_shear,
            0.0,
            0.99,
            "critical damping ratio below 1",
        )?;
        within(
            "contact.friction",
            c.friction,
            0.0,
            10.0,
            "Coulomb coefficient",
        )?;
        let dp = &self.deposit;
        within(
            "deposit.pluviation_friction",
            dp.pluviation_friction,
            0.0,
            10.0,
            "Coulomb coefficient",
        )?;
        within(
            "deposit.settle_ke_ratio",
            dp.settle_ke_ratio,
            1e-12,
            1.0,
            "fraction of m g d",
        )?;
        let b = &self.bubbles;
        within(
            "bubbles.target_saturation",
            b.target_saturation,
            0.3,
            1.0,
            "degree of saturation; below 0.3 the pores drain",
        )?;
        within(
            "bubbles.diameter_nodes",
            b.diameter_nodes,
            4.0,
            1000.0,
            "a bubble needs several nodes across its interface",
        )?;
        one_of(
            "bubbles.top_pressure",
            &b.top_pressure,
            &["laplace", "coexistence", "compressed"],
            "pressure of the top face's reservoir with bubbles",
        )?;
        within(
            "bubbles.top_overpressure_lu",
            b.top_overpressure_lu,
            0.0,
            0.05,
            "lattice pressure above coexistence; beyond 0.05 a gas bubble's density leaves the model's range",
        )?;
        one_of(
            "bubbles.kind",
            &b.kind,
            &["vapour", "gas"],
            "what the bubbles hold",
        )?;
        within(
            "bubbles.gas_repulsion",
            b.gas_repulsion,
            3.0,
            6.0,
            "G_wg: below 3 the gas dissolves, above 6 densities go negative (docs/gas_component_plan.md)",
        )?;
        within(
            "bubbles.gas_surface_tension_lu",
            b.gas_surface_tension_lu,
            1e-3,
            1.0,
            "water-gas surface tension, lattice units",
        )?;
        if b.kind == "gas" && self.multiphase.wetting != "neutral" {
            return Err(invalid(
                "multiphase.wetting",
                &self.multiphase.wetting,
                "neutral with bubbles.kind = \"gas\"",
                "the two-component model's solids take their neighbours' ψ_w and ρ_g",
            ));
        }
        if b.kind == "gas" && b.top_pressure == "laplace" {
            return Err(invalid(
                "bubbles.top_pressure",
                &b.top_pressure,
                "coexistence or compressed with bubbles.kind = \"gas\"",
                "a gas bubble needs no reduced liquid pressure; below coexistence the liquid is metastable and cavitates",
            ));
        }
        if b.kind == "gas" && self.fluid.forcing != "guo" {
            return Err(invalid(
                "fluid.forcing",
                &self.fluid.forcing,
                "guo with bubbles.kind = \"gas\"",
                "the two-component collision uses Guo's source per component",
            ));
        }
        for (i, &z) in b.depths_m_prototype.iter().enumerate() {
            positive(
                &format!("bubbles.depths_m_prototype[{i}]"),
                z,
                "depth below the deposit surface",
            )?;
        }
        let mo = &self.motion;
        one_of(
            "motion.kind",
            &mo.kind,
            &["ramped-sine", "record", "multisine"],
            "motion sources",
        )?;
        within(
            "motion.peak_accel_g_prototype",
            mo.peak_accel_g_prototype,
            0.0,
            5.0,
            "peak base acceleration in g",
        )?;
        positive(
            "motion.frequency_hz_prototype",
            mo.frequency_hz_prototype,
            "shaking frequency",
        )?;
        within(
            "motion.ramp_up_s_prototype",
            mo.ramp_up_s_prototype,
            0.0,
            1e4,
            "seconds",
        )?;
        within(
            "motion.hold_s_prototype",
            mo.hold_s_prototype,
            0.0,
            1e4,
            "seconds",
        )?;
        within(
            "motion.ramp_down_s_prototype",
            mo.ramp_down_s_prototype,
            0.0,
            1e4,
            "seconds",
        )?;
        if mo.kind == "record" && mo.record.is_empty() {
            return Err(invalid(
                "motion.record",
                "\"\"",
                "a path to a PEER .AT2 or .VT2 file",
                "motion.kind = \"record\"",
            ));
        }
        positive("motion.scale", mo.scale, "amplitude factor")?;
        if self.coupling.dem_substeps > 100_000 {
            return Err(invalid(
                "coupling.dem_substeps",
                self.coupling.dem_substeps,
                "0 (auto) to 100000",
                "sub-steps per LBM step",
            ));
        }
        let cv = self.coupling.virtual_mass_coefficient;
        if !(cv.is_finite() && (0.0..=10.0).contains(&cv)) {
            return Err(invalid(
                "coupling.virtual_mass_coefficient",
                cv,
                "0 to 10",
                "added-mass stabilisation C_v, in displaced fluid masses",
            ));
        }
        let p = &self.probes;
        if p.depths_m_prototype.is_empty() {
            return Err(invalid(
                "probes.depths_m_prototype",
                "[]",
                "at least one depth",
                "the paper's measurements",
            ));
        }
        for (i, &z) in p.depths_m_prototype.iter().enumerate() {
            positive(
                &format!("probes.depths_m_prototype[{i}]"),
                z,
                "depth below the deposit surface",
            )?;
        }
        positive(
            "probes.interval_s_prototype",
            p.interval_s_prototype,
            "sampling interval",
        )?;
        within(
            "probes.slab_diameters",
            p.slab_diameters,
            0.5,
            5.0,
            "slab thickness in grain diameters (SPEC: 1–2)",
        )?;
        within(
            "output.vtk_interval_s",
            self.output.vtk_interval_s,
            0.0,
            1e6,
            "prototype seconds (0: none)",
        )?;
        within(
            "output.checkpoint_interval_s",
            self.output.checkpoint_interval_s,
            0.0,
            1e6,
            "prototype seconds (0: at the end)",
        )?;
        if self.output.checkpoints_kept < 1 {
            return Err(invalid(
                "output.checkpoints_kept",
                self.output.checkpoints_kept,
                ">= 1",
                "the newest checkpoint is what a resume continues from",
            ));
        }
        if self.run.health_interval_steps < 1 {
            return Err(invalid(
                "run.health_interval_steps",
                self.run.health_interval_steps,
                ">= 1",
                "LBM steps between instability checks",
            ));
        }
        if !(self.run.mach_limit.is_finite()
            && self.run.mach_limit > 0.0
            && self.run.mach_limit <= 1.0)
        {
            return Err(invalid(
                "run.mach_limit",
                self.run.mach_limit,
                "(0, 1]",
                "lattice Mach number |u|/c_s; the lattice Boltzmann method needs |u| well below c_s",
            ));
        }
        if let Some(t) = self.run.duration_s {
            positive("run.duration_s", t, "prototype seconds of shaking")?;
        }
        if self.run.threads > MAX_THREADS {
            return Err(invalid(
                "run.threads",
                self.run.threads,
                THREADS_ALLOWED,
                "worker threads of the run; more than the machine's cores only adds overhead",
            ));
        }
        Ok(())
    }
}
